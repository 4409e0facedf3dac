"""Motion-capture frames: encode (for the emulator), parse (for the adapter), receive (UDP).

Two datagram formats, both from Appendix A.2.2:

* ``"natnet"``: the subset of a NatNet 2.x frame-of-data packet that the thesis' relay
  (``motrack_udp_MultiRB_one_client.py``, ``unPack``) reads, little-endian:
  ``int16 messageID = 7, int16 nBytes``; ``int32 frame, int32 nMarkerSets``; per marker
  set a NUL-terminated name, ``int32 nMarkers`` and ``3 float32`` per marker; ``int32
  nUnidentified`` and ``3 float32`` each; ``int32 nRigidBodies``; per rigid body ``int32
  id, 3 float32 x y z [m], 4 float32 qx qy qz qw, int32 nMarkers``, then ``3 float32``,
  one ``uint32`` id and one ``float32`` size per marker, and ``float32`` mean marker
  error. What follows the rigid bodies (skeletons, latency, ...) is ignored.
* ``"relay"``: what the relay forwards to the MATLAB on UDP port 3500: 9 float32 per
  tracked rigid body, ``id, x, y, z, qx, qy, qz, qw, frame`` (bodies with an all-zero
  quaternion, i.e. not tracked, are left out).

OptiTrack is y-up by default; the floor plane is then (x, -z), as the MATLAB maps it
(``y = -z``), and the planar heading is the yaw about +y plus ``heading_offset`` (the
MATLAB's ``90 + EA(:,1)`` degrees, ``EA = SpinCalc('QtoEA213', q)``, whose first angle is
that yaw). Motive can stream z-up instead (``up_axis="z"``): its z-up frame is the y-up
one turned +90 deg about x, ``(x, y, z) -> (x, -z, y)``, so the floor is (x, y), the yaw
is about +z (SpinCalc's 321 first angle) and the same ``heading_offset`` applies.
``tests/hardware/test_heading_reference.py`` checks both against the MATLAB, transcribed.
"""

from __future__ import annotations

import math
import socket
import struct
from dataclasses import dataclass

__all__ = [
    "Body", "MocapError", "MocapFrame", "MocapTimeout", "MemoryMocap", "UdpMocapReceiver",
    "UP_AXES", "UdpMocapSender", "body_from_planar", "encode_frame", "parse_frame", "planar_pose",
]

NATNET_FRAME = 7
_RELAY = struct.Struct("<9f")


class MocapError(ValueError):
    """A mocap datagram that cannot be parsed; the message names the byte offset."""


class MocapTimeout(TimeoutError):
    """No mocap frame arrived within the timeout."""


@dataclass(frozen=True)
class Body:
    """One rigid body: ``id``, position (x, y, z) [m], quaternion (qx, qy, qz, qw)."""

    id: int
    position: tuple[float, float, float]
    quaternion: tuple[float, float, float, float]


@dataclass(frozen=True)
class MocapFrame:
    """A frame number and the rigid bodies seen in it."""

    frame: int
    bodies: tuple[Body, ...]

    def by_id(self) -> dict[int, Body]:
        return {b.id: b for b in self.bodies}


UP_AXES = ("y", "z")


def _check_up(up_axis: str) -> None:
    if up_axis not in UP_AXES:
        raise ValueError(f"unknown mocap up axis {up_axis!r}; expected 'y' or 'z'")


def planar_pose(body: Body, unit_m: float = 1.0, heading_offset: float = math.pi / 2,
                up_axis: str = "y") -> tuple[float, float, float]:
    """(x, y, theta) on the floor [length units, rad]: yaw about the up axis + offset.

    Y-up: floor (x, -z); z-up: floor (x, y). The yaw formulas are homogeneous in the
    quaternion, so a quaternion that is not exactly unit (float32 on the wire) gives the
    yaw of its normalised rotation, as SpinCalc's (which normalises first) does.
    """
    qx, qy, qz, qw = body.quaternion
    x, y, z = body.position
    if up_axis == "y":
        yaw = math.atan2(2 * (qx * qz + qw * qy), qw * qw - qx * qx - qy * qy + qz * qz)
        return x / unit_m, -z / unit_m, yaw + heading_offset
    _check_up(up_axis)
    yaw = math.atan2(2 * (qx * qy + qw * qz), qw * qw + qx * qx - qy * qy - qz * qz)
    return x / unit_m, y / unit_m, yaw + heading_offset


