"""Closed-loop execution: anchored goals, the supervisor's re-plans, and what it leaves alone."""

from __future__ import annotations

import math

import numpy as np
import pytest

import assembly_sim as a
from assembly_sim.assembly.anchors import AnchorFrame
from assembly_sim.assembly.poses import to_world
from assembly_sim.assembly.supervisor import Route, Supervisor
from assembly_sim.assembly.targets import Targets
from assembly_sim.config.geometry import part_outline
from assembly_sim.config.goalspec import Anchor, GoalPhase, GoalSegment
from assembly_sim.config.parts import Part
from assembly_sim.config.parts import Supervisor as Spec
from assembly_sim.core.commands import Translate, Turn
from assembly_sim.core.contracts import EpsilonBelief
from assembly_sim.runtime.loop import Run

PLANNED = "assembly_hexagon_planned"
SQUARE = Part(start=(0.0, 0.0, 0.0), shape="square", size=(2.0,), target=(10.0, 0.0, 0.0))
OUTLINE = np.array(part_outline(SQUARE))
BACK = ((-1.6, -0.5), (-1.6, 0.5))  # two robots' centres on the square's -x face


class World:
    """A fake plant's state: the parts and robots where a test puts them."""

    def __init__(self, parts, robots) -> None:
        self.parts = np.array(parts, dtype=float)
        self.robots = np.array(robots, dtype=float)

    def part_poses(self) -> np.ndarray:
        return self.parts.copy()

    def poses(self):
        return self.robots[:, 0], self.robots[:, 1], np.zeros(len(self.robots))


def supervisor(world: World, phases, parts=(SQUARE,), **spec) -> Supervisor:
    n = len(world.robots)
    outlines = [np.array(part_outline(p)) for p in parts]
    targets = Targets(tuple(parts), [part_outline(p) for p in parts], (), 0.3, 3.0)
    return Supervisor(phases, world.robots.copy(), 1, world.part_poses, world.poses, outlines,
                      targets, Spec(**spec), EpsilonBelief(np.ones(n)), 0.5,
                      references=[p.start[2] for p in parts])


def anchored(points, part=0, **kw):
    return tuple(GoalSegment(anchor=Anchor(part=part, point=p, **kw)) for p in points)


def test_approach_goals_follow_the_part_and_go_round_it():
    world = World([[0.0, 0.0, 0.0]], [[-5.0, -0.5], [-5.0, 0.5]])
    sup = supervisor(world, [GoalPhase(until=100, segments=anchored(BACK, standoff=1.0))],
                     step_limit=math.inf)
    goals = sup.at(0)
    for frame_point, goal in zip(BACK, goals, strict=True):
        f = AnchorFrame.of(OUTLINE, frame_point)
        assert goal == pytest.approx(to_world(world.parts[0], f.offset(1.0)))
    world.parts[0] = [3.0, 1.0, math.pi / 2]  # the part moves and turns: so do the goals
    world.robots[:] = [[-5.0, -3.0], [-5.0, -2.0]]
    goals = sup.at(1)
    f = AnchorFrame.of(OUTLINE, BACK[0])
    aim = to_world(world.parts[0], f.offset(1.0))
    assert goals[0] == pytest.approx(aim)  # nothing in the way
    world.robots[0] = [3.0, 4.0]  # now on the far side: the way to its anchor is blocked
    goal = sup.at(2)[0]
    assert not np.allclose(goal, aim)
    assert np.hypot(*(goal - world.parts[0, :2])) > math.hypot(1.0, 1.0) + 0.5


def test_goals_stay_within_the_step_limit():
    world = World([[0.0, 0.0, 0.0]], [[-20.0, -0.5], [-20.0, 0.5]])
    sup = supervisor(world, [GoalPhase(until=100, segments=anchored(BACK, standoff=1.0))],
                     step_limit=1.2)
    goals = sup.at(0)
    assert np.hypot(*(goals - world.robots).T) == pytest.approx([1.2, 1.2])


def push_phase():
    return GoalPhase(until=1000, segments=anchored(BACK, push=True))


def test_a_pushing_robot_leads_its_anchor_along_the_route():
    world = World([[0.0, 0.0, 0.0]], [[-1.6, -0.5], [-1.6, 0.5]])
    sup = supervisor(world, [push_phase()], step_limit=math.inf, lead=0.8)
    goals = sup.at(0)
    # straight to the target (+x): each goal is its anchor 0.8 further on
    assert goals == pytest.approx(np.array(BACK) + [0.8, 0.0])


def test_a_lost_robot_is_re_approached_while_the_other_parts_hold():
    parts = (SQUARE, Part(start=(0.0, 10.0, 0.0), shape="square", size=(2.0,),
                          target=(10.0, 10.0, 0.0)))
    world = World([[0.0, 0.0, 0.0], [0.0, 10.0, 0.0]],
                  [[-1.6, -0.5], [-1.6, 0.5], [-1.6, 9.5], [-1.6, 10.5]])
    phase = GoalPhase(until=1000, segments=anchored(BACK, 0, push=True)
                      + anchored(((-1.6, -0.5), (-1.6, 0.5)), 1, push=True))
    sup = supervisor(world, [phase], parts=parts, step_limit=math.inf, backoff=0.4)
    sup.at(0)
    world.robots[1] = [1.5, 0.0]  # robot 1 slid round to the square's front
    goals = sup.at(1)
    (event,) = sup.report()["events"]
    assert event["kind"] == "re-approach" and event["part"] == 0 and event["step"] == 1
    assert "robot 1 lost part 0" in event["reason"] and sup.replans == 1
    # the other square's robots hold, backed off their anchors
    f = AnchorFrame.of(OUTLINE, (-1.6, -0.5))
    assert goals[2] == pytest.approx(to_world(world.parts[1], f.offset(0.4)))
    assert sup.snapshot(1)["replans"] == 1


