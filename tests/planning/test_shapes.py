"""Parts as the planner sees them: symmetry, and where robots push and turn them."""

from __future__ import annotations

import math

import numpy as np
import pytest

from assembly_sim.config.geometry import DIAMOND, rotational_symmetry
from assembly_sim.planning.geometry import polygon_distance
from assembly_sim.planning.shapes import PartShape

R = 0.6
SQUARE = np.array([[-2.0, -2.0], [2.0, -2.0], [2.0, 2.0], [-2.0, 2.0]])
TRIANGLE = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]])  # right angle at the origin


@pytest.mark.parametrize(("outline", "order"), [
    (DIAMOND, 2), (SQUARE, 4), (TRIANGLE, 1),
    ([[math.cos(a), math.sin(a)] for a in (0.1, 0.1 + 2 * math.pi / 3, 0.1 + 4 * math.pi / 3)], 3),
])
def test_symmetry(outline, order):
    assert PartShape(np.array(outline, dtype=float)).symmetry == order


@pytest.mark.parametrize(("sides", "order"), [(6, 6), (12, 12), (16, 8), (13, 1)])
def test_the_planner_takes_the_symmetry_the_metric_judges_by(sides, order):
    a = 0.2 + 2 * math.pi * np.arange(sides) / sides
    outline = 3.0 * np.stack([np.cos(a), np.sin(a)], axis=-1)
    assert PartShape(outline).symmetry == rotational_symmetry(outline) == order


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


def unit(deg: float) -> np.ndarray:
    return np.array([math.cos(math.radians(deg)), math.sin(math.radians(deg))])


def test_which_pushes_hold_the_part():
    """Measured on the physics plant (20-unit pushes, impulse noise 0.1): a diamond
    pushed into its blunt corner stays on its robots, on a face it spins off; a right
    triangle stays on its right-angle corner and on its long face (centred on the
    pivot), and spins off its legs (pivot a third along them)."""
    diamond = PartShape(np.array(DIAMOND))
    assert 25 <= diamond.push_quality(unit(90), R, reach=0.5) <= 35  # blunt corner: a V
    assert diamond.push_quality(unit(60), R, reach=0.5) > 90  # face, pivot off its middle
    assert diamond.push_quality(unit(30), R, reach=0.5) > 90  # one slanted face
    tri = PartShape(TRIANGLE)
    assert tri.push_quality(unit(225), R, reach=0.5) < 2  # the hypotenuse, centred
    assert tri.push_on_face(unit(225), R, reach=0.5)
    assert 40 <= tri.push_quality(unit(45), R, reach=0.5) <= 46  # the right angle
    assert not tri.push_on_face(unit(45), R, reach=0.5)
    assert tri.push_quality(unit(90), R, reach=0.5) >= 90  # a leg


def test_a_corner_push_turns_the_part_to_bisect_the_corner():
    diamond = PartShape(np.array(DIAMOND))
    # pushed 15 degrees off its short axis, the diamond turns back towards it (measured:
    # 7 to 10 degrees over a 25-unit push)
    assert diamond.push_alignment(unit(75), R, reach=0.5) == pytest.approx(-15.0, abs=1.0)
    assert diamond.push_alignment(unit(105), R, reach=0.5) == pytest.approx(15.0, abs=1.0)
    assert diamond.push_alignment(unit(90), R, reach=0.5) == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("outline", [DIAMOND, TRIANGLE])
def test_turn_contacts_push_square_to_faces_and_turn_one_way(outline):
    diamond = PartShape(np.array(outline, dtype=float))
    for sign in (1.0, -1.0):
        contacts = diamond.turn_contacts(sign, R)
        assert len(contacts) == 2
        if outline is DIAMOND:  # two parallel faces: a pure couple
            assert np.allclose(contacts[0].push + contacts[1].push, 0.0)
        for c in contacts:  # each robot pushes along its face's inward normal
            touch = c.point + R * c.push
            assert polygon_distance(touch, diamond.hull) < 1e-9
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
