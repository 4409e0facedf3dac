"""The supervisor's checkpoints (``assembly.checks``): a plan's timed phases run as they
are, are checked at their end, and a stray part starts the re-planner's new plan."""

from __future__ import annotations

import numpy as np
import pytest

from assembly_sim.assembly.checks import CheckedPhase
from assembly_sim.assembly.supervisor import Supervisor
from assembly_sim.config.goalspec import GoalSegment
from assembly_sim.config.parts import Supervisor as SupervisorSpec
from assembly_sim.core.contracts import EpsilonBelief
from assembly_sim.core.errors import ScenarioError

PER = 2  # goal steps per control step


class FakePlanner:
    """Strays when part 0 is right of x = 0.5; re-plans to one phase sending robot 0 to
    (5, 5) (or fails, if told to)."""

    def __init__(self, fail: bool = False) -> None:
        self.fail = fail
        self.asked: list[tuple[list[float], list[float]]] = []

    def stray(self, phase, parts):
        return f"part 0 is at x = {parts[0, 0]:.1f}" if parts[0, 0] > 0.5 else None

    def replan(self, parts, robots):
        self.asked.append((parts[0].tolist(), robots[0].tolist()))
        if self.fail:
            raise ScenarioError("no plan from here")
        phase = CheckedPhase(until=10, segments=(GoalSegment(move_to=(5.0, 5.0)),
                                                 GoalSegment(hold=True)), replanner=self)
        return np.array([[1.0, 0.0], [0.0, 1.0]]), (phase,)


def supervisor(planner: FakePlanner, part_x: list[float]) -> Supervisor:
    """Two robots; phase 1 (5 control steps) moves robot 0 to (1, 0) and is a checkpoint,
    phase 2 (5 more) moves it to (2, 0). The part is at ``part_x[0]`` until step 4, then
    at ``part_x[1]``."""
    check = CheckedPhase(until=10, segments=(GoalSegment(move_to=(1.0, 0.0)),
                                             GoalSegment(hold=True)),
                         expect=((0.0, 0.0, 0.0),), label="turn part 0 (hold)",
                         replanner=planner)
    after = CheckedPhase(until=20, segments=(GoalSegment(move_to=(2.0, 0.0)),
                                             GoalSegment(hold=True)), replanner=planner)
    clock = {"step": 0}

    def parts():
        x = part_x[0] if clock["step"] < 4 else part_x[1]
        return np.array([[x, 0.0, 0.0]])

    sup = Supervisor((check, after), np.array([[0.0, 0.0], [0.0, 1.0]]), PER, parts,
                     lambda: (np.zeros(2), np.ones(2), np.zeros(2)), [np.eye(2)], None,
                     SupervisorSpec(), EpsilonBelief(np.ones(2)), 0.5)
    sup.clock = clock  # type: ignore[attr-defined]
    return sup


def goals(sup: Supervisor, steps: int) -> list[list[float]]:
    out = []
    for k in range(steps):
        sup.clock["step"] = k  # type: ignore[attr-defined]
        robots = (np.array([0.0, 0.0]), np.array([0.0, 1.0]), np.zeros(2))
        out.append(sup.at(k, robots)[0].tolist())
    return out


def test_checked_phases_run_as_timed_and_do_not_re_plan_without_a_stray():
    planner = FakePlanner()
    sup = supervisor(planner, [0.0, 0.0])
    path = goals(sup, 12)
    assert path[0] == [0.0, 0.0] and path[4] == pytest.approx([0.8, 0.0])  # 8 of 10
    assert path[5] == pytest.approx([0.9, 0.0])  # phase 2 from the last goal (last_goal)
    assert path[11] == pytest.approx([1.89, 0.0])  # and it ends at its last goal
    assert planner.asked == [] and sup.replans == 0 and not sup.events
    assert sup.report()["plans"] == [{"step": 0, "phases": 2, "steps": 10}]


def test_a_stray_part_at_a_checkpoint_starts_the_new_plan_there():
    planner = FakePlanner()
    sup = supervisor(planner, [0.0, 2.0])  # the part moves during phase 1
    path = goals(sup, 12)
    assert planner.asked == [([2.0, 0.0, 0.0], [0.0, 0.0])]  # observed part and robots
    assert path[5] == [1.0, 0.0]  # the new plan's start, then towards (5, 5)
    assert path[6] == pytest.approx([1.8, 1.0])  # 2 of its 10 goal steps
    report = sup.report()
    assert report["replans"] == 1
    assert report["events"] == [{"step": 5, "phase": 1, "kind": "re-plan",
                                 "reason": "turn part 0 (hold): part 0 is at x = 2.0; "
                                           "1 new phases, 5 control steps"}]
    assert report["plans"][1] == {"step": 5, "phases": 1, "steps": 5}


def test_a_failed_re_plan_is_recorded_and_the_plan_goes_on():
    planner = FakePlanner(fail=True)
    sup = supervisor(planner, [0.0, 2.0])
    path = goals(sup, 12)
    assert path == goals(supervisor(FakePlanner(), [0.0, 0.0]), 12)
    assert [e["kind"] for e in sup.report()["events"]] == ["re-plan failed"]
    assert sup.replans == 0
