"""The supervisor's timed paths (``supervisor.PhasePaths``): all robots at once, the same
floats as the per-robot definition (``goals.tracking.segment_of``), bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from assembly_sim.assembly.checks import CheckedPhase
from assembly_sim.assembly.supervisor import PhasePaths, Supervisor
from assembly_sim.config.goalspec import Anchor, ArcSpec, GoalPhase, GoalSegment
from assembly_sim.config.parts import Supervisor as SupervisorSpec
from assembly_sim.core.contracts import EpsilonBelief
from assembly_sim.goals.tracking import goal_plan, segment_of


def per_robot(segments, start, s):
    """The definition, robot by robot (what the supervisor computed before it was
    vectorised): each unanchored robot's segment at ``s`` from its start goal."""
    out = np.array(start, dtype=float)
    for i, spec in enumerate(segments):
        if spec.anchor is None:
            out[i] = segment_of(spec).at(out[i].copy(), np.array([s]))[0]
    return out


#: every kind of segment, with and without a jump, and odd floats
SEGMENTS = (
    GoalSegment(move_to=(3.3, -1.7)),
    GoalSegment(move_by=(-0.1, 2.9)),
    GoalSegment(arc=ArcSpec(centre=(0.7, -0.3), radius=1.3, start_deg=10.0, sweep_deg=-237.0)),
    GoalSegment(arc=ArcSpec(centre=(-2.0, 0.1), radius=0.45, start_deg=-95.5, sweep_deg=33.3)),
    GoalSegment(polyline=((1.0, 1.0), (1.1, 4.7), (-3.0, 4.7))),
    GoalSegment(polyline=((0.3, 0.3), (0.3, 0.3))),  # ends where it starts: no length
    GoalSegment(hold=True),
    GoalSegment(hold=True, start=(9.1, -8.2)),
    GoalSegment(move_to=(1.0, 2.0), start=(-4.4, 0.6)),
    GoalSegment(arc=ArcSpec(centre=(1.0, 0.0), radius=1.0, start_deg=180.0, sweep_deg=90.0),
                start=(0.1, 0.2)),
    GoalSegment(polyline=((5.0, 5.0), (6.0, 5.5)), start=(4.0, 4.0)),
    GoalSegment(move_by=(0.5, 0.5), start=(2.0, -2.0)),
    GoalSegment(anchor=Anchor(part=0, point=(0.5, 0.0))),
    GoalSegment(move_to=(-7.25, 0.125)),
)


def test_every_kind_matches_the_per_robot_definition_bit_for_bit():
    rng = np.random.default_rng(7)
    starts = [rng.normal(0.0, 5.0, (len(SEGMENTS), 2)) for _ in range(5)]
    starts.append(np.zeros((len(SEGMENTS), 2)))
    # fractions as the supervisor makes them (j / duration, per = 2) and arbitrary ones
    fractions = [j / d for d in (1, 3, 7, 40, 333) for j in range(0, d + 1, 2)]
    fractions += list(rng.uniform(0.0, 1.0, 200)) + [0.0, 1.0, 0.5, 1.0 - 2.0 ** -52]
    for start in starts:
        paths = PhasePaths(SEGMENTS, start)
        for s in fractions:
            got, want = paths.at(s), per_robot(SEGMENTS, start, s)
            assert got.shape == want.shape
            assert got.tobytes() == want.tobytes(), (s, np.flatnonzero(got != want))


def test_literal_values():
    """A few goals worked out by hand, so the test does not only compare two codes."""
    start = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0], [5.0, 5.0]])
    segments = (GoalSegment(move_to=(4.0, 0.0)),
                GoalSegment(arc=ArcSpec(centre=(-1.0, -1.0), radius=2.0, start_deg=0.0,
                                        sweep_deg=90.0)),
                GoalSegment(polyline=((2.0, 2.0), (0.0, 2.0))),
                GoalSegment(anchor=Anchor(part=0, point=(0.0, 0.0))))
    paths = PhasePaths(segments, start)
    np.testing.assert_allclose(paths.at(0.25), [[1.0, 0.0], [1.8477590650225735,
                                                             0.7653668647301796],
                                                [2.0, 1.0], [5.0, 5.0]], atol=1e-15)
    np.testing.assert_allclose(paths.at(0.5), [[2.0, 0.0], [2.0 ** 0.5, 2.0 ** 0.5],
                                               [2.0, 2.0], [5.0, 5.0]], atol=1e-15)
    np.testing.assert_allclose(paths.at(1.0), [[4.0, 0.0], [0.0, 2.0], [0.0, 2.0],
                                               [5.0, 5.0]], atol=1e-15)
    # the start goals are the phase's own (a copy): changing the caller's array later
    # changes nothing
    start[0] = 99.0
    assert paths.at(0.0)[0].tolist() == [0.0, 0.0]


@pytest.mark.parametrize("phase_start", ["last_goal", "segment_end"])
def test_supervisor_runs_timed_phases_as_the_open_loop_trajectory(phase_start):
    """Timed (checked) phases run closed loop give the open-loop plan's goals exactly,
    over phase ends (each phase starts from the previous one's goals). The phases end on
    control steps (``until`` a multiple of ``per``, as the planner's are): the supervisor
    starts a phase on a control step, the open-loop plan on a goal step."""
    per = 2
    n = len(SEGMENTS) - 1  # without the anchored robot: the open-loop plan has none
    segs = [s for s in SEGMENTS if s.anchor is None]
    phases = (CheckedPhase(until=14, segments=tuple(segs)),
              CheckedPhase(until=22, segments=tuple(reversed(segs))),
              CheckedPhase(until=40, segments=tuple(segs[3:] + segs[:3])))
    start = np.random.default_rng(3).normal(0.0, 2.0, (n, 2))
    sup = Supervisor(phases, start, per, lambda: np.zeros((1, 3)),
                     lambda: (np.zeros(n), np.zeros(n), np.zeros(n)), [np.eye(2)], None,
                     SupervisorSpec(), EpsilonBelief(np.ones(n)), 0.5, phase_start=phase_start)
    formation = _Trajectory(tuple(map(tuple, start.tolist())),
                            tuple(GoalPhase(until=p.until, segments=p.segments)
                                  for p in phases))
    plan = goal_plan(formation, 40, phase_start).evaluate()  # type: ignore[arg-type]
    for step in range(20):
        got = sup.at(step, (np.zeros(n), np.zeros(n), np.zeros(n)))
        assert got.tobytes() == plan[per * step].tobytes(), step


class _Trajectory:
    """What ``goal_plan`` reads of a trajectory formation."""

    def __init__(self, points, phases):
        self.points, self.phases = points, phases
