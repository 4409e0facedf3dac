"""``goal.plan = "closed"``: the plan run as planned, checked at checkpoints, re-planned
through the planner when a part strays (``planning.closed``, ``assembly.checks``)."""

from __future__ import annotations

import math
import re

import pytest

import assembly_sim as a
from assembly_sim.assembly.checks import CheckedPhase
from assembly_sim.config.scenario import loads
from assembly_sim.runtime.loop import Run

from .test_scenario import one


def closed(steps: int = 4400) -> str:
    return one(steps).replace('plan = "auto"', 'plan = "closed"')


def checkpoints(run: Run) -> list[tuple[int, str]]:
    """(control step at its end, label) of the first plan's checkpoints."""
    phases = run.setup.goals.phases
    per = run.scenario.physics.goal_steps_per_control_step
    return [(math.ceil(p.until / per), p.label) for p in phases
            if isinstance(p, CheckedPhase) and p.expect]


def displaced_run(label: str, dx: float, dy: float, turn_deg: float,
                  supervisor: str = "") -> Run:
    """A closed-loop run of the one-diamond plan (2423 control steps; a re-plan from its
    last checkpoint takes about 2100) in which the part is shoved (``dx``,
    ``dy``, turned by ``turn_deg``) 20 steps before the checkpoint ``label`` ends;
    ``supervisor``: lines of its ``[supervisor]`` table."""
    run = Run(loads(closed() + (f"\n[supervisor]\n{supervisor}\n" if supervisor else "")))
    run.reset()
    end = next(step for step, lab in checkpoints(run) if lab.startswith(label))
    while run.k < end - 20:
        run.step()
    body = run.setup.plant.world.parts[0]
    body.position = (body.position.x + dx, body.position.y + dy)
    body.angle += math.radians(turn_deg)
    body.activate()
    run.run_to_end()
    return run


def test_a_part_shoved_off_its_staging_place_is_re_planned_and_assembled():
    summary = displaced_run("wait behind part 0", 0.0, 3.0, 0.0).result().summary
    # re-plans are functions of the observed poses: the same run re-plans alike
    again = displaced_run("wait behind part 0", 0.0, 3.0, 0.0).result().summary
    assert summary["supervisor"] == again["supervisor"]
    assert summary["parts_final"] == again["parts_final"]
    events = summary["supervisor"]["events"]
    assert [e["kind"] for e in events] == ["re-plan"]
    assert "wait behind part 0" in events[0]["reason"]
    assert "part 0 is 3." in events[0]["reason"]
    assert len(summary["supervisor"]["plans"]) == 2
    assert summary["assembly"]["success"]


def test_a_part_turned_after_its_turn_is_turned_again():
    run = displaced_run("turn part 0", 0.0, 0.0, 25.0)
    summary = run.result().summary
    events = summary["supervisor"]["events"]
    assert [e["kind"] for e in events] == ["re-plan"]
    askew = float(re.search(r"([0-9.]+) deg askew", events[0]["reason"]).group(1))
    assert "turn part 0 (hold): part 0" in events[0]["reason"] and 20.0 < askew < 35.0
    assert summary["assembly"]["success"]
    # the open loop, shoved alike, does not recover
    shoved = Run(loads(one(2600)))
    shoved.reset()
    end = next(step for step, lab in checkpoints(run) if lab.startswith("turn part 0"))
    while shoved.k < end - 20:
        shoved.step()
    shoved.setup.plant.world.parts[0].angle += math.radians(25.0)
    shoved.run_to_end()
    assert not shoved.result().summary["assembly"]["success"]


def with_tolerances(lines: str) -> str:
    """The closed-loop one-diamond scenario with ``[supervisor]`` lines."""
    return closed() + f"\n[supervisor]\n{lines}\n"