def body_from_planar(id: int, x: float, y: float, theta: float, unit_m: float = 1.0,
                     heading_offset: float = math.pi / 2, height: float = 0.1,
                     up_axis: str = "y") -> Body:
    """The rigid body a robot at planar (x, y, theta) shows (inverse of :func:`planar_pose`)."""
    half = (theta - heading_offset) / 2
    s, c = math.sin(half), math.cos(half)
    if up_axis == "y":
        return Body(id, (x * unit_m, height, -y * unit_m), (0.0, s, 0.0, c))
    _check_up(up_axis)
    return Body(id, (x * unit_m, y * unit_m, height), (0.0, 0.0, s, c))


def encode_frame(frame: MocapFrame, fmt: str = "natnet") -> bytes:
    """One datagram of ``frame`` in format ``"natnet"`` or ``"relay"``."""
    if fmt == "relay":
        return b"".join(_RELAY.pack(b.id, *b.position, *b.quaternion, frame.frame)
                        for b in frame.bodies if any(b.quaternion))
    if fmt != "natnet":
        raise ValueError(f"unknown mocap format {fmt!r}; expected 'natnet' or 'relay'")
    body = [struct.pack("<iii", frame.frame, 0, 0), struct.pack("<i", len(frame.bodies))]
    for b in frame.bodies:
        body.append(struct.pack("<i3f4fi", b.id, *b.position, *b.quaternion, 0))
        body.append(struct.pack("<f", 0.0))  # mean marker error
    payload = b"".join(body)
    return struct.pack("<hh", NATNET_FRAME, min(len(payload), 32767)) + payload


class _Reader:
    """Sequential little-endian reads that fail with the offset and what was being read."""

    def __init__(self, data: bytes) -> None:
        self.data, self.offset = data, 0

    def take(self, fmt: str, what: str) -> tuple:
        size = struct.calcsize("<" + fmt)
        left = len(self.data) - self.offset
        if size > left:
            raise MocapError(
                f"NatNet frame truncated at byte {self.offset}: {what} needs {size} bytes, "
                f"{left} left"
            )
        values = struct.unpack_from("<" + fmt, self.data, self.offset)
        self.offset += size
        return values

    def count(self, what: str, limit: int = 10000) -> int:
        (n,) = self.take("i", what)
        if not 0 <= n <= limit:
            raise MocapError(f"NatNet frame: {what} at byte {self.offset - 4} is {n}, "
                             f"expected 0..{limit}")
        return n

    def name(self, what: str) -> str:
        end = self.data.find(b"\0", self.offset, self.offset + 256)
        if end < 0:
            raise MocapError(f"NatNet frame: {what} at byte {self.offset} is not NUL-terminated")
        text = self.data[self.offset:end].decode("utf-8", "replace")
        self.offset = end + 1
        return text


def _parse_natnet(data: bytes) -> MocapFrame:
    r = _Reader(data)
    message, _size = r.take("hh", "the header")
    if message != NATNET_FRAME:
        raise MocapError(f"byte 0: NatNet message id {message}, expected {NATNET_FRAME} "
                         "(frame of data)")
    (frame,) = r.take("i", "the frame number")
    for s in range(r.count("the marker set count")):
        r.name(f"marker set {s}'s name")
        r.take(f"{3 * r.count(f'marker set {s} marker count')}f", f"marker set {s}'s markers")
    r.take(f"{3 * r.count('the unidentified marker count')}f", "the unidentified markers")
    bodies = []
    for i in range(r.count("the rigid body count")):
        (id_,) = r.take("i", f"rigid body {i}'s id")
        position = r.take("3f", f"rigid body {i}'s position")
        quaternion = r.take("4f", f"rigid body {i}'s quaternion")
        markers = r.count(f"rigid body {i}'s marker count")
        r.take(f"{3 * markers}f{markers}I{markers}f", f"rigid body {i}'s markers")
        r.take("f", f"rigid body {i}'s marker error")
        bodies.append(Body(id_, position, quaternion))
    return MocapFrame(frame, tuple(bodies))


