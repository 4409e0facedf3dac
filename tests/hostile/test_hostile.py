"""Replay the hostile-input corpus (``cases.toml``) against the command line.

Each case is data: an argv, the files it needs, and the exit code the contract promises
(README, Reliability): 0 success, 1 a regression found by ``check``, 2 input rejected
before anything runs, 3 the run failed while running, 130 / 143 interrupted by SIGINT /
SIGTERM. One parametrized test runs every case in a fresh temporary work folder, in a
subprocess with a timeout, and checks:

* the exit code;
* no ``Traceback`` and no ``Warning:`` on stderr, and at most 3 stderr lines;
* the work folder is unchanged, except for the paths a successful case lists in
  ``creates`` (which must then exist; ``*`` matches any name, e.g. ``frames/*``) or
  ``modifies``, and after a failure those in ``creates_on_failure`` (a hardware log);
* every JSON file a successful case writes is standard JSON (no ``NaN`` / ``Infinity``).

The work folder sits three levels below the snapshot root, so a path that escapes it
(``name = "../../x"``) is caught as a change too.

Case keys (see ``cases.toml``): ``id``, ``why``, ``argv``, ``expect``; optional ``copy``
(files from ``cases/`` into the work folder, ``"src"`` or ``"src:dest"``), ``setup`` (a list
of operations, see :func:`_setup`), ``creates``, ``modifies``, ``timeout`` [s], ``signal``
and ``after`` [s] (send that signal after that long), ``nonroot`` (skipped as root: file
permissions do not stop root), ``traceback_ok`` (``--debug`` cases), ``slow`` (marked
slow: not in the default run), ``xfail_until`` (a known gap: xfailed, not strict, until
the named issue lands). ``expect`` is a code or a list of acceptable codes.
``{case_dir}`` and ``{work}`` in argv are replaced by the absolute paths of ``cases/``
and the work folder.
"""

from __future__ import annotations

import fnmatch
import hashlib
import json
import os
import shutil
import signal
import stat
import subprocess
import sys
import time
import tomllib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import pytest

HERE = Path(__file__).resolve().parent
CASE_DIR = HERE / "cases"
ROOT = HERE.parent.parent  # the repository whose package is under test
CASES: list[dict[str, Any]] = tomllib.loads((HERE / "cases.toml").read_text("utf-8"))["case"]
DEFAULT_TIMEOUT = 30.0
MAX_STDERR_LINES = 3
#: cases replayed at once (each is mostly interpreter start-up and waiting)
WORKERS = 3


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, (str(ROOT), env.get("PYTHONPATH"))))
    env["MPLBACKEND"] = "Agg"
    env.pop("PYTHONWARNINGS", None)
    return env


def _cli(argv: list[str], cwd: Path, timeout: float = 60.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "assembly_sim", *argv], cwd=cwd, env=_env(),
                          capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="session")
