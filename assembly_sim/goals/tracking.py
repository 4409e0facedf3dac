"""Goals that move: trajectories (thesis 3.6) and the ensemble mean (gathering, sec. 5.1).

Trajectories reuse :mod:`trajectory`'s phased segments (the physics engine's goal plans);
this module adds a ``Polyline`` segment, turns a scenario's ``goal.phases`` into a
:class:`trajectory.GoalPlan`, and provides :class:`EnsembleMean`, whose goal is measured
from the current poses at every control step. Here a phase's ``until`` counts control
steps, and control step k steers to goal index k (``runner.Goals``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..config.goalspec import GoalSegment
from ..config.scenario import Formation
from .trajectory import Arc, GoalPlan, Hold, Jump, MoveBy, MoveTo, Phase, Segment

__all__ = ["EnsembleMean", "Polyline", "goal_plan", "segment_of"]


@dataclass(frozen=True)
class Polyline:
    """Constant-speed path from the segment's start through absolute ``points`` [length].

    >>> Polyline(((2.0, 0.0), (2.0, 2.0))).at(np.zeros(2), np.array([0.0, 0.5, 1.0])).tolist()
    [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]]
    """

    points: tuple[tuple[float, float], ...]

    def at(self, start: np.ndarray, s: np.ndarray) -> np.ndarray:
        """Points at path fractions ``s`` (k,) in [0, 1], shape (k, 2)."""
        path = np.vstack([np.asarray(start, dtype=float)[None], np.asarray(self.points, float)])
        lengths = np.linalg.norm(np.diff(path, axis=0), axis=1)
        ends = np.concatenate([[0.0], np.cumsum(lengths)])
        if ends[-1] == 0.0:
            return np.broadcast_to(path[0], (np.size(s), 2)).copy()
        at = np.asarray(s, dtype=float) * ends[-1]
        return np.stack([np.interp(at, ends, path[:, 0]), np.interp(at, ends, path[:, 1])], -1)


def segment_of(spec: GoalSegment) -> Segment:
    """The :mod:`trajectory` segment a validated scenario segment describes."""
    if spec.start is not None:
        return Jump(spec.start, _path_of(spec))
    return _path_of(spec)


def _path_of(spec: GoalSegment) -> Segment:
    if spec.move_to is not None:
        return MoveTo(spec.move_to)
    if spec.move_by is not None:
        return MoveBy(spec.move_by)
    if spec.arc is not None:
        a = spec.arc
        return Arc(a.centre, a.radius, a.start_deg, a.sweep_deg)
    if spec.polyline:
        return Polyline(spec.polyline)
    return Hold()


def goal_plan(goal: Formation, steps: int, phase_start: str = "segment_end") -> GoalPlan:
    """The plan of a ``trajectory`` goal over control steps 0..max(steps, last until).

    Parameters
    ----------
    goal : a validated formation with ``shape = "trajectory"``.
    steps : the run's control steps; the plan covers at least ``steps + 1`` goal indices
        so that ``--steps`` may shorten or lengthen a run (goals hold after the last phase).
    phase_start : ``GoalPlan.phase_start`` (the physics engine's ``physics.phase_start``).
    """
    phases = tuple(
        Phase(p.until, tuple(segment_of(s) for s in p.segments))
        for p in goal.phases
    )
    last = phases[-1].until if phases else 0
    return GoalPlan(goal.points, phases, max(steps, last) + 1, phase_start)


class EnsembleMean:
    """Every robot's goal is the ensemble's current mean position (gathering, sec. 5.1).

    With ``control.dispersion`` (u = +F) the same goal spreads the robots apart.
    """

    moving = True

    def at(self, step: int, poses: tuple[np.ndarray, ...] | None = None) -> np.ndarray:
        """Goals (n, 2) [length]: the mean of the measured ``poses`` (x, y, theta), each (n,)."""
        if poses is None:
            raise ValueError("the ensemble-mean goal needs the measured poses")
        x, y = np.asarray(poses[0]), np.asarray(poses[1])
        centre = np.array([x.mean(), y.mean()])
        return np.broadcast_to(centre, (x.shape[-1], 2)).copy()
