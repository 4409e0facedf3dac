"""What a run leaves behind: a :class:`Trace` from any engine's loop, a :class:`Result`.

``Result.summary`` is JSON-ready and versioned by its ``format`` key (:data:`FORMAT`);
``Result.history`` holds the arrays written to ``history.npz``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["FORMAT", "Result", "Trace"]

#: The summary's format version; bumped whenever a key changes meaning (see CHANGELOG.md).
FORMAT = "assembly_sim.run/2"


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
    """A finished run: ``summary`` (JSON-ready) and ``history`` (arrays for history.npz)."""

    summary: dict[str, Any]
    history: dict[str, np.ndarray]

    def __repr__(self) -> str:
        s = self.summary
        final = s.get("final_error")
        error = f", final_error={final:.4g}" if isinstance(final, float) else ""
        return (f"Result(scenario={s.get('scenario')!r}, engine={s.get('engine')!r}, "
                f"robots={s.get('robots')}, steps={s.get('steps')}{error}, "
                f"history=[{', '.join(sorted(self.history))}])")
