"""A sweep's results on disk: one file per finished row, results.csv and sweep.json.

Layout of ``DIR``:

- ``rows/NNNNNN.json``: one finished row each, written under a temporary name and
  renamed, so an interrupted sweep keeps exactly the rows that finished;
- ``results.csv``: every finished row, in row order, assembled from ``rows/``;
- ``sweep.json``: the sweep's definition, the format version (:data:`FORMAT`) and the
  aggregates per grid point (count, median, quartiles; rates with a Wilson interval);
- ``runs/NNNNNN/``: each run's summary.json and history.npz, with ``--keep-runs``.

results.csv columns: ``row``, the grid keys, ``seed``, ``status`` (``ok`` / ``failed``),
``final_error``, every other numeric or boolean scalar of the run's summary under its
dotted name (``assembly.success``, ``min_obstacle_clearance``, ...), ``wall_seconds``
(the only timing column) and ``reason`` (why a row failed). Grid values are written in
``--set`` syntax, floats by ``repr``: pasted into ``--set`` they reproduce the run.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .. import ScenarioError
from .grid import _jsonable, cell_text

if TYPE_CHECKING:
    from .spec import Sweep

__all__ = [
    "FORMAT", "TIMING_COLUMNS", "aggregate", "columns", "read_rows", "read_sweep_json",
    "scalar_metrics", "wilson", "write_results_csv", "write_row", "write_sweep_json",
]

#: The results format (results.csv columns, sweep.json keys); bumped when one changes.
FORMAT = "assembly_sim.sweep/1"
#: Columns that differ between identical sweeps (everything else is bit for bit).
TIMING_COLUMNS = ("wall_seconds",)
#: Summary entries that are not results of the run: the row has its own seed and timing,
#: and sweep.json records the inputs (``provenance`` echoes every scenario key).
_NOT_METRICS = {"seed", "wall_seconds", "version", "format", "provenance"}
#: z for a two-sided 95 % interval.
Z95 = 1.959963984540054


def scalar_metrics(summary: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Every number and boolean of a run summary, nested tables as dotted names.

    Lists (curves, poses) and strings are left out; so are ``seed``, ``wall_seconds``,
    ``version`` and ``provenance``, which are not results.
    """
    out: dict[str, Any] = {}
    for key, value in summary.items():
        name = f"{prefix}{key}"
        if not prefix and key in _NOT_METRICS:
            continue
        if isinstance(value, Mapping):
            out.update(scalar_metrics(value, name + "."))
        elif isinstance(value, (bool, int, float)):
            out[name] = value
    return out


def _strict(data: Any, what: str, **kwargs: Any) -> str:
    """JSON without NaN / Infinity tokens (a non-finite number is a RunError naming it)."""
    from ..storage import dumps_strict

    return dumps_strict(data, what, **kwargs)


def _atomic_write(target: Path, text: str) -> None:
    from ..storage import atomic_path

    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8")


def row_path(out: Path, index: int) -> Path:
    return Path(out) / "rows" / f"{index:06d}.json"


def write_row(out: Path, row: Mapping[str, Any]) -> None:
    """Write one finished row; it appears complete under its final name or not at all."""
    path = row_path(out, row["index"])
    path.parent.mkdir(parents=True, exist_ok=True)
    _atomic_write(path, _strict(_jsonable(dict(row)), path.name) + "\n")


def read_rows(out: Path) -> dict[int, dict[str, Any]]:
    """The finished rows under ``out/rows/``, by index (leftover temporaries ignored)."""
    rows: dict[int, dict[str, Any]] = {}
    folder = Path(out) / "rows"
    if not folder.is_dir():
        return rows
    for path in folder.glob("[0-9]*.json"):
        try:
            row = json.loads(path.read_text(encoding="utf-8"))
            rows[int(row["index"])] = row
        except (OSError, KeyError, TypeError, ValueError, RecursionError):
            raise ScenarioError(f"{path}: not a sweep row; was it edited?") from None
    return rows


def _metric_names(rows: list[Mapping[str, Any]]) -> list[str]:
    names = {k for r in rows for k in r.get("metrics", {})}
    rest = sorted(names - {"final_error"})
    return ["final_error"] + rest


def columns(sweep: Sweep, rows: list[Mapping[str, Any]]) -> list[str]:
    """results.csv's header: row, grid keys, seed, status, metrics, wall_seconds, reason."""
    return ["row", *sweep.keys, "seed", "status", *_metric_names(rows), "wall_seconds",
            "reason"]


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(value)  # round-trips exactly
    return cell_text(value)


