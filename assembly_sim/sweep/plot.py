"""Figures of a finished sweep: a metric against each grid key, and error curves per level.

One panel per grid axis: the metric's median over seeds against the axis' values, with
the interquartile band (a success rate gets its 95 % Wilson band instead); one line per
combination of the other axes. Log axes where the values were written as ``logspace``
or span two decades or more (symlog when they include 0, as the thesis' noise levels
do). With ``--keep-runs`` a last panel draws each grid point's error curve (median over
seeds), as in Figs. 3.6-3.8. matplotlib's Figure API with the Agg canvas: no pyplot, no
global state.
"""

from __future__ import annotations

import math
import textwrap
from pathlib import Path
from typing import Any

import numpy as np

from .. import ScenarioError
from ..storage import read_history
from .grid import cell_text
from .results import read_sweep_json
from .spec import Sweep

__all__ = ["plot_sweep"]

#: Grid points with more than this many error curves get no curves panel.
MAX_CURVES = 12


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _x_scale(values: list[Any], declared_log: bool) -> tuple[str, dict[str, Any]]:
    """'log', 'symlog' (log-spaced with a 0) or 'linear', with the scale's options."""
    if not values or not all(_is_number(v) for v in values):
        return "linear", {}
    positive = [float(v) for v in values if v > 0]
    if len(positive) < 2 or any(v < 0 for v in values):
        return "linear", {}
    spans_decades = max(positive) / min(positive) >= 100
    if not (declared_log or spans_decades):
        return "linear", {}
    if len(positive) == len(values):
        return "log", {}
    return "symlog", {"linthresh": min(positive)}


def _label(sweep: Sweep, point: dict[str, Any], skip: tuple[str, ...] = ()) -> str:
    """``key=value`` per axis (tied keys share the value, so the first key names it)."""
    return ", ".join(f"{a.keys[0]}={cell_text(point[a.keys[0]])}" for a in sweep.axes
                     if a.keys != skip)


def _summary(stats: dict[str, Any] | None) -> tuple[float, float, float]:
    """(centre, low, high) of one point's metric: median and quartiles, or rate and Wilson."""
    if not stats or stats.get("n", 0) == 0:
        return math.nan, math.nan, math.nan
    if "rate" in stats:
        return stats["rate"], stats["wilson_low"], stats["wilson_high"]
    return stats["median"], stats["q1"], stats["q3"]


#: statistics of one point's metric that the panels read (a rate or quantiles)
_STATS = ("n", "rate", "wilson_low", "wilson_high", "median", "q1", "q3")


def _checked_points(path: Path, data: dict[str, Any], sweep: Sweep) -> list[dict[str, Any]]:
    """sweep.json's points, one per grid point with the fields drawn, or a one-line
    :class:`ScenarioError` (the file may have been edited or damaged)."""
    points = data.get("points")
    expected = math.prod(len(a.values) for a in sweep.axes)
    if not isinstance(points, list) or len(points) != expected:
        raise ScenarioError(f"{path}: points: expected a list of {expected} grid points")
    for key in ("finished", "runs"):
        if not isinstance(data.get(key), int) or isinstance(data.get(key), bool):
            raise ScenarioError(f"{path}: {key}: expected a whole number")
    for i, point in enumerate(points):
        where = f"{path}: points[{i}]"
        if not (isinstance(point, dict) and isinstance(point.get("point"), dict)
                and isinstance(point.get("metrics"), dict)):
            raise ScenarioError(f"{where}: expected an object with point and metrics objects")
        for axis in sweep.axes:
            if axis.keys[0] not in point["point"]:
                raise ScenarioError(f"{where}.point: no {axis.keys[0]}")
        for name, stats in point["metrics"].items():
            if stats is None:
                continue
            if not isinstance(stats, dict) or not all(
                    stats.get(k) is None or _is_real(stats[k]) for k in _STATS):
                raise ScenarioError(f"{where}.metrics.{name}: expected an object of "
                                    f"numbers ({', '.join(_STATS)})")
            wanted = ("wilson_low", "wilson_high") if "rate" in stats else ("median", "q1", "q3")
            if stats.get("n") and any(k not in stats for k in wanted):
                raise ScenarioError(f"{where}.metrics.{name}: no {', '.join(wanted)}")
    return points


