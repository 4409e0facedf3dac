"""Potential-field obstacle avoidance: the law, the hook, and whole runs that stay outside."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from assembly_sim import load, run
from assembly_sim.config.scenario import ScenarioError, loads
from assembly_sim.control.ensemble import EnsemblePolicy, Observation
from assembly_sim.core.commands import Turn
from assembly_sim.features.obstacles import ObstacleAvoidance, path_clearance, repulsion
from assembly_sim.goals.formations import formation_points

from ..conftest import SCENARIOS

OBSTACLES = SCENARIOS / "thesis" / "obstacles.toml"
CENTRES = np.array([[75.0, 120.0], [325.0, 120.0]])
RADII = np.array([50.0, 50.0])
QUIET = tuple(f"noise.alpha{i}=0" for i in range(1, 5))


def test_repulsion_matches_both_laws_and_vanishes_beyond_q_star():
    x, y, theta = np.array([0.0, 0.0]), np.array([-10.0, -40.0]), np.full(2, np.pi / 2)
    centre, radius = np.array([[0.0, 0.0]]), np.array([5.0])
    d = 5.0  # robot 0 is 5 from the rim and faces the centre: cos(phi) = 1
    eq = repulsion(x, y, theta, centre, radius, 20.0, 30.0, "equation")
    ap = repulsion(x, y, theta, centre, radius, 20.0, 30.0, "appendix")
    assert eq[0] == pytest.approx(0.5 * 20 * (1 / d - 1 / 30) ** 2)
    assert ap[0] == pytest.approx(20 * (20 / d - 20 / 30) ** 2)
    assert eq[1] == ap[1] == 0.0  # 35 from the rim > Q*


def test_repulsion_on_the_rim_is_infinite_with_the_sign_of_the_heading():
    centre, radius = np.array([[0.0, 0.0]]), np.array([1.0])
    r = repulsion(np.array([0.0, 0.0]), np.array([-1.0, -1.0]), np.array([1, -1]) * np.pi / 2,
                  centre, radius, 20.0, 30.0)
    assert np.isposinf(r[0]) and np.isneginf(r[1])


def test_hook_stops_a_robot_driving_into_an_obstacle():
    """One robot 2 units from the rim, heading at it, commanded 20: it must not enter."""
    hook = ObstacleAvoidance(np.array([[0.0, 0.0]]), np.array([50.0]), 20.0, 30.0)
    obs = Observation(np.array([0.0]), np.array([-52.0]), np.array([np.pi / 2]),
                      np.array([0.0]), np.array([30.0]))
    u = hook(obs, np.array(20.0), np.ones(1))
    assert -52.0 + float(u) <= -50.0
    # driving away is never held back
    assert float(hook(obs, np.array(-5.0), np.ones(1))) <= -5.0


def test_hook_nan_case_gives_zero_translation():
    """Two robots on two rims, pushed +inf and -inf at once: the MATLAB sets u = 0."""
    hook = ObstacleAvoidance(np.array([[0.0, 0.0], [100.0, 0.0]]), np.array([1.0, 1.0]), 20, 30)
    obs = Observation(np.array([0.0, 100.0]), np.array([-1.0, -1.0]),
                      np.array([np.pi / 2, -np.pi / 2]), np.zeros(2), np.zeros(2))
    assert float(hook(obs, np.array(0.5), np.zeros(2))) == 0.0


def test_policy_applies_the_hook_and_resaturates():
    hook = ObstacleAvoidance(np.array([[0.0, 0.0]]), np.array([50.0]), 20.0, 30.0)
    policy = EnsemblePolicy(np.ones(1), saturation=20.0, translation_hooks=(hook,))
    obs = Observation(np.array([0.0]), np.array([-52.0]), np.array([np.pi / 2]),
                      np.array([0.0]), np.array([100.0]))
    assert isinstance(policy.act(obs), Turn)
    assert float(policy.act(replace(obs, stage=1)).distance) <= 2.0


def test_path_clearance_sees_a_move_across_the_rim():
    gap = path_clearance(np.array([-20.0]), np.array([0.0]), np.array([20.0]), np.array([0.0]),
                         np.array([[0.0, 5.0]]), np.array([10.0]))
    assert gap[0] == pytest.approx(-5.0)  # both ends are outside, the middle is not


def test_bundled_scenario_would_cross_the_obstacles_on_straight_paths():
    s = load(OBSTACLES)
    start = formation_points(s.start, s.robots.count)
    goal = formation_points(s.goal, s.robots.count)
    straight = path_clearance(start[:, 0], start[:, 1], goal[:, 0], goal[:, 1], CENTRES, RADII)
    assert (straight < 0).sum() > 10
    assert s.robots.count == 120 and (s.avoidance.eta, s.avoidance.q_star) == (20.0, 30.0)


@pytest.mark.parametrize("noise", [0.0, 1e-6], ids=["noise-free", "noise=1e-6"])
def test_obstacle_runs_never_put_a_robot_inside(noise):
    over = ("robots.count=40", "steps=1500", *(f"noise.alpha{i}={noise}" for i in range(1, 5)))
    s = run(load(OBSTACLES, over)).summary
    assert 0.0 <= s["min_obstacle_clearance"] < 30.0  # the field was in play, nobody entered
    assert s["final_error"] < 0.8 * s["initial_error"]


def test_a_start_inside_an_obstacle_is_a_scenario_error():
    with pytest.raises(ScenarioError, match=r"inside obstacles\[0\]"):
        run(load(OBSTACLES, ("steps=1", "start.center=[75.0, 120.0]", *QUIET)))


def test_obstacle_keys_are_validated():
    with pytest.raises(ScenarioError, match=r"obstacles\[0\]\.radius"):
        loads('name = "x"\n[[obstacles]]\nx = 0\ny = 0\nradius = -1\n', "o.toml")
    with pytest.raises(ScenarioError, match="missing key 'obstacles\\[0\\].radius'"):
        loads('name = "x"\n[[obstacles]]\nx = 0\ny = 0\n', "o.toml")
    with pytest.raises(ScenarioError, match="avoidance.law"):
        loads('name = "x"\n[avoidance]\nlaw = "magic"\n', "o.toml")


def test_margin_widens_the_field_but_not_the_clearance():
    base = ("robots.count=40", "steps=300", *QUIET)
    plain = run(load(OBSTACLES, base)).summary
    wide = run(load(OBSTACLES, (*base, "avoidance.margin=5"))).summary
    assert wide["robots_final"] != plain["robots_final"]
    assert wide["min_obstacle_clearance"] > plain["min_obstacle_clearance"]


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 7])
def test_bundled_noisy_scenario_keeps_every_robot_outside(seed):
    """Seeds 1 and 7 dipped 0.3 units inside before the scenario got avoidance.margin = 2."""
    s = run(load(OBSTACLES, (f"seed={seed}",))).summary
    assert s["min_obstacle_clearance"] > 0.0
    assert s["final_error"] < 0.01 * s["initial_error"]


def test_summary_lists_the_obstacles_for_renderers():
    s = run(load(OBSTACLES, ("robots.count=10", "steps=2", *QUIET))).summary
    assert s["obstacles"] == [{"x": 75.0, "y": 120.0, "radius": 50.0},
                              {"x": 325.0, "y": 120.0, "radius": 50.0}]
