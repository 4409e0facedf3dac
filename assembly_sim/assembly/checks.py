"""Checkpoints of a plan run closed loop: where the plan has the parts, and who re-plans.

A plan's timed phases (``goal.plan = "closed"``, :mod:`planning.closed`) reach the
:class:`supervisor.Supervisor` as :class:`CheckedPhase` objects: ordinary goal phases
(polylines, arcs, holds, run exactly as the open-loop trajectory runs them) that carry
the part poses the plan has at their end (``expect``, empty: no checkpoint) and the
:class:`Replanner` to ask. At the end of a checked phase the supervisor hands the observed
part poses to :meth:`Replanner.stray`; if it names a part that strayed, the supervisor
asks :meth:`Replanner.replan` for a new plan from the observed part and robot poses, and
runs that from its first phase on.

The planner lives above this package (``planning`` may import ``assembly``, not the other
way round), so the supervisor knows it only through this protocol.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from ..config.goalspec import GoalPhase

__all__ = ["CheckedPhase", "Replanner"]


class Replanner(Protocol):
    """What a closed-loop plan is checked against and re-planned by."""

    def stray(self, phase: CheckedPhase, parts: np.ndarray) -> str | None:
        """Why the observed ``parts`` (k, 3) are off the plan's poses at the end of
        ``phase`` (``phase.expect``), in words, or None if every part is within the
        tolerance."""
        ...

    def replan(self, parts: np.ndarray, robots: np.ndarray
               ) -> tuple[np.ndarray, tuple[GoalPhase, ...]]:
        """A new plan from the observed ``parts`` (k, 3) and ``robots`` (n, 2): its goals
        at its start (n, 2) and its phases (``until`` from 0, in goal steps). Raises
        ``ScenarioError`` when there is none."""
        ...


@dataclass(frozen=True)
class CheckedPhase(GoalPhase):
    """A timed phase of a plan run closed loop (see the module docstring).

    Attributes
    ----------
    expect : the part poses ``[x, y, angle]`` the plan has at the phase's end; empty: the
        phase is no checkpoint.
    label : what the phase does (the planner's words, for the re-plan's record).
    checkpoint : ``"turn"`` (a part was just turned in place), ``"staged"`` (a part was
        staged), or ``""``: no checkpoint.
    part : the part just turned or staged (-1: none).
    replanner : who checks and re-plans.
    """

    expect: tuple[tuple[float, float, float], ...] = ()
    label: str = ""
    checkpoint: str = ""
    part: int = -1
    replanner: Replanner | None = field(default=None, compare=False, repr=False)

    @property
    def closed_loop(self) -> bool:
        """True: the phase is checked against the plan (the engine hands it to the
        supervisor), though its segments follow no part (``anchored`` is False)."""
        return True