def write_results_csv(out: Path, sweep: Sweep, rows: Mapping[int, Mapping[str, Any]]) -> Path:
    """Write ``out/results.csv``: the finished rows in row order."""
    ordered = [rows[i] for i in sorted(rows)]
    header = columns(sweep, ordered)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    for r in ordered:
        cells = {"row": r["index"], "seed": r["seed"], "status": r["status"],
                 "wall_seconds": r.get("wall_seconds"), "reason": r.get("reason") or None}
        cells.update(r.get("point", {}))
        cells.update(r.get("metrics", {}))
        writer.writerow([_cell(cells.get(name)) for name in header])
    path = Path(out) / "results.csv"
    _atomic_write(path, buf.getvalue())
    return path


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float] | None:
    """The Wilson score interval of a success rate ``successes / n`` (None for n = 0).

    >>> [round(v, 4) for v in wilson(20, 20)]
    [0.8389, 1.0]
    """
    if n <= 0:
        return None
    p = successes / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def _numeric(values: list[float]) -> dict[str, Any]:
    import numpy as np

    finite = np.array([v for v in values if math.isfinite(v)], dtype=float)
    if finite.size == 0:
        return {"n": 0}
    q1, median, q3 = np.percentile(finite, [25, 50, 75])
    return {"n": int(finite.size), "median": float(median), "q1": float(q1), "q3": float(q3),
            "min": float(finite.min()), "max": float(finite.max()),
            "mean": float(finite.mean())}


def _rate(flags: list[bool]) -> dict[str, Any]:
    k, n = sum(flags), len(flags)
    interval = wilson(k, n)
    return {"n": n, "successes": k, "rate": k / n if n else None,
            "wilson_low": interval[0] if interval else None,
            "wilson_high": interval[1] if interval else None}


def aggregate(sweep: Sweep, rows: Mapping[int, Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per grid point: runs, finished, failed, and every metric over the ok rows.

    Numbers get n, median, quartiles (numpy's linear percentiles), min, max and mean;
    booleans (``assembly.success``) a success rate with its 95 % Wilson interval.
    """
    seeds = len(sweep.seeds)
    points = []
    for p, point in enumerate(sweep.points()):
        mine = [rows[i] for i in range(p * seeds, (p + 1) * seeds) if i in rows]
        ok = [r for r in mine if r["status"] == "ok"]
        metrics: dict[str, Any] = {}
        for name in _metric_names(ok) if ok else []:
            values = [r["metrics"][name] for r in ok if name in r["metrics"]]
            if values and all(isinstance(v, bool) for v in values):
                metrics[name] = _rate(values)
            elif values:
                metrics[name] = _numeric([float(v) for v in values])
        points.append({"point": {k: _jsonable(v) for k, v in point}, "runs": seeds,
                       "finished": len(mine), "ok": len(ok), "failed": len(mine) - len(ok),
                       "metrics": metrics})
    return points


def write_sweep_json(out: Path, sweep: Sweep, rows: Mapping[int, Mapping[str, Any]],
                     extra: Mapping[str, Any] | None = None) -> Path:
    """Write ``out/sweep.json``: format, definition, progress and per-point aggregates."""
    total = len(sweep.points()) * len(sweep.seeds)
    failed = sum(r["status"] != "ok" for r in rows.values())
    data = {
        "format": FORMAT,
        "complete": len(rows) == total,
        "runs": total,
        "finished": len(rows),
        "failed": failed,
        **(extra or {}),
        "definition": sweep.definition(),
        "points": aggregate(sweep, rows),
    }
    path = Path(out) / "sweep.json"
    _atomic_write(path, _strict(data, "sweep.json", indent=1) + "\n")
    return path


def read_sweep_json(out: Path) -> dict[str, Any] | None:
    """``out/sweep.json`` if present (None if not); a one-line error if unreadable."""
    from ..storage import read_json_file

    path = Path(out) / "sweep.json"
    if not path.exists() and not path.is_symlink():
        return None
    data = read_json_file(path)  # strict, bounded; only ScenarioError
    if not isinstance(data, dict) or not str(data.get("format", "")).startswith(
            "assembly_sim.sweep/"):
        raise ScenarioError(f"{path}: not a sweep's sweep.json")
    if data["format"] != FORMAT:
        raise ScenarioError(f"{path}: results format {data['format']!r}; this version "
                            f"reads {FORMAT!r}")
    return data
