"""Closed-loop execution: a goal source that follows the parts and re-plans when they stray.

:class:`Supervisor` is a :class:`core.contracts.GoalSource`. It only chooses goals: the
ensemble policy still sends one global command per stage, each robot scaled by its own
eps, and the plant executes it as before. Each control step it reads the part poses and
runs the scenario's goal phases (``config.goalspec``) as a sequence:

- a phase without anchored segments runs for its nominal length (``until`` minus the
  previous ``until``, in goal steps) from where the goals are, exactly as the open-loop
  plan (``goals.trajectory``), so a plan's leading path phases are the hand-written ones;
- an *approach* phase (anchors, none pushing) sends each anchored robot to its anchor,
  round its part (``anchors.detour``); it ends when every one is within
  ``supervisor.arrive`` of it;
- a *push* phase: each pushed part is pursued along its route (``GoalPhase.routes``,
  from where the part is when the phase starts, at the angle the route starts with, so a
  part that turned off the plan is turned back first) or straight to its target. Angles
  are the part's own plan frame: of the frames its outline's symmetry allows, the one
  nearest its start angle, chosen once, so the anchors stay on the side the plan put them
  on. Each control step the
  pose ``lookahead`` along the route from the part's closest pose is the aim; the part's
  pose stepped ``lead`` towards it places the pushing robots' goals (their anchors on the
  stepped part): a robot's error is the push, and a part that turns or lags is pushed
  back towards its route by the same rule. The phase ends when every pushed part is
  within ``route_tol`` of its route's end;
- a *settle* phase (``settle = true``) pushes the parts into their targets re-fitted to
  where they are (:meth:`targets.Targets.poses` with ``fitted``): a hexagon closes where
  its parts meet. When every target is met within ``settle_margin`` of its tolerances
  the goals freeze (the robots stop).

Re-plans, each recorded with its control step and reason (:meth:`Supervisor.report`):

- *re-approach*: a pushing robot farther than ``lost`` from its anchor, or ``lost_side``
  behind its edge's line (it slid round a corner), has lost its part; that part's robots
  go back to their anchors ``standoff`` out, round the part, while every other part
  holds; then they push again;
- *repeat*: a phase past its deadline (``until`` minus the previous ``until``, counted
  from the phase's start) with its robots not arrived or its parts not through is
  extended by its own length, at most ``max_repeats`` times (then *give up*: the plan
  moves on);
- *settle again*: a settled assembly whose targets are no longer met is pushed again;
- *re-plan*: the phases of an automatic plan run closed loop (``goal.plan = "closed"``)
  are :class:`checks.CheckedPhase` objects, timed phases run exactly as above; at the end
  of one that is a checkpoint the part poses are compared with the plan's, and when one
  strayed the plan's re-planner (the planner, ``planning.closed``) plans again from the
  observed part and robot poses, and the new plan runs from that step on (``plans`` in
  the report lists them).

Between re-plans the pushes are held back, not re-planned: a part more than ``sync``
route legs ahead of the slowest pushed part holds (the plan's choreography, e.g. the
middle diamond waits for the outer ones), and no goal is farther than ``step_limit`` from
its robot (a bounded error keeps the ensemble's translation, and every robot's impulse
noise with it, small). Everything is a function of the observed poses and the eps belief:
the same seed gives the same re-plans.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..config.goalspec import GoalPhase, GoalSegment
from ..config.parts import Supervisor as SupervisorSpec
from ..core.contracts import EpsilonBelief, Poses
from ..core.errors import ScenarioError
from .anchors import AnchorFrame, detour
from .checks import CheckedPhase
from .poses import Placed, pose_distance, to_world, wrap
from .targets import Targets

__all__ = ["Route", "Supervisor"]


class Route:
    """A part's path through poses ``[x, y, angle]`` (m, 3) and its pursuit.

    Lengths along it add ``radius x |angle change|`` to the distance moved (the pose
    metric of ``assembly.poses``); progress (:attr:`s`) only goes forward.
    """

    def __init__(self, poses: np.ndarray, radius: float) -> None:
        self.poses = np.asarray(poses, dtype=float)
        self.radius = float(radius)
        legs = np.diff(self.poses, axis=0)
        length = np.hypot(legs[:, 0], legs[:, 1]) + self.radius * np.abs(legs[:, 2])
        self.ends = np.concatenate([[0.0], np.cumsum(length)])
        self.s = 0.0
        self._rows = [tuple(float(v) for v in row) for row in self.poses]  # for advance
        self._ends = [float(v) for v in self.ends]
        self._legs = len(self.poses) - 1
        # bisect finds the leg as np.searchsorted does while every end is a number (numpy
        # sorts NaN last, bisect's comparisons would not)
        self._bisect = all(math.isfinite(e) for e in self._ends)

    def _leg(self, s: float) -> int:
        """The leg route length ``s`` is on (the last one from its end on)."""
        if self._bisect:
            found = bisect.bisect_right(self._ends, s)
        else:
            found = int(np.searchsorted(self.ends, s, side="right"))
        return min(found - 1, self._legs - 1)

    @property
    def length(self) -> float:
        return float(self.ends[-1])

    @property
    def remaining(self) -> float:
        return self.length - self.s

    @property
    def legs(self) -> int:
        return len(self.poses) - 1

    def point(self, s: float) -> np.ndarray:
        """The pose at route length ``s`` (clamped to the route)."""
        if self._legs == 0:
            return self.poses[0].copy()
        ends = self._ends
        s = min(max(s, 0.0), ends[-1])
        a = self._leg(s)
        span = ends[a + 1] - ends[a]
        t = (s - ends[a]) / span if span > 0 else 1.0
        # poses[a] + t (poses[a + 1] - poses[a]), a float at a time
        (x0, y0, a0), (x1, y1, a1) = self._rows[a], self._rows[a + 1]
        return np.array([x0 + t * (x1 - x0), y0 + t * (y1 - y0), a0 + t * (a1 - a0)])

    def tau(self) -> float:
        """Progress in legs: the leg index plus the fraction of it done."""
        if self._legs == 0:
            return 0.0
        ends = self._ends
        a = self._leg(self.s)
        span = ends[a + 1] - ends[a]
        return a + ((self.s - ends[a]) / span if span > 0 else 1.0)

    def advance(self, pose: np.ndarray, window: float) -> None:
        """Move the progress to the route pose closest to ``pose``, searching at most
        ``window`` ahead of where it was."""
        if self.legs == 0:
            return
        r = self.radius
        px, py, pa = (float(v) for v in pose)
        ends = self._ends
        best = (math.inf, self.s)
        for a in range(self.legs):
            if ends[a + 1] < self.s:
                continue
            (x0, y0, a0), (x1, y1, a1) = self._rows[a], self._rows[a + 1]
            lx, ly, la = x1 - x0, y1 - y0, (a1 - a0) * r
            span = ends[a + 1] - ends[a]
            den = lx * lx + ly * ly + la * la  # projection in (x, y, radius angle)
            t = min(max(((px - x0) * lx + (py - y0) * ly + (pa - a0) * r * la) / den, 0.0),
                    1.0) if den > 0 else 1.0
            s = ends[a] + t * span
            if s < self.s:
                t, s = ((self.s - ends[a]) / span if span > 0 else 1.0), self.s
            beyond = s > self.s + window
            if beyond:  # the closest point within the window, and no further legs
                s = self.s + window
                t = (s - ends[a]) / span if span > 0 else 1.0
            d = math.hypot(px - (x0 + t * lx), py - (y0 + t * ly)) + \
                r * abs(pa - (a0 + t * (a1 - a0)))
            if d < best[0]:
                best = (d, s)
            if beyond:
                break
        self.s = best[1]


class PhasePaths:
    """A phase's path segments (the unanchored ones) from fixed start goals, evaluated
    for every robot at once.

    The same floats as ``goals.tracking.segment_of(spec).at(start[i], [s])`` robot by
    robot (the open-loop trajectory's definition): each kind of segment runs the same
    arithmetic, in the same order, on an array over its robots instead of on one robot
    (``tests/assembly/test_paths.py`` holds them equal bit for bit). What depends only on
    the phase and its start (the robots of each kind, their start points, a polyline's
    lengths) is computed once, when the phase begins; each control step only evaluates
    the fraction ``s``.

    Parameters
    ----------
    segments : the phase's segments, one per robot (anchored ones are left out: their
        goals stay ``start``, for the supervisor to set).
    start : (n, 2) the goals where the phase starts.
    """

    def __init__(self, segments: Sequence[GoalSegment], start: np.ndarray) -> None:
        self.start = np.array(start, dtype=float)
        self.start.flags.writeable = False
        move_to: list[tuple[int, np.ndarray, tuple[float, float]]] = []
        move_by: list[tuple[int, np.ndarray, tuple[float, float]]] = []
        arcs: list[tuple[int, np.ndarray, Any]] = []
        #: a polyline per robot: (robot, path (m, 2), its ends along it (m,))
        self.polylines: list[tuple[int, np.ndarray, np.ndarray]] = []
        self._interp: list[tuple[int, np.ndarray, np.ndarray, np.ndarray]] = []
        #: robots whose goal is a fixed point other than their start (a jump to a hold)
        fixed: list[tuple[int, np.ndarray]] = []
        for i, spec in enumerate(segments):
            if spec.anchor is not None:
                continue
            # a jump runs its segment from its own start, wherever the goal was
            here = self.start[i] if spec.start is None else np.asarray(spec.start, dtype=float)
            if spec.move_to is not None:
                move_to.append((i, here, spec.move_to))
            elif spec.move_by is not None:
                move_by.append((i, here, spec.move_by))
            elif spec.arc is not None:
                arcs.append((i, here, spec.arc))
            elif spec.polyline:
                path = np.vstack([here[None], np.asarray(spec.polyline, float)])
                lengths = np.linalg.norm(np.diff(path, axis=0), axis=1)
                ends = np.concatenate([[0.0], np.cumsum(lengths)])
                if ends[-1] == 0.0:  # no length: it stays at its start
                    fixed.append((i, path[0]))
                else:
                    self.polylines.append((i, path, ends))
                    # np.interp takes contiguous copies of strided columns: made once
                    self._interp.append((i, ends, path[:, 0].copy(), path[:, 1].copy()))
            elif spec.start is not None:  # a hold from a jump's start
                fixed.append((i, here))
        base = self.start.copy()
        for i, point in fixed:
            base[i] = point
        base.flags.writeable = False
        #: the goals that do not move during the phase (holds, anchored robots' starts)
        self.base = base
        self._to = self._rows(move_to)
        self._by = self._rows(move_by)
        self._arc_robots = np.array([i for i, _, _ in arcs], dtype=int)
        self._arc_centres = np.array(
            [here + np.asarray(a.centre, dtype=float) for _, here, a in arcs],
            dtype=float).reshape(-1, 2)
        self._arc_radius = np.array([a.radius for _, _, a in arcs], dtype=float)
        self._arc_start = np.array([a.start_deg for _, _, a in arcs], dtype=float)
        self._arc_sweep = np.array([a.sweep_deg for _, _, a in arcs], dtype=float)

    @staticmethod
    def _rows(rows: list[tuple[int, np.ndarray, tuple[float, float]]]
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(robots (k,), their start points (k, 2), their segments' points (k, 2))."""
        robots = np.array([i for i, _, _ in rows], dtype=int)
        here = np.array([h for _, h, _ in rows], dtype=float).reshape(-1, 2)
        to = np.array([p for _, _, p in rows], dtype=float).reshape(-1, 2)
        return robots, here, to

    def at(self, s: float) -> np.ndarray:
        """The goals (n, 2) at path fraction ``s`` in [0, 1]."""
        out = self.base.copy()
        robots, here, point = self._to
        if robots.size:  # MoveTo: (1 - s) start + s point
            out[robots] = (1.0 - s) * here + s * point
        robots, here, offset = self._by
        if robots.size:  # MoveBy: start + s offset
            out[robots] = here + s * offset
        if self._arc_robots.size:  # Arc: centre + radius (cos a, sin a)
            a = np.radians(self._arc_start + s * self._arc_sweep)
            out[self._arc_robots] = self._arc_centres + self._arc_radius[:, None] * np.stack(
                [np.cos(a), np.sin(a)], axis=-1)
        for i, ends, xs, ys in self._interp:  # Polyline: constant speed along the path
            at = np.array([s]) * ends[-1]
            out[i, 0] = np.interp(at, ends, xs)[0]
            out[i, 1] = np.interp(at, ends, ys)[0]
        return out


