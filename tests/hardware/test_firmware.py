"""The emulated firmware: parser resynchronisation, motion scaled by wheel size, noise."""

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from assembly_sim.core.commands import Translate, Turn
from assembly_sim.hardware.firmware import PacketParser, SegbotFirmware, motion_time
from assembly_sim.hardware.packets import FOOT_M, Packet, encode, parse_packet

GOOD = [encode(Translate(0.3)), encode(Turn(math.pi / 2)), encode(Translate(-0.1))]


def test_parser_reads_back_to_back_packets():
    assert PacketParser().feed(b"".join(GOOD)) == [parse_packet(p) for p in GOOD]


def test_parser_ignores_garbage_and_resyncs_on_253():
    parser = PacketParser()
    stream = b"\x00\x01garbage\xff" + b"\xfd\x46\x10" + GOOD[0] + b"\x12\xfd\x46\x01\x02\xff" \
        + GOOD[1]
    assert parser.feed(stream) == [parse_packet(GOOD[0]), parse_packet(GOOD[1])]
    assert parser.rejected == 1 and "byte 3 (check)" in parser.last_error


def test_parser_drops_overlong_messages():
    parser = PacketParser()
    assert parser.feed(b"\xfd" + b"\x46" * 40 + b"\xff" + GOOD[2]) == [parse_packet(GOOD[2])]
    assert parser.overflows == 1


@given(st.binary(max_size=64), st.binary(max_size=64), st.integers(1, 7))
def test_any_garbage_then_a_packet_delivers_it(garbage, after, chunk):
    parser = PacketParser()
    data = garbage + GOOD[1]
    out = []
    for i in range(0, len(data), chunk):  # bytes arrive in arbitrary pieces
        out += parser.feed(data[i:i + chunk])
    assert out[-1] == parse_packet(GOOD[1])


@pytest.mark.parametrize("diameter", [101.6, 108.0, 127.0, 152.0])
def test_motion_scales_with_the_wheel_diameter(diameter):
    robot = SegbotFirmware(diameter)
    robot.receive(encode(Translate(2.0 * FOOT_M)))
    for _ in range(400):
        robot.tick()
    assert not robot.busy
    eps = diameter / 101.6
    x, y, theta = robot.pose
    # the firmware stops within 0.025 ft (its odometry), then the ground sees eps times it
    assert eps * (2.0 - 0.025) * FOOT_M <= x <= eps * 2.0 * FOOT_M + 1e-9
    assert abs(y) < 1e-9 and abs(theta) < 1e-9
    turn = SegbotFirmware(diameter)
    turn.receive(encode(Turn(math.pi / 2)))
    for _ in range(400):
        turn.tick()
    # within the 0.05 rad tolerance, give or take one encoder tick per wheel (0.004 rad)
    tick = 2 * (2 * math.pi / 564 * 2 / 12) / 0.4556
    assert eps * (1.57 - 0.05 - tick) <= turn.pose[2] <= eps * 1.57 + 1e-9


def test_zero_and_tiny_commands_do_not_move():
    robot = SegbotFirmware(127.0)
    robot.receive(encode(Translate(0.0)) + encode(Translate(0.02 * FOOT_M)))
    for _ in range(50):
        robot.tick()
    assert robot.pose == (0.0, 0.0, 0.0)


def test_motion_time_is_the_firmware_law():
    assert motion_time(Packet("F", 252)) == pytest.approx(0.05 * 91, abs=0.15)
    assert motion_time(Packet("L", 157)) == pytest.approx(4.4, abs=0.2)
    assert motion_time(Packet("R", 0)) == 0.0


def test_slip_needs_a_generator_and_is_reproducible():
    with pytest.raises(ValueError, match="Generator"):
        SegbotFirmware(101.6, slip=0.05)
    poses = []
    for _ in range(2):
        robot = SegbotFirmware(101.6, slip=0.05, rng=np.random.default_rng(3))
        robot.receive(encode(Translate(0.5)))
        for _ in range(200):
            robot.tick()
        poses.append(robot.pose)
    assert poses[0] == poses[1] and poses[0][0] != pytest.approx(0.5, abs=1e-4)
