"""Emulated radios on pseudo-terminals: serial ports another program opens by path.

``assembly-sim hw emulate`` puts each emulated robot behind a :class:`PtyRadio`: the
kernel's tty pair, whose slave end (``/dev/pts/N``) any serial program opens as it would
a USB radio (pyserial, MATLAB's ``serial``, a ROS node), while the emulator reads the
master end. POSIX only; ``termios`` is imported here, when a radio is made.
"""

from __future__ import annotations

import os
import select
import struct
import time

__all__ = ["PtyRadio"]


class PtyRadio:
    """The robots' end of one pseudo-terminal.

    Parameters
    ----------
    wait : seconds :attr:`in_waiting` waits for bytes that are on their way. The kernel
        hands tty bytes to the other end asynchronously, so an emulator on a simulated
        clock, polling right after the plant wrote, waits (tests); one polling on the
        wall clock does not (0).

    The slave end stays open here, in raw mode, so the master never reads end-of-file
    while the client program closes and reopens the port.
    """

    def __init__(self, wait: float = 0.0) -> None:
        import termios
        import tty

        self._termios = termios
        self.master, self._slave = os.openpty()
        tty.setraw(self._slave)  # no echo or CR/LF translation before a client sets it
        self.path = os.ttyname(self._slave)
        os.set_blocking(self.master, False)
        self.wait = float(wait)
        self.closed = False

    def _queued(self) -> int:
        import fcntl

        raw = fcntl.ioctl(self.master, self._termios.FIONREAD, b"\0" * 4)
        return int(struct.unpack("i", raw)[0])

    @property
    def in_waiting(self) -> int:
        """Bytes the client wrote that the robots have not read yet."""
        if self.closed:
            return 0
        if self.wait > 0:
            if not select.select([self.master], [], [], self.wait)[0]:
                return 0
            count = self._queued()
            while True:  # a packet the kernel split: wait for the rest of it
                time.sleep(0.02)
                now = self._queued()
                if now == count:
                    return count
                count = now
        return self._queued()

    def read(self, size: int = 1) -> bytes:
        try:
            return os.read(self.master, size)
        except (BlockingIOError, OSError):
            return b""

    def write(self, data: bytes) -> int:
        """Bytes from the robots to the client (the firmware's ``UART_send``)."""
        return os.write(self.master, data)

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            for fd in (self.master, self._slave):
                try:
                    os.close(fd)
                except OSError:
                    pass

    def __repr__(self) -> str:
        return f"PtyRadio({self.path!r})"
