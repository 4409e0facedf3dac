"""The discrete engine's fast path as a run takes it: dispatch, agreement, records.

``run()`` hands eligible discrete scenarios (``kinematic.path = "auto"``) to the fused
kernel and must leave the history and summary the plain path leaves: the same keys,
shapes and dtypes; noise-free, the same numbers to 1e-9 relative; noisy, the same
statistics (its own random stream).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import assembly_sim as a
from assembly_sim import ScenarioError
from assembly_sim.core import registry
from assembly_sim.core.results import Trace
from assembly_sim.kinematic.fast import eligibility, runner
from assembly_sim.runtime.loop import check_fast_trace

SMALL = {"steps": 300, "robots.count": 60, "record.poses_every": 50}


def _both(name: str, overrides: dict) -> tuple[a.Result, a.Result]:
    s = a.load(name, overrides)
    assert registry.fast_path(s) is not None
    return a.run(s), a.run(s.with_changes({"kinematic.path": "plain"}))


def _rel(got, want) -> float:
    got, want = np.asarray(got, dtype=float), np.asarray(want, dtype=float)
    return float(np.max(np.abs(got - want), initial=0.0) / max(1.0, np.max(np.abs(want))))


@pytest.mark.parametrize("overrides", [
    SMALL,
    {**SMALL, "control.inverse_epsilon": False, "control.saturation": math.inf},
    {**SMALL, "control.unidirectional": True},
    {**SMALL, "start.headings": "random", "seed": 4, "record.error_samples": 37},
])
def test_noise_free_runs_match_the_plain_path(overrides):
    fast, plain = _both("thesis/robotics_to_illinois", overrides)
    assert set(fast.history) == set(plain.history)
    for key, want in plain.history.items():
        got = fast.history[key]
        assert got.shape == want.shape and got.dtype == want.dtype, key
        assert _rel(got, want) < 1e-9, key
    assert plain.history["u"].std() > 1.0  # the robots moved: not two still ensembles
    assert set(fast.summary) == set(plain.summary)
    assert _rel(fast.summary["robots_final"], plain.summary["robots_final"]) < 1e-9
    assert fast.summary["goals_final"] == plain.summary["goals_final"]
    assert fast.summary["epsilon"] == plain.summary["epsilon"]
    assert fast.summary["final_error"] == pytest.approx(plain.summary["final_error"],
                                                        rel=1e-9)
    assert fast.summary["error"]["step"] == plain.summary["error"]["step"]


def test_dispersion_matches_the_plain_path():
    # dispersion drives away from fixed goals (the bundled one follows the mean: plain)
    fast, plain = _both("thesis/robotics_to_illinois",
                        {**SMALL, "steps": 100, "control.dispersion": True})
    for key in ("u", "x", "y", "theta", "mean_distance", "lyapunov"):
        assert _rel(fast.history[key], plain.history[key]) < 1e-9, key


def _final_spread(path: str, alphas, seeds: int, still: np.ndarray) -> np.ndarray:
    """Per seed: mean squared distance of the final positions from the noise-free ones."""
    base = a.load("thesis/robotics_to_illinois", {
        "steps": 25, "robots.count": 12, "record.error_samples": 2, "kinematic.path": path,
        **{f"noise.alpha{i + 1}": v for i, v in enumerate(alphas)}})
    out = []
    for seed in range(seeds):
        r = a.run(base.with_changes(seed=seed))
        out.append(((np.array(r.summary["robots_final"])[:, :2] - still) ** 2).sum(1).mean())
    return np.array(out)


def test_noisy_runs_have_the_plain_paths_statistics():
    # End to end through run(): seeds, noise and start as the plain path has them. (The
    # kernel's agreement per alpha is tests/kinematic/test_fast.py's; that each key
    # reaches it is test_the_scenario_reaches_the_kernel_as_written.) Swapping alpha1 or
    # alpha2 with another moves the mean spread here by 13 to 41 sigma.
    alphas, runs = (0.004, 1e-4, 0.02, 0.001), 200
    still = np.array(a.run(a.load("thesis/robotics_to_illinois", {
        "steps": 25, "robots.count": 12})).summary["robots_final"])[:, :2]
    fast = _final_spread("fast", alphas, runs, still)
    plain = _final_spread("plain", alphas, runs, still)
    z_mean = (fast.mean() - plain.mean()) / math.sqrt((fast.var() + plain.var()) / runs)
    assert abs(z_mean) < 4.5
    assert abs(math.log(fast.var() / plain.var())) < 0.6  # ~4 sigma at 200 samples
    assert np.median(fast) > 0.1  # the noise moved the robots


def test_the_scenario_reaches_the_kernel_as_written(monkeypatch):
    seen = {}
    real = runner.run_steps

    def spy(*args, **kw):
        seen.update(kw)
        return real(*args, **kw)

    monkeypatch.setattr(runner, "run_steps", spy)
    s = a.load("thesis/robotics_to_illinois", {
        **SMALL, "steps": 5, "seed": 7, "noise.alpha1": 1e-4, "noise.alpha2": 2e-4,
        "noise.alpha3": 3e-4, "noise.alpha4": 4e-4, "control.turn": 1.25,
        "control.saturation": 7.5, "control.inverse_epsilon": False,
        "control.unidirectional": True})
    a.run(s)
    assert seen["alphas"] == (1e-4, 2e-4, 3e-4, 4e-4) and seen["seed"] == 7
    assert (seen["turn"], seen["saturation"]) == (1.25, 7.5)
    assert (seen["inverse_epsilon"], seen["unidirectional"], seen["dispersion"]) == (
        False, True, False)


def test_noisy_fast_runs_are_deterministic_and_chunking_keeps_the_bits(monkeypatch):
    s = a.load("thesis/robotics_to_illinois", {**SMALL, "noise.alpha1": 1e-3,
                                                 "noise.alpha3": 1e-3, "kinematic.path": "fast"})
    one, two = a.run(s), a.run(s)
    assert one.summary["robots_final"] == two.summary["robots_final"]
    other = a.run(s.with_changes(seed=s.seed + 1))
    assert other.summary["robots_final"] != one.summary["robots_final"]
    monkeypatch.setattr(runner, "CHUNK_ROBOT_STEPS", 60 * 7)  # pieces of 7 steps
    seen: list[int] = []
    chunked = a.run(s, progress=seen.append)
    assert seen == [*range(7, 300, 7), 300]
    for key, value in one.history.items():
        assert np.array_equal(chunked.history[key], value), key


BLOCKERS = {
    "obstacles": ({"obstacles": [{"x": 0.0, "y": 0.0, "radius": 1.0}]}, "obstacles"),
    "calibration": ({"calibration.enabled": True}, "calibration.enabled"),
    "belief": ({"calibration.initial": "ones"}, "calibration.initial"),
    "turning": ({"robots.turning_radius": 10.0}, "robots.turning_radius"),
    "horizon": ({"control.horizon": 5}, "control.horizon"),
    "mean goal": ({"goal.shape": "mean"}, "goal.shape = 'mean'"),
    "headings": ({"steps": 3_000_000}, "rad of heading"),
}


@pytest.mark.parametrize("case", sorted(BLOCKERS))
def test_features_that_observe_every_command_keep_the_plain_path(case):
    overrides, why = BLOCKERS[case]
    s = a.load("thesis/robotics_to_illinois", overrides)
    assert why in eligibility.blocker(s)
    assert registry.fast_path(s) is None  # auto: the plain path, silently
    with pytest.raises(ScenarioError) as info:
        a.load("thesis/robotics_to_illinois", {**overrides, "kinematic.path": "fast"})
    message = str(info.value)
    assert "\n" not in message and why in message and "kinematic.path" in message


def test_the_dispatcher_picks_the_path_from_the_scenario_alone():
    s = a.load("thesis/robotics_to_illinois", SMALL)
    assert registry.fast_path(s) is registry.engine("discrete").fast
    assert registry.fast_path(s.with_changes({"kinematic.path": "plain"})) is None
    for other in ("thesis/rmslab", "thesis/point_to_point", "assembly_hexagon"):
        assert registry.fast_path(a.load(other)) is None
    with pytest.raises(ScenarioError, match="engine 'physics' has no fast path"):
        a.load("assembly_hexagon", {"kinematic.path": "fast"})


class _Still:
    def reset(self):
        pass

    def act(self, obs):
        return None


def test_a_policy_of_your_own_takes_the_plain_path(monkeypatch):
    s = a.load("thesis/robotics_to_illinois", {**SMALL, "steps": 3})
    assert registry.fast_path(s, _Still()) is None
    monkeypatch.setattr(runner, "run_fast", lambda *args, **kw: pytest.fail("fast path"))
    r = a.run(s, policy=_Still())
    assert r.history["u"].tolist() == [0.0, 0.0, 0.0]
    with pytest.raises(ScenarioError, match="a policy of your own"):
        a.run(s.with_changes({"kinematic.path": "fast"}), policy=_Still())


def test_run_steppable_uses_the_plain_path_and_run_the_fast_one(monkeypatch):
    s = a.load("thesis/robotics_to_illinois", {**SMALL, "steps": 20})
    calls = []
    real = runner.run_fast
    monkeypatch.setattr(runner, "run_fast", lambda *args, **kw: calls.append(1) or
                        real(*args, **kw))
    fast = a.run(s)
    assert calls == [1]
    with a.Run(s) as stepped:
        for _ in stepped:
            pass
        plain = stepped.result()
    assert calls == [1]
    assert _rel(fast.history["x"], plain.history["x"]) < 1e-9


def test_commands_are_written_out_from_u():
    r = a.run(a.load("thesis/robotics_to_illinois", {**SMALL, "steps": 4}))
    h = r.history
    assert h["command_step"].tolist() == [1, 1, 2, 2, 3, 3, 4, 4]
    assert h["command_kind"].tolist() == [0, 1] * 4
    assert h["command_value"][0::2].tolist() == [math.pi / 2] * 4
    assert np.array_equal(h["command_value"][1::2], h["u"])


def test_a_diverged_fast_run_is_a_run_error():
    history = {"error_step": np.array([0, 5, 10]),
               "mean_distance": np.array([1.0, np.nan, np.nan])}
    trace = Trace(history, np.zeros(2), np.zeros(2), np.zeros(2), np.zeros((2, 2)),
                  np.ones(2), 10)
    with pytest.raises(a.RunError, match="step 5: .* diverged"):
        check_fast_trace(trace)
    history["mean_distance"] = np.array([1.0, 2.0, 3.0])
    with pytest.raises(a.RunError, match="step 10: robot 1"):
        check_fast_trace(Trace(history, np.zeros(2), np.array([0.0, np.inf]), np.zeros(2),
                               np.zeros((2, 2)), np.ones(2), 10))
