"""Cross-key checks of a scenario: the one place that says which keys work together.

Single keys are checked by their types and bounds (``schema``); this module checks what
only the whole scenario can tell: which engine supports which feature (read from the
engine registry), keys that must agree with each other, and the engine's own check
(``config.checks``, named by the registry). :meth:`Scenario.__post_init__` calls
:func:`check_scenario`, so a scenario that loads is one that runs as written: no key is
silently ignored.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from ..core import registry
from ..core.errors import ScenarioError
from .budget import EngineLoad, check_budget

if TYPE_CHECKING:
    from .scenario import Scenario

__all__ = ["check_scenario", "engine_load", "engines_supporting", "features_used"]


def engines_supporting(feature: str) -> list[str]:
    """The registry's engines that support ``feature``, sorted."""
    return sorted(name for name, spec in registry.ENGINES.items() if feature in spec.features)


def features_used(s: Scenario) -> list[str]:
    """The features of :data:`core.registry.FEATURES` that scenario ``s`` switches on."""
    used = []
    if any(vars(s.noise).values()):
        used.append("noise")
    if s.control.horizon:
        used.append("control.horizon")
    if s.goal.shape in ("trajectory", "mean"):
        used.append(f"goal.shape = {s.goal.shape!r}")
    if s.obstacles:
        used.append("obstacles")
    if s.calibration.enabled:
        used.append("calibration.enabled")
    if s.robots.turning_radius:
        used.append("robots.turning_radius")
    # Parts as data (config.parts) and goals anchored to parts: only plants with parts.
    if s.parts or s.targets:
        used.append("[[parts]]")
    if any(phase.anchored for phase in s.goal.phases):
        used.append("anchored goal segments")
    return used


def _check_engine(s: Scenario) -> None:
    used = features_used(s)
    spec = registry.engine(s.engine)
    for feature in used:
        if feature not in spec.features:
            allowed = ", ".join(repr(e) for e in engines_supporting(feature))
            instead = spec.instead.get(feature, "")
            raise ScenarioError(
                f"{feature} is not supported by engine {s.engine!r} (only {allowed}){instead}"
            )
    if s.control.horizon:
        # The open-loop plan replaces the feedback policy: nothing that adjusts it applies.
        clashes = [f for f in used if f not in ("control.horizon", "noise")]
        clashes += [f"control.{k}" for k in ("unidirectional", "dispersion")
                    if getattr(s.control, k)]
        if clashes:
            raise ScenarioError(
                f"control.horizon (open-loop least squares) cannot be combined with "
                f"{', '.join(clashes)}: the plan ignores feedback"
            )
        if s.steps < s.control.horizon:
            raise ScenarioError(
                f"steps = {s.steps} is shorter than control.horizon = {s.control.horizon}; "
                "the open-loop sequence would be cut"
            )


def _check_goals(s: Scenario) -> None:
    for key in ("start", "goal"):
        formation = getattr(s, key)
        if formation.shape in ("points", "trajectory") and len(formation.points) != s.robots.count:
            raise ScenarioError(
                f"{key}.points has {len(formation.points)} points; expected robots.count"
                f" = {s.robots.count}"
            )
    if s.start.shape in ("trajectory", "mean"):
        raise ScenarioError(f"start.shape = {s.start.shape!r} is only allowed for goal")
    if s.start.phases:
        raise ScenarioError("start.phases: phases move goals; put them under goal.phases")
    previous = 0
    for p, phase in enumerate(s.goal.phases):
        if len(phase.segments) != s.robots.count:
            raise ScenarioError(
                f"goal.phases[{p}].segments has {len(phase.segments)} entries; expected "
                f"robots.count = {s.robots.count}"
            )
        if phase.until <= previous:
            raise ScenarioError(f"goal.phases[{p}].until = {phase.until} must exceed {previous}")
        previous = phase.until
    if s.start.plan != "none":
        raise ScenarioError("start.plan: the planner plans goals; put it under goal.plan")
    if s.goal.plan != "none":
        if s.engine != "physics":
            raise ScenarioError(f'goal.plan = "{s.goal.plan}" plans how robots push parts: it '
                                'needs engine = "physics"')
        if s.goal.phases:
            raise ScenarioError(f'goal.plan = "{s.goal.plan}" writes the goal phases: remove '
                                'goal.phases, or the plan')
    if s.goal.phases and s.goal.shape != "trajectory":
        raise ScenarioError('goal.phases needs goal.shape = "trajectory"')


def _check_calibration(s: Scenario) -> None:
    c = s.calibration
    if isinstance(c.initial, tuple) and len(c.initial) != s.robots.count:
        raise ScenarioError(f"calibration.initial has {len(c.initial)} values; expected "
                            f"robots.count = {s.robots.count}")
    if not c.enabled:
        return
    reach = c.max_distance if c.max_distance is not None else s.control.saturation
    if not math.isfinite(reach):
        raise ScenarioError("calibration.max_distance is needed when control.saturation = inf")
    if c.gain * s.control.saturation > reach:
        raise ScenarioError(
            f"calibration: gain * control.saturation = {c.gain * s.control.saturation:g} "
            f"exceeds max_distance = {reach:g}; the update would overshoot"
        )


def _check_path(s: Scenario) -> None:
    if s.kinematic.path == "fast":
        registry.fast_path(s)  # a one-line ScenarioError if the fast path cannot serve s


def engine_load(s: Scenario) -> EngineLoad:
    """Run the engine's own check (the registry's ``check``) and return what it adds."""
    check = registry.engine(s.engine).check
    load = registry.resolve(check)(s) if check is not None else None
    return load if isinstance(load, EngineLoad) else EngineLoad()


def check_scenario(s: Scenario) -> None:
    """Raise a one-line :class:`ScenarioError` if the keys of ``s`` do not work together,
    or if the run would exceed the fixed memory and work limits (``config.budget``)."""
    _check_goals(s)
    _check_engine(s)
    _check_calibration(s)
    _check_path(s)
    check_budget(s, engine_load(s))
