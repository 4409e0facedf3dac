"""The 5-byte Segbot packet: byte-exact against the thesis' sendCommand, round trips."""

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from assembly_sim.core.commands import Translate, Turn
from assembly_sim.hardware.packets import (
    FOOT_M,
    Packet,
    PacketError,
    WheelGeometry,
    decode,
    encode,
    magnitude_of,
    max_distance,
    parse_packet,
    quantize,
)


def matlab_send_command(fs: tuple[float, float]) -> bytes:
    """A transcription of the thesis' MATLAB sendCommand (A.2.1), for comparison only."""
    def matlab_round(v):
        return math.floor(v + 0.5) if v >= 0 else -math.floor(-v + 0.5)
    b = [253, 0, 0, 0, 255]
    if fs[0] > 0:
        b[1], b[2] = ord("F"), min(252, matlab_round(fs[0] * 100))
    elif fs[0] < 0:
        b[1], b[2] = ord("B"), min(252, matlab_round(abs(fs[0]) * 100))
    elif fs[1] > 0:
        b[1], b[2] = ord("L"), min(252, matlab_round(fs[1] * 100))
    else:
        b[1], b[2] = ord("R"), min(252, matlab_round(abs(fs[1]) * 100))
    b[3] = b[2]
    return bytes(b)


@pytest.mark.parametrize("command, expected", [
    (Translate(FOOT_M), [253, 70, 100, 100, 255]),
    (Translate(-0.5 * FOOT_M), [253, 66, 50, 50, 255]),
    (Turn(math.pi / 2), [253, 76, 157, 157, 255]),
    (Turn(-math.pi / 2), [253, 82, 157, 157, 255]),
    (Translate(10.0), [253, 70, 252, 252, 255]),
    (Translate(0.0), [253, 82, 0, 0, 255]),
    (Turn(0.0), [253, 82, 0, 0, 255]),
], ids=["1ft", "back-half-ft", "left-quarter", "right-quarter", "clipped", "zero", "zero-turn"])
def test_layout_matches_thesis(command, expected):
    assert list(encode(command)) == expected


@given(st.one_of(st.just(0.0), st.floats(-3.0, 3.0).filter(lambda v: abs(v) > 1e-300)),
       st.booleans())
def test_encoding_equals_the_matlab_transcription(value, turn):
    command = Turn(value) if turn else Translate(value * FOOT_M)
    fs = (0.0, value) if turn else (value, 0.0)
    assert encode(command) == matlab_send_command(fs)


@given(st.integers(0, 252), st.sampled_from("FBLR"))
def test_packet_bytes_round_trip(magnitude, direction):
    packet = Packet(direction, magnitude)
    assert parse_packet(packet.to_bytes()) == packet


@given(st.floats(-0.76, 0.76, allow_nan=False), st.floats(0.2, 5.0))
def test_translate_round_trip_within_half_a_step(distance, unit_m):
    distance = distance / unit_m
    back = decode(encode(Translate(distance), unit_m), unit_m)
    assert isinstance(back, Translate)
    assert abs(back.distance - distance) <= 0.005 * FOOT_M / unit_m + 1e-12
    assert quantize(back, unit_m) == back  # quantised commands are fixed points


@given(st.floats(-2.52, 2.52, allow_nan=False).filter(lambda a: abs(a) >= 0.005))
def test_turn_round_trip_within_half_a_step(angle):
    back = decode(encode(Turn(angle)))
    assert isinstance(back, Turn) and abs(back.angle - angle) <= 0.005 + 1e-12


def test_matlab_rounding_halves_away_from_zero():
    assert magnitude_of(0.125) == 13 and magnitude_of(-0.125) == 13
    assert magnitude_of(2.515) == 252 and magnitude_of(1e9) == 252


@pytest.mark.parametrize("data, byte", [
    (bytes([252, 70, 1, 1, 255]), "byte 0 (start)"),
    (bytes([253, 71, 1, 1, 255]), "byte 1 (direction)"),
    (bytes([253, 70, 253, 253, 255]), "byte 2 (magnitude)"),
    (bytes([253, 70, 1, 2, 255]), "byte 3 (check)"),
    (bytes([253, 70, 1, 1, 254]), "byte 4 (stop)"),
    (bytes([253, 70, 1, 1]), "5 bytes, got 4"),
])
def test_bad_bytes_name_the_byte(data, byte):
    with pytest.raises(PacketError, match=byte.replace("(", r"\(").replace(")", r"\)")):
        parse_packet(data)


def test_unencodable_commands():
    with pytest.raises(PacketError, match="non-finite"):
        encode(Translate(math.inf))
    with pytest.raises(PacketError, match="batch"):
        import numpy as np

        encode(Translate(np.array([0.1, 0.2])))


def test_wheel_geometry_ticks_from_the_firmware_numbers():
    g = WheelGeometry()
    assert g.nominal_diameter_mm == pytest.approx(101.6)
    # 564 ticks per revolution of a 4-inch wheel: about 539 ticks per foot
    assert g.distance_ticks(FOOT_M) == pytest.approx(564 / (math.pi * 4 / 12))
    # odometry constant 0.10975 = 0.05 s / wheel base [ft]
    assert 0.05 / (g.wheel_base_mm / 1000 / FOOT_M) == pytest.approx(0.10975)
    assert g.turn_ticks(2 * math.pi) == pytest.approx(g.distance_ticks(math.pi * g.wheel_base_mm
                                                                      / 1000))
    assert max_distance() == pytest.approx(2.52 * FOOT_M)
