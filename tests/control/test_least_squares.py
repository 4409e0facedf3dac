"""Least-squares k-step open-loop control (eq. 2.16-2.17) on small sizes."""

from __future__ import annotations

import numpy as np
import pytest

from assembly_sim import ScenarioError, load, run
from assembly_sim.control.least_squares import controllability_matrix
from assembly_sim.core.commands import Translate, Turn
from assembly_sim.kinematic.ensemble import KinematicEnsemble

from ..conftest import SCENARIOS

LS = SCENARIOS / "thesis" / "least_squares.toml"


def _run(n: int, k: int) -> dict:
    keys = (f"robots.count={n}", f"control.horizon={k}", f"steps={k}",
            f"record.error_samples={k + 1}")
    return run(load(LS, keys)).summary


def test_k_5n_hits_the_goal():
    s = _run(30, 150)
    assert s["final_error"] < 1e-6
    assert s["condition_number"] < 1e3
    assert s["initial_error"] > 10


def test_k_2n_is_ill_conditioned_and_misses():
    good, bad = _run(30, 150), _run(30, 60)
    assert bad["condition_number"] > 1e10
    assert bad["control_effort"] > 1e6 * good["control_effort"]
    assert bad["final_error"] > 1e-3


def test_matrix_predicts_the_kinematic_plant():
    rng = np.random.default_rng(4)
    n, k, phi = 7, 20, np.pi / 2
    theta0 = rng.uniform(0, 2 * np.pi, n)
    eps = np.linspace(0.5, 1.5, n)
    u = rng.normal(size=k)
    plant = KinematicEnsemble(np.zeros(n), np.zeros(n), theta0, eps)
    for uj in u:
        plant.execute(Turn(phi))
        plant.execute(Translate(float(uj)))
    moved = controllability_matrix(theta0, eps, phi, k) @ u
    np.testing.assert_allclose(moved[0::2], plant.x, atol=1e-12)
    np.testing.assert_allclose(moved[1::2], plant.y, atol=1e-12)


def test_steps_shorter_than_horizon_is_an_error():
    with pytest.raises(ScenarioError, match="control.horizon"):
        run(load(LS, ("steps=100",)))
