"""Online epsilon calibration (thesis 4.3): the update law and whole runs that learn eps."""

from __future__ import annotations

import numpy as np
import pytest

from assembly_sim import load, run
from assembly_sim.config.scenario import ScenarioError
from assembly_sim.control.ensemble import EnsemblePolicy
from assembly_sim.core.commands import Translate, Turn
from assembly_sim.features.calibration import OnlineCalibration, calibrate

from ..conftest import SCENARIOS

CALIBRATION = SCENARIOS / "thesis" / "calibration.toml"


def test_update_is_a_convex_step_towards_the_measured_ratio():
    eps = np.array([1.0, 1.0])
    new = calibrate(eps, np.array([5.0, 15.0]), 10.0, gain=0.1, max_distance=20.0)
    # weight K |u| / M = 0.05 towards d / |u| = 0.5 and 1.5
    np.testing.assert_allclose(new, [1.0 - 0.05 * 0.5, 1.0 + 0.05 * 0.5])


def test_zero_translation_leaves_the_estimate_alone():
    eps = np.array([0.7])
    assert calibrate(eps, np.zeros(1), 0.0, 0.1, 0.7).tolist() == [0.7]


def test_observer_learns_only_from_translations():
    policy = EnsemblePolicy(np.ones(2))
    learner = OnlineCalibration(policy, 0.1, 20.0)
    before = (np.zeros(2), np.zeros(2), np.zeros(2))
    after = (np.array([10.0, 30.0]), np.zeros(2), np.zeros(2))
    learner(Turn(1.0), before, after)
    assert policy.eps_estimate.tolist() == [1.0, 1.0]
    learner(Translate(-20.0), before, after)  # backwards: |u| = 20, d / |u| = 0.5, 1.5
    np.testing.assert_allclose(policy.eps_estimate, [0.95, 1.05])


def test_calibration_moves_estimates_toward_the_true_values():
    s = run(load(CALIBRATION, ("steps=400", "robots.count=40"))).summary
    c = s["calibration"]
    assert c["initial_estimate"] == [1.0] * 40
    assert c["final_error"]["mean"] < 0.1 * c["initial_error"]["mean"]
    assert c["final_error"]["max"] < 0.1 * c["initial_error"]["max"]
    assert c["updates"] == 400


def test_uncalibrated_ones_is_reported_and_unchanged():
    s = run(load(CALIBRATION, ("steps=50", "robots.count=20", "calibration.enabled=false")))
    c = s.summary["calibration"]
    assert c["final_estimate"] == [1.0] * 20 and c["updates"] == 0


def test_estimates_are_recorded_with_the_pose_samples():
    r = run(load(CALIBRATION, ("steps=20", "robots.count=10", "record.poses_every=5")))
    assert r.history["eps_estimate"].shape == (5, 10)


def test_an_overshooting_gain_is_a_scenario_error():
    with pytest.raises(ScenarioError, match="calibration: gain"):
        load(CALIBRATION, ("calibration.max_distance=0.7",))
