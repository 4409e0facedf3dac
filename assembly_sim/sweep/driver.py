"""Run a sweep into a directory: resumable, interruptible, one row file per finished run.

The driver is the only writer: workers (local or on a cluster) return outcomes, and this
process writes each as soon as it arrives. Ctrl-C and SIGTERM stop the sweep, keep every
finished row and assemble results.csv from them; ``resume=True`` runs only the rows that
have no file yet.
"""

from __future__ import annotations

import signal
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .. import ScenarioError
from .execute import Executor, InProcessExecutor, Outcome, Task
from .results import (
    read_rows,
    read_sweep_json,
    write_results_csv,
    write_row,
    write_sweep_json,
)
from .spec import Sweep

__all__ = ["SweepReport", "run_sweep"]


@dataclass(frozen=True)
class SweepReport:
    """What a call to :func:`run_sweep` did."""

    out: Path
    total: int
    finished: int  # rows with a file now (earlier ones included)
    ran: int  # rows this call finished
    failed: int  # failed rows in the whole sweep
    interrupted: bool
    wall_seconds: float

    @property
    def complete(self) -> bool:
        return self.finished == self.total


@contextmanager
def _sigterm_as_interrupt() -> Iterator[None]:
    """SIGTERM raises KeyboardInterrupt like Ctrl-C, so both keep the finished rows.

    It is an :class:`~assembly_sim.core.errors.Interrupted` that knows its signal, so
    the command exits 143 for SIGTERM and 130 for SIGINT.
    """
    from ..core.errors import Interrupted

    def handler(signum: int, frame: Any) -> None:
        raise Interrupted(signum)

    try:
        previous = signal.signal(signal.SIGTERM, handler)
    except ValueError:  # not the main thread: leave signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _check_resume(out: Path, sweep: Sweep, resume: bool) -> None:
    existing = read_sweep_json(out)
    has_rows = (out / "rows").is_dir() and any((out / "rows").glob("[0-9]*.json"))
    if existing is None:
        if has_rows:
            raise ScenarioError(f"--out {out}: has rows/ but no sweep.json; choose another "
                                "--out")
        return
    if not resume:
        finished, runs = existing.get("finished", 0), existing.get("runs", "?")
        what = ("it is complete; choose another --out" if finished == runs else
                "pass --resume to run the rest, or choose another --out")
        raise ScenarioError(f"--out {out}: already holds a sweep ({finished} of {runs} rows); "
                            f"{what}")
    if Sweep.from_definition(existing["definition"]).identity() != sweep.identity():
        raise ScenarioError(f"--resume: {out} holds a different sweep (scenario text, --set, "
                            "--grid or --seeds differ); choose another --out")


def _bar(total: int, initial: int, show: bool) -> Any:
    if not show or not sys.stderr.isatty():
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="run", desc="sweep", file=sys.stderr,
                dynamic_ncols=True)


def _row(sweep_row: Any, outcome: Outcome) -> dict[str, Any]:
    return {"index": sweep_row.index, "point": dict(sweep_row.point), "seed": sweep_row.seed,
            "status": outcome.status, "reason": outcome.reason, "metrics": outcome.metrics,
            "wall_seconds": outcome.wall_seconds}


def run_sweep(
    sweep: Sweep,
    out: str | Path,
    executor: Executor | None = None,
    *,
    resume: bool = False,
    keep_runs: bool = False,
    progress: bool = False,
) -> SweepReport:
    """Run ``sweep``'s rows that have no row file in ``out`` yet, then assemble results.

    Raises :class:`KeyboardInterrupt` (also on SIGTERM) or
    :class:`~assembly_sim.sweep.execute.SweepAborted` after writing results.csv and
    sweep.json from the rows finished so far.
    """
    from ..storage import held_signals, prepare_out_dir, write_result

    began = time.perf_counter()
    out = prepare_out_dir(out)
    _check_resume(out, sweep, resume)
    executor = executor or InProcessExecutor()
    rows = sweep.rows()
    done = read_rows(out)
    stray = [i for i in done if i >= len(rows) or done[i]["seed"] != rows[i].seed]
    if stray:
        raise ScenarioError(f"{out}/rows: row {stray[0]} does not belong to this sweep")
    write_sweep_json(out, sweep, done)  # the definition first: --resume checks it
    todo = [r for r in rows if r.index not in done]
    tasks = [Task(r.index, sweep.text, sweep.source, sweep.overrides(r), keep_runs)
             for r in todo]
    bar = _bar(len(rows), len(done), progress)
    ran = 0
    interrupted = False
    try:
        with _sigterm_as_interrupt():
            try:
                for outcome in executor.outcomes(tasks):
                    if outcome.result is not None:  # the run folder first, then its row
                        write_result(outcome.result, out / "runs" / f"{outcome.index:06d}")
                    row = _row(rows[outcome.index], outcome)
                    with held_signals():  # on disk and in results.csv, or in neither
                        write_row(out, row)
                        done[outcome.index] = row
                    ran += 1
                    if bar is not None:
                        bar.update(1)
            except KeyboardInterrupt:
                interrupted = True
                raise
            finally:
                executor.close()
    finally:
        if bar is not None:
            bar.close()
        write_results_csv(out, sweep, done)
        wall = round(time.perf_counter() - began, 3)
        write_sweep_json(out, sweep, done, {"wall_seconds": wall, "interrupted": interrupted})
    failed = sum(r["status"] != "ok" for r in done.values())
    return SweepReport(out, len(rows), len(done), ran, failed, interrupted, wall)
