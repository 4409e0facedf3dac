"""``goal.plan = "auto"`` and ``assembly-sim plan``: planned scenarios, written plans."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import assembly_sim as a
from assembly_sim.cli import main
from assembly_sim.config.scenario import loads
from assembly_sim.core.errors import ScenarioError
from assembly_sim.planning import scenario as planned

# One diamond pushed 12 units right and turned a quarter turn by two of four robots: a
# plan of ~2500 control steps, a fraction of a second to run.
ONE = """
name = "one_part"
engine = "physics"
steps = {steps}

[robots]
count = 4
epsilon = [0.8, 0.9, 1.1, 1.2]

[[parts]]
shape = "diamond"
start = [-15.0, 40.0, 0.0]
target = [0.0, 40.0, 1.5707963267948966]

[start]
shape = "points"
points = [[-6.0, 3.0], [-2.0, 3.0], [2.0, 3.0], [6.0, 3.0]]

[goal]
plan = "auto"
"""


def one(steps: int = 6000) -> str:
    return ONE.format(steps=steps)


@pytest.mark.parametrize("mode", ["auto", "closed"])
def test_a_planned_run_is_the_run_of_its_written_plan(tmp_path: Path, mode: str):
    text = one().replace('plan = "auto"', f'plan = "{mode}"')
    auto = a.run(loads(text))
    out = tmp_path / "plan.toml"
    src = tmp_path / "one.toml"
    src.write_text(text)
    assert main(["plan", str(src), "--out", str(out), "--quiet"]) == 0
    written = a.load(out)
    assert written.goal.plan == "none" and written.goal.phases
    again = a.run(written)
    assert auto.summary["parts_final"] == again.summary["parts_final"]
    assert auto.summary["assembly"]["success"]  # the part reaches its target
    row = auto.summary["assembly"]["parts"][0]
    assert row["position_error"] < 0.5 and row["angle_error_deg"] < 3.0
    if mode == "closed":  # the plan as planned: checked, no part strayed, the same run
        report = auto.summary["supervisor"]
        assert report["replans"] == 0 and not report["events"] and len(report["plans"]) == 1
        for key in ("robots_final", "goals_final"):
            assert auto.summary[key] == again.summary[key]


def test_plan_files_are_the_same_bytes(tmp_path: Path):
    src = tmp_path / "one.toml"
    src.write_text(one())
    texts = []
    for name in ("a.toml", "b.toml"):
        planned._CACHE.clear()  # plan again from scratch, not from the cache
        assert main(["plan", str(src), "--out", str(tmp_path / name), "--quiet"]) == 0
        texts.append((tmp_path / name).read_bytes())
    assert texts[0] == texts[1]
    assert b"[[goal.phases]]" in texts[0] and b"# turn part 0 by " in texts[0]


def test_too_few_steps_name_the_steps_needed():
    with pytest.raises(ScenarioError, match=r"steps = 100 is shorter than the plan .* set "
                                            r"steps >= \d+"):
        a.run(loads(one(100)))


@pytest.mark.parametrize(("change", "message"), [
    ('engine = "physics"', None),
    ('engine = "discrete"', 'needs engine = "physics"'),
])
def test_plan_needs_the_physics_engine(change: str, message: str | None):
    text = one().replace('engine = "physics"', change)
    if message is None:
        loads(text)
    else:
        with pytest.raises(ScenarioError, match=message):
            loads(text)


def test_plan_and_phases_exclude_each_other():
    text = one() + '\n[[goal.phases]]\nuntil = 10\nsegments = [{hold = true}, {hold = true}, ' \
        '{hold = true}, {hold = true}]\n'
    with pytest.raises(ScenarioError, match="remove goal.phases"):
        loads(text)


def test_a_plan_needs_targets(capsys):
    text = one().replace('target = [0.0, 40.0, 1.5707963267948966]\n', '')
    with pytest.raises(ScenarioError, match="needs targets"):
        a.run(loads(text))


def test_plan_command_errors_are_one_line(tmp_path: Path, capsys):
    assert main(["plan", "thesis/point_to_point", "--out", str(tmp_path / "p.toml")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "only the physics engine" in err[0]
    assert not (tmp_path / "p.toml").exists()


def test_groups_are_parts_whose_targets_touch():
    from assembly_sim.planning.shapes import PartShape

    square = PartShape(np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]))
    targets = [np.array([0.0, 0.0, 0.0]), np.array([2.0, 0.0, 0.0]), None,
               np.array([9.0, 0.0, 0.0]), np.array([4.2, 0.0, 0.0])]
    assert planned.groups_of([square] * 5, targets) == [0, 0, 1, 2, 0]
