"""The pymunk world: friction acts and is calibrated, commands become eps-scaled impulses."""

from __future__ import annotations

import math

import numpy as np
import pytest

from assembly_sim.core.commands import Translate, Turn
from assembly_sim.core.contracts import Plant
from assembly_sim.physics import AssemblyLayout, PhysicsParams, PhysicsPlant, thesis_eps
from assembly_sim.physics.plant import (
    _solved_floats,
    discrete_speed,
    fixed_step_slide,
    solved_speed,
)

#: one robot in the middle of an empty box, facing +x
LONE = AssemblyLayout(part_starts=(), robot_starts=((0.0, 40.0, 0.0),))


def lone_plant(eps: float = 1.0, **params) -> PhysicsPlant:
    return PhysicsPlant(np.array([eps]), PhysicsParams(**params), LONE)


def box2d_slide(v0: float, loss: float, dt: float) -> float:
    """Box2D's fixed step, transcribed: friction lowers the speed, then the body moves."""
    x, v = 0.0, v0
    while v > 0.0:
        v = max(v - loss, 0.0)
        x += v * dt
    return x


def test_is_a_plant() -> None:
    assert isinstance(PhysicsPlant(thesis_eps()), Plant)


@pytest.mark.parametrize("d", [1.0, 5.0, -3.0], ids=["d=1", "d=5", "d=-3"])
def test_continuous_rule_travels_exactly_c_times_d(d: float) -> None:
    plant = lone_plant(impulse_solve="continuous")
    plant.execute(Translate(d))
    x, y, theta = plant.poses()
    assert x[0] == pytest.approx(plant.params.translate_gain * d, rel=1e-9)
    assert y[0] == pytest.approx(40.0, abs=1e-9)
    assert plant.world.robots[0].velocity.length < 1e-9  # friction stopped it


@pytest.mark.parametrize("eps", [1.0, 0.6, 1.4166666666666667])
def test_continuous_rule_turns_exactly_eps_squared_phi(eps: float) -> None:
    plant = lone_plant(eps, impulse_solve="continuous")
    plant.execute(Turn(math.pi / 2))
    assert plant.poses()[2][0] == pytest.approx(eps**2 * math.pi / 2, rel=1e-9)
    assert abs(plant.world.robots[0].angular_velocity) < 1e-9
    assert plant.poses()[0][0] == pytest.approx(0.0, abs=1e-9)  # turned in place


@pytest.mark.parametrize("eps", [1.0, 0.5833, 1.4166666666666667])
def test_box2d_rule_moves_as_box2ds_fixed_step(eps: float) -> None:
    """The default: the turn and slide Box2D makes of the same impulse at the same dt."""
    turned, slid = lone_plant(eps), lone_plant(eps)
    turned.execute(Turn(math.pi / 2))
    slid.execute(Translate(3.0))
    p, world = turned.params, turned.world
    w0 = eps * math.sqrt(math.pi * p.friction * world.robot_moment) / world.robot_moment
    v0 = eps * math.sqrt(2 * 3.0 * p.translate_gain * p.friction * world.robot_mass) \
        / world.robot_mass
    turn = box2d_slide(w0, p.friction / world.robot_moment * p.dt, p.dt)
    slide = box2d_slide(v0, p.friction / world.robot_mass * p.dt, p.dt)
    assert turned.poses()[2][0] == pytest.approx(turn, rel=1e-9)
    assert slid.poses()[0][0] == pytest.approx(slide, rel=1e-9)
    # Box2D stops short of the continuous eps^2 phi by ~1/n (n = steps to stop)
    n = w0 / (p.friction / world.robot_moment * p.dt)
    assert turn == pytest.approx(eps**2 * math.pi / 2 * (1 - 1 / n), rel=0.01)


def test_box2d_rule_against_box2d_itself() -> None:
    """One robot in a real Box2D world (the pybox2d port's joint) turns and slides alike."""
    b2 = pytest.importorskip("Box2D")
    p = PhysicsParams()
    for command in (Turn(math.pi / 2), Translate(3.0)):
        world = b2.b2World(gravity=(0.0, 0.0), doSleep=False)
        ground = world.CreateStaticBody()
        body = world.CreateDynamicBody(position=(0.0, 40.0), angle=0.0)
        body.CreateFixture(shape=b2.b2CircleShape(radius=p.robot_radius),
                           density=p.robot_density)
        world.CreateFrictionJoint(bodyA=ground, bodyB=body, localAnchorA=(0, 0),
                                  localAnchorB=(0, 0), maxForce=p.friction,
                                  maxTorque=p.friction)
        plant = lone_plant(1.25)
        if isinstance(command, Turn):
            body.ApplyAngularImpulse(1.25 * math.sqrt(math.pi * p.friction * body.inertia), True)
        else:
            j = 1.25 * math.sqrt(2 * 3.0 * p.translate_gain * p.friction * body.mass)
            body.ApplyLinearImpulse((j, 0.0), body.worldCenter, True)
        for _ in range(100):
            world.Step(p.dt, 8, 3)
        plant.execute(command)
        x, _, theta = plant.poses()
        # Box2D computes in float32
        assert x[0] == pytest.approx(body.position[0], abs=1e-4)
        assert theta[0] == pytest.approx(body.angle, abs=1e-4)


