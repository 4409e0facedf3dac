"""SIGINT and SIGTERM at staggered moments: complete outputs or none, never a temporary.

Four jobs, each interrupted by both signals at three moments:

* ``start``: as soon as the command line's handlers are installed (read from
  ``/proc/PID/status``, so the moment is known, not guessed, on a loaded machine);
* ``mid``: a while into the work (the run, or the encoding of the video);
* ``write``: the instant the first temporary (``*.part``) file appears, i.e. while the
  outputs are being written (for a video: from its first frame);
* ``results``: the instant ``summary.json``'s temporary appears (the results are staged
  last, after any video), for the jobs that write results.

Jobs: ``run --out`` (a kinematic run), ``run --out --video --still`` (a small GIF),
``render`` of a saved run (GIF + still), and ``hw run`` of an emulated Segbot fleet
(whose ``log.jsonl`` is kept by design and must end with the interruption as its last
record). After each: exit 130 / 143 with none of the outputs, or all of them complete
(exit 0, or a signal held back while they were renamed into place); no ``Traceback``,
at most 3 stderr lines, no ``*.part`` and no child process left.

The (job, signal, moment) triples run a few at a time in parallel subprocesses (the
whole module takes well under 30 s); ``reproduce --quick`` is interrupted the same way
in a slow test.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest

HERE = Path(__file__).resolve().parent
CASES = HERE / "cases"
ROOT = HERE.parent.parent
CODES = {"SIGINT": 130, "SIGTERM": 143}
MOMENTS = ("start", "mid", "write", "results")
WORKERS = 3

pytestmark = pytest.mark.skipif(not Path("/proc/self/status").exists(),
                                reason="reads signal handlers from /proc (Linux)")


@dataclass(frozen=True)
class Job:
    """One command and the outputs it must leave complete, or not at all."""

    name: str
    argv: tuple[str, ...]
    outputs: tuple[str, ...]  # paths under the work folder
    mid: float  # seconds after start for the "mid" moment
    keeps: tuple[str, ...] = ()  # written whatever happens (a hardware log)


DISC = str(CASES / "disc.toml")
JOBS = (
    Job("run", ("run", DISC, "--out", "o", "--quiet", "--set", "steps=250000", "--set",
                "robots.count=200", "--set", "record.error_samples=10"),
        ("o/summary.json", "o/history.npz"), mid=0.8),
    Job("run-video", ("run", DISC, "--out", "o", "--video", "v.gif", "--still", "s.png",
                      "--size", "160x160", "--quiet", "--set", "steps=300"),
        ("o/summary.json", "o/history.npz", "v.gif", "s.png"), mid=0.8),
    Job("render", ("render", "r", "--video", "v.gif", "--still", "s.png", "--size",
                   "160x160", "--quiet"), ("v.gif", "s.png"), mid=0.8),
    Job("hw-run", ("hw", "run", str(CASES / "segbot.toml"), "--out", "o", "--quiet",
                   "--set", "steps=1200"),
        ("o/summary.json", "o/history.npz"), mid=0.8, keeps=("o", "o/log.jsonl")),
)


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, (str(ROOT), env.get("PYTHONPATH"))))
    env["MPLBACKEND"] = "Agg"
    env["PYTHONFAULTHANDLER"] = "1"  # SIGABRT then dumps every thread's stack (a hang)
    return env


def _handles_sigterm(pid: int) -> bool:
    """Whether the process has a SIGTERM handler: the CLI installs it in ``main``."""
    try:
        text = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return False
    caught = next(int(line.split()[1], 16) for line in text.splitlines()
                  if line.startswith("SigCgt:"))
    return bool(caught >> (signal.SIGTERM - 1) & 1)


def _temporaries(work: Path) -> list[str]:
    # os.walk, not rglob: it skips a folder that vanishes while it looks (the program
    # creates and removes its out-folder probe while this polls)
    return sorted((Path(top) / name).relative_to(work).as_posix()
                  for top, dirs, files in os.walk(work) for name in dirs + files
                  if ".part" in name)


def _interrupt(job: Job, sig: str, moment: str, work: Path) -> dict[str, Any]:
    proc = subprocess.Popen(
        [sys.executable, "-m", "assembly_sim", *job.argv], cwd=work, env=_env(),
        stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    sent_at = None
    try:
        deadline = time.monotonic() + 30
        while not _handles_sigterm(proc.pid) and proc.poll() is None:
            if time.monotonic() > deadline:
                break
            time.sleep(0.002)
        began = time.monotonic()
        while proc.poll() is None and time.monotonic() < deadline:
            if (moment == "start" or (moment == "mid" and time.monotonic() - began >= job.mid)
                    or (moment == "write" and _temporaries(work))
                    or (moment == "results" and any(".summary.json." in t
                                                    for t in _temporaries(work)))):
                proc.send_signal(getattr(signal, sig))
                sent_at = time.monotonic() - began
                break
            time.sleep(0.002)
        try:
            _, stderr = proc.communicate(timeout=60)
        except subprocess.TimeoutExpired:  # a hang: where it hangs, for the failing test
            proc.send_signal(signal.SIGABRT)
            _, stderr = proc.communicate(timeout=30)
            return {"code": "hang", "stderr": stderr, "sent_at": sent_at, "pid": proc.pid}
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    return {"code": proc.returncode, "stderr": stderr, "sent_at": sent_at, "pid": proc.pid}


def _session(sid: int) -> list[int]:
    """Processes still in the session the job started (its workers, an ffmpeg)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if int(fields[3]) == sid:  # fields after the name: state, ppid, pgrp, session
            found.append(int(stat.parent.name))
    return found


