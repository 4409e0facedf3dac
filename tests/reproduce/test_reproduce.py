"""``assembly-sim reproduce --quick``: every figure and every claim row is written."""

from __future__ import annotations

import json

from assembly_sim.reproduce.experiments import Sizes, experiments

FIGURES = ["2_1", "3_1", "3_2", "3_4", "3_5", "3_6", "3_7", "3_8", "3_9"]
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
]


def test_reproduce_quick_writes_figures_and_report(cli, tmp_path):
    out = tmp_path / "rep"
    proc = cli("reproduce", "--out", out, "--quick", "--quiet", check=True)
    assert proc.stdout == ""
    report = json.loads((out / "report.json").read_text())
    text = (out / "report.md").read_text()
    assert report["quick"] is True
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
    # the exact least-squares claim holds even at quick sizes
    assert report["claims"][0]["reproduced"] is True


def test_full_sizes_are_the_thesis_sizes():
    full = {e.key: e for e in experiments(Sizes.pick(quick=False))}
    assert full["fig3_1/n=2000"].overrides["robots.count"] == 2000
    assert full["fig3_2/n=1000"].overrides["continuous.t_end"] == 100000.0
    assert full["fig3_6/0.1"].overrides["steps"] == 10000
    assert full["fig3_9/1/eps"].overrides["steps"] == 20000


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
    from assembly_sim.reproduce.experiments import Experiment

    def two(sizes):
        return [Experiment("fig3_5", "robotics_to_illinois", {"steps": 5}),
                Experiment("fig3_6/0.1", "robotics_to_illinois", {"robots.count": 0})]

    monkeypatch.setattr(command, "experiments", two)
    args = argparse.Namespace(out=tmp_path / "r", quick=True, jobs=1, quiet=True)
    assert command.cmd_reproduce(args) == 3
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "1 of 2 runs failed" in err[0] and "robots.count" in err[0]
    report = (tmp_path / "r" / "report.md").read_text()
    assert "**1 of 2 runs failed**" in report.splitlines()[2]
    assert "`fig3_6/0.1`: " in report and "**failed**" in report
