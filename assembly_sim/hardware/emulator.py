"""The emulated Segbot fleet: what stands on the bench when no robots are attached.

N :class:`firmware.SegbotFirmware` robots read the bytes the plant broadcast on their
links (each robot listens on one link; several may share one, as radios hear one
broadcast), run the firmware's 50 ms control loop as simulated time advances, and a mocap
stream publishes their poses as datagrams (:mod:`mocap`), in memory or over UDP. Driven
by a :class:`clock.ManualClock`, it runs as fast as the CPU allows and repeats exactly.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Protocol, runtime_checkable

import numpy as np

from .clock import ManualClock
from .firmware import FirmwareParams, SegbotFirmware
from .mocap import MocapFrame, body_from_planar, encode_frame
from .packets import WheelGeometry

__all__ = ["EmulatedFleet", "MocapSink", "ReadableLink"]


@runtime_checkable
class ReadableLink(Protocol):
    """The robot's end of a link: bytes waiting and a read (pyserial's API)."""

    @property
    def in_waiting(self) -> int: ...

    def read(self, size: int = 1) -> bytes: ...


class MocapSink(Protocol):
    def send(self, datagram: bytes) -> None: ...


class EmulatedFleet:
    """Emulated Segbots plus their mocap stream.

    Parameters
    ----------
    diameters_mm : (n,) actual wheel diameters [mm].
    poses : (n, 3) true start poses (x [m], y [m], theta [rad]).
    links : the links the plant writes to (read here from the robots' side).
    sink : where mocap datagrams go (``MemoryMocap`` or ``UdpMocapSender``).
    listen : (n,) link index of each robot; default robot i on link i, or all on link 0.
    bodies : (n,) rigid-body ids to publish; default 1..n (the MATLAB's ``id`` = robot).
    geometry, params : the firmware's nominal geometry and constants.
    slip : wheel slip std per control period (actuation noise, see :mod:`firmware`).
    mocap_noise : std of the published position [m]; ``heading_noise`` of the heading [rad].
    mocap_format : ``"natnet"`` or ``"relay"``.
    heading_offset : the adapter's yaw-to-heading offset [rad] (published consistently).
    up_axis : the mocap's vertical axis, ``"y"`` or ``"z"`` (see :mod:`mocap`).
    rng : generator for slip and mocap noise (required if any noise is set).
    """

    def __init__(
        self,
        diameters_mm: Sequence[float],
        poses: np.ndarray,
        links: Sequence[ReadableLink],
        sink: MocapSink,
        *,
        listen: Sequence[int] | None = None,
        bodies: Sequence[int] | None = None,
        geometry: WheelGeometry | None = None,
        params: FirmwareParams | None = None,
        slip: float = 0.0,
        mocap_noise: float = 0.0,
        heading_noise: float = 0.0,
        mocap_format: str = "relay",
        heading_offset: float = math.pi / 2,
        up_axis: str = "y",
        rng: np.random.Generator | None = None,
    ) -> None:
        n = len(diameters_mm)
        poses = np.asarray(poses, dtype=float)
        if poses.shape != (n, 3):
            raise ValueError(f"poses must have shape ({n}, 3), got {poses.shape}")
        if (slip > 0 or mocap_noise > 0 or heading_noise > 0) and rng is None:
            raise ValueError("emulator noise needs an injected np.random.Generator")
        if listen is None:
            listen = list(range(n)) if len(links) == n else [0] * n
        if len(listen) != n or any(not 0 <= i < len(links) for i in listen):
            raise ValueError(f"listen must give each of the {n} robots a link 0..{len(links) - 1}")
        self.links = list(links)
        self.listen = list(listen)
        self.sink = sink
        self.bodies = list(bodies) if bodies is not None else list(range(1, n + 1))
        self.params = params or FirmwareParams()
        self.robots = [
            SegbotFirmware(float(d), tuple(p), geometry or WheelGeometry(), self.params,
                           slip, rng)
            for d, p in zip(diameters_mm, poses, strict=True)
        ]
        self.mocap_noise, self.heading_noise = float(mocap_noise), float(heading_noise)
        self.mocap_format = mocap_format
        self.heading_offset = float(heading_offset)
        self.up_axis = up_axis
        self.rng = rng
        self.time = 0.0
        self.ticks = 0
        self.frame_number = 0
        self.bytes_received = [0] * len(self.links)

    @property
    def eps(self) -> np.ndarray:
        """(n,) true wheel scales D / D_nominal."""
        return np.array([r.eps for r in self.robots])

    def true_poses(self) -> np.ndarray:
        """(n, 3) true (x [m], y [m], theta [rad])."""
        return np.array([r.pose for r in self.robots])

    def attach(self, clock: ManualClock) -> EmulatedFleet:
        """Advance with ``clock``, and publish the first frame now."""
        clock.listen(self.advance_to)
        self.time = clock.now()
        self.publish()
        return self

    def poll(self) -> None:
        """Deliver the bytes waiting on every link to the robots listening on it."""
        for index, link in enumerate(self.links):
            waiting = link.in_waiting
            if not waiting:
                continue
            data = link.read(waiting)
            self.bytes_received[index] += len(data)
            for robot, heard in zip(self.robots, self.listen, strict=True):
                if heard == index:
                    robot.receive(data)

    def advance_to(self, t: float) -> None:
        """Read the links, run the firmware's control periods up to time ``t`` [s], publish."""
        self.poll()
        period = self.params.period
        steps = int(math.floor((t - self.time) / period + 1e-9))
        for _ in range(max(steps, 0)):
            for robot in self.robots:
                robot.tick()
            self.ticks += 1
        self.time += max(steps, 0) * period
        self.publish()

    def _rng(self) -> np.random.Generator:
        """The noise generator (the constructor requires one when any noise is set)."""
        if self.rng is None:
            raise ValueError("emulator noise needs an rng (np.random.Generator)")
        return self.rng

    def frame(self) -> MocapFrame:
        """The mocap frame of the current true poses (with mocap noise, if set)."""
        bodies = []
        for body_id, robot in zip(self.bodies, self.robots, strict=True):
            x, y, theta = robot.pose
            if self.mocap_noise > 0:
                dx, dy = self._rng().normal(0.0, self.mocap_noise, 2)
                x, y = x + float(dx), y + float(dy)
            if self.heading_noise > 0:
                theta += float(self._rng().normal(0.0, self.heading_noise))
            bodies.append(body_from_planar(body_id, x, y, theta, 1.0, self.heading_offset,
                                           up_axis=self.up_axis))
        self.frame_number += 1
        return MocapFrame(self.frame_number, tuple(bodies))

    def publish(self) -> None:
        """Send one mocap datagram of the current poses."""
        self.sink.send(encode_frame(self.frame(), self.mocap_format))
