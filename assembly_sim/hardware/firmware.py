"""An emulation of the Segbot firmware (Appendix A.2.3): packet parser and motion execution.

**Parser** (the UART receive interrupt ``USCI0RX_ISR``): idle until a start byte (253, or
126, which the firmware also accepts); then store bytes until the stop byte 255 completes
the message, or drop it when it grows too long. A completed payload must be exactly
``direction, magnitude, check`` (:func:`packets.parse_packet` rules) or it is rejected and
counted. One deliberate difference: a 253 inside a message restarts it (the firmware would
store it as data and later reject the payload); no valid payload byte is 253, so valid
packets are read the same either way and a packet after garbage is never lost.

**Motion** (``main`` and the 50 ms ``Timer_A`` branch): a new message zeroes the
odometry ``DISTpos`` [ft] and ``THETApos`` [rad] and sets the mode from its non-zero
value. Every 50 ms, driving: ``vref = dist - DISTpos`` [ft/s] until ``|dist - DISTpos| <
0.025 ft``; turning: ``tref = 0.35 (turn - THETApos)`` until ``|turn - THETApos| < 0.05
rad``. The motor PI loop is taken as tracking its references exactly, so the wheels run
at ``vref -/+ tref / 2`` (left, right). Odometry integrates whole encoder ticks with the
*nominal* wheel radius; the ground sees the *actual* radius, so a robot with wheel
diameter D drives and turns ``eps = D / D_nominal`` times what its firmware believes.
Actuation noise is wheel slip: each wheel's ground travel in a 50 ms tick is multiplied
by ``1 + slip N(0, 1)`` (drawn from the injected generator); encoders do not see it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .packets import FOOT_M, START, STOP, Packet, PacketError, WheelGeometry, parse_packet

__all__ = ["FirmwareParams", "PacketParser", "SegbotFirmware", "motion_time"]

#: the firmware's second start byte
ALT_START = 126
#: longest payload kept before a message is dropped [bytes]
MAX_PAYLOAD = 16


class PacketParser:
    """Byte stream in, packets out: the firmware's receive state machine (see module doc).

    ``rejected`` counts completed messages whose payload was not a valid packet;
    ``overflows`` counts messages dropped for length; ``last_error`` says why.
    """

    def __init__(self) -> None:
        self._started = False
        self._payload = bytearray()
        self.rejected = 0
        self.overflows = 0
        self.last_error = ""

    def feed(self, data: bytes) -> list[Packet]:
        """Consume ``data`` and return the packets it completed, in order."""
        out: list[Packet] = []
        for byte in bytes(data):
            if byte == START:
                self._started, self._payload = True, bytearray()
            elif not self._started:
                if byte == ALT_START:
                    self._started, self._payload = True, bytearray()
            elif byte == STOP:
                self._started = False
                packet = self._complete(bytes(self._payload))
                if packet is not None:
                    out.append(packet)
            elif len(self._payload) >= MAX_PAYLOAD:
                self._started = False
                self.overflows += 1
                self.last_error = f"message longer than {MAX_PAYLOAD} bytes dropped"
            else:
                self._payload.append(byte)
        return out

    def _complete(self, payload: bytes) -> Packet | None:
        try:
            return parse_packet(bytes((START, *payload, STOP)))
        except PacketError as err:
            self.rejected += 1
            self.last_error = str(err)
            return None


@dataclass(frozen=True)
class FirmwareParams:
    """The firmware's control constants (Appendix A.2.3), in its units.

    Parameters
    ----------
    period : control period [s] (every 10th 5 ms timer interrupt).
    dist_tol : a drive ends when ``|dist - DISTpos|`` falls below this [ft].
    turn_tol : a turn ends when ``|turn - THETApos|`` falls below this [rad].
    turn_gain : ``tref = turn_gain * angle error`` [ft/s per rad].
    max_ticks : safety bound on control periods per command (a stuck motion ends).
    """

    period: float = 0.05
    dist_tol: float = 0.025
    turn_tol: float = 0.05
    turn_gain: float = 0.35
    max_ticks: int = 2000


@dataclass
class SegbotFirmware:
    """One emulated Segbot: parser, firmware motion loop and its true pose.

    Parameters
    ----------
    diameter_mm : the robot's actual wheel diameter [mm].
    pose : true (x [m], y [m], theta [rad]) on the floor; updated as it moves.
    geometry : nominal geometry the firmware computes with.
    params : firmware constants.
    slip : relative std of each wheel's ground travel per control period (0: exact).
    rng : generator for the slip noise (required when ``slip > 0``).
    """

    diameter_mm: float
    pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    geometry: WheelGeometry = field(default_factory=WheelGeometry)
    params: FirmwareParams = field(default_factory=FirmwareParams)
    slip: float = 0.0
    rng: np.random.Generator | None = None

    def __post_init__(self) -> None:
        if self.slip > 0 and self.rng is None:
            raise ValueError("slip > 0 needs an injected np.random.Generator")
        self.parser = PacketParser()
        self.mode = 0  # 0 idle, 1 drive, 2 turn (the firmware's WiFicmdFlag)
        self.dist = 0.0  # ft
        self.turn = 0.0  # rad
        self.dist_pos = 0.0  # ft, odometry
        self.theta_pos = 0.0  # rad, odometry
        self.counts = [0, 0]  # encoder counts, left and right
        self.wheel_angle = [0.0, 0.0]  # rad
        self.ticks_in_command = 0
        self.received: list[Packet] = []

    @property
    def eps(self) -> float:
        """The wheel scale D / D_nominal."""
        return self.diameter_mm / self.geometry.nominal_diameter_mm

    @property
    def busy(self) -> bool:
        return self.mode != 0

    def receive(self, data: bytes) -> None:
        """Bytes from the radio: parse them and start the last completed command."""
        for packet in self.parser.feed(data):
            self.received.append(packet)
            self.start(packet)

    def start(self, packet: Packet) -> None:
        """``main``'s ``newmsg`` branch: zero the odometry, pick the mode."""
        value = packet.value
        self.dist, self.turn = (0.0, value) if packet.is_turn else (value, 0.0)
        self.dist_pos = self.theta_pos = 0.0
        self.ticks_in_command = 0
        if self.dist != 0.0:
            self.mode = 1
        elif self.turn != 0.0:
            self.mode = 2

    def _references(self) -> tuple[float, float]:
        """(vref [ft/s], tref [ft/s]) for this period; ends the motion when within tolerance."""
        p = self.params
        if self.mode == 1:
            to_go = self.dist - self.dist_pos
            if abs(to_go) < p.dist_tol:
                self.mode = 0
                return 0.0, 0.0
            return to_go, 0.0
        if self.mode == 2:
            error = self.turn - self.theta_pos
            if abs(error) < p.turn_tol:
                self.mode = 0
                return 0.0, 0.0
            return 0.0, p.turn_gain * error
        return 0.0, 0.0

    def tick(self) -> None:
        """One 50 ms control period: references, wheels, encoders, odometry, true pose."""
        vref, tref = self._references()
        if self.mode == 0:
            return
        self.ticks_in_command += 1
        if self.ticks_in_command > self.params.max_ticks:
            self.mode = 0
            return
        g, dt = self.geometry, self.params.period
        r_nom_ft = g.nominal_diameter_mm / 2000 / FOOT_M
        base_ft = g.wheel_base_mm / 1000 / FOOT_M
        ground = []
        odo = []
        for side, speed in enumerate((vref - tref / 2, vref + tref / 2)):
            turned = speed * dt / r_nom_ft  # wheel rotation [rad]
            self.wheel_angle[side] += turned
            count = math.floor(self.wheel_angle[side] * g.ticks_per_rev / (2 * math.pi))
            odo.append((count - self.counts[side]) * 2 * math.pi / g.ticks_per_rev * r_nom_ft)
            self.counts[side] = count
            travel = turned * self.diameter_mm / 2000  # on the floor [m]
            if self.slip > 0:
                assert self.rng is not None  # the constructor requires one when slip > 0
                travel *= 1.0 + self.slip * float(self.rng.standard_normal())
            ground.append(travel)
        self.dist_pos += (odo[0] + odo[1]) / 2
        self.theta_pos += (odo[1] - odo[0]) / base_ft
        ds = (ground[0] + ground[1]) / 2
        dtheta = (ground[1] - ground[0]) / (g.wheel_base_mm / 1000)
        x, y, theta = self.pose
        mid = theta + dtheta / 2
        self.pose = (x + ds * math.cos(mid), y + ds * math.sin(mid), theta + dtheta)


def motion_time(packet: Packet, geometry: WheelGeometry | None = None,
                params: FirmwareParams | None = None) -> float:
    """How long the firmware runs ``packet`` [s]: a noise-free nominal robot, simulated.

    Wheel size and slip do not change it: the firmware stops on its own odometry, which
    counts encoder ticks the same for every wheel size.
    """
    geometry = geometry or WheelGeometry()
    params = params or FirmwareParams()
    robot = SegbotFirmware(geometry.nominal_diameter_mm, geometry=geometry, params=params)
    robot.start(packet)
    ticks = 0
    while robot.busy and ticks <= params.max_ticks:
        robot.tick()
        ticks += 1
    return ticks * params.period
