"""``assembly-sim reproduce``: sweep rows, every figure and claim row, honest criteria."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

import assembly_sim as a
from assembly_sim.reproduce import claims as claims_mod
from assembly_sim.reproduce.experiments import (
    Experiment,
    Sizes,
    experiments,
    hexagon_sweep,
    run_experiments,
)
from assembly_sim.reproduce.fingerprint import fingerprint

FIGURES = ["2_1", "3_1", "3_2", "3_4", "3_5", "3_6", "3_7", "3_8", "3_9", "5_1"]
CLAIMS = [
    "k = 5n converges exactly",
    "k = 2n is ill-conditioned",
    "give the same error curve",
    "identical robots without noise get stuck",
    "weighting by 1/eps improves convergence",
    "unidirectional converges slower",
    "large noise: the error diverges",
    "keep every robot out of the obstacles",
    "stabilizes around 0.37",
    "online calibration from eps = 1 learns the wheels' eps",
    "without calibration (eps = 1 throughout)",
    "push three diamonds into a hexagon",
    "succeeds across seeds under impulse noise",
]


def test_reproduce_quick_writes_figures_report_and_the_hexagon_sweep(cli, tmp_path):
    out = tmp_path / "rep"
    proc = cli("reproduce", "--out", out, "--quick", "--quiet", check=True)
    assert proc.stdout == ""
    report = json.loads((out / "report.json").read_text())
    text = (out / "report.md").read_text()
    assert report["quick"] is True and report["failed_runs"] == {}
    for fig in FIGURES:
        assert (out / f"fig{fig}.png").stat().st_size > 1000
        assert f"fig{fig}.png" in report["figures"]
    claims = [row["claim"] for row in report["claims"]]
    for words in CLAIMS:
        assert any(words in c for c in claims), words
        assert words in text
    for row in report["claims"]:
        assert row["reproduced"] in (True, False, None)
        assert row["measured"]
        for tag in row["notes"]:  # every cited choice is spelled out below the table
            assert f"- [{tag}] {report['notes'][tag]}" in text
    # the exact least-squares claim and the noise-free hexagon hold even at quick sizes
    assert report["claims"][0]["reproduced"] is True
    hexagon = next(r for r in report["claims"] if "into a hexagon" in r["claim"])
    assert hexagon["reproduced"] is True
    # every run is a sweep row: status, seed, wall time, and the command that repeats it
    detail = report["runs_detail"]["fig4_4/no_calibration"]
    assert detail["status"] == "ok" and detail["wall_seconds"] > 0
    assert detail["command"] == ("assembly-sim run segbot_box --set calibration.enabled=false "
                                 "--seed 0 --out DIR")
    # the hexagon study is a sweep folder: 3 levels x 4 seeds at quick size
    sweep = json.loads((out / "hexagon_noise" / "sweep.json").read_text())
    assert sweep["complete"] and [p["runs"] for p in sweep["points"]] == [4, 4, 4]
    with open(out / "hexagon_noise" / "results.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 12 and {r["status"] for r in rows} == {"ok"}
    assert report["sweeps"]["hexagon_noise"]["runs"] == 12
    # what it was made from, for tests/reproduce/test_report_current.py
    assert report["fingerprint"] == fingerprint(experiments(Sizes.pick(quick=True)))


def test_full_sizes_are_the_thesis_sizes():
    full = {e.key: e for e in experiments(Sizes.pick(quick=False))}
    assert full["fig3_1/n=2000"].overrides["robots.count"] == 2000
    assert full["fig3_2/n=1000"].overrides["continuous.t_end"] == 100000.0
    assert full["fig3_6/0.1"].overrides["steps"] == 10000
    assert full["fig3_9/1/eps"].overrides["steps"] == 20000
    # the bundled hexagon sweep as it is: 7 noise levels 0 .. 0.3, 20 seeds each
    hexagon = [e for e in full.values() if e.key.startswith("fig5_1/")]
    levels = sorted({e.overrides["physics.impulse_noise"] for e in hexagon})
    assert len(hexagon) == 140 and levels[0] == 0.0 and levels[-1] == 0.3 and len(levels) == 7
    assert sorted({e.seed for e in hexagon}) == list(range(20))
    assert not any(e.keep for e in hexagon)  # their scalar results suffice


def test_quick_hexagon_is_a_thinned_bundled_sweep():
    sweep = hexagon_sweep(Sizes.pick(quick=True))
    assert [v for a in sweep.axes for v in a.values] == [0.0, 0.15, 0.3]
    assert sweep.seeds == (0, 1, 2, 3)


SMALL = {"robots.count": 20, "steps": 50, "noise.alpha1": 0.01}


@pytest.mark.parametrize("jobs", [1, 2])
def test_rows_are_the_runs_the_api_gives_on_any_executor(jobs):
    exps = [Experiment("a", "thesis/robotics_to_illinois", SMALL, seed=3),
            Experiment("b", "thesis/robotics_to_illinois", SMALL),
            Experiment("c", "thesis/robotics_to_illinois", SMALL, seed=4, keep=False)]
    runs = run_experiments(exps, jobs)
    assert runs.failed == {} and set(runs.results) == {"a", "b"}
    for exp in exps:
        seed = 1 if exp.seed is None else exp.seed  # the scenario's own seed is 1
        direct = a.run(a.load(exp.scenario, {**exp.overrides, "seed": seed}))
        row = runs.rows[exp.key]
        assert row["seed"] == seed and row["status"] == "ok"
        assert row["metrics"]["final_error"] == direct.summary["final_error"]
        if exp.keep:
            assert runs.results[exp.key].summary["error"] == direct.summary["error"]


def test_a_dead_executor_fails_the_rows_it_did_not_finish(monkeypatch):
    from assembly_sim.reproduce import experiments as mod
    from assembly_sim.sweep.execute import InProcessExecutor, SweepAborted

    class Dies(InProcessExecutor):
        def outcomes(self, tasks):
            yield from super().outcomes(tasks[:1])
            raise SweepAborted("a worker process died (killed); finished rows are kept")

    monkeypatch.setattr(mod, "make_executor", lambda jobs: Dies())
    exps = [Experiment(k, "thesis/robotics_to_illinois", SMALL) for k in "ab"]
    runs = run_experiments(exps, 2)
    assert set(runs.results) == {"a"}
    assert runs.failed == {"b": "a worker process died (killed)"}


def test_bad_out_is_one_line(cli, tmp_path):
    target = tmp_path / "file"
    target.write_text("x")
    proc = cli("reproduce", "--out", target, "--quick")
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1


def test_a_failed_run_is_reported_and_exits_3(tmp_path, monkeypatch, capsys):
    """A run that fails becomes a failed row with its reason, the header counts it, and the
    command exits 3 (the reliability contract's 'a run failed')."""
    import argparse

    from assembly_sim.reproduce import command

    def two(sizes):
        return [Experiment("fig3_5", "thesis/robotics_to_illinois", {"steps": 5}),
                Experiment("fig3_6/0.1", "thesis/robotics_to_illinois", {"robots.count": 0})]

    monkeypatch.setattr(command, "experiments", two)
    args = argparse.Namespace(out=tmp_path / "r", quick=True, jobs=1, quiet=True)
    assert command.cmd_reproduce(args) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "1 of 2 runs failed" in err[0] and "robots.count" in err[0]
    report = (tmp_path / "r" / "report.md").read_text()
    assert "**1 of 2 runs failed**" in report.splitlines()[2]
    assert "`fig3_6/0.1`: " in report and "**failed**" in report
    detail = json.loads((tmp_path / "r" / "report.json").read_text())["runs_detail"]
    assert detail["fig3_6/0.1"]["status"] == "failed"
    assert "robots.count" in detail["fig3_6/0.1"]["reason"]


# -- the criteria measure what the claims say -------------------------------------------
def test_plateau_ratio_tells_a_plateau_from_a_falling_curve():
    steps = np.arange(1000.0)
    rng = np.random.default_rng(0)
    plateau = 1e3 * np.exp(-steps / 50) + 5 * (1 + 0.1 * rng.standard_normal(1000))
    falling = 1e3 * np.exp(-steps / 100)
    assert 0.9 < claims_mod.plateau_ratio(plateau) < 1.1
    assert claims_mod.plateau_ratio(falling) < 0.02


def test_convergence_rate_is_the_early_slope_in_decades_per_1000_steps():
    steps = np.arange(0.0, 10001.0, 5.0)
    fast = 1e3 * 10 ** (-steps * 2e-3) + 1.0  # 2 decades / 1000 steps, then a floor
    slow = 1e3 * 10 ** (-steps * 0.5e-3)
    assert claims_mod.convergence_rate(steps, fast) == pytest.approx(2.0, rel=0.02)
    assert claims_mod.convergence_rate(steps, slow) == pytest.approx(0.5, rel=1e-6)


def test_steps_to_a_fraction_of_the_start():
    steps = np.array([0.0, 10, 20, 30])
    values = np.array([100.0, 20, 0.5, 0.01])
    assert claims_mod.steps_to(steps, values, 1e-2) == 20
    assert claims_mod.steps_to(steps, values, 1e-6) == float("inf")
