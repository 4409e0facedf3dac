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
"""

from __future__ import annotations

from dataclasses import dataclass

from .limits import MAX_GOAL_STEPS, MAX_POLYLINE
from .schema import ScenarioError, bound

__all__ = ["ArcSpec", "GoalPhase", "GoalSegment"]


@dataclass(frozen=True)
class ArcSpec:
    """A circular arc; ``centre`` is relative to the segment's start point [length, deg]."""

    centre: tuple[float, float]
    radius: float = bound(gt=0.0)
    start_deg: float = 0.0
    sweep_deg: float = 0.0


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

    def __post_init__(self) -> None:
        given = [self.move_to is not None, self.move_by is not None, self.arc is not None,
                 self.hold, bool(self.polyline)]
        if sum(given) != 1:
            raise ScenarioError(
                "a goal segment is exactly one of move_to, move_by, arc, hold = true, polyline"
            )


@dataclass(frozen=True)
class GoalPhase:
    """Control steps up to (not including) ``until``; ``segments[i]`` moves robot i's goal."""

    until: int = bound(min=1, max=MAX_GOAL_STEPS)
    segments: tuple[GoalSegment, ...] = ()
