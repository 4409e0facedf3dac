"""``SegbotPlant``: the Plant protocol on Segbots (Appendix A.2.1), real or emulated.

``execute(command)`` encodes ONE 5-byte packet (:mod:`packets`) and writes the same bytes
to every robot link, as the MATLAB's ``sendCommand`` does, then waits on the injected
clock until the firmware has finished the motion: ``wait_scale * motion_time + settle``
seconds, where ``motion_time`` comes from the firmware's own control law
(:func:`firmware.motion_time`; it does not depend on the wheel size). ``poses()`` reads
the newest mocap frame after the last command and maps rigid body ``bodies[i]`` to robot i.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from ..core.commands import Command
from .clock import Clock
from .firmware import FirmwareParams, motion_time
from .links import Link
from .mocap import MocapError, MocapFrame, MocapTimeout, parse_frame, planar_pose
from .packets import PACKET_SIZE, Packet, WheelGeometry, command_of, packet_for

__all__ = ["HardwareError", "MocapSource", "SegbotPlant", "WaitModel"]


class HardwareError(RuntimeError):
    """The fleet or the mocap did not do what was needed (timeout, missing robot, write)."""


class MocapSource(Protocol):
    """The newest datagram not returned before, waiting at most ``timeout`` seconds."""

    def latest(self, timeout: float) -> bytes: ...

    def close(self) -> None: ...


@dataclass(frozen=True)
class WaitModel:
    """How long to wait after a command [s]: ``scale * firmware motion time + settle``."""

    scale: float = 1.25
    settle: float = 0.5
    geometry: WheelGeometry = field(default_factory=WheelGeometry)
    firmware: FirmwareParams = field(default_factory=FirmwareParams)

    def seconds(self, packet: Packet) -> float:
        return self.scale * motion_time(packet, self.geometry, self.firmware) + self.settle


class SegbotPlant:
    """n Segbots behind serial links, observed by motion capture.

    Parameters
    ----------
    links : open links (``links.open_link``); each gets every packet.
    mocap : where frames come from (``mocap.UdpMocapReceiver`` or ``mocap.MemoryMocap``).
    bodies : (n,) rigid-body id of each robot, in robot order.
    clock : ``now()`` / ``sleep()`` (``clock.WallClock`` on a bench).
    unit_m : metres per scenario length unit.
    mocap_format : ``"natnet"`` or ``"relay"`` (see :mod:`mocap`).
    heading_offset : added to the mocap yaw to get the robot heading [rad].
    timeout : longest wait for a mocap frame [s].
    wait : the post-command wait model.
    """

    def __init__(
        self,
        links: Sequence[Link],
        mocap: MocapSource,
        bodies: Sequence[int],
        clock: Clock,
        *,
        unit_m: float = 1.0,
        mocap_format: str = "relay",
        heading_offset: float = math.pi / 2,
        timeout: float = 1.0,
        wait: WaitModel | None = None,
    ) -> None:
        if not links:
            raise ValueError("SegbotPlant needs at least one link")
        if len(set(bodies)) != len(bodies):
            raise ValueError(f"rigid body ids must be unique, got {list(bodies)}")
        self.links = list(links)
        self.mocap = mocap
        self.bodies = [int(b) for b in bodies]
        self.clock = clock
        self.unit_m = float(unit_m)
        self.mocap_format = mocap_format
        self.heading_offset = float(heading_offset)
        self.timeout = float(timeout)
        self.wait = wait or WaitModel()
        self.packets_sent = 0
        self.clipped = 0
        self.frames_read = 0
        self.last_frame: MocapFrame | None = None
        self._poses: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    @property
    def n(self) -> int:
        return len(self.bodies)

    def execute(self, command: Command) -> None:
        """Broadcast ``command`` as one packet, then wait for the motion to end."""
        packet = packet_for(command, self.unit_m)
        data = packet.to_bytes()
        sent = command_of(packet, self.unit_m)
        if packet.magnitude == 252 and _magnitude(command) > _magnitude(sent) + 1e-9:
            self.clipped += 1
        for i, link in enumerate(self.links):
            try:
                written = link.write(data)
                flush = getattr(link, "flush", None)
                if flush is not None:
                    flush()
            except OSError as err:
                raise HardwareError(f"link {i}: write failed: {err}") from None
            if written is not None and written != PACKET_SIZE:
                raise HardwareError(f"link {i}: wrote {written} of {PACKET_SIZE} packet bytes")
        self.packets_sent += 1
        self._poses = None
        self.clock.sleep(self.wait.seconds(packet))

    def frame(self) -> MocapFrame:
        """The newest mocap frame (waits at most ``timeout``)."""
        try:
            data = self.mocap.latest(self.timeout)
        except MocapTimeout as err:
            raise HardwareError(f"mocap: {err}") from None
        try:
            frame = parse_frame(data, self.mocap_format)
        except MocapError as err:
            raise HardwareError(f"mocap: {err}") from None
        self.frames_read += 1
        self.last_frame = frame
        return frame

    def poses(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x, y, theta), each (n,), from the first mocap frame after the last command."""
        if self._poses is None:
            frame = self.frame()
            seen = frame.by_id()
            rows = []
            for robot, body_id in enumerate(self.bodies):
                body = seen.get(body_id)
                if body is None or not any(body.quaternion):
                    ids = ", ".join(str(b) for b in sorted(seen)) or "none"
                    raise HardwareError(
                        f"mocap frame {frame.frame}: rigid body {body_id} (robot {robot}) is "
                        f"not tracked; bodies seen: {ids}"
                    )
                rows.append(planar_pose(body, self.unit_m, self.heading_offset))
            x, y, theta = (np.array(c, dtype=float) for c in zip(*rows, strict=True))
            self._poses = (x, y, theta)
        x, y, theta = self._poses
        return x.copy(), y.copy(), theta.copy()

    def close(self) -> None:
        """Close every link and the mocap source."""
        for link in self.links:
            link.close()
        self.mocap.close()


def _magnitude(command: Command) -> float:
    value = getattr(command, "distance", None)
    if value is None:
        return abs(float(command.angle))  # type: ignore[union-attr]
    return abs(float(value))
