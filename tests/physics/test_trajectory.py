"""Phased goal plans as data, and the thesis' assembly plan (Assemble's constructor)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from assembly_sim.config.scenario import load
from assembly_sim.goals.trajectory import Arc, GoalPlan, Hold, Jump, MoveBy, MoveTo, Phase
from assembly_sim.physics.engine import build_physics

from ..conftest import SCENARIOS

# -- the reference: Assemble's constructor, its C++ goal loops transcribed loop for loop

TIMESTEPS = 5000
PHASES = (300, 800, 3000, 4500)


def thesis_goals(n: int = 6) -> np.ndarray:
    """``robGoals`` as the C++ loops fill it, shape (TIMESTEPS, n, 2).

    Every phase starts from the goal at step ``phase - 1``; phase 2 sets x = -35 outright.
    The listing's two typos are read as meant: robot 1's ``robGoals[i][0][i]`` is ``[j]``,
    robot 4's ``ss`` is ``s``. (Also in tools/box2d_hexagon.py, the benchmark's port.)
    """
    p1, p2, p3, p4 = PHASES
    g = np.zeros((TIMESTEPS, n, 2))
    for j in range(TIMESTEPS):
        for i in range(n):
            if j < p1:
                s = j / p1
                g[j, i] = (s * -35.0, 3.0 + 3.0 * i)
            elif j < p2:
                s = (j - p1) / (p2 - p1)
                g[j, i] = (-35.0, (1 - s) * g[p1 - 1, i, 1] + s * (32 + 6 * i + (i // 2) * 3))
            elif j < p3:
                s = (j - p2) / (p3 - p2)
                g[j, i] = (g[p2 - 1, i, 0] + s * 25.0, g[p2 - 1, i, 1])
            elif j < p4:
                s = (j - p3) / (p4 - p3)
                x0, y0 = g[p3 - 1, i]
                if i == 0:
                    g[j, i] = (x0 + 18 * math.cos(-math.pi / 2 + s * math.pi / 2.1),
                               y0 + 18 * math.sin(-math.pi / 2 + s * math.pi / 2.1) + 18)
                elif i == 1:
                    g[j, i] = (x0 + 12 * math.cos(-math.pi / 2 + s * math.pi / 2.5),
                               y0 + 12 * math.sin(-math.pi / 2 + s * math.pi / 2.5) + 11)
                elif i in (2, 3):
                    g[j, i] = (x0 + s * 8, y0)
                elif i == 4:
                    g[j, i] = (x0 + 12 * math.cos(-math.pi / 2 + s * math.pi / 2.5),
                               y0 - 12 * math.sin(-math.pi / 2 + s * math.pi / 2.5) - 11)
                else:
                    g[j, i] = (x0 + 18 * math.cos(-math.pi / 2 + s * math.pi / 2.1),
                               y0 - 18 * math.sin(-math.pi / 2 + s * math.pi / 2.1) - 18)
            else:
                g[j, i] = g[j - 1, i]
    return g


GOALS = thesis_goals()
SCENARIO = SCENARIOS / "assembly_hexagon.toml"


def control_step_goals(scenario) -> np.ndarray:
    """The goal of every control step 0..steps as the physics engine builds it."""
    goals = build_physics(scenario, np.random.default_rng(0)).goals
    return np.array([goals.at(k) for k in range(scenario.steps + 1)])


def test_the_bundled_plan_is_the_cpp_loops_literally() -> None:
    """[[goal.phases]] of assembly_hexagon.toml with physics.phase_start = "last_goal"."""
    scenario = load(SCENARIO)
    assert scenario.physics.phase_start == "last_goal"
    reference = GOALS[np.minimum(2 * np.arange(scenario.steps + 1), len(GOALS) - 1)]
    np.testing.assert_allclose(control_step_goals(scenario), reference, rtol=0, atol=1e-12)


def test_segment_end_starts_are_off_by_a_tenth_from_goal_step_800() -> None:
    """The old rule (each phase from the previous segment's end) leaves the C++ plan where
    phase 2's s never reaches 1: (68 - 18) / 500 = 0.10 for robot 5; identical before."""
    scenario = load(SCENARIO, {"physics.phase_start": "segment_end"})
    goal_step = 2 * np.arange(scenario.steps + 1)
    reference = GOALS[np.minimum(goal_step, len(GOALS) - 1)]
    off = np.abs(control_step_goals(scenario) - reference).max(axis=(1, 2))
    assert off[goal_step < 800].max() < 1e-12
    np.testing.assert_allclose(off[(goal_step >= 800) & (goal_step < 3000)], 0.10, atol=1e-9)
    assert off[goal_step >= 800].min() > 0.08


def test_shape_and_start() -> None:
    assert GOALS.shape == (5000, 6, 2)
    np.testing.assert_allclose(GOALS[0], [[0.0, 3.0 + 3.0 * i] for i in range(6)])


def test_phase_ends_of_the_cpp_loops() -> None:
    i = np.arange(6)
    # phase 1 drives left towards -35 (s = j / 300 never reaches 1), phase 2 jumps there
    np.testing.assert_allclose(GOALS[150, :, 0], -17.5)
    np.testing.assert_allclose(GOALS[299, :, 0], -35.0 * 299 / 300)
    np.testing.assert_allclose(GOALS[300], np.stack([np.full(6, -35.0), 3.0 + 3.0 * i], -1))
    # phase 2 spreads beside the parts towards y = 32 + 6 i + (i // 2) 3
    y2 = 32.0 + 6.0 * i + (i // 2) * 3.0
    np.testing.assert_allclose(y2, [32, 38, 47, 53, 62, 68])
    np.testing.assert_allclose(GOALS[799, :, 1], y2 + (3.0 + 3.0 * i - y2) / 500)
    np.testing.assert_allclose(GOALS[800], GOALS[799])
    # phase 3 pushes right by 25 from there
    np.testing.assert_allclose(GOALS[2999, :, 0], -35.0 + 25.0 * 2199 / 2200)


def test_phase_four_arcs_and_pushes() -> None:
    start, end = GOALS[2999], GOALS[4500]
    s = 1499 / 1500
    a_out = -math.pi / 2 + s * math.pi / 2.1
    a_in = -math.pi / 2 + s * math.pi / 2.5
    expected = start + [
        (18 * math.cos(a_out), 18 * math.sin(a_out) + 18),
        (12 * math.cos(a_in), 12 * math.sin(a_in) + 11),
        (8 * s, 0.0),
        (8 * s, 0.0),
        (12 * math.cos(a_in), -12 * math.sin(a_in) - 11),
        (18 * math.cos(a_out), -18 * math.sin(a_out) - 18),
    ]
    np.testing.assert_allclose(end, expected, atol=1e-12)
    # robot 1's arc starts 1 unit below its previous goal, as in the original (11 vs 12)
    assert GOALS[3000, 1, 1] == pytest.approx(start[1, 1] - 1.0)
    # after phase 4 the goals hold the goal of step 4499
    np.testing.assert_array_equal(GOALS[4999], GOALS[4499])


def test_last_goal_starts_and_jumps() -> None:
    phases = (Phase(4, (MoveBy((4.0, 0.0)),)), Phase(6, (MoveBy((0.0, 2.0)),)))
    literal = GoalPlan(((0.0, 0.0),), phases, 8, "last_goal").evaluate()[:, 0]
    # phase 2 starts from (3, 0), the goal at step 3, and the tail holds step 5's goal
    np.testing.assert_allclose(literal[3:], [[3, 0], [3, 0], [3, 1], [3, 1], [3, 1]])
    jump = (Phase(4, (MoveBy((4.0, 0.0)),)), Phase(6, (Jump((9.0, 9.0), MoveBy((0.0, 2.0))),)))
    jumped = GoalPlan(((0.0, 0.0),), jump, 6).evaluate()[:, 0]
    np.testing.assert_allclose(jumped[4:], [[9, 9], [9, 10]])
    with pytest.raises(ValueError, match="phase_start"):
        GoalPlan(((0.0, 0.0),), phases, 8, "first")


def test_segments() -> None:
    start = np.array([1.0, 2.0])
    s = np.array([0.0, 0.5, 1.0])
    np.testing.assert_allclose(MoveTo((3.0, 2.0)).at(start, s), [[1, 2], [2, 2], [3, 2]])
    np.testing.assert_allclose(MoveBy((0.0, -2.0)).at(start, s), [[1, 2], [1, 1], [1, 0]])
    np.testing.assert_allclose(Hold().at(start, s), [[1, 2]] * 3)
    arc = Arc((0.0, 1.0), 1.0, -90.0, 180.0).at(start, s)
    np.testing.assert_allclose(arc, [[1, 2], [2, 3], [1, 4]], atol=1e-12)


@pytest.mark.parametrize(
    "phases",
    [
        (Phase(5, (Hold(),)), Phase(5, (Hold(),))),
        (Phase(3, (Hold(), Hold())),),
        (Phase(20, (Hold(),)),),
    ],
    ids=["not-increasing", "wrong-count", "past-the-end"],
)
def test_bad_plans_are_rejected(phases) -> None:
    with pytest.raises(ValueError, match="phase"):
        GoalPlan(((0.0, 0.0),), phases, 10)
