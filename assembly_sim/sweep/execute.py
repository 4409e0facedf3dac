"""Running a sweep's rows: one task per row, on this process, a process pool, or Dask.

A task carries the scenario's TOML text and the row's typed overrides, nothing else: a
row's result depends only on them (every run makes its own generator from its seed), so
it cannot depend on scheduling order, worker count or executor. A run that raises
becomes a ``failed`` outcome with a one-line reason; only an executor that breaks (a
worker process killed, a lost cluster) stops the sweep, as :class:`SweepAborted`.

Batching: rows that differ only in their seed or ``noise.*`` keys, of a scenario an
engine's fast path serves (the kinematic kernel), go to a worker together and run as rows
of one batched kernel call (``runtime.loop.run_many``). Each row is still bit for bit the
run ``assembly-sim run`` gives it alone; only ``wall_seconds`` is the batch's time shared.
"""

from __future__ import annotations

import math
import os
import signal
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from functools import partial
from typing import Any, Protocol

from .. import ScenarioError
from ..core.errors import RunError
from .results import scalar_metrics

__all__ = [
    "MAX_BATCH_ROWS", "DaskExecutor", "Executor", "InProcessExecutor", "Outcome",
    "PoolExecutor", "SweepAborted", "Task", "batch_tasks", "default_workers", "load_scenario",
    "make_executor", "run_batch_task", "run_task", "scenario_for",
]

#: Most rows in one batched task (a batch runs in one worker, in one kernel call).
MAX_BATCH_ROWS = 64

Pairs = tuple[tuple[str, Any], ...]


class SweepAborted(RuntimeError):
    """The executor broke (not a run): finished rows are kept, ``--resume`` runs the rest."""


@dataclass(frozen=True)
class Task:
    """What a worker needs for one row; small and picklable."""

    index: int
    text: str
    source: str
    overrides: Pairs
    keep: bool = False  # return the whole Result (for --keep-runs)


@dataclass
class Outcome:
    """A finished row: ``status`` ``ok`` or ``failed`` (then ``reason`` says why)."""

    index: int
    status: str
    reason: str = ""
    metrics: dict[str, Any] = field(default_factory=dict)
    wall_seconds: float = 0.0
    result: Any = None  # assembly_sim.Result when the task asked for it


def load_scenario(text: str, source: str, overrides: Pairs):
    """The scenario from TOML ``text`` with typed ``overrides``: the sweep's ONE load call.

    The values are what ``--set K=V`` reads from the row's text (floats round-trip by
    ``repr``), so ``assembly-sim run ... --set K=V`` builds the identical scenario.
    """
    from .. import loads

    return loads(text, source, dict(overrides))


def scenario_for(task: Task):
    """The scenario of one row."""
    return load_scenario(task.text, task.source, task.overrides)


def _one_line(err: BaseException) -> str:
    text = str(err).strip().splitlines()
    return f"{type(err).__name__}: {text[0]}" if text else type(err).__name__


def _finite_metrics(summary: Mapping[str, Any]) -> dict[str, Any]:
    metrics = scalar_metrics(summary)
    bad = [k for k, v in metrics.items() if isinstance(v, float) and not math.isfinite(v)]
    if bad:
        raise RunError(f"{bad[0]} = {metrics[bad[0]]} is not finite; the run diverged")
    return metrics


def run_task(task: Task) -> Outcome:
    """Run one row; any exception from loading or running becomes a failed outcome."""
    from .. import run

    began = time.perf_counter()
    try:
        result = run(scenario_for(task))
        metrics = _finite_metrics(result.summary)
    except Exception as err:  # one bad row must not sink the sweep
        return Outcome(task.index, "failed", _one_line(err),
                       wall_seconds=round(time.perf_counter() - began, 3))
    return Outcome(task.index, "ok", "", metrics, round(time.perf_counter() - began, 3),
                   result if task.keep else None)


