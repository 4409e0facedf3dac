"""``assembly-sim reproduce``: run the thesis' experiments, draw its figures, check its claims.

:mod:`.experiments` lists the runs (bundled scenarios plus typed overrides and a seed:
sweep rows) and runs them on the sweep's executors, :mod:`.claims` turns the results into
one row per thesis claim, :mod:`.plots` (the only matplotlib user here, with
:func:`assembly_sim.sweep.plot_sweep`) draws one PNG per figure, and :func:`reproduce`
writes ``report.md``, ``report.json`` and the hexagon sweep's folder ``hexagon_noise/``
(results.csv, sweep.json: ``assembly-sim plot DIR/hexagon_noise`` redraws it).
report.json's ``fingerprint`` (:mod:`.fingerprint`: package version, a hash of every
scenario as resolved, of the experiment list) tells whether a committed report is stale.

Sizes: the default uses the thesis' sizes (n = 1000 / 2000 robots to t = 1e5 in
continuous time, 10 000 / 20 000 discrete steps); ``quick`` shrinks them for a look in
seconds, and its claims are then checked on the small runs.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path
from typing import Any

from ..config.schema import ScenarioError
from .claims import NOTES, claims
from .experiments import (
    HEXAGON_SWEEP,
    Sizes,
    experiments,
    hexagon_rows,
    hexagon_sweep,
    run_experiments,
)
from .fingerprint import fingerprint

__all__ = ["reproduce"]

def _cell(text: str) -> str:
    """Table-safe: a '|' inside a cell would split it."""
    return text.replace("|", "\\|")


def _markdown(rows: list[dict[str, Any]], meta: dict[str, Any],
              hexagon: list[dict[str, Any]] | None) -> str:
    mark = {True: "yes", False: "**no**", None: "**failed** (run did not finish)"}
    failed = meta["failed_runs"]
    lines = [
        "# Reproduction of the thesis' figures and claims",
        "",
        f"Mode: {'quick (reduced sizes)' if meta['quick'] else 'full thesis sizes'}; "
        f"{meta['runs']} runs in {meta['wall_seconds']:.1f} s with {meta['jobs']} process(es); "
        + (f"**{len(failed)} of {meta['runs']} runs failed** (listed below)." if failed
           else "no run failed."),
        "Every run is a sweep row (a bundled scenario, typed overrides, a seed) run by the "
        "sweep's executors; report.json's `runs_detail` gives each row's status, wall time and "
        "the `assembly-sim run` command that repeats it, and the hexagon study is the sweep in "
        f"[{HEXAGON_SWEEP}/]({HEXAGON_SWEEP}/results.csv).",
        "Error = mean squared robot-to-goal distance for discrete runs (what the thesis' "
        "MATLAB plots), mean distance for continuous runs, summed distance [m] for the "
        "Segbots; V = eq. 2.11. 'tail' = median over the last 10 % of the samples. Each row "
        "states its criterion (ours: the thesis states its claims in words) and, in italics, "
        "the tags of the choices it rests on that are not the thesis' (listed below the "
        "table).",
        "",
        "| figure | thesis claim | measured | reproduced |",
        "| --- | --- | --- | --- |",
    ]
    for r in rows:
        tags = r.get("notes") or []
        note = (" *Not from the thesis: " + ", ".join(f"[{t}]" for t in tags) + ".*"
                if tags else "")
        lines.append(f"| {r['figure']} | {_cell(r['claim'])} | {_cell(r['measured'])}"
                     f"{_cell(note)} | {mark[r['reproduced']]} |")
    agree = sum(r["reproduced"] is True for r in rows)
    lines += ["", f"{agree} of {len(rows)} claims reproduced.", ""]
    cited = [t for t in NOTES if any(t in (r.get("notes") or []) for r in rows)]
    if cited:
        lines += ["Choices the rows rest on that are ours, not the thesis':", ""]
        lines += [f"- [{t}] {NOTES[t]}." for t in cited]
        lines.append("")
    if hexagon and any(p["finished"] for p in hexagon):
        lines += ["Fig. 5.1, hexagon success rate against `physics.impulse_noise` "
                  f"([{HEXAGON_SWEEP}/sweep.json]({HEXAGON_SWEEP}/sweep.json)):", "",
                  "| impulse noise | runs | assembled | rate | 95 % Wilson interval |",
                  "| --- | --- | --- | --- | --- |"]
        for p in hexagon:
            s = p["metrics"].get("assembly.success")
            if s is None:
                lines.append(f"| {p['point']['physics.impulse_noise']} | {p['runs']} | "
                             f"({p['runs'] - p['ok']} without a result) | | |")
                continue
            lines.append(f"| {p['point']['physics.impulse_noise']} | {s['n']} | "
                         f"{s['successes']} | {s['rate']:.2f} | "
                         f"{s['wilson_low']:.2f} .. {s['wilson_high']:.2f} |")
        lines.append("")
    if failed:
        lines += ["Runs that failed (their claims are marked failed):", ""]
        lines += [f"- `{key}`: {why}" for key, why in meta["failed_runs"].items()]
    lines += ["",
              "Figures: " + ", ".join(f"[{f}]({f})" for f in meta["figures"]), ""]
    return "\n".join(lines)


def _nulls_for_non_finite(value: Any) -> Any:
    """``value`` with infinite / NaN numbers as ``None`` (JSON null).

    A claim's numbers use infinity for "never reached" (the error never fell that far);
    strict JSON has no infinity, so the report says null: not reached, or not measured.
    """
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _nulls_for_non_finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_nulls_for_non_finite(v) for v in value]
    return value


def reproduce(
    out: str | Path, *, quick: bool = False, jobs: int | None = None,
    figures: bool = True, progress: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run everything, write ``out``/report.md, report.json and fig*.png; return the report.

    ``out`` is checked before any run and created only at the end; the figures and both
    reports appear together or (after an error or an interrupt) not at all.
    """
    from ..storage import Outputs, check_out_dir, dumps_strict
    from ..sweep.results import aggregate, write_results_csv, write_sweep_json

    out = check_out_dir(out)
    began = time.perf_counter()
    jobs = jobs if jobs is not None else min(4, os.cpu_count() or 1)
    sizes = Sizes.pick(quick)
    exps = experiments(sizes)
    made_from = fingerprint(exps)  # before the runs: what they load
    hexagon = hexagon_sweep(sizes)
    runs = run_experiments(exps, jobs, progress)
    hex_rows = hexagon_rows(hexagon, runs)
    points = aggregate(hexagon, hex_rows)
    rows = claims(runs.results, sizes, runs.failed, runs.rows, points)
    with Outputs() as outputs:
        scratch = outputs.scratch(out)
        # the hexagon study as a sweep folder: `assembly-sim plot` and `sweep --resume` read it
        sweep_dir = scratch / HEXAGON_SWEEP
        sweep_dir.mkdir()
        write_results_csv(sweep_dir, hexagon, hex_rows)
        write_sweep_json(sweep_dir, hexagon, hex_rows)
        for name in ("results.csv", "sweep.json"):
            outputs.adopt(sweep_dir / name, out / HEXAGON_SWEEP / name)
        drawn: list[str] = []
        if figures:
            from ..sweep import plot_sweep
            from .plots import draw_all

            drawn = draw_all(runs.results, sizes, scratch)
            if any(p["ok"] for p in points):
                plot_sweep(sweep_dir, scratch / "fig5_1.png")
                drawn.append("fig5_1.png")
            for name in drawn:
                outputs.adopt(scratch / name, out / name)
        meta = {"quick": quick, "jobs": jobs, "runs": len(exps), "figures": drawn,
                "failed_runs": runs.failed,
                "wall_seconds": round(time.perf_counter() - began, 1)}
        hexagon_keys = {r["key"] for r in runs.rows.values() if r["key"].startswith("fig5_1/")}
        report = {
            **meta,
            "sizes": asdict(sizes),
            "fingerprint": made_from,
            "claims": _nulls_for_non_finite(rows),
            "notes": {t: text for t, text in NOTES.items()
                      if any(t in r["notes"] for r in rows)},
            "runs_detail": {
                key: {k: row.get(k) for k in ("scenario", "overrides", "seed", "status",
                                               "reason", "wall_seconds", "command")}
                for key, row in runs.rows.items() if key not in hexagon_keys
            },
            "sweeps": {HEXAGON_SWEEP: {"folder": HEXAGON_SWEEP, "runs": len(hex_rows),
                                       "failed": sum(r["status"] != "ok"
                                                     for r in hex_rows.values()),
                                       "wall_seconds": round(sum(r["wall_seconds"] for r in
                                                                 hex_rows.values()), 1)}},
        }
        outputs.write_text(out / "report.json", dumps_strict(report, "report.json", indent=1)
                           + "\n")
        outputs.write_text(out / "report.md", _markdown(rows, meta, points))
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
    failed = report["failed_runs"]
    if not args.quiet:
        print(f"reproduce: {agree} of {len(report['claims'])} claims reproduced, "
              f"{len(report['figures'])} figures, {report['wall_seconds']:.1f} s; "
              f"wrote {args.out}/report.md")
    if failed:
        key, why = next(iter(failed.items()))
        print(f"reproduce: {len(failed)} of {report['runs']} runs failed; first: {key}: {why}",
              file=sys.stderr)
        return 3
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
