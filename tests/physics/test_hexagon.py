"""The bundled assembly scenario end to end: hexagon, determinism, headless imports."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from assembly_sim import load, run

ROOT = Path(__file__).resolve().parents[2]
SCENARIO = ROOT / "scenarios" / "assembly_hexagon.toml"

#: runs the CLI in-process and fails if matplotlib got imported on the way
HEADLESS = """
import sys
from assembly_sim.cli import main
code = main(sys.argv[1:])
assert code == 0, code
bad = [m for m in ("matplotlib", "pyplot") if m in sys.modules]
assert not bad, f"headless physics run imported {bad}"
"""


def run_cli(out: Path, *extra: str) -> subprocess.Popen:
    args = [sys.executable, "-c", HEADLESS, "run", str(SCENARIO), "--out", str(out), *extra]
    return subprocess.Popen(
        args, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )


def finish(proc: subprocess.Popen, out: Path) -> dict:
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    return json.loads((out / "summary.json").read_text())


@pytest.fixture(scope="module")
def bundled(tmp_path_factory) -> dict:
    """summary.json of the bundled scenario, run headless in a subprocess."""
    out = tmp_path_factory.mktemp("hexagon")
    return finish(run_cli(out, "--quiet"), out)


def test_bundled_scenario_assembles_the_hexagon(bundled: dict) -> None:
    assembly = bundled["assembly"]
    assert assembly["success"] is True
    assert assembly["corner_spread"] <= 0.3
    assert assembly["orientation_error_deg"] <= 3.0
    parts = np.array(bundled["parts_final"])
    assert parts.shape == (3, 3)
    # the hexagon closes right of the box centre, where phase 4 steers the robots
    assert -5.0 < assembly["meeting_point"][0] < 10.0
    assert 45.0 < assembly["meeting_point"][1] < 55.0
    assert bundled["engine"] == "physics"
    assert bundled["world"]["box"] == [-40.0, 0.0, 40.0, 80.0]
    assert bundled["physics_steps"] > 0


def test_same_seed_is_bit_identical_in_two_processes(tmp_path: Path) -> None:
    extra = ("--quiet", "--steps", "500", "--set", "physics.impulse_noise=0.05", "--seed", "7")
    outs = [tmp_path / "a", tmp_path / "b"]
    procs = [run_cli(out, *extra) for out in outs]  # both at once
    first, second = (finish(p, o) for p, o in zip(procs, outs, strict=True))
    assert first["parts_final"] == second["parts_final"]  # exact float equality
    assert first["robots_final"] == second["robots_final"]
    start = [[-30.0, 35.0 + 15.0 * i, -math.pi / 2] for i in range(3)]
    assert first["parts_final"] != start  # the robots did push something


def test_python_api_matches_a_short_cli_run(tmp_path: Path) -> None:
    """``assembly_sim.run`` and ``assembly-sim run`` are the same run, bit for bit."""
    out = tmp_path / "c"
    summary = finish(run_cli(out, "--quiet", "--steps", "300"), out)
    assert run(load(SCENARIO, ("steps=300",))).summary["parts_final"] == summary["parts_final"]


@pytest.mark.slow
def test_twenty_noisy_seeds_all_succeed() -> None:
    """impulse_noise = 0.05 (5 % relative impulse error per robot and command): 20 of 20
    (issue 10's fidelity rule; corner spreads up to 0.11 of the 0.3 tolerance at the demo's 8
    solver iterations, 0.07 at 10)."""
    spreads = []
    for seed in range(20):
        noisy = load(SCENARIO, (f"seed={seed}", "physics.impulse_noise=0.05"))
        assembly = run(noisy).summary["assembly"]
        spreads.append(assembly["corner_spread"] if assembly["success"] else math.inf)
    assert max(spreads) <= 0.3, spreads


def test_history_records_parts_and_the_goal_phase_for_rendering() -> None:
    history = run(load(SCENARIO, ("steps=200", "record.poses_every=50"))).history
    assert history["pose_step"].tolist() == [0, 50, 100, 150, 200]
    # goal step = 2 x control step; phase 1 ends at goal step 300
    assert history["phase"].tolist() == [1, 1, 1, 2, 2]
    assert history["parts"].shape == (5, 3, 3)


def test_the_stock_policy_shortcut_is_bit_for_bit_the_general_loop() -> None:
    """The run loop sends the stock EnsemblePolicy's turn and translation without asking
    act() for them; with a step observer (which forces the general loop) or a subclass
    the whole history and summary are the same bits."""
    from dataclasses import replace

    from assembly_sim.control.ensemble import EnsemblePolicy
    from assembly_sim.runtime.loop import Run, build

    class Asked(EnsemblePolicy):
        """The same policy, asked through act() by the general loop."""

    def runs(name: str, overrides: tuple[str, ...]) -> list[dict[str, np.ndarray]]:
        scenario = load(name, overrides)
        out = []
        for how in ("shortcut", "observer", "subclass"):
            setup = build(scenario, np.random.default_rng(scenario.seed))
            if how == "observer":
                setup = replace(setup, observers=(lambda command, before, after: None,))
            elif how == "subclass":
                stock = setup.policy
                assert type(stock) is EnsemblePolicy
                setup = replace(setup, policy=Asked(stock.belief, turn=stock.turn,
                                                    saturation=stock.saturation,
                                                    inverse_epsilon=stock.inverse_epsilon))
            loop = Run(scenario, setup=setup)
            loop.run_to_end()
            history = dict(loop.history())
            history["parts_final"] = np.asarray(loop.trace().report.get("parts_final", []))
            out.append(history)
        return out

    cases = ((SCENARIO, ("steps=400", "physics.impulse_noise=0.05", "seed=3")),
             ("thesis/robotics_to_illinois",
              ("kinematic.path=plain", "steps=300", "noise.alpha1=0.001")))
    for name, overrides in cases:
        shortcut, *general = runs(name, overrides)
        for other in general:
            assert shortcut.keys() == other.keys()
            for key, value in shortcut.items():
                assert np.asarray(value).tobytes() == np.asarray(other[key]).tobytes(), key
