"""What a run leaves behind: a :class:`Trace` from any engine's loop, a :class:`Result`.

``Result.summary`` is JSON-ready and versioned by its ``format`` key (:data:`FORMAT`);
``Result.history`` holds the arrays written to ``history.npz``.
"""

from __future__ import annotations

import csv
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from . import registry

__all__ = ["FORMAT", "Result", "Trace", "per_robot"]

#: The summary's format version; bumped whenever a key changes meaning (see CHANGELOG.md).
FORMAT = "assembly_sim.run/3"


def per_robot(summary: Mapping[str, Any], history: Mapping[str, Any], key: str) -> np.ndarray:
    """``robots_final`` / ``goals_final`` / ``epsilon`` as an array, wherever it is stored.

    Above 10^4 robots the summary only names the history arrays that hold it, so that it
    stays small: ``{"in": "history.npz", "keys": [...]}`` names (n,) arrays, and with
    ``"row": -1`` it names rows of (S, n) arrays (the final poses and goals are the last
    pose sample, which every run records).
    """
    value = summary.get(key, [])
    if isinstance(value, Mapping):
        columns = [np.asarray(history[k], dtype=float) for k in value["keys"]]
        if "row" in value:
            columns = [c[int(value["row"])] for c in columns]
        return np.stack(columns, axis=-1)
    return np.asarray(value, dtype=float)


@dataclass
class Trace:
    """What any engine's loop leaves behind, for the summary.

    ``history`` holds at least ``error_step``, ``mean_distance``,
    ``mean_squared_distance`` and ``lyapunov`` (and ``error_time`` for engines in
    continuous time); ``x``, ``y``, ``theta`` (n,) are the final poses, ``goal`` (n, 2)
    the final goals, ``steps`` the last entry of ``error_step``.
    """

    history: dict[str, np.ndarray]
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    goal: np.ndarray
    eps: np.ndarray
    steps: int
    report: dict[str, Any] = field(default_factory=dict)


@dataclass
class Result:
    """A finished run: ``summary`` (JSON-ready) and ``history`` (arrays for history.npz).

    In a notebook: ``result.plot()`` (error curves), ``result.plot("trajectories")``,
    ``result.plot("final", ax=ax)``; ``result.arrays()`` and ``result.to_csv(folder)``
    export the error curves and the final poses.
    """

    summary: dict[str, Any]
    history: dict[str, np.ndarray]

    def __repr__(self) -> str:
        s = self.summary
        final = s.get("final_error")
        error = f", final_error={final:.4g}" if isinstance(final, float) else ""
        assembly = s.get("assembly")
        if isinstance(assembly, dict):
            error += f", assembled={bool(assembly.get('success'))}"
        name = str(s.get("scenario"))
        name = name if len(name) <= 60 else name[:57] + "..."
        return (f"Result({name!r}, engine={s.get('engine')!r}, robots={s.get('robots')}, "
                f"steps={s.get('steps')}{error}, history: {len(self.history)} arrays)")

    def plot(self, kind: str = "error", ax: Any = None, **options: Any) -> Any:
        """Draw the run; returns the matplotlib ``Figure`` (the one of ``ax`` if given).

        ``kind`` is ``"error"`` (error curves, semilogy), ``"trajectories"`` (thesis
        style: coloured paths, start '+', end 'o') or ``"final"`` (the last frame).
        Without ``ax`` a new ``Figure`` is made, never through pyplot. See
        :func:`assembly_sim.render.plot.plot_run` for ``options``.
        """
        # Resolved by name, as the registry resolves engines: core stays below render.
        plot_run = registry.resolve("assembly_sim.render.plot:plot_run")
        return plot_run(self.summary, self.history, kind, ax, **options)

    def arrays(self) -> dict[str, np.ndarray]:
        """The error curves and the final state as plain arrays.

        Keys: ``error_step`` (E,) and, in continuous time, ``error_time`` (E,);
        ``mean_distance``, ``mean_squared_distance``, ``lyapunov`` (E,); ``final_poses``
        (n, 3) ``[x, y, theta]``, ``final_goals`` (n, 2), ``epsilon`` (n,); on plants with
        parts ``final_parts`` (k, 3) ``[x, y, angle]``.
        """
        error = self.summary.get("error", {})
        out: dict[str, np.ndarray] = {}
        for key, alt in (("error_step", "step"), ("error_time", "time"),
                         ("mean_distance", None), ("mean_squared_distance", None),
                         ("lyapunov", None)):
            value = self.history.get(key, error.get(alt or key))
            if value is not None:
                out[key] = np.asarray(value, dtype=int if key == "error_step" else float)
        out["final_poses"] = per_robot(self.summary, self.history, "robots_final").reshape(-1, 3)
        out["final_goals"] = per_robot(self.summary, self.history, "goals_final").reshape(-1, 2)
        out["epsilon"] = per_robot(self.summary, self.history, "epsilon").reshape(-1)
        parts = self.summary.get("parts_final") or []
        if len(parts):
            out["final_parts"] = np.asarray(parts, dtype=float).reshape(-1, 3)
        return out

    def tables(self) -> dict[str, tuple[list[str], np.ndarray]]:
        """The CSV tables: name -> (column names, rows): ``errors``, ``final``, ``parts``."""
        a = self.arrays()
        curve: list[str] = [k for k in ("error_step", "error_time", "mean_distance",
                             "mean_squared_distance", "lyapunov") if k in a]
        tables: dict[str, tuple[list[str], np.ndarray]] = {
            "errors": (curve, np.column_stack([a[k] for k in curve]))}
        poses, goals = a["final_poses"], a["final_goals"]
        eps = a["epsilon"] if len(a["epsilon"]) == len(poses) else np.full(len(poses), np.nan)
        goals = goals if len(goals) == len(poses) else np.full((len(poses), 2), np.nan)
        tables["final"] = (["robot", "x", "y", "theta", "goal_x", "goal_y", "epsilon"],
                           np.column_stack([np.arange(len(poses)), poses, goals, eps]))
        if "final_parts" in a:
            parts = a["final_parts"]
            tables["parts"] = (["part", "x", "y", "angle"],
                               np.column_stack([np.arange(len(parts)), parts]))
        return tables

    def to_csv(self, path_or_dir: str | os.PathLike[str]) -> list[Path]:
        """Write the run as CSV; returns the paths written.

        A path ending in ``.csv`` gets the error curves (one row per sampled step). Any
        other path is a folder (created) that gets ``errors.csv``, ``final.csv`` (one
        row per robot: final pose, final goal, epsilon) and, with parts, ``parts.csv``.
        Numbers are written with full precision (``repr``).
        """
        target = Path(path_or_dir)
        tables = self.tables()
        if target.suffix.lower() == ".csv":
            chosen = {target: tables["errors"]}
        else:
            target.mkdir(parents=True, exist_ok=True)
            chosen = {target / f"{name}.csv": table for name, table in tables.items()}
        for path, (columns, rows) in chosen.items():
            integer = {c for c in columns if c in ("error_step", "robot", "part")}
            with open(path, "w", encoding="utf-8", newline="") as fh:
                writer = csv.writer(fh, lineterminator="\n")
                writer.writerow(columns)
                for row in rows:
                    writer.writerow([int(v) if c in integer else repr(float(v))
                                     for c, v in zip(columns, row, strict=True)])
        return list(chosen)
