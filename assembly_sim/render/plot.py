"""``assembly-sim plot``: the error curves of a run on a log scale, as in the thesis."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..config.schema import ScenarioError
from ..storage import atomic_path

__all__ = ["plot_errors"]

_CURVES = (
    ("mean_distance", "mean distance  $\\frac{1}{n}\\sum_i \\|p_i - g_i\\|$"),
    ("mean_squared_distance", "mean squared distance"),
    ("lyapunov", "Lyapunov function $V$"),
)


def plot_errors(
    summary: Mapping[str, Any], history: Mapping[str, Any], path: str | Path
) -> Path:
    """Draw the error curves of a run against the control step (semilogy) to a PNG.

    Parameters
    ----------
    summary, history : the run (``Result`` fields, or a saved run's files). The curves
        come from the history (``error_step``, ``mean_distance``, ...) or, failing that,
        from ``summary["error"]``.
    path : the PNG to write (written to a temporary name, then renamed).

    Returns
    -------
    The path written.
    """
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise ScenarioError(f"--out {path}: plots are PNG; use a name ending in .png")
    error = summary.get("error", {})
    steps = np.asarray(history.get("error_step", error.get("step", [])), dtype=float)
    if len(steps) == 0:
        raise ScenarioError("the run has no error curve (no error_step in its history)")
    fig = Figure(figsize=(7.0, 4.2), dpi=120)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    for key, label in _CURVES:
        values = np.asarray(history.get(key, error.get(key, [])), dtype=float)
        if len(values) == len(steps):
            ax.semilogy(steps, np.where(values > 0, values, np.nan), label=label, lw=1.4)
    ax.set_xlabel("control step")
    ax.set_ylabel("error")
    ax.set_title(f"{summary.get('scenario', 'run')}: {summary.get('robots', '?')} robots")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=9)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path, ".png") as tmp:
        fig.savefig(tmp, format="png")
    return path
