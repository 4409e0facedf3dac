"""Small things of the sweep command line: help text, did-you-means, plurals, messages."""

from __future__ import annotations

import pytest

from assembly_sim import ScenarioError
from assembly_sim.cli import main
from assembly_sim.sweep.spec import build_sweep, read_sweep_file


def test_help_names_bundled_sweeps(capsys):
    with pytest.raises(SystemExit):
        main(["sweep", "--help"])
    out = capsys.readouterr().out
    assert "--sweep FILE|NAME" in out and "FILE.toml" not in out


def test_check_help_names_the_bundled_golden_fallback(capsys):
    with pytest.raises(SystemExit):
        main(["check", "--help"])
    assert "bundled" in capsys.readouterr().out


def test_hw_help_has_no_rst_markup(capsys):
    with pytest.raises(SystemExit):
        main(["hw", "--help"])
    assert "``" not in capsys.readouterr().out


def test_an_unknown_option_gets_a_did_you_mean(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["sweep", "thesis/robotics_to_illinois", "--sett", "steps=5", "--out", "x"])
    assert exit_.value.code == 2
    assert "did you mean '--set'?" in capsys.readouterr().err


@pytest.mark.parametrize(("text", "suggestion"), [
    ('scenario = "thesis/robotics_to_illinois"\nseed = 3\n', "did you mean 'seeds'?"),
    ('scenario = "thesis/robotics_to_illinois"\n[grids]\n"noise.alpha1" = [0, 0.1]\n',
     "did you mean 'grid'?"),
])
def test_sweep_file_keys_get_a_did_you_mean(tmp_path, text, suggestion):
    path = tmp_path / "s.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError, match=suggestion):
        read_sweep_file(path)


def test_a_bad_set_value_in_a_sweep_file_names_the_file(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('scenario = "thesis/robotics_to_illinois"\n[set]\nrobots.count = 1.5\n')
    with pytest.raises(ScenarioError) as err:
        build_sweep(sweep_file=path)
    assert str(err.value).startswith(f"{path}: [set]") and "robots.count = 1.5" in str(err.value)


def test_one_run_is_singular_and_a_finished_folder_says_complete(tmp_path, capsys):
    out = tmp_path / "s"
    argv = ["sweep", "thesis/robotics_to_illinois", "--set", "steps=3", "--set",
            "robots.count=4", "--out", str(out), "--workers", "1"]
    assert main(argv) == 0
    assert "1 run in" in capsys.readouterr().out
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "(1 of 1 rows); it is complete" in err and "--resume to run the rest" not in err


def test_an_integer_beyond_a_float_on_a_grid_is_out_of_range():
    huge = "1" + "0" * 400  # float() of it overflows: it must not escape as OverflowError
    with pytest.raises(ScenarioError, match="noise.alpha1.* is out of range"):
        build_sweep("thesis/robotics_to_illinois", [f"noise.alpha1={huge}"], None, [])
