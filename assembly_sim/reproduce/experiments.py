"""The thesis' experiments: which bundled scenario, which overrides, at which sizes.

Every experiment is one sweep row: a bundled scenario, typed overrides and a seed, run
by the sweep machinery's executors (:mod:`assembly_sim.sweep.execute`: this process, or
local worker processes), exactly as ``assembly-sim sweep`` runs its rows. The row says
whether the run finished (``status``, ``reason``) and how long it took; a run that fails
is a failed row with a one-line reason, never a crash. The hexagon's robustness study
(Fig. 5.1) is the bundled sweep ``scenarios/sweeps/hexagon_noise.toml`` itself, its rows
run together with the others.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

from ..config.bundled import bundled_scenario
from ..core.results import Result
from ..sweep.execute import Outcome, SweepAborted, Task, load_scenario, make_executor
from ..sweep.grid import cell_text
from ..sweep.spec import Row, Sweep, build_sweep

__all__ = [
    "ALPHA1_LEVELS", "FIG38_OTHER_ALPHAS", "HEXAGON_SWEEP", "NOISE_LEVELS", "Experiment",
    "Runs", "Sizes", "experiments", "hexagon_key", "hexagon_rows", "hexagon_sweep",
    "run_experiments",
]

#: Noise levels of Fig. 3.6 / 3.7 (all alpha equal) and the alpha1 values of Fig. 3.8
#: (plus alpha1 = 2 to test "beyond 1 did not change performance").
NOISE_LEVELS = (1.0, 0.1, 0.01, 0.005, 0.001, 0.0001, 0.0)
ALPHA1_LEVELS = (2.0, 1.0, 0.1, 0.01, 0.005, 0.0)
#: alpha2 = alpha3 = alpha4 of Fig. 3.8: the text's 0.01 (the appendix code uses 0.001).
FIG38_OTHER_ALPHAS = 0.01
#: The bundled sweep file of the hexagon's success rate against physics.impulse_noise.
HEXAGON_SWEEP = "hexagon_noise"


@dataclass(frozen=True)
class Sizes:
    """How big the runs are: continuous ensembles, end time, discrete steps, hexagon sweep.

    ``hexagon_seeds`` seeds (0 .. n-1) at every ``hexagon_every``-th impulse noise level of
    the bundled hexagon sweep.
    """

    continuous_n: tuple[int, int]
    t_end: float
    steps: int
    long_steps: int
    part_b_steps: int | None
    hexagon_seeds: int = 20
    hexagon_every: int = 1

    @classmethod
    def pick(cls, quick: bool) -> Sizes:
        if quick:
            return cls((50, 100), 300.0, 1000, 2000, 1500, hexagon_seeds=4, hexagon_every=3)
        return cls((1000, 2000), 1e5, 10000, 20000, None)


@dataclass(frozen=True)
class Experiment:
    """One sweep row: ``key`` (e.g. ``fig3_6/0.1``), a scenario, overrides and a seed.

    ``scenario`` is a bundled name (``thesis/point_to_point``) or a path; ``seed`` None
    runs the scenario's own seed. ``keep`` False: the claims need only the row's scalar
    results (``assembly.success``), not the whole Result (curves, poses).
    """

    key: str
    scenario: str
    overrides: Mapping[str, Any] = field(default_factory=dict)
    seed: int | None = None
    keep: bool = True


@dataclass
class Runs:
    """What running the experiments gave, keyed by ``Experiment.key``.

    ``results``: the Results of the finished rows that kept them; ``failed``: the one-line
    reason of every failed row; ``rows``: every row as the sweep records it (scenario,
    overrides, seed, status, reason, scalar metrics, wall_seconds, the ``assembly-sim run``
    command that reproduces it).
    """

    results: dict[str, Result]
    failed: dict[str, str]
    rows: dict[str, dict[str, Any]]


def _alphas(a1: float, rest: float) -> dict[str, float]:
    return {"noise.alpha1": a1, "noise.alpha2": rest, "noise.alpha3": rest, "noise.alpha4": rest}


def hexagon_sweep(sizes: Sizes) -> Sweep:
    """The bundled hexagon sweep at ``sizes``: its levels (every ``hexagon_every``-th) x
    seeds 0 .. ``hexagon_seeds`` - 1."""
    sweep, _ = build_sweep(sweep_file=HEXAGON_SWEEP, seeds=f"0-{sizes.hexagon_seeds - 1}")
    if sizes.hexagon_every > 1:
        axes = tuple(dataclasses.replace(a, values=a.values[::sizes.hexagon_every], spec=None)
                     for a in sweep.axes)
        sweep = dataclasses.replace(sweep, axes=axes)
    return dataclasses.replace(sweep, description="Hexagon assembly (Fig. 5.1): success rate "
                               f"against physics.impulse_noise, {len(sweep.seeds)} seeds per "
                               "level")


def hexagon_key(row: Row) -> str:
    """The experiment key of a hexagon sweep row: ``fig5_1/physics.impulse_noise=0.1/seed=3``."""
    point = ",".join(f"{k}={cell_text(v)}" for k, v in row.point)
    return f"fig5_1/{point}/seed={row.seed}"


def experiments(sizes: Sizes) -> list[Experiment]:
    """Every run the figures and claims need (part B's scenarios only if present)."""
    n1, n2 = sizes.continuous_n
    ct = {"continuous.t_end": sizes.t_end}
    keep_poses = {"record.poses_every": 1}
    runs = [
        Experiment("fig2_1/k=2n", "thesis/least_squares",
                   {"control.horizon": 240, "steps": 240, "record.error_samples": 241}),
        Experiment("fig2_1/k=5n", "thesis/least_squares",
                   {"control.horizon": 600, "steps": 600, "record.error_samples": 601}),
    ]
    for name, fig in (("point_to_point", "fig3_1"), ("circle_to_point", "fig3_2")):
        runs.append(Experiment(f"{fig}/n={n1}", f"thesis/{name}",
                               {**ct, "robots.count": n1, **keep_poses}))
        runs.append(Experiment(f"{fig}/n={n2}", f"thesis/{name}", {**ct, "robots.count": n2}))
    runs.append(Experiment("fig3_4/unidirectional", "thesis/point_to_point",
                           {**ct, "robots.count": n1, "control.unidirectional": True}))
    steps = {"steps": sizes.steps}
    every = max(1, sizes.steps // 1000)
    runs.append(Experiment("fig3_5", "thesis/robotics_to_illinois",
                           {**steps, "record.poses_every": every}))
    for level in NOISE_LEVELS:
        runs.append(Experiment(f"fig3_6/{level!r}", "thesis/robotics_to_illinois",
                               {**steps, **_alphas(level, level)}))
        runs.append(Experiment(f"fig3_7/{level!r}", "thesis/identical_robots",
                               {**steps, **_alphas(level, level)}))
    for a1 in ALPHA1_LEVELS:
        runs.append(Experiment(f"fig3_8/{a1!r}", "thesis/identical_robots",
                               {**steps, **_alphas(a1, FIG38_OTHER_ALPHAS)}))
    long = {"steps": sizes.long_steps}
    runs.append(Experiment("fig3_9/1/eps", "thesis/robotics_to_illinois", long))
    runs.append(Experiment("fig3_9/uniform", "thesis/robotics_to_illinois",
                           {**long, "control.inverse_epsilon": False}))
    part_b = {} if sizes.part_b_steps is None else {"steps": sizes.part_b_steps}
    for key, name, every in (("fig3_10", "obstacles", 10), ("fig3_11", "rmslab", 1)):
        if bundled_scenario(f"thesis/{name}") is not None:
            runs.append(Experiment(key, f"thesis/{name}", {**part_b, "record.poses_every": every}))
    # 4.4.1 / 4.4.2 on the emulated fleet (the same size in both modes: ~1 s a run)
    runs.append(Experiment("fig4_3/online_calibration", "segbot_box"))
    runs.append(Experiment("fig4_3/online_calibration/matlab", "segbot_box",
                           {"hardware.timing": "matlab"}))
    runs.append(Experiment("fig4_4/no_calibration", "segbot_box",
                           {"calibration.enabled": False}))
    runs.append(Experiment("fig4_4/no_calibration/matlab", "segbot_box",
                           {"calibration.enabled": False, "hardware.timing": "matlab"}))
    hexagon = hexagon_sweep(sizes)
    runs += [Experiment(hexagon_key(row), hexagon.scenario, dict(hexagon.sets + row.point),
                        row.seed, keep=False) for row in hexagon.rows()]
    return runs


def _run_command(scenario: str, overrides: tuple[tuple[str, Any], ...]) -> str:
    """``assembly-sim run ...`` that reproduces a row (as ``Sweep.command_for``)."""
    import shlex

    parts = ["assembly-sim", "run", scenario]
    for key, value in overrides:
        parts += ["--seed", str(value)] if key == "seed" else ["--set",
                                                              f"{key}={cell_text(value)}"]
    return shlex.join(parts) + " --out DIR"


def _one_line(err: BaseException) -> str:
    text = str(err).strip().splitlines()
    return f"{type(err).__name__}: {text[0]}" if text else type(err).__name__


def _tasks(exps: list[Experiment]) -> tuple[list[Task], dict[int, dict[str, Any]]]:
    """One sweep task per experiment, and its row so far (index -> row).

    A scenario that cannot be read or built (a bad override) is a failed row at once,
    with the one-line reason a run would give.
    """
    from ..config.bundled import read_scenario_text

    texts: dict[str, tuple[str, str]] = {}
    tasks, rows = [], {}
    for index, exp in enumerate(exps):
        overrides = tuple(exp.overrides.items())
        row: dict[str, Any] = {"index": index, "key": exp.key, "scenario": exp.scenario,
                               "overrides": dict(exp.overrides), "seed": exp.seed,
                               "status": "failed", "reason": "", "metrics": {},
                               "wall_seconds": 0.0}
        rows[index] = row
        try:
            if exp.scenario not in texts:
                texts[exp.scenario] = read_scenario_text(exp.scenario)
            text, source = texts[exp.scenario]
            seed = exp.seed if exp.seed is not None else load_scenario(text, source,
                                                                       overrides).seed
        except Exception as err:  # the same one line a failed sweep row gets
            row["reason"] = _one_line(err)
            continue
        row["seed"] = seed
        row["command"] = _run_command(exp.scenario, overrides + (("seed", seed),))
        tasks.append(Task(index, text, source, overrides + (("seed", seed),), exp.keep))
    return tasks, rows


def _first(task: Task) -> bool:
    """The long continuous runs go first, so they do not end up last in the queue."""
    return not any(k == "continuous.t_end" for k, _ in task.overrides)


def run_experiments(
    exps: list[Experiment], jobs: int = 1, progress: Callable[[str], None] | None = None
) -> Runs:
    """Run ``exps`` as sweep rows (in ``jobs`` local processes when > 1).

    Each run is deterministic from its own scenario and seed, so the executor changes
    nothing but the wall time. A worker that dies (killed, out of memory) fails the rows
    that had not finished, with that reason. Ctrl-C / SIGTERM stop the workers at once.
    """
    tasks, rows = _tasks(exps)
    tasks.sort(key=_first)
    executor = make_executor(jobs)
    pending = {t.index for t in tasks}
    results: dict[int, Result] = {}

    def record(outcome: Outcome) -> None:
        row = rows[outcome.index]
        row.update(status=outcome.status, reason=outcome.reason, metrics=outcome.metrics,
                   wall_seconds=outcome.wall_seconds)
        if outcome.result is not None:
            results[outcome.index] = outcome.result
        pending.discard(outcome.index)
        if progress:
            progress(exps[outcome.index].key)

    try:
        for outcome in executor.outcomes(tasks):
            record(outcome)
    except SweepAborted as err:
        for index in sorted(pending):
            rows[index]["reason"] = str(err).split(";")[0]
    finally:
        executor.close()
    by_key = {exps[i].key: row for i, row in sorted(rows.items())}
    return Runs(
        results={exps[i].key: r for i, r in sorted(results.items())},
        failed={k: r["reason"] for k, r in by_key.items() if r["status"] != "ok"},
        rows=by_key,
    )


def hexagon_rows(sweep: Sweep, runs: Runs) -> dict[int, dict[str, Any]]:
    """The hexagon sweep's rows (sweep.results' format, by row index) from ``runs``."""
    out = {}
    for row in sweep.rows():
        done = runs.rows.get(hexagon_key(row))
        if done is not None:
            out[row.index] = {"index": row.index, "point": dict(row.point), "seed": row.seed,
                              "status": done["status"], "reason": done["reason"],
                              "metrics": done["metrics"],
                              "wall_seconds": done["wall_seconds"]}
    return out
