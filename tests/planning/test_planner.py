"""The planner on the demo's start: its plan is complete, collision-free, timed by eps."""

from __future__ import annotations

import math

import numpy as np
import pytest

from assembly_sim.config.geometry import DIAMOND
from assembly_sim.core.errors import ScenarioError
from assembly_sim.planning.geometry import polygon_distance
from assembly_sim.planning.planner import Part, Problem, plan_assembly
from assembly_sim.planning.shapes import PartShape
from assembly_sim.planning.timeline import ArcMove, PathMove

H = 5.0 / math.sqrt(3.0)
EPS = np.array([0.5833333333333334, 0.75, 0.9166666666666666, 1.0833333333333333,
                1.2499999999999998, 1.4166666666666667])
ROBOTS = np.array([[-6.0 + 2 * i, 3.0] for i in range(6)])
DIAMOND_SHAPE = PartShape(np.array(DIAMOND))


def hexagon_targets(cx: float, cy: float) -> list[tuple[float, float, float]]:
    out = []
    for phi in (300.0, 180.0, 60.0):
        a = math.radians(phi)
        out.append((cx + H * math.cos(a), cy + H * math.sin(a), a + math.pi / 2))
    return out


def demo_problem(eps: np.ndarray = EPS) -> Problem:
    starts = [(-30.0, 35.0 + 15.0 * i, -math.pi / 2) for i in range(3)]
    parts = tuple(Part(DIAMOND_SHAPE, s, t) for s, t in zip(starts, hexagon_targets(2.5, 50.0),
                                                             strict=True))
    return Problem((-40.0, 0.0, 40.0, 80.0), parts, ROBOTS, eps, 0.6, 0.8)


@pytest.fixture(scope="module")
def plan():
    return plan_assembly(demo_problem())


def goal_samples(start: np.ndarray, move) -> np.ndarray:
    """Points along one move, every 0.1 length units."""
    if isinstance(move, PathMove):
        pts = np.vstack([start[None], np.array(move.points)])
        out = [start[None]]
        for a, b in zip(pts[:-1], pts[1:], strict=True):
            t = np.linspace(0.0, 1.0, max(2, int(np.hypot(*(b - a)) / 0.1) + 1))
            out.append(a + t[:, None] * (b - a))
        return np.vstack(out)
    if isinstance(move, ArcMove):
        a = np.radians(move.start_deg + np.linspace(0.0, move.sweep_deg, 50))
        return np.array(move.centre) + move.radius * np.stack([np.cos(a), np.sin(a)], -1)
    return start[None]


def test_plan_is_deterministic_and_complete(plan):
    again = plan_assembly(demo_problem())
    assert again.steps == plan.steps and len(again.phases) == len(plan.phases)
    for a, b in zip(again.phases, plan.phases, strict=True):
        assert a.moves == b.moves and a.steps == b.steps and a.label == b.label
    assert all(len(p.moves) == 6 for p in plan.phases)
    # every part ends the plan at its target, every turn modulo the diamond's symmetry
    assert np.allclose(plan.phases[-1].parts, plan.targets)
    turns = plan.targets[:, 2] - np.array([-math.pi / 2] * 3)
    assert np.all(np.abs(turns) <= math.pi / 2 + 1e-9)


def test_teams_pair_robots_of_similar_eps(plan):
    assert sorted(plan.teams) == [(0, 1), (2, 3), (4, 5)]  # EPS is sorted


def test_robots_travel_clear_of_every_part(plan):
    """While robots travel (not pushing), their goals keep a robot radius plus a margin
    away from every part at its planned pose."""
    goal = plan.start.copy()
    for phase in plan.phases:
        travelling = phase.label.startswith(("approach", "wait"))
        for i, move in enumerate(phase.moves):
            pts = goal_samples(goal[i], move)
            if travelling:
                for k in range(3):
                    poly = DIAMOND_SHAPE.world(phase.parts[k])
                    gap = min(polygon_distance(p, poly) for p in pts[::5])
                    assert gap >= 0.6 + 0.5, (phase.label, i, k, gap)
            if isinstance(move, PathMove | ArcMove):
                goal[i] = move.end


def test_slower_ensembles_get_longer_phases(plan):
    """Goal speeds are set by eps: halving every eps at least doubles the pushes' length."""
    slow = plan_assembly(demo_problem(EPS * 0.5))
    push = sum(p.steps for p in plan.phases if p.label.startswith("push"))
    push_slow = sum(p.steps for p in slow.phases if p.label.startswith("push"))
    assert push_slow >= 1.9 * push


def test_pushers_of_one_part_move_together(plan):
    """In a push, both robots' goals keep their relative position (rigid, one speed)."""
    goal = plan.start.copy()
    checked = 0
    for phase in plan.phases:
        if phase.label.startswith("push part") and "(hold)" not in phase.label:
            movers = [i for i, m in enumerate(phase.moves) if isinstance(m, PathMove)]
            a, b = movers
            before = goal[a] - goal[b]
            after = phase.moves[a].end - phase.moves[b].end
            assert np.allclose(before, after, atol=1e-3)
            checked += 1
        for i, move in enumerate(phase.moves):
            if isinstance(move, PathMove | ArcMove):
                goal[i] = move.end
    assert checked >= 3


def test_too_few_robots_is_a_one_line_error():
    problem = demo_problem()
    few = Problem(problem.box, problem.parts, ROBOTS[:4], EPS[:4], 0.6, 0.8)
    with pytest.raises(ScenarioError, match="two robots per part"):
        plan_assembly(few)
