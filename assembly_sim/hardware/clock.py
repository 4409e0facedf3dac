"""Clocks for the hardware loop: the wall clock on a bench, a manual clock in tests.

The plant only calls ``clock.now()`` and ``clock.sleep(seconds)``. A :class:`ManualClock`
advances its time on ``sleep`` and lets listeners (the emulated fleet) catch up to the new
time, so a run against the emulator takes no wall time and is deterministic.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Protocol

__all__ = ["Clock", "ManualClock", "WallClock"]


class Clock(Protocol):
    """Time in seconds and a way to wait."""

    def now(self) -> float: ...

    def sleep(self, seconds: float) -> None: ...


class WallClock:
    """Real time: ``time.monotonic`` and ``time.sleep`` (for runs on real robots)."""

    def now(self) -> float:
        return time.monotonic()

    def sleep(self, seconds: float) -> None:
        if seconds > 0:
            time.sleep(seconds)


class ManualClock:
    """Simulated time [s]: ``sleep`` advances it and calls every listener with the new time.

    >>> clock = ManualClock(); seen = []; clock.listen(seen.append); clock.sleep(0.5)
    >>> clock.now(), seen
    (0.5, [0.5])
    """

    def __init__(self, start: float = 0.0) -> None:
        self._t = float(start)
        self._listeners: list[Callable[[float], None]] = []

    def listen(self, callback: Callable[[float], None]) -> None:
        """Call ``callback(t)`` after every advance (e.g. ``EmulatedFleet.advance_to``)."""
        self._listeners.append(callback)

    def now(self) -> float:
        return self._t

    def sleep(self, seconds: float) -> None:
        if seconds < 0:
            raise ValueError(f"cannot sleep a negative time ({seconds} s)")
        self._t += float(seconds)
        for callback in self._listeners:
            callback(self._t)