def test_none_rule_is_pymunks_own_overshoot() -> None:
    plant = lone_plant(impulse_solve="none")
    plant.execute(Turn(math.pi / 2))
    w0 = math.sqrt(math.pi * plant.params.friction * plant.world.robot_moment) \
        / plant.world.robot_moment
    loss = plant.params.friction / plant.world.robot_moment * plant.params.dt
    expected = fixed_step_slide(np.array([w0]), loss, plant.params.dt)[0]
    assert plant.poses()[2][0] == pytest.approx(expected, rel=1e-9)
    assert math.degrees(expected) == pytest.approx(97.8, abs=0.1)  # 8.6 % over a quarter


def test_fixed_step_slide_and_its_inverse() -> None:
    rng = np.random.default_rng(4)
    speeds = np.concatenate([rng.standard_normal(2000) * 10, [0.0, 1.0, 2.0, 7.0, -3.0]])
    for loss in (0.25, 1.0, 3.3):
        slide = fixed_step_slide(speeds, loss, 0.1)
        np.testing.assert_allclose(discrete_speed(slide, loss, 0.1), speeds, rtol=1e-12,
                                   atol=1e-12)
    # the sum written out, and Box2D's sum is pymunk's minus the first step
    assert fixed_step_slide(np.array([2.5]), 1.0, 0.1)[0] == pytest.approx(0.1 * (2.5 + 1.5 + 0.5))
    assert box2d_slide(2.5, 1.0, 0.1) == pytest.approx(0.1 * (1.5 + 0.5))


@pytest.mark.parametrize("rule", ["box2d", "continuous"])
def test_small_ensembles_solve_on_floats_bit_for_bit_as_numpy(rule: str) -> None:
    speeds = np.random.default_rng(5).standard_normal(5000) * 20
    for loss in (0.2457, 1.0):
        fast = np.array(_solved_floats(speeds.tolist(), loss, rule))
        assert np.array_equal(fast.view(np.int64), solved_speed(speeds, loss, rule).view(np.int64))


def test_distance_scales_with_eps_squared() -> None:
    """Robot i gets eps_i J, so it slides eps_i^2 c d: the physical plant's scale."""
    slow, unit = lone_plant(0.6, impulse_solve="continuous"), lone_plant(
        impulse_solve="continuous")
    for plant in (slow, unit):
        plant.execute(Translate(4.0))
    assert slow.poses()[0][0] / unit.poses()[0][0] == pytest.approx(0.36, rel=1e-9)


def test_without_friction_joints_a_body_keeps_going() -> None:
    """Control for the tests above: the joints are what stops the robot."""
    plant = lone_plant()
    for constraint in list(plant.world.space.constraints):
        plant.world.space.remove(constraint)
    plant.execute(Translate(1.0))
    assert plant.world.robots[0].velocity.length > 0.1


def test_translation_heads_along_theta() -> None:
    layout = AssemblyLayout(part_starts=(), robot_starts=((0.0, 40.0, math.pi / 2),))
    plant = PhysicsPlant(np.ones(1), PhysicsParams(impulse_solve="continuous"), layout)
    plant.execute(Translate(2.0))
    x, y, _ = plant.poses()
    assert x[0] == pytest.approx(0.0, abs=1e-9)
    assert y[0] - 40.0 == pytest.approx(2.0 * plant.params.translate_gain, rel=1e-9)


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


def test_signed_wait_follows_a_backward_drive_one_frame_later() -> None:
    """Assemble::Step's tf = (1 + DELTA) impulse / FRICTION with the signed impulse."""
    steps = {}
    for wait in ("abs", "signed"):
        plant = PhysicsPlant(thesis_eps(), PhysicsParams(wait=wait))
        plant.execute(Translate(-2.0))
        steps[wait] = plant.physics_steps
        moving = max(b.velocity.length for b in plant.world.robots)
        assert (moving > 1.0) if wait == "signed" else (moving == 0.0)
        plant.execute(Translate(2.0))
        steps[wait, "forward"] = plant.physics_steps - steps[wait]
    assert steps["signed"] == 1
    assert steps["abs"] == steps["abs", "forward"] == steps["signed", "forward"] > 10


def test_noise_needs_a_generator_and_uses_it() -> None:
    with pytest.raises(ValueError, match="Generator"):
        PhysicsPlant(thesis_eps(), PhysicsParams(impulse_noise=0.05))
    poses = []
    for seed in (1, 1, 2):
        plant = PhysicsPlant(
            thesis_eps(), PhysicsParams(impulse_noise=0.05), rng=np.random.default_rng(seed)
        )
        plant.execute(Translate(3.0))
        poses.append(plant.world.robot_poses().copy())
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


