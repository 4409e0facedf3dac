"""Golden final poses: `assembly-sim check`, the comparison rules and the pytest plugin."""

from __future__ import annotations

import json
import math

import pytest

from assembly_sim.config.schema import ScenarioError
from assembly_sim.golden import (
    GoldenRun,
    Tolerance,
    compare,
    format_table,
    read_golden,
    rotational_symmetry,
)

from .conftest import SCENARIOS

pytest_plugins = ["pytester"]

QUICK = ("thesis/robotics_to_illinois", "--steps", "120")


def test_check_passes_fails_with_a_table_then_update_passes(cli, tmp_path):
    golden = tmp_path / "g.json"
    assert cli("check", *QUICK, "--golden", golden, "--update").returncode == 0
    same = cli("check", *QUICK, "--golden", golden)
    assert same.returncode == 0 and "final poses match" in same.stdout

    changed = cli("check", *QUICK, "--golden", golden, "--set", "control.saturation=5")
    assert changed.returncode == 1, changed.stderr
    header = changed.stdout.splitlines()[1].split()
    assert header == ["item", "quantity", "golden", "got", "difference", "tolerance"]
    assert "robot 119  x" in changed.stdout

    tolerances = json.loads(golden.read_text())["tolerance"]
    tolerances["robot_position"] = 0.25
    data = json.loads(golden.read_text())
    data["tolerance"] = tolerances
    golden.write_text(json.dumps(data))
    assert cli("check", *QUICK, "--golden", golden, "--set", "control.saturation=5",
               "--update").returncode == 0
    assert json.loads(golden.read_text())["tolerance"]["robot_position"] == 0.25  # kept
    assert cli("check", *QUICK, "--golden", golden, "--set",
               "control.saturation=5").returncode == 0


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("{not json", "not valid JSON"),
        ('{"format": "other"}', "format: expected"),
        ('{"format": "assembly_sim.golden/1", "scenario": "elsewhere", "runs": []}',
         "is the golden of scenario 'elsewhere'"),
        ('{"format": "assembly_sim.golden/1", "scenario": "robotics_to_illinois", '
         '"runs": [{"seed": 1, "parts": [], "robots": [[0, 0]]}]}', "malformed entry"),
        ('{"format": "assembly_sim.golden/1", "scenario": "robotics_to_illinois", '
         '"runs": [{"seed": 7, "parts": [], "robots": []}]}', "no entry for seed 1"),
        ('{"format": "assembly_sim.golden/1", "scenario": "robotics_to_illinois", '
         '"runs": [{"seed": 1, "parts": [[0, 0, 0]], "robots": []}]}', "golden has 1 parts"),
    ],
    ids=["bad-json", "bad-format", "other-scenario", "bad-pose", "missing-seed", "part-count"],
)
def test_corrupt_or_mismatched_golden_is_exit_2(cli, tmp_path, content, message):
    golden = tmp_path / "g.json"
    golden.write_text(content)
    proc = cli("check", *QUICK, "--golden", golden)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert message in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert golden.read_text() == content


def test_missing_golden_is_exit_2(cli, tmp_path):
    proc = cli("check", *QUICK, "--golden", tmp_path / "none.json")
    assert proc.returncode == 2 and "create it with --update" in proc.stderr


def run_with(parts, robots=(), symmetry=2):
    return GoldenRun(seed=0, set=(), parts=[list(p) for p in parts],
                     robots=[list(r) for r in robots], part_symmetry=symmetry)


def test_angles_wrap_across_pi_and_respect_half_turn_symmetry():
    tol = Tolerance(part_angle_deg=1.0)
    golden = run_with([[0, 0, math.pi - 0.001]])
    assert not any(r.failed for r in compare(golden, run_with([[0, 0, -math.pi + 0.001]]), tol))
    # A diamond turned by a half turn is the same diamond ...
    assert not any(r.failed for r in compare(golden, run_with([[0, 0, -0.001]]), tol))
    # ... but a quarter turn is not, and without symmetry a half turn is not either.
    assert any(r.failed for r in compare(golden, run_with([[0, 0, math.pi / 2]]), tol))
    plain = run_with([[0, 0, math.pi - 0.001]], symmetry=1)
    assert any(r.failed for r in compare(plain, run_with([[0, 0, -0.001]], symmetry=1), tol))


def test_positions_compare_per_coordinate_with_the_stated_tolerance():
    rows = compare(run_with([[1.0, 2.0, 0.0]]), run_with([[1.04, 2.2, 0.0]]),
                   Tolerance(part_position=0.05))
    failed = {(r.item, r.quantity) for r in rows if r.failed}
    assert failed == {("part 0", "y")}
    assert "part 0" in format_table(rows) and "0.2000" in format_table(rows)


def test_symmetry_of_polygons():
    diamond = [[-5, 0], [0, -5 / math.sqrt(3)], [5, 0], [0, 5 / math.sqrt(3)]]
    assert rotational_symmetry(diamond) == 2
    assert rotational_symmetry([[0, 0], [2, 0], [0, 1]]) == 1


def test_read_golden_rejects_negative_tolerance(tmp_path):
    path = tmp_path / "g.json"
    path.write_text('{"format": "assembly_sim.golden/1", "scenario": "s", '
                    '"tolerance": {"part_position": -1}, "runs": []}')
    with pytest.raises(ScenarioError, match=">= 0"):
        read_golden(path)


def test_pytest_plugin_fixture_fails_with_the_table_and_updates(pytester):
    scenario = SCENARIOS / "thesis" / "robotics_to_illinois.toml"
    pytester.makepyfile(f"""
        def test_poses(assert_final_poses):
            assert_final_poses({str(scenario)!r}, "golden.json",
                               overrides=("steps=60",))

        def test_changed(assert_final_poses):
            assert_final_poses({str(scenario)!r}, "golden.json",
                               overrides=("steps=60", "control.saturation=3"))

        def test_final_poses(final_poses):
            poses = final_poses({str(scenario)!r}, overrides=("steps=5",))
            assert len(poses["robots"]) == 120 and poses["parts"] == []
    """)
    pytester.runpytest("-p", "no:cacheprovider", "--update-goldens", "-k", "test_poses") \
        .assert_outcomes(passed=1)
    result = pytester.runpytest("-p", "no:cacheprovider")
    result.assert_outcomes(passed=2, failed=1)
    result.stdout.fnmatch_lines(["*quantities moved beyond tolerance*", "*item*quantity*golden*"])


def test_a_null_tolerance_leaves_the_quantity_unchecked():
    golden = run_with([[0, 0, 0]], robots=[[0, 0, 0]])
    turned = run_with([[0, 0, 0]], robots=[[0, 0, 3.0]])
    rows = compare(golden, turned, Tolerance(robot_angle_deg=None))
    assert not any(r.failed for r in rows)
    assert not any(r.item == "robot 0" and r.quantity == "angle [deg]" for r in rows)
    assert any(r.failed for r in compare(golden, turned, Tolerance(robot_angle_deg=10.0)))


def test_a_golden_knows_the_steps_it_was_recorded_with(cli, tmp_path):
    golden = tmp_path / "g.json"
    assert cli("check", *QUICK, "--golden", golden, "--update").returncode == 0
    assert json.loads(golden.read_text())["runs"][0]["steps"] == 120
    proc = cli("check", "thesis/robotics_to_illinois", "--steps", "100", "--golden", golden)
    assert proc.returncode == 2 and "recorded with steps = 120" in proc.stderr
