"""The 5-byte Segbot command packet of the thesis' MATLAB ``sendCommand`` (Appendix A.2.1).

Byte layout (every robot receives the same bytes)::

    byte 0   253                  start byte
    byte 1   'F' 'B' 'L' 'R'      forward, backward (translate), left, right (turn)
    byte 2   m = min(252, round(100 |v|))   magnitude
    byte 3   m again              check copy ("ERROR CHECKING" in the MATLAB)
    byte 4   255                  stop byte

``v`` is a distance in **feet** for F/B and an angle in **radians** for L/R: the MATLAB's
``Fs = [dpos*ft2rev, dth*oneTurn]`` with ``ft2rev = oneTurn = 1`` and a workspace in feet
(its mocap reader multiplies metres by 3.2808399). So one magnitude step is 0.01 ft
(3.048 mm) or 0.01 rad, and the largest command is 2.52 ft (0.768 m) or 2.52 rad. The
magnitude never reaches 253 or 255, so a payload byte can never be taken for a start or a
stop byte. MATLAB's ``round`` rounds halves away from zero; so does :func:`magnitude_of`.
A zero command (``Fs = [0, 0]``) falls through to the MATLAB's last branch and is sent as
``'R', 0``; it decodes to ``Translate(0.0)`` ("stand still").

The robot converts the magnitude to encoder ticks from its (nominal) wheel geometry:
:class:`WheelGeometry` states those numbers, taken from the firmware (Appendix A.2.3):
564 ticks per wheel revolution, wheel radius 2/12 ft (diameter 101.6 mm) and the odometry
constant ``0.10975 = 0.05 s / wheel base`` (wheel base 0.4556 ft = 138.9 mm). That is 538.6
ticks per foot, which is what the MATLAB's comment ``ft2rev = 1; %540 ticks per revolution``
appears to mean (one foot of travel, about 540 ticks).

Scenario commands are in scenario length units; ``unit_m`` says how many metres one unit
is (1.0: the scenario is in metres).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..core.commands import Command, Translate, Turn
from ..core.wire import FOOT_M, MAX_MAGNITUDE, SCALE, max_distance

__all__ = [
    "BACKWARD", "FOOT_M", "FORWARD", "LEFT", "MAX_MAGNITUDE", "PACKET_SIZE", "RIGHT",
    "START", "STOP", "Packet", "PacketError", "WheelGeometry", "decode", "encode",
    "magnitude_of", "max_distance", "packet_for", "quantize",
]

START = 253
STOP = 255
PACKET_SIZE = 5
FORWARD, BACKWARD, LEFT, RIGHT = (ord(c) for c in "FBLR")
_NAMES = {FORWARD: "F", BACKWARD: "B", LEFT: "L", RIGHT: "R"}


class PacketError(ValueError):
    """A byte string that is not a valid Segbot packet; the message names the byte."""


@dataclass(frozen=True)
class WheelGeometry:
    """The robot's nominal wheel geometry, as its firmware assumes it.

    Parameters
    ----------
    nominal_diameter_mm : wheel diameter the firmware's odometry assumes [mm] (2 x 2/12 ft).
    ticks_per_rev : encoder ticks per wheel revolution (the firmware's 564).
    wheel_base_mm : distance between the two wheels [mm] (firmware: 0.05 / 0.10975 ft).
    """

    nominal_diameter_mm: float = 4 * 25.4
    ticks_per_rev: int = 564
    wheel_base_mm: float = 0.05 / 0.10975 * FOOT_M * 1000

    def distance_ticks(self, distance_m: float) -> float:
        """Encoder ticks each wheel turns to drive ``distance_m`` metres (signed)."""
        return distance_m / (math.pi * self.nominal_diameter_mm / 1000) * self.ticks_per_rev

    def turn_ticks(self, angle: float) -> float:
        """Encoder ticks of the right wheel to turn in place by ``angle`` rad (left: minus)."""
        arc_m = angle * self.wheel_base_mm / 2000
        return self.distance_ticks(arc_m)


@dataclass(frozen=True)
class Packet:
    """One decoded packet: ``direction`` in ``"FBLR"`` and ``magnitude`` 0..252.

    ``value`` is the signed quantity it commands: feet for F/B, radians for L/R (L and F
    positive; L turns counter-clockwise).
    """

    direction: str
    magnitude: int

    @property
    def is_turn(self) -> bool:
        return self.direction in "LR"

    @property
    def value(self) -> float:
        sign = 1.0 if self.direction in "FL" else -1.0
        return sign * self.magnitude / SCALE

    def to_bytes(self) -> bytes:
        m = self.magnitude
        return bytes((START, ord(self.direction), m, m, STOP))


def magnitude_of(value: float) -> int:
    """``min(252, round(100 |value|))`` with MATLAB's rounding (halves away from zero).

    >>> magnitude_of(0.125), magnitude_of(-0.135), magnitude_of(9.0)
    (13, 14, 252)
    """
    if not math.isfinite(value):
        raise PacketError(f"cannot encode a non-finite command value {value!r}")
    a = abs(value) * SCALE
    whole = math.floor(a)
    if a - whole >= 0.5:
        whole += 1
    return min(MAX_MAGNITUDE, int(whole))


def packet_for(command: Command, unit_m: float = 1.0) -> Packet:
    """The packet the MATLAB's ``sendCommand`` builds for ``command``.

    Parameters
    ----------
    command : ``Turn(angle)`` [rad] or ``Translate(distance)`` [scenario length units].
    unit_m : metres per scenario length unit.
    """
    if isinstance(command, Translate):
        distance = command.distance
        if not isinstance(distance, (int, float)):
            if getattr(distance, "ndim", 1) != 0:
                raise PacketError("a Segbot packet carries one translation, not a batch")
            distance = float(distance)
        distance = float(distance)
        feet = distance * unit_m / FOOT_M
        if distance > 0:  # the sign of the command itself, even if feet underflows to 0
            return Packet("F", magnitude_of(feet))
        if distance < 0:
            return Packet("B", magnitude_of(feet))
        return Packet("R", 0)
    if isinstance(command, Turn):
        angle = float(command.angle)
        if not math.isfinite(angle):
            raise PacketError(f"cannot encode a non-finite turn {angle!r}")
        return Packet("L" if angle > 0 else "R", magnitude_of(angle))
    raise PacketError(f"not a Segbot command: {command!r}")


def encode(command: Command, unit_m: float = 1.0) -> bytes:
    """The 5 bytes broadcast for ``command`` (see the module docstring for the layout).

    >>> list(encode(Translate(0.3048)))       # one foot forward
    [253, 70, 100, 100, 255]
    >>> list(encode(Turn(-1.5708)))
    [253, 82, 157, 157, 255]
    """
    return packet_for(command, unit_m).to_bytes()


def parse_packet(data: bytes) -> Packet:
    """Check the 5 bytes of one packet and return it; :class:`PacketError` names the byte."""
    data = bytes(data)
    if len(data) != PACKET_SIZE:
        raise PacketError(f"a Segbot packet has {PACKET_SIZE} bytes, got {len(data)}")
    start, direction, magnitude, check, stop = data
    if start != START:
        raise PacketError(f"byte 0 (start) is {start}, expected {START}")
    if direction not in _NAMES:
        raise PacketError(
            f"byte 1 (direction) is {direction}, expected one of 70 'F', 66 'B', 76 'L', 82 'R'"
        )
    if magnitude > MAX_MAGNITUDE:
        raise PacketError(f"byte 2 (magnitude) is {magnitude}, expected 0..{MAX_MAGNITUDE}")
    if check != magnitude:
        raise PacketError(f"byte 3 (check) is {check}, expected a copy of byte 2 ({magnitude})")
    if stop != STOP:
        raise PacketError(f"byte 4 (stop) is {stop}, expected {STOP}")
    return Packet(_NAMES[direction], magnitude)


def command_of(packet: Packet, unit_m: float = 1.0) -> Command:
    """The command a packet carries, in scenario units; zero magnitude is ``Translate(0.0)``."""
    if packet.magnitude == 0:
        return Translate(0.0)
    if packet.is_turn:
        return Turn(packet.value)
    return Translate(packet.value * FOOT_M / unit_m)


def decode(data: bytes, unit_m: float = 1.0) -> Command:
    """The command of 5 packet bytes (quantised: what the robots execute)."""
    return command_of(parse_packet(data), unit_m)


def quantize(command: Command, unit_m: float = 1.0) -> Command:
    """``command`` as the robots receive it: rounded to 0.01 ft / 0.01 rad, clipped at 252."""
    return decode(encode(command, unit_m), unit_m)