def _check_complete(work: Path, job: Job) -> None:
    """Every output exists and reads back."""
    from assembly_sim.storage import read_history, read_summary

    for rel in job.outputs:
        path = work / rel
        assert path.is_file() and path.stat().st_size > 0, f"{rel} missing or empty"
        if rel.endswith(".gif"):
            assert path.read_bytes()[:6] in (b"GIF87a", b"GIF89a"), f"{rel} is not a GIF"
        elif rel.endswith(".png"):
            assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", f"{rel} is not a PNG"
    if any(rel.endswith("summary.json") for rel in job.outputs):
        out = work / "o"
        read_summary(out)
        read_history(out)


@pytest.fixture(scope="module")
def saved_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A run with every pose recorded, for ``render``."""
    out = tmp_path_factory.mktemp("interrupt_saved") / "r"
    proc = subprocess.run([sys.executable, "-m", "assembly_sim", "run", DISC, "--out", str(out),
                           "--quiet", "--set", "steps=300", "--set", "record.poses_every=1"],
                          env=_env(), capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return out


TRIPLES = [(job, sig, moment) for job in JOBS for sig in CODES for moment in MOMENTS
           if moment != "results" or any(o.endswith("summary.json") for o in job.outputs)]


def _prepare(job: Job, work: Path, saved_run: Path) -> None:
    import shutil

    work.mkdir(parents=True)
    if job.name == "render":
        shutil.copytree(saved_run, work / "r")


@pytest.fixture(scope="module")
def interrupted(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory,
                saved_run: Path) -> dict[str, Any]:
    """Every selected triple, interrupted a few at a time (the waiting overlaps)."""
    selected = [item.callspec.params for item in request.session.items
                if getattr(item, "originalname", "") == "test_interrupt"]
    results: dict[str, Any] = {}

    def one(params: dict[str, Any]) -> tuple[str, Any]:
        job, sig, moment = params["job"], params["sig"], params["moment"]
        work = tmp_path_factory.mktemp(f"int_{job.name}_{sig}_{moment}") / "work"
        _prepare(job, work, saved_run)
        return f"{job.name}-{sig}-{moment}", (work, _interrupt(job, sig, moment, work))

    with ThreadPoolExecutor(WORKERS) as pool:
        for key, value in pool.map(one, selected):
            results[key] = value
    return results


@pytest.mark.parametrize(("job", "sig", "moment"), TRIPLES,
                         ids=[f"{j.name}-{s}-{m}" for j, s, m in TRIPLES])
def test_interrupt(job: Job, sig: str, moment: str, interrupted: dict[str, Any]) -> None:
    work, outcome = interrupted[f"{job.name}-{sig}-{moment}"]
    code, stderr = outcome["code"], outcome["stderr"]
    assert code != "hang", (f"{job.name} still running 60 s after {sig} at {moment} (sent "
                            f"{outcome['sent_at']} s in); its stacks:\n{stderr[-3000:]}")
    shown = "\n".join(stderr.splitlines()[-8:])
    assert code in (0, CODES[sig]), f"exit {code} after {sig} at {moment}:\n{shown}"
    if moment == "start":  # the work lasts far longer than the signal takes to arrive
        assert code == CODES[sig], f"{job.name} finished before {sig}?\n{shown}"
    assert "Traceback" not in stderr, shown
    assert len(stderr.splitlines()) <= 3, shown
    assert not _temporaries(work), f"temporaries left: {_temporaries(work)}"
    assert not _session(outcome["pid"]), "a child process (ffmpeg?) outlived the job"
    present = [rel for rel in job.outputs if (work / rel).exists()]
    # A signal that lands while the set is renamed into place is held until the set is
    # complete; it then still ends the program (exit 130 / 143) with every output there.
    if code == 0 or present:
        _check_complete(work, job)
    # nothing else: only the inputs, the outputs, and what the job keeps by design
    names = (p.relative_to(work).as_posix() for p in work.rglob("*"))
    extra = sorted(rel for rel in names if not (rel == "r" or rel.startswith("r/"))
                   and rel not in job.keeps and rel not in job.outputs
                   and not (present and rel == "o"))
    assert not extra, f"left behind: {extra}"
    if job.keeps and (work / "o/log.jsonl").exists():
        last = (work / "o/log.jsonl").read_text().splitlines()[-1]
        record = json.loads(last)  # complete: flushed, not torn
        assert record["type"] == "end"
        if code == 0:
            assert record["status"] == "ok", record
        elif moment in ("start", "mid"):  # later, the run itself may have ended ("ok")
            assert record["status"] == "error" and record["message"] == sig, record


@pytest.mark.slow
def test_reproduce_quick_interrupted(tmp_path: Path) -> None:
    """``reproduce --quick`` (worker processes) stopped by SIGTERM: no report, no folder."""
    job = Job("reproduce", ("reproduce", "--quick", "--jobs", "2", "--out", "rep", "--quiet"),
              ("rep/report.json", "rep/report.md"), mid=3.0)
    work = tmp_path / "work"
    work.mkdir()
    outcome = _interrupt(job, "SIGTERM", "mid", work)
    assert outcome["code"] == 143, outcome["stderr"]
    assert "Traceback" not in outcome["stderr"]
    assert not list(work.iterdir()), sorted(p.name for p in work.iterdir())
    deadline = time.monotonic() + 10
    while _session(outcome["pid"]) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not _session(outcome["pid"]), "worker processes outlived the interrupted parent"
