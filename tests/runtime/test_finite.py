"""A run that diverges fails (RunError, exit 3) naming the step and the robot or part."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import assembly_sim as a
from assembly_sim.core.commands import Turn
from assembly_sim.core.errors import RunError
from assembly_sim.runtime.loop import MAX_POSITION, check_finite

DIVERGING = ("thesis/robotics_to_illinois",
             ("robots.count=10", "noise.alpha3=100", "control.saturation=inf", "steps=2000"))


def test_check_finite_names_the_first_bad_robot():
    x, y, theta = np.zeros(5), np.zeros(5), np.zeros(5)
    check_finite(7, x, y, theta)
    x[3] = np.nan
    x[4] = np.inf
    with pytest.raises(RunError, match=r"^step 7: robot 3 pose is not finite \(x = nan"):
        check_finite(7, x, y, theta)


def test_check_finite_on_a_batch_names_the_ensemble():
    x, y, theta = np.zeros((3, 4)), np.zeros((3, 4)), np.zeros((3, 4))
    theta[1, 2] = -np.inf
    with pytest.raises(RunError, match="robot 2 of ensemble 1 pose is not finite"):
        check_finite(1, x, y, theta)


def test_a_finite_but_runaway_pose_counts_as_diverged():
    x = np.array([0.0, 2 * MAX_POSITION])
    with pytest.raises(RunError, match="robot 1 pose is beyond"):
        check_finite(3, x, np.zeros(2), np.zeros(2))


def test_a_diverging_run_raises_run_error_and_no_runtime_warning():
    s = a.load(*DIVERGING)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        with pytest.raises(RunError) as info:
            a.run(s)
    message = str(info.value)
    assert message.startswith("step ") and "diverged" in message
    assert "\n" not in message


def test_stepping_a_diverging_run_names_the_robot():
    s = a.load(*DIVERGING)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        with pytest.raises(RunError, match=r"^step \d+: robot \d+ pose is (not finite|beyond)"):
            with a.Run(s) as run:
                for _ in run:
                    pass


def test_the_cli_exits_3_with_one_line(cli):
    name, overrides = DIVERGING
    sets = [arg for o in overrides for arg in ("--set", o)]
    proc = cli("run", name, *sets)
    assert proc.returncode == 3
    assert "Traceback" not in proc.stderr and "RuntimeWarning" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and "diverged" in proc.stderr


def test_a_healthy_run_is_unaffected():
    s = a.load("thesis/robotics_to_illinois", ("robots.count=10", "steps=50"))
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        assert np.isfinite(a.run(s).summary["final_error"])


@pytest.mark.parametrize(("which", "name"), [("robots", "robot 2"), ("parts", "part 1")])
def test_a_body_leaving_the_physics_box_is_a_run_error(which, name):
    plant_module = pytest.importorskip("assembly_sim.physics.plant")
    from assembly_sim.physics.world import AssemblyLayout, PhysicsParams

    plant = plant_module.PhysicsPlant(np.ones(6), PhysicsParams(), AssemblyLayout())
    plant.execute(Turn(0.1))  # inside: fine
    getattr(plant.world, which)[int(name[-1])].position = (0.0, 200.0)
    plant.world.touched()
    with pytest.raises(RunError, match=rf"physics step \d+ \(command 2\): {name} is at \(0, 200"):
        plant.execute(Turn(0.1))
