"""``assembly-sim reproduce``: run the thesis' experiments, draw its figures, check its claims.

Every experiment is a bundled scenario under ``scenarios/thesis/`` plus ``--set`` style
overrides, run through the public API (:func:`assembly_sim.load`, :func:`assembly_sim.run`);
independent runs go to a process pool. :mod:`reproduce_claims` turns the results into one
row per thesis claim, :mod:`reproduce_plots` (the only matplotlib user here) draws one PNG
per figure, and :func:`reproduce` writes ``report.md`` and ``report.json``.

Sizes: the default uses the thesis' sizes (n = 1000 / 2000 robots to t = 1e5 in
continuous time, 10 000 / 20 000 discrete steps); ``quick`` shrinks them for a look in
seconds, and its claims are then checked on the small runs.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from .runner import Result
from .schema import ScenarioError

__all__ = ["Experiment", "Sizes", "experiments", "reproduce", "run_experiments"]

THESIS = Path(__file__).resolve().parent.parent / "scenarios" / "thesis"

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
    overrides: tuple[str, ...] = ()

    @property
    def path(self) -> Path:
        return THESIS / f"{self.scenario}.toml"


def _alphas(a1: float, rest: float) -> tuple[str, ...]:
    return (f"noise.alpha1={a1!r}", f"noise.alpha2={rest!r}", f"noise.alpha3={rest!r}",
            f"noise.alpha4={rest!r}")


def experiments(sizes: Sizes) -> list[Experiment]:
    """Every run the figures and claims need (part B's scenarios only if present)."""
    n1, n2 = sizes.continuous_n
    ct = (f"continuous.t_end={sizes.t_end!r}",)
    keep_poses = ("record.poses_every=1",)
    runs = [
        Experiment("fig2_1/k=2n", "least_squares",
                   ("control.horizon=240", "steps=240", "record.error_samples=241")),
        Experiment("fig2_1/k=5n", "least_squares",
                   ("control.horizon=600", "steps=600", "record.error_samples=601")),
    ]
    for name, fig in (("point_to_point", "fig3_1"), ("circle_to_point", "fig3_2")):
        runs.append(Experiment(f"{fig}/n={n1}", name, ct + (f"robots.count={n1}",) + keep_poses))
        runs.append(Experiment(f"{fig}/n={n2}", name, ct + (f"robots.count={n2}",)))
    runs.append(Experiment("fig3_4/unidirectional", "point_to_point",
                           ct + (f"robots.count={n1}", "control.unidirectional=true")))
    steps = (f"steps={sizes.steps}",)
    every = max(1, sizes.steps // 1000)
    runs.append(Experiment("fig3_5", "robotics_to_illinois",
                           steps + (f"record.poses_every={every}",)))
    for level in NOISE_LEVELS:
        runs.append(Experiment(f"fig3_6/{level!r}", "robotics_to_illinois",
                               steps + _alphas(level, level)))
        runs.append(Experiment(f"fig3_7/{level!r}", "identical_robots",
                               steps + _alphas(level, level)))
    for a1 in ALPHA1_LEVELS:
        runs.append(Experiment(f"fig3_8/{a1!r}", "identical_robots",
                               steps + _alphas(a1, FIG38_OTHER_ALPHAS)))
    long = (f"steps={sizes.long_steps}",)
    runs.append(Experiment("fig3_9/1/eps", "robotics_to_illinois", long))
    runs.append(Experiment("fig3_9/uniform", "robotics_to_illinois",
                           long + ("control.inverse_epsilon=false",)))
    part_b = () if sizes.part_b_steps is None else (f"steps={sizes.part_b_steps}",)
    for key, name, every in (("fig3_10", "obstacles", 10), ("fig3_11", "rmslab", 1)):
        if (THESIS / f"{name}.toml").exists():
            runs.append(Experiment(key, name, part_b + (f"record.poses_every={every}",)))
    return runs


def _run_one(exp: Experiment) -> Result | str:
    """The run's result, or a one-line reason it failed (the report lists failures)."""
    from . import load, run

    try:
        return run(load(exp.path, exp.overrides))
    except Exception as err:  # one broken scenario must not sink the report
        return f"{type(err).__name__}: {err}".splitlines()[0]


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
        with ProcessPoolExecutor(jobs, mp_context=ctx) as pool:
            futures = {exp.key: pool.submit(_run_one, exp) for exp in order}
            for key, future in futures.items():
                outcomes[key] = future.result()
                if progress:
                    progress(key)
    results = {e.key: outcomes[e.key] for e in exps if isinstance(outcomes[e.key], Result)}
    failed = {e.key: outcomes[e.key] for e in exps if isinstance(outcomes[e.key], str)}
    return results, failed  # type: ignore[return-value]


def _markdown(rows: list[dict[str, Any]], meta: dict[str, Any]) -> str:
    mark = {True: "yes", False: "**no**", None: "not run"}
    lines = [
        "# Reproduction of the thesis' kinematic figures",
        "",
        f"Mode: {'quick (reduced sizes)' if meta['quick'] else 'full thesis sizes'}; "
        f"{meta['runs']} runs in {meta['wall_seconds']:.1f} s with {meta['jobs']} process(es).",
        "Error = mean squared robot-to-goal distance for discrete runs (what the thesis' "
        "MATLAB plots), mean distance for continuous runs; V = eq. 2.11. 'tail' = median "
        "over the last 10 % of the samples. Order-of-magnitude claims count as reproduced "
        "within 3 decades.",
        "",
        "| figure | thesis claim | measured | reproduced |",
        "| --- | --- | --- | --- |",
    ]
    for r in rows:
        lines.append(f"| {r['figure']} | {r['claim']} | {r['measured']} | "
                     f"{mark[r['reproduced']]} |")
    agree = sum(r["reproduced"] is True for r in rows)
    lines += ["", f"{agree} of {len(rows)} claims reproduced.", ""]
    if meta["failed_runs"]:
        lines += ["Runs that failed (their claims are marked 'not run'):", ""]
        lines += [f"- `{key}`: {why}" for key, why in meta["failed_runs"].items()]
    lines += ["",
              "Figures: " + ", ".join(f"[{f}]({f})" for f in meta["figures"]), ""]
    return "\n".join(lines)


def reproduce(
    out: str | Path, *, quick: bool = False, jobs: int | None = None,
    figures: bool = True, progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run everything, write ``out``/report.md, report.json and fig*.png; return the report."""
    from .reproduce_claims import claims

    out = Path(out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise ScenarioError(f"--out {out}: exists and is not a directory") from None
    began = time.perf_counter()
    jobs = jobs if jobs is not None else min(4, os.cpu_count() or 1)
    sizes = Sizes.pick(quick)
    exps = experiments(sizes)
    results, failed = run_experiments(exps, jobs, progress)
    rows = claims(results, sizes, failed)
    drawn: list[str] = []
    if figures:
        from .reproduce_plots import draw_all

        drawn = draw_all(results, sizes, out)
    meta = {"quick": quick, "jobs": jobs, "runs": len(exps), "figures": drawn,
            "failed_runs": failed, "wall_seconds": round(time.perf_counter() - began, 1)}
    report = {
        **meta,
        "sizes": asdict(sizes),
        "claims": rows,
        "runs_detail": {
            e.key: {"scenario": e.scenario, "overrides": list(e.overrides),
                    "wall_seconds": results[e.key].summary["wall_seconds"]}
            for e in exps if e.key in results
        },
    }
    (out / "report.json").write_text(json.dumps(report, indent=1) + "\n", encoding="utf-8")
    (out / "report.md").write_text(_markdown(rows, meta), encoding="utf-8")
    return report


def cmd_reproduce(args: Any) -> int:
    """``assembly-sim reproduce --out DIR [--quick] [--jobs N]``."""
    import sys

    if args.jobs is not None and args.jobs < 1:
        raise ScenarioError(f"--jobs {args.jobs}: expected a whole number >= 1")

    def say(key: str) -> None:
        if not args.quiet:
            print(f"  done {key}", file=sys.stderr, flush=True)

    report = reproduce(args.out, quick=args.quick, jobs=args.jobs, progress=say)
    agree = sum(r["reproduced"] is True for r in report["claims"])
    if not args.quiet:
        print(f"reproduce: {agree} of {len(report['claims'])} claims reproduced, "
              f"{len(report['figures'])} figures, {report['wall_seconds']:.1f} s; "
              f"wrote {args.out}/report.md")
    return 0


def add_reproduce_command(sub: Any) -> None:
    """Register the ``reproduce`` subcommand on the CLI's subparsers."""
    p = sub.add_parser("reproduce", help="run the thesis' experiments; write figures and a "
                       "claim-by-claim report")
    p.add_argument("--out", required=True, metavar="DIR", help="where report.md and PNGs go")
    p.add_argument("--quick", action="store_true", help="reduced sizes (seconds, not minutes)")
    p.add_argument("--jobs", type=int, metavar="N",
                   help="parallel processes (default: up to 4, one per CPU)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=cmd_reproduce)
