"""Formations put n points on the shape asked for."""

from __future__ import annotations

import numpy as np
import pytest

from assembly_sim.goals import formations as f


def test_word_spans_its_width_and_is_deterministic():
    pts = f.word("ROBOTICS", 120, (200.0, 120.0), 400.0)
    assert pts.shape == (120, 2)
    assert pts[:, 0].max() - pts[:, 0].min() == pytest.approx(400.0, rel=0.05)
    assert abs(pts[:, 0].mean() - 200.0) < 20
    np.testing.assert_array_equal(pts, f.word("ROBOTICS", 120, (200.0, 120.0), 400.0))
    assert not np.allclose(pts, f.word("ILLINOIS", 120, (200.0, 120.0), 400.0))


def test_simple_shapes():
    np.testing.assert_allclose(f.line(3, (0, 0), 2.0), [[-1, 0], [0, 0], [1, 0]], atol=1e-12)
    c = f.circle(4, (1.0, 1.0), 2.0)
    np.testing.assert_allclose(np.hypot(*(c - 1.0).T), 2.0)
    b = f.box(8, (0, 0), 2.0, 2.0)
    assert np.all(np.isclose(np.abs(b).max(axis=1), 1.0))
    g = f.grid(9, (0, 0), 3.0, 3.0)
    assert len(np.unique(g.round(9), axis=0)) == 9
