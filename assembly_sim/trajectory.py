"""Phased goal trajectories as data: per-robot segments evaluated over goal steps.

A ``GoalPlan`` starts every robot's goal at ``start`` and runs through phases. Phase p
covers goal steps ``[until_{p-1}, until_p)``; inside it each robot follows one segment,
parametrised by ``s = (j - j0) / (j1 - j0)`` in ``[0, 1)``, starting from the point where
its previous segment ended (its value at ``s = 1``). After the last phase goals hold.

Segments (lengths in scenario units, angles in degrees):

- ``MoveTo(point)``: straight line to an absolute point;
- ``MoveBy(offset)``: straight line by a relative offset;
- ``Arc(centre, radius, start_deg, sweep_deg)``: the point
  ``start + centre + radius (cos a, sin a)`` with ``a = start_deg + s sweep_deg``; the
  centre is relative to the segment's start point, so an arc need not begin at it;
- ``Hold()``: stay.

Goal index per control step (a documented choice, faithful to ``Assemble::Step``): the
original advances the goal index once per *command*, before applying it, and evaluates
the translation at the new index. A control step is a turn and a translation, so control
step k (0-based) steers to goal index ``min(2 (k + 1), steps - 1)``; see ``goal_index``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Arc",
    "GoalPlan",
    "Hold",
    "MoveBy",
    "MoveTo",
    "Phase",
    "Segment",
    "goal_index",
    "plan_from_dict",
    "thesis_assembly_plan",
]


@dataclass(frozen=True)
class MoveTo:
    """Straight line from the segment's start to the absolute ``point`` (x, y)."""

    point: tuple[float, float]

    def at(self, start: np.ndarray, s: np.ndarray) -> np.ndarray:
        return (1.0 - s)[:, None] * start + s[:, None] * np.asarray(self.point, dtype=float)


@dataclass(frozen=True)
class MoveBy:
    """Straight line from the segment's start by the relative ``offset`` (dx, dy)."""

    offset: tuple[float, float]

    def at(self, start: np.ndarray, s: np.ndarray) -> np.ndarray:
        return start + s[:, None] * np.asarray(self.offset, dtype=float)


@dataclass(frozen=True)
class Arc:
    """Circular arc; ``centre`` is relative to the segment's start point [length, deg]."""

    centre: tuple[float, float]
    radius: float
    start_deg: float
    sweep_deg: float

    def at(self, start: np.ndarray, s: np.ndarray) -> np.ndarray:
        a = np.radians(self.start_deg + s * self.sweep_deg)
        c = start + np.asarray(self.centre, dtype=float)
        return c + self.radius * np.stack([np.cos(a), np.sin(a)], axis=-1)


@dataclass(frozen=True)
class Hold:
    """Stay at the segment's start point."""

    def at(self, start: np.ndarray, s: np.ndarray) -> np.ndarray:
        return np.broadcast_to(start, (s.size, 2)).copy()


Segment = MoveTo | MoveBy | Arc | Hold


@dataclass(frozen=True)
class Phase:
    """Goal steps up to (not including) ``until``; ``segments[i]`` drives robot i."""

    until: int
    segments: tuple[Segment, ...]


@dataclass(frozen=True)
class GoalPlan:
    """Goal start points, phases and the total number of goal steps.

    Parameters
    ----------
    start : (n, 2) goals at step 0 [length].
    phases : phases with strictly increasing ``until`` (<= ``steps``).
    steps : total goal steps T.
    """

    start: tuple[tuple[float, float], ...]
    phases: tuple[Phase, ...]
    steps: int

    def __post_init__(self) -> None:
        n = len(self.start)
        previous = 0
        for p, phase in enumerate(self.phases):
            if not previous < phase.until <= self.steps:
                raise ValueError(
                    f"phase {p}: until={phase.until} must be > {previous} and <= steps={self.steps}"
                )
            if len(phase.segments) != n:
                raise ValueError(f"phase {p}: {len(phase.segments)} segments for {n} robots")
            previous = phase.until

    @property
    def n_robots(self) -> int:
        return len(self.start)

    def evaluate(self) -> np.ndarray:
        """All goals, shape (T, n, 2) [length].

        >>> plan = GoalPlan(((0.0, 0.0),), (Phase(4, (MoveBy((4.0, 0.0)),)),), 6)
        >>> plan.evaluate()[:, 0, 0].tolist()
        [0.0, 1.0, 2.0, 3.0, 4.0, 4.0]
        """
        out = np.empty((self.steps, self.n_robots, 2))
        current = np.array(self.start, dtype=float)
        j0 = 0
        for phase in self.phases:
            j1 = phase.until
            s = (np.arange(j0, j1) - j0) / (j1 - j0)
            for i, segment in enumerate(phase.segments):
                out[j0:j1, i] = segment.at(current[i], s)
                current[i] = segment.at(current[i], np.ones(1))[0]
            j0 = j1
        out[j0:] = current
        return out


def goal_index(control_step: int, steps: int, per_control_step: int = 2) -> int:
    """Goal index that control step ``control_step`` (0-based) steers to.

    >>> [goal_index(k, 10) for k in (0, 1, 3, 4, 9)]
    [2, 4, 8, 9, 9]
    """
    return min(per_control_step * (control_step + 1), steps - 1)


# -- the thesis demo -----------------------------------------------------------------------

_OUTER_SWEEP = 180.0 / 2.1  # pi / 2.1 in degrees: outer robots 0 and 5
_PHASE4_INNER = 180.0 / 2.5  # pi / 2.5: robots 1 and 4


