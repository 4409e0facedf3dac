"""Segbot packets over a real pseudo-terminal, opened by path as a radio's serial port.

``os.openpty`` gives a kernel tty pair: the plant opens the slave by its path with pyserial
(as it would open ``/dev/ttyUSB0`` or ``COM15``), the emulated robots read the master.
The kernel's tty layer then sits between them, so these tests catch what ``loop://`` and
in-memory links cannot: line-discipline mangling of bytes such as LF, CR, XON and XOFF,
port settings, write timeouts and a port that vanishes under the plant.
"""

import errno
import fcntl
import math
import os
import select
import struct
import sys
import termios

import numpy as np
import pytest

from assembly_sim import Translate, Turn
from assembly_sim.hardware import (
    EmulatedFleet,
    HardwareError,
    ManualClock,
    MemoryMocap,
    SegbotPlant,
    encode,
)
from assembly_sim.hardware.firmware import PacketParser
from assembly_sim.hardware.links import open_link
from assembly_sim.hardware.packets import Packet

serial = pytest.importorskip("serial")
pytestmark = [
    pytest.mark.skipif(not sys.platform.startswith("linux"), reason="needs Linux ptys"),
    pytest.mark.timeout(30),
]

DIAMETERS = [102.0, 108.0, 127.0, 152.0]
START = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.5], [1.0, 0.0, 1.0], [1.5, 0.0, 1.5]])
# magnitudes that are tty control characters: LF, CR, XON, XOFF, ^C, ^D, ^Z, DEL
CONTROL = [10, 13, 17, 19, 3, 4, 26, 127]


class PtyEnd:
    """The robots' end of the pty (its master), as the emulator reads a link."""

    def __init__(self, fd: int) -> None:
        self.fd = fd

    def _queued(self) -> int:
        return struct.unpack("i", fcntl.ioctl(self.fd, termios.FIONREAD, b"\0" * 4))[0]

    @property
    def in_waiting(self) -> int:
        # the kernel hands tty bytes to the other side asynchronously: wait for the first
        # (the emulator polls only after the plant wrote), then until no more arrive
        if not select.select([self.fd], [], [], 2.0)[0]:
            return 0
        count = self._queued()
        while select.select([], [], [], 0.02) is not None and self._queued() != count:
            count = self._queued()
        return count

    def read(self, size: int = 1) -> bytes:
        return os.read(self.fd, size)

    def write(self, data: bytes) -> int:
        return os.write(self.fd, data)


@pytest.fixture
def pty():
    master, slave = os.openpty()
    path = os.ttyname(slave)
    yield PtyEnd(master), path
    for fd in (master, slave):
        try:
            os.close(fd)
        except OSError:
            pass


def read_exactly(end: PtyEnd, size: int) -> bytes:
    data = b""
    while len(data) < size and select.select([end.fd], [], [], 2.0)[0]:
        data += end.read(size - len(data))
    return data


def test_pyserial_opens_the_pty_by_path_with_the_matlab_settings(pty):
    _, path = pty
    port = serial.Serial(path, baudrate=57600, bytesize=8, parity="N", stopbits=1,
                         timeout=0.3, write_timeout=0.3)
    try:
        assert port.is_open and port.port == path
        attrs = termios.tcgetattr(port.fileno())
        assert attrs[4] == attrs[5] == termios.B57600  # in and out speed
        assert attrs[2] & termios.CSIZE == termios.CS8
        assert not attrs[3] & (termios.ICANON | termios.ECHO | termios.ISIG)  # raw
    finally:
        port.close()


@pytest.mark.parametrize("opener", ["Serial", "open_link"])
def test_packets_reach_the_firmware_parser_byte_for_byte(pty, opener):
    end, path = pty
    port = serial.Serial(path, 57600, timeout=0.3) if opener == "Serial" else open_link(path)
    try:
        packets = [Packet(d, m) for m in CONTROL for d in "FBLR"] + [Packet("F", 252)]
        sent = b"".join(p.to_bytes() for p in packets)
        for p in packets:
            port.write(p.to_bytes())
        port.flush()
        received = read_exactly(end, len(sent))
        assert received == sent  # no CR/LF translation, no XON/XOFF eaten
        parser = PacketParser()
        assert parser.feed(received) == packets and parser.rejected == 0
    finally:
        port.close()


