"""Each engine's own scenario checks, named by the engine registry.

They run when a scenario is loaded and import no plant package: loading a scenario never
loads pymunk or pyserial.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING

from ..core import registry
from ..core.errors import ScenarioError
from ..core.wire import FOOT_M, MAX_MAGNITUDE, SCALE, max_distance
from .budget import EngineLoad
from .geometry import (
    WALL_RADIUS,
    check_parts,
    check_robot_starts,
    is_hexagon_diamond,
    part_outline,
)
from .limits import (
    MAX_BODY_STEPS,
    MAX_PHYSICS_STEPS_PER_COMMAND,
    MAX_PHYSICS_STEPS_PER_RUN,
)
from .parts import Part, scenario_parts

if TYPE_CHECKING:
    from .scenario import Scenario

__all__ = ["PhysicsTiming", "check_continuous", "check_discrete", "check_hardware", "check_physics",
           "physics_outlines", "physics_timing"]

#: bytes per pymunk body: the body, its shape, two friction joints and their wrappers
PER_BODY = 4096
#: bytes per robot and continuous solver sample: the solution (3 n floats) and the error
#: arrays made from it (measured ~62)
PER_SOLVER_SAMPLE = 80
#: bytes per robot on the discrete engine's fused kernel (``check_discrete``)
PER_FAST_ROBOT = 128


def check_hardware(s: Scenario) -> None:
    """Raise a one-line :class:`ScenarioError` for a segbot scenario that cannot run."""
    hw, n = s.hardware, s.robots.count
    for key, values, allowed in (
        ("hardware.wheel_diameters_mm", hw.wheel_diameters_mm, (0, n)),
        ("hardware.rigid_bodies", hw.rigid_bodies, (0, n)),
        ("hardware.links", hw.links, (1, n)),
    ):
        if len(values) not in allowed:
            want = " or ".join(str(a) for a in sorted(set(allowed)))
            raise ScenarioError(f"{key} has {len(values)} entries; expected {want} "
                                f"(robots.count = {n})")
    for i, url in enumerate(hw.links):
        if not url.strip():
            raise ScenarioError(f"hardware.links[{i}] is empty; expected a serial port or URL")
    if s.robots.epsilon is not None:
        raise ScenarioError("robots.epsilon is not used by engine 'segbot'; eps come from "
                            "hardware.wheel_diameters_mm / hardware.nominal_diameter_mm")
    # noise.* and control.horizon: the registry's features rule them out for 'segbot'.
    largest = max_distance(hw.unit_m)
    if not s.control.saturation <= largest:
        raise ScenarioError(
            f"control.saturation = {s.control.saturation:g} exceeds the largest distance a "
            f"packet carries, {MAX_MAGNITUDE / SCALE:g} ft = {largest:.4g} units at hardware."
            f"unit_m = {hw.unit_m:g}"
        )
    # An absurd unit_m: the largest translation would round to 0 in every packet.
    largest_ft = s.control.saturation * hw.unit_m / FOOT_M
    if largest_ft * SCALE < 0.5:
        raise ScenarioError(
            f"hardware.unit_m = {hw.unit_m:g}: control.saturation = {s.control.saturation:g} "
            f"units is {largest_ft:.3g} ft, below half the packet's 1/{SCALE} ft resolution; "
            "every translation would round to 0 and no robot would move")
    if s.control.turn > MAX_MAGNITUDE / SCALE:
        raise ScenarioError(f"control.turn = {s.control.turn:g} rad exceeds the largest turn a "
                            f"packet carries, {MAX_MAGNITUDE / SCALE:g} rad")
    # hardware.slip / mocap_noise / heading_noise without emulation: config.validation.EFFECTS


@dataclass(frozen=True)
class PhysicsTiming:
    """How long a physics scenario's commands wait, from its numbers alone (no pymunk).

    A command gives each robot an impulse and waits ``wait_factor |J| / friction`` seconds
    (``physics.plant``): ``J = sqrt(2 |d| c friction m)`` for a translation by d,
    ``L = sqrt(2 |phi| friction I)`` for a turn by phi, with a robot's mass
    ``m = density pi r^2`` and moment ``I = m r^2 / 2``. The translation is the largest a
    policy can command that matters: ``min(control.saturation, the box's diagonal)``.

    Attributes
    ----------
    distance : that translation [length].
    turn_steps, translate_steps : physics steps a turn by ``control.turn`` / that
        translation waits (floats: they may be astronomically large).
    run_steps : at most ``steps x (turn_steps + translate_steps)`` physics steps.
    travel : the fastest robot's first step after that translation's impulse [length]:
        ``eps_max (1 + 3 impulse_noise) J / m dt``.
    """

    distance: float
    turn_steps: float
    translate_steps: float
    run_steps: float
    travel: float


def physics_timing(s: Scenario) -> PhysicsTiming:
    """The :class:`PhysicsTiming` of physics scenario ``s``."""
    p, r = s.physics, s.physics.robot_radius
    x_min, y_min, x_max, y_max = p.box
    distance = min(s.control.saturation, math.hypot(x_max - x_min, y_max - y_min))
    mass = p.robot_density * math.pi * r * r
    moment = mass * r * r / 2
    wait = p.wait_factor_for(s.robots.delta)
    turn = math.sqrt(2 * s.control.turn * p.friction * moment)
    push = math.sqrt(2 * distance * p.translate_gain * p.friction * mass)
    turn_steps = wait * turn / p.friction / p.dt
    translate_steps = wait * push / p.friction / p.dt
    eps = s.robots
    eps_max = max(eps.epsilon) if eps.epsilon is not None else (
        1.0 + eps.delta if eps.count > 1 else 1.0)
    travel = eps_max * (1 + 3 * p.impulse_noise) * push / mass * p.dt
    return PhysicsTiming(distance, turn_steps, translate_steps,
                         s.steps * (turn_steps + translate_steps), travel)


def _physics_keys() -> str:
    return "physics.dt, physics.friction, physics.robot_density, physics.robot_radius"


def physics_outlines(s: Scenario) -> tuple[tuple[Part, ...], list[tuple[tuple[float, float], ...]],
                                            str]:
    """The scenario's parts, their outlines (part frame) and the key that names them."""
    parts = scenario_parts(s)
    key = "parts" if s.parts else "physics.parts"
    outlines = []
    for i, part in enumerate(parts):
        try:
            outlines.append(part_outline(part))
        except ScenarioError as err:
            raise ScenarioError(f"parts[{i}]: {err}") from None
    return parts, outlines, key


def _check_targets(s: Scenario, parts: tuple[Part, ...],
                   outlines: list[tuple[tuple[float, float], ...]]) -> None:
    if s.parts and s.physics.parts is not None:
        raise ScenarioError("physics.parts and [[parts]] both give the parts; physics.parts "
                            "is shorthand for diamonds: keep one")
    k = len(parts)
    grouped: dict[int, int] = {}
    for t, target in enumerate(s.targets):
        for j in target.parts:
            if j >= k:
                raise ScenarioError(f"targets[{t}].parts names part {j}; the scenario has "
                                    f"{k} parts (0..{k - 1})")
            if j in grouped:
                raise ScenarioError(f"targets[{t}].parts: part {j} is already in "
                                    f"targets[{grouped[j]}]")
            if parts[j].target is not None:
                raise ScenarioError(f"targets[{t}].parts: part {j} has its own target "
                                    f"(parts[{j}].target); give one or the other")
            if target.kind == "hexagon" and not is_hexagon_diamond(outlines[j]):
                raise ScenarioError(f'targets[{t}]: kind = "hexagon" takes 60/120-degree '
                                    f'diamonds; part {j} is not one (shape = '
                                    f'{parts[j].shape!r}, size = {list(parts[j].size)})')
            grouped[j] = t
        if target.kind == "hexagon" and len({outlines[j] for j in target.parts}) > 1:
            raise ScenarioError(f'targets[{t}]: kind = "hexagon" takes three equal diamonds; '
                                f"parts {list(target.parts)} differ in size")
    for p, phase in enumerate(s.goal.phases):
        for i, seg in enumerate(phase.segments):
            if seg.anchor is not None and seg.anchor.part >= k:
                raise ScenarioError(f"goal.phases[{p}].segments[{i}].anchor.part = "
                                    f"{seg.anchor.part}; the scenario has {k} parts")
        for r, route in enumerate(phase.routes):
            if route.part >= k:
                raise ScenarioError(f"goal.phases[{p}].routes[{r}].part = {route.part}; the "
                                    f"scenario has {k} parts")
        pushed = {seg.anchor.part for seg in phase.segments
                  if seg.anchor is not None and seg.anchor.push}
        routed = {route.part for route in phase.routes}
        for j in sorted(routed - pushed):
            raise ScenarioError(f"goal.phases[{p}].routes: part {j} has a route but no "
                                "segment pushes it (anchor = {part = ..., push = true})")
        if phase.settle or pushed - routed:
            for j in sorted(pushed - routed if not phase.settle else pushed):
                if parts[j].target is None and j not in grouped:
                    why = "settle = true pushes parts into their targets" if phase.settle \
                        else "it has no route in this phase"
                    raise ScenarioError(f"goal.phases[{p}]: part {j} is pushed but has no "
                                        f"target ({why}); give parts[{j}].target or a "
                                        "[[targets]] group")


def _check_masses(s: Scenario, parts: tuple[Part, ...],
                  outlines: list[tuple[tuple[float, float], ...]], key: str) -> None:
    """Every body's mass and moment of inertia are normal floats: tiny valid sizes or
    densities (5e-324) multiply to 0, which the timing check divided by, or to a
    subnormal, which chipmunk turned into NaN poses."""
    tiny = sys.float_info.min  # the smallest normal float, ~2.2e-308
    p, r = s.physics, s.physics.robot_radius
    mass = p.robot_density * math.pi * r * r
    if not (mass >= tiny and mass * r * r / 2 >= tiny):
        raise ScenarioError(f"physics.robot_radius = {r:g} and physics.robot_density = "
                            f"{p.robot_density:g} give robots a mass of {mass:g}: too small "
                            "for the physics engine; make them larger")
    # the speed a robot loses per physics step, friction / inertia x dt (physics.plant
    # divides by it), for its mass and its moment of inertia
    losses = (p.friction / mass * p.dt, p.friction / (mass * r * r / 2) * p.dt)
    if not all(tiny <= loss < math.inf for loss in losses) or p.friction * p.dt < tiny:
        raise ScenarioError(f"physics.friction = {p.friction:g} and physics.dt = {p.dt:g} "
                            f"make the speed a robot loses per physics step {min(losses):g}: "
                            "too small for the physics engine; make them larger")
    for i, (part, outline) in enumerate(zip(parts, outlines, strict=True)):
        area = abs(sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1)
                       in zip(outline, outline[1:] + outline[:1], strict=True))) / 2
        density = part.density if part.density is not None else p.part_density
        size = max(math.hypot(x, y) for x, y in outline)
        if not (density * area >= tiny and density * area * size * size / 6 >= tiny):
            raise ScenarioError(f"{key}[{i}]: density {density:g} x area {area:g} gives a "
                                f"mass of {density * area:g}: too small for the physics "
                                "engine; make them larger")