def body_poses(bodies) -> np.ndarray:
    return np.array([(b.position.x, b.position.y, b.angle) for b in bodies])


@pytest.mark.parametrize("sleep_time", [math.inf, 0.05])
def test_batch_reads_match_every_body_even_when_bodies_sleep(sleep_time: float) -> None:
    """Sleeping reorders chipmunk's body list; rows are matched by id, parts first."""
    parts = tuple((-30.0 + 12.0 * k, 40.0 + 6.0 * (k % 2), 0.3 * k) for k in range(5))
    robots = tuple((-20.0 + 2.0 * i, 5.0, 0.1 * i) for i in range(7))
    layout = AssemblyLayout(part_starts=parts, robot_starts=robots)
    plant = PhysicsPlant(np.linspace(0.5, 1.5, 7), PhysicsParams(sleep_time=sleep_time),
                         layout)
    world = plant.world
    for command in (Turn(1.0), Translate(4.0), Turn(-0.5), Translate(2.0)):
        plant.execute(command)
        np.testing.assert_array_equal(world.robot_poses(), body_poses(world.robots))
        np.testing.assert_array_equal(world.part_poses(), body_poses(world.parts))
        x, y, theta = plant.poses()
        np.testing.assert_array_equal(np.stack([x, y, theta], -1), body_poses(world.robots))
    assert plant.part_poses().shape == (5, 3)
    asleep = [b.is_sleeping for b in world.parts]
    assert all(asleep) if math.isfinite(sleep_time) else not any(asleep)


def test_poses_stay_valid_after_later_commands() -> None:
    plant = PhysicsPlant(thesis_eps())
    before = plant.poses()
    kept = [np.array(a) for a in before]
    plant.execute(Translate(3.0))
    for a, b in zip(before, kept, strict=True):
        np.testing.assert_array_equal(a, b)
    assert not np.array_equal(plant.poses()[0], kept[0])


def test_walls_are_frictionless_and_hold() -> None:
    layout = AssemblyLayout(part_starts=(), robot_starts=((38.0, 40.0, 0.0),))
    plant = PhysicsPlant(np.ones(1), PhysicsParams(), layout)
    plant.execute(Translate(20.0))
    x = plant.poses()[0][0]
    assert x <= 40.0 - plant.params.robot_radius + 0.05


@pytest.mark.parametrize(
    "bad", [{"friction": 0.0}, {"robot_radius": -1.0}, {"iterations": 0}, {"impulse_noise": -0.1},
            {"sleep_time": 0.0}]
)
def test_params_are_validated(bad: dict) -> None:
    with pytest.raises(ValueError):
        PhysicsParams(**bad)


def test_float_and_numpy_paths_run_bit_for_bit_alike(monkeypatch) -> None:
    """Small ensembles are solved on Python floats, large ones with numpy: same bits."""
    from assembly_sim import load, run
    from assembly_sim.physics import plant as plant_module

    scenario = load("assembly_hexagon", ("seed=3", "physics.impulse_noise=0.05", "steps=700"))
    floats = run(scenario).summary
    monkeypatch.setattr(plant_module, "_SCALAR_ROBOTS", 0)
    arrays = run(scenario).summary
    assert floats["robots_final"] == arrays["robots_final"]
    assert floats["parts_final"] == arrays["parts_final"]
    assert floats["parts_final"] != [list(p) for p in scenario.physics.parts]  # pushed


@pytest.mark.parametrize("scalar", [32, 0], ids=["floats", "numpy"])
@pytest.mark.parametrize("where", [(90.0, 40.0), (0.0, -9.0), (math.nan, 40.0), (math.inf, 1.0)])
def test_a_body_flung_out_of_the_box_fails_the_run(monkeypatch, scalar, where) -> None:
    from assembly_sim.core.errors import RunError
    from assembly_sim.physics import plant as plant_module

    monkeypatch.setattr(plant_module, "_SCALAR_ROBOTS", scalar)
    plant = PhysicsPlant(thesis_eps(), PhysicsParams())
    plant.execute(Turn(0.1))  # inside: fine
    plant.world.parts[1].position = where
    # a non-finite position poisons the step, so another body may be named first
    expected = "part 1" if math.isfinite(where[0]) else r"part \d"
    with pytest.raises(RunError, match=f"{expected} is at .*, outside physics.box"):
        plant.execute(Turn(0.1))


def test_the_public_batch_call_reads_the_same_state() -> None:
    """The reader's fallback (pymunk.batch.get_space_bodies) if pymunk's internals change."""
    plant = PhysicsPlant(thesis_eps(), PhysicsParams(sleep_time=0.05))
    plant.execute(Translate(2.0))
    reader = plant.world._reader
    fast = reader.read()
    reader.fast = None
    np.testing.assert_array_equal(reader.read(), fast)
