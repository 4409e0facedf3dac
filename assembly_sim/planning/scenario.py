"""The planner for a physics scenario: ``plan = "auto"`` in its ``[goal]``.

:func:`planned_scenario` turns a scenario whose goal says ``plan = "auto"`` into the same
scenario with the planned goal phases written in (``goal.shape = "trajectory"``, its
``points`` the robots' starts, its ``phases`` the plan), so everything downstream (the
open-loop trajectory, or the supervisor for anchored phases, the renderer's phase label)
sees an ordinary scenario; with ``plan = "closed"`` the same phases are checked phases
(:mod:`closed`), run by the closed-loop supervisor, which re-plans through the planner.
:func:`scenario_plan` gives the :class:`planner.Plan` itself.

Inputs come from the scenario (box, robot starts and radius, the eps the controller
believes, ``physics.translate_gain``) and from the caller, who resolves the parts: their
outlines (part frame, centroid at the origin), start poses and target poses (a group
target's slots already assigned to parts, as the physics engine's ``assembly.targets``
does). Parts whose targets touch form a group and are pushed together in the end.

Plans are cached per process by their inputs (not the seed nor the noise), so a sweep
over seeds plans once per worker; the same inputs always give the same plan.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..config.goalspec import GoalPhase
from ..config.scenario import Scenario
from ..core.errors import ScenarioError
from ..goals.formations import formation_points
from .closed import PlanReplanner, checked_phases
from .fragment import goal_phases
from .geometry import polygon_gap
from .planner import Part, Plan, Problem, Settings, plan_assembly
from .shapes import PartShape

__all__ = ["SETTLE_STEPS", "believed_eps", "groups_of", "plan_problem", "planned_scenario",
           "planner_settings", "scenario_plan", "target_poses"]

#: Control steps a planned run goes on after the plan's last phase (the parts at rest).
SETTLE_STEPS = 100
#: Targets closer than this [length] belong to one group (pushed together at the end).
GROUP_GAP = 0.5

#: plans by their inputs, each with the problem it was planned from (its part shapes hold
#: the push searches of that plan, for the closed loop's re-plans: planning.closed)
_CACHE: dict[str, tuple[Problem, Plan]] = {}
_CACHE_SIZE = 32


def believed_eps(scenario: Scenario) -> np.ndarray:
    """The eps the controller starts from (``calibration.initial``), shape (n,)."""
    eps = scenario.robots.epsilons()
    initial = scenario.calibration.initial
    if initial == "ones":
        return np.ones_like(eps)
    if isinstance(initial, tuple):
        return np.array(initial, dtype=float)
    return eps


def groups_of(shapes: Sequence[PartShape], targets: Sequence[np.ndarray | None]) -> list[int]:
    """Group index per part: parts whose target outlines come within ``GROUP_GAP`` of each
    other are one group (connected components, numbered in part order)."""
    k = len(shapes)
    group = list(range(k))

    def root(j: int) -> int:
        while group[j] != j:
            j = group[j]
        return j

    polys = [None if t is None else shapes[j].world(np.asarray(t, float))
             for j, t in enumerate(targets)]
    for a in range(k):
        for b in range(a + 1, k):
            pa, pb = polys[a], polys[b]
            if pa is not None and pb is not None and polygon_gap(pa, pb) <= GROUP_GAP:
                ra, rb = root(a), root(b)
                group[max(ra, rb)] = min(ra, rb)
    roots = [root(j) for j in range(k)]
    numbers = {r: i for i, r in enumerate(dict.fromkeys(roots))}
    return [numbers[r] for r in roots]


Targets = Mapping[int, Any] | Any


def target_poses(targets: Targets, starts: Sequence[Any]) -> dict[int, tuple[float, ...]]:
    """Target pose per part index: ``targets`` itself (a mapping), or what an
    ``assembly.targets.Targets`` gives for parts at ``starts`` (a group's slots assigned
    to the parts that fit them best)."""
    if isinstance(targets, Mapping):
        poses = targets
    else:
        poses = targets.poses(np.array(starts, dtype=float).reshape(-1, 3)) if targets else {}
    return {int(j): tuple(float(v) for v in pose) for j, pose in poses.items()}


def plan_problem(scenario: Scenario, outlines: Sequence[Any], starts: Sequence[Any],
                 targets: Targets) -> Problem:
    """The planner's :class:`planner.Problem` for a physics scenario.

    Parameters
    ----------
    outlines : each part's convex outline (v, 2) in its frame, centroid at the origin.
    starts : each part's start pose ``[x, y, angle]``.
    targets : target pose per part index (parts without one stay where they are), or the
        engine's ``assembly.targets.Targets``.
    """
    targets = target_poses(targets, starts)
    if not targets:
        raise ScenarioError('goal.plan = "auto" needs targets: give [[parts]] a target or '
                            "add a [[targets]] group")
    shapes: dict[tuple[tuple[float, float], ...], PartShape] = {}
    parts_shapes = []
    for outline in outlines:
        key = tuple((float(x), float(y)) for x, y in outline)
        if key not in shapes:  # one shape object per outline: its push searches are shared
            shapes[key] = PartShape(np.array(key, dtype=float))
        parts_shapes.append(shapes[key])
    poses = [tuple(float(v) for v in s) for s in starts]
    goal = [None if targets.get(j) is None else tuple(float(v) for v in targets[j])
            for j in range(len(poses))]
    groups = groups_of(parts_shapes, [None if g is None else np.array(g) for g in goal])
    parts = tuple(Part(parts_shapes[j], poses[j], goal[j], groups[j])  # type: ignore[arg-type]
                  for j in range(len(poses)))
    n = scenario.robots.count
    robots = formation_points(scenario.start, n)
    p = scenario.physics
    return Problem(box=tuple(float(v) for v in p.box),  # type: ignore[arg-type]
                   parts=parts, robots=np.asarray(robots, float), eps=believed_eps(scenario),
                   robot_radius=float(p.robot_radius), gain=float(p.translate_gain),
                   settings=planner_settings(scenario))


def planner_settings(scenario: Scenario) -> Settings:
    """The planner's settings for ``scenario``: the defaults, with the closed loop's
    checkpoint tolerances (``supervisor.turned_tol`` ... ``supervisor.part_angle_tol_deg``,
    defaults the planner's own). The checks and the planner share them, so a re-plan
    corrects what its checkpoint found: a turned part off by more than ``turned_tol`` is
    moved back to its turning place before it turns again, and a part more than
    ``part_tol`` (or ``part_angle_tol_deg``) off its staging pose is brought in again,
    one within both is left staged."""
    sup = scenario.supervisor
    return dataclasses.replace(Settings(), stray_tol=float(sup.turned_tol),
                               stray_deg=float(sup.turned_angle_tol_deg),
                               staged_tol=float(sup.part_tol),
                               staged_deg=float(sup.part_angle_tol_deg))


def _key(problem: Problem) -> str:
    """The plan's inputs as text (exact floats): equal texts plan equally."""
    parts = [(tuple(map(tuple, p.shape.hull.tolist())), p.start, p.target, p.group)
             for p in problem.parts]
    return repr((problem.box, parts, problem.robots.tolist(), problem.eps.tolist(),
                 problem.robot_radius, problem.gain, problem.settings))


def scenario_plan(scenario: Scenario, outlines: Sequence[Any], starts: Sequence[Any],
                  targets: Targets) -> Plan:
    """The plan for a physics scenario (cached per process by its inputs)."""
    return _planned(plan_problem(scenario, outlines, starts, targets))[1]


def _planned(problem: Problem) -> tuple[Problem, Plan]:
    """The problem the cached plan for ``problem``'s inputs was planned from, and the plan."""
    key = _key(problem)
    if key not in _CACHE:
        if len(_CACHE) >= _CACHE_SIZE:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = (problem, plan_assembly(problem))
    return _CACHE[key]


def planned_scenario(scenario: Scenario, outlines: Sequence[Any], starts: Sequence[Any],
                     targets: Targets, steps: str = "check") -> Scenario:
    """``scenario`` with its planned goal: ``shape = "trajectory"``, ``points`` and
    ``phases`` from the plan, ``goal.plan`` cleared.

    ``steps = "check"``: a scenario shorter than the plan plus :data:`SETTLE_STEPS` is a
    one-line error naming the steps it needs; ``"fit"``: ``steps`` becomes at least that.
    """
    problem, plan = _planned(plan_problem(scenario, outlines, starts, targets))
    per = scenario.physics.goal_steps_per_control_step
    need = plan.steps + SETTLE_STEPS
    if steps == "check" and scenario.steps < need:
        raise ScenarioError(f'steps = {scenario.steps} is shorter than the plan of goal.plan = '
                            f'"auto" ({plan.steps} control steps): set steps >= {need}')
    phases = goal_phases(plan, per)
    changes: dict[str, Any] = {
        "goal.shape": "trajectory",
        "goal.points": [list(p) for p in plan.start.tolist()],
        "goal.phases": [_phase_table(p) for p in phases],
        "goal.plan": "none",
    }
    if steps == "fit":
        changes["steps"] = max(scenario.steps, need)
    out = scenario.with_changes(changes)
    if scenario.goal.plan != "closed":
        return out
    # closed loop: the same phases, checked against the plan and re-planned by the
    # supervisor (planning.closed); they are objects, not scenario text, so they are put
    # in after the scenario's checks, which they passed as the open-loop phases; the
    # re-planner starts from the plan's own problem (equal inputs), whose push searches
    # are done
    checked = checked_phases(plan, per, PlanReplanner(problem, plan, per))
    return dataclasses.replace(out, goal=dataclasses.replace(out.goal, phases=checked))


def _phase_table(phase: GoalPhase) -> dict[str, Any]:
    """A goal phase as the table the scenario parser reads."""
    segments: list[dict[str, Any]] = []
    for seg in phase.segments:
        if seg.hold:
            segments.append({"hold": True})
        elif seg.move_to is not None:
            segments.append({"move_to": list(seg.move_to)})
        elif seg.arc is not None:
            a = seg.arc
            segments.append({"arc": {"centre": list(a.centre), "radius": a.radius,
                                     "start_deg": a.start_deg, "sweep_deg": a.sweep_deg},
                             **({} if seg.start is None else {"start": list(seg.start)})})
        elif seg.anchor is not None:
            anchor = seg.anchor
            segments.append({"anchor": {"part": anchor.part, "point": list(anchor.point),
                                        **({"push": True} if anchor.push else
                                           {"standoff": anchor.standoff})}})
        else:
            segments.append({"polyline": [list(p) for p in seg.polyline]})
    table: dict[str, Any] = {"until": phase.until, "segments": segments}
    if phase.routes:
        table["routes"] = [{"part": r.part, "poses": [list(p) for p in r.poses]}
                           for r in phase.routes]
    if phase.settle:
        table["settle"] = True
    return table
