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


def test_word_outlines_are_kept_on_disk_bit_for_bit(tmp_path, monkeypatch):
    import subprocess
    import sys

    monkeypatch.setattr(f, "OUTLINE_CACHE", tmp_path / "outlines")
    computed = f._font_outline("RMS LAB")
    f.word_outline.cache_clear()
    first = f.word_outline("RMS LAB")  # computes, then keeps it
    assert len(list((tmp_path / "outlines").glob("*.npz"))) == 1
    f.word_outline.cache_clear()
    again = f.word_outline("RMS LAB")  # read back
    for got in (first, again):
        assert len(got) == len(computed)
        assert all(np.array_equal(a, b) for a, b in zip(got, computed, strict=True))
    (cached,) = (tmp_path / "outlines").glob("*.npz")
    cached.write_bytes(b"not an npz")  # a damaged file is computed again
    f.word_outline.cache_clear()
    assert all(np.array_equal(a, b) for a, b in
               zip(f.word_outline("RMS LAB"), computed, strict=True))
    f.word_outline.cache_clear()
    # with the package's own cache warm, a word formation does not import matplotlib
    code = ("import sys\nfrom assembly_sim.goals.formations import word\n"
            "word('ROBOTICS', 10, (0, 0), 1)\nprint('matplotlib' in sys.modules)")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
    warm = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True,
                          text=True)
    assert warm.stdout.strip() == "False"
