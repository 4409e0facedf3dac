"""``engine = "physics"``: build the pymunk plant, its goals and the policy from a scenario.

The runner calls :func:`build_physics` (importing this module lazily, so pymunk is loaded
only for physics runs) and then drives the plant exactly as it drives the kinematic
ensemble: one ``EnsemblePolicy``, a turn and a translation per control step.

Goal steps vs control steps: the thesis' ``Assemble::Step`` advances its goal index once
per *command*, i.e. twice per control step, and steers to the new index. The scenario's
``goal.phases[].until`` therefore count *goal steps* for this engine, and control step k
(the runner's 1-based k) steers to goal index ``physics.goal_steps_per_control_step * k``
(the ``trajectory`` module docstring states the same rule 0-based).

Parts: the scenario's ``[[parts]]`` (or the ``physics.parts`` diamonds), each with its own
outline and density. With targets (``assembly.targets``) the summary gets the generic
``assembly`` block; with goal segments anchored to parts the goals come from the
closed-loop :class:`assembly.supervisor.Supervisor`, which only chooses goals (the policy
and the plant are the same), and the summary gets its ``supervisor`` block (re-plans).
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING, Any

import numpy as np

from ..assembly.targets import Targets
from ..config.checks import physics_outlines
from ..config.geometry import check_robot_starts
from ..config.scenario import Physics, Scenario
from ..control.ensemble import EnsemblePolicy
from ..core.contracts import Policy, Setup
from ..features.calibration import initial_belief
from ..features.extend import extend
from ..goals.fixed import goals_for
from ..goals.formations import formation_headings, formation_points
from .plant import PhysicsPlant
from .world import AssemblyLayout

if TYPE_CHECKING:
    from ..assembly.supervisor import Supervisor

__all__ = ["build_physics", "physics_params"]


def physics_params(scenario: Scenario) -> Physics:
    """``scenario.physics`` with the wait factor resolved (default ``1 + robots.delta``)."""
    p = scenario.physics
    return dataclasses.replace(p, wait_factor=p.wait_factor_for(scenario.robots.delta))


def build_physics(scenario: Scenario, rng: np.random.Generator,
                  policy: Policy | None = None) -> Setup:
    """The ``Setup`` of a physics scenario: plant, policy, goals and the assembly report."""
    n = scenario.robots.count
    start = formation_points(scenario.start, n)
    theta = formation_headings(scenario.start, start, rng)
    p = scenario.physics
    parts, outlines, key = physics_outlines(scenario)
    starts = tuple(tuple(float(v) for v in part.start) for part in parts)
    # Robots must start inside the box, apart and off the parts, or pymunk would fling
    # them (config.geometry; O(n log n), so a large ensemble is checked too).
    check_robot_starts(start, p.robot_radius, p.box, starts, shapes=outlines, key=key)
    layout = AssemblyLayout(
        box=p.box,
        part_starts=starts,  # type: ignore[arg-type]
        robot_starts=tuple(
            (float(x), float(y), float(t)) for (x, y), t in zip(start, theta, strict=True)
        ),
        shapes=tuple(outlines),
        densities=tuple(float(part.density) for part in parts),  # type: ignore[arg-type]
    )
    eps = scenario.robots.epsilons()
    plant = PhysicsPlant(eps, physics_params(scenario), layout, rng)
    belief = initial_belief(scenario.calibration, eps)
    targets = Targets(parts, outlines, scenario.targets, p.spread_tol, p.angle_tol_deg)
    if scenario.goal.plan != "none":  # the automatic planner writes the goal phases
        from ..planning.scenario import planned_scenario

        scenario = planned_scenario(scenario, outlines, starts, targets)
    supervisor = _supervisor(scenario, plant, outlines, targets, belief, starts)
    # what a renderer needs to draw the targets: one pose (or None) per part
    target_poses = targets.poses(np.array(starts, dtype=float).reshape(-1, 3)) \
        if targets else {}

    def report() -> dict[str, Any]:
        final = plant.part_poses()
        geometry = plant.geometry()
        fitted = targets.poses(final) \
            if targets and any(g.centre is None for g in targets.groups) else None
        out: dict[str, Any] = {
            "parts_final": final.tolist(),
            "physics_steps": plant.physics_steps,
            "sim_time": plant.time,
            "world": {
                "box": list(layout.box),
                "robot_radius": geometry["robot_radius"],
                "part_vertices": np.asarray(geometry["diamond"]).tolist(),
                "parts_vertices": [np.asarray(o).tolist()
                                   for o in geometry["outlines"]],  # type: ignore[attr-defined]
                "targets": [_target_row(target_poses.get(j), targets, j, fitted)
                            for j in range(len(final))],
            },
        }
        if targets:
            out["assembly"] = targets.report(final)
        if supervisor is not None:
            out["supervisor"] = supervisor.report()
        return out

    # The goal phase for the renderer's label: phases end at goal step `until`, and the
    # goal step is goal_steps_per_control_step per control step (the supervisor knows
    # its own phases, and counts its re-plans).
    ends = np.array([phase.until for phase in scenario.goal.phases])

    def snapshot(step: int) -> dict[str, np.ndarray]:
        out = {"parts": plant.part_poses(), "time": np.array(plant.time)}
        if supervisor is not None:
            out.update(supervisor.snapshot(step))
            return out
        goal_step = p.goal_steps_per_control_step * step
        phase = min(int(np.searchsorted(ends, goal_step, side="right")) + 1, max(len(ends), 1))
        out["phase"] = np.array(phase)
        return out

    goals = supervisor if supervisor is not None else \
        goals_for(scenario, p.goal_steps_per_control_step, p.phase_start)
    chosen = policy or EnsemblePolicy.from_control(scenario.control, belief)
    # Calibration and obstacle avoidance work on observed poses, so they apply here too.
    return extend(scenario, Setup(plant=plant, policy=chosen, goals=goals, eps=eps,
                                  belief=belief, report=report, snapshot=snapshot,
                                  parts=plant.part_poses))


def _target_row(pose: np.ndarray | None, targets: Targets, j: int,
                fitted: dict[int, np.ndarray] | None) -> list[float] | None:
    """Part j's target pose for drawing: its own target, or its group's slot (placed as
    the target says; ``fitted``, the targets fitted to the final poses, when it gives no
    placement)."""
    if pose is None:
        return None
    group = next((g for g in targets.groups if j in g.parts), None)
    if group is not None and group.centre is None:
        assert fitted is not None
        pose = fitted[j]
    return [float(v) for v in pose]


def _supervisor(scenario: Scenario, plant: PhysicsPlant, outlines: list[Any],
                targets: Targets, belief: Any, starts: Any) -> Supervisor | None:
    """The closed-loop goal source, if any goal phase runs closed loop (anchored
    segments, or a plan's checked phases)."""
    goal = scenario.goal
    if goal.shape != "trajectory" or not any(phase.closed_loop for phase in goal.phases):
        return None
    from ..assembly.supervisor import Supervisor  # closed-loop runs only: 10 ms of imports

    p = scenario.physics
    return Supervisor(goal.phases, np.array(goal.points, dtype=float),
                      p.goal_steps_per_control_step, plant.part_poses, plant.poses,
                      [np.asarray(o, dtype=float) for o in outlines], targets,
                      scenario.supervisor, belief, p.robot_radius, p.phase_start,
                      references=[float(pose[2]) for pose in starts])