@pytest.mark.parametrize("lines, reason", [
    ("turned_tol = 0.001", "turn part 0 (hold): part 0 is 0.1"),
    ("turned_angle_tol_deg = 0.01", "turn part 0 (hold): part 0 is 0.1"),
    ("part_tol = 0.001", "wait behind part 0 (hold): part 0 is 0.3"),
])
def test_a_tight_checkpoint_tolerance_re_plans_where_the_default_does_not(lines, reason):
    # unshoved, the part ends its turn 0.16 off and 0.4 degrees askew, and is staged 0.35
    # off and 2.2 degrees askew: within the defaults (1.0, 6; 2.0, 10)
    assert a.run(loads(closed())).summary["supervisor"]["replans"] == 0
    report = a.run(loads(with_tolerances(lines))).summary["supervisor"]
    assert report["replans"] >= 1
    assert report["events"][0]["reason"].startswith(reason)
    tol = lines.split(" = ")[1]
    assert f"(tolerance {tol}," in report["events"][0]["reason"] or \
        f", {tol} deg)" in report["events"][0]["reason"]


@pytest.mark.parametrize("shove, lines", [
    (("turn part 0", 0.0, 0.0, 25.0), "turned_angle_tol_deg = 40.0"),
    (("wait behind part 0", 0.0, 3.0, 0.0), "part_tol = 4.0"),
])
def test_a_loose_checkpoint_tolerance_lets_a_shoved_part_go_on(shove, lines):
    # the defaults re-plan these shoves (the two tests above)
    assert displaced_run(*shove).result().summary["supervisor"]["replans"] == 1
    assert displaced_run(*shove, supervisor=lines).result().summary["supervisor"][
        "replans"] == 0


def test_the_default_tolerances_given_as_keys_change_nothing():
    lines = ("turned_tol = 1.0\nturned_angle_tol_deg = 6.0\npart_tol = 2.0\n"
             "part_angle_tol_deg = 10.0")
    shoved = displaced_run("wait behind part 0", 0.0, 3.0, 0.0).result().summary
    given = displaced_run("wait behind part 0", 0.0, 3.0, 0.0, lines).result().summary
    for key in ("supervisor", "parts_final", "robots_final", "goals_final", "assembly"):
        assert shoved[key] == given[key]


def test_a_written_plan_of_a_closed_loop_scenario_with_tolerances_loads(tmp_path):
    from assembly_sim.cli import main

    src = tmp_path / "one.toml"
    src.write_text(with_tolerances("turned_tol = 0.5\nlead = 2.0"))
    out = tmp_path / "plan.toml"
    assert main(["plan", str(src), "--out", str(out), "--quiet"]) == 0
    written = a.load(out)  # open-loop phases: the [supervisor] keys would have no effect
    assert written.goal.phases and written.supervisor == type(written.supervisor)()


@pytest.mark.slow
def test_the_hexagon_re_plans_more_with_a_tight_turn_tolerance():
    """planned/hexagon closed loop, impulse noise 0.2, seed 2: no re-plan with the
    defaults; with ``turned_tol = 0.05`` every turn that ends farther off re-plans (7)."""
    changes = {"seed": 2, "physics.impulse_noise": 0.2, "goal.plan": "closed"}
    default = a.run(a.load("planned/hexagon", changes)).summary["supervisor"]["replans"]
    tight = a.run(a.load("planned/hexagon", changes | {"supervisor.turned_tol": 0.05}))
    assert tight.summary["supervisor"]["replans"] > default