def _is_real(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _pick_metric(points: list[dict[str, Any]], metric: str | None) -> str:
    names = {m for p in points for m in p["metrics"]}
    if metric is not None:
        if metric not in names:
            raise ScenarioError(f"plot: no metric {metric!r} in this sweep (has: "
                                f"{', '.join(sorted(names)) or 'none'})")
        return metric
    return "assembly.success" if "assembly.success" in names else "final_error"


def _axis_panel(ax: Any, sweep: Sweep, points: list[dict[str, Any]], a: int, metric: str) -> None:
    axis = sweep.axes[a]
    shape = [len(x.values) for x in sweep.axes]
    grid = np.arange(len(points)).reshape(shape)
    grid = np.moveaxis(grid, a, -1).reshape(-1, shape[a])  # one line per other combination
    numeric = all(_is_number(v) for v in axis.values)
    x = np.array([float(v) for v in axis.values]) if numeric else np.arange(len(axis.values))
    is_rate = False
    for line in grid:
        stats = [points[i]["metrics"].get(metric) for i in line]
        is_rate = is_rate or any(s and "rate" in s for s in stats)
        centre, low, high = (np.array(v, dtype=float) for v in zip(*map(_summary, stats),
                                                                    strict=True))
        label = _label(sweep, points[line[0]]["point"], axis.keys) or None
        (drawn,) = ax.plot(x, centre, "o-", ms=3, lw=1.2, label=label)
        ax.fill_between(x, low, high, color=drawn.get_color(), alpha=0.2, lw=0)
    scale, options = _x_scale(list(axis.values), axis.log) if numeric else ("linear", {})
    ax.set_xscale(scale, **options)
    if not numeric:
        ax.set_xticks(x, [cell_text(v) for v in axis.values], rotation=30, ha="right")
    if not is_rate:
        medians = [_summary(p["metrics"].get(metric))[0] for p in points]
        finite = [m for m in medians if math.isfinite(m)]
        if finite and min(finite) > 0 and max(finite) / min(finite) >= 100:
            ax.set_yscale("log")
    else:
        ax.set_ylim(-0.03, 1.03)
    band = "95 % Wilson interval" if is_rate else "quartiles"
    ax.set_xlabel(axis.label if len(axis.keys) == 1 else f"{axis.keys[0]} (= {axis.label})")
    ax.set_ylabel(f"{metric}\n({'rate' if is_rate else 'median'}, band: {band})")
    ax.grid(True, which="both", alpha=0.3)
    if len(grid) > 1:
        ax.legend(fontsize="small")


def _curves(sweep_dir: Path, sweep: Sweep, points: list[dict[str, Any]]) -> list[tuple[Any, ...]]:
    """(label, x, median curve) per grid point from the kept runs, if all are there."""
    runs = sweep_dir / "runs"
    if not runs.is_dir() or len(points) > MAX_CURVES:
        return []
    seeds = len(sweep.seeds)
    out = []
    for p, point in enumerate(points):
        curves, x, key = [], None, ""
        for i in range(p * seeds, (p + 1) * seeds):
            path = runs / f"{i:06d}" / "history.npz"
            if not path.is_file():
                continue
            h = read_history(path.parent)  # checked: a one-line error if damaged
            # the thesis' figures plot the mean squared distance of discrete runs,
            # the mean distance over time of continuous ones
            key = "mean_distance" if "error_time" in h else "mean_squared_distance"
            x_key = "error_time" if "error_time" in h else "error_step"
            if key not in h or x_key not in h:
                raise ScenarioError(f"{path}: no error curve ({x_key}, {key})")
            x = h[x_key]
            curves.append(h[key])
        if not curves or any(len(c) != len(curves[0]) for c in curves):
            continue
        label = _label(sweep, point["point"]) or "run"
        out.append((label, x, np.median(np.stack(curves), axis=0), key))
    return out


def plot_sweep(sweep_dir: str | Path, out_path: str | Path, metric: str | None = None) -> Path:
    """Draw the sweep in ``sweep_dir`` into ``out_path`` (PNG, SVG, PDF by its suffix).

    Parameters
    ----------
    sweep_dir : a sweep's ``--out`` directory (its sweep.json is read; runs/ if kept).
    out_path : the image to write.
    metric : the metric to draw (default ``assembly.success`` if the runs have it, else
        ``final_error``, the mean distance to the goals at the end).
    """
    from matplotlib.figure import Figure

    sweep_dir = Path(sweep_dir)
    data = read_sweep_json(sweep_dir)
    if data is None:
        raise ScenarioError(f"plot: {sweep_dir} has no sweep.json; is it a sweep's --out?")
    sweep = Sweep.from_definition(data["definition"])
    points = _checked_points(sweep_dir / "sweep.json", data, sweep)
    name = _pick_metric(points, metric)
    curves = _curves(sweep_dir, sweep, points)
    panels = max(1, len(sweep.axes)) + (1 if curves else 0)
    fig = Figure(figsize=(5.0 * panels, 4.0), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, panels))
    if sweep.axes:
        for a in range(len(sweep.axes)):
            _axis_panel(axes[a], sweep, points, a, name)
    else:
        centre, low, high = _summary(points[0]["metrics"].get(name))
        axes[0].errorbar([0], [centre], yerr=[[centre - low], [high - centre]], fmt="o")
        axes[0].set_ylabel(name)
        axes[0].set_xticks([])
    if curves:
        ax = axes[-1]
        for label, x, y, _key in curves:
            ax.plot(x, np.where(y > 0, y, np.nan), lw=1.0, label=label)
        ax.set_yscale("log")
        ax.set_xlabel("time" if curves[0][3] == "mean_distance" else "step")
        ax.set_ylabel(f"{curves[0][3].replace('_', ' ')} (median over seeds)")
        ax.legend(fontsize="x-small")
        ax.grid(True, which="both", alpha=0.3)
    title = f"{sweep.description or sweep.scenario} ({data['finished']} of {data['runs']} runs)"
    # wrapped to the figure's width (~12 characters per inch at this size)
    fig.suptitle(textwrap.fill(title, int(12 * 5.0 * panels)), fontsize="medium")
    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out_path, dpi=110)
    return out_path
