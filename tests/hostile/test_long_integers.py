"""An integer longer than Python's int-parsing limit is bad input, not an internal error.

``tomllib`` parses a decimal integer with ``int()``, which raises a plain ``ValueError``
(not ``TOMLDecodeError``) beyond ``sys.get_int_max_str_digits()`` (4300) digits; that
reached the CLI as exit 70 from a scenario file, ``--set``, ``--grid`` and a sweep file
(found by a CLI fuzz run: ``validate cont.toml --set continuous.atol=999...``).
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from assembly_sim.cli import main
from assembly_sim.config.scenario import loads
from assembly_sim.core.errors import ScenarioError
from assembly_sim.sweep.spec import read_sweep_file

CASES = Path(__file__).resolve().parent / "cases"
DISC = str(CASES / "disc.toml")
LONG = "9" * (sys.get_int_max_str_digits() + 1)


def test_scenario_file_with_a_too_long_integer() -> None:
    text = (CASES / "disc.toml").read_text("utf-8").replace("seed = 0", f"seed = {LONG}")
    with pytest.raises(ScenarioError, match=r"^big\.toml: not valid TOML: .*digits"):
        loads(text, "big.toml")


def test_sweep_file_with_a_too_long_integer(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text(f'scenario = "{DISC}"\nseeds = {LONG}\n', "utf-8")
    with pytest.raises(ScenarioError, match=r"s\.toml: not valid TOML: .*digits"):
        read_sweep_file(path)


@pytest.mark.parametrize("argv", [
    ["validate", DISC, "--set", f"seed={LONG}"],
    ["validate", DISC, "--set", f"name={LONG}"],
    ["sweep", DISC, "--grid", f"steps=1,{LONG}", "--out", "out"],
    ["sweep", DISC, "--grid", f"name={LONG}", "--out", "out"],
    ["sweep", DISC, "--set", f"steps={LONG}", "--out", "out"],
])
def test_cli_one_line_exit_2(argv: list[str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                             capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.chdir(tmp_path)
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2, err[:300]
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("key", ["robots.delta", "noise.alpha1", "start.center"])
def test_integer_beyond_a_float_for_a_float_key(key: str) -> None:
    # 10^400 (within the digit limit) cannot become a float: OverflowError, exit 70
    huge = "1" + "0" * 400
    value = f"[{huge}, 0]" if key == "start.center" else huge
    with pytest.raises(ScenarioError, match=rf"{key}.* is out of range"):
        loads((CASES / "disc.toml").read_text("utf-8"), "disc.toml", [f"{key}={value}"])
