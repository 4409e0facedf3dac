"""The pymunk world: friction acts and is calibrated, commands become eps-scaled impulses."""

from __future__ import annotations

import math

import numpy as np
import pytest

from assembly_sim.core.commands import Translate, Turn
from assembly_sim.core.contracts import Plant
from assembly_sim.physics import AssemblyLayout, PhysicsParams, PhysicsPlant, thesis_eps

#: one robot in the middle of an empty box, facing +x
LONE = AssemblyLayout(part_starts=(), robot_starts=((0.0, 40.0, 0.0),))


def lone_plant(eps: float = 1.0, **params: float) -> PhysicsPlant:
    return PhysicsPlant(np.array([eps]), PhysicsParams(**params), LONE)


def test_is_a_plant() -> None:
    assert isinstance(PhysicsPlant(thesis_eps()), Plant)


@pytest.mark.parametrize("d", [1.0, 5.0, -3.0], ids=["d=1", "d=5", "d=-3"])
def test_translate_travels_c_times_d(d: float) -> None:
    plant = lone_plant()
    plant.execute(Translate(d))
    x, y, theta = plant.poses()
    c = plant.params.translate_gain
    assert x[0] == pytest.approx(c * d, rel=0.03)
    assert y[0] == pytest.approx(40.0, abs=1e-9)
    assert plant.world.robots[0].velocity.length < 1e-9  # friction stopped it


def test_quarter_turn_impulse_turns_a_quarter() -> None:
    plant = lone_plant()
    plant.execute(Turn(math.pi / 2))
    theta = plant.poses()[2][0]
    assert math.degrees(theta) == pytest.approx(90.0, abs=2.0)
    assert abs(plant.world.robots[0].angular_velocity) < 1e-9
    assert plant.poses()[0][0] == pytest.approx(0.0, abs=1e-9)  # turned in place


def test_distance_scales_with_eps_squared() -> None:
    """Robot i gets eps_i J, so it slides eps_i^2 c d: the physical plant's scale."""
    slow, unit = lone_plant(eps=0.6), lone_plant()
    for plant in (slow, unit):
        plant.execute(Translate(4.0))
    assert slow.poses()[0][0] / unit.poses()[0][0] == pytest.approx(0.36, rel=0.03)


def test_without_friction_joints_a_body_keeps_going() -> None:
    """Control for the test above: the joints are what stops the robot."""
    plant = lone_plant()
    for constraint in list(plant.world.space.constraints):
        plant.world.space.remove(constraint)
    plant.execute(Translate(1.0))
    assert plant.world.robots[0].velocity.length > 0.1


def test_translation_heads_along_theta() -> None:
    layout = AssemblyLayout(part_starts=(), robot_starts=((0.0, 40.0, math.pi / 2),))
    plant = PhysicsPlant(np.ones(1), PhysicsParams(), layout)
    plant.execute(Translate(2.0))
    x, y, _ = plant.poses()
    assert x[0] == pytest.approx(0.0, abs=1e-6)
    assert y[0] - 40.0 == pytest.approx(2.0 * plant.params.translate_gain, rel=0.03)


def test_wait_covers_the_fastest_robot() -> None:
    plant = PhysicsPlant(thesis_eps(), PhysicsParams())
    plant.execute(Translate(2.0))
    speeds = [b.velocity.length for b in plant.world.robots]
    assert max(speeds) < 1e-9
    assert plant.physics_steps == plant.wait_steps(
        math.sqrt(
            2 * 2.0 * plant.params.translate_gain * plant.params.friction * plant.world.robot_mass
        )
    )


def test_noise_needs_a_generator_and_uses_it() -> None:
    with pytest.raises(ValueError, match="Generator"):
        PhysicsPlant(thesis_eps(), PhysicsParams(impulse_noise=0.05))
    poses = []
    for seed in (1, 1, 2):
        plant = PhysicsPlant(
            thesis_eps(), PhysicsParams(impulse_noise=0.05), rng=np.random.default_rng(seed)
        )
        plant.execute(Translate(3.0))
        poses.append(plant.world.robot_poses())
    assert np.array_equal(poses[0], poses[1])
    assert not np.array_equal(poses[0], poses[2])


def test_world_layout_is_the_thesis_demo() -> None:
    plant = PhysicsPlant(thesis_eps())
    parts = plant.part_poses()
    assert parts.shape == (3, 3)
    np.testing.assert_allclose(parts[:, 0], -30.0)
    np.testing.assert_allclose(parts[:, 1], [35.0, 50.0, 65.0])
    np.testing.assert_allclose(parts[:, 2], -math.pi / 2)
    x, y, _ = plant.poses()
    np.testing.assert_allclose(x, -6.0 + 2.0 * np.arange(6))
    np.testing.assert_allclose(y, 3.0)
    # a diamond weighs part_density x area (10 x 10/sqrt(3) / 2)
    area = 10.0 * 10.0 / math.sqrt(3.0) / 2.0
    assert plant.world.parts[0].mass == pytest.approx(0.2 * area)
    geometry = plant.geometry()
    assert geometry["box"] == (-40.0, 0.0, 40.0, 80.0)
    assert geometry["robot_radius"] == plant.params.robot_radius


def test_walls_are_frictionless_and_hold() -> None:
    layout = AssemblyLayout(part_starts=(), robot_starts=((38.0, 40.0, 0.0),))
    plant = PhysicsPlant(np.ones(1), PhysicsParams(), layout)
    plant.execute(Translate(20.0))
    x = plant.poses()[0][0]
    assert x <= 40.0 - plant.params.robot_radius + 0.05


@pytest.mark.parametrize(
    "bad", [{"friction": 0.0}, {"robot_radius": -1.0}, {"iterations": 0}, {"impulse_noise": -0.1}]
)
def test_params_are_validated(bad: dict) -> None:
    with pytest.raises(ValueError):
        PhysicsParams(**bad)
