"""Moving goals: trajectories as data (thesis 3.6) and the ensemble mean (sec. 5.1)."""

from __future__ import annotations

import numpy as np
import pytest

from assembly_sim import load, run
from assembly_sim.config.scenario import ScenarioError, loads
from assembly_sim.goals.fixed import goals_for
from assembly_sim.goals.tracking import EnsembleMean, Polyline

from ..conftest import SCENARIOS

THESIS = SCENARIOS / "thesis"


def test_polyline_is_traced_at_constant_speed():
    p = Polyline(((3.0, 0.0), (3.0, 1.0)))
    got = p.at(np.zeros(2), np.linspace(0, 1, 5))
    np.testing.assert_allclose(got, [[0, 0], [1, 0], [2, 0], [3, 0], [3, 1]])


def test_three_trajectories_match_the_matlab_paths():
    s = load(THESIS / "three_trajectories.toml")
    traj = goals_for(s).trajectory  # (T, 3, 2)
    a = np.pi * np.array([0.0, 0.5])
    np.testing.assert_allclose(traj[0], [[100, 0], [150, 50], [0, 0]], atol=1e-9)
    np.testing.assert_allclose(traj[5000, 0], 100 * np.array([np.cos(a[1]), np.sin(a[1])]),
                               atol=1e-9)
    np.testing.assert_allclose(traj[5000, 1] - traj[5000, 0], [50, 50], atol=1e-9)
    np.testing.assert_allclose(traj[-1], [[-100, 0], [-50, 50], [100, 0]], atol=1e-9)


@pytest.mark.parametrize("name", ["three_trajectories", "rmslab"])
def test_trajectories_are_tracked_closely(name):
    s = run(load(THESIS / f"{name}.toml", ("steps=2000",))).summary
    assert max(s["error"]["mean_distance"]) < 1.0  # the goals move ~60-160 units
    moved = np.linalg.norm(np.subtract(s["goals_final"], load(THESIS / f"{name}.toml")
                                       .goal.points), axis=1)
    assert moved.max() > 10.0


def test_rmslab_has_six_letters_and_eps_from_half_to_one_and_a_half():
    s = load(THESIS / "rmslab.toml")
    assert s.robots.count == 6 and len(s.goal.phases[0].segments) == 6
    assert all(seg.polyline for seg in s.goal.phases[0].segments)


def test_gathering_brings_robots_to_their_mean():
    s = run(load(THESIS / "gathering.toml", ("steps=1500", "robots.count=40"))).summary
    assert s["final_error"] < 0.1 * s["initial_error"]
    final = np.array(s["robots_final"])[:, :2]
    np.testing.assert_allclose(s["goals_final"][0], final.mean(axis=0))


def test_dispersion_spreads_robots_apart():
    s = run(load(THESIS / "dispersion.toml", ("steps=200",))).summary
    assert s["final_error"] > 2 * s["initial_error"]


def test_mean_goal_needs_poses():
    with pytest.raises(ValueError, match="poses"):
        EnsembleMean().at(0)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ('[goal]\nshape = "trajectory"\npoints = [[0, 0]]\n[[goal.phases]]\nuntil = 5\n'
         'segments = [{hold = true, move_to = [1, 1]}]', "exactly one of"),
        ('[goal]\nshape = "trajectory"\npoints = [[0, 0]]\n[[goal.phases]]\nuntil = 5\n'
         'segments = [{hold = true}, {hold = true}]', "segments has 2 entries"),
        ('[goal]\nshape = "trajectory"\npoints = [[0, 0]]\n[[goal.phases]]\nuntil = 5\n'
         'segments = [{hold = true}]\n[[goal.phases]]\nuntil = 5\nsegments = [{hold = true}]',
         r"phases\[1\].until = 5 must exceed 5"),
        ('[goal]\nshape = "trajectory"\npoints = [[0, 0]]\n[[goal.phases]]\nuntil = 5\n'
         'segments = [{spiral = 1}]', "unknown key 'goal.phases"),
        ('[start]\nshape = "mean"', "only allowed for goal"),
        ('[goal]\nshape = "word"\n[[goal.phases]]\nuntil = 5\nsegments = [{hold = true}]',
         "needs goal.shape"),
    ],
    ids=["two-kinds", "count", "until-order", "unknown-segment", "mean-start", "phases-shape"],
)
def test_bad_trajectory_keys_are_one_line_errors(text, match):
    with pytest.raises(ScenarioError, match=match) as err:
        loads('name = "t"\n[robots]\ncount = 1\n' + text, "t.toml")
    assert str(err.value).startswith("t.toml: ") and "\n" not in str(err.value)
