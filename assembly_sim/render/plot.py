"""Figures of finished runs: error curves, thesis-style trajectories, the final frame.

Every function takes runs as ``(summary, history)`` pairs (a live ``Result``'s fields or
a saved run's files) and returns a matplotlib :class:`~matplotlib.figure.Figure`. With
``ax`` the drawing goes into that axes (a notebook's, a subplot of yours) and its figure
is returned; without, a new ``Figure`` is made through the object API, so pyplot's
global state (current figure, open windows) is never touched. ``assembly-sim plot``
writes these figures to PNG.

Axes carry the real quantity: error curves of engines in continuous time are drawn
against the model time ``t`` (``error_time``), all others against the engine registry's
``time_axis`` (the control step, a turn and a translation on every plant here); lengths
are in the scenario's length units.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from ..core import registry
from ..core.errors import ScenarioError
from ..core.results import per_robot

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["KINDS", "Kind", "error_axis", "plot_errors", "plot_run", "plot_runs", "save_figure"]

Kind = Literal["error", "trajectories", "final"]
KINDS: tuple[Kind, ...] = ("error", "trajectories", "final")
Run = tuple[Mapping[str, Any], Mapping[str, Any]]

#: The error curves: history key -> legend label with its unit.
CURVES = {
    "mean_distance": "mean distance to goal [length]",
    "mean_squared_distance": "mean squared distance [length$^2$]",
    "lyapunov": "Lyapunov function $V$ [length$^2$]",
}


def _figure(ax: Axes | None, size: tuple[float, float]) -> tuple[Figure, Axes]:
    if ax is not None:
        return ax.figure, ax  # type: ignore[return-value]
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size, dpi=110, layout="constrained")
    FigureCanvasAgg(fig)  # savefig works without pyplot
    return fig, fig.add_subplot()


def _curve(summary: Mapping[str, Any], history: Mapping[str, Any], key: str) -> np.ndarray:
    error = summary.get("error", {})
    return np.asarray(history.get(key, error.get(key, [])), dtype=float)


def error_axis(summary: Mapping[str, Any], history: Mapping[str, Any]) -> tuple[np.ndarray, str]:
    """The x values of a run's error curves and their axis label.

    Continuous-time runs (``error_time`` in the history or ``error.time`` in the
    summary) are drawn against time; the others against their engine's ``time_axis``.
    """
    error = summary.get("error", {})
    time = history.get("error_time", error.get("time"))
    if time is not None:
        return np.asarray(time, dtype=float), "time $t$ [model time units]"
    steps = np.asarray(history.get("error_step", error.get("step", [])), dtype=float)
    spec = registry.ENGINES.get(str(summary.get("engine", "")))
    axis = spec.time_axis if spec is not None else "control step"
    return steps, axis


def _run_label(summary: Mapping[str, Any]) -> str:
    return f"{summary.get('scenario', 'run')} ({summary.get('robots', '?')} robots)"


def plot_runs(runs: Sequence[Run], ax: Axes | None = None, *,
              labels: Sequence[str] | None = None, curve: str = "mean_distance") -> Figure:
    """Overlay the error curve ``curve`` of several runs (semilogy), one legend entry each.

    A single run shows all three curves (mean distance, mean squared distance, V).
    Runs whose curves have different x quantities (time vs control step) cannot share
    an axis: that is a :class:`ScenarioError`.
    """
    if not runs:
        raise ScenarioError("plot: no runs to draw")
    if curve not in CURVES:
        raise ScenarioError(f"curve {curve!r}: expected one of {', '.join(CURVES)}")
    fig, ax = _figure(ax, (7.0, 4.2))
    labels = list(labels) if labels is not None else [_run_label(s) for s, _ in runs]
    axes_seen = set()
    for (summary, history), label in zip(runs, labels, strict=True):
        x, axis = error_axis(summary, history)
        axes_seen.add(axis)
        if len(x) == 0:
            raise ScenarioError(f"{label}: the run has no error curve (no error_step)")
        keys = list(CURVES) if len(runs) == 1 else [curve]
        for key in keys:
            values = _curve(summary, history, key)
            if len(values) == len(x):
                text = CURVES[key] if len(runs) == 1 else label
                ax.semilogy(x, np.where(values > 0, values, np.nan), label=text, lw=1.4)
    if len(axes_seen) > 1:
        seen = ", ".join(sorted(axes_seen))
        raise ScenarioError(f"plot: these runs have different x axes ({seen}); overlay runs "
                            "of engines with the same time axis")
    ax.set_xlabel(axes_seen.pop())
    ax.set_ylabel("error" if len(runs) == 1 else CURVES[curve])
    if len(runs) == 1:
        ax.set_title(_run_label(runs[0][0]))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=9)
    return fig


def _poses(history: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    if "x" not in history or "y" not in history:
        raise ScenarioError("the run's history has no poses (x, y)")
    x, y = np.asarray(history["x"], float), np.asarray(history["y"], float)
    steps = np.asarray(history.get("pose_step", np.arange(len(x))), dtype=int)
    return x, y, steps


def _trajectories(ax: Axes, summary: Mapping[str, Any], history: Mapping[str, Any],
                  robots: Sequence[int] | None) -> None:
    import matplotlib as mpl

    x, y, steps = _poses(history)
    n = x.shape[1]
    chosen = np.arange(n) if robots is None else np.asarray(robots, dtype=int)
    if chosen.size and not ((-n <= chosen) & (chosen < n)).all():
        raise ScenarioError(f"robots {chosen.tolist()}: the run has robots 0..{n - 1}")
    colors = mpl.colormaps["viridis"](np.linspace(0.0, 0.9, max(len(chosen), 1)))
    trails = len(steps) > 2 or (len(steps) == 2 and int(steps[-1]) - int(steps[0]) <= 1)
    if trails:
        for color, i in zip(colors, chosen, strict=False):
            ax.plot(x[:, i], y[:, i], color=color, lw=0.9)
    if "goal_x" in history:
        gx, gy = np.asarray(history["goal_x"], float), np.asarray(history["goal_y"], float)
        ax.plot(gx[-1, chosen], gy[-1, chosen], "x", color="0.55", ms=4, label="goal")
    ax.plot(x[0, chosen], y[0, chosen], "b+", ms=6, label="start")
    ax.plot(x[-1, chosen], y[-1, chosen], "ro", ms=4, mfc="none", label="end")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [length]")
    ax.set_ylabel("y [length]")
    title = f"{_run_label(summary)}: trajectories"
    if not trails:
        # Two samples far apart are not a path: drawing a line would invent one.
        title += "\n(poses recorded at start and end only: --set record.poses_every=K)"
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8, loc="best")


def _world_patches(ax: Axes, summary: Mapping[str, Any], parts: np.ndarray | None) -> None:
    from matplotlib.patches import Polygon, Rectangle

    world = summary.get("world")
    if isinstance(world, Mapping) and "box" in world:
        x0, y0, x1, y1 = (float(v) for v in world["box"])
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, lw=1.5))
    if parts is not None and isinstance(world, Mapping):
        shared = np.asarray(world.get("part_vertices", world.get("diamond", [])), float)
        own = world.get("parts_vertices") or []
        for i, (px, py, a) in enumerate(np.asarray(parts, float).reshape(-1, 3)):
            verts = np.asarray(own[i], float) if i < len(own) else shared
            c, s = np.cos(a), np.sin(a)
            ring = np.column_stack([px + c * verts[:, 0] - s * verts[:, 1],
                                    py + s * verts[:, 0] + c * verts[:, 1]])
            ax.add_patch(Polygon(ring, closed=True, facecolor="#4f7cac", edgecolor="#1f3b5a",
                                 alpha=0.9))
    for o in summary.get("obstacles", ()) or ():
        from matplotlib.patches import Circle

        ox, oy, r = (o["x"], o["y"], o["radius"]) if isinstance(o, Mapping) else o[:3]
        ax.add_patch(Circle((ox, oy), r, facecolor="#9e9e9e", edgecolor="#424242"))


def _final(ax: Axes, summary: Mapping[str, Any], history: Mapping[str, Any]) -> None:
    final = per_robot(summary, history, "robots_final").reshape(-1, 3)
    if not len(final):
        x, y, _ = _poses(history)
        theta = np.asarray(history.get("theta", np.zeros_like(x)), float)
        final = np.column_stack([x[-1], y[-1], theta[-1]])
    goals = per_robot(summary, history, "goals_final").reshape(-1, 2)
    parts = summary.get("parts_final") or None
    _world_patches(ax, summary, None if parts is None else np.asarray(parts, float))
    if len(goals):
        ax.plot(goals[:, 0], goals[:, 1], "o", mfc="none", color="#b8860b", ms=6, label="goal")
    world = summary.get("world")
    radius = float(world["robot_radius"]) if isinstance(world, Mapping) and \
        "robot_radius" in world else None
    if radius is not None:  # physics: discs with a heading tick, as in the videos
        from matplotlib.collections import EllipseCollection, LineCollection

        d = np.full(len(final), 2 * radius)
        ax.add_collection(EllipseCollection(
            d, d, np.zeros(len(final)), units="xy", offsets=final[:, :2],
            offset_transform=ax.transData, facecolors="#e31a1c", edgecolors="#7f0000"))
        ax.plot([], [], "o", color="#e31a1c", label="robot")  # the legend's entry
        tips = final[:, :2] + radius * np.column_stack([np.cos(final[:, 2]),
                                                        np.sin(final[:, 2])])
        ax.add_collection(LineCollection(np.stack([final[:, :2], tips], axis=1).tolist(),
                                         colors="black", linewidths=1.0))
    else:
        span = np.ptp(np.r_[final[:, :2].ravel(), goals.ravel()]) if len(final) else 1.0
        ax.quiver(final[:, 0], final[:, 1], np.cos(final[:, 2]), np.sin(final[:, 2]),
                  color="#e31a1c", angles="xy", scale_units="xy",
                  scale=25.0 / max(span, 1e-9), width=0.004, label="robot (heading)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel("x [length]")
    ax.set_ylabel("y [length]")
    title = f"{_run_label(summary)}\nstep {summary.get('steps', '?')}"
    if "final_error" in summary:
        title += f", mean distance {summary['final_error']:.4g}"
    assembly = summary.get("assembly")
    if isinstance(assembly, Mapping):
        title += ", assembled" if assembly.get("success") else ", not assembled"
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8, loc="best")


def plot_run(summary: Mapping[str, Any], history: Mapping[str, Any], kind: Kind = "error",
             ax: Axes | None = None, *, robots: Sequence[int] | None = None) -> Figure:
    """One figure of a run.

    Parameters
    ----------
    summary, history : the run.
    kind : ``"error"`` (the error curves, semilogy), ``"trajectories"`` (each robot's
        path coloured, start '+', end 'o', final goals 'x': the thesis' style; paths
        need pose samples, see ``record.poses_every``) or ``"final"`` (robots with
        their headings, goals, and the box and parts of physics runs, at the end).
    ax : draw into this axes instead of a new figure.
    robots : for ``"trajectories"``, the robots to draw (default all).

    Returns
    -------
    The Figure drawn into.
    """
    if kind == "error":
        return plot_runs([(summary, history)], ax)
    if kind not in KINDS:
        raise ScenarioError(f"kind {kind!r}: expected one of {', '.join(KINDS)}")
    fig, ax = _figure(ax, (6.4, 5.6))
    if kind == "trajectories":
        _trajectories(ax, summary, history, robots)
    else:
        _final(ax, summary, history)
    return fig


def save_figure(fig: Figure, path: str | Path) -> Path:
    """Write ``fig`` to the PNG ``path`` (a temporary name first, then renamed)."""
    from ..storage import atomic_path

    path = Path(path)
    if path.suffix.lower() != ".png":
        raise ScenarioError(f"--out {path}: plots are PNG; use a name ending in .png")
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path, ".png") as tmp:
        fig.savefig(tmp, format="png")
    return path


def plot_errors(summary: Mapping[str, Any], history: Mapping[str, Any], path: str | Path) -> Path:
    """Draw the run's error curves (semilogy) to the PNG ``path``; returns the path."""
    if Path(path).suffix.lower() != ".png":
        raise ScenarioError(f"--out {path}: plots are PNG; use a name ending in .png")
    return save_figure(plot_runs([(summary, history)]), path)
