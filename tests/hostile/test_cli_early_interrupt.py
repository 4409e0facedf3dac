"""A Ctrl-C at any moment of a command, even while it is still importing, is the one-line
``interrupted`` message and exit 130, never a traceback.

The window before ``cli.main`` installs its handling is only the import of
``assembly_sim/__init__`` (lazy, PEP 562) and ``assembly_sim/cli`` (stdlib ``os``,
``signal``, ``sys``, ``contextlib``): everything else is imported inside it. What comes
before that is Python's own start (the interpreter and ``site``): a SIGINT there either
kills the process before Python has a handler (exit -2, no output) or lands in ``site``,
which is no code of ours. So the delays count from the end of this interpreter's own
start, measured here as the wall time of ``python -c pass``.
"""

from __future__ import annotations

import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals")


def _command() -> list[str]:
    script = Path(sys.executable).parent / "assembly-sim"
    if script.exists():
        return [str(script)]
    found = shutil.which("assembly-sim")
    return [found] if found else [sys.executable, "-m", "assembly_sim"]


def _python_start() -> float:
    """The longest of three ``python -c pass`` (interpreter and site, no code of ours)."""
    times = []
    for _ in range(3):
        began = time.monotonic()
        subprocess.run([sys.executable, "-c", "pass"], check=True)
        times.append(time.monotonic() - began)
    return max(times)


@pytest.mark.timeout(180)
@pytest.mark.parametrize("command", [
    ["run", "thesis/robotics_to_illinois", "--steps", "100000", "--quiet"],
    ["validate", "assembly_hexagon"],
])
def test_an_early_ctrl_c_is_one_line_and_exit_130(command):
    start = _python_start()
    for delay in (0.0, 0.05, 0.1, 0.2):
        proc = subprocess.Popen(_command() + command, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        time.sleep(start + delay)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=120)
        if proc.returncode == 0:
            continue  # it finished first (validate is quick): nothing to interrupt
        assert "Traceback" not in err, (delay, err)
        assert proc.returncode == 130, (delay, proc.returncode, err)
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("assembly-sim: interrupted"), err


def test_sigint_the_moment_it_starts_never_shows_a_traceback():
    # sent at once: the process is killed before Python has a handler (-2, no output), or
    # Python reached main's handling (130); a traceback would be a handler missing
    for _ in range(3):
        proc = subprocess.Popen(_command() + ["list"], stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
        assert proc.returncode in (-signal.SIGINT, 130, 0), (proc.returncode, err)
        if proc.returncode == 130:
            assert "Traceback" not in err, err
