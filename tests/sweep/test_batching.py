"""Sweep batching: kinematic rows that differ only in seed or noise share kernel calls, and
every row is what it is alone (issue 10 target 3, issue 12 "Batching")."""

from __future__ import annotations

import csv
from pathlib import Path

from assembly_sim.kinematic.fast import runner
from assembly_sim.sweep import build_sweep, run_sweep
from assembly_sim.sweep.execute import (
    InProcessExecutor,
    PoolExecutor,
    Task,
    batch_tasks,
    run_batch_task,
    run_task,
)
from assembly_sim.sweep.results import TIMING_COLUMNS

SETS = ["robots.count=20", "steps=60", "noise.alpha3=0.001"]


def _table(out: Path) -> list[dict[str, str]]:
    with open(out / "results.csv", newline="") as fh:
        return [{k: v for k, v in r.items() if k not in TIMING_COLUMNS}
                for r in csv.DictReader(fh)]


def _calls(monkeypatch) -> list[int]:
    """Rows per kernel call: a batch's size, or 1 for a run alone."""
    calls: list[int] = []
    batch, one = runner.run_fast_batch, runner.run_fast
    monkeypatch.setattr(runner, "run_fast_batch", lambda ss, **kw: (
        calls.append(len(ss)) if len(ss) > 1 else None) or batch(ss, **kw))
    monkeypatch.setattr(runner, "run_fast", lambda s, **kw: calls.append(1) or one(s, **kw))
    return calls


def test_batched_rows_equal_rows_run_alone(tmp_path, monkeypatch):
    sweep = build_sweep("thesis/robotics_to_illinois",
                        ["noise.alpha1=0,0.001,0.01", "robots.delta=0.3,0.5"], "4", SETS)[0]
    calls = _calls(monkeypatch)
    alone = run_sweep(sweep, tmp_path / "alone", InProcessExecutor(batch=False))
    assert calls == [1] * 24  # every row alone
    calls.clear()
    batched = run_sweep(sweep, tmp_path / "batched", InProcessExecutor())
    assert sorted(calls) == [12, 12]  # one batch per robots.delta: seeds x noise levels
    assert alone.failed == batched.failed == 0 and batched.finished == 24
    reference = _table(tmp_path / "alone")
    assert len({r["final_error"] for r in reference}) == 24  # every row differs
    assert _table(tmp_path / "batched") == reference


def test_pool_workers_run_batches_with_the_same_rows(tmp_path):
    sweep = build_sweep("thesis/robotics_to_illinois", ["noise.alpha1=0,0.01"], "3", SETS)[0]
    run_sweep(sweep, tmp_path / "one", InProcessExecutor(batch=False))
    run_sweep(sweep, tmp_path / "two", PoolExecutor(2))
    assert _table(tmp_path / "two") == _table(tmp_path / "one")


def _tasks(sweep) -> list[Task]:
    return [Task(r.index, sweep.text, sweep.source, sweep.overrides(r)) for r in sweep.rows()]


def test_only_rows_of_a_batchable_scenario_differing_in_seed_or_noise_are_grouped(
        monkeypatch):
    kin = build_sweep("thesis/robotics_to_illinois",
                      ["noise.alpha1=0,0.01", "robots.count=10,20"], "3", ["steps=5"])[0]
    sizes = sorted(len(b) for b in batch_tasks(_tasks(kin)))
    assert sizes == [6, 6]  # per robots.count: 2 noise levels x 3 seeds
    assert sorted(len(b) for b in batch_tasks(_tasks(kin), workers=4)) == [2] * 6
    monkeypatch.setattr("assembly_sim.sweep.execute.MAX_BATCH_ROWS", 4)
    assert sorted(len(b) for b in batch_tasks(_tasks(kin))) == [2, 2, 4, 4]
    obstacles = build_sweep("thesis/obstacles", ["noise.alpha1=0,0.01"], "3",
                            ["steps=5", "robots.count=10"])[0]
    assert [len(b) for b in batch_tasks(_tasks(obstacles))] == [1] * 6  # the plain path


def test_a_failing_row_fails_alone_in_its_batch():
    sweep = build_sweep("thesis/robotics_to_illinois", ["noise.alpha1=0,0.01"], "2", SETS)[0]
    tasks = _tasks(sweep)
    broken = Task(tasks[2].index, tasks[2].text, tasks[2].source,
                  tasks[2].overrides + (("noise.alpha2", -1.0),))
    outcomes = run_batch_task([tasks[0], tasks[1], broken, tasks[3]])
    assert [o.status for o in outcomes] == ["ok", "ok", "failed", "ok"]
    assert "noise.alpha2" in outcomes[2].reason and "\n" not in outcomes[2].reason
    for task, outcome in zip(tasks, outcomes, strict=True):
        if outcome.status == "ok":
            assert outcome.metrics == run_task(task).metrics
