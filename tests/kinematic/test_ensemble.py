"""The kinematic ensemble executes commands as eq. 2.15 and the noise model of eq. 3.2."""

from __future__ import annotations

import math

import numpy as np
import pytest

from assembly_sim.core.commands import Translate, Turn
from assembly_sim.kinematic.ensemble import KinematicEnsemble, OdometryNoise


def ensemble(n=4, noise=None, seed=0, batch=()):
    eps = np.linspace(0.5, 1.5, n)
    shape = (*batch, n)
    rng = np.random.default_rng(seed)
    return KinematicEnsemble(np.zeros(shape), np.zeros(shape), np.zeros(shape), eps, noise, rng)


def test_turn_and_translate_scale_by_eps():
    e = ensemble()
    e.execute(Turn(math.pi / 2))
    np.testing.assert_allclose(e.theta, e.eps * math.pi / 2)
    e.execute(Translate(2.0))
    np.testing.assert_allclose(e.x, 2.0 * e.eps * np.cos(e.eps * math.pi / 2))
    np.testing.assert_allclose(e.y, 2.0 * e.eps * np.sin(e.eps * math.pi / 2))


def test_batch_axis_matches_separate_ensembles():
    noise = OdometryNoise(0.01, 0.01, 0.01, 0.01)
    batch = ensemble(noise=noise, batch=(3,))
    batch.execute(Turn(1.0))
    batch.execute(Translate(np.array([1.0, -2.0, 0.5])))
    assert batch.x.shape == (3, 4)
    clean = ensemble(batch=(3,))
    clean.execute(Turn(1.0))
    clean.execute(Translate(np.array([1.0, -2.0, 0.5])))
    single = ensemble()
    single.execute(Turn(1.0))
    single.execute(Translate(-2.0))
    np.testing.assert_array_equal(clean.x[1], single.x)
    assert not np.allclose(batch.x, clean.x)


def test_translation_noise_has_the_models_variance():
    n, u, a3 = 200_000, 3.0, 0.04
    e = KinematicEnsemble(np.zeros(n), np.zeros(n), np.zeros(n), np.ones(n),
                          OdometryNoise(alpha3=a3), np.random.default_rng(1))
    e.execute(Translate(u))
    assert e.x.mean() == pytest.approx(u, rel=1e-2)
    assert e.x.var() == pytest.approx(a3 * u * u, rel=2e-2)
    np.testing.assert_array_equal(e.theta, 0.0)


def test_rotation_noise_and_its_leak_into_translation():
    n, phi = 200_000, math.pi / 2
    e = KinematicEnsemble(np.zeros(n), np.zeros(n), np.zeros(n), np.ones(n),
                          OdometryNoise(alpha1=0.1, alpha4=0.01), np.random.default_rng(2))
    e.execute(Turn(phi))
    assert e.theta.var() == pytest.approx(0.1 * phi**2, rel=2e-2)
    distance = np.hypot(e.x, e.y)
    assert (distance**2).mean() == pytest.approx(0.01 * phi**2, rel=2e-2)


def test_same_seed_same_noise_bit_for_bit():
    noise = OdometryNoise(0.1, 0.1, 0.1, 0.1)
    a, b = ensemble(noise=noise, seed=5), ensemble(noise=noise, seed=5)
    for e in (a, b):
        for _ in range(10):
            e.execute(Turn(1.0))
            e.execute(Translate(0.7))
    np.testing.assert_array_equal(a.x, b.x)
    c = ensemble(noise=noise, seed=6)
    for _ in range(10):
        c.execute(Turn(1.0))
        c.execute(Translate(0.7))
    assert not np.allclose(a.x, c.x)


def apply_control_law(s, goal, eps, a1, a2, a3, a4, inv_eps, rng):
    """The thesis' ApplyControlLaw (Appendix A.1.2), line by line, for comparison."""
    n = s.shape[0]
    r1 = math.pi / 2
    u2 = r1 * np.ones(n) - math.sqrt(a1 * r1**2) * rng.standard_normal(n)
    s[:, 2] = s[:, 2] + eps * u2
    u1 = -math.sqrt(a4 * r1**2) * rng.standard_normal(n)
    s[:, 0] = s[:, 0] + u1 * eps * np.cos(s[:, 2])
    s[:, 1] = s[:, 1] + u1 * eps * np.sin(s[:, 2])
    w = 1 / eps if inv_eps else 1.0
    trans = -np.sum(w * ((s[:, 0] - goal[:, 0]) * np.cos(s[:, 2])
                         + (s[:, 1] - goal[:, 1]) * np.sin(s[:, 2]))) / n
    trans = np.sign(trans) * min(20.0, abs(trans))
    u2 = -math.sqrt(a2 * trans**2) * rng.standard_normal(n)
    s[:, 2] = s[:, 2] + eps * u2
    u1 = trans * np.ones(n) - math.sqrt(a3 * trans**2) * rng.standard_normal(n)
    s[:, 0] = s[:, 0] + u1 * eps * np.cos(s[:, 2])
    s[:, 1] = s[:, 1] + u1 * eps * np.sin(s[:, 2])
    u3 = -math.sqrt(a2 * trans**2) * rng.standard_normal(n)
    s[:, 2] = s[:, 2] + eps * u3
    return s


@pytest.mark.parametrize("inv_eps", [True, False], ids=["1/eps", "uniform"])
def test_engine_and_policy_replay_apply_control_law(inv_eps):
    """Every noise term, in the thesis' order: the same generator gives the same robots."""
    from assembly_sim.control.ensemble import EnsemblePolicy, Observation

    n, alphas = 7, (0.02, 0.03, 0.05, 0.07)
    eps = np.linspace(0.5, 1.5, n)
    start = np.random.default_rng(9).uniform(-50, 50, (n, 3))
    goal = np.random.default_rng(10).uniform(-50, 50, (n, 2))
    reference = start.copy()
    ref_rng = np.random.default_rng(4)
    plant = KinematicEnsemble(start[:, 0], start[:, 1], start[:, 2], eps,
                              OdometryNoise(*alphas), np.random.default_rng(4))
    policy = EnsemblePolicy(eps, saturation=20.0, inverse_epsilon=inv_eps)
    for _ in range(25):
        reference = apply_control_law(reference, goal, eps, *alphas, inv_eps, ref_rng)
        for stage in range(2):
            obs = Observation(plant.x, plant.y, plant.theta, goal[:, 0], goal[:, 1],
                              stage=stage)
            plant.execute(policy.act(obs))
    # sqrt(a) |u| and sqrt(a u^2) differ in the last bit, and feedback amplifies that to
    # ~1e-7 over 25 steps; a misplaced noise term would be off by ~1e-1.
    np.testing.assert_allclose(plant.x, reference[:, 0], atol=1e-5)
    np.testing.assert_allclose(plant.y, reference[:, 1], atol=1e-5)
    np.testing.assert_allclose(plant.theta, reference[:, 2], atol=1e-5)


def test_noisy_ensemble_requires_an_rng():
    with pytest.raises(ValueError, match="rng"):
        KinematicEnsemble(np.zeros(2), np.zeros(2), np.zeros(2), np.ones(2), OdometryNoise(0.1))
