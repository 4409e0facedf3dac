"""The hexagon metric: corners meet, long axes 60 degrees apart modulo 180."""

from __future__ import annotations

import math

import numpy as np
import pytest

from assembly_sim.physics.assembly import (
    H,
    assembly_score,
    corner_points,
    orientation_error_deg,
)


def hexagon(centre=(3.0, 50.0), phi: float = 0.0) -> np.ndarray:
    """Three diamonds sharing their 120-degree corner at ``centre``, rotated by ``phi``."""
    rows = []
    for k in range(3):
        a = phi + 2.0 * math.pi * k / 3.0
        # the part-frame corner (0, -h) sits on the meeting point
        rows.append([centre[0] - H * math.sin(a), centre[1] + H * math.cos(a), a])
    return np.array(rows)


@pytest.mark.parametrize("phi", [0.0, 0.3, -math.pi / 2, 2.0], ids=lambda p: f"phi={p:.2f}")
def test_ideal_hexagon_scores_zero(phi: float) -> None:
    score = assembly_score(hexagon(phi=phi))
    assert score.success
    assert score.corner_spread == pytest.approx(0.0, abs=1e-9)
    assert score.orientation_error_deg == pytest.approx(0.0, abs=1e-9)
    assert score.meeting_point == pytest.approx((3.0, 50.0))


def test_part_order_and_half_turns_do_not_matter() -> None:
    poses = hexagon(phi=0.7)
    flipped = poses[[2, 0, 1]].copy()
    flipped[1, 2] += math.pi  # same shape, but now its other 120-degree corner meets
    score = assembly_score(flipped)
    assert score.orientation_error_deg == pytest.approx(0.0, abs=1e-9)
    assert score.corner_spread == pytest.approx(0.0, abs=1e-9)


def test_a_shifted_part_is_measured_in_length_units() -> None:
    poses = hexagon()
    poses[1, 0] += 0.2
    score = assembly_score(poses)
    assert score.corner_spread == pytest.approx(0.2)
    assert score.success
    poses[1, 0] += 0.2
    assert not assembly_score(poses).success


def test_a_rotated_part_is_measured_in_degrees() -> None:
    poses = hexagon()
    # rotate part 2 about its meeting corner so only the orientation changes
    corner = corner_points(poses[2:3])[0]
    meet = corner[np.argmin(np.linalg.norm(corner - [3.0, 50.0], axis=1))]
    turn = math.radians(4.0)
    rot = np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]])
    poses[2, :2] = meet + rot @ (poses[2, :2] - meet)
    poses[2, 2] += turn
    score = assembly_score(poses)
    assert score.orientation_error_deg == pytest.approx(4.0)
    assert score.corner_spread == pytest.approx(0.0, abs=1e-9)
    assert not score.success


def test_the_start_configuration_is_far_from_a_hexagon() -> None:
    start = np.array([[-30.0, 35.0 + 15.0 * i, -math.pi / 2] for i in range(3)])
    score = assembly_score(start)
    assert score.orientation_error_deg == pytest.approx(60.0)
    assert score.corner_spread == pytest.approx(30.0)
    assert not score.success
    assert set(score.to_dict()) >= {"corner_spread", "orientation_error_deg", "success"}


def test_orientation_error_is_symmetric_mod_180() -> None:
    angles = np.radians([10.0, 70.0, 130.0])
    assert orientation_error_deg(angles) == pytest.approx(0.0, abs=1e-9)
    assert orientation_error_deg(angles + math.pi) == pytest.approx(0.0, abs=1e-9)
    assert orientation_error_deg(np.radians([0.0, 0.0, 60.0])) == pytest.approx(60.0)


def test_bad_shape_is_rejected() -> None:
    with pytest.raises(ValueError, match="shape"):
        assembly_score(np.zeros((3, 2)))
