"""Running sweeps: same rows on every executor, rows that reproduce, failures, resume."""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import assembly_sim as a
from assembly_sim.sweep import build_sweep, run_sweep
from assembly_sim.sweep.command import main
from assembly_sim.sweep.execute import DaskExecutor, PoolExecutor
from assembly_sim.sweep.results import TIMING_COLUMNS

ROOT = Path(a.__file__).resolve().parents[1]  # the checkout whose package is imported
# A tiny noisy kinematic task: ~10 ms a run, and every seed gives a different result.
SMALL = ["--set", "robots.count=20", "--set", "steps=50", "--set", "noise.alpha1=0.01"]
GRID = ["--grid", "noise.alpha2=0,0.01", "--grid", "robots.delta=0.3,0.5"]


def _table(out: Path) -> list[dict[str, str]]:
    """results.csv without its timing columns."""
    with open(out / "results.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    return [{k: v for k, v in r.items() if k not in TIMING_COLUMNS} for r in rows]


def _sweep(*extra: str):
    sets = [SMALL[i + 1] for i in range(0, len(SMALL), 2)]
    grid = [GRID[i + 1] for i in range(0, len(GRID), 2)]
    return build_sweep("thesis/obstacles", grid, "3", sets)[0]


def test_one_worker_two_workers_and_a_dask_cluster_give_the_same_rows(tmp_path):
    from dask.distributed import LocalCluster

    sweep = _sweep()
    one = run_sweep(sweep, tmp_path / "one")
    two = run_sweep(sweep, tmp_path / "two", PoolExecutor(2))
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=False, protocol="tcp",
                      host="127.0.0.1", dashboard_address=None) as cluster:
        dask = run_sweep(sweep, tmp_path / "dask", DaskExecutor(cluster.scheduler_address))
    assert one.finished == two.finished == dask.finished == 12 and one.failed == 0
    reference = _table(tmp_path / "one")
    assert len(reference) == 12
    assert len({r["final_error"] for r in reference}) == 12  # seeds and levels all matter
    assert _table(tmp_path / "two") == reference
    assert _table(tmp_path / "dask") == reference
    points = [json.loads((tmp_path / d / "sweep.json").read_text())["points"]
              for d in ("one", "two", "dask")]
    assert points[0] == points[1] == points[2]


def test_a_row_is_reproduced_bit_for_bit_by_assembly_sim_run(tmp_path):
    sweep = _sweep()
    run_sweep(sweep, tmp_path / "s")
    row = _table(tmp_path / "s")[7]
    assert row["row"] == "7" and row["status"] == "ok"
    from assembly_sim.cli import main as cli_main

    args = ["run", "thesis/obstacles", "--seed", row["seed"], *SMALL, "--quiet",
            "--set", f"noise.alpha2={row['noise.alpha2']}",
            "--set", f"robots.delta={row['robots.delta']}", "--out", str(tmp_path / "run")]
    assert cli_main(args) == 0
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert repr(summary["final_error"]) == row["final_error"]
    assert repr(summary["min_obstacle_clearance"]) == row["min_obstacle_clearance"]
    assert sweep.command_for(sweep.rows()[7]).startswith(
        f"assembly-sim run thesis/obstacles --seed {row['seed']} --set robots.count=20")


def test_failed_rows_are_kept_with_a_one_line_reason_and_exit_3(tmp_path, capsys):
    # calibration with an unsaturated translation needs calibration.max_distance: each
    # axis alone is valid, the combination (inf, true) fails when its row is loaded.
    out = tmp_path / "s"
    code = main(["thesis/obstacles", *SMALL, "--grid", "control.saturation=20,inf",
                 "--grid", "calibration.enabled=false,true", "--seeds", "2",
                 "--workers", "2", "--out", str(out), "--quiet"])
    assert code == 3
    rows = _table(out)
    failed = [r for r in rows if r["status"] == "failed"]
    assert [(r["control.saturation"], r["calibration.enabled"]) for r in failed] == [
        ("inf", "true")] * 2
    assert all("calibration.max_distance is needed" in r["reason"] for r in failed)
    assert all("\n" not in r["reason"] and r["final_error"] == "" for r in failed)
    assert all(r["status"] == "ok" and r["reason"] == "" for r in rows if r not in failed)
    data = json.loads((out / "sweep.json").read_text())
    assert data["failed"] == 2 and data["complete"]
    assert data["points"][3]["ok"] == 0 and data["points"][3]["failed"] == 2
    assert "2 runs failed, e.g. row 6: ScenarioError" in capsys.readouterr().err


def test_an_existing_sweep_needs_resume_and_the_same_definition(tmp_path, capsys):
    out = str(tmp_path / "s")
    args = ["thesis/obstacles", *SMALL, "--grid", "noise.alpha2=0,0.01", "--seeds", "2",
            "--workers", "1", "--quiet", "--out", out]
    assert main(args) == 0
    assert main(args) == 2
    assert "already holds a sweep (4 of 4 rows); it is complete" in capsys.readouterr().err
    assert main([*args, "--resume"]) == 0  # nothing left to run
    changed = [*args, "--resume", "--seeds", "3"]
    assert main(changed) == 2
    assert "holds a different sweep" in capsys.readouterr().err


