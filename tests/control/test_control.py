"""The pure control laws and the policy that alternates the two stages."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from assembly_sim.control.ensemble import EnsemblePolicy, Observation
from assembly_sim.control.laws import (
    drive_distance,
    ensemble_feedback,
    lyapunov,
    mean_distance,
    mean_squared,
)
from assembly_sim.core.commands import Translate, Turn
from assembly_sim.kinematic.ensemble import KinematicEnsemble

finite = st.floats(-100, 100)


def test_policy_alternates_turn_then_translate():
    """Each control step is a turn, then a translation, then the step ends (None)."""
    policy = EnsemblePolicy(np.ones(2), turn=0.3, saturation=20)
    obs = Observation(np.array([1.0, 3.0]), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2))
    assert policy.act(obs) == Turn(0.3)
    assert policy.act(replace(obs, stage=1)) == Translate(-2.0)
    assert policy.act(replace(obs, stage=2)) is None
    assert isinstance(policy.act(replace(obs, step=1, stage=0)), Turn)


def test_inverse_epsilon_weights_the_feedback():
    eps = np.array([0.5, 2.0])
    obs = Observation(np.array([1.0, 1.0]), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2))
    assert EnsemblePolicy(eps, inverse_epsilon=True).translation(obs) == -(2.0 + 0.5) / 2
    assert EnsemblePolicy(eps, inverse_epsilon=False).translation(obs) == -1.0


def test_saturation_and_unidirectional():
    assert drive_distance(-50.0, 20.0) == 20.0
    assert drive_distance(50.0, 20.0, unidirectional=True) == 0.0
    assert drive_distance(-5.0, 20.0, unidirectional=True) == 5.0


@given(
    arrays(float, 5, elements=finite), arrays(float, 5, elements=finite),
    arrays(float, 5, elements=st.floats(-math.pi, math.pi)),
)
def test_one_translation_never_increases_v(x, y, theta):
    """With u = -F of eq. 2.14 (no saturation), V of eq. 2.11 cannot grow.

    V(u) = V0 + u F + u^2 mean(eps) / 2, so u = -F lowers V by F^2 (1 - mean(eps) / 2).
    """
    eps = np.linspace(0.5, 1.5, 5)
    policy = EnsemblePolicy(eps, inverse_epsilon=False)
    before = lyapunov(x, y, eps)
    plant = KinematicEnsemble(x, y, theta, eps)
    plant.execute(Translate(policy.translation(Observation(x, y, theta, 0 * x, 0 * y))))
    assert lyapunov(plant.x, plant.y, eps) <= before + 1e-9 * (1 + before)


def test_feedback_reduces_over_batch_axis_separately():
    dx = np.array([[1.0, 1.0], [2.0, 4.0]])
    np.testing.assert_allclose(ensemble_feedback(dx, 0 * dx, 0 * dx), [1.0, 3.0])


def test_feedback_and_drive_distance_are_bit_for_bit_the_plain_formulas():
    """The per-command shortcuts (sum / count for the mean, no clip when both bounds are
    infinite, a float64 negated without an array) give exactly the bits of mean() and
    np.clip, NaN, inf and -0.0 included."""
    rng = np.random.default_rng(7)
    for shape in [(1,), (6,), (7,), (8,), (9,), (120,), (4, 6), (3, 2, 17)]:
        dx, dy, theta = (rng.standard_normal(shape) * 10.0 ** rng.uniform(-6, 6, shape)
                         for _ in range(3))
        weight = 1.0 / rng.uniform(0.5, 1.5, shape[-1])
        plain = ((dx * np.cos(theta) + dy * np.sin(theta)) * weight).mean(axis=-1)
        got = ensemble_feedback(dx, dy, theta, weight)
        assert np.shape(got) == np.shape(plain)
        assert np.asarray(got).tobytes() == np.asarray(plain).tobytes()
        eps = 1.0 / weight
        for mine, formula in ((mean_distance(dx, dy), np.hypot(dx, dy).mean(axis=-1)),
                              (mean_squared(dx, dy), (dx * dx + dy * dy).mean(axis=-1)),
                              (lyapunov(dx, dy, eps),
                               ((dx * dx + dy * dy) / (2.0 * eps)).mean(axis=-1))):
            assert np.asarray(mine).tobytes() == np.asarray(formula).tobytes()
    for value in [1.5, -2.0, 0.0, -0.0, math.inf, -math.inf, math.nan, np.float64(3.25),
                  np.array([1.0, -0.0, math.nan, -math.inf])]:
        plain = np.clip(-np.asarray(value, dtype=float), -math.inf, math.inf)
        got = drive_distance(value)
        assert type(got) is type(plain) and np.asarray(got).tobytes() == np.asarray(plain).tobytes()
