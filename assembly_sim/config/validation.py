"""Cross-key checks of a scenario: the one place that says which keys work together.

Single keys are checked by their types and bounds (``schema``); this module checks what
only the whole scenario can tell: which engine supports which feature (read from the
engine registry), keys that must agree with each other, and the engine's own check
(``config.checks``, named by the registry). :meth:`Scenario.__post_init__` calls
:func:`check_scenario`, so a scenario that loads is one that runs as written: no key is
silently ignored.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ..core import registry
from ..core.errors import ScenarioError
from .budget import EngineLoad, check_budget

if TYPE_CHECKING:
    from .scenario import Scenario

__all__ = ["EFFECTS", "Effect", "check_effect", "check_scenario", "engine_load",
           "engines_supporting", "features_used"]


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
    if s.start.shape in ("trajectory", "mean"):  # before its points are counted
        raise ScenarioError(f"start.shape = {_text(s.start.shape)} is only allowed for goal "
                            '(a goal-only shape); the start is one of "word", "line", "box", '
                            '"circle", "grid", "point", "points"')
    for key in ("start", "goal"):
        formation = getattr(s, key)
        if formation.shape in ("points", "trajectory") and len(formation.points) != s.robots.count:
            raise ScenarioError(
                f"{key}.points has {len(formation.points)} points; expected robots.count"
                f" = {s.robots.count}"
            )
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


# -- keys that have no effect ------------------------------------------------------------
#
# A key the user set (in the file, by --set or by a sweep's grid) that this scenario never
# reads is bad input, not a silent no-op. Each rule says, for the keys it covers, when they
# count; the first rule whose condition fails is the error. Defaults are never checked.

_SHAPES_USING = {
    "text": ("word",),
    "width": ("word", "line", "box", "grid"),
    "height": ("box", "grid"),
    "radius": ("circle",),
    "angle": ("line",),
    "points": ("points", "trajectory"),
    "center": ("word", "line", "box", "circle", "grid", "point"),
}


@dataclass(frozen=True)
class Effect:
    """When the keys ``keys`` (dotted names; ``"section.*"``: every key of a section) have
    an effect: ``counts(s)`` is true. Otherwise ``why(s)`` says why not and ``fix(s)``
    what would make them count."""

    keys: tuple[str, ...]
    counts: Callable[[Scenario], bool]
    why: Callable[[Scenario], str]
    fix: Callable[[Scenario], str]
    #: the keys ``counts`` reads: a file's key that an override of one of them made dead
    #: is not an error (``--set start.shape=circle`` on a file with ``start.text``)
    decided_by: tuple[str, ...] = ("engine",)


def _engine_is(name: str, has: str) -> Effect:
    """A section read by engine ``name`` alone."""
    return Effect((f"{name}.*",), lambda s: s.engine == name,
                  lambda s: f"engine = {_text(s.engine)} has {has}",
                  lambda s: f"use engine = {_text(name)}")


def _shape_rule(formation: str, key: str) -> Effect:
    shapes = _SHAPES_USING[key]

    def counts(s: Scenario) -> bool:
        f = getattr(s, formation)
        # polar headings measure each robot's angle about the centre, whatever the shape
        return f.shape in shapes or (key == "center" and formation == "start"
                                     and f.headings == "polar")

    return Effect(
        (f"{formation}.{key}",), counts,
        lambda s: f"{formation}.shape = {_text(getattr(s, formation).shape)} has no {key}",
        lambda s: f"use {formation}.shape = " + " or ".join(_text(x) for x in shapes),
        (f"{formation}.shape", f"{formation}.headings"))


def _closed_loop(s: Scenario) -> bool:
    return s.engine == "physics" and (
        s.goal.plan == "closed" or any(phase.closed_loop for phase in s.goal.phases))


#: The one table of which keys count when (README: "keys are never silently ignored").
EFFECTS: tuple[Effect, ...] = (
    _engine_is("physics", "no physics"),
    Effect(("hardware.*",), lambda s: s.engine == registry.HARDWARE_ENGINE,
           lambda s: f"engine = {_text(s.engine)} drives no Segbots",
           lambda s: f"use engine = {_text(registry.HARDWARE_ENGINE)}"),
    _engine_is("continuous", "no continuous-time solver"),
    Effect(("kinematic.*",), lambda s: s.engine == "discrete",
           lambda s: f"engine = {_text(s.engine)} is not the discrete kinematic engine",
           lambda s: 'use engine = "discrete"'),
    Effect(("noise.*",), lambda s: "noise" in registry.engine(s.engine).features,
           lambda s: f"engine = {_text(s.engine)} has no odometry noise",
           lambda s: 'use engine = "discrete"'),
    Effect(("steps", "record.error_samples", "control.turn", "calibration.initial"),
           lambda s: s.engine != "continuous",
           lambda s: 'engine = "continuous" integrates one control law from t = 0 to '
                     "continuous.t_end",
           lambda s: "set continuous.t_end and continuous.samples instead"),
    Effect(("hardware.slip", "hardware.mocap_noise", "hardware.heading_noise"),
           lambda s: s.hardware.emulate,
           lambda s: "hardware.emulate = false drives real robots",
           lambda s: "set hardware.emulate = true", ("engine", "hardware.emulate")),
    Effect(("avoidance.*",), lambda s: bool(s.obstacles),
           lambda s: "there are no [[obstacles]]",
           lambda s: "add [[obstacles]]", ("obstacles",)),
    Effect(("calibration.gain", "calibration.max_distance"), lambda s: s.calibration.enabled,
           lambda s: "calibration.enabled = false",
           lambda s: "set calibration.enabled = true", ("calibration.enabled",)),
    Effect(("supervisor.*",), _closed_loop,
           lambda s: "no goal phase runs closed loop",
           lambda s: 'use engine = "physics" with goal.plan = "closed" or anchored goal '
                     "segments", ("engine", "goal.plan", "goal.phases", "goal.shape")),
    # a plan's checkpoints (planning.closed): anchored goal segments have none
    Effect(("supervisor.turned_tol", "supervisor.turned_angle_tol_deg", "supervisor.part_tol",
            "supervisor.part_angle_tol_deg"),
           lambda s: s.engine == "physics" and s.goal.plan == "closed",
           lambda s: f"goal.plan = {_text(s.goal.plan)} has no plan checkpoints",
           lambda s: 'use goal.plan = "closed"', ("engine", "goal.plan")),
    Effect(("robots.delta",),
           lambda s: s.robots.epsilon is None or (s.engine == "physics"
                                                  and s.physics.wait_factor is None),
           lambda s: "robots.epsilon lists every robot's eps",
           lambda s: "remove robots.epsilon",
           ("robots.epsilon", "engine", "physics.wait_factor")),
    Effect(("start.heading",), lambda s: s.start.headings == "constant",
           lambda s: f"start.headings = {_text(s.start.headings)}",
           lambda s: 'use start.headings = "constant"', ("start.headings",)),
    Effect(("goal.heading", "goal.headings"), lambda s: False,
           lambda s: "goals are positions; headings are for the start",
           lambda s: "set start.heading / start.headings instead", ()),
    *(_shape_rule(formation, key) for formation in ("start", "goal") for key in _SHAPES_USING),
)


def _text(value: Any) -> str:
    """``value`` as TOML writes it (``true``, ``"word"``), for messages."""
    from .tomlwrite import toml_text

    try:
        text = toml_text(value)
    except TypeError:
        text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _covers(rule: Effect, key: str) -> bool:
    return any(key == k or (k.endswith(".*") and key.startswith(k[:-1])) for k in rule.keys)


def _value(s: Scenario, key: str) -> Any:
    value: Any = s
    for part in key.split("."):
        value = getattr(value, part)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return "{...}"
    return value


def _within(key: str, overrides: set[str]) -> bool:
    """Whether an override set ``key``: itself or a table holding it (``--set "noise={...}"``)."""
    return any(key == o or key.startswith(o + ".") for o in overrides)


def check_effect(s: Scenario, given: Iterable[str], overridden: Iterable[str] = ()) -> None:
    """Refuse, in one line, the first key in ``given`` (dotted keys the user set) that has
    no effect on scenario ``s`` (:data:`EFFECTS`).

    ``overridden`` are the keys of ``given`` set by overrides (``--set``, a sweep's grid):
    those are always checked; a key of the file itself is let through when an override
    of a key that decides its rule made it dead, since no option can remove a file's key.
    """
    overrides = set(overridden)
    for key in given:
        for rule in EFFECTS:
            if not _covers(rule, key) or rule.counts(s):
                continue
            if not _within(key, overrides) and any(_within(d, overrides)
                                                   for d in rule.decided_by):
                continue
            value = _value(s, key)
            shown = value if value == "{...}" else _text(value)
            raise ScenarioError(f"{key} = {shown} has no effect: {rule.why(s)}; "
                                f"{rule.fix(s)} or remove the key")
