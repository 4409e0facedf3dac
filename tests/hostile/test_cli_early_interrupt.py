"""A Ctrl-C at any moment of a command once ``cli.main`` has started, even while it is
still importing what the command needs (numpy, the engines: most of the first ~0.3 s), is
the one-line ``interrupted`` message and exit 130, never a traceback.

``main`` installs its handling before it imports anything heavy. What comes before it is
Python's own start (the interpreter and ``site``) and the import of
``assembly_sim/__init__`` (lazy, PEP 562) and ``assembly_sim/cli`` (stdlib ``os``,
``signal``, ``sys``, ``contextlib``): a few milliseconds from bytecode, more where the
sources are compiled at every start (``PYTHONDONTWRITEBYTECODE`` in a fresh clone). A
SIGINT there either kills the process before Python has a handler (exit -2, no output) or
is Python's own KeyboardInterrupt, before any code of ours can catch it. So the delays
count from the moment ``main`` handles signals: when the process catches SIGTERM
(``/proc/PID/status``), which only ``main``'s handling does.
"""

from __future__ import annotations

import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"),
                                reason="POSIX signals, /proc")


def _command() -> list[str]:
    script = Path(sys.executable).parent / "assembly-sim"
    if script.exists():
        return [str(script)]
    found = shutil.which("assembly-sim")
    return [found] if found else [sys.executable, "-m", "assembly_sim"]


def _main_handles_signals(proc: subprocess.Popen[str]) -> None:
    """Wait until ``main``'s signal handling is in place (it catches SIGTERM)."""
    deadline = time.monotonic() + 60
    while proc.poll() is None and time.monotonic() < deadline:
        try:
            status = Path(f"/proc/{proc.pid}/status").read_text()
        except OSError:
            return
        caught = next(int(line.split()[1], 16) for line in status.splitlines()
                      if line.startswith("SigCgt:"))
        if caught >> (signal.SIGTERM - 1) & 1:
            return
        time.sleep(0.001)


@pytest.mark.timeout(180)
@pytest.mark.parametrize("command", [
    ["run", "thesis/robotics_to_illinois", "--steps", "100000", "--quiet"],
    ["validate", "assembly_hexagon"],
])
def test_an_early_ctrl_c_is_one_line_and_exit_130(command):
    for delay in (0.0, 0.05, 0.1, 0.2):
        proc = subprocess.Popen(_command() + command, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True)
        _main_handles_signals(proc)
        time.sleep(delay)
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


def test_nothing_heavy_is_imported_before_main_handles_signals():
    """The window before ``main``'s handling is only the entry point's own import: the
    console script's ``from assembly_sim.cli import main`` loads no numpy, no engine."""
    probe = ("import sys; from assembly_sim.cli import main; "
             "print(sorted(m for m in ('numpy', 'pymunk', 'argparse', 'assembly_sim.config')"
             " if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "[]", out
