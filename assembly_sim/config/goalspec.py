"""Scenario sections that describe goal trajectories as plain data (no ``eval``).

A goal formation with ``shape = "trajectory"`` starts each robot's goal at its entry of
``points`` and runs through ``phases``; the keys mirror :mod:`trajectory`'s segments
(the physics plans), so both engines read the same TOML::

    [goal]
    shape = "trajectory"
    points = [[100.0, 0.0], [0.0, 0.0]]

    [[goal.phases]]
    until = 10000            # control step at which this phase ends
    segments = [
      {arc = {centre = [-100.0, 0.0], radius = 100.0, start_deg = 0.0, sweep_deg = 180.0}},
      {move_to = [100.0, 0.0]},
    ]

A segment is exactly one of ``move_to = [x, y]``, ``move_by = [dx, dy]``, ``hold = true``,
``arc = {...}`` or ``polyline = [[x, y], ...]`` (absolute vertices, traced at constant
speed from where the previous segment ended), optionally with ``start = [x, y]``: the
segment then starts from that absolute point, wherever the goal was before.

Closed loop (physics): a segment may instead be anchored to a part, ``anchor = {part = 2,
point = [-3.3, -1.75], standoff = 1.6}``: the goal is that point of the part's own frame
(pushed ``standoff`` outward from the part's nearest edge), wherever the part is now, so
the phase follows the part. ``push = true`` makes the robot push: its goal leads its
anchor along the part's route, ``routes = [{part = 2, poses = [[x, y, angle], ...]}]`` of
the phase (radians), or towards the part's target. ``settle = true`` on a phase pushes the
parts into their targets re-fitted to where they are (a hexagon closes where its parts
meet). A scenario with anchored segments runs under the supervisor
(``assembly.supervisor``): phases with anchors end when their robots arrive or their parts
finish their routes (``until`` is then the phase's deadline, counted from its start), and
a part off its plan is re-approached, or its phase repeated. Phases without anchors run
for their nominal length (``until`` minus the previous ``until``) from where the goals
are.
"""

from __future__ import annotations

from dataclasses import dataclass

from .limits import MAX_GOAL_STEPS, MAX_POLYLINE
from .schema import ScenarioError, bound

__all__ = ["Anchor", "ArcSpec", "GoalPhase", "GoalSegment", "Route"]


@dataclass(frozen=True)
class ArcSpec:
    """A circular arc; ``centre`` is relative to the segment's start point [length, deg]."""

    centre: tuple[float, float]
    radius: float = bound(gt=0.0)
    start_deg: float = 0.0
    sweep_deg: float = 0.0


@dataclass(frozen=True)
class Anchor:
    """A goal tied to a part: ``point`` [length] in the part's frame, ``standoff`` [length]
    outward from the part's nearest edge; ``push``: lead it along the part's route."""

    part: int = bound(min=0)
    point: tuple[float, float] = (0.0, 0.0)
    standoff: float = bound(0.0, min=0.0)
    push: bool = False

    def __post_init__(self) -> None:
        if self.push and self.standoff:
            raise ScenarioError("a pushing anchor has no standoff (it leans on the part); "
                                "give one or the other")


@dataclass(frozen=True)
class Route:
    """Where a phase pushes a part: ``poses`` ``[[x, y, angle], ...]`` [length, rad], from
    the part's pose when the phase starts through each in turn."""

    part: int = bound(min=0)
    poses: tuple[tuple[float, float, float], ...] = bound(items=MAX_POLYLINE)

    def __post_init__(self) -> None:
        if not self.poses:
            raise ScenarioError("a route needs at least one pose [x, y, angle]")


@dataclass(frozen=True)
class GoalSegment:
    """One robot's path during one phase: exactly one of the keys below."""

    move_to: tuple[float, float] | None = None
    move_by: tuple[float, float] | None = None
    arc: ArcSpec | None = None
    hold: bool = False
    polyline: tuple[tuple[float, float], ...] = bound((), items=MAX_POLYLINE)
    #: start here instead of where the previous phase left the goal (the goal jumps)
    start: tuple[float, float] | None = None
    #: a goal tied to a part (closed loop)
    anchor: Anchor | None = None

    def __post_init__(self) -> None:
        given = [self.move_to is not None, self.move_by is not None, self.arc is not None,
                 self.hold, bool(self.polyline), self.anchor is not None]
        if sum(given) != 1:
            raise ScenarioError(
                "a goal segment is exactly one of move_to, move_by, arc, hold = true, "
                "polyline, anchor"
            )
        if self.anchor is not None and self.start is not None:
            raise ScenarioError("an anchored segment has no start: it follows its part")


@dataclass(frozen=True)
class GoalPhase:
    """Control steps up to (not including) ``until``; ``segments[i]`` moves robot i's goal."""

    until: int = bound(min=1, max=MAX_GOAL_STEPS)
    segments: tuple[GoalSegment, ...] = ()
    #: closed loop: where this phase pushes its parts
    routes: tuple[Route, ...] = ()
    #: closed loop: push the parts into their targets re-fitted to where they are
    settle: bool = False

    def __post_init__(self) -> None:
        parts = [r.part for r in self.routes]
        if len(set(parts)) != len(parts):
            raise ScenarioError(f"routes name part {max(parts, key=parts.count)} twice")

    @property
    def anchored(self) -> bool:
        """Whether any segment follows a part."""
        return any(s.anchor is not None for s in self.segments)

    @property
    def closed_loop(self) -> bool:
        """Whether the phase needs the closed-loop supervisor: it has anchored segments
        (a plan's checked phases, ``assembly.checks.CheckedPhase``, need it too)."""
        return self.anchored