def check_physics(s: Scenario) -> EngineLoad:
    """Box, parts and timing of a physics scenario; the robots' start check to apply later.

    Raises a one-line :class:`ScenarioError` if the box is not a box, a part is outside
    it, straddles a wall or overlaps another part, a command would wait absurdly long
    (more than ``MAX_PHYSICS_STEPS_PER_COMMAND`` steps, or a run more than
    ``MAX_PHYSICS_STEPS_PER_RUN``), or a robot could cross a wall in one step (tunnelling).
    """
    p = s.physics
    x_min, y_min, x_max, y_max = p.box
    if not (x_min < x_max and y_min < y_max):
        raise ScenarioError(f"physics.box = {list(p.box)}: expected [x_min, y_min, x_max, y_max]"
                            " with x_min < x_max and y_min < y_max")
    parts, outlines, key = physics_outlines(s)
    starts = [part.start for part in parts]
    check_parts(p.box, starts, shapes=outlines, key=key)
    _check_targets(s, parts, outlines)
    _check_masses(s, parts, outlines, key)
    t = physics_timing(s)
    kind, longest = max((("a turn", t.turn_steps), ("a translation", t.translate_steps)),
                        key=lambda kv: kv[1])
    if longest > MAX_PHYSICS_STEPS_PER_COMMAND:
        raise ScenarioError(
            f"{kind} would wait ~{longest:.3g} physics steps (wait_factor |J| / friction / dt), "
            f"more than the limit of {MAX_PHYSICS_STEPS_PER_COMMAND:.0e}; change "
            f"{_physics_keys()} (dt = {p.dt:g}, friction = {p.friction:g}, density = "
            f"{p.robot_density:g})")
    if t.run_steps > MAX_PHYSICS_STEPS_PER_RUN:
        raise ScenarioError(
            f"the run could take ~{t.run_steps:.3g} physics steps (steps = {s.steps} x up to "
            f"{t.turn_steps + t.translate_steps:.0f} per control step), more than the limit of "
            f"{MAX_PHYSICS_STEPS_PER_RUN:.0e}; lower steps or change {_physics_keys()}")
    reach = p.robot_radius + WALL_RADIUS
    if t.travel > reach:
        raise ScenarioError(
            f"the fastest robot could move {t.travel:.3g} in one physics step (physics.dt = "
            f"{p.dt:g}, physics.friction = {p.friction:g}, physics.robot_density = "
            f"{p.robot_density:g}, physics.translate_gain = {p.translate_gain:g}, "
            f"physics.impulse_noise = {p.impulse_noise:g}), more than physics.robot_radius + "
            f"the wall's half thickness = {reach:g}: it could pass through a wall (tunnelling);"
            " lower physics.dt")
    bodies = s.robots.count + len(parts)
    if t.run_steps * bodies > MAX_BODY_STEPS:
        raise ScenarioError(
            f"the run could take ~{t.run_steps:.3g} physics steps x {bodies} bodies "
            f"(robots.count + physics.parts), more than the limit of {MAX_BODY_STEPS:.0e}")
    return EngineLoad(
        memory={"pymunk bodies (robots.count + physics.parts)": PER_BODY * bodies},
        work={"physics steps per command (at most)": math.ceil(longest),
              "physics steps (at most)": math.ceil(t.run_steps)},
        goal_steps_per_control_step=p.goal_steps_per_control_step,
        robot_starts=partial(check_robot_starts, radius=p.robot_radius, box=p.box,
                             parts=starts, shapes=outlines, key=key),
    )


def check_discrete(s: Scenario) -> EngineLoad:
    """The discrete engine's robots cost less on its fused kernel, which keeps only the
    poses, eps and goals (measured 122 bytes a robot in all at 10^6 and 4 x 10^6 robots x
    200 steps, 2 pose samples included) than on the plain numpy path (``PER_ROBOT``)."""
    if registry.fast_path(s) is None:
        return EngineLoad()
    return EngineLoad(robot_bytes=("robots.count, on the fused kernel", PER_FAST_ROBOT))


def check_continuous(s: Scenario) -> EngineLoad:
    """The continuous engine's solver output: 3 n floats per sample, kept whole."""
    samples = s.continuous.samples + 1
    return EngineLoad(memory={
        "solver samples (robots.count x continuous.samples)":
            PER_SOLVER_SAMPLE * s.robots.count * samples,
    })
