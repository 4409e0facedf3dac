"""The continuous-time ensemble (eq. 2.9 / 2.10, 3.1) on small sizes."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from assembly_sim import ScenarioError, load, run
from assembly_sim.kinematic.continuous import ensemble_rhs, log_times, turn_rate

from ..conftest import SCENARIOS

THESIS = SCENARIOS / "thesis"
SMALL = ("robots.count=40", "continuous.t_end=200", "continuous.samples=100")


def _run(name: str, *extra: str) -> dict:
    return run(load(THESIS / f"{name}.toml", SMALL + extra)).summary


@pytest.mark.parametrize("name", ["point_to_point", "circle_to_point"])
def test_lyapunov_never_increases_and_error_falls(name):
    s = _run(name)
    v = np.array(s["error"]["lyapunov"])
    assert np.all(np.diff(v) <= 1e-9 * v[:-1])
    assert s["final_error"] < 0.05 * s["initial_error"]
    assert s["error"]["time"][0] == 0.0 and s["error"]["time"][-1] == pytest.approx(200.0)
    assert s["engine"] == "continuous" and s["robots"] == 40


def test_weighted_feedback_decreases_its_own_lyapunov_function():
    # with F weighted by 1/eps, V_w = mean |q|^2 / (2 eps^2) has dV_w/dt = -F_w^2 <= 0
    scenario = load(THESIS / "point_to_point.toml", SMALL + ("control.inverse_epsilon=true",
                                                             "record.poses_every=1"))
    h = run(scenario).history
    eps = np.linspace(0.5, 1.5, 40)
    vw = ((h["x"] ** 2 + h["y"] ** 2) / (2 * eps**2)).mean(axis=1)
    assert np.all(np.diff(vw) <= 1e-9 * vw[:-1])


def test_unidirectional_converges_but_slower():
    bi = _run("point_to_point")
    uni = _run("point_to_point", "control.unidirectional=true")
    assert uni["final_error"] < 0.2 * uni["initial_error"]
    assert uni["final_error"] > bi["final_error"]


def test_rhs_is_vectorized_and_matches_the_model():
    rng = np.random.default_rng(0)
    n = 5
    state = rng.normal(size=3 * n)
    eps = np.linspace(0.5, 1.5, n)
    d = ensemble_rhs(2.0, state, eps, np.zeros((2, n)), turn_rate("constant"))
    x, y, th = state.reshape(3, n)
    u1 = -np.mean(x * np.cos(th) + y * np.sin(th))
    np.testing.assert_allclose(d[:n], eps * u1 * np.cos(th))
    np.testing.assert_allclose(d[2 * n:], eps)
    uni = ensemble_rhs(2.0, state, eps, np.zeros((2, n)), turn_rate("cos_sqrt"),
                       unidirectional=True)
    assert np.all(uni[:n] == 0) if u1 < 0 else np.allclose(uni[:n], d[:n])
    np.testing.assert_allclose(uni[2 * n:], eps * np.cos(np.sqrt(2.0)))


def test_log_grid_as_appendix():
    t = log_times(1e5, 1000)
    assert t[0] == 0 and t[1] == 1 and t[-1] == pytest.approx(1e5) and len(t) == 1001


def test_deterministic_and_constant_turning():
    a = _run("circle_to_point", "continuous.u2=constant")
    b = _run("circle_to_point", "continuous.u2=constant")
    assert a["error"] == b["error"]


@pytest.mark.parametrize(
    "override, words",
    [
        ("noise.alpha1=0.1", "noise is not supported by engine 'continuous'"),
        ("control.horizon=10", "control.horizon is not supported by engine 'continuous'"),
        ("calibration.enabled=true", "calibration.enabled is not supported"),
        ("goal.shape=mean", "goal.shape = 'mean' is not supported"),
        ("continuous.u2=sine", "continuous.u2"),
        ("continuous.t_end=0", "continuous.t_end"),
    ],
)
def test_bad_input_is_one_line(override, words):
    with pytest.raises(ScenarioError, match=words) as err:
        run(load(THESIS / "point_to_point.toml", SMALL + (override,)))
    assert "\n" not in str(err.value)


def test_import_does_not_pull_scipy():
    code = "import sys, assembly_sim; print('scipy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.slow
def test_full_size_point_to_point_n1000_matches_n2000():
    full = ("continuous.t_end=1e4",)
    a = run(load(THESIS / "point_to_point.toml", full)).summary
    b = run(load(THESIS / "point_to_point.toml", full + ("robots.count=2000",))).summary
    ea, eb = np.array(a["error"]["mean_distance"]), np.array(b["error"]["mean_distance"])
    assert np.max(np.abs(np.log10(ea[1:] / eb[1:]))) < 0.1


def test_discrete_only_keys_are_rejected():
    with pytest.raises(ScenarioError, match="obstacles"):
        run(load(THESIS / "point_to_point.toml",
                 SMALL + ("obstacles=[{x = 5.0, y = 5.0, radius = 1.0}]",)))


@pytest.mark.parametrize("t_end", [1.0, 0.01])
def test_a_short_horizon_samples_increasing_times(t_end):
    # found by tools/soak.py: t_end <= 1 gave equal times and solve_ivp's ValueError
    assert np.all(np.diff(log_times(t_end, 5)) > 0)
    result = run(load(THESIS / "point_to_point.toml", SMALL + (f"continuous.t_end={t_end}",)))
    times = result.history["error_time"]
    assert np.all(np.diff(times) > 0) and times[-1] == pytest.approx(t_end)
    assert np.isfinite(result.summary["final_error"])
