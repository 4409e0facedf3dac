"""Drive the assembly world with the ensemble policy: the plain-Python path of a run.

``run_assembly`` is what ``engine = "physics"`` does per run, without files: a new world,
the same ``EnsemblePolicy`` the kinematic engine uses, one turn and one translation per
control step, and the goal index advancing once per command (``trajectory.goal_index``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..policy import EnsemblePolicy, Observation
from ..trajectory import GoalPlan, goal_index, thesis_assembly_plan
from .assembly import AssemblyScore, assembly_score
from .plant import PhysicsPlant
from .world import AssemblyLayout, PhysicsParams, thesis_eps

__all__ = ["AssemblyRun", "default_control_steps", "run_assembly"]


@dataclass(frozen=True)
class AssemblyRun:
    """Outcome of one assembly run.

    Attributes
    ----------
    parts_final : (3, 3) final part ``[x, y, angle]``.
    robots_final : (n, 3) final robot ``[x, y, theta]``.
    score : the hexagon metric of ``parts_final``.
    control_steps, physics_steps : counts; ``sim_time`` [s] = physics_steps * dt.
    """

    parts_final: np.ndarray
    robots_final: np.ndarray
    score: AssemblyScore
    control_steps: int
    physics_steps: int
    sim_time: float


def default_control_steps(plan: GoalPlan, per_control_step: int = 2, settle: int = 100) -> int:
    """Control steps until the last goal is reached, plus ``settle`` more.

    >>> default_control_steps(thesis_assembly_plan())
    2600
    """
    return math.ceil((plan.steps - 1) / per_control_step) + settle


def run_assembly(
    params: PhysicsParams | None = None,
    plan: GoalPlan | None = None,
    *,
    eps: np.ndarray | None = None,
    layout: AssemblyLayout | None = None,
    control_steps: int | None = None,
    per_control_step: int = 2,
    rng: np.random.Generator | None = None,
) -> AssemblyRun:
    """Run the demo (defaults: the thesis' world, plan and eps) and score the parts.

    Parameters
    ----------
    params, plan, layout : world numbers, goal plan, geometry (thesis defaults).
    eps : (n,) robot impulse scales; ``thesis_eps()`` by default. The policy's
        ``eps_estimate`` is the same array (the thesis' controller knows eps).
    control_steps : turn + translate pairs; ``default_control_steps(plan)`` by default.
    per_control_step : goal steps per control step (2: one per command, as the original).
    rng : generator for the impulse noise.
    """
    plan = plan or thesis_assembly_plan()
    eps = thesis_eps(plan.n_robots) if eps is None else np.asarray(eps, dtype=float)
    plant = PhysicsPlant(eps, params, layout, rng)
    policy = EnsemblePolicy(eps, turn=math.pi / 2, inverse_epsilon=True)
    goals = plan.evaluate()
    steps = (
        default_control_steps(plan, per_control_step) if control_steps is None else control_steps
    )
    for k in range(steps):
        goal = goals[goal_index(k, plan.steps, per_control_step)]
        for _ in range(2):
            x, y, theta = plant.poses()
            plant.execute(policy.act(Observation(x, y, theta, goal[:, 0], goal[:, 1])))
    parts = plant.part_poses()
    return AssemblyRun(
        parts_final=parts,
        robots_final=plant.world.robot_poses(),
        score=assembly_score(parts),
        control_steps=steps,
        physics_steps=plant.physics_steps,
        sim_time=plant.time,
    )
