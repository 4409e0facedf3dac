"""Every number that sets memory or time has a fixed limit, checked before anything runs."""

from __future__ import annotations

import tracemalloc

import pytest

import assembly_sim as a
from assembly_sim.config import limits
from assembly_sim.config.budget import BASE, check_budget, estimate, format_bytes
from assembly_sim.config.bundled import bundled_names
from assembly_sim.config.checks import physics_timing
from assembly_sim.config.scenario import loads
from assembly_sim.config.validation import engine_load
from assembly_sim.core.errors import ScenarioError

WORD = "thesis/robotics_to_illinois"


def error(name: str, *overrides: str) -> str:
    with pytest.raises(ScenarioError) as info:
        a.load(name, overrides)
    message = str(info.value)
    assert "\n" not in message
    return message


@pytest.mark.parametrize(("name", "override", "words"), [
    (WORD, "robots.count=1000000000000", ["robots.count", "<= 10000000"]),
    (WORD, "steps=1000000000000", ["steps", "<= 10000000"]),
    (WORD, "record.error_samples=1000000000", ["record.error_samples"]),
    ("thesis/point_to_point", "continuous.samples=1000000000", ["continuous.samples"]),
    ("thesis/point_to_point", "continuous.t_end=1e300", ["continuous.t_end"]),
    ("thesis/least_squares", "control.horizon=10000000", ["control.horizon"]),
    ("assembly_hexagon", "physics.iterations=3000000000", ["physics.iterations", "<= 1000"]),
    ("assembly_hexagon", "physics.goal_steps_per_control_step=100000000",
     ["goal_steps_per_control_step"]),
    (WORD, "noise.alpha1=1e9", ["noise.alpha1"]),
    (WORD, "start.center=[1e200, 0]", ["start.center", "1e+12"]),
    (WORD, "seed=100000000000000000000000", ["seed", "int64"]),
    (WORD, "name=" + "x" * 200, ["name", "at most 128"]),
    (WORD, "goal.text=" + "A" * 300, ["goal.text", "at most 256"]),
    ("segbot_box", "hardware.rigid_bodies=[1, 2, 3, 16777217]", ["rigid_bodies", "16777216"]),
    ("segbot_box", "hardware.wheel_diameters_mm=[100, 100, 100, 1e9]", ["wheel_diameters_mm"]),
    ("segbot_box", "hardware.ticks_per_rev=100000", ["ticks_per_rev"]),
])
def test_each_fixed_limit_is_a_one_line_error_naming_its_key(name, override, words):
    message = error(name, override)
    for word in words:
        assert word in message


def test_a_goal_phase_until_beyond_the_limit_is_rejected():
    message = error("thesis/three_trajectories", f"goal.phases=[{{until = {10**12}}}]")
    assert "goal.phases[0].until" in message and "<= 100000000" in message


def test_a_long_list_is_rejected_by_its_length():
    parts = ", ".join(["[0, 40, 0]"] * (limits.MAX_PARTS + 1))
    assert "at most 1000" in error("assembly_hexagon", f"physics.parts=[{parts}]")


@pytest.mark.parametrize(("name", "overrides", "item"), [
    ("thesis/least_squares", ("robots.count=100000", "control.horizon=10000", "steps=10000",
                              "start.shape=circle", "goal.shape=circle"), "control.horizon"),
    ("thesis/point_to_point", ("robots.count=1000000", "continuous.samples=100000"),
     "continuous.samples"),
    (WORD, ("robots.count=1000000", "steps=100000", "record.poses_every=1"), "poses_every"),
])
def test_an_allocation_beyond_the_memory_limit_says_how_much_and_which_keys(
        name, overrides, item):
    message = error(name, *overrides)
    assert "GiB of memory, more than the limit of 8.0 GiB" in message or "TiB" in message
    assert item in message


def test_a_goal_trajectory_too_large_for_memory_is_rejected():
    n = 1000
    points = ", ".join(f"[{i}.0, 0.0]" for i in range(n))
    holds = ", ".join(["{hold = true}"] * n)
    text = (f'name = "t"\nsteps = 10\n[robots]\ncount = {n}\n[start]\nshape = "circle"\n'
            f'radius = 100.0\n[goal]\nshape = "trajectory"\npoints = [{points}]\n'
            f'[[goal.phases]]\nuntil = 1000000\nsegments = [{holds}]\n')
    with pytest.raises(ScenarioError) as info:
        loads(text)
    assert "goal trajectory" in str(info.value) and "GiB" in str(info.value)


