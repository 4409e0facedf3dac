"""A plan as scenario data: ``[[goal.phases]]`` objects, and the same as TOML text.

:func:`goal_phases` turns a :class:`planner.Plan` into the scenario's own goal phases
(``config.goalspec``), so a planned run and a run of the written plan read the same
segments. :func:`phases_toml` writes them as TOML, one commented ``[[goal.phases]]`` table
per phase; the text depends only on the plan (fixed key order, numbers rounded to
``timeline.DIGITS`` decimals and printed without exponents), so the same scenario gives
the same bytes.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..config.goalspec import ArcSpec, GoalPhase, GoalSegment
from ..config.tomlwrite import toml_text
from .planner import Plan
from .timeline import DIGITS, ArcMove, Hold, PathMove

__all__ = ["goal_phases", "number", "phases_toml", "scenario_toml"]


def _r(value: float) -> float:
    out = round(float(value), DIGITS)
    return 0.0 if out == 0.0 else out


def goal_phases(plan: Plan, per: int) -> tuple[GoalPhase, ...]:
    """The plan's phases as scenario goal phases; ``until`` counts goal steps, ``per`` of
    them per control step (``physics.goal_steps_per_control_step``)."""
    goal = np.array(plan.start, dtype=float)
    out = []
    until = 0
    for phase in plan.phases:
        until += phase.steps * per
        segments = []
        for i, move in enumerate(phase.moves):
            if isinstance(move, PathMove):
                pts = move.points
                if len(pts) == 1:
                    segments.append(GoalSegment(move_to=pts[0]))
                else:
                    segments.append(GoalSegment(polyline=pts))
                goal[i] = pts[-1]
            elif isinstance(move, ArcMove):
                # an arc is relative to its start: given outright, it is the same arc
                # whichever point physics.phase_start starts the phase from
                start = (_r(goal[i, 0]), _r(goal[i, 1]))
                centre = (_r(move.centre[0] - start[0]), _r(move.centre[1] - start[1]))
                segments.append(GoalSegment(arc=ArcSpec(centre, move.radius, move.start_deg,
                                                        move.sweep_deg), start=start))
                goal[i] = move.end
            else:
                assert isinstance(move, Hold)
                segments.append(GoalSegment(hold=True))
        out.append(GoalPhase(until=until, segments=tuple(segments)))
    return tuple(out)


def number(value: float) -> str:
    """A float as TOML without an exponent, at most ``DIGITS`` decimals.

    >>> number(3.0), number(-0.25), number(1.23456789), number(-0.00001)
    ('3.0', '-0.25', '1.2346', '0.0')
    """
    v = _r(value)
    if not math.isfinite(v):
        return "inf" if v > 0 else "-inf"
    text = f"{v:.{DIGITS}f}".rstrip("0")
    return text + "0" if text.endswith(".") else text


def _point(p: Sequence[float]) -> str:
    return f"[{number(p[0])}, {number(p[1])}]"


def _segment(seg: GoalSegment) -> str:
    if seg.hold:
        return "{hold = true}"
    if seg.move_to is not None:
        return "{move_to = " + _point(seg.move_to) + "}"
    if seg.arc is not None:
        a = seg.arc
        start = "" if seg.start is None else ", start = " + _point(seg.start)
        return ("{arc = {centre = " + _point(a.centre) + f", radius = {number(a.radius)}, "
                f"start_deg = {number(a.start_deg)}, sweep_deg = {number(a.sweep_deg)}" + "}"
                + start + "}")
    if seg.anchor is not None:
        anchor = seg.anchor
        extra = ", push = true" if anchor.push else (
            f", standoff = {number(anchor.standoff)}" if anchor.standoff else "")
        return ("{anchor = {part = " + f"{anchor.part}, point = {_point(anchor.point)}{extra}"
                + "}}")
    return "{polyline = [" + ", ".join(_point(p) for p in seg.polyline) + "]}"


def phases_toml(plan: Plan, per: int, labels: bool = True,
                phases: Sequence[GoalPhase] | None = None,
                titles: Sequence[str] | None = None) -> str:
    """The ``[goal]`` table of the plan (shape, points and every phase) as TOML text;
    ``phases`` (with one title each) instead of the plan's own open-loop phases."""
    lines = ['[goal]', 'shape = "trajectory"',
             "points = [" + ", ".join(_point(p) for p in plan.start) + "]", ""]
    if phases is None:
        phases = goal_phases(plan, per)
        step = 0
        titles = []
        for phase in plan.phases:
            titles.append(f"{phase.label}: control steps {step} to {step + phase.steps}")
            step += phase.steps
    assert titles is not None
    for title, spec in zip(titles, phases, strict=True):
        if labels:
            lines.append(f"# {title}")
        lines.append("[[goal.phases]]")
        lines.append(f"until = {spec.until}")
        if spec.settle:
            lines.append("settle = true")
        if spec.routes:
            lines.append("routes = [")
            for route in spec.routes:
                poses = ", ".join("[" + ", ".join(number(v) for v in pose) + "]"
                                  for pose in route.poses)
                lines.append(f"  {{part = {route.part}, poses = [{poses}]}},")
            lines.append("]")
        lines.append("segments = [")
        for seg in spec.segments:
            lines.append(f"  {_segment(seg)},")
        lines.append("]")
        lines.append("")
    return "\n".join(lines)


# -- the whole planned scenario as TOML ---------------------------------------------------


def _is_tables(value: Any) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)


def scenario_toml(table: dict[str, Any], defaults: dict[str, Any], goal: str) -> str:
    """A scenario table as TOML: top-level keys, then each section that differs from
    ``defaults`` (only its differing keys), each list of tables as ``[[name]]`` tables
    (without empty lists), and last ``goal`` (the ``[goal]`` table's TOML text) in place
    of the goal section."""
    lines: list[str] = []
    for key, value in table.items():
        if key == "goal" or isinstance(value, dict) or _is_tables(value):
            continue
        if value == defaults.get(key, object()) and key != "name":
            continue
        lines.append(f"{key} = {toml_text(value)}")
    for key, value in table.items():
        if key == "goal":
            continue
        if isinstance(value, dict):
            base = defaults.get(key, {})
            changed = {k: v for k, v in value.items() if base.get(k, object()) != v}
            if changed:
                lines += ["", f"[{key}]"]
                lines += [f"{k} = {toml_text(v)}" for k, v in changed.items()]
        elif _is_tables(value):
            for entry in value:
                lines += ["", f"[[{key}]]"]
                lines += [f"{k} = {toml_text(v)}" for k, v in entry.items() if v != []]
    lines += ["", goal.rstrip("\n")]
    return "\n".join(lines) + "\n"
