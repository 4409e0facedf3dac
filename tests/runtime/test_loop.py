"""Runs through the public API and the CLI: convergence, determinism, outputs."""

from __future__ import annotations

import json
import subprocess
import sys

import assembly_sim
from assembly_sim import load, run

from ..conftest import ROOT, SCENARIOS

THESIS = SCENARIOS / "thesis"


def test_robotics_to_illinois_converges_without_noise():
    s = run(load(THESIS / "robotics_to_illinois.toml")).summary
    msd = s["error"]["mean_squared_distance"]
    assert s["steps"] <= 10000 and s["robots"] == 120
    assert msd[-1] < 1e-4 * msd[0]
    assert s["error"]["step"][0] == 0 and s["error"]["step"][-1] == s["steps"]


def test_identical_robots_without_noise_get_stuck():
    s = run(load(THESIS / "identical_robots.toml")).summary
    msd = s["error"]["mean_squared_distance"]
    assert min(msd) > 0.5 * msd[0]


def test_lyapunov_value_never_increases_without_noise_and_saturation():
    scenario = load(THESIS / "robotics_to_illinois.toml",
                    ("steps=300", "control.saturation=inf", "control.inverse_epsilon=false",
                     "record.error_samples=301"))
    v = run(scenario).summary["error"]["lyapunov"]
    assert all(b <= a * (1 + 1e-12) for a, b in zip(v, v[1:], strict=False))


def test_cli_run_writes_the_summary_contract(cli, tmp_path):
    proc = cli("run", THESIS / "robotics_to_illinois.toml", "--steps", "50", "--seed", "3",
               "--set", "noise.alpha1=0.01", "--out", tmp_path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == ""
    s = json.loads((tmp_path / "summary.json").read_text())
    for key in ("scenario", "engine", "seed", "robots", "steps", "initial_error", "final_error",
                "error", "robots_final", "goals_final", "parts_final", "wall_seconds", "version"):
        assert key in s, key
    assert (s["seed"], s["steps"], s["robots"], s["parts_final"]) == (3, 50, 120, [])
    assert len(s["robots_final"]) == 120 and len(s["robots_final"][0]) == 3
    assert set(s["error"]) >= {"step", "mean_distance", "mean_squared_distance", "lyapunov"}
    assert (tmp_path / "history.npz").exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


def test_same_seed_bit_identical_summary_in_two_processes(cli, tmp_path):
    args = ("--steps", "200", "--set", "noise.alpha1=0.01", "--set", "noise.alpha3=0.01")
    summaries = []
    for name in ("a", "b"):
        proc = cli("run", "thesis/robotics_to_illinois", *args, "--out", tmp_path / name,
                   "--quiet")
        assert proc.returncode == 0, proc.stderr
        s = json.loads((tmp_path / name / "summary.json").read_text())
        s.pop("wall_seconds")
        summaries.append(s)
    assert summaries[0] == summaries[1]
    other = json.loads((tmp_path / "a" / "summary.json").read_text())
    cli("run", "thesis/robotics_to_illinois", *args, "--seed", "9", "--out", tmp_path / "c",
        "--quiet")
    third = json.loads((tmp_path / "c" / "summary.json").read_text())
    assert third["robots_final"] != other["robots_final"]


def test_bad_input_is_one_line_exit_2_and_writes_nothing(cli, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "x"\n[robots]\ncount = -1\n')
    for args in (
        (bad,),
        ("thesis/robotics_to_illinois", "--set", "robots.cuont=3"),
        (tmp_path / "missing.toml",),
    ):
        out = tmp_path / "out"
        proc = cli("run", *args, "--out", out)
        assert proc.returncode == 2
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
        assert not out.exists()
    assert "robots.count = -1" in cli("run", bad, "--out", tmp_path / "o").stderr
    (tmp_path / "file").write_text("keep")
    proc = cli("run", "thesis/robotics_to_illinois", "--steps", "2", "--out",
               tmp_path / "file" / "sub")
    assert proc.returncode == 2 and "is a file, not a directory" in proc.stderr
    assert (tmp_path / "file").read_text() == "keep"


def test_list_shows_bundled_scenarios(cli):
    proc = cli("list", check=True)
    assert "thesis/robotics_to_illinois" in proc.stdout
    assert "thesis/identical_robots" in proc.stdout


def test_import_does_not_load_heavy_modules():
    code = ("import sys, assembly_sim; bad = [m for m in ('matplotlib', 'serial', 'dask', "
            "'pymunk', 'scipy', 'tqdm') if m in sys.modules]; print(bad)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, check=True).stdout.strip()
    assert out == "[]"
    assert assembly_sim.__version__
