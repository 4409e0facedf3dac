"""Keys that do not work together are one-line errors at load time, never silently ignored."""

from __future__ import annotations

import pytest

from assembly_sim.config.scenario import Robots, ScenarioError, load

from ..conftest import SCENARIOS

HEXAGON = SCENARIOS / "assembly_hexagon.toml"
RI = SCENARIOS / "thesis" / "robotics_to_illinois.toml"
OBSTACLES = SCENARIOS / "thesis" / "obstacles.toml"


@pytest.mark.parametrize(
    ("path", "overrides", "words"),
    [
        (HEXAGON, ("noise.alpha1=0.1",), "use physics.impulse_noise"),
        (HEXAGON, ("control.horizon=10",), "control.horizon is not supported by engine 'physics'"),
        (HEXAGON, ('goal.shape="mean"', "goal.phases=[]"), "goal.shape = 'mean' is not supported"),
        (HEXAGON, ("robots.turning_radius=2",), "robots.turning_radius is not supported"),
        (HEXAGON, ("physics.box=[40.0, 0.0, -40.0, 80.0]",), "x_min < x_max"),
        (HEXAGON, ("physics.parts=[[90.0, 35.0, 0.0]]",), "outside physics.box"),
        (OBSTACLES, ("control.horizon=240", "steps=240"),
         "cannot be combined with obstacles"),
        (RI, ("control.horizon=240", "steps=240", "control.unidirectional=true"),
         "control.unidirectional"),
        (RI, ("control.horizon=240", "steps=100"), "shorter than control.horizon"),
        (RI, ("start.phases=[{until = 3, segments = []}]",), "start.phases"),
        (RI, ("noise.alpha1=inf",), "noise.alpha1 = inf is not allowed; expected a finite"),
        (RI, ("start.width=inf",), "start.width = inf"),
        (RI, ("start.center=[inf, 0.0]",), "start.center = inf"),
        (RI, ("steps=100000000000000",), "steps = 100000000000000 is out of range"),
        (HEXAGON, ("physics.translate_gain=1e300",), "physics.translate_gain"),
    ],
    ids=["physics-noise", "physics-horizon", "physics-mean-goal", "physics-turning-radius",
         "inverted-box", "part-outside-box", "horizon-obstacles", "horizon-unidirectional",
         "horizon-too-long", "start-phases", "inf-noise", "inf-width", "inf-centre",
         "huge-steps", "huge-gain"],
)
def test_combinations_that_cannot_run_are_rejected_at_load(path, overrides, words):
    with pytest.raises(ScenarioError, match=words.replace("[", r"\[")) as err:
        load(path, overrides)
    assert "\n" not in str(err.value)


@pytest.mark.parametrize(
    ("overrides", "words"),
    [(("physics.robot_radius=1.5",), "robots 0 and 1 overlap"),
     (("start.points=[[-39.9, 3.0], [-4.0, 3.0], [-2.0, 3.0], [0.0, 3.0], [2.0, 3.0], "
       "[4.0, 3.0]]",), "robot 0 at (-39.9, 3)")],
    ids=["overlap", "outside-box"],
)
def test_physics_robots_must_start_inside_the_box_and_apart(overrides, words):
    from assembly_sim import run

    with pytest.raises(ScenarioError, match=words.replace("(", r"\(").replace(")", r"\)")):
        run(load(HEXAGON, overrides))


def test_no_saturation_is_still_allowed():
    assert load(RI, ("control.saturation=inf",)).control.saturation == float("inf")


def test_a_single_robot_gets_the_nominal_eps():
    assert Robots(count=1, delta=0.5).epsilons().tolist() == [1.0]
    assert Robots(count=3, delta=0.5).epsilons().tolist() == [0.5, 1.0, 1.5]


def test_bad_out_dir_fails_before_the_run(cli, tmp_path):
    (tmp_path / "file").write_text("")
    proc = cli("run", "thesis/obstacles", "--out", tmp_path / "file" / "x")
    assert proc.returncode == 2 and "is a file, not a directory" in proc.stderr
    assert "Traceback" not in proc.stderr
    proc = cli("run", "thesis/obstacles", "--out", "/proc/no/such")
    assert proc.returncode == 2 and "cannot create it" in proc.stderr
