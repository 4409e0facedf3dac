"""The JSON-ready summary of a finished run, with its format version and provenance.

A summary stays small at any n: above :data:`INLINE_ROBOTS` robots the per-robot lists
(``robots_final``, ``goals_final``, ``epsilon``) are not written into it; the arrays go
to the history (``history.npz``) and the summary says where. The final poses and goals
are the history's last pose sample whenever they equal it bit for bit (every run records
its last step), so they are not stored twice: ``"robots_final": {"in": "history.npz",
"keys": ["x", "y", "theta"], "row": -1}``; otherwise they are (n,) arrays of their own,
``{"in": "history.npz", "keys": ["final_x", "final_y", "final_theta"]}``.
"""

from __future__ import annotations

import platform
import sys
import time
from functools import cache
from typing import Any

import numpy as np

from ..config.scenario import Scenario, scenario_table
from ..core.results import FORMAT, Result, Trace
from ..core.version import __version__

__all__ = ["INLINE_ROBOTS", "LAST_SAMPLE_KEYS", "PER_ROBOT_KEYS", "finish", "in_last_sample",
           "per_robot_arrays", "provenance", "summarize"]

#: The most robots whose final poses, goals and eps are listed in the summary itself
#: (10^4 robots: ~0.8 MB of JSON); above it they are history arrays (``PER_ROBOT_KEYS``).
INLINE_ROBOTS = 10_000
#: summary key -> the history arrays that hold it above ``INLINE_ROBOTS`` robots
PER_ROBOT_KEYS = {
    "epsilon": ("epsilon",),
    "robots_final": ("final_x", "final_y", "final_theta"),
    "goals_final": ("final_goal_x", "final_goal_y"),
}


def _rows(*columns: np.ndarray) -> list[list[float]]:
    return np.stack(columns, axis=-1).tolist()


def _robots(trace: Trace) -> int:
    return int(np.shape(trace.x)[-1])


#: summary key -> the (S, n) history arrays whose last row it may be
LAST_SAMPLE_KEYS = {"robots_final": ("x", "y", "theta"), "goals_final": ("goal_x", "goal_y")}


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two float arrays hold the same bits (so -0.0 is not 0.0), in one pass."""
    if a.shape != b.shape or a.dtype != b.dtype or a.dtype.kind != "f":
        return False
    bits = np.dtype(f"u{a.dtype.itemsize}")
    return bool(np.array_equal(a.view(bits), b.view(bits)))


def _final_columns(trace: Trace) -> dict[str, tuple[np.ndarray, ...]]:
    goal = np.asarray(trace.goal)
    return {"robots_final": (np.asarray(trace.x), np.asarray(trace.y),
                             np.asarray(trace.theta)),
            "goals_final": (goal[..., 0], goal[..., 1])}


def in_last_sample(trace: Trace) -> set[str]:
    """The summary keys of ``LAST_SAMPLE_KEYS`` whose final arrays are, bit for bit, the
    last row of the history's pose samples (then they are not stored again)."""
    history, found = trace.history, set()
    for key, columns in _final_columns(trace).items():
        rows = [np.asarray(history[k])[-1] if k in history and np.ndim(history[k]) == 2
                and len(history[k]) else None for k in LAST_SAMPLE_KEYS[key]]
        if all(r is not None and _same_bits(r, c) for r, c in zip(rows, columns,
                                                                    strict=True)):
            found.add(key)
    return found


def per_robot_arrays(trace: Trace, shared: set[str] | None = None) -> dict[str, np.ndarray]:
    """The history arrays of a large run's final state (empty up to ``INLINE_ROBOTS``),
    without those in ``shared`` (``in_last_sample``; computed if None)."""
    if _robots(trace) <= INLINE_ROBOTS:
        return {}
    shared = in_last_sample(trace) if shared is None else shared
    out = {"epsilon": np.asarray(trace.eps)}
    for key, columns in _final_columns(trace).items():
        if key not in shared:
            out.update(zip(PER_ROBOT_KEYS[key], columns, strict=True))
    return out


def summarize(scenario: Scenario, trace: Trace,
              shared: set[str] | None = None) -> dict[str, Any]:
    """The summary of a finished run (without timing, version and provenance); above
    ``INLINE_ROBOTS`` the keys in ``shared`` (``in_last_sample``; computed if None) point
    at the history's last pose sample."""
    history = trace.history
    error = {
        "step": history["error_step"].tolist(),
        "mean_distance": history["mean_distance"].tolist(),
        "mean_squared_distance": history["mean_squared_distance"].tolist(),
        "lyapunov": history["lyapunov"].tolist(),
    }
    if "error_time" in history:
        error["time"] = history["error_time"].tolist()
    summary: dict[str, Any] = {
        "format": FORMAT,
        "scenario": scenario.name,
        "engine": scenario.engine,
        "seed": scenario.seed,
        "robots": _robots(trace),
        "steps": trace.steps,
        "initial_error": float(history["mean_distance"][0]),
        "final_error": float(history["mean_distance"][-1]),
        "error": error,
    }
    if summary["robots"] > INLINE_ROBOTS:  # never made into lists: ~100 bytes per robot
        shared = in_last_sample(trace) if shared is None else shared
        for key, names in PER_ROBOT_KEYS.items():
            summary[key] = ({"in": "history.npz", "keys": list(LAST_SAMPLE_KEYS[key]),
                             "row": -1} if key in shared
                            else {"in": "history.npz", "keys": list(names)})
    else:
        summary["epsilon"] = trace.eps.tolist()
        summary["robots_final"] = _rows(trace.x, trace.y, trace.theta)
        summary["goals_final"] = np.asarray(trace.goal).tolist()
    summary["parts_final"] = []
    summary.update(trace.report)
    return summary


@cache  # the metadata lookup costs ~2 ms: once per process, not per run
def _version(module: str) -> str | None:
    loaded = sys.modules.get(module)  # an imported module knows: no 8 ms metadata import
    for attribute in ("__version__", "version"):  # pymunk has `version`
        value = getattr(loaded, attribute, None)
        if isinstance(value, str):
            return value
    from importlib import metadata

    try:
        return metadata.version(module)
    except metadata.PackageNotFoundError:
        return None


def provenance(scenario: Scenario) -> dict[str, Any]:
    """What produced a result: the resolved scenario (every key) and the versions."""
    return {
        "scenario": scenario_table(scenario, json_safe=True),
        "versions": {
            "assembly_sim": __version__,
            "python": platform.python_version(),
            "numpy": np.__version__,
            "pymunk": _version("pymunk"),
        },
    }


def finish(scenario: Scenario, trace: Trace, began: float) -> Result:
    """The :class:`Result` of a trace: summary with timing, version and provenance."""
    # above INLINE_ROBOTS: the final state is stored once (as the last pose sample)
    shared = in_last_sample(trace) if _robots(trace) > INLINE_ROBOTS else set()
    summary = summarize(scenario, trace, shared)
    history = {**trace.history, **per_robot_arrays(trace, shared)}
    # Wall time is reported, never used: simulated time is counted in steps.
    summary["wall_seconds"] = round(time.perf_counter() - began, 3)
    summary["version"] = __version__
    summary["provenance"] = provenance(scenario)
    return Result(summary=summary, history=history)
