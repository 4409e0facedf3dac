"""Phased goal plans as data, and the thesis' assembly plan (Assemble's constructor)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from assembly_sim.trajectory import (
    Arc,
    GoalPlan,
    Hold,
    MoveBy,
    MoveTo,
    Phase,
    goal_index,
    plan_from_dict,
    thesis_assembly_plan,
)

GOALS = thesis_assembly_plan().evaluate()


def test_shape_and_start() -> None:
    assert GOALS.shape == (5000, 6, 2)
    np.testing.assert_allclose(GOALS[0], [[0.0, 3.0 + 3.0 * i] for i in range(6)])


def test_phase_ends_match_the_original_loops() -> None:
    i = np.arange(6)
    # phase 1 drives left to -35 (s = j / 300)
    np.testing.assert_allclose(GOALS[150, :, 0], -17.5)
    np.testing.assert_allclose(GOALS[300], np.stack([np.full(6, -35.0), 3.0 + 3.0 * i], -1))
    # phase 2 spreads beside the parts: y = 32 + 6 i + (i // 2) 3
    y2 = 32.0 + 6.0 * i + (i // 2) * 3.0
    np.testing.assert_allclose(y2, [32, 38, 47, 53, 62, 68])
    np.testing.assert_allclose(GOALS[800], np.stack([np.full(6, -35.0), y2], -1))
    # phase 3 pushes right by 25
    np.testing.assert_allclose(GOALS[3000 - 1, :, 0], -10.0 - 25.0 / 2200, atol=1e-12)
    np.testing.assert_allclose(GOALS[3000 - 1, :, 1], y2)


def test_phase_four_arcs_and_pushes() -> None:
    end = GOALS[4500]
    sweep_outer, sweep_inner = math.pi / 2.1, math.pi / 2.5
    a_out, a_in = -math.pi / 2 + sweep_outer, -math.pi / 2 + sweep_inner
    expected = [
        (-10.0 + 18 * math.cos(a_out), 32.0 + 18 * math.sin(a_out) + 18),
        (-10.0 + 12 * math.cos(a_in), 38.0 + 12 * math.sin(a_in) + 11),
        (-2.0, 47.0),
        (-2.0, 53.0),
        (-10.0 + 12 * math.cos(a_in), 62.0 - 12 * math.sin(a_in) - 11),
        (-10.0 + 18 * math.cos(a_out), 68.0 - 18 * math.sin(a_out) - 18),
    ]
    np.testing.assert_allclose(end, expected, atol=1e-9)
    # robots 4 and 5 mirror 1 and 0 about y = 50 all through phase 4
    np.testing.assert_allclose(GOALS[3000:, 5, 1], 100.0 - GOALS[3000:, 0, 1], atol=1e-9)
    np.testing.assert_allclose(GOALS[3000:, 4, 1], 100.0 - GOALS[3000:, 1, 1], atol=1e-9)
    np.testing.assert_allclose(GOALS[3000:, 5, 0], GOALS[3000:, 0, 0])
    # robot 1's arc starts 1 unit below its previous goal, as in the original (11 vs 12)
    assert GOALS[3000, 1, 1] == pytest.approx(37.0)
    # after phase 4 the goals hold
    np.testing.assert_array_equal(GOALS[4999], GOALS[4500])


def test_goal_index_advances_twice_per_control_step() -> None:
    assert [goal_index(k, 5000) for k in (0, 1, 2498, 2499, 3000)] == [2, 4, 4998, 4999, 4999]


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


def test_plan_from_dict_reads_every_segment_kind() -> None:
    data = {
        "steps": 8,
        "start": [[0.0, 0.0], [1.0, 1.0]],
        "phases": [
            {"until": 4, "segments": [{"move_to": [4.0, 0.0]}, {"hold": True}]},
            {
                "until": 8,
                "segments": [
                    {
                        "arc": {
                            "centre": [0.0, 1.0],
                            "radius": 1.0,
                            "start_deg": -90.0,
                            "sweep_deg": 90.0,
                        }
                    },
                    {"move_by": [0.0, 4.0]},
                ],
            },
        ],
    }
    plan = plan_from_dict(data)
    goals = plan.evaluate()
    assert goals.shape == (8, 2, 2)
    np.testing.assert_allclose(goals[4], [[4.0, 0.0], [1.0, 1.0]])
    with pytest.raises(ValueError, match="unknown"):
        plan_from_dict({**data, "stpes": 3})
    with pytest.raises(ValueError, match="exactly one"):
        plan_from_dict(
            {**data, "phases": [{"until": 4, "segments": [{"move_to": [0, 0], "hold": True}] * 2}]}
        )
