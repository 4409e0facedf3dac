"""``SegbotPlant``: the Plant protocol on Segbots (Appendix A.2.1), real or emulated.

``execute(command)`` encodes ONE 5-byte packet (:mod:`packets`) and writes the same bytes
to every robot link, as the MATLAB's ``sendCommand`` does, then waits on the injected
clock. Two wait models (``hardware.timing``):

* ``"firmware"`` (:class:`WaitModel`, the default): ``wait_scale * motion_time + settle``
  seconds, where ``motion_time`` comes from the firmware's own control law
  (:func:`firmware.motion_time`; it does not depend on the wheel size), so every motion
  ends before the next packet;
* ``"matlab"`` (:class:`FixedWait`): the MATLAB's fixed ``CL.turnwait = CL.straightwait
  = 3.0`` s. A quarter turn takes the firmware 4.4 s and a 2.52 ft drive 4.55 s, so
  longer motions are cut short: the next packet zeroes the robot's odometry and gives it
  a new target (:meth:`firmware.SegbotFirmware.start`), as on the real robots.

``poses()`` reads mocap frames after the last command and maps rigid body ``bodies[i]``
to robot i. Like the MATLAB it keeps each robot's last pose, and only takes a body that
is tracked (non-zero quaternion, finite numbers), one of ``bodies`` (the MATLAB's ``0 <
id <= nRobots``) and inside the workspace (its ``|x| < xLim, |y| < yLim``). Unlike the
MATLAB it never answers with a pose older than the last command: a robot not seen since
then is *stale*. The plant polls the stream (every ``poll`` s) until every robot has been
seen; if one stays missing for longer than ``stale_after`` s, commanding pauses with a
logged warning, and then either resumes when the robot is back (``on_stale = "pause"``,
giving up after ``stale_limit`` s) or stops the run at once (``"stop"``). Either way no
command is ever computed from a stale pose. Every packet, frame and pause goes to the
optional :class:`runlog.RunLog`.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Literal, Protocol

import numpy as np

from ..core.commands import Command, Turn
from ..core.errors import RunError
from .clock import Clock
from .firmware import FirmwareParams, motion_time
from .links import Link
from .mocap import Body, MocapError, MocapFrame, MocapTimeout, parse_frame, planar_pose
from .packets import PACKET_SIZE, Packet, WheelGeometry, command_of, packet_for

if TYPE_CHECKING:
    from .runlog import RunLog

__all__ = ["MATLAB_WAIT", "FixedWait", "HardwareError", "MocapSource", "SegbotPlant", "Wait",
           "WaitModel"]

log = logging.getLogger("assembly_sim.hardware")

#: the MATLAB's ``CL.turnwait`` and ``CL.straightwait`` [s]
MATLAB_WAIT = 3.0


class HardwareError(RunError):
    """The fleet or the mocap did not do what was needed (timeout, missing robot, write).

    A :class:`RunError`: the command line ends with exit code 3.
    """


class MocapSource(Protocol):
    """The newest datagram not returned before, waiting at most ``timeout`` seconds."""

    def latest(self, timeout: float) -> bytes: ...

    def close(self) -> None: ...


class Wait(Protocol):
    """How long to wait after sending ``packet`` [s]."""

    def seconds(self, packet: Packet) -> float: ...


@dataclass(frozen=True)
class WaitModel:
    """How long to wait after a command [s]: ``scale * firmware motion time + settle``."""

    scale: float = 1.25
    settle: float = 0.5
    geometry: WheelGeometry = field(default_factory=WheelGeometry)
    firmware: FirmwareParams = field(default_factory=FirmwareParams)

    def seconds(self, packet: Packet) -> float:
        return self.scale * motion_time(packet, self.geometry, self.firmware) + self.settle


@dataclass(frozen=True)
class FixedWait:
    """Wait ``seconds_after`` after every command, however long the motion (the MATLAB)."""

    seconds_after: float = MATLAB_WAIT

    def seconds(self, packet: Packet) -> float:
        return self.seconds_after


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
    up_axis : the mocap's vertical axis, ``"y"`` (OptiTrack's default) or ``"z"``.
    timeout : longest wait for the first mocap frame after a command [s].
    wait : the post-command wait model (:class:`WaitModel` or :class:`FixedWait`).
    workspace : (x_lim, y_lim) [length units]: bodies outside ``|x| < x_lim, |y| < y_lim``
        are ignored (the MATLAB's filter); ``None``: no limit.
    stale_after : a robot missing for longer than this pauses commanding [s].
    on_stale : ``"pause"`` (wait for it, up to ``stale_limit`` s) or ``"stop"``.
    stale_limit : longest pause before the run stops [s].
    poll : interval between mocap reads while waiting for a robot [s].
    runlog : where every packet, frame and pause is recorded (settable later).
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
        up_axis: str = "y",
        timeout: float = 1.0,
        wait: Wait | None = None,
        workspace: tuple[float, float] | None = None,
        stale_after: float = 0.5,
        on_stale: Literal["pause", "stop"] = "pause",
        stale_limit: float = 30.0,
        poll: float = 0.05,
        runlog: RunLog | None = None,
    ) -> None:
        if not links:
            raise ValueError("SegbotPlant needs at least one link")
        if len(set(bodies)) != len(bodies):
            raise ValueError(f"rigid body ids must be unique, got {list(bodies)}")
        if on_stale not in ("pause", "stop"):
            raise ValueError(f"on_stale must be 'pause' or 'stop', got {on_stale!r}")
        if not poll > 0:
            raise ValueError(f"poll must be positive, got {poll}")
        self.links = list(links)
        self.mocap = mocap
        self.bodies = [int(b) for b in bodies]
        self.clock = clock
        self.unit_m = float(unit_m)
        self.mocap_format = mocap_format
        self.heading_offset = float(heading_offset)
        self.up_axis = up_axis
        self.timeout = float(timeout)
        self.wait: Wait = wait or WaitModel()
        self.workspace = workspace
        self.stale_after = float(stale_after)
        self.on_stale = on_stale
        self.stale_limit = float(stale_limit)
        self.poll = float(poll)
        self.runlog = runlog
        self.packets_sent = 0
        self.clipped = 0
        self.frames_read = 0
        self.pauses = 0
        self.paused_seconds = 0.0
        self.last_frame: MocapFrame | None = None
        n = len(self.bodies)
        self._pose = np.full((n, 3), np.nan)  # last accepted pose of each robot
        self._seen = np.full(n, -1)  # packets_sent when it was last accepted; -1: never
        self._frame_at = -math.inf  # clock time of the last frame read
        self._no_frame = "no mocap frame yet"
        self._outside: list[int] = []  # our bodies the workspace filter dropped, last frame
        self._poses: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
        self._index = {b: i for i, b in enumerate(self.bodies)}

    @property
    def n(self) -> int:
        return len(self.bodies)

    def execute(self, command: Command) -> None:
        """Broadcast ``command`` as one packet, then wait (:attr:`wait`)."""
        packet = packet_for(command, self.unit_m)
        data = packet.to_bytes()
        sent = command_of(packet, self.unit_m)
        for i, link in enumerate(self.links):
            try:
                written = link.write(data)
                flush = getattr(link, "flush", None)
                if flush is not None:
                    flush()
            except OSError as err:
                self._fail(f"link {i}: write failed: {err}")
            if written is not None and written != PACKET_SIZE:
                self._fail(f"link {i}: wrote {written} of {PACKET_SIZE} packet bytes")
        if packet.magnitude == 252 and _magnitude(command) > _magnitude(sent) + 1e-9:
            self.clipped += 1
        self.packets_sent += 1
        if self.runlog is not None:
            self.runlog.command(data, sent, t=self.clock.now(), links=len(self.links))
        self._poses = None
        self.clock.sleep(self.wait.seconds(packet))

    def _fail(self, message: str) -> None:
        if self.runlog is not None and not self.runlog.closed:
            self.runlog.event("error", message, t=self.clock.now())
        raise HardwareError(message) from None

    # -- mocap ---------------------------------------------------------------------------
    def _read(self, timeout: float) -> MocapFrame | None:
        """The newest frame, accepted into the robots' poses; None if none came in time."""
        try:
            data = self.mocap.latest(timeout)
        except MocapTimeout as err:
            self._no_frame = str(err)
            return None
        try:
            frame = parse_frame(data, self.mocap_format)
        except MocapError as err:
            self._fail(f"mocap: {err}")
        self.frames_read += 1
        self.last_frame = frame
        self._frame_at = self.clock.now()
        self._accept(frame)
        return frame

    def frame(self, timeout: float | None = None) -> MocapFrame:
        """The newest mocap frame (waits at most ``timeout``, default :attr:`timeout`)."""
        frame = self._read(self.timeout if timeout is None else timeout)
        if frame is None:
            raise HardwareError(f"mocap: {self._no_frame}")
        return frame

    def _usable(self, body: Body) -> tuple[float, float, float] | str:
        """The planar pose of ``body``, or why the MATLAB's filter drops it."""
        if not any(body.quaternion):
            return "untracked"  # the relay's all-zero quaternion
        if not all(map(math.isfinite, (*body.position, *body.quaternion))):
            return "not finite"
        pose = planar_pose(body, self.unit_m, self.heading_offset, self.up_axis)
        if self.workspace is not None:
            x_lim, y_lim = self.workspace
            if not (abs(pose[0]) < x_lim and abs(pose[1]) < y_lim):
                return "outside"
        return pose

    def _accept(self, frame: MocapFrame) -> None:
        fresh = np.zeros(self.n, dtype=bool)
        self._outside = []
        for body in frame.bodies:
            robot = self._index.get(body.id)
            if robot is None:
                continue  # not one of ours (the MATLAB's id range)
            pose = self._usable(body)
            if isinstance(pose, str):
                if pose == "outside":
                    self._outside.append(body.id)
                continue
            self._pose[robot] = pose
            self._seen[robot] = self.packets_sent
            fresh[robot] = True
        if self.runlog is not None:
            poses = [self._pose[i].tolist() if fresh[i] else None for i in range(self.n)]
            self.runlog.frame(frame, poses, t=self._frame_at)

    def _missing(self) -> list[int]:
        """Robots not seen since the last packet was sent."""
        return [i for i in range(self.n) if self._seen[i] < self.packets_sent]

    def _describe(self, missing: list[int], began: float) -> str:
        now = self.clock.now()
        names = ", ".join(f"rigid body {self.bodies[i]} (robot {i})" for i in missing)
        frame = self.last_frame
        if frame is None or self._frame_at < began:
            return (f"mocap: no mocap frame for {now - began:.3g} s ({self._no_frame}); "
                    f"waiting for {names}")
        seen = ", ".join(str(b) for b in sorted(frame.by_id())) or "none"
        if self._outside:
            seen += (" (outside hardware.workspace_ft: "
                     + ", ".join(str(b) for b in sorted(self._outside)) + ")")
        verb = "is" if len(missing) == 1 else "are"
        return (f"mocap frame {frame.frame}: {names} {verb} not tracked for "
                f"{now - began:.3g} s; bodies seen: {seen}")

    def _refresh(self) -> None:
        """Read frames until every robot has been seen since the last packet (see doc)."""
        began = self.clock.now()
        self._read(self.timeout)
        paused_at: float | None = None
        while missing := self._missing():
            now = self.clock.now()
            if now - began > self.stale_after:
                if paused_at is None:
                    paused_at = now
                    self.pauses += 1
                    message = self._describe(missing, began)
                    if self.on_stale == "stop":
                        self._stop(f"{message} (> hardware.stale_after = "
                                   f"{self.stale_after:g} s); stopped, as hardware.on_stale "
                                   "= 'stop'")
                    log.warning("paused: %s; waiting up to %g s", message, self.stale_limit)
                    if self.runlog is not None:
                        self.runlog.event("pause", message, t=now, robots=missing)
                elif now - paused_at > self.stale_limit:
                    self.paused_seconds += now - paused_at
                    self._stop(f"{self._describe(missing, began)}; gave up after "
                               f"{self.stale_limit:g} s (hardware.stale_limit)")
            self.clock.sleep(self.poll)
            self._read(self.poll)
        if paused_at is not None:
            now = self.clock.now()
            self.paused_seconds += now - paused_at
            message = f"every robot tracked again after a {now - paused_at:.3g} s pause"
            log.warning("resumed: %s", message)
            if self.runlog is not None:
                self.runlog.event("resume", message, t=now)

    def _stop(self, message: str) -> None:
        if self.runlog is not None and not self.runlog.closed:
            self.runlog.event("stop", message, t=self.clock.now())
        raise HardwareError(message) from None

    def poses(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(x, y, theta), each (n,): every robot as seen since the last command."""
        if self._poses is None:
            self._refresh()
            x, y, theta = (self._pose[:, k].copy() for k in range(3))
            self._poses = (x, y, theta)
        x, y, theta = self._poses
        return x.copy(), y.copy(), theta.copy()

    def close(self) -> None:
        """Close every link and the mocap source (each even if another fails)."""
        errors = []
        for link in self.links:
            try:
                link.close()
            except OSError as err:
                errors.append(err)
        try:
            self.mocap.close()
        except OSError as err:
            errors.append(err)
        if errors:
            raise HardwareError(f"closing the hardware: {errors[0]}")


def _magnitude(command: Command) -> float:
    if isinstance(command, Turn):
        return abs(float(command.angle))
    return abs(float(command.distance))