def thesis_assembly_plan(n: int = 6) -> GoalPlan:
    """The four phases of ``Assemble``'s constructor over 5000 goal steps.

    1. ``[0, 300)``: from ``(0, 3 + 3 i)`` drive left to ``x = -35``;
    2. ``[300, 800)``: spread beside the parts to ``y = 32 + 6 i + (i // 2) 3``;
    3. ``[800, 3000)``: push right by 25;
    4. ``[3000, 4500)``: robots 0 and 5 swing on radius-18 arcs over pi/2.1, robots 1 and
       4 on radius-12 arcs over pi/2.5 (their centres 18 and 11 above / below the start,
       so robot 1's and 4's arcs start 1 unit off their previous goal, as in the
       original), robots 2 and 3 push on by +8; robots 4 and 5 mirror 0 and 1 in y;
    5. hold until step 5000.

    One deviation: the original starts each phase from the goal at step ``until - 1``
    (``s`` never reaches 1), here from the segment's end point; the two differ by
    35/300 = 0.12 in x at step 299 and by 25/2200 = 0.011 at step 2999.
    """
    if n != 6:
        raise ValueError("the thesis plan is written for 6 robots")
    start = tuple((0.0, 3.0 + 3.0 * i) for i in range(n))
    phase1 = Phase(300, tuple(MoveTo((-35.0, 3.0 + 3.0 * i)) for i in range(n)))
    phase2 = Phase(800, tuple(MoveTo((-35.0, 32.0 + 6.0 * i + (i // 2) * 3.0)) for i in range(n)))
    phase3 = Phase(3000, tuple(MoveBy((25.0, 0.0)) for _ in range(n)))
    phase4 = Phase(
        4500,
        (
            Arc((0.0, 18.0), 18.0, -90.0, _OUTER_SWEEP),
            Arc((0.0, 11.0), 12.0, -90.0, _PHASE4_INNER),
            MoveBy((8.0, 0.0)),
            MoveBy((8.0, 0.0)),
            Arc((0.0, -11.0), 12.0, 90.0, -_PHASE4_INNER),
            Arc((0.0, -18.0), 18.0, 90.0, -_OUTER_SWEEP),
        ),
    )
    return GoalPlan(start, (phase1, phase2, phase3, phase4), 5000)


# -- from plain data (TOML) ----------------------------------------------------------------

_SEGMENT_KEYS = {"move_to", "move_by", "arc", "hold"}
_ARC_KEYS = {"centre", "radius", "start_deg", "sweep_deg"}


def _pair(value: object, where: str) -> tuple[float, float]:
    if not (isinstance(value, Sequence) and len(value) == 2):
        raise ValueError(f"{where}: expected [x, y], got {value!r}")
    return (float(value[0]), float(value[1]))


def _segment_from_dict(data: Mapping[str, object], where: str) -> Segment:
    keys = set(data)
    if len(keys) != 1 or not keys <= _SEGMENT_KEYS:
        raise ValueError(
            f"{where}: a segment is exactly one of {sorted(_SEGMENT_KEYS)}, got {sorted(keys)}"
        )
    (kind,) = keys
    value = data[kind]
    if kind == "move_to":
        return MoveTo(_pair(value, f"{where}.move_to"))
    if kind == "move_by":
        return MoveBy(_pair(value, f"{where}.move_by"))
    if kind == "hold":
        if value is not True:
            raise ValueError(f"{where}.hold must be true")
        return Hold()
    if not isinstance(value, Mapping) or set(value) != _ARC_KEYS:
        raise ValueError(f"{where}.arc needs exactly the keys {sorted(_ARC_KEYS)}")
    return Arc(
        _pair(value["centre"], f"{where}.arc.centre"),
        float(value["radius"]),
        float(value["start_deg"]),
        float(value["sweep_deg"]),
    )


def plan_from_dict(data: Mapping[str, object], where: str = "goals") -> GoalPlan:
    """Build a ``GoalPlan`` from TOML-shaped data.

    Expected keys: ``steps`` (int), ``start`` (n pairs) and ``phases``: a list of tables
    with ``until`` (int) and ``segments``, one inline table per robot, each exactly one of
    ``move_to = [x, y]``, ``move_by = [dx, dy]``, ``hold = true`` or
    ``arc = {centre = [dx, dy], radius = r, start_deg = a, sweep_deg = b}``.
    Unknown keys are errors.
    """
    allowed = {"steps", "start", "phases"}
    unknown = set(data) - allowed
    if unknown:
        raise ValueError(f"{where}: unknown keys {sorted(unknown)} (allowed: {sorted(allowed)})")
    start = tuple(_pair(p, f"{where}.start[{i}]") for i, p in enumerate(data["start"]))  # type: ignore[arg-type]
    phases = []
    for p, phase in enumerate(data.get("phases", ())):  # type: ignore[union-attr]
        extra = set(phase) - {"until", "segments"}
        if extra:
            raise ValueError(f"{where}.phases[{p}]: unknown keys {sorted(extra)}")
        segments = tuple(
            _segment_from_dict(seg, f"{where}.phases[{p}].segments[{i}]")
            for i, seg in enumerate(phase["segments"])
        )
        phases.append(Phase(int(phase["until"]), segments))
    steps = int(data["steps"])  # type: ignore[arg-type]
    if not math.isfinite(steps) or steps < 1:
        raise ValueError(f"{where}.steps must be >= 1")
    return GoalPlan(start, tuple(phases), steps)
