"""A sweep's size is bounded before anything is allocated (found by a CLI fuzz run).

``--seeds 100000000`` planned 10^8 rows in memory (7 GB after a minute, no row run);
``--seeds 999999999999`` was exit 3 "out of memory"; ``linspace(0, 1, 10**12)`` built
its list value by value. Each is bad input: one line naming the option, exit 2, at once,
and nothing written. The same bound holds for a ``sweep.json`` read by ``--resume``.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from assembly_sim.cli import main
from assembly_sim.config.limits import MAX_SWEEP_RUNS
from assembly_sim.core.errors import ScenarioError
from assembly_sim.sweep.grid import parse_axis, parse_seeds
from assembly_sim.sweep.spec import Sweep, build_sweep

DISC = str(Path(__file__).resolve().parent / "cases" / "disc.toml")
HUGE = 10**12


@pytest.mark.parametrize("text", [str(HUGE), f"0-{HUGE}", str(MAX_SWEEP_RUNS + 1)])
def test_too_many_seeds_is_one_line_error(text: str) -> None:
    with pytest.raises(ScenarioError, match=r"--seeds .*limit"):
        parse_seeds(text)


@pytest.mark.parametrize("text", ["9" * 4400, f"0-{'9' * 4400}", f"{2**63}-{2**63 + 1}"])
def test_seed_beyond_the_largest_is_one_line_error(text: str) -> None:
    # 4400 digits: int() raised ValueError (exit 70), found by test_cli_fuzz
    with pytest.raises(ScenarioError, match="larger than"):
        parse_seeds(text)


def test_seeds_at_the_limit_are_fine() -> None:
    assert len(parse_seeds(f"5-{4 + 1000}")) == 1000


@pytest.mark.parametrize("spec", [
    f"noise.alpha1=linspace(0, 1, {HUGE})",
    f"noise.alpha1=logspace(-3, 0, {HUGE})",
    f"steps=range(1, {HUGE}, 1)",
    "noise.alpha1=range(0, 1, 1e-13)",
    f"steps=range(0, {'9' * 4400}, 1)",  # the count's own message raised ValueError
])
def test_range_with_too_many_values_is_refused_before_it_is_built(spec: str) -> None:
    began = time.perf_counter()
    with pytest.raises(ScenarioError, match="limit"):
        parse_axis(spec)
    assert time.perf_counter() - began < 1.0


def test_grid_times_seeds_beyond_the_limit() -> None:
    # 1001 x 1001 points x 2 seeds: each axis and the seeds are fine alone
    grid = ["noise.alpha1=linspace(0, 1, 1001)", "robots.delta=linspace(0.1, 1, 1001)"]
    began = time.perf_counter()
    with pytest.raises(ScenarioError, match="2004002 runs.*limit"):
        build_sweep(DISC, grid, "2")
    assert time.perf_counter() - began < 2.0  # refused before each value is validated


def test_resumed_definition_beyond_the_limit() -> None:
    axis = {"keys": ["noise.alpha1"], "values": [i / 1000 for i in range(1000)],
            "spec": None, "log": False}
    definition = {"scenario": "disc", "source": DISC, "scenario_text": "", "set": {},
                  "grid": [axis, dict(axis, keys=["robots.delta"])], "seeds": list(range(2))}
    with pytest.raises(ScenarioError, match="sweep.json: .*limit"):
        Sweep.from_definition(definition)


def test_cli_refuses_before_writing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    code = main(["sweep", DISC, "--seeds", str(HUGE), "--out", str(out), "--quiet",
                 "--workers", "1"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and "--seeds" in err
    assert not out.exists()
