"""Holding SIGINT and SIGTERM back while a step must not be cut in two.

In core, the lowest layer, because every layer has such steps: storage renames a set of
files into place; the kinematic engine calls into numba, whose compiler calls back into
Python (llvmlite's object cache), where an exception raised by a signal handler is
printed as "Exception ignored" and dropped, so the interrupt would be lost.
"""

from __future__ import annotations

import os
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

__all__ = ["held_signals"]


@contextmanager
def held_signals() -> Iterator[None]:
    """Hold SIGINT and SIGTERM back for the block; they take effect right after it.

    For the few steps that must not be cut in two: creating a temporary *and* recording
    it for removal, renaming a set into place, or a library write (``np.savez``) that
    leaves an unusable object behind when an exception interrupts it. A signal that
    arrives meanwhile is recorded by a stand-in handler and, after the block, passed to
    the handler that was in place (the CLI's raises :class:`KeyboardInterrupt`). Blocking
    the signal with ``pthread_sigmask`` would not do: it masks one thread, and the kernel
    then hands the signal to another (numpy's BLAS threads). Outside the main thread,
    where Python runs no signal handlers, the block runs as is.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[int] = []

    def defer(signum: int, frame: Any) -> None:
        pending.append(signum)

    previous: dict[int, Any] = {}
    for watched in (signal.SIGINT, signal.SIGTERM):
        if signal.getsignal(watched) is not signal.SIG_IGN:
            previous[watched] = signal.signal(watched, defer)
    try:
        yield
    finally:
        for number, old in previous.items():
            signal.signal(number, old)
        if pending:
            signum, handler = pending[0], previous[pending[0]]
            if callable(handler):
                handler(signum, None)
            elif handler in (signal.SIG_DFL, None):  # the default action (terminate)
                os.kill(os.getpid(), signum)
