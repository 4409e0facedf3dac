"""Goal sources: fixed points or a precomputed trajectory, and the scenario's choice.

Every goal source has ``at(step, poses) -> (n, 2)`` (:class:`core.contracts.GoalSource`).
Those here ignore the poses; goals that depend on the ensemble (its mean,
:class:`tracking.EnsembleMean`) read them.
"""

from __future__ import annotations

import numpy as np

from ..config.scenario import Scenario
from ..core.contracts import GoalSource, Poses
from .formations import formation_points
from .tracking import EnsembleMean, goal_plan

__all__ = ["Goals", "goals_for"]


class Goals:
    """Goals per control step: fixed ``(n, 2)``, or a trajectory ``(T, n, 2)``.

    Step k uses ``trajectory[min(k, T - 1)]``: a trajectory holds its last goal.
    """

    def __init__(self, points: np.ndarray) -> None:
        points = np.asarray(points, dtype=float)
        if points.ndim == 2:
            points = points[None]
        if points.ndim != 3 or points.shape[-1] != 2:
            raise ValueError("goals must have shape (n, 2) or (T, n, 2)")
        self.trajectory = points

    @property
    def moving(self) -> bool:
        return len(self.trajectory) > 1

    def at(self, step: int, poses: Poses | None = None) -> np.ndarray:
        return self.trajectory[min(step, len(self.trajectory) - 1)]


def goals_for(scenario: Scenario, steps_per_control_step: int = 1,
              phase_start: str = "segment_end") -> GoalSource:
    """The goals of ``scenario.goal``: fixed points, a trajectory, or the ensemble mean.

    A trajectory is evaluated at ``steps_per_control_step`` goal steps per control step
    and sampled once per control step (the physics engine advances its goal per command);
    ``phase_start`` is ``trajectory.GoalPlan.phase_start``.
    """
    goal = scenario.goal
    if goal.shape == "mean":
        return EnsembleMean()
    if goal.shape == "trajectory":
        per = steps_per_control_step
        return Goals(goal_plan(goal, per * scenario.steps, phase_start).evaluate()[::per])
    return Goals(formation_points(goal, scenario.robots.count))
