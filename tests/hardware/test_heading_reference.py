"""Mocap heading against the thesis' MATLAB, transcribed here as an independent reference.

The MATLAB (Appendix A.2.1) reads a relay row ``Pose = [id x y z qx qy qz qw frame]``,
takes ``EA = SpinCalc('QtoEA213', Pose(:,5:8), 1e-4, 0)`` and sets
``x = 3.2808399 x``, ``y = -3.2808399 z`` [ft], ``theta = (90 + EA(:,1)) pi / 180``.
``spincalc_qtoea213_psi`` below is SpinCalc v1.3's (J. Fuller, 2009) 213 branch, first
angle only: it normalises the quaternion, returns degrees, ``mod 360``. A second, purely
geometric reference rotates the robot's forward axis by the quaternion's rotation matrix.
"""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from assembly_sim.hardware.mocap import Body, body_from_planar, planar_pose

FT_PER_M = 3.2808399  # the MATLAB's constant
FOOT_M = 0.3048
ANGLES = [0.0, 0.3, math.pi / 2, 2.0, math.pi, -math.pi / 2, -2.9, 4.0, 2 * math.pi - 0.1]


def spincalc_qtoea213_psi(q):
    """SpinCalc('QtoEA213', [q1 q2 q3 q4]) first angle [deg, 0..360); q4 is the scalar."""
    q = np.asarray(q, dtype=float)
    q1, q2, q3, q4 = q / math.sqrt(float(np.sum(q * q)))
    psi = math.atan2(2 * (q1 * q3 + q2 * q4), q4**2 - q1**2 - q2**2 + q3**2)
    return (psi * 180 / math.pi) % 360


def matlab_pose(row):
    """(x [ft], y [ft], theta [rad]) of one relay row, as the MATLAB main loop computes it."""
    _id, x, _y, z, qx, qy, qz, qw, _frame = row
    ea1 = spincalc_qtoea213_psi((qx, qy, qz, qw))
    return x * FT_PER_M, -z * FT_PER_M, (90 + ea1) * math.pi / 180


def rotate(q, v):
    """Active rotation of vector v by unit quaternion q = (x, y, z, w)."""
    x, y, z, w = q
    r = np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])
    return r @ np.asarray(v, dtype=float)


def about(axis, angle):
    """The unit quaternion (x, y, z, w) of a rotation by ``angle`` about unit ``axis``."""
    s = math.sin(angle / 2)
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2))


def same_angle(a, b, tol=1e-9):
    return abs(math.remainder(a - b, 2 * math.pi)) < tol


@pytest.mark.parametrize("yaw", ANGLES)
@pytest.mark.parametrize("sign", [1.0, -1.0])  # q and -q are the same rotation
def test_y_up_rotation_about_vertical_matches_the_matlab(yaw, sign):
    q = tuple(sign * c for c in about((0.0, 1.0, 0.0), yaw))
    body = Body(2, (0.7, 0.12, -1.3), q)
    x, y, theta = planar_pose(body, unit_m=FOOT_M)
    mx, my, mtheta = matlab_pose((2, 0.7, 0.12, -1.3, *q, 17))
    assert (x, y) == pytest.approx((mx, my), rel=1e-8)
    assert same_angle(theta, mtheta)
    # yaw sign: a positive rotation about +y (up) turns the robot counter-clockwise as
    # seen from above on the floor (x, -z): the heading grows with the yaw
    assert same_angle(theta, math.pi / 2 + yaw)


@pytest.mark.parametrize("yaw", ANGLES)
def test_y_up_heading_is_where_the_forward_axis_points(yaw):
    # geometric reference: the MATLAB's +90 deg makes the rigid body's -z axis the
    # robot's forward direction; rotate it and read its angle on the floor (x, -z)
    q = about((0.0, 1.0, 0.0), yaw)
    fx, _, fz = rotate(q, (0.0, 0.0, -1.0))
    _, _, theta = planar_pose(Body(1, (0.0, 0.0, 0.0), q))
    assert same_angle(theta, math.atan2(-fz, fx))


unit = st.tuples(*[st.floats(-1, 1) for _ in range(4)]).filter(
    lambda q: sum(c * c for c in q) > 0.01)


