"""Phased goal trajectories as data: per-robot segments evaluated over goal steps.

A ``GoalPlan`` starts every robot's goal at ``start`` and runs through phases. Phase p
covers goal steps ``[until_{p-1}, until_p)``; inside it each robot follows one segment,
parametrised by ``s = (j - j0) / (j1 - j0)`` in ``[0, 1)``, starting from the point where
its previous segment ended (its value at ``s = 1``), or, with
``phase_start = "last_goal"``, from its goal at the previous phase's last step (the
thesis' C++ loops). After the last phase goals hold.

Segments (lengths in scenario units, angles in degrees):

- ``MoveTo(point)``: straight line to an absolute point;
- ``MoveBy(offset)``: straight line by a relative offset;
- ``Arc(centre, radius, start_deg, sweep_deg)``: the point
  ``start + centre + radius (cos a, sin a)`` with ``a = start_deg + s sweep_deg``; the
  centre is relative to the segment's start point, so an arc need not begin at it;
- ``Hold()``: stay;
- ``Jump(start, segment)``: ``segment`` from an absolute start point.

Goal index per control step (a documented choice, faithful to ``Assemble::Step``): the
original advances the goal index once per *command*, before applying it, and evaluates
the translation at the new index. A control step is a turn and a translation, so control
step k (0-based) steers to goal index ``min(2 (k + 1), steps - 1)``
(``physics.goal_steps_per_control_step``; ``physics.engine`` samples the plan so).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

__all__ = [
    "Arc",
    "GoalPlan",
    "Hold",
    "Jump",
    "MoveBy",
    "MoveTo",
    "Phase",
    "Segment",
]


@dataclass(frozen=True)
class MoveTo:
    """Straight line from the segment's start to the absolute ``point`` (x, y)."""

    point: tuple[float, float]

    def at(self, start: np.ndarray, s: np.ndarray) -> np.ndarray:
        return (1.0 - s)[:, None] * start + s[:, None] * np.asarray(self.point, dtype=float)


@dataclass(frozen=True)
class MoveBy:
    """Straight line from the segment's start by the relative ``offset`` (dx, dy)."""

    offset: tuple[float, float]

    def at(self, start: np.ndarray, s: np.ndarray) -> np.ndarray:
        return start + s[:, None] * np.asarray(self.offset, dtype=float)


@dataclass(frozen=True)
class Arc:
    """Circular arc; ``centre`` is relative to the segment's start point [length, deg]."""

    centre: tuple[float, float]
    radius: float
    start_deg: float
    sweep_deg: float

    def at(self, start: np.ndarray, s: np.ndarray) -> np.ndarray:
        a = np.radians(self.start_deg + s * self.sweep_deg)
        c = start + np.asarray(self.centre, dtype=float)
        return c + self.radius * np.stack([np.cos(a), np.sin(a)], axis=-1)


@dataclass(frozen=True)
class Hold:
    """Stay at the segment's start point."""

    def at(self, start: np.ndarray, s: np.ndarray) -> np.ndarray:
        return np.broadcast_to(start, (s.size, 2)).copy()


class Segment(Protocol):
    """One robot's goal path in a phase (the classes above, or e.g. ``tracking.Polyline``)."""

    def at(self, start: np.ndarray, s: np.ndarray) -> np.ndarray:
        """The points at fractions ``s`` (k,) in [0, 1] from ``start`` (2,): shape (k, 2)."""
        ...


@dataclass(frozen=True)
class Jump:
    """``segment`` run from the absolute point ``start``, wherever the goal was before.

    The thesis' phase 2 is one: ``x = -35`` outright, whatever x phase 1 reached at its
    last step (``{move_to = [...], start = [...]}`` in a scenario).
    """

    start: tuple[float, float]
    segment: Segment

    def at(self, start: np.ndarray, s: np.ndarray) -> np.ndarray:
        return self.segment.at(np.asarray(self.start, dtype=float), s)


@dataclass(frozen=True)
class Phase:
    """Goal steps up to (not including) ``until``; ``segments[i]`` drives robot i."""

    until: int
    segments: tuple[Segment, ...]


@dataclass(frozen=True)
class GoalPlan:
    """Goal start points, phases and the total number of goal steps.

    Parameters
    ----------
    start : (n, 2) goals at step 0 [length].
    phases : phases with strictly increasing ``until`` (<= ``steps``).
    steps : total goal steps T.
    phase_start : where a phase's segments start: ``"segment_end"``, the previous
        segment's end point (its value at ``s = 1``); ``"last_goal"``, the goal at the
        previous phase's last step ``until - 1``, as the thesis' C++ loops do
        (``robGoals[i][.][phase - 1]``; ``s`` never reaches 1 there). After the last phase
        the goals hold that same point.
    """

    start: tuple[tuple[float, float], ...]
    phases: tuple[Phase, ...]
    steps: int
    phase_start: str = "segment_end"

    def __post_init__(self) -> None:
        n = len(self.start)
        previous = 0
        for p, phase in enumerate(self.phases):
            if not previous < phase.until <= self.steps:
                raise ValueError(
                    f"phase {p}: until={phase.until} must be > {previous} and <= steps={self.steps}"
                )
            if len(phase.segments) != n:
                raise ValueError(f"phase {p}: {len(phase.segments)} segments for {n} robots")
            previous = phase.until
        if self.phase_start not in ("segment_end", "last_goal"):
            raise ValueError(f"phase_start must be 'segment_end' or 'last_goal', "
                             f"got {self.phase_start!r}")

    @property
    def n_robots(self) -> int:
        return len(self.start)

    def evaluate(self) -> np.ndarray:
        """All goals, shape (T, n, 2) [length].

        >>> plan = GoalPlan(((0.0, 0.0),), (Phase(4, (MoveBy((4.0, 0.0)),)),), 6)
        >>> plan.evaluate()[:, 0, 0].tolist()
        [0.0, 1.0, 2.0, 3.0, 4.0, 4.0]
        >>> GoalPlan(plan.start, plan.phases, 6, "last_goal").evaluate()[:, 0, 0].tolist()
        [0.0, 1.0, 2.0, 3.0, 3.0, 3.0]
        """
        out = np.empty((self.steps, self.n_robots, 2))
        current = np.array(self.start, dtype=float)
        last_goal = self.phase_start == "last_goal"
        j0 = 0
        for phase in self.phases:
            j1 = phase.until
            s = (np.arange(j0, j1) - j0) / (j1 - j0)
            for i, segment in enumerate(phase.segments):
                out[j0:j1, i] = segment.at(current[i], s)
                if not last_goal:
                    current[i] = segment.at(current[i], np.ones(1))[0]
            if last_goal:
                current = out[j1 - 1].copy()
            j0 = j1
        out[j0:] = current
        return out