@dataclass
class _Team:
    """The robots pushing one part in a push phase, and what they do now."""

    part: int
    robots: list[int]
    anchors: list[AnchorFrame]
    radius: float
    route: Route | None = None
    offset: float = 0.0          # route angle = part angle + offset (its symmetry's choice)
    pushes: bool = True          # False: its robots only follow their anchors
    mode: str = "push"           # "push" or "approach" (re-approach)


@dataclass
class _Event:
    step: int
    phase: int
    kind: str
    reason: str
    part: int | None = None

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"step": self.step, "phase": self.phase, "kind": self.kind}
        if self.part is not None:
            out["part"] = self.part
        out["reason"] = self.reason
        return out


#: events that are re-plans (the others only report)
REPLANS = ("re-approach", "repeat", "give up", "settle again", "re-plan")


@dataclass
class _PhaseState:
    index: int
    began: int                   # control step the phase started
    start: np.ndarray            # goals when it started (n, 2)
    deadline: int                # control step of its deadline
    paths: PhasePaths            # its path segments from ``start``
    anchored: bool = False       # the phase's ``anchored``, looked up once
    duration: int = 1            # its nominal length [goal steps]
    repeats: int = 0
    teams: list[_Team] = field(default_factory=list)
    settled: bool = False
    frozen: np.ndarray | None = None