def test_a_phase_past_its_deadline_is_repeated_then_given_up():
    world = World([[0.0, 0.0, 0.0]], [[-9.0, -0.5], [-9.0, 0.5]])
    phases = [GoalPhase(until=10, segments=anchored(BACK, standoff=1.0)),
              GoalPhase(until=20, segments=(GoalSegment(hold=True),) * 2)]
    sup = supervisor(world, phases, max_repeats=2)
    for k in range(40):
        sup.at(k)  # the robots never move: they never arrive
    kinds = [(e["step"], e["kind"]) for e in sup.report()["events"]]
    assert kinds == [(10, "repeat"), (20, "repeat"), (30, "give up")]
    assert all("robot" in e["reason"] for e in sup.report()["events"])
    timeline = sup.report()["phases"]
    assert timeline[0] == {"phase": 1, "began": 0, "ended": 30, "how": "gave up"}
    assert sup.phase_number == 2


def test_route_progress_only_goes_forward():
    route = Route(np.array([[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [10.0, 10.0, 0.0]]), 1.0)
    route.advance(np.array([4.0, 0.5, 0.0]), window=20.0)
    assert route.s == pytest.approx(4.0) and route.tau() == pytest.approx(0.4)
    route.advance(np.array([1.0, 0.0, 0.0]), window=20.0)  # pushed back: progress stays
    assert route.s == pytest.approx(4.0)
    route.advance(np.array([10.5, 7.0, 0.0]), window=3.0)  # too far ahead to be seen
    assert route.s == pytest.approx(7.0)
    assert route.point(15.0).tolist() == pytest.approx([10.0, 5.0, 0.0])


def test_the_planned_scenarios_open_loop_phases_are_the_hand_written_ones():
    planned = Run(a.load(PLANNED))
    hand = Run(a.load("assembly_hexagon"))
    planned.reset()
    hand.reset()
    for k in (0, 1, 149, 150, 151, 300, 399):
        assert np.array_equal(planned.setup.goals.at(k), hand.setup.goals.at(k)), k


class Recording:
    """A proxy that records the commands passing through it."""

    def __init__(self, inner) -> None:
        self.inner, self.seen = inner, []

    def __getattr__(self, name):
        return getattr(self.inner, name)


def test_the_plant_gets_only_the_policys_commands_one_at_a_time():
    """Closed loop chooses goals only: one global Turn, then one Translate per step."""
    scenario = a.load(PLANNED, {"steps": 520, "physics.impulse_noise": 0.1})
    run = Run(scenario)
    run.reset()
    setup = run.setup
    plant, policy = Recording(setup.plant), Recording(setup.policy)

    def execute(command):
        plant.seen.append(command)
        return plant.inner.execute(command)

    def act(obs):
        command = policy.inner.act(obs)
        if command is not None:
            policy.seen.append(command)
        return command

    plant.execute, policy.act = execute, act
    import dataclasses

    run.setup = dataclasses.replace(setup, plant=plant, policy=policy)
    for _ in run:
        pass
    assert plant.seen == policy.seen and len(plant.seen) == 2 * 520
    assert all(isinstance(c, Turn) for c in plant.seen[0::2])
    assert all(isinstance(c, Translate) and np.ndim(c.distance) == 0 for c in plant.seen[1::2])
    assert {c.angle for c in plant.seen[0::2]} == {scenario.control.turn}
    # by then the supervisor had the robots approach and push (its phases 3 and 4)
    assert [p["phase"] for p in setup.goals.report()["phases"]][:3] == [1, 2, 3]


def test_re_plans_are_the_same_for_the_same_seed():
    # seed 13 at noise 0.2: a diamond turns while the robots line up; the approach misses
    # its deadline at step 600 (a repeat)
    overrides = {"seed": 13, "steps": 640, "physics.impulse_noise": 0.2}
    first = a.run(a.load(PLANNED, overrides)).summary["supervisor"]
    second = a.run(a.load(PLANNED, overrides)).summary["supervisor"]
    assert first == second and first["replans"] >= 1
    assert first["events"][0]["step"] == 600 and first["events"][0]["kind"] == "repeat"


def test_the_planned_hexagon_assembles_with_the_same_assembly_block():
    result = a.run(a.load(PLANNED, {"record.poses_every": 500}))
    summary, history = result.summary, result.history
    hand = a.run(a.load("assembly_hexagon", {"steps": 10})).summary["assembly"]
    assert set(summary["assembly"]) == set(hand)  # the hand-written run's keys
    assert summary["assembly"]["success"], summary["assembly"]
    group = summary["assembly"]["groups"][0]
    assert group["centre_error"] <= group["position_tol"]
    sup = summary["supervisor"]
    assert [p["phase"] for p in sup["phases"]] == [1, 2, 3, 4, 5]
    assert {"replans", "events", "phases"} <= set(sup)
    assert history["phase"][-1] == 5 and history["replans"][-1] == sup["replans"]


@pytest.mark.slow
def test_the_closed_loop_hexagon_survives_twenty_percent_impulse_noise():
    """Issue 13's target: >= 90 % of 30 seeds at physics.impulse_noise = 0.2 (measured
    30 of 30; tools/bench_assembly_robustness.py runs it against the hand-written plan)."""
    wins = [a.run(a.load(PLANNED, {"seed": seed, "physics.impulse_noise": 0.2}))
            .summary["assembly"]["success"] for seed in range(30)]
    assert sum(wins) >= 27, wins