def test_and_back_robot_bytes_reach_the_host_unchanged(pty):
    end, path = pty
    port = serial.Serial(path, 57600, timeout=1.0)
    try:
        # the firmware's UART_send answers on the same radio; whatever it sends must
        # arrive as sent, control characters and the 253/255 framing bytes included
        reply = bytes([253, *CONTROL, 0, 252, 255])
        end.write(reply)
        assert port.read(len(reply)) == reply
    finally:
        port.close()


def bench(end, path):
    link = open_link(path)
    clock, mocap = ManualClock(), MemoryMocap()
    fleet = EmulatedFleet(DIAMETERS, START, [end], mocap).attach(clock)
    return SegbotPlant([link], mocap, [1, 2, 3, 4], clock), fleet, link


def test_the_emulated_fleet_runs_commands_sent_through_the_pty(pty):
    end, path = pty
    plant, fleet, link = bench(end, path)
    commands = [Turn(math.pi / 2), Translate(0.3), Turn(-0.13), Translate(-0.0305)]
    try:
        x0, y0, t0 = plant.poses()
        plant.execute(commands[0])
        _, _, t1 = plant.poses()
        plant.execute(commands[1])
        x2, y2, _ = plant.poses()
        for command in commands[2:]:
            plant.execute(command)
    finally:
        plant.close()
    assert not link.is_open  # the plant closed the port
    wanted = b"".join(encode(c) for c in commands)
    assert fleet.bytes_received == [len(wanted)]
    for robot in fleet.robots:
        assert b"".join(p.to_bytes() for p in robot.received) == wanted
        assert robot.parser.rejected == 0
    eps = np.array(DIAMETERS) / 101.6
    # robot i turns eps_i x 90 deg, short by the firmware's 0.05 rad stop (+ a tick of
    # encoder counts), then drives eps_i x 0.3 m, short by up to its 0.025 ft stop
    short = eps * math.pi / 2 - (t1 - t0)
    assert np.all((0 < short) & (short < 0.06 * eps))
    moved = np.hypot(x2 - x0, y2 - y0)
    assert np.all((eps * (0.3 - 0.03 * 0.3048) <= moved) & (moved <= eps * 0.3 + 1e-6))


def test_a_full_port_is_a_write_timeout_not_a_hang(pty):
    end, path = pty
    link = serial.Serial(path, 57600, timeout=0.1, write_timeout=0.2)
    plant = SegbotPlant([link], MemoryMocap(), [1], ManualClock())
    def fill():
        while True:  # nobody reads the radio: fill the kernel's buffers
            try:
                os.write(link.fileno(), b"\0" * 4096)
            except BlockingIOError:
                return

    try:
        # the kernel may still move a little between the pty's two buffers after the
        # fill, making room for one packet; a few rounds leave none
        for _ in range(20):
            fill()
            try:
                plant.execute(Turn(1.0))
            except HardwareError as err:
                assert str(err) == "link 0: write failed: Write timeout"
                break
        else:
            pytest.fail("20 packets went into a full pty without a write timeout")
    finally:
        plant.close()


def test_a_vanished_port_is_a_hardware_error(pty):
    end, path = pty
    link = open_link(path)
    plant = SegbotPlant([link], MemoryMocap(), [1], ManualClock())
    try:
        os.close(end.fd)  # the radio's USB adapter is unplugged
        with pytest.raises(HardwareError, match="link 0: write failed") as info:
            plant.execute(Translate(0.1))
        assert str(errno.EIO) in str(info.value) or "Input/output" in str(info.value)
    finally:
        plant.close()
