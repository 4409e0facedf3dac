"""Sweep definitions: the command line, sweep files, checks before anything runs."""

from __future__ import annotations

from pathlib import Path

import pytest

from assembly_sim import ScenarioError
from assembly_sim.sweep import Sweep, build_sweep
from assembly_sim.sweep.spec import read_sweep_file

ROOT = Path(__file__).resolve().parents[2]
SWEEPS = ROOT / "scenarios" / "sweeps"


def test_rows_are_points_times_seeds_first_axis_slowest():
    sweep, _ = build_sweep("thesis/obstacles", ["noise.alpha2=0,0.01", "robots.delta=0.2,0.5"],
                           "2-3", ["robots.count=20"])
    rows = sweep.rows()
    assert len(rows) == 8 and [r.index for r in rows] == list(range(8))
    assert [(dict(r.point)["noise.alpha2"], dict(r.point)["robots.delta"], r.seed)
            for r in rows[:3]] == [(0.0, 0.2, 2), (0.0, 0.2, 3), (0.0, 0.5, 2)]
    assert rows[-1].point == (("noise.alpha2", 0.01), ("robots.delta", 0.5))
    assert sweep.overrides(rows[-1])[-1] == ("seed", 3)
    assert sweep.overrides(rows[-1])[0] == ("robots.count", 20)


def test_seeds_default_to_the_scenarios_own_seed():
    sweep, _ = build_sweep("thesis/obstacles", ["noise.alpha2=0,0.01"])
    assert sweep.seeds == (1,)  # obstacles.toml has seed = 1


@pytest.mark.parametrize("grid, sets, problem", [
    (["robots.count=20,1.5"], [],
     r"^--grid robots.count=1.5: robots.count = 1.5 has the wrong type; expected an integer$"),
    (["noise.alpha1=0,-1"], [], r"^--grid noise.alpha1=-1.0: noise.alpha1 = -1.0 is out of range"),
    (["seed=1,2"], [], "the seed is set by --seeds"),
    ([], ["seed=3"], "the seed is set by --seeds"),
    (["steps=10,20"], ["steps=5"], "steps is both fixed"),
    (["noise.alpha1=0,1", "noise.alpha2,noise.alpha1=0,1"], [], "on more than one axis"),
    ([], ["noise.alpha1=x"], r"^--set noise.alpha1=x: 'x' is not a number$"),
    ([], ["nosie.alpha1=1"], "did you mean 'noise.alpha1'"),
])
def test_bad_definitions_fail_before_any_run_with_one_line(grid, sets, problem):
    with pytest.raises(ScenarioError, match=problem) as err:
        build_sweep("thesis/obstacles", grid, None, sets)
    assert "\n" not in str(err.value)


def test_missing_scenario_is_one_line():
    with pytest.raises(ScenarioError, match="^no/such/scenario.*: no such scenario file") as err:
        build_sweep("no/such/scenario", ["steps=1,2"])
    assert "\n" not in str(err.value)
    with pytest.raises(ScenarioError, match="give a SCENARIO"):
        build_sweep(None, ["steps=1,2"])


def test_sweep_file_nested_and_dotted_keys_and_the_command_line_on_top(tmp_path):
    (tmp_path / "mine.toml").write_text((ROOT / "scenarios/thesis/obstacles.toml").read_text())
    f = tmp_path / "study.toml"
    f.write_text('scenario = "mine.toml"\nseeds = "3-4"\nkeep_runs = true\n'
                 'description = "a study"\n'
                 '[set]\nsteps = 50\nrobots.count = 20\n"noise.alpha1" = 0.01\n'
                 '[grid]\n"noise.alpha2" = [0, 0.01]\nrobots.delta = "linspace(0.2, 0.4, 3)"\n')
    sweep, keep = build_sweep(None, ["control.turn=1.5,1.6"], None, ["steps=60"], f)
    assert keep and sweep.description == "a study" and sweep.seeds == (3, 4)
    assert dict(sweep.sets) == {"steps": 60, "robots.count": 20, "noise.alpha1": 0.01}
    assert [a.keys for a in sweep.axes] == [("noise.alpha2",), ("robots.delta",),
                                            ("control.turn",)]
    assert sweep.axes[0].values == (0.0, 0.01)  # integers in a float key's list: floats
    assert sweep.axes[1].values == (0.2, 0.3, 0.4)
    assert len(sweep.rows()) == 2 * 3 * 2 * 2
    assert Path(sweep.source) == tmp_path / "mine.toml"  # relative to the sweep file
    seeds_cli, _ = build_sweep(None, [], "2", [], f)
    assert seeds_cli.seeds == (0, 1)


