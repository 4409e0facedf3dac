"""``engine = "physics"``: build the pymunk plant, its goals and the policy from a scenario.

The runner calls :func:`build_physics` (importing this module lazily, so pymunk is loaded
only for physics runs) and then drives the plant exactly as it drives the kinematic
ensemble: one ``EnsemblePolicy``, a turn and a translation per control step.

Goal steps vs control steps: the thesis' ``Assemble::Step`` advances its goal index once
per *command*, i.e. twice per control step, and steers to the new index. The scenario's
``goal.phases[].until`` therefore count *goal steps* for this engine, and control step k
(the runner's 1-based k) steers to goal index ``physics.goal_steps_per_control_step * k``
(the ``trajectory`` module docstring states the same rule 0-based).
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from ..config.geometry import check_robot_starts
from ..config.scenario import Physics, Scenario
from ..control.ensemble import EnsemblePolicy
from ..core.contracts import Policy, Setup
from ..features.calibration import initial_belief
from ..features.extend import extend
from ..goals.fixed import goals_for
from ..goals.formations import formation_headings, formation_points
from .assembly import assembly_score
from .plant import PhysicsPlant
from .world import AssemblyLayout

__all__ = ["build_physics", "physics_params"]


def physics_params(scenario: Scenario) -> Physics:
    """``scenario.physics`` with the wait factor resolved (default ``1 + robots.delta``)."""
    p = scenario.physics
    return dataclasses.replace(p, wait_factor=p.wait_factor_for(scenario.robots.delta))


def _check_robot_starts(start: np.ndarray, radius: float, box: tuple[float, ...],
                        parts: tuple[tuple[float, float, float], ...] = ()) -> None:
    """Robots must start inside the box, apart and off the parts, or pymunk would fling
    them (``config.geometry``; O(n log n), so a large ensemble is checked too)."""
    check_robot_starts(start, radius, box, parts)


def build_physics(scenario: Scenario, rng: np.random.Generator,
                  policy: Policy | None = None) -> Setup:
    """The ``Setup`` of a physics scenario: plant, policy, goals and the assembly report."""
    n = scenario.robots.count
    start = formation_points(scenario.start, n)
    theta = formation_headings(scenario.start, start, rng)
    p = scenario.physics
    _check_robot_starts(start, p.robot_radius, p.box, p.parts)
    layout = AssemblyLayout(
        box=p.box,
        part_starts=p.parts,
        robot_starts=tuple(
            (float(x), float(y), float(t)) for (x, y), t in zip(start, theta, strict=True)
        ),
    )
    eps = scenario.robots.epsilons()
    plant = PhysicsPlant(eps, physics_params(scenario), layout, rng)
    belief = initial_belief(scenario.calibration, eps)

    def report() -> dict[str, Any]:
        parts = plant.part_poses()
        geometry = plant.geometry()
        out: dict[str, Any] = {
            "parts_final": parts.tolist(),
            "physics_steps": plant.physics_steps,
            "sim_time": plant.time,
            "world": {
                "box": list(layout.box),
                "robot_radius": geometry["robot_radius"],
                "part_vertices": np.asarray(geometry["diamond"]).tolist(),
            },
        }
        if len(parts) == 3:
            score = assembly_score(parts, p.spread_tol, p.angle_tol_deg)
            out["assembly"] = score.to_dict()
        return out

    # The goal phase for the renderer's label: phases end at goal step `until`, and the
    # goal step is goal_steps_per_control_step per control step.
    ends = np.array([phase.until for phase in scenario.goal.phases])

    def snapshot(step: int) -> dict[str, np.ndarray]:
        goal_step = p.goal_steps_per_control_step * step
        phase = min(int(np.searchsorted(ends, goal_step, side="right")) + 1, max(len(ends), 1))
        return {"parts": plant.part_poses(), "time": np.array(plant.time),
                "phase": np.array(phase)}

    goals = goals_for(scenario, p.goal_steps_per_control_step, p.phase_start)
    chosen = policy or EnsemblePolicy.from_control(scenario.control, belief)
    # Calibration and obstacle avoidance work on observed poses, so they apply here too.
    return extend(scenario, Setup(plant=plant, policy=chosen, goals=goals, eps=eps,
                                  belief=belief, report=report, snapshot=snapshot,
                                  parts=plant.part_poses))
