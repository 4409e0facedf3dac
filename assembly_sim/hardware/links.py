"""Serial links to the robots' radios: pyserial ports or URLs, or an in-memory loop.

``open_link(url)`` opens ``memory://`` as a :class:`MemoryLink` (no pyserial needed) and
anything else with ``serial.serial_for_url`` (a port name such as ``COM15`` or
``/dev/ttyUSB0``, or a URL such as ``loop://``), 57600 baud 8N1 like the MATLAB's
``serial(..., 'Baudrate', 57600, 'DataBits', 8, 'StopBits', 1, 'Timeout', 0.3)``.
pyserial is imported here only, when a link is opened.
"""

from __future__ import annotations

from typing import Protocol

__all__ = ["Link", "MemoryLink", "open_link"]


class Link(Protocol):
    """What the plant needs of a link: write bytes, close. The emulator also reads."""

    def write(self, data: bytes) -> int | None: ...

    def close(self) -> None: ...


class MemoryLink:
    """An in-memory loopback like pyserial's ``loop://``: what is written can be read back.

    ``written`` keeps every byte ever written (for tests of the "same commands" promise).
    """

    def __init__(self) -> None:
        self._buffer = bytearray()
        self.written = bytearray()
        self.is_open = True

    def write(self, data: bytes) -> int:
        if not self.is_open:
            raise OSError("write to a closed link")
        self._buffer += data
        self.written += data
        return len(data)

    @property
    def in_waiting(self) -> int:
        return len(self._buffer)

    def read(self, size: int = 1) -> bytes:
        data = bytes(self._buffer[:size])
        del self._buffer[:size]
        return data

    def flush(self) -> None:
        pass

    def close(self) -> None:
        self.is_open = False


def open_link(url: str, baud: int = 57600, timeout: float = 0.3) -> Link:
    """Open one robot link; :class:`OSError` or ``ImportError`` with a one-line reason."""
    if url == "memory://":
        return MemoryLink()
    try:
        import serial  # pyserial: the optional 'hardware' extra
    except ImportError:
        raise ImportError(
            f"link {url!r} needs pyserial, the 'hardware' extra (in a checkout: pip install "
            "-e '.[hardware]')"
        ) from None
    try:
        return serial.serial_for_url(url, baudrate=baud, bytesize=8, parity="N", stopbits=1,
                                     timeout=timeout, write_timeout=timeout)
    except (serial.SerialException, ValueError) as err:
        raise OSError(f"cannot open link {url!r}: {err}") from None
