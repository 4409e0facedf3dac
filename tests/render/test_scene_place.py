"""The scene places body-frame outlines at poses: one outline at many poses, or one each."""

from __future__ import annotations

import numpy as np

from assembly_sim.render.scene import _place, _rotate

SQUARE = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
POSES = np.array([[2.0, 3.0, np.pi / 2], [-1.0, 0.5, 0.3], [0.0, 0.0, -2.0]])


def test_a_quarter_turn_then_a_shift():
    placed = _rotate(SQUARE, POSES[:1])[0]
    np.testing.assert_allclose(placed, [[2, 4], [1, 3], [2, 2], [3, 3]], atol=1e-12)


def test_equal_parts_at_once_are_the_parts_one_by_one_bit_for_bit():
    outlines = np.stack([SQUARE, 2 * SQUARE, SQUARE[::-1]])
    together = np.asarray(_place(outlines, POSES))
    one_by_one = np.stack(list(_place(list(outlines), POSES)))
    assert together.shape == (3, 4, 2)
    assert np.array_equal(together, one_by_one)
    # the robots' glyph: one outline at every pose, as the same outline given per pose
    assert np.array_equal(_rotate(SQUARE, POSES), _rotate(np.stack([SQUARE] * 3), POSES))
