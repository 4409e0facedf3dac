"""The pybox2d port of the thesis' Assemble test (tools/box2d_hexagon.py), the physics peer."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from ._tool import load_tool

pytest.importorskip("Box2D", reason="the Box2D package (pybox2d) is an optional benchmark peer")

port = load_tool("box2d_hexagon")


def test_goal_phases_start_from_the_goal_at_step_until_minus_one() -> None:
    g = port.thesis_goals()
    assert g.shape == (port.TIMESTEPS, 6, 2)
    # phase 2 interpolates from goal 299 (not from x = -35 exactly): its y starts at 3 + 3 i
    np.testing.assert_allclose(g[300, :, 1], 3.0 + 3.0 * np.arange(6))
    # phase 3 starts at goal 799, which is 1/500 short of phase 2's end (67.9, not 68)
    assert g[799, 5, 1] == pytest.approx(68.0 - (68.0 - 18.0) / 500)
    np.testing.assert_allclose(g[800, :, 1], g[799, :, 1])
    # phase 4's arcs for robots 1 and 4 jump by 1 at their start (12 sin(-pi/2) + 11)
    np.testing.assert_allclose(g[3000, 1] - g[2999, 1], [0.0, -1.0], atol=1e-12)
    np.testing.assert_allclose(g[3000, 4] - g[2999, 4], [0.0, 1.0], atol=1e-12)
    np.testing.assert_array_equal(g[4999], g[4500])


def test_signed_wait_lasts_one_frame_after_a_backward_drive() -> None:
    signed, absolute = port.PRESETS["thesis"], dataclasses.replace(port.PRESETS["thesis"],
                                                                   wait="abs")
    assert port.wait_frames(-3.0, signed) == 1
    assert port.wait_frames(-3.0, absolute) == port.wait_frames(3.0, signed) == math.ceil(
        60 * 1.5 * 3.0 / 50 - 1e-6)


def test_quarter_turn_decelerates_at_the_friction_torque() -> None:
    """sqrt(pi F I) turns pi/2 in continuous time; Box2D's semi-implicit steps give the sum."""
    p = port.PRESETS["thesis"]
    world, _, robots = port.build_world(p)
    robot = robots[0]
    impulse = math.sqrt(math.pi * p.friction * robot.inertia)
    robot.ApplyAngularImpulse(impulse, True)
    dt, w0, decel = 1.0 / p.hz, impulse / robot.inertia, p.friction / robot.inertia
    for _ in range(port.wait_frames(impulse, p)):
        world.Step(dt, p.velocity_iterations, p.position_iterations)
    assert robot.angularVelocity == 0.0  # the friction joint has stopped it
    # velocity first, then position: theta = dt sum_k max(0, w0 - k decel dt), k >= 1,
    # about pi/2 - w0 dt / 2 (5 % short at F = 50, 60 Hz)
    frames = np.arange(1, 200)
    expected = dt * np.clip(w0 - frames * decel * dt, 0.0, None).sum()
    assert robot.angle == pytest.approx(expected, rel=1e-4)
    assert robot.angle == pytest.approx(math.pi / 2 - w0 * dt / 2, rel=0.01)


def test_noisy_runs_are_deterministic_per_seed() -> None:
    p = dataclasses.replace(port.PRESETS["thesis"], steps=60, noise=0.05, seed=4)
    a, b = port.run_port(p), port.run_port(p)
    np.testing.assert_array_equal(a.robots, b.robots)
    np.testing.assert_array_equal(a.parts, b.parts)
    assert a.physics_steps == b.physics_steps and a.commands == 120
    c = port.run_port(dataclasses.replace(p, seed=5))
    assert not np.array_equal(a.robots, c.robots)