def run_batch_task(batch: Sequence[Task], threads: int | None = None) -> list[Outcome]:
    """Run rows together (``runtime.loop.run_many``); each row's outcome as ``run_task``'s.

    ``threads``: the kernel's threads (1 in worker processes: the workers are the
    parallelism). ``wall_seconds`` of each row is the batch's time over its rows.
    """
    from ..runtime.loop import run_many

    if len(batch) == 1:
        return [run_task(batch[0])]
    began = time.perf_counter()
    loaded, failed = [], {}
    for task in batch:
        try:
            loaded.append((task, scenario_for(task)))
        except Exception as err:  # this row fails; the others still run
            failed[task.index] = _one_line(err)
    results = run_many([s for _, s in loaded], threads=threads, return_exceptions=True)
    wall = round((time.perf_counter() - began) / len(batch), 3)
    by_index: dict[int, Outcome] = {
        i: Outcome(i, "failed", reason, wall_seconds=wall) for i, reason in failed.items()}
    for (task, _), result in zip(loaded, results, strict=True):
        try:
            if isinstance(result, BaseException):
                raise result
            metrics = _finite_metrics(result.summary)
        except Exception as err:
            by_index[task.index] = Outcome(task.index, "failed", _one_line(err),
                                           wall_seconds=wall)
            continue
        by_index[task.index] = Outcome(task.index, "ok", "", metrics, wall,
                                       result if task.keep else None)
    return [by_index[t.index] for t in batch]


def _batch_group(task: Task) -> str:
    """Rows with equal keys differ only in their seed and ``noise.*`` values."""
    rest = tuple((k, v) for k, v in task.overrides
                 if k != "seed" and not k.startswith("noise."))
    return repr((task.text, task.source, rest, task.keep))


def _batchable(task: Task) -> bool:
    """Whether the row's scenario runs on a fast path that batches (a bad row: no)."""
    from ..core import registry

    try:
        fast = registry.fast_path(scenario_for(task))
    except Exception:  # the row fails on its own, with its reason
        return False
    return fast is not None and fast.batch is not None


def batch_tasks(tasks: Sequence[Task], workers: int = 1) -> list[list[Task]]:
    """``tasks`` cut into the lists each worker runs at once.

    Rows of a batchable group (:func:`_batch_group`, one scenario load decides) go in
    batches of at most :data:`MAX_BATCH_ROWS`, and at most ``len(group) / workers`` so
    every worker gets some; every other row is a batch of its own.
    """
    groups: dict[str, list[Task]] = {}
    for task in tasks:
        groups.setdefault(_batch_group(task), []).append(task)
    out: list[list[Task]] = []
    for group in groups.values():
        if len(group) == 1 or not _batchable(group[0]):
            out.extend([t] for t in group)
            continue
        size = max(1, min(MAX_BATCH_ROWS, math.ceil(len(group) / max(1, workers))))
        out.extend(group[i:i + size] for i in range(0, len(group), size))
    return out


class Executor(Protocol):
    """Runs tasks and yields their outcomes as they finish (in any order)."""

    def outcomes(self, tasks: list[Task]) -> Iterator[Outcome]: ...

    def close(self) -> None: ...


class InProcessExecutor:
    """Runs every task in this process, one batch after another (``--workers 1``).

    ``batch=False`` runs each row alone (the results are the same; for comparisons).
    """

    def __init__(self, batch: bool = True) -> None:
        self.batch = batch

    def outcomes(self, tasks: list[Task]) -> Iterator[Outcome]:
        if not self.batch:
            for task in tasks:
                yield run_task(task)
            return
        for batch in batch_tasks(tasks, 1):
            yield from run_batch_task(batch)

    def close(self) -> None:
        pass