@pytest.mark.parametrize("value, words", [("open", "goal.plan"), ("yes", "goal.plan")])
def test_a_bad_plan_mode_is_a_one_line_error(tmp_path, capsys, value, words):
    from assembly_sim.cli import main

    src = tmp_path / "s.toml"
    src.write_text(one().replace('plan = "auto"', f'plan = "{value}"'))
    assert main(["run", str(src), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0] and "closed" in err[0]


def test_the_planner_leaves_a_staged_part_and_keeps_given_teams():
    import dataclasses

    from assembly_sim.plan_command import plan_inputs
    from assembly_sim.planning import scenario as planned
    from assembly_sim.planning.planner import plan_assembly

    scenario = loads(one())
    problem = planned.plan_problem(scenario, *plan_inputs(scenario))
    plan = plan_assembly(problem)
    assert plan.staged == ()
    staged = dataclasses.replace(problem.parts[0], start=tuple(plan.staging[0].tolist()))
    swapped = tuple(reversed(plan.teams[0]))
    again = plan_assembly(dataclasses.replace(problem, parts=(staged,), teams=(swapped,)))
    assert again.staged == (0,) and again.teams == (swapped,)
    labels = [p.label for p in again.phases]
    assert not any(label.startswith(("push part 0", "turn part 0")) for label in labels)
    assert any(label.startswith("wait behind part 0") for label in labels)
    assert again.steps < plan.steps / 2


@pytest.mark.slow
def test_the_square_that_jams_open_loop_is_re_planned_and_assembles():
    """Seed 26 at impulse noise 0.2: open loop a triangle is turned about 15 degrees short
    and jams the settling push; closed loop turns it again at its checkpoint."""
    changes = {"seed": 26, "physics.impulse_noise": 0.2}
    open_loop = a.run(a.load("planned/square", changes))
    assert not open_loop.summary["assembly"]["success"]
    result = a.run(a.load("planned/square", changes | {"goal.plan": "closed"}))
    report = result.summary["supervisor"]
    assert report["replans"] >= 1
    assert "turn part 1" in report["events"][0]["reason"]
    assert result.summary["assembly"]["success"]


def test_re_plans_are_the_same_whatever_the_push_searches_hold():
    """The re-planner reuses the first plan's push searches (``PartShape`` caches): a
    re-plan is the same bit for bit on cold caches, on the first plan's, and on caches
    filled by other re-plans in any order (a sweep worker runs many seeds on one cached
    plan); the first problem's caches stay as the plan left them."""
    import numpy as np

    from assembly_sim.plan_command import plan_inputs
    from assembly_sim.planning import scenario as planned
    from assembly_sim.planning.closed import PlanReplanner
    from assembly_sim.planning.planner import plan_assembly

    scenario = loads(closed())
    inputs = plan_inputs(scenario)
    first = planned.plan_problem(scenario, *inputs)
    plan = plan_assembly(first)
    searched = dict(first.parts[0].shape._pushes)
    assert searched  # the plan searched pushes: there is something to reuse
    per = scenario.physics.goal_steps_per_control_step
    start = np.array(first.parts[0].start)
    # observed poses a re-plan starts from: the part shoved, turned; the robots where
    # the plan started them
    shoved = [start[None] + [[3.0, 4.0, 0.0]], start[None] + [[-2.0, 1.5, 0.6]],
              start[None] + [[0.5, -3.0, -1.1]]]
    robots = np.asarray(first.robots, float)

    def replan(replanner: PlanReplanner, k: int) -> bytes:
        begin, phases = replanner.replan(shoved[k], robots)
        return begin.tobytes() + repr(phases).encode()

    def cold() -> PlanReplanner:  # a new problem of the same inputs: no searches cached
        return PlanReplanner(planned.plan_problem(scenario, *inputs), plan, per)

    alone = [replan(cold(), k) for k in range(len(shoved))]
    assert len(set(alone)) == len(shoved)  # three different re-plans
    warm = PlanReplanner(first, plan, per)
    assert warm.problem.parts[0].shape is not first.parts[0].shape
    assert [replan(warm, k) for k in (2, 0, 1, 0, 2)] == [alone[k] for k in (2, 0, 1, 0, 2)]
    again = PlanReplanner(first, plan, per)
    assert [replan(again, k) for k in (1, 2, 0)] == [alone[k] for k in (1, 2, 0)]
    # the re-plans added to their own copies, not to the first problem's searches
    assert first.parts[0].shape._pushes.keys() == searched.keys()
    assert len(warm.problem.parts[0].shape._pushes) > len(searched)
    # planned_scenario hands the re-planner the cached plan's own problem (no second one)
    planned._CACHE.clear()
    checked = planned.planned_scenario(scenario, *inputs).goal.phases
    cached_problem, cached_plan = next(iter(planned._CACHE.values()))
    replanner = checked[0].replanner
    assert isinstance(replanner, PlanReplanner)
    assert replanner.problem.robots is cached_problem.robots
    assert replanner.problem.teams == cached_plan.teams
    assert replanner.problem.parts[0].shape._pushes.keys() == \
        cached_problem.parts[0].shape._pushes.keys()