def _parse_relay(data: bytes) -> MocapFrame:
    if len(data) % _RELAY.size:
        partial = len(data) - len(data) % _RELAY.size
        raise MocapError(f"relay datagram has {len(data)} bytes, not a multiple of "
                         f"{_RELAY.size} (9 float32 per rigid body); byte {partial} starts a "
                         "partial body")
    bodies, frame = [], 0
    for i in range(len(data) // _RELAY.size):
        id_, x, y, z, qx, qy, qz, qw, number = _RELAY.unpack_from(data, i * _RELAY.size)
        at = f"relay datagram byte {i * _RELAY.size}"
        # float32 holds whole numbers exactly up to 2**24; NaN and inf are no numbers at all
        if not (math.isfinite(id_) and id_ == math.floor(id_) and 0 < id_ <= _MAX_ID):
            raise MocapError(f"{at}: rigid body id {id_} is not a whole number in "
                             f"1..{_MAX_ID}")
        if not (math.isfinite(number) and number == math.floor(number)
                and 0 <= number <= _MAX_ID):
            raise MocapError(f"{at}: frame number {number} is not a whole number in "
                             f"0..{_MAX_ID}")
        bodies.append(Body(int(id_), (x, y, z), (qx, qy, qz, qw)))
        frame = int(number)
    return MocapFrame(frame, tuple(bodies))


# Non-finite positions and quaternions are passed on: a body that is not tracked can look
# like that, and the plant treats it so (per body), rather than losing the whole frame.
#: largest rigid-body id and frame number a relay datagram's float32 holds exactly
_MAX_ID = 2**24



def parse_frame(data: bytes, fmt: str = "natnet") -> MocapFrame:
    """Parse one datagram; :class:`MocapError` names the offending byte offset."""
    if fmt == "natnet":
        return _parse_natnet(bytes(data))
    if fmt == "relay":
        return _parse_relay(bytes(data))
    raise ValueError(f"unknown mocap format {fmt!r}; expected 'natnet' or 'relay'")


class MemoryMocap:
    """An in-memory mocap stream: the emulator ``send``s datagrams, the adapter reads them.

    Keeps only the newest datagram, as a receiver that drains its socket would.
    """

    def __init__(self) -> None:
        self._latest: bytes | None = None
        self.sent = 0

    def send(self, datagram: bytes) -> None:
        self._latest = bytes(datagram)
        self.sent += 1

    def latest(self, timeout: float) -> bytes:
        """The newest datagram not returned before; :class:`MocapTimeout` if there is none."""
        if self._latest is None:
            raise MocapTimeout("no mocap frame in the in-memory stream")
        data, self._latest = self._latest, None
        return data

    def close(self) -> None:
        pass


class UdpMocapReceiver:
    """Receive mocap datagrams on ``host:port`` (UDP); keeps the newest of those queued.

    Parameters
    ----------
    port : UDP port (the MATLAB listens on 3500; 0 picks a free one, see ``port``).
    host : address to bind; ``127.0.0.1`` for a relay or emulator on the same machine.
    max_size : largest datagram [bytes].
    """

    def __init__(self, port: int, host: str = "127.0.0.1", max_size: int = 65507) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.sock.bind((host, port))
        self.port = self.sock.getsockname()[1]
        self.max_size = max_size

    def latest(self, timeout: float, max_drain: int = 10000) -> bytes:
        """The newest queued datagram, else the next to arrive within ``timeout`` [s]."""
        newest = None
        self.sock.setblocking(False)
        for _ in range(max_drain):
            try:
                newest = self.sock.recv(self.max_size)
            except BlockingIOError:
                break
        if newest is not None:
            return newest
        self.sock.settimeout(timeout)
        try:
            return self.sock.recv(self.max_size)
        except TimeoutError:
            raise MocapTimeout(f"no mocap frame on UDP port {self.port} within {timeout:g} s") \
                from None

    def close(self) -> None:
        self.sock.close()


class UdpMocapSender:
    """Send mocap datagrams to ``host:port`` (the emulator's stream; 127.0.0.1 in tests)."""

    def __init__(self, port: int, host: str = "127.0.0.1") -> None:
        self.address = (host, port)
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sent = 0

    def send(self, datagram: bytes) -> None:
        self.sock.sendto(datagram, self.address)
        self.sent += 1

    def close(self) -> None:
        self.sock.close()