def good_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One valid run directory of ``cases/disc.toml`` with every pose recorded."""
    out = tmp_path_factory.mktemp("hostile_good_run") / "run"
    proc = _cli(["run", str(CASE_DIR / "disc.toml"), "--out", str(out), "--quiet",
                 "--set", "record.poses_every=1"], cwd=out.parent)
    assert proc.returncode == 0, proc.stderr
    return out


def _setup(work: Path, ops: list[dict[str, Any]], good_run: Path) -> None:
    """Apply a case's setup operations, each a table with one operation key:

    ``run_dir = P``: a copy of a valid run directory at P; ``write = P`` with ``text``
    (and optional ``head``, ``times``, ``tail``: head + text * times + tail), or with
    ``hex`` (raw bytes); ``truncate = P`` to ``size`` bytes; ``flip = P``: xor 0x55 into
    every ``every``-th byte from byte 64; ``json = P`` with ``at`` (a JSON pointer) and
    ``raw`` (JSON text put there verbatim) or ``delete = true``; ``mkdir = P``;
    ``fifo = P``; ``chmod = P`` with ``mode``; ``symlink = P`` to ``target``.
    """
    for op in ops:
        if "run_dir" in op:
            shutil.copytree(good_run, work / op["run_dir"])
        elif "write" in op:
            path = work / op["write"]
            path.parent.mkdir(parents=True, exist_ok=True)
            if "hex" in op:
                path.write_bytes(bytes.fromhex(op["hex"]))
            else:
                text = op.get("head", "") + op["text"] * op.get("times", 1) + op.get("tail", "")
                path.write_bytes(text.encode("utf-8"))
        elif "truncate" in op:
            path = work / op["truncate"]
            path.write_bytes(path.read_bytes()[: op["size"]])
        elif "flip" in op:
            path = work / op["flip"]
            data = bytearray(path.read_bytes())
            for i in range(64, len(data), op["every"]):
                data[i] ^= 0x55
            path.write_bytes(bytes(data))
        elif "json" in op:
            path = work / op["json"]
            doc = json.loads(path.read_text("utf-8"))
            *parents, leaf = op["at"].lstrip("/").split("/")
            node = doc
            for key in parents:
                node = node[int(key)] if isinstance(node, list) else node[key]
            index: Any = int(leaf) if isinstance(node, list) else leaf
            if op.get("delete"):
                del node[index]
                path.write_text(json.dumps(doc, indent=1), "utf-8")
            else:
                node[index] = "@@RAW@@"
                path.write_text(json.dumps(doc, indent=1).replace('"@@RAW@@"', op["raw"]),
                                "utf-8")
        elif "copy" in op:
            shutil.copy(CASE_DIR / op["copy"], work / op["to"])
        elif "delete" in op and len(op) == 1:
            (work / op["delete"]).unlink()
        elif "mkdir" in op:
            (work / op["mkdir"]).mkdir(parents=True, exist_ok=True)
        elif "fifo" in op:
            os.mkfifo(work / op["fifo"])
        elif "chmod" in op:
            os.chmod(work / op["chmod"], op["mode"])
        elif "symlink" in op:
            os.symlink(op["target"], work / op["symlink"])
        else:
            raise AssertionError(f"unknown setup operation {op}")


def _snapshot(root: Path) -> dict[str, tuple]:
    """Every path under ``root`` with its kind and, for files, a hash of the content."""
    seen: dict[str, tuple] = {}
    for dirpath, dirnames, filenames in os.walk(root):
        for name in dirnames + filenames:
            path = Path(dirpath, name)
            rel = path.relative_to(root).as_posix()
            st = path.lstat()
            if stat.S_ISLNK(st.st_mode):
                seen[rel] = ("link", os.readlink(path))
            elif stat.S_ISDIR(st.st_mode):
                seen[rel] = ("dir", stat.S_IMODE(st.st_mode))
            elif stat.S_ISREG(st.st_mode):
                seen[rel] = ("file", hashlib.sha256(path.read_bytes()).hexdigest())
            else:
                seen[rel] = ("other", stat.S_IFMT(st.st_mode))
    return seen


class _Failed(Exception):
    """A case that could not be judged by its exit code: a hang, or a signal sent late."""


def _run(case: dict[str, Any], work: Path) -> tuple[int, str, float]:
    argv = [a.format(case_dir=CASE_DIR, work=work) for a in case["argv"]]
    timeout = float(case.get("timeout", DEFAULT_TIMEOUT))
    t0 = time.monotonic()
    # A shell without job control starts background jobs with SIGINT ignored, and Python
    # then never raises KeyboardInterrupt: give the child the default disposition.
    proc = subprocess.Popen(
        [sys.executable, "-m", "assembly_sim", *argv], cwd=work, env=_env(),
        stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        if "signal" in case:
            try:
                proc.wait(timeout=float(case["after"]))
            except subprocess.TimeoutExpired:
                proc.send_signal(getattr(signal, case["signal"]))
            else:
                raise _Failed(f"finished (exit {proc.returncode}) before {case['signal']} was "
                              f"sent after {case['after']} s; make the case's run longer")
        _, stderr = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        raise _Failed(f"no exit within {timeout:g} s (a hang); expected exit "
                      f"{case['expect']}") from None
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    return proc.returncode, stderr, time.monotonic() - t0


def _strict_json(path: Path) -> None:
    def reject(token: str) -> None:
        raise AssertionError(f"{path}: non-standard JSON token {token}")

    json.loads(path.read_text("utf-8"), parse_constant=reject)


def _param(case: dict[str, Any]) -> Any:
    marks = []
    if "xfail_until" in case:
        marks.append(pytest.mark.xfail(reason=f"a known gap, fixed by {case['xfail_until']}",
                                       strict=False))
    if case.get("slow"):
        marks.append(pytest.mark.slow)
    return pytest.param(case, id=case["id"], marks=marks)


def test_corpus_is_large_and_unique() -> None:
    ids = [c["id"] for c in CASES]
    assert len(ids) >= 100, f"the corpus has {len(ids)} cases; the contract asks for 100"
    assert len(set(ids)) == len(ids), "duplicate case ids"
    for c in CASES:
        assert {"id", "why", "argv", "expect"} <= set(c), c.get("id")
        assert "signal" not in c or "after" in c, c["id"]


def _prepare(case: dict[str, Any], root: Path, good_run: Path) -> Path:
    """The case's work folder under ``root`` (three levels down), with its inputs."""
    work = root / "a" / "b" / "work"
    work.mkdir(parents=True)
    for item in case.get("copy", ()):
        src, _, dest = item.partition(":")
        shutil.copy(CASE_DIR / src, work / (dest or src))
    _setup(work, case.get("setup", []), good_run)
    return work


