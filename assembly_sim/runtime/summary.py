"""The JSON-ready summary of a finished run, with its format version and provenance."""

from __future__ import annotations

import platform
import time
from typing import Any

import numpy as np

from ..config.scenario import Scenario, scenario_table
from ..core.results import FORMAT, Result, Trace
from ..core.version import __version__

__all__ = ["finish", "provenance", "summarize"]


def _rows(*columns: np.ndarray) -> list[list[float]]:
    return np.stack(columns, axis=-1).tolist()


def summarize(scenario: Scenario, trace: Trace) -> dict[str, Any]:
    """The summary of a finished run (without timing, version and provenance)."""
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
        "robots": int(np.shape(trace.x)[-1]),
        "steps": trace.steps,
        "initial_error": float(history["mean_distance"][0]),
        "final_error": float(history["mean_distance"][-1]),
        "error": error,
        "epsilon": trace.eps.tolist(),
        "robots_final": _rows(trace.x, trace.y, trace.theta),
        "goals_final": np.asarray(trace.goal).tolist(),
        "parts_final": [],
    }
    summary.update(trace.report)
    return summary


def _version(module: str) -> str | None:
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
    summary = summarize(scenario, trace)
    # Wall time is reported, never used: simulated time is counted in steps.
    summary["wall_seconds"] = round(time.perf_counter() - began, 3)
    summary["version"] = __version__
    summary["provenance"] = provenance(scenario)
    return Result(summary=summary, history=trace.history)
