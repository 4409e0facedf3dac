"""A plan under construction: phases of per-robot goal segments, built one phase at a time.

The planner appends phases; each phase lasts a whole number of control steps and gives
every robot one segment: a polyline (absolute vertices, traced at constant speed from
where the robot's goal is), an arc, or a hold. The timeline keeps each robot's goal
position at the end of the last phase, so the next phase starts from it.

Numbers are rounded to :data:`DIGITS` decimals as they are stored, so a plan written to
TOML and read back is the very plan the planner made (same floats, same run).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["DIGITS", "ArcMove", "Hold", "PathMove", "PlannedPhase", "Timeline"]

#: Decimals kept of every coordinate [length] and angle [deg] of a plan.
DIGITS = 4


def _r(value: float) -> float:
    out = round(float(value), DIGITS)
    return 0.0 if out == 0.0 else out  # no "-0.0" in a written plan


@dataclass(frozen=True)
class Hold:
    """The goal stays where it is."""


@dataclass(frozen=True)
class PathMove:
    """Constant speed through ``points`` ((p, 2), absolute) from the current goal."""

    points: tuple[tuple[float, float], ...]

    def length(self, start: np.ndarray) -> float:
        path = np.vstack([start[None], np.array(self.points)])
        return float(np.hypot(*np.diff(path, axis=0).T).sum())

    @property
    def end(self) -> np.ndarray:
        return np.array(self.points[-1], dtype=float)


@dataclass(frozen=True)
class ArcMove:
    """An arc about the absolute ``centre``: ``radius``, from ``start_deg`` by ``sweep_deg``.

    Written as the scenario's ``arc`` segment, whose centre is relative to the start.
    """

    centre: tuple[float, float]
    radius: float
    start_deg: float
    sweep_deg: float

    def length(self, start: np.ndarray) -> float:
        return abs(math.radians(self.sweep_deg)) * self.radius

    @property
    def end(self) -> np.ndarray:
        a = math.radians(self.start_deg + self.sweep_deg)
        return np.array([self.centre[0] + self.radius * math.cos(a),
                         self.centre[1] + self.radius * math.sin(a)])


Move = Hold | PathMove | ArcMove


@dataclass(frozen=True)
class PlannedPhase:
    """One phase: ``steps`` control steps, ``moves[i]`` for robot i, a label, the
    planned part poses at its end ((k, 3)), and what it does as data (``meta``):

    - ``kind``: ``travel``, ``hold``, ``near``, ``engage``, ``back_off``, ``push``,
      ``settle`` or ``release``;
    - ``anchors``: robot -> (part, (u, v)): the robot's contact point in the part's frame
      (the robots that work on parts in this phase);
    - ``standoff``: how far out from its contact each anchored robot stands [length];
    - ``routes``: part -> ((x, y, angle), ...): the poses a push takes the part through,
      from where it starts;
    - ``checkpoint``, ``part``: on a hold where a closed-loop run checks the parts
      (:meth:`Timeline.hold`).
    """

    steps: int
    moves: tuple[Move, ...]
    label: str
    parts: np.ndarray = field(repr=False)
    meta: Mapping[str, Any] = field(default_factory=dict, repr=False, compare=False)


class Timeline:
    """Phases appended in order, and every robot's goal at the end of the last one.

    Parameters
    ----------
    start : (n, 2) goals at step 0 (the robots' start positions) [length].
    """

    def __init__(self, start: np.ndarray) -> None:
        self.start = np.round(np.asarray(start, dtype=float), DIGITS)
        self.goal = self.start.copy()
        self.phases: list[PlannedPhase] = []

    @property
    def n(self) -> int:
        return len(self.goal)

    @property
    def steps(self) -> int:
        """Control steps of all phases so far."""
        return sum(p.steps for p in self.phases)

    def path(self, points: np.ndarray) -> PathMove:
        """A polyline move through ``points`` (p, 2), rounded; repeated points dropped."""
        kept: list[tuple[float, float]] = []
        for x, y in np.asarray(points, dtype=float).reshape(-1, 2):
            p = (_r(x), _r(y))
            if not kept or p != kept[-1]:
                kept.append(p)
        return PathMove(tuple(kept))

    def arc(self, centre: np.ndarray, start: np.ndarray, sweep: float) -> ArcMove:
        """An arc about ``centre`` from the point ``start`` by ``sweep`` [rad]."""
        rel = np.asarray(start, float) - np.asarray(centre, float)
        return ArcMove((_r(centre[0]), _r(centre[1])), _r(math.hypot(rel[0], rel[1])),
                       _r(math.degrees(math.atan2(rel[1], rel[0]))), _r(math.degrees(sweep)))

    def add(self, steps: int, moves: Mapping[int, Move], label: str, parts: np.ndarray,
            meta: Mapping[str, Any] | None = None) -> None:
        """Append a phase of ``steps`` control steps; robots not in ``moves`` hold."""
        chosen = tuple(moves.get(i, Hold()) for i in range(self.n))
        for i, move in enumerate(chosen):
            if isinstance(move, PathMove | ArcMove):
                self.goal[i] = move.end
        self.phases.append(PlannedPhase(int(steps), chosen, label, np.array(parts, float),
                                        dict(meta or {"kind": "travel"})))

    def hold(self, steps: int, label: str, parts: np.ndarray,
             checkpoint: tuple[str, int] | None = None) -> None:
        """Append a phase in which every goal stays; ``checkpoint`` ``(what, part)``
        marks it as one where a closed-loop run checks the parts (``planning.closed``):
        ``"turn"``, part just turned in place, or ``"staged"``, part staged."""
        meta: dict[str, Any] = {"kind": "hold"}
        if checkpoint is not None:
            meta["checkpoint"], meta["part"] = checkpoint
        self.add(steps, {}, label, parts, meta)
