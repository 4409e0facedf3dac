"""Mocap frames: NatNet / relay encode-parse round trips, planar poses, errors, UDP."""

import math
import struct
import time

import pytest
from hypothesis import given
from hypothesis import strategies as st

from assembly_sim.hardware.mocap import (
    Body,
    MemoryMocap,
    MocapError,
    MocapFrame,
    MocapTimeout,
    UdpMocapReceiver,
    UdpMocapSender,
    body_from_planar,
    encode_frame,
    parse_frame,
    planar_pose,
)

coord = st.floats(-10, 10, allow_nan=False, width=32)
bodies = st.lists(st.tuples(st.integers(1, 1000), coord, coord, coord,
                            st.floats(-3.0, 3.0, width=32)),
                  max_size=8, unique_by=lambda b: b[0])


@pytest.mark.parametrize("fmt", ["natnet", "relay"])
@given(frame=st.integers(0, 2**20), rows=bodies)
def test_round_trip(fmt, frame, rows):
    sent = MocapFrame(frame, tuple(Body(i, (x, y, z), (0.0, math.sin(a), 0.0, math.cos(a)))
                                   for i, x, y, z, a in rows))
    got = parse_frame(encode_frame(sent, fmt), fmt)
    assert got.by_id().keys() == sent.by_id().keys()
    for body in sent.bodies:
        back = got.by_id()[body.id]
        assert back.position == pytest.approx(body.position, abs=1e-6)
        assert back.quaternion == pytest.approx(body.quaternion, abs=1e-6)
    if rows or fmt == "natnet":
        assert got.frame == frame


@given(st.floats(-5, 5), st.floats(-5, 5), st.floats(-math.pi, math.pi), st.floats(0.1, 3))
def test_planar_pose_inverts_body_from_planar(x, y, theta, unit_m):
    px, py, pt = planar_pose(body_from_planar(3, x, y, theta, unit_m), unit_m)
    assert (px, py) == pytest.approx((x, y), abs=1e-9)
    assert math.cos(pt - theta) == pytest.approx(1.0)


def test_matlab_axis_mapping():
    # OptiTrack is y-up: the floor is (x, -z); a yaw of 0 is heading 90 degrees (MATLAB)
    x, y, theta = planar_pose(Body(1, (1.0, 0.2, 2.0), (0.0, 0.0, 0.0, 1.0)))
    assert (x, y, theta) == pytest.approx((1.0, -2.0, math.pi / 2))


def natnet_with_marker_set() -> bytes:
    payload = struct.pack("<ii", 42, 1) + b"segbot\0" + struct.pack("<i6f", 2, *range(6))
    payload += struct.pack("<i3f", 1, 0, 0, 0)  # one unidentified marker
    payload += struct.pack("<ii3f4fi", 1, 7, 1, 2, 3, 0, 0, 0, 1, 1)
    payload += struct.pack("<3fIff", 0, 0, 0, 9, 0.01, 0.001)
    return struct.pack("<hh", 7, len(payload)) + payload


def test_natnet_skips_marker_sets_and_markers():
    frame = parse_frame(natnet_with_marker_set(), "natnet")
    assert frame.frame == 42 and frame.by_id()[7].position == (1.0, 2.0, 3.0)


@pytest.mark.parametrize("cut, where", [
    (3, "the header"), (10, "the marker set count"), (15, "marker set 0.s name"),
    (20, "marker set 0 marker count"),
    (len(natnet_with_marker_set()) - 2, "rigid body 0's marker error"),
])
def test_truncated_natnet_names_the_offset(cut, where):
    with pytest.raises(MocapError, match=where) as err:
        parse_frame(natnet_with_marker_set()[:cut], "natnet")
    assert "byte" in str(err.value)


def test_bad_frames_are_clear_errors():
    with pytest.raises(MocapError, match="message id 5"):
        parse_frame(struct.pack("<hh", 5, 0), "natnet")
    with pytest.raises(MocapError, match="rigid body count at byte 16 is -3"):
        parse_frame(struct.pack("<hhiiii", 7, 0, 1, 0, 0, -3), "natnet")
    with pytest.raises(MocapError, match="40 bytes, not a multiple of 36.*byte 36"):
        parse_frame(bytes(40), "relay")
    with pytest.raises(MocapError, match="byte 0: rigid body id 1.5"):
        parse_frame(struct.pack("<9f", 1.5, *([0.0] * 8)), "relay")
    with pytest.raises(ValueError, match="unknown mocap format"):
        parse_frame(b"", "vicon")


def test_relay_leaves_out_untracked_bodies():
    frame = MocapFrame(3, (Body(1, (0, 0, 0), (0, 0, 0, 0)), Body(2, (1, 0, 0), (0, 0, 0, 1))))
    assert list(parse_frame(encode_frame(frame, "relay"), "relay").by_id()) == [2]


def test_memory_stream_returns_each_frame_once():
    stream = MemoryMocap()
    stream.send(b"a")
    stream.send(b"b")
    assert stream.latest(0.1) == b"b"
    with pytest.raises(MocapTimeout):
        stream.latest(0.1)


def test_udp_loopback_newest_frame_and_timeout():
    receiver = UdpMocapReceiver(0, "127.0.0.1")
    sender = UdpMocapSender(receiver.port, "127.0.0.1")
    try:
        for k in range(5):
            sender.send(encode_frame(MocapFrame(k, ()), "natnet"))
        deadline = time.monotonic() + 2.0
        newest = -1
        while newest < 4 and time.monotonic() < deadline:
            newest = parse_frame(receiver.latest(0.5), "natnet").frame
        assert newest == 4
        began = time.monotonic()
        with pytest.raises(MocapTimeout, match=f"UDP port {receiver.port} within 0.05 s"):
            receiver.latest(0.05)
        assert time.monotonic() - began < 1.0
    finally:
        sender.close()
        receiver.close()