def test_goal_trajectory_memory_counts_goal_steps_times_robots():
    s = a.load("thesis/three_trajectories")
    small = estimate(s).memory
    big = estimate(s.with_changes(steps=s.steps * 10)).memory
    key = next(k for k in small if k.startswith("goal trajectory"))
    assert big[key] > 9 * small[key]


def test_robot_steps_beyond_the_work_limit_is_rejected(monkeypatch):
    s = a.load(WORD)  # 120 robots x 10 000 steps
    monkeypatch.setattr("assembly_sim.config.budget.MAX_ROBOT_STEPS", 10**6)
    with pytest.raises(ScenarioError, match="robot-steps exceeds the limit"):
        check_budget(s)
    check_budget(s.with_changes(steps=10_000 // 2))


def test_every_bundled_scenario_fits_well_inside_the_limits():
    for name, _ in bundled_names():
        s = a.load(name)
        budget = estimate(s, engine_load(s))
        assert budget.total - BASE < limits.MEMORY_LIMIT / 100, name


def test_physics_wait_bound_uses_the_thesis_formulas():
    s = a.load("assembly_hexagon")
    t = physics_timing(s)
    p = s.physics
    mass = p.robot_density * 3.141592653589793 * p.robot_radius ** 2
    # tf = wait_factor sqrt(2 d c friction m) / friction for the box's diagonal.
    expected = (1 + s.robots.delta) * (2 * t.distance * p.translate_gain * p.friction
                                       * mass) ** 0.5 / p.friction / p.dt
    assert t.translate_steps == pytest.approx(expected)
    # the default run is far inside the limits, and the real run takes fewer steps
    assert t.run_steps < limits.MAX_PHYSICS_STEPS_PER_RUN / 100
    assert a.run(s.with_changes(steps=50)).summary["physics_steps"] <= 50 * (
        t.turn_steps + t.translate_steps + 2)


@pytest.mark.parametrize(("override", "words"), [
    ("physics.friction=1e-9", ["would wait", "physics.friction"]),
    ("physics.robot_density=1e9", ["would wait", "physics.robot_density"]),
    ("physics.dt=1e-9", ["would wait", "physics.dt"]),
    ("physics.dt=1e6", ["tunnelling", "physics.dt"]),
    ("physics.robot_density=1e-9", ["tunnelling", "physics.robot_density"]),
    ("physics.friction=1e9", ["tunnelling", "physics.friction"]),
])
def test_absurd_physics_time_scales_are_rejected_before_running(override, words):
    message = error("assembly_hexagon", override)
    for word in words:
        assert word in message


def test_a_run_of_too_many_physics_steps_is_rejected():
    # each command is fine, the whole run is not
    message = error("assembly_hexagon", "steps=1000000")
    assert "physics steps" in message and "steps = 1000000" in message


def test_a_unit_m_at_which_every_translation_rounds_to_zero_is_rejected():
    message = error("segbot_box", "hardware.unit_m=1e-9")
    assert "hardware.unit_m" in message and "round to 0" in message


def test_format_bytes():
    assert format_bytes(512) == "512 B"
    assert format_bytes(8 * 1024**3) == "8.0 GiB"


@pytest.mark.parametrize("path", ["plain", "fast"])
def test_the_estimate_is_not_below_what_either_kinematic_path_allocates(path):
    s = a.load(WORD, ("robots.count=20000", "steps=20", "record.poses_every=1",
                      "start.shape=circle", "goal.shape=circle", f"kinematic.path={path}"))
    a.run(s.with_changes(steps=1))  # imports (and the kernel's compile): in BASE
    sized = estimate(s, engine_load(s)).total - BASE
    tracemalloc.start()
    try:
        a.run(s)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak <= sized <= 8 * peak


def test_the_fused_kernel_lets_the_largest_ensemble_through():
    """10^7 robots (limits.MAX_ROBOTS) x 200 steps took 1.3 GB on the kernel; the plain
    path's per-robot arrays would not fit in the memory limit."""
    big = ("robots.count=10000000", "steps=200")
    fast = a.load(WORD, big)
    assert "fused kernel" in " ".join(estimate(fast, engine_load(fast)).memory)
    assert "memory" in error(WORD, *big, "kinematic.path=plain")