@given(unit)
def test_any_unit_quaternion_gives_the_matlab_heading(q):
    norm = math.sqrt(sum(c * c for c in q))
    q = tuple(c / norm for c in q)
    (_, _, theta), (_, _, mtheta) = planar_pose(Body(1, (0, 0, 0), q)), matlab_pose((1, 0, 0, 0,
                                                                                        *q, 0))
    # away from the 213 singularity (pitch about x near +-90 deg) the yaw is well defined
    pitch = math.asin(max(-1.0, min(1.0, 2 * (q[0] * q[3] - q[1] * q[2]))))
    if abs(pitch) < math.radians(80):
        assert same_angle(theta, mtheta, 1e-6)


@pytest.mark.parametrize("theta", [0.0, 1.0, -2.5, math.pi])
def test_emulator_bodies_read_back_as_the_matlab_reads_them(theta):
    body = body_from_planar(4, 1.5, -0.25, theta, unit_m=FOOT_M)
    _, mx, my, mz = 4, *body.position
    x, y, t = matlab_pose((4, mx, my, mz, *body.quaternion, 0))
    assert (x, y) == pytest.approx((1.5, -0.25), abs=1e-6)
    assert same_angle(t, theta)


@pytest.mark.parametrize("scale", [0.5, 0.9999, 2.0])
def test_a_quaternion_off_unit_length_reads_as_spincalc_normalised_it(scale):
    # the relay sends float32: |q| is 1 only to ~1e-7, and a broken stream may be worse
    q = tuple(scale * c for c in (0.1, 0.7, -0.2, 0.68))
    _, _, theta = planar_pose(Body(1, (0, 0, 0), q))
    assert same_angle(theta, matlab_pose((1, 0, 0, 0, *q, 0))[2], 1e-9)


def spincalc_qtoea321_psi(q):
    """SpinCalc('QtoEA321', q) first angle (yaw about z) [deg, 0..360)."""
    q = np.asarray(q, dtype=float)
    q1, q2, q3, q4 = q / math.sqrt(float(np.sum(q * q)))
    psi = math.atan2(2 * (q1 * q2 + q3 * q4), q4**2 + q1**2 - q2**2 - q3**2)
    return (psi * 180 / math.pi) % 360


@pytest.mark.parametrize("yaw", ANGLES)
def test_z_up_is_the_same_floor_pose(yaw):
    # Motive's Z-up maps Y-up (x, y, z) to (x, -z, y): a proper rotation of +90 deg about x,
    # so the floor is (x, y), the vertical rotation is about +z, forward is body +y, and the
    # MATLAB's mapping becomes yaw (SpinCalc 321's first angle) + 90 deg
    q_up_y = about((0.0, 1.0, 0.0), yaw)
    q_up_z = about((0.0, 0.0, 1.0), yaw)
    y_up = planar_pose(Body(1, (0.7, 0.12, -1.3), q_up_y), 1.0)
    z_up = planar_pose(Body(1, (0.7, 1.3, 0.12), q_up_z), 1.0, up_axis="z")
    assert z_up[:2] == pytest.approx(y_up[:2]) and y_up[:2] == pytest.approx((0.7, 1.3))
    assert same_angle(z_up[2], y_up[2])
    assert same_angle(z_up[2], math.radians(90 + spincalc_qtoea321_psi(q_up_z)))
    fx, fy, _ = rotate(q_up_z, (0.0, 1.0, 0.0))
    assert same_angle(z_up[2], math.atan2(fy, fx))


@pytest.mark.parametrize("theta", [0.0, 1.0, -2.5, math.pi])
def test_z_up_bodies_round_trip_and_an_unknown_axis_is_refused(theta):
    body = body_from_planar(2, 1.5, -0.25, theta, up_axis="z")
    assert body.position[2] > 0 and body.quaternion[:2] == (0.0, 0.0)  # up is +z
    x, y, t = planar_pose(body, up_axis="z")
    assert (x, y) == pytest.approx((1.5, -0.25)) and same_angle(t, theta)
    with pytest.raises(ValueError, match="up axis 'x'"):
        planar_pose(body, up_axis="x")