@pytest.mark.parametrize("text, problem", [
    ("scenario = 'thesis/obstacles'\ngrids = {}\n", "unknown key 'grids'"),
    ("scenario = 'thesis/obstacles'\n[grid]\nsteps = 5\n", "must be a list of values or a spec"),
    ("scenario = 'thesis/obstacles'\n[set]\nnoise.alpah1 = 5\n",
     "unknown key 'noise.alpah1'; did you mean 'noise.alpha1'"),
    ("scenario = 'thesis/obstacles'\nseeds = true\n", "seeds must be"),
    ("scenario = 'thesis/obstacles'\n[grid]\nsteps = []\n", "the list of values is empty"),
    ("scenario = [\n", "not valid TOML"),
])
def test_bad_sweep_files_are_one_line(tmp_path, text, problem):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(ScenarioError, match=problem) as err:
        build_sweep(None, [], None, [], f)
    assert "\n" not in str(err.value)


def test_definition_round_trips_for_resume():
    sweep, _ = build_sweep("thesis/obstacles", ["start.center=[0,40],[10,40]",
                                                 "noise.alpha1=logspace(-3,-1,3)"], "2",
                           ["start.text=ROBOT"])
    back = Sweep.from_definition(sweep.definition())
    assert back == sweep
    assert back.rows() == sweep.rows()


def test_command_for_a_row_is_the_run_command_with_its_values():
    sweep, _ = build_sweep("thesis/obstacles", ["noise.alpha2=0,0.01"], "2", ["steps=50"])
    assert sweep.command_for(sweep.rows()[3]) == (
        "assembly-sim run thesis/obstacles --seed 1 --set steps=50 --set noise.alpha2=0.01 "
        "--out DIR")


def test_bundled_sweep_files_match_the_thesis_studies():
    from assembly_sim.reproduce.experiments import ALPHA1_LEVELS as alpha1
    from assembly_sim.reproduce.experiments import FIG38_OTHER_ALPHAS as others
    from assembly_sim.reproduce.experiments import NOISE_LEVELS as noise

    alphas = ("noise.alpha1", "noise.alpha2", "noise.alpha3", "noise.alpha4")
    for name, scenario in (("fig3_6", "robotics_to_illinois"), ("fig3_7", "identical_robots")):
        f = read_sweep_file(SWEEPS / f"{name}.toml")
        assert f.scenario == f"thesis/{scenario}" and f.keep_runs
        assert [a.keys for a in f.axes] == [alphas]
        assert sorted(f.axes[0].values) == sorted(noise)
        assert 1 in f.seeds  # the seed `reproduce` runs, so its figure is one of the rows
    f = read_sweep_file(SWEEPS / "fig3_8.toml")
    assert [a.keys for a in f.axes] == [("noise.alpha1",)]
    assert sorted(f.axes[0].values) == sorted(alpha1)
    assert {k: v for k, v in f.sets if k != "steps"} == {k: others for k in alphas[1:]}
    hexagon, _ = build_sweep(None, [], None, [], SWEEPS / "hexagon_noise.toml")
    (axis,) = hexagon.axes
    assert axis.keys == ("physics.impulse_noise",)
    assert min(axis.values) == 0.0 and max(axis.values) == 0.3 and len(hexagon.seeds) >= 20


@pytest.mark.parametrize("name", ["fig3_6", "fig3_7", "fig3_8", "hexagon_noise"])
def test_bundled_sweep_files_pass_every_check(name):
    sweep, _ = build_sweep(None, [], None, [], SWEEPS / f"{name}.toml")
    assert len(sweep.rows()) >= 20