def _replay(case: dict[str, Any], root: Path, good_run: Path) -> dict[str, Any]:
    """Run one case in a fresh folder under ``root``: what the test then judges."""
    work = _prepare(case, root, good_run)
    before = _snapshot(root)
    try:
        code, stderr, seconds = _run(case, work)
    except _Failed as err:
        return {"failed": str(err)}
    return {"root": root, "work": work, "before": before, "after": _snapshot(root),
            "code": code, "stderr": stderr, "seconds": seconds}


@pytest.fixture(scope="session")
def replayed(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory,
             good_run: Path) -> dict[str, Any]:
    """The selected cases without a signal, replayed up front in parallel subprocesses.

    Each case still has its own folder, snapshot and process; only the waiting overlaps,
    which keeps the whole corpus well within its time budget. Cases that send a signal
    after a delay run alone, in their test, so that the delay means what it says.
    """
    selected = [item.callspec.params["case"] for item in request.session.items
                if getattr(item, "originalname", "") == "test_hostile_case"]
    batch = [c for c in selected if "signal" not in c
             and not (c.get("nonroot") and os.geteuid() == 0)]
    with ThreadPoolExecutor(WORKERS) as pool:
        futures = {c["id"]: pool.submit(_replay, c, tmp_path_factory.mktemp("hostile"),
                                        good_run) for c in batch}
        return {key: future.result() for key, future in futures.items()}


@pytest.mark.parametrize("case", [_param(c) for c in CASES])
def test_hostile_case(case: dict[str, Any], tmp_path: Path, good_run: Path,
                      replayed: dict[str, Any]) -> None:
    if case.get("nonroot") and os.geteuid() == 0:
        pytest.skip("file permissions do not stop root")
    outcome = replayed.get(case["id"]) or _replay(case, tmp_path, good_run)
    if "failed" in outcome:
        pytest.fail(outcome["failed"])
    code, stderr, seconds = outcome["code"], outcome["stderr"], outcome["seconds"]
    before, after, root = outcome["before"], outcome["after"], outcome["root"]

    lines = stderr.splitlines()
    shown = "\n".join(lines[-12:])
    expected = case["expect"] if isinstance(case["expect"], list) else [case["expect"]]
    assert code in expected, (
        f"exit {code}, expected {case['expect']} ({case['why']}) after {seconds:.1f} s; "
        f"stderr:\n{shown}")
    if not case.get("traceback_ok"):  # --debug asks for one
        assert "Traceback" not in stderr, f"traceback on stderr:\n{shown}"
        assert len(lines) <= MAX_STDERR_LINES, f"{len(lines)} stderr lines:\n{shown}"
    assert "Warning:" not in stderr, f"a warning reached the terminal:\n{shown}"

    prefix = outcome["work"].relative_to(root).as_posix() + "/"
    # a failed hardware run keeps its log (the one exception to "complete outputs or none")
    creates = [prefix + p for p in case.get("creates" if code == 0 else "creates_on_failure",
                                            ())]
    modifies = {prefix + p for p in case.get("modifies", ())} if code == 0 else set()
    new = sorted(p for p in set(after) - set(before)
                 if not any(fnmatch.fnmatchcase(p, pattern) for pattern in creates))
    gone = sorted(set(before) - set(after))
    changed = sorted(p for p in set(before) & set(after)
                     if before[p] != after[p] and p not in modifies)
    assert not (new or gone or changed), (
        f"work folder changed: new {new}, removed {gone}, modified {changed}")
    missing = [p for p in creates if "*" not in p and p not in after]
    assert not missing, f"not written: {missing}"
    for p in sorted(set(after) - set(before)) + sorted(modifies):
        if p.endswith(".json") and after.get(p, ("",))[0] == "file":
            _strict_json(root / p)
