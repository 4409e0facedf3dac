"""The closed-loop plan's checkpoint tolerances (``supervisor.turned_tol``,
``turned_angle_tol_deg``, ``part_tol``, ``part_angle_tol_deg``): bounds, defaults, and
refused without ``goal.plan = "closed"``."""

from __future__ import annotations

import pytest

from assembly_sim import ScenarioError, load
from assembly_sim.cli import main

KEYS = ("turned_tol", "turned_angle_tol_deg", "part_tol", "part_angle_tol_deg")
CLOSED = ["goal.plan=closed"]


def test_the_defaults_are_the_planners_own():
    # so a scenario that does not set them plans and re-plans exactly as before
    from assembly_sim.planning.planner import Settings
    from assembly_sim.planning.scenario import planner_settings

    assert planner_settings(load("planned/square", CLOSED)) == Settings()


def test_the_keys_reach_the_planners_settings():
    from assembly_sim.planning.scenario import planner_settings

    s = load("planned/square", CLOSED + [f"supervisor.{k}={v}"
                                         for k, v in zip(KEYS, (0.5, 3, 4, 20), strict=True)])
    settings = planner_settings(s)
    assert (settings.stray_tol, settings.stray_deg, settings.staged_tol,
            settings.staged_deg) == (0.5, 3.0, 4.0, 20.0)


@pytest.mark.parametrize("key", KEYS)
@pytest.mark.parametrize("value", ["0", "-1", "inf", "nan"])
def test_a_tolerance_must_be_positive_and_finite(key, value):
    with pytest.raises(ScenarioError, match=f"supervisor.{key} = "):
        load("planned/square", CLOSED + [f"supervisor.{key}={value}"])


@pytest.mark.parametrize("key", ["turned_angle_tol_deg", "part_angle_tol_deg"])
def test_an_angle_tolerance_is_at_most_180_degrees(key):
    assert getattr(load("planned/square", CLOSED + [f"supervisor.{key}=180"]).supervisor,
                   key) == 180.0
    with pytest.raises(ScenarioError, match=r"<= 180"):
        load("planned/square", CLOSED + [f"supervisor.{key}=181"])


@pytest.mark.parametrize("key", KEYS)
@pytest.mark.parametrize("scenario, sets, words", [
    ("planned/square", [], "no goal phase runs closed loop"),  # plan = "auto"
    # anchored goal segments run closed loop, but have no plan checkpoints
    ("assembly_hexagon_planned", [],
     'goal.plan = "none" has no plan checkpoints; use goal.plan = "closed"'),
])
def test_the_keys_count_only_with_a_closed_loop_plan(key, scenario, sets, words):
    with pytest.raises(ScenarioError) as err:
        load(scenario, sets + [f"supervisor.{key}=3"])
    message = str(err.value)
    assert "\n" not in message and f"supervisor.{key} = 3.0 has no effect" in message
    assert words in message


def test_a_tolerance_without_the_closed_loop_exits_2(tmp_path, capsys):
    code = main(["run", "planned/square", "--set", "supervisor.turned_tol=0.5",
                 "--out", str(tmp_path / "out")])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "supervisor.turned_tol" in err[0]
    assert not (tmp_path / "out").exists()