class Supervisor:
    """Run goal phases closed-loop on observed part poses (see the module docstring).

    Parameters
    ----------
    phases : the scenario's goal phases (``until`` in goal steps).
    start : (n, 2) the goals at step 0 (``goal.points``).
    per : goal steps per control step (``physics.goal_steps_per_control_step``).
    parts : returns the part poses (k, 3) now.
    robots : returns the robot poses now (used when ``at`` is given none).
    outlines : each part's convex outline (v, 2) in its frame.
    targets : the parts' targets (push phases without routes, settle phases).
    spec : the thresholds (``[supervisor]``).
    belief : the policy's eps belief (leads scale with ``1 / eps``).
    robot_radius : [length], for the ways round parts.
    phase_start : ``physics.phase_start`` for path phases (``"last_goal"`` or
        ``"segment_end"``).
    references : (k,) each part's plan angle [rad] (its start angle): a part whose outline
        is symmetric is taken in the equivalent frame nearest to it, once, when the first
        anchored phase starts, so anchors stay on the side the plan put them on.
    """

    def __init__(self, phases: Sequence[GoalPhase], start: np.ndarray, per: int,
                 parts: Callable[[], np.ndarray], robots: Callable[[], Poses],
                 outlines: Sequence[np.ndarray], targets: Targets, spec: SupervisorSpec,
                 belief: EpsilonBelief, robot_radius: float,
                 phase_start: str = "last_goal",
                 references: Sequence[float] | None = None) -> None:
        self.phases = tuple(phases)
        self.per = int(per)
        self.parts_now, self.robots_now = parts, robots
        self.outlines = [np.asarray(o, dtype=float) for o in outlines]
        self.targets, self.spec, self.belief = targets, spec, belief
        self.robot_radius = float(robot_radius)
        self.last_goal = phase_start == "last_goal"
        self.cache: dict[int, np.ndarray] = {}
        self.events: list[_Event] = []
        self.timeline: list[dict[str, Any]] = []
        self.replans = 0
        #: the plans run (a plan's phases, :class:`checks.CheckedPhase`): the first, then
        #: one per re-plan through the planner
        self.plans: list[dict[str, Any]] = []
        if self.phases and isinstance(self.phases[0], CheckedPhase):
            self.plans.append({"step": 0, "phases": len(self.phases),
                               "steps": math.ceil(self.phases[-1].until / self.per)})
        self._phase_at: dict[int, int] = {}
        self._start = np.array(start, dtype=float)
        self._state: _PhaseState | None = None
        self._done = not self.phases
        self._last = -1
        self._references = None if references is None else [float(a) for a in references]
        self._met_cache: dict[tuple[int, float], tuple[bool, str]] = {}
        self._last_step = -1
        self._flip: dict[int, float] = {}

    # -- the GoalSource ---------------------------------------------------------------

    def at(self, step: int, poses: Poses | None = None) -> np.ndarray:
        """The goals (n, 2) of control step ``step``; evaluated once per step, in order
        (a step asked for again gets the same goals)."""
        if step in self.cache:
            return self.cache[step]
        if step < self._last:  # asked for a past step never evaluated: the nearest before
            earlier = max((k for k in self.cache if k <= step), default=min(self.cache))
            return self.cache[earlier]
        x, y, _ = poses if poses is not None else self.robots_now()
        x = np.asarray(x, dtype=float)
        robots = np.empty((len(x), 2))
        robots[:, 0], robots[:, 1] = x, np.asarray(y, dtype=float)
        goals = self._evaluate(step, robots)
        goals.flags.writeable = False
        self.cache[step] = goals
        self._phase_at[step] = self.phase_number
        self._last = step
        return goals

    @property
    def phase_number(self) -> int:
        """The current phase, 1-based (the last one once all have run)."""
        if self._state is None:
            return 1 if not self._done else max(len(self.phases), 1)
        return self._state.index + 1

    def snapshot(self, step: int) -> dict[str, np.ndarray]:
        """What the renderer's label shows for control step ``step``."""
        return {"phase": np.array(self._phase_at.get(step, self.phase_number)),
                "replans": np.array(sum(1 for e in self.events
                                        if e.kind in REPLANS and e.step <= step))}

    def report(self) -> dict[str, Any]:
        """The summary's ``supervisor`` block: re-plans and the phases' timeline."""
        timeline = list(self.timeline)
        if self._state is not None:
            timeline.append({"phase": self._state.index + 1, "began": self._state.began,
                             "ended": None, "how": "running"})
        out: dict[str, Any] = {"replans": self.replans,
                               "events": [e.to_dict() for e in self.events],
                               "phases": timeline}
        if self.plans:
            out["plans"] = list(self.plans)
        return out

    # -- phases -----------------------------------------------------------------------

    def _duration(self, index: int) -> int:
        """The nominal length of phase ``index`` [goal steps]."""
        previous = self.phases[index - 1].until if index else 0
        return self.phases[index].until - previous

    def _begin(self, index: int, step: int, start: np.ndarray, robots: np.ndarray) -> None:
        phase = self.phases[index]
        control_steps = math.ceil(self._duration(index) / self.per)
        state = _PhaseState(index, step, start.copy(), step + control_steps,
                            PhasePaths(phase.segments, start), phase.anchored,
                            self._duration(index))
        if phase.anchored:
            state.teams = self._teams(phase, robots)
        self._state = state

    def _finish(self, step: int, how: str, goals: np.ndarray) -> None:
        state = self._state
        assert state is not None
        phase = self.phases[state.index]
        if not isinstance(phase, CheckedPhase):  # a plan's timed phases run as planned
            self.timeline.append({"phase": state.index + 1, "began": state.began,
                                  "ended": step, "how": how})
        elif phase.expect and phase.replanner is not None and self._replan(step, phase):
            return
        nxt = state.index + 1
        start = self._end_points(state, goals)
        if nxt >= len(self.phases):
            self._state, self._done = None, True
            self._final = start
            return
        self._begin(nxt, step, start, self._robots)

    def _replan(self, step: int, phase: CheckedPhase) -> bool:
        """At a checkpoint: if a part strayed from the plan, plan again from the observed
        poses and start the new plan now (True)."""
        assert phase.replanner is not None
        parts = np.array(self.parts_now(), dtype=float)
        why = phase.replanner.stray(phase, parts)
        if why is None:
            return False
        try:
            start, phases = phase.replanner.replan(parts, self._robots)
        except ScenarioError as exc:  # no plan from here: go on with the old one
            self._event(step, "re-plan failed", f"{phase.label}: {why}; {exc}")
            return False
        steps = math.ceil(phases[-1].until / self.per) if phases else 0
        self._event(step, "re-plan", f"{phase.label}: {why}; {len(phases)} new phases, "
                    f"{steps} control steps")
        self.plans.append({"step": step, "phases": len(phases), "steps": steps})
        self.phases = tuple(phases)
        self._begin(0, step, np.asarray(start, dtype=float), self._robots)
        return True

    def _end_points(self, state: _PhaseState, goals: np.ndarray) -> np.ndarray:
        """Where the next phase's path segments start."""
        phase = self.phases[state.index]
        if phase.anchored:
            return goals.copy()
        duration = self._duration(state.index)
        s = 1.0 if not self.last_goal else (duration - 1) / duration
        return state.paths.at(s)

    def _evaluate(self, step: int, robots: np.ndarray) -> np.ndarray:
        self._robots = robots
        self._last_step = step
        if self._state is None and not self._done:
            self._begin(0, step, self._start, robots)
        while True:  # phases that end at once hand on at once (each lasts a step or more)
            state = self._state
            if state is None:
                return self._final.copy()
            if not state.anchored:
                j = self.per * (step - state.began)
                duration = state.duration
                if j >= duration:
                    self._finish(step, "elapsed", state.paths.at(1.0))
                    continue
                return state.paths.at(j / duration)
            goals, finished = self._anchored(step, self.phases[state.index], state, robots)
            if finished is not None:
                self._finish(step, finished, goals)
                continue
            return goals

    # -- anchored phases --------------------------------------------------------------

    def _plan_poses(self) -> np.ndarray:
        """The part poses now, each angle in the part's plan frame (see ``references``)."""
        parts = np.array(self.parts_now(), dtype=float)
        for j in range(len(parts)):
            if j not in self._flip:
                period = 2.0 * math.pi / self.targets.symmetry[j]
                ref = self._references[j] if self._references is not None else parts[j, 2]
                # the multiple of the symmetry's period that brings the angle nearest ref
                turn = round((ref - parts[j, 2]) / period)
                self._flip[j] = turn * period
            parts[j, 2] += self._flip[j]
        return parts

    def _teams(self, phase: GoalPhase, robots: np.ndarray) -> list[_Team]:
        parts = self._plan_poses()
        teams: dict[int, _Team] = {}
        for i, spec in enumerate(phase.segments):
            anchor = spec.anchor
            if anchor is None:
                continue
            frame = AnchorFrame.of(self.outlines[anchor.part], anchor.point)
            team = teams.setdefault(anchor.part, _Team(anchor.part, [], [], 0.0))
            team.robots.append(i)
            team.anchors.append(frame)
        routes = {r.part: r for r in phase.routes}
        for j, team in teams.items():
            team.radius = self.spec.angle_radius or max(
                float(np.linalg.norm(f.point)) for f in team.anchors)
            # a part with any pushing anchor is pushed by all its anchored robots
            team.pushes = any(phase.segments[i].anchor.push for i in team.robots)  # type: ignore[union-attr]
            if team.pushes and not phase.settle:
                team.route, team.offset = self._route(j, parts[j], routes.get(j), parts, team)
            team.mode = "push" if team.pushes else "approach"
        return [teams[j] for j in sorted(teams)]

    def _route(self, j: int, pose: np.ndarray, spec: Any, parts: np.ndarray,
               team: _Team) -> tuple[Route, float]:
        if spec is not None:
            waypoints = np.array(spec.poses, dtype=float)
        else:
            waypoints = self.targets.poses(parts)[j][None]
        # The route starts where the part is, at the angle the plan wants there (the route's
        # first): a part that turned off the plan is turned back before it is carried on.
        # The route's angles are the plan frame's, unwrapped: the turn nearest its first.
        angle = waypoints[0, 2] + float(wrap(pose[2] - waypoints[0, 2]))
        here = np.array([pose[0], pose[1], waypoints[0, 2]])
        return Route(np.vstack([here, waypoints]), team.radius), angle - float(pose[2])

    def _event(self, step: int, kind: str, reason: str, part: int | None = None) -> None:
        assert self._state is not None
        self.events.append(_Event(step, self._state.index + 1, kind, reason, part))
        if kind in REPLANS:
            self.replans += 1

    def _anchored(self, step: int, phase: GoalPhase, state: _PhaseState,
                  robots: np.ndarray) -> tuple[np.ndarray, str | None]:
        spec = self.spec
        parts = self._plan_poses()
        # robots of this phase that follow no part run its path segments over the deadline
        span = max(state.deadline - state.began, 1)
        goals = state.paths.at(min((step - state.began) / span, 1.0))
        if state.frozen is not None:
            ok, why = self._met(parts)
            if ok:
                return state.frozen.copy(), None
            state.frozen, state.settled = None, False
            self._event(step, "settle again", why)
        if not any(t.pushes for t in state.teams):
            if self._approach(state.teams, parts, robots, goals, stand=None):
                return self._limited(goals, robots), "arrived"
        elif self._push(step, phase, state, parts, robots, goals):
            if not phase.settle:
                return self._limited(goals, robots), "through"
            if state.index + 1 < len(self.phases):
                return self._limited(goals, robots), "settled"
            self._event(step, "done", "every target met")
            state.settled = True
            state.frozen = robots.copy()
            state.frozen.flags.writeable = False
            return state.frozen.copy(), None
        goals = self._limited(goals, robots)
        if step >= state.deadline:
            why = self._behind(phase, state, parts, robots)
            if state.repeats < spec.max_repeats:
                state.repeats += 1
                state.deadline = step + math.ceil(self._duration(state.index) / self.per)
                self._event(step, "repeat", why)
            elif state.index + 1 < len(self.phases):
                self._event(step, "give up", why)
                return goals, "gave up"
        return goals, None

    def _limited(self, goals: np.ndarray, robots: np.ndarray) -> np.ndarray:
        """No goal farther than ``step_limit`` from its robot."""
        limit = self.spec.step_limit
        if not math.isfinite(limit):
            return goals
        d = goals - robots
        n = np.hypot(d[:, 0], d[:, 1])
        scale = np.minimum(1.0, limit / np.maximum(n, 1e-12))
        return robots + d * scale[:, None]

    def _approach(self, teams: list[_Team], parts: np.ndarray, robots: np.ndarray,
                  goals: np.ndarray, stand: float | None) -> bool:
        """Anchored robots go to their anchors (``standoff`` out, or ``stand``), round the
        part; True once every one is within ``arrive``."""
        arrived = True
        phase = self.phases[self._state.index] if self._state is not None else None
        for team in teams:
            pose, outline = parts[team.part], self.outlines[team.part]
            for i, frame in zip(team.robots, team.anchors, strict=True):
                out = stand if stand is not None else \
                    phase.segments[i].anchor.standoff  # type: ignore[union-attr]
                aim = to_world(pose, frame.offset(out))
                if float(np.linalg.norm(robots[i] - aim)) >= self.spec.arrive:
                    arrived = False
                goals[i] = detour(robots[i], aim, pose, outline, self.robot_radius,
                                  self.spec.clearance)
        return arrived

    def _aims(self, teams: list[_Team], phase: GoalPhase, parts: np.ndarray
              ) -> dict[int, tuple[np.ndarray, float]]:
        """Per pushed part: the pose it is pushed towards now, and the remaining way."""
        spec = self.spec
        fitted = self._fitted(parts) if phase.settle else {}
        out = {}
        for team in teams:
            pose = parts[team.part]
            if team.route is not None:
                here = np.array([pose[0], pose[1], pose[2] + team.offset])
                team.route.advance(here, spec.window)
                aim = team.route.point(team.route.s + spec.lookahead)
                aim[2] -= team.offset
                out[team.part] = (aim, team.route.remaining)
            else:
                aim = fitted[team.part]
                out[team.part] = (aim, pose_distance(pose, aim, team.radius))
        return out

    def _met(self, parts: np.ndarray, scale: float = 1.0) -> tuple[bool, str]:
        """``targets.met`` of the poses now, computed once per step and scale."""
        key = (self._last_step, scale)
        if key not in self._met_cache:
            self._met_cache = {key: self.targets.met(parts, scale)} | {
                k: v for k, v in self._met_cache.items() if k[0] == self._last_step}
        return self._met_cache[key]

    def _fitted(self, parts: np.ndarray) -> dict[int, np.ndarray]:
        """The targets re-fitted to where the parts are, in the plan frames."""
        raw = parts.copy()
        for j, flip in self._flip.items():
            raw[j, 2] -= flip
        out = {}
        for j, aim in self.targets.poses(raw, fitted=True).items():
            aim = aim.copy()
            aim[2] += self._flip.get(j, 0.0)
            out[j] = aim
        return out

    def _push(self, step: int, phase: GoalPhase, state: _PhaseState, parts: np.ndarray,
              robots: np.ndarray, goals: np.ndarray) -> bool:
        """Goals of a push or settle phase; True when it is through."""
        spec = self.spec
        eps = np.asarray(self.belief.estimate, dtype=float).reshape(-1)
        followers = [t for t in state.teams if not t.pushes]
        self._approach(followers, parts, robots, goals, stand=None)
        movers = [t for t in state.teams if t.pushes]
        # lost contact: the part's robots re-approach
        for team in movers:
            pose = parts[team.part]
            if team.mode == "push":
                placed = Placed(pose)
                for i, frame in zip(team.robots, team.anchors, strict=True):
                    far = frame.distance_at(placed, robots[i])
                    side = frame.side_at(placed, robots[i])
                    if far > spec.lost or side < -spec.lost_side:
                        what = (f"{far:.2f} from its anchor" if far > spec.lost
                                else f"{-side:.2f} behind its edge")
                        self._event(step, "re-approach", f"robot {i} lost part {team.part} "
                                    f"({what})", team.part)
                        team.mode = "approach"
                        break
            elif team.mode == "approach":
                if all(float(np.linalg.norm(robots[i] - to_world(pose, f.offset(spec.standoff))))
                       < spec.arrive for i, f in zip(team.robots, team.anchors, strict=True)):
                    team.mode = "push"
        aims = self._aims(movers, phase, parts)
        if phase.settle:
            through = self._met(parts, spec.settle_margin)[0]
        else:
            through = all(aims[t.part][1] <= spec.route_tol for t in movers)
        if through:
            for team in movers:
                self._hold(team, parts, goals)
            return True
        approaching = [t for t in movers if t.mode == "approach"]
        self._approach(approaching, parts, robots, goals, stand=spec.standoff)
        # each route's progress, once (nothing moves it until the next step's aims)
        taus = {t.part: t.route.tau() for t in movers if t.route is not None}
        slowest = min(taus.values(), default=0.0)
        for team in movers:
            if team.mode == "approach":
                continue
            aim, remaining = aims[team.part]
            ahead = team.route is not None and taus[team.part] > slowest + spec.sync
            if approaching or ahead:
                self._hold(team, parts, goals)
                continue
            lead = min(spec.lead, max(spec.lead_min, spec.lead_gain * remaining))
            pose = parts[team.part]
            # the part stepped ``lead`` towards its aim, in floats (numpy's scalar
            # arithmetic gives the same)
            (px, py, pa), (ax, ay, aa) = pose.tolist(), aim.tolist()
            dx, dy, dth = ax - px, ay - py, aa - pa
            dist = max(float(np.hypot(dx, dy)), team.radius * abs(dth))
            f = min(1.0, lead / max(dist, 1e-12))
            placed, moved = Placed(pose), Placed((px + f * dx, py + f * dy, pa + f * dth))
            for i, frame in zip(team.robots, team.anchors, strict=True):
                # here + (there - here) * gain, a float at a time
                hx, hy = frame.world_xy(placed)
                tx, ty = frame.world_xy(moved)
                gain = float((1.0 / eps[i]) ** spec.lead_eps_power)
                goals[i] = (hx + (tx - hx) * gain, hy + (ty - hy) * gain)
        return False

    def _hold(self, team: _Team, parts: np.ndarray, goals: np.ndarray) -> None:
        pose = parts[team.part]
        for i, frame in zip(team.robots, team.anchors, strict=True):
            goals[i] = to_world(pose, frame.offset(self.spec.backoff))

    def _behind(self, phase: GoalPhase, state: _PhaseState, parts: np.ndarray,
                robots: np.ndarray) -> str:
        """Why a phase is past its deadline, in words."""
        if phase.settle:
            return self._met(parts, self.spec.settle_margin)[1]
        worst: tuple[float, str] = (-1.0, "")
        for team in state.teams:
            if team.pushes and team.route is not None:
                if team.route.remaining > worst[0]:
                    worst = (team.route.remaining, f"part {team.part} is "
                             f"{team.route.remaining:.2f} from its route's end")
            else:
                for i, frame in zip(team.robots, team.anchors, strict=True):
                    seg: GoalSegment = phase.segments[i]
                    stand = seg.anchor.standoff if seg.anchor is not None else 0.0
                    gap = float(np.linalg.norm(robots[i] - to_world(parts[team.part],
                                                                     frame.offset(stand))))
                    if gap > worst[0]:
                        worst = (gap, f"robot {i} is {gap:.2f} from its anchor")
        return worst[1] or "not through"