def _quiet_worker() -> None:
    """Pool workers ignore Ctrl-C: the parent catches it and stops them itself."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class PoolExecutor:
    """Local worker processes (``--workers N``), started fresh (spawn) for each sweep.

    Batches run in the workers with one kernel thread each; ``batch=False`` sends every
    row alone.
    """

    def __init__(self, workers: int, batch: bool = True) -> None:
        self.workers = workers
        self.batch = batch
        self._pool: Any = None

    def outcomes(self, tasks: list[Task]) -> Iterator[Outcome]:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed
        from concurrent.futures.process import BrokenProcessPool

        # spawn: workers do not inherit this process' threads, locks or signal handlers
        self._pool = ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context(
            "spawn"), initializer=_quiet_worker)
        batches = batch_tasks(tasks, self.workers) if self.batch else [[t] for t in tasks]
        work = partial(run_batch_task, threads=1)
        futures = [self._pool.submit(work, b) for b in batches]
        try:
            for future in as_completed(futures):
                yield from future.result()
        except BrokenProcessPool:
            raise SweepAborted("a worker process died (killed, or out of memory); finished "
                               "rows are kept, --resume runs the rest") from None

    def close(self) -> None:
        pool, self._pool = self._pool, None
        if pool is None:
            return
        # Running rows are abandoned (they are re-run on --resume), so stop their workers
        # instead of waiting for them.
        processes = list(getattr(pool, "_processes", {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for p in processes:
            if p.is_alive():
                p.terminate()
        for p in processes:
            p.join(timeout=5)


class DaskExecutor:
    """The same tasks on an existing Dask distributed cluster (``--scheduler ADDRESS``).

    The workers need assembly_sim installed; the scenario travels inside each task, so
    they need no shared files.
    """

    def __init__(self, address: str, batch: bool = True) -> None:
        self.address = address
        self.batch = batch
        self._client: Any = None
        self._futures: list[Any] = []
        try:
            import dask.distributed  # noqa: F401  (fail now, before anything is written)
        except ImportError:
            raise ScenarioError("--scheduler needs Dask's distributed scheduler, which is not "
                                "installed: the 'dask' extra (in a checkout: pip install -e "
                                "'.[dask]')") from None
        self._probe()

    def _probe(self) -> None:
        """Fail at once on a tcp:// address nobody listens on (Dask would retry for 10 s)."""
        import socket
        from urllib.parse import urlsplit

        if not self.address.startswith("tcp://"):
            return
        try:
            parts = urlsplit(self.address)
            host, port = parts.hostname, parts.port
        except ValueError:
            host = port = None
        if not host or not port:
            raise ScenarioError(f"--scheduler {self.address}: expected tcp://HOST:PORT")
        try:
            socket.create_connection((host, port), timeout=5).close()
        except OSError as err:
            raise ScenarioError(f"--scheduler {self.address}: cannot connect "
                                f"({err.strerror or err})") from None

    def outcomes(self, tasks: list[Task]) -> Iterator[Outcome]:
        from dask.distributed import Client, as_completed

        try:
            self._client = Client(self.address, timeout=10, set_as_default=False)
        except (OSError, TimeoutError, ValueError) as err:
            raise ScenarioError(f"--scheduler {self.address}: cannot connect "
                                f"({_one_line(err)})") from None
        workers = max(1, len(self._client.scheduler_info().get("workers", {})))
        batches = batch_tasks(tasks, workers) if self.batch else [[t] for t in tasks]
        # threads=1: a worker may run several tasks at once, on its own threads
        self._futures = self._client.map(partial(run_batch_task, threads=1), batches,
                                         pure=False)
        by_key = {f.key: b for f, b in zip(self._futures, batches, strict=True)}
        for future in as_completed(self._futures, loop=self._client.loop):
            try:
                outcomes = future.result()
            except Exception as err:
                if type(err).__name__ == "KilledWorker":
                    # This batch killed every worker that tried it: record it, go on.
                    for task in by_key[future.key]:
                        yield Outcome(task.index, "failed", _one_line(err))
                    continue
                raise SweepAborted(f"the Dask cluster failed a task ({_one_line(err)}); "
                                   "finished rows are kept, --resume runs the rest") from None
            future.release()
            yield from outcomes

    def close(self) -> None:
        client, self._client = self._client, None
        if client is None:
            return
        try:
            client.cancel(self._futures)
        finally:
            self._futures = []
            client.close()


def default_workers() -> int:
    """One worker per CPU this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def make_executor(workers: int | None = None, scheduler: str | None = None,
                  batch: bool = True) -> Executor:
    """The executor the command line asks for: Dask, a process pool, or this process.

    ``batch=False`` runs every row alone instead of batching (the same results).
    """
    if scheduler is not None:
        if workers is not None:
            raise ScenarioError("--workers and --scheduler: choose one (the cluster has its "
                                "own workers)")
        return DaskExecutor(scheduler, batch)
    n = default_workers() if workers is None else workers
    if n < 1:
        raise ScenarioError(f"--workers {n}: expected a whole number >= 1")
    return InProcessExecutor(batch) if n == 1 else PoolExecutor(n, batch)
