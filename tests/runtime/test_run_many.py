"""run_many: runs a fast path can batch share kernel calls, each identical to its run alone."""

from __future__ import annotations

import numpy as np
import pytest

import assembly_sim as a
from assembly_sim import RunError
from assembly_sim.kinematic.fast import runner
from assembly_sim.runtime import loop
from assembly_sim.runtime.loop import run_many

BASE = {"steps": 40, "robots.count": 30, "record.poses_every": 10}


def _same(got: a.Result, want: a.Result) -> None:
    assert set(got.history) == set(want.history)
    for key, value in want.history.items():
        assert np.array_equal(got.history[key], value), key
    drop = {"wall_seconds"}
    assert {k: v for k, v in got.summary.items() if k not in drop} == \
        {k: v for k, v in want.summary.items() if k not in drop}


def test_batched_rows_are_their_runs_alone(monkeypatch):
    noisy = {f"noise.alpha{i}": 10.0 ** -i for i in range(1, 5)}
    scenarios = [a.load("thesis/robotics_to_illinois", {**BASE, **extra}, ) for extra in (
        {"seed": 3}, {**noisy, "seed": 3}, {**noisy, "seed": 4}, {"robots.count": 20},
        {**noisy, "calibration.enabled": True, "steps": 10},  # plain path, alone
        {"seed": 5, "start.headings": "random", "noise.alpha2": 0.01},
    )]
    batches = []
    real = runner.run_fast_batch
    monkeypatch.setattr(runner, "run_fast_batch",
                        lambda ss, **kw: batches.append(len(ss)) or real(ss, **kw))
    results = run_many(scenarios, threads=1)
    assert batches == [4, 1]  # rows 0, 1, 2, 5 share one call; row 3 (other n) is alone
    for s, got in zip(scenarios, results, strict=True):
        _same(got, a.run(s))
    assert results[1].summary["robots_final"] != results[2].summary["robots_final"]


def test_batches_are_cut_by_size(monkeypatch):
    monkeypatch.setattr(loop, "MAX_BATCH_ROBOTS", 60)  # two rows of 30 robots per call
    batches = []
    real = runner.run_fast_batch
    monkeypatch.setattr(runner, "run_fast_batch",
                        lambda ss, **kw: batches.append(len(ss)) or real(ss, **kw))
    scenarios = [a.load("thesis/robotics_to_illinois", {**BASE, "seed": s, "noise.alpha1":
                                                         1e-3}) for s in range(5)]
    results = run_many(scenarios)
    assert batches == [2, 2, 1]
    for s, got in zip(scenarios, results, strict=True):
        _same(got, a.run(s))


def test_failures_stay_with_their_row(monkeypatch):
    good = a.load("thesis/robotics_to_illinois", {**BASE, "seed": 1})
    bad = good.with_changes(seed=2)
    real = loop.check_fast_trace

    def check(trace):
        if trace is traces[1]:
            raise RunError("step 3: robot 0 pose is not finite; the run diverged")
        real(trace)

    traces = []
    real_batch = runner.run_fast_batch
    monkeypatch.setattr(runner, "run_fast_batch",
                        lambda ss, **kw: traces.extend(real_batch(ss, **kw)) or traces)
    monkeypatch.setattr(loop, "check_fast_trace", check)
    first, second = run_many([good, bad], return_exceptions=True)
    assert isinstance(second, RunError) and "diverged" in str(second)
    _same(first, a.run(good))
    traces.clear()
    with pytest.raises(RunError):
        run_many([good, bad])
