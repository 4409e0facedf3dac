"""The thesis' experiments: which bundled scenario, which overrides, at which sizes.

Every experiment is a bundled scenario under ``thesis/`` plus typed overrides, run
through the public API (:func:`assembly_sim.load`, :func:`assembly_sim.run`); independent
runs go to a process pool. A run that fails becomes a one-line reason, never a crash.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import Any

from ..config.bundled import bundled_scenario
from ..config.scenario import load
from ..core.results import Result
from ..runtime.loop import run

__all__ = [
    "ALPHA1_LEVELS", "FIG38_OTHER_ALPHAS", "NOISE_LEVELS", "Experiment", "Sizes",
    "experiments", "run_experiments",
]

#: Noise levels of Fig. 3.6 / 3.7 (all alpha equal) and the alpha1 values of Fig. 3.8
#: (plus alpha1 = 2 to test "beyond 1 did not change performance").
NOISE_LEVELS = (1.0, 0.1, 0.01, 0.005, 0.001, 0.0001, 0.0)
ALPHA1_LEVELS = (2.0, 1.0, 0.1, 0.01, 0.005, 0.0)
#: alpha2 = alpha3 = alpha4 of Fig. 3.8: the text's 0.01 (the appendix code uses 0.001).
FIG38_OTHER_ALPHAS = 0.01


@dataclass(frozen=True)
class Sizes:
    """How big the runs are: continuous ensembles, end time, discrete steps."""

    continuous_n: tuple[int, int]
    t_end: float
    steps: int
    long_steps: int
    part_b_steps: int | None

    @classmethod
    def pick(cls, quick: bool) -> Sizes:
        if quick:
            return cls((50, 100), 300.0, 1000, 2000, 1500)
        return cls((1000, 2000), 1e5, 10000, 20000, None)


@dataclass(frozen=True)
class Experiment:
    """One run: ``key`` (e.g. ``fig3_6/0.1``), a bundled scenario, and overrides."""

    key: str
    scenario: str
    overrides: Mapping[str, Any] = field(default_factory=dict)

    @property
    def name(self) -> str:
        """The bundled scenario's name, e.g. ``thesis/point_to_point``."""
        return f"thesis/{self.scenario}"


def _alphas(a1: float, rest: float) -> dict[str, float]:
    return {"noise.alpha1": a1, "noise.alpha2": rest, "noise.alpha3": rest, "noise.alpha4": rest}


def experiments(sizes: Sizes) -> list[Experiment]:
    """Every run the figures and claims need (part B's scenarios only if present)."""
    n1, n2 = sizes.continuous_n
    ct = {"continuous.t_end": sizes.t_end}
    keep_poses = {"record.poses_every": 1}
    runs = [
        Experiment("fig2_1/k=2n", "least_squares",
                   {"control.horizon": 240, "steps": 240, "record.error_samples": 241}),
        Experiment("fig2_1/k=5n", "least_squares",
                   {"control.horizon": 600, "steps": 600, "record.error_samples": 601}),
    ]
    for name, fig in (("point_to_point", "fig3_1"), ("circle_to_point", "fig3_2")):
        runs.append(Experiment(f"{fig}/n={n1}", name, {**ct, "robots.count": n1, **keep_poses}))
        runs.append(Experiment(f"{fig}/n={n2}", name, {**ct, "robots.count": n2}))
    runs.append(Experiment("fig3_4/unidirectional", "point_to_point",
                           {**ct, "robots.count": n1, "control.unidirectional": True}))
    steps = {"steps": sizes.steps}
    every = max(1, sizes.steps // 1000)
    runs.append(Experiment("fig3_5", "robotics_to_illinois",
                           {**steps, "record.poses_every": every}))
    for level in NOISE_LEVELS:
        runs.append(Experiment(f"fig3_6/{level!r}", "robotics_to_illinois",
                               {**steps, **_alphas(level, level)}))
        runs.append(Experiment(f"fig3_7/{level!r}", "identical_robots",
                               {**steps, **_alphas(level, level)}))
    for a1 in ALPHA1_LEVELS:
        runs.append(Experiment(f"fig3_8/{a1!r}", "identical_robots",
                               {**steps, **_alphas(a1, FIG38_OTHER_ALPHAS)}))
    long = {"steps": sizes.long_steps}
    runs.append(Experiment("fig3_9/1/eps", "robotics_to_illinois", long))
    runs.append(Experiment("fig3_9/uniform", "robotics_to_illinois",
                           {**long, "control.inverse_epsilon": False}))
    part_b = {} if sizes.part_b_steps is None else {"steps": sizes.part_b_steps}
    for key, name, every in (("fig3_10", "obstacles", 10), ("fig3_11", "rmslab", 1)):
        if bundled_scenario(f"thesis/{name}") is not None:
            runs.append(Experiment(key, name, {**part_b, "record.poses_every": every}))
    return runs


def _run_one(exp: Experiment) -> Result | str:
    """The run's result, or a one-line reason it failed (the report lists failures)."""
    try:
        return run(load(exp.name, exp.overrides))
    except Exception as err:  # one broken scenario must not sink the report
        return f"{type(err).__name__}: {err}".splitlines()[0]


def _worker_init() -> None:
    """Workers leave SIGINT to the parent, which stops them (no traceback per worker)."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Cancel what has not started and terminate the running workers."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in processes:
        proc.terminate()
    for proc in processes:
        proc.join(5)


def run_experiments(
    exps: list[Experiment], jobs: int = 1, progress: Callable[[str], None] | None = None
) -> tuple[dict[str, Result], dict[str, str]]:
    """Run ``exps`` (in ``jobs`` processes when > 1).

    Returns the results and the failures (reason per key), both keyed by
    ``Experiment.key``. Each run is deterministic from its own scenario seed, so the pool
    changes nothing but the wall time.
    """
    outcomes: dict[str, Result | str] = {}
    if jobs <= 1:
        for exp in exps:
            outcomes[exp.key] = _run_one(exp)
            if progress:
                progress(exp.key)
    else:
        import multiprocessing

        # The long continuous runs first, so they do not end up last in the queue.
        order = sorted(exps, key=lambda e: not e.key.startswith(("fig3_1", "fig3_2", "fig3_4")))
        ctx = multiprocessing.get_context("spawn")
        pool = ProcessPoolExecutor(jobs, mp_context=ctx, initializer=_worker_init)
        try:
            futures = {exp.key: pool.submit(_run_one, exp) for exp in order}
            for key, future in futures.items():
                outcomes[key] = future.result()
                if progress:
                    progress(key)
        except BaseException:  # Ctrl-C, SIGTERM: stop the workers now, not after the queue
            _stop(pool)
            raise
        pool.shutdown()
    results: dict[str, Result] = {}
    failed: dict[str, str] = {}
    for e in exps:  # in the order of exps, not of completion
        outcome = outcomes[e.key]
        if isinstance(outcome, Result):
            results[e.key] = outcome
        else:
            failed[e.key] = outcome
    return results, failed


