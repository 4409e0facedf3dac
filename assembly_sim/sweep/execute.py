"""Running a sweep's rows: one task per row, on this process, a process pool, or Dask.

A task carries the scenario's TOML text and the row's typed overrides, nothing else: a
row's result depends only on them (every run makes its own generator from its seed), so
it cannot depend on scheduling order, worker count or executor. A run that raises
becomes a ``failed`` outcome with a one-line reason; only an executor that breaks (a
worker process killed, a lost cluster) stops the sweep, as :class:`SweepAborted`.
"""

from __future__ import annotations

import math
import os
import signal
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any, Protocol

from .. import ScenarioError
from ..core.errors import RunError
from .results import scalar_metrics

__all__ = [
    "DaskExecutor", "Executor", "InProcessExecutor", "Outcome", "PoolExecutor", "SweepAborted",
    "Task", "default_workers", "load_scenario", "make_executor", "run_task", "scenario_for",
]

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


def run_task(task: Task) -> Outcome:
    """Run one row; any exception from loading or running becomes a failed outcome."""
    from .. import run

    began = time.perf_counter()
    try:
        result = run(scenario_for(task))
        metrics = scalar_metrics(result.summary)
        bad = [k for k, v in metrics.items() if isinstance(v, float) and not math.isfinite(v)]
        if bad:
            raise RunError(f"{bad[0]} = {metrics[bad[0]]} is not finite; the run diverged")
    except Exception as err:  # one bad row must not sink the sweep
        return Outcome(task.index, "failed", _one_line(err),
                       wall_seconds=round(time.perf_counter() - began, 3))
    return Outcome(task.index, "ok", "", metrics, round(time.perf_counter() - began, 3),
                   result if task.keep else None)


class Executor(Protocol):
    """Runs tasks and yields their outcomes as they finish (in any order)."""

    def outcomes(self, tasks: list[Task]) -> Iterator[Outcome]: ...

    def close(self) -> None: ...


class InProcessExecutor:
    """Runs every task in this process, one after another (``--workers 1``)."""

    def outcomes(self, tasks: list[Task]) -> Iterator[Outcome]:
        for task in tasks:
            yield run_task(task)

    def close(self) -> None:
        pass


def _quiet_worker() -> None:
    """Pool workers ignore Ctrl-C: the parent catches it and stops them itself."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class PoolExecutor:
    """Local worker processes (``--workers N``), started fresh (spawn) for each sweep."""

    def __init__(self, workers: int) -> None:
        self.workers = workers
        self._pool: Any = None

    def outcomes(self, tasks: list[Task]) -> Iterator[Outcome]:
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed
        from concurrent.futures.process import BrokenProcessPool

        # spawn: workers do not inherit this process' threads, locks or signal handlers
        self._pool = ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context(
            "spawn"), initializer=_quiet_worker)
        futures = [self._pool.submit(run_task, t) for t in tasks]
        try:
            for future in as_completed(futures):
                yield future.result()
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

    def __init__(self, address: str) -> None:
        self.address = address
        self._client: Any = None
        self._futures: list[Any] = []
        try:
            import dask.distributed  # noqa: F401  (fail now, before anything is written)
        except ImportError:
            raise ScenarioError("--scheduler needs Dask's distributed scheduler, which is not "
                                "installed: pip install 'assembly_sim[dask]'") from None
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
        self._futures = self._client.map(run_task, tasks, pure=False)
        by_key = {f.key: t for f, t in zip(self._futures, tasks, strict=True)}
        for future in as_completed(self._futures, loop=self._client.loop):
            try:
                outcome = future.result()
            except Exception as err:
                if type(err).__name__ == "KilledWorker":
                    # This row's run killed every worker that tried it: record it, go on.
                    yield Outcome(by_key[future.key].index, "failed", _one_line(err))
                    continue
                raise SweepAborted(f"the Dask cluster failed a task ({_one_line(err)}); "
                                   "finished rows are kept, --resume runs the rest") from None
            future.release()
            yield outcome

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


def make_executor(workers: int | None = None, scheduler: str | None = None) -> Executor:
    """The executor the command line asks for: Dask, a process pool, or this process."""
    if scheduler is not None:
        if workers is not None:
            raise ScenarioError("--workers and --scheduler: choose one (the cluster has its "
                                "own workers)")
        return DaskExecutor(scheduler)
    n = default_workers() if workers is None else workers
    if n < 1:
        raise ScenarioError(f"--workers {n}: expected a whole number >= 1")
    return InProcessExecutor() if n == 1 else PoolExecutor(n)
