"""The assembly planner: from start and target part poses to phased robot goals.

Input (:class:`Problem`): the box, each part's outline, start and target pose (and the
group it is assembled with), the robots' start positions and eps. Output (:class:`Plan`):
phases of one goal segment per robot, for the ensemble controller to track.

The plan, for every group of parts that is assembled together (a hexagon, a square):

1. **Targets and docking.** Each target angle is taken modulo the part's own symmetry,
   nearest its start (a diamond turns at most 90 degrees). Each part gets a docking
   direction: out of its group along the line from the group's centre through its
   target (the direction in which it could be taken out of the finished assembly; if
   that sweep hits another part, the nearest free direction). Its *staging pose* is the
   target moved out along it, far enough that staged parts keep a gap.
2. **Teams and order.** Robots are paired by eps (similar eps, similar lag: a pair pushes
   a part without twisting it); pairs go to parts by least total distance. Parts are
   staged one at a time, in an order that never makes a later part's path cross an
   earlier one's staging place; staged parts, and robots waiting, are obstacles for all
   later moves.
3. **Each part, in turn.** Its team approaches along collision-free paths around all
   parts (grown by the robot radius and a clearance) and robots; turns the part in place
   by pushing off-centre (a couple: two robots at opposite ends on opposite faces,
   following arcs about its centre); walks round behind it; pushes it along a
   collision-free path (a shortest path among the other parts' configuration-space
   obstacles) to its staging pose, re-grasping where the path turns; and backs off.
4. **Settle.** All teams of all groups engage together and push their parts in along the
   docking directions, slightly past the targets, so that the parts meet and align
   face to face; the goals hold until every robot has arrived, then back off.

Every phase's speed and length come from :mod:`timing`: all robots get one command scaled
by their own eps, so each follows its goal with a lag set by its eps.

Re-planning (:mod:`closed`) calls the same :func:`plan_assembly` with the observed poses
as starts and the first plan's teams (:attr:`Problem.teams`): parts already within
``staged_tol`` of their staging poses are left there (:attr:`Plan.staged`) and only their
teams come behind them, and a part near the place where it turns is turned where it is.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..assembly.poses import wrap
from ..core.errors import ScenarioError
from .geometry import (
    Rect,
    convex_hull,
    disc_polygon,
    escape,
    grow,
    minkowski_difference,
    overlap,
    point_in_polygon,
    points_to_polygon,
    polygon_gap,
    rotate,
    segment_blocked,
    shortest_path,
)
from .shapes import Contact, PartShape
from .timeline import PlannedPhase, Timeline
from .timing import Timing

__all__ = ["Part", "Plan", "Problem", "Settings", "plan_assembly", "pose_error"]


@dataclass(frozen=True)
class Settings:
    """The planner's clearances [length], lag budgets [length] and angles [deg].

    Attributes
    ----------
    clearance : robots travel at least this far (plus their radius) from every part
        (more than ``lag_travel``: a lagging robot cuts the corners of its path).
    active_clearance : ... from the part they go to.
    robot_clearance : ... and from robots that wait (plus two radii).
    approach : travel ends this far behind a contact; the robots come nearer slowly.
    standoff : robots wait this far behind a contact before they engage.
    wait_standoff : ... and this far while other parts are moved (the other robots'
        errors jiggle a waiting robot by a few tenths, the strong ones most).
    part_gap : a pushed part keeps this far from other parts and robots.
    wall_gap : ... and from the walls (room for a robot between part and wall).
    stage_gap : staged parts of a group are at least this far apart.
    stage_min : the least staging distance.
    overpress : the settling push aims this far past the target, pressing parts together
        (0.3 left hexagon corner spreads up to 0.34 at impulse noise 0.2, 0.6 up to 0.29).
    release : after settling, robots back off this far from touching. 0: they stay in
        touch, holding the assembly without pressing it (backing 1.5 off let the
        ensemble's jiggle tap the parts apart: hexagon corner spreads up to 0.29 at
        impulse noise 0.2, against 0.15 staying in touch).
    lag_travel, lag_near, lag_engage, lag_push, lag_turn, lag_settle : how far the
        slowest robot
        of a phase may lag its goal (sets the goal speed of each kind of phase).
    regrasp_deg : a push path that turns by more than this is split, and the team
        walks round to push along the new direction.
    push_square_deg : a part is turned before a push unless the push meets its outline
        this squarely (:meth:`PartShape.push_quality`; a diamond pushed across its long
        axis, into its blunt corner, scores 30 and stays within 10 degrees of that: the
        two faces of the corner turn it back; on a face it slips round).
    push_reach : pushing robots stay within this fraction of the part's half-width of
        the line through its pivot (nearer the sides they slip off when it turns).
    face_push_max : longer pushes go on a corner of the part, not a face
        (:meth:`PartShape.push_on_face`).
    turn_min_deg : smaller turns are left to the settling push.
    hold_taus, settle_taus : holds after a move, after the settling push [time constants].
    stray_tol, stray_deg : closed loop (:mod:`planning.closed`) re-plans when a part is
        farther than this from where the plan has it after a turn (position [length], and
        angle modulo its symmetry [deg]): it is turned again where it is.
    staged_tol, staged_deg : a part this near its staging pose is staged: a plan leaves it
        there and only brings its team behind it (a re-plan starts with some parts staged);
        closed loop re-plans when a part is farther than this from where the plan has it
        once it is staged (it is brought in again). Staged parts of successful runs at
        impulse noise 0.2 are up to 1.7 and 7.4 degrees off; a part staged 2.1 off and 12
        degrees askew jams the square's settling push.
    """

    clearance: float = 2.5
    active_clearance: float = 2.0
    robot_clearance: float = 0.8
    approach: float = 3.0
    standoff: float = 1.2
    wait_standoff: float = 2.5
    part_gap: float = 1.5
    wall_gap: float = 2.0
    stage_gap: float = 3.0
    stage_min: float = 2.5
    overpress: float = 0.6
    release: float = 0.0
    lag_travel: float = 1.5
    lag_near: float = 0.8
    lag_engage: float = 0.3
    lag_push: float = 0.35
    lag_turn: float = 0.4
    lag_settle: float = 0.3
    regrasp_deg: float = 20.0
    push_square_deg: float = 46.0
    push_reach: float = 0.5
    face_push_max: float = 8.0
    turn_min_deg: float = 1.0
    hold_taus: float = 3.0
    settle_taus: float = 6.0
    stray_tol: float = 1.0
    stray_deg: float = 6.0
    staged_tol: float = 2.0
    staged_deg: float = 10.0


@dataclass(frozen=True)
class Part:
    """One part: its outline, start and target pose ``[x, y, angle]`` (None: the part
    stays where it is, an obstacle), and its group (parts assembled together)."""

    shape: PartShape
    start: tuple[float, float, float]
    target: tuple[float, float, float] | None
    group: int = 0


@dataclass(frozen=True)
class Problem:
    """Everything the planner needs, as plain numbers.

    Parameters
    ----------
    box : (x_min, y_min, x_max, y_max) [length].
    parts : the parts, in the plant's order.
    robots : (n, 2) robot start positions [length].
    eps : (n,) the eps the controller believes.
    robot_radius : [length].
    gain : ``physics.translate_gain``.
    settings : clearances and lag budgets.
    teams : ``teams[k]``: the robots that move part k (None: paired by eps and matched to
        parts by distance; a re-plan keeps the first plan's teams).
    """

    box: Rect
    parts: tuple[Part, ...]
    robots: np.ndarray
    eps: np.ndarray
    robot_radius: float
    gain: float = 0.8
    settings: Settings = field(default_factory=Settings)
    teams: tuple[tuple[int, ...], ...] | None = None


@dataclass(frozen=True)
class Plan:
    """The planner's answer.

    Attributes
    ----------
    start : (n, 2) goals at step 0.
    phases : the phases, in order.
    order : the order in which parts are staged.
    teams : ``teams[k]``: the robots that move part k.
    targets : (k, 3) the target poses used (angles taken modulo symmetry).
    staging : (k, 3) where each part waits before the settling push.
    staged : the parts that were at their staging poses already (left where they are).
    """

    start: np.ndarray
    phases: tuple[PlannedPhase, ...]
    order: tuple[int, ...]
    teams: tuple[tuple[int, ...], ...]
    targets: np.ndarray
    staging: np.ndarray
    staged: tuple[int, ...] = ()

    @property
    def steps(self) -> int:
        """Control steps of the whole plan."""
        return sum(p.steps for p in self.phases)


def _unit(v: np.ndarray) -> np.ndarray:
    n = math.hypot(float(v[0]), float(v[1]))
    return np.asarray(v, dtype=float) / n if n > 1e-12 else np.array([1.0, 0.0])


def _angle_between(a: np.ndarray, b: np.ndarray) -> float:
    """Unsigned angle between two directions [deg]."""
    c = float(np.clip(_unit(a) @ _unit(b), -1.0, 1.0))
    return math.degrees(math.acos(c))


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class _Planner:
    """The plan's state while it is built: part poses, robot goals and what waits where."""

    def __init__(self, problem: Problem) -> None:
        self.p = problem
        self.s = problem.settings
        self.r = float(problem.robot_radius)
        self.parts = problem.parts
        self.k = len(self.parts)
        self.poses = np.array([p.start for p in self.parts], dtype=float).reshape(-1, 3)
        self.timing = Timing(np.asarray(problem.eps, float), problem.gain, self.s.hold_taus)
        self.tl = Timeline(np.asarray(problem.robots, float)[:, :2])
        self.n = self.tl.n

    # -- obstacles --------------------------------------------------------------------------

    def _part_world(self, j: int, grow_by: float) -> np.ndarray:
        return grow(self.parts[j].shape.world(self.poses[j]), grow_by)

    def _robot_obstacles(self, movers: Sequence[int], active: int | None,
                         scale: float) -> list[np.ndarray]:
        """Grown parts and waiting robots a travelling robot centre must keep out of."""
        s = self.s
        out = []
        for j in range(self.k):
            c = (s.active_clearance if j == active else s.clearance) * scale
            out.append(self._part_world(j, self.r + c))
        for i in range(self.n):
            if i not in movers:
                out.append(disc_polygon(self.tl.goal[i], 2 * self.r + s.robot_clearance * scale))
        return out

    def _inner_rect(self, margin: float) -> Rect:
        x0, y0, x1, y1 = self.p.box
        return (x0 + margin, y0 + margin, x1 - margin, y1 - margin)

    def _robot_path(self, i: int, goal: np.ndarray, movers: Sequence[int],
                    active: int | None) -> np.ndarray:
        """A collision-free polyline for robot i from its goal to ``goal`` ((p, 2),
        without the start)."""
        start = self.tl.goal[i]
        rect = self._inner_rect(self.r + 0.3)
        for scale in (1.0, 0.5, 0.1):
            obstacles = self._robot_obstacles(movers, active, scale)
            a = escape(start, obstacles)
            b = escape(goal, obstacles)
            path = shortest_path(a, b, obstacles, rect)
            if path is not None:
                points = [a] + list(path[1:]) + [goal]
                return np.array(points)
        return np.array([goal])  # no free path: straight (the settle re-plans)

    # -- phases -----------------------------------------------------------------------------

    def travel(self, robots: Sequence[int], goals: Sequence[np.ndarray], active: int | None,
               label: str, checkpoint: tuple[str, int] | None = None) -> None:
        """Move ``robots`` to ``goals`` along collision-free paths, then hold."""
        moves = {}
        steps = self.timing.min_steps
        for i, g in zip(robots, goals, strict=True):
            path = self._robot_path(i, np.asarray(g, float), robots, active)
            move = self.tl.path(path)
            if not move.points:
                continue
            moves[i] = move
            length = move.length(self.tl.goal[i])
            lag = self._travel_lag(i, np.vstack([self.tl.goal[i][None], move.points]), robots)
            steps = max(steps, self.timing.move_steps(length, lag, [i]))
        if moves:
            self.tl.add(steps, moves, label, self.poses)
            self.tl.hold(self.timing.hold_steps(list(robots)), label + " (hold)", self.poses,
                         checkpoint)

    def _travel_lag(self, i: int, path: np.ndarray, movers: Sequence[int]) -> float:
        """The lag robot i may have on ``path`` (p, 2): ``lag_travel``, less where the
        path passes nearer a part or a waiting robot (a lagging robot cuts corners by
        about its lag): 0.6 of the gap less 0.3, at least ``lag_near``."""
        pts = [path[:1]]
        for a, b in zip(path[:-1], path[1:], strict=True):
            t = np.linspace(0.0, 1.0, max(2, int(np.hypot(*(b - a)) / 0.25) + 1))[1:]
            pts.append(a + t[:, None] * (b - a))
        samples = np.vstack(pts)
        # the ends are where the robot waits or engages: near parts by design
        keep = (np.hypot(*(samples - path[0]).T) > 0.5) & \
            (np.hypot(*(samples - path[-1]).T) > 1.0)
        samples = samples[keep]
        if not len(samples):
            return self.s.lag_travel
        gap = math.inf
        for j in range(self.k):
            poly = self.parts[j].shape.world(self.poses[j])
            gap = min(gap, float(points_to_polygon(samples, poly).min()) - self.r)
        others = [m for m in range(self.n) if m not in movers]
        if others:
            d = np.hypot(*(samples[:, None, :] - self.tl.goal[others][None]).transpose(2, 0, 1))
            gap = min(gap, float(d.min()) - 2 * self.r)
        # round a corner a robot lagging by L cuts in by up to about L: keep a margin
        return float(np.clip(0.6 * (gap - 0.3), self.s.lag_near, self.s.lag_travel))

    def straight(self, robots: Sequence[int], goals: Sequence[np.ndarray], lag: float,
                 label: str, hold_taus: float | None = None,
                 meta: dict[str, Any] | None = None) -> None:
        """Move ``robots`` straight to ``goals`` together (one speed), then hold."""
        moves = {}
        length = 0.0
        for i, g in zip(robots, goals, strict=True):
            move = self.tl.path(np.asarray(g, float)[None])
            moves[i] = move
            length = max(length, move.length(self.tl.goal[i]))
        steps = self.timing.move_steps(length, lag, list(robots))
        self.tl.add(steps, moves, label, self.poses, meta)
        self.tl.hold(self.timing.hold_steps(list(robots), hold_taus), label + " (hold)",
                     self.poses)

    def contacts_world(self, k: int, contacts: Sequence[Contact], gap: float = 0.0
                       ) -> list[np.ndarray]:
        """Robot centres (world) of ``contacts`` of part k at its current pose, ``gap``
        back from touching."""
        pose = self.poses[k]
        return [rotate(c.standoff(gap), pose[2]) + pose[:2] for c in contacts]

    def assign(self, team: Sequence[int], points: Sequence[np.ndarray]) -> list[int]:
        """Which robot of ``team`` takes which point: the pairing of least total distance."""
        team = list(team)
        if len(team) != len(points):
            return team[: len(points)]
        if len(team) == 2:
            d = [[float(np.hypot(*(self.tl.goal[i] - q))) for q in points] for i in team]
            if d[0][0] + d[1][1] <= d[0][1] + d[1][0]:
                return team
            return [team[1], team[0]]
        return team

    def grasp(self, k: int, team: Sequence[int], contacts: Sequence[Contact],
              label: str) -> list[int]:
        """Team walks to the standoffs of ``contacts`` and engages; returns who took which."""
        far = self.contacts_world(k, contacts, self.s.approach)
        robots = self.assign(team, far)
        self.travel(robots, far, k, f"approach part {k}: {label}")
        stand = self.contacts_world(k, contacts, self.s.standoff)
        anchors = _anchors(k, robots, contacts)
        self.straight(robots, stand, self.s.lag_near, f"near part {k}: {label}",
                      meta={"kind": "near", "anchors": anchors, "standoff": self.s.standoff})
        touch = self.contacts_world(k, contacts)
        self.straight(robots, touch, self.s.lag_engage, f"engage part {k}: {label}",
                      meta={"kind": "engage", "anchors": anchors, "standoff": 0.0})
        return robots

    def back_off(self, k: int, robots: Sequence[int], contacts: Sequence[Contact],
                 label: str) -> None:
        """Robots step back from their contacts of part k (at its current pose) as far as
        a travel starts from (``approach``), slowly (the way to go round is not free)."""
        stand = self.contacts_world(k, contacts, self.s.approach)
        self.straight(robots, stand, self.s.lag_near, f"back off part {k}: {label}", 1.0,
                      meta={"kind": "back_off", "anchors": _anchors(k, robots, contacts),
                            "standoff": self.s.approach})

    # -- turning ----------------------------------------------------------------------------

    def turn(self, k: int, team: Sequence[int], angle: float) -> None:
        """Turn part k in place about its pivot by ``angle`` [rad] with a couple."""
        shape = self.parts[k].shape
        contacts = shape.turn_contacts(angle, self.r)
        if len(contacts) < 2:
            return
        robots = self.grasp(k, team, contacts, "turn")
        centre = shape.pivot_world(self.poses[k])
        moves = {}
        length = 0.0
        for i in robots:
            moves[i] = self.tl.arc(centre, self.tl.goal[i], angle)
            length = max(length, moves[i].length(self.tl.goal[i]))
        steps = self.timing.move_steps(length, self.s.lag_turn, list(robots))
        before = tuple(float(v) for v in self.poses[k])
        self.poses[k] = shape.pose_at(centre, self.poses[k][2] + angle)
        self.tl.add(steps, moves, f"turn part {k} by {math.degrees(angle):.1f} deg", self.poses,
                    {"kind": "push", "anchors": _anchors(k, robots, contacts),
                     "routes": {k: (before, tuple(float(v) for v in self.poses[k]))}})
        self.tl.hold(self.timing.hold_steps(list(robots)), f"turn part {k} (hold)", self.poses,
                     ("turn", k))
        self.back_off(k, robots, contacts, "turn")

    def turn_is_free(self, k: int, pivot: np.ndarray) -> bool:
        """Whether part k can turn about ``pivot`` (world) with its robots round it."""
        shape = self.parts[k].shape
        reach = shape.radius + 2 * self.r + self.s.robot_clearance
        disc = disc_polygon(pivot, reach, 24)
        x0, y0, x1, y1 = self.p.box
        if not (x0 < pivot[0] - reach and pivot[0] + reach < x1
                and y0 < pivot[1] - reach and pivot[1] + reach < y1):
            return False
        return not any(overlap(disc, self._part_world(j, 0.0)) for j in range(self.k) if j != k)

    # -- pushing ----------------------------------------------------------------------------

    def part_obstacles(self, k: int, team: Sequence[int], scale: float = 1.0
                       ) -> tuple[list[np.ndarray], Rect]:
        """Configuration-space obstacles of part k's pivot, and its free box."""
        shape = self.parts[k].shape
        s = self.s
        # the part may turn on the way: its footprint is the disc it sweeps
        body = disc_polygon((0.0, 0.0), shape.radius, 16)
        half = 0.5 * s.part_gap * scale
        body_grown = grow(body, half)
        obstacles = []
        for j in range(self.k):
            if j != k:
                obstacles.append(minkowski_difference(self._part_world(j, half), body_grown))
        for i in range(self.n):
            if i not in team:
                robot = disc_polygon(self.tl.goal[i], self.r + half, 8)
                obstacles.append(minkowski_difference(robot, body_grown))
        x0, y0, x1, y1 = self.p.box
        lo, hi = body.min(axis=0), body.max(axis=0)
        w = s.wall_gap * scale
        rect = (x0 - lo[0] + w, y0 - lo[1] + w, x1 - hi[0] - w, y1 - hi[1] - w)
        return obstacles, rect

    def part_path(self, k: int, goal_pivot: np.ndarray, team: Sequence[int],
                  via: np.ndarray | None = None) -> np.ndarray:
        """A collision-free path (p, 2) for part k's pivot to ``goal_pivot`` at its current
        angle, through ``via`` if that leaves a straight last leg; the start first."""
        shape = self.parts[k].shape
        start = shape.pivot_world(self.poses[k])
        for scale in (1.0, 0.6, 0.3):
            obstacles, rect = self.part_obstacles(k, team, scale)
            if via is not None:
                first = shortest_path(start, via, obstacles, rect)
                if first is not None and not segment_blocked(
                        via[None], goal_pivot[None], obstacles)[0]:
                    return np.vstack([first, goal_pivot[None]])
            path = shortest_path(start, goal_pivot, obstacles, rect)
            if path is not None:
                return path
        return np.array([start, goal_pivot])

    def push_angle(self, k: int, direction: np.ndarray, length: float) -> float:
        """The angle to give part k before pushing it ``length`` along the world
        ``direction``: its current angle if that push is square enough
        (:meth:`PartShape.push_quality` at most ``push_square_deg``, and on a corner if
        the push is longer than ``face_push_max``), else the nearest angle of the
        squarest such push [rad]."""
        shape = self.parts[k].shape
        now = float(self.poses[k][2])
        faces_ok = length <= self.s.face_push_max
        d_part = rotate(direction, -now)
        q = shape.push_quality(d_part, self.r, reach=self.s.push_reach)
        if not faces_ok and shape.push_on_face(d_part, self.r, reach=self.s.push_reach):
            q += 100.0
        if q <= self.s.push_square_deg:
            return now
        # turning the part by delta turns the push by -delta in its frame
        table = shape.quality_table(self.r, self.s.push_reach, faces_ok)
        base = math.degrees(math.atan2(d_part[1], d_part[0]))
        half = 180.0 / shape.symmetry
        best = min((round(float(table[int(round(base - deg)) % 360]) / 5.0), abs(deg), deg)
                   for deg in np.arange(-half, half + 1e-9, 1.0).tolist())
        return now + math.radians(best[2])

    def transport(self, k: int, team: Sequence[int], goal: np.ndarray, label: str) -> None:
        """Push part k to the pivot ``goal`` along a collision-free path, turning it
        before each leg (where it is free to turn) so that the leg pushes it squarely."""
        shape = self.parts[k].shape
        path = self.part_path(k, goal, team)
        for leg in _split_legs(path, self.s.regrasp_deg):
            length = float(np.hypot(*np.diff(leg, axis=0).T).sum())
            angle = self.push_angle(k, _unit(leg[-1] - leg[0]), length)
            delta = _wrap(angle - float(self.poses[k][2]))
            if abs(math.degrees(delta)) > self.s.turn_min_deg and self.turn_is_free(
                    k, shape.pivot_world(self.poses[k])):
                self.turn(k, team, delta)
            self.push_along(k, team, leg, label)

    def push_along(self, k: int, team: Sequence[int], path: np.ndarray, label: str
                   ) -> tuple[list[int], tuple[Contact, ...]]:
        """Push part k along the pivot ``path`` (p, 2) without turning it, re-grasping
        where the path turns by more than ``regrasp_deg``. Returns the last grasp."""
        legs = _split_legs(path, self.s.regrasp_deg)
        shape = self.parts[k].shape
        robots: list[int] = list(team)
        contacts: tuple[Contact, ...] = ()
        for leg in legs:
            d_world = _unit(leg[-1] - leg[0])
            d_part = rotate(d_world, -self.poses[k][2])
            contacts = shape.push_contacts(d_part, self.r, count=len(team),
                                           reach=self.s.push_reach)
            robots = self.grasp(k, team, contacts, label)
            pivot0 = shape.pivot_world(self.poses[k])
            angle0 = float(self.poses[k][2])
            moves = {}
            for i, c in zip(robots, self.contacts_world(k, contacts), strict=True):
                moves[i] = self.tl.path(leg[1:] + (c - pivot0))
            length = float(np.hypot(*np.diff(leg, axis=0).T).sum())
            steps = self.timing.move_steps(length, self.s.lag_push, robots)
            # pushed on a corner, the part turns until the push bisects it
            turn = math.radians(shape.push_alignment(d_part, self.r, count=len(team),
                                                     reach=self.s.push_reach))
            self.poses[k] = shape.pose_at(leg[-1], self.poses[k][2] + turn)
            route = tuple(tuple(float(v) for v in shape.pose_at(point, angle0))
                          for point in leg[:-1]) + (tuple(float(v) for v in self.poses[k]),)
            self.tl.add(steps, moves, f"push part {k}: {label}", self.poses,
                        {"kind": "push", "anchors": _anchors(k, robots, contacts),
                         "routes": {k: route}})
            self.tl.hold(self.timing.hold_steps(robots), f"push part {k} (hold)", self.poses)
            self.back_off(k, robots, contacts, label)
        return robots, contacts


def _anchors(k: int, robots: Sequence[int], contacts: Sequence[Contact]
             ) -> dict[int, tuple[int, tuple[float, float]]]:
    """Robot -> (part, its contact point in the part's frame)."""
    return {int(i): (int(k), (float(c.point[0]), float(c.point[1])))
            for i, c in zip(robots, contacts, strict=True)}


def _split_legs(path: np.ndarray, regrasp_deg: float) -> list[np.ndarray]:
    """``path`` (p, 2) cut where it turns by more than ``regrasp_deg``."""
    legs: list[list[np.ndarray]] = [[path[0]]]
    for j in range(1, len(path)):
        if j >= 2 and len(legs[-1]) >= 2:
            prev = path[j - 1] - path[j - 2]
            here = path[j] - path[j - 1]
            if _angle_between(prev, here) > regrasp_deg:
                legs.append([path[j - 1]])
        legs[-1].append(path[j])
    return [np.array(leg) for leg in legs if len(leg) >= 2
            and float(np.hypot(*(leg[-1] - leg[0]))) > 1e-6]


# -- the plan as a whole --------------------------------------------------------------------


def _targets(parts: Sequence[Part]) -> np.ndarray:
    """Target poses with each angle taken modulo the part's symmetry nearest its start."""
    out = []
    for part in parts:
        shape = part.shape
        if part.target is None:
            out.append(np.asarray(part.start, dtype=float))
            continue
        angle = shape.nearest_angle(float(part.target[2]), float(part.start[2]))
        pivot = shape.pivot_world(np.asarray(part.target, float))
        out.append(shape.pose_at(pivot, angle))
    return np.array(out).reshape(-1, 3)


def _moving(parts: Sequence[Part]) -> list[int]:
    """The parts with a target (the others stay where they are)."""
    return [j for j, p in enumerate(parts) if p.target is not None]


def _docking(parts: Sequence[Part], targets: np.ndarray, radius: float, settings: Settings
             ) -> np.ndarray:
    """Each part's docking direction (k, 2): out of its group along a free sweep.

    The candidates are all directions, every degree: those along whose reverse the part,
    at its target angle, is pushed most squarely first (:meth:`PartShape.quality_table`,
    in 5-degree steps of quality), and among those the nearest to the line from the
    group's centre through the part's target; the first whose sweep hits no other part of
    the group is taken.
    """
    k = len(parts)
    pivots = np.array([p.shape.pivot_world(t) for p, t in zip(parts, targets, strict=True)])
    polys = [p.shape.world(t) for p, t in zip(parts, targets, strict=True)]
    groups = [p.group for p in parts]
    out = np.zeros((k, 2))
    moving = _moving(parts)
    for j in moving:
        mates = [m for m in moving if groups[m] == groups[j]]
        centre = pivots[mates].mean(axis=0)
        base = pivots[j] - centre
        base_deg = math.degrees(math.atan2(base[1], base[0])) if math.hypot(*base) > 1e-6 \
            else 90.0
        table = parts[j].shape.quality_table(radius, settings.push_reach, faces=True)
        angle = math.degrees(float(targets[j, 2]))
        candidates = []
        for deg in range(360):
            push = (deg + 180.0 - angle) % 360.0  # the push, -dock, in the part's frame
            quality = round(float(table[int(round(push)) % 360]) / 5.0)
            off = abs((deg - base_deg + 180.0) % 360.0 - 180.0)
            candidates.append((quality, round(off, 6), deg))
        candidates.sort()
        reach = 2.0 * parts[j].shape.radius + 1.0
        chosen = None
        for _, _, deg in candidates:
            d = np.array([math.cos(math.radians(deg)), math.sin(math.radians(deg))])
            hull = convex_hull(np.vstack([polys[j], polys[j] + reach * d]))
            if not any(overlap(hull, polys[m]) for m in mates if m != j):
                chosen = d
                break
        if chosen is None:
            raise ScenarioError(f"part {j} cannot be taken out of its target assembly along "
                                "any straight line: the planner cannot put it in")
        out[j] = chosen
    return out


def _staging(parts: Sequence[Part], targets: np.ndarray, dock: np.ndarray, box: Rect,
             settings: Settings, radius: float) -> np.ndarray:
    """Staging poses (k, 3): targets moved out along ``dock`` by a distance per group."""
    moving = _moving(parts)
    groups = sorted({parts[m].group for m in moving})
    staging = targets.copy()
    for g in groups:
        mates = [m for m in moving if parts[m].group == g]
        dist = settings.stage_min
        for _ in range(200):
            poses = targets.copy()
            for m in mates:
                poses[m, :2] = targets[m, :2] + dist * dock[m]
            polys = {m: parts[m].shape.world(poses[m]) for m in mates}
            apart = all(polygon_gap(polys[a], polys[b]) >= settings.stage_gap
                        for a in mates for b in mates if a < b)
            if apart:
                break
            dist += 0.25
        for m in mates:
            staging[m, :2] = targets[m, :2] + dist * dock[m]
    x0, y0, x1, y1 = box
    for m in moving:
        poly = parts[m].shape.world(staging[m])
        room = settings.standoff + 2 * radius
        if (poly[:, 0].min() < x0 + room or poly[:, 0].max() > x1 - room
                or poly[:, 1].min() < y0 + room or poly[:, 1].max() > y1 - room):
            raise ScenarioError(f"part {m}'s staging place (its target moved out by the "
                                "docking distance) leaves the box; move the target inward")
    return staging


def _teams(problem: Problem) -> list[tuple[int, ...]]:
    """Robots paired by eps (similar eps lag alike), pairs matched to parts by distance."""
    from scipy.optimize import linear_sum_assignment

    moving = _moving(problem.parts)
    k = len(problem.parts)
    n = len(problem.eps)
    if n < 2 * len(moving):
        raise ScenarioError(f"the planner needs two robots per part: {len(moving)} parts to "
                            f"move, {n} robots")
    order = np.argsort(np.asarray(problem.eps, float), kind="stable")
    pairs = [tuple(int(i) for i in order[2 * j: 2 * j + 2]) for j in range(n // 2)]
    robots = np.asarray(problem.robots, float)[:, :2]
    starts = np.array([problem.parts[j].shape.pivot_world(np.asarray(problem.parts[j].start,
                                                                     float))
                       for j in moving]).reshape(-1, 2)
    cost = np.array([[float(np.hypot(*(robots[list(pair)].mean(axis=0) - s))) for s in starts]
                     for pair in pairs]).reshape(len(pairs), len(moving))
    rows, cols = linear_sum_assignment(cost)
    teams: list[tuple[int, ...]] = [()] * k
    for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
        teams[moving[c]] = tuple(sorted(pairs[r]))
    return teams


def _order(planner: _Planner, staging: np.ndarray, dock: np.ndarray,
           skip: Sequence[int] = ()) -> list[int]:
    """Stage parts so that none is in the way of one that comes later (greedy).

    Each part comes in from its start, past a point outside its staging pose, along its
    docking direction (parts in ``skip`` are staged already and left out). A part is
    staged early when its staged footprint (grown by the
    other part's radius and the gap) lies across fewer of the others' ways in; ties go
    to the nearer part.
    """
    parts = planner.parts
    s = planner.s
    left = [j for j in _moving(parts) if j not in skip]
    order: list[int] = []
    ways = {}
    for j in left:
        start = parts[j].shape.pivot_world(planner.poses[j])
        goal = parts[j].shape.pivot_world(staging[j])
        ways[j] = np.array([start, goal + (s.stage_min + 2.0) * dock[j], goal])
    while left:
        scored = []
        for j in left:
            blocks = 0
            for m in left:
                if m == j:
                    continue
                staged = grow(parts[j].shape.world(staging[j]),
                              parts[m].shape.radius + s.part_gap)
                if segment_blocked(ways[m][:-1], ways[m][1:], [staged]).any():
                    blocks += 1
                if point_in_polygon(ways[m][0], staged):
                    blocks += 10
            distance = float(np.hypot(*np.diff(ways[j], axis=0).T).sum())
            scored.append((blocks, distance, j))
        scored.sort()
        j = scored[0][2]
        order.append(j)
        left.remove(j)
    return order


def plan_assembly(problem: Problem) -> Plan:
    """Plan the assembly of ``problem``: see the module docstring.

    Raises
    ------
    ScenarioError : no plan of this kind exists (too few robots, a target that cannot be
        docked, a staging place outside the box).
    """
    planner = _Planner(problem)
    s = problem.settings
    targets = _targets(problem.parts)
    dock = _docking(problem.parts, targets, planner.r, s)
    staging = _staging(problem.parts, targets, dock, problem.box, s, planner.r)
    teams = list(problem.teams) if problem.teams is not None else _teams(problem)
    staged = _staged(problem.parts, planner.poses, staging, s)
    # staged parts stay (obstacles for the others); their teams go behind them first
    order = staged + _order(planner, staging, dock, skip=staged)
    waiting: dict[int, tuple[list[int], tuple[Contact, ...]]] = {}
    for k in order:
        team = teams[k]
        shape = problem.parts[k].shape
        goal_pivot = shape.pivot_world(staging[k])
        if k not in staged:
            outside = _turn_place(planner, k, goal_pivot, dock[k])
            here = shape.pivot_world(planner.poses[k])
            # a part re-planned near its turning place (it turned askew) turns where it is
            if float(np.hypot(*(outside - here))) > s.stray_tol:
                planner.transport(k, team, outside, "to staging")
            delta = _wrap(float(targets[k, 2] - planner.poses[k, 2]))
            if abs(math.degrees(delta)) > s.turn_min_deg:
                planner.turn(k, team, delta)
            final = np.array([shape.pivot_world(planner.poses[k]), goal_pivot])
            planner.push_along(k, team, final, "in to staging")
        # the team waits behind the staged part, ready for the settling push
        settle = shape.push_contacts(rotate(-dock[k], -planner.poses[k, 2]), planner.r,
                                     count=len(team), reach=s.push_reach)
        stand = planner.contacts_world(k, settle, s.wait_standoff)
        chosen = planner.assign(team, stand)
        planner.travel(chosen, stand, k, f"wait behind part {k}", ("staged", k))
        waiting[k] = (chosen, settle)
    _settle(planner, waiting, targets, dock)
    return Plan(start=planner.tl.start, phases=tuple(planner.tl.phases), order=tuple(order),
                teams=tuple(teams), targets=targets, staging=staging, staged=tuple(staged))


def pose_error(shape: PartShape, pose: np.ndarray, reference: np.ndarray) -> tuple[float, float]:
    """How far ``pose`` is from ``reference``: position [length] and angle modulo the
    part's symmetry [deg]."""
    period = 2.0 * math.pi / shape.symmetry
    turn = float(wrap(float(pose[2]) - float(reference[2]), period))
    return float(np.hypot(*(np.asarray(pose[:2], float) - np.asarray(reference[:2], float)))), \
        abs(math.degrees(turn))


def _staged(parts: Sequence[Part], poses: np.ndarray, staging: np.ndarray, s: Settings
            ) -> list[int]:
    """The parts with a target that are at their staging poses already (within
    ``staged_tol`` and ``staged_deg``), in part order."""
    out = []
    for j in _moving(parts):
        off, turn = pose_error(parts[j].shape, poses[j], staging[j])
        if off <= s.staged_tol and turn <= s.staged_deg:
            out.append(j)
    return out


def _turn_place(planner: _Planner, k: int, goal_pivot: np.ndarray, dock: np.ndarray
                ) -> np.ndarray:
    """Where part k turns to its target angle before its last, straight push in to its
    staging place: out along the docking direction, as near as it is free to turn."""
    first = planner.s.stage_min + 2.0
    for extra in np.arange(0.0, 30.0, 0.5).tolist():
        point = goal_pivot + (first + extra) * dock
        if planner.turn_is_free(k, point):
            return point
    return goal_pivot + first * dock


def _settle(planner: _Planner, waiting: dict[int, tuple[list[int], tuple[Contact, ...]]],
            targets: np.ndarray, dock: np.ndarray) -> None:
    """All teams engage, push their parts in past the targets, hold, and back off."""
    s = planner.s
    robots: list[int] = []
    touch: list[np.ndarray] = []
    anchors: dict[int, tuple[int, tuple[float, float]]] = {}
    for k, (team, contacts) in sorted(waiting.items()):
        robots += team
        touch += planner.contacts_world(k, contacts)
        anchors.update(_anchors(k, team, contacts))
    planner.straight(robots, touch, s.lag_engage, "engage all parts",
                     meta={"kind": "engage", "anchors": anchors, "standoff": 0.0})
    moves = {}
    length = 0.0
    ends: dict[int, np.ndarray] = {}
    for k, (team, _contacts) in sorted(waiting.items()):
        shape = planner.parts[k].shape
        now = shape.pivot_world(planner.poses[k])
        # press parts together; a part alone would only be pushed past its target
        alone = sum(1 for m in waiting if planner.parts[m].group == planner.parts[k].group) == 1
        press = 0.0 if alone else s.overpress
        aim = shape.pivot_world(targets[k]) - press * dock[k]
        shift = aim - now
        for i in team:
            moves[i] = planner.tl.path((planner.tl.goal[i] + shift)[None])
            ends[i] = planner.tl.goal[i] + shift
        length = max(length, float(np.hypot(*shift)))
        planner.poses[k] = targets[k]
    steps = planner.timing.move_steps(length, s.lag_settle, robots)
    planner.tl.add(steps, moves, "push all parts into place", planner.poses,
                   {"kind": "settle", "anchors": anchors})
    planner.tl.hold(planner.timing.hold_steps(robots, s.settle_taus), "settle", planner.poses)
    back = []
    for k, (team, _) in sorted(waiting.items()):
        alone = sum(1 for m in waiting if planner.parts[m].group == planner.parts[k].group) == 1
        press = 0.0 if alone else s.overpress
        for i in team:
            back.append(ends[i] + (s.release + press) * dock[k])
    planner.straight(robots, back, s.lag_engage, "release", 2.0,
                     meta={"kind": "release", "anchors": anchors, "standoff": s.release})
