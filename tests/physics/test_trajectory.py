"""Phased goal plans as data, and the thesis' assembly plan (Assemble's constructor)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from assembly_sim.config.scenario import load
from assembly_sim.goals.trajectory import Arc, GoalPlan, Hold, MoveBy, MoveTo, Phase
from assembly_sim.physics.engine import build_physics

from ..conftest import SCENARIOS

# -- the thesis demo, from Assemble's constructor: the reference the TOML plan is checked against

_OUTER_SWEEP = 180.0 / 2.1  # pi / 2.1 in degrees: outer robots 0 and 5
_PHASE4_INNER = 180.0 / 2.5  # pi / 2.5: robots 1 and 4


def thesis_assembly_plan(n: int = 6) -> GoalPlan:
    """The four phases of ``Assemble``'s constructor over 5000 goal steps.

    1. ``[0, 300)``: from ``(0, 3 + 3 i)`` drive left to ``x = -35``;
    2. ``[300, 800)``: spread beside the parts to ``y = 32 + 6 i + (i // 2) 3``;
    3. ``[800, 3000)``: push right by 25;
    4. ``[3000, 4500)``: robots 0 and 5 swing on radius-18 arcs over pi/2.1, robots 1 and
       4 on radius-12 arcs over pi/2.5 (their centres 18 and 11 above / below the start,
       so robot 1's and 4's arcs start 1 unit off their previous goal, as in the
       original), robots 2 and 3 push on by +8; robots 4 and 5 mirror 0 and 1 in y;
    5. hold until step 5000.

    One deviation: the original starts each phase from the goal at step ``until - 1``
    (``s`` never reaches 1), here from the segment's end point; the two differ by
    35/300 = 0.12 in x at step 299 and by 25/2200 = 0.011 at step 2999.
    """
    if n != 6:
        raise ValueError("the thesis plan is written for 6 robots")
    start = tuple((0.0, 3.0 + 3.0 * i) for i in range(n))
    phase1 = Phase(300, tuple(MoveTo((-35.0, 3.0 + 3.0 * i)) for i in range(n)))
    phase2 = Phase(800, tuple(MoveTo((-35.0, 32.0 + 6.0 * i + (i // 2) * 3.0)) for i in range(n)))
    phase3 = Phase(3000, tuple(MoveBy((25.0, 0.0)) for _ in range(n)))
    phase4 = Phase(
        4500,
        (
            Arc((0.0, 18.0), 18.0, -90.0, _OUTER_SWEEP),
            Arc((0.0, 11.0), 12.0, -90.0, _PHASE4_INNER),
            MoveBy((8.0, 0.0)),
            MoveBy((8.0, 0.0)),
            Arc((0.0, -11.0), 12.0, 90.0, -_PHASE4_INNER),
            Arc((0.0, -18.0), 18.0, 90.0, -_OUTER_SWEEP),
        ),
    )
    return GoalPlan(start, (phase1, phase2, phase3, phase4), 5000)



GOALS = thesis_assembly_plan().evaluate()


def test_the_bundled_scenario_is_the_thesis_plan() -> None:
    """The [[goal.phases]] data of assembly_hexagon.toml are Assemble's goal loops."""
    scenario = load(SCENARIOS / "assembly_hexagon.toml")
    goals = build_physics(scenario, np.random.default_rng(0)).goals
    steps = scenario.steps
    from_toml = np.array([goals.at(k) for k in range(steps + 1)])
    reference = GOALS[np.minimum(2 * np.arange(steps + 1), len(GOALS) - 1)]
    np.testing.assert_allclose(from_toml, reference, atol=1e-9)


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
