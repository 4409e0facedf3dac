"""Parts as the planner sees them: symmetry, and where robots push and turn them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from assembly_sim.config.geometry import DIAMOND
from assembly_sim.planning.geometry import polygon_distance
from assembly_sim.planning.shapes import PartShape, symmetry_order

R = 0.6
SQUARE = np.array([[-2.0, -2.0], [2.0, -2.0], [2.0, 2.0], [-2.0, 2.0]])
TRIANGLE = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]])  # right angle at the origin


@pytest.mark.parametrize(("outline", "order"), [
    (DIAMOND, 2), (SQUARE, 4), (TRIANGLE, 1),
    ([[math.cos(a), math.sin(a)] for a in (0.1, 0.1 + 2 * math.pi / 3, 0.1 + 4 * math.pi / 3)], 3),
])
def test_symmetry(outline, order):
    assert symmetry_order(np.array(outline, dtype=float)) == order


def test_nearest_angle_uses_the_symmetry():
    diamond = PartShape(np.array(DIAMOND))
    # a diamond at -90 deg with a target of +30 deg turns by -60, not +120
    assert math.isclose(diamond.nearest_angle(math.radians(30), -math.pi / 2),
                        math.radians(-150))
    assert PartShape(TRIANGLE).nearest_angle(1.0, -2.0) == 1.0


def test_a_face_on_push_puts_both_robots_on_the_face():
    square = PartShape(SQUARE)
    contacts = square.push_contacts(np.array([1.0, 0.0]), R)
    assert len(contacts) == 2
    for c in contacts:
        assert math.isclose(c.point[0], -2.0 - R)  # touching the left face
        assert math.isclose(polygon_distance(c.point, square.hull), R)
    ys = sorted(c.point[1] for c in contacts)
    assert ys[0] < 0 < ys[1] and ys[1] - ys[0] >= 2 * R  # either side of the pivot
    assert square.push_quality(np.array([1.0, 0.0]), R) < 1.0


def test_pushing_one_slanted_face_is_rejected():
    diamond = PartShape(np.array(DIAMOND))
    across = diamond.push_quality(np.array([0.0, 1.0]), R)  # the blunt corner: a V
    slanted = diamond.push_quality(np.array([math.cos(0.5), math.sin(0.5)]), R)
    face_on = diamond.push_quality(np.array([0.5, math.sqrt(3) / 2]), R)
    assert 25 <= across <= 35
    assert slanted > 90  # both normals lean the same way: the part slides off
    assert face_on < 2


def test_turn_contacts_are_a_couple():
    diamond = PartShape(np.array(DIAMOND))
    for sign in (1.0, -1.0):
        contacts = diamond.turn_contacts(sign, R)
        assert len(contacts) == 2
        forces = [c.push for c in contacts]
        assert np.allclose(forces[0] + forces[1], 0.0)  # no net force
        arms = [c.point - diamond.pivot for c in contacts]
        torques = [float(a[0] * c.push[1] - a[1] * c.push[0])
                   for a, c in zip(arms, contacts, strict=True)]
        assert all(t * sign > 1.0 for t in torques)  # both turn it the same way
        for c in contacts:
            assert math.isclose(polygon_distance(c.point, diamond.hull), R, abs_tol=1e-9)


def test_pose_round_trip_for_an_off_centre_outline():
    tri = PartShape(TRIANGLE)
    pose = tri.pose_at(np.array([3.0, 4.0]), 0.7)
    assert np.allclose(tri.pivot_world(pose), [3.0, 4.0])
    assert np.allclose(tri.world(pose).mean(axis=0), [3.0, 4.0])  # a triangle's centroid