def test_keep_runs_writes_each_runs_folder(tmp_path):
    sweep = _sweep()
    run_sweep(sweep, tmp_path / "s", keep_runs=True)
    runs = sorted(p.name for p in (tmp_path / "s" / "runs").iterdir())
    assert runs == [f"{i:06d}" for i in range(12)]
    summary = json.loads((tmp_path / "s" / "runs" / "000005" / "summary.json").read_text())
    assert repr(summary["final_error"]) == _table(tmp_path / "s")[5]["final_error"]
    assert summary["seed"] == 2


def test_scheduler_without_a_cluster_is_a_one_line_error(tmp_path, capsys):
    code = main(["thesis/obstacles", *SMALL, "--grid", "noise.alpha2=0,0.01",
                 "--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path / "s")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert "--scheduler tcp://127.0.0.1:9: cannot connect" in err


def test_a_missing_dask_is_a_one_line_error(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "dask.distributed", None)  # import fails
    code = main(["thesis/obstacles", *SMALL, "--grid", "noise.alpha2=0,0.01",
                 "--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path / "s")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert "pip install -e '.[dask]'" in err


def test_sigterm_mid_sweep_keeps_finished_rows_and_resume_finishes_it(tmp_path):
    # ~60 ms a run, so the signal lands mid-sweep; two workers, so the pool is stopped too.
    slow = ["--set", "robots.count=20", "--set", "steps=200", "--set", "noise.alpha1=0.01"]
    args = ["thesis/obstacles", *slow, "--grid", "noise.alpha2=0,0.01", "--seeds", "8",
            "--quiet"]
    out = tmp_path / "cut"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT),
                                                        os.environ.get("PYTHONPATH", "")])}
    proc = subprocess.Popen([sys.executable, "-m", "assembly_sim.sweep", *args, "--workers",
                             "2", "--out", str(out)], cwd=ROOT, env=env,
                            stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while len(list((out / "rows").glob("*.json"))) < 3 and proc.poll() is None:
            assert time.monotonic() < deadline, "no rows appeared"
            time.sleep(0.02)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 143, err  # 128 + SIGTERM, as the README contract says
    kept = len(list((out / "rows").glob("*.json")))
    assert 3 <= kept < 16, "the sweep was not cut mid-way"
    assert f"sweep interrupted; {kept} of 16 rows kept" in err
    assert len(_table(out)) == kept  # results.csv holds exactly the finished rows
    assert not json.loads((out / "sweep.json").read_text())["complete"]

    assert main(["--resume", "--out", str(out), "--workers", "1", "--quiet"]) == 0
    assert main([*args, "--workers", "1", "--out", str(tmp_path / "whole")]) == 0
    assert _table(out) == _table(tmp_path / "whole")
    assert json.loads((out / "sweep.json").read_text())["complete"]


def test_a_signal_just_after_a_row_is_written_still_lists_that_row(tmp_path, monkeypatch):
    # SIGINT right after the third row file lands: results.csv must list every row
    # file (a signal between the write and its record once left one out).
    from assembly_sim.sweep import driver

    written = []

    def write_then_signal(out, row):
        real_write_row(out, row)
        written.append(row["index"])
        if len(written) == 3:
            os.kill(os.getpid(), signal.SIGINT)

    real_write_row = driver.write_row
    monkeypatch.setattr(driver, "write_row", write_then_signal)
    out = tmp_path / "s"
    with pytest.raises(KeyboardInterrupt):
        run_sweep(_sweep(), out)
    assert len(written) == 3
    assert len(list((out / "rows").glob("*.json"))) == 3
    assert [r["row"] for r in _table(out)] == ["0", "1", "2"]


def test_a_killed_worker_stops_the_sweep_and_resume_finishes_it(tmp_path):
    from assembly_sim.sweep.execute import SweepAborted
    from assembly_sim.sweep.results import read_rows

    sweep = build_sweep("thesis/obstacles", ["noise.alpha2=0,0.01"], "8",
                        ["robots.count=20", "steps=200", "noise.alpha1=0.01"])[0]
    pool = PoolExecutor(2)
    outcomes = pool.outcomes

    def kill_after_three(tasks):
        for i, outcome in enumerate(outcomes(tasks)):
            if i == 2:  # e.g. the kernel's OOM killer
                os.kill(next(iter(pool._pool._processes)), signal.SIGKILL)
            yield outcome

    pool.outcomes = kill_after_three  # type: ignore[method-assign]
    with pytest.raises(SweepAborted, match="a worker process died"):
        run_sweep(sweep, tmp_path / "cut", pool)
    kept = len(read_rows(tmp_path / "cut"))
    assert 3 <= kept < 16 and len(_table(tmp_path / "cut")) == kept
    run_sweep(sweep, tmp_path / "cut", resume=True)
    run_sweep(sweep, tmp_path / "whole")
    assert _table(tmp_path / "cut") == _table(tmp_path / "whole")


@pytest.mark.parametrize("bad", [["--workers", "0"], ["--seeds", "0"]])
def test_bad_options_exit_2(tmp_path, bad, capsys):
    assert main(["thesis/obstacles", *SMALL, *bad, "--out", str(tmp_path / "s")]) == 2
    assert capsys.readouterr().err.startswith("assembly-sim: error: ")
