"""The scenario key reference of docs/scenarios.md, generated from the schema itself.

Key names, types, defaults and bounds are read from the dataclasses of
``assembly_sim.config`` (``scenario.py``, ``parts.py``, ``goalspec.py``) and their
``bound(...)`` metadata, so they cannot drift from what validation accepts. Only the
one-line meaning of each key is written here, in :data:`MEANINGS`; a key of the schema
without a meaning (or a meaning of a key that no longer exists) stops
``python tools/docs_numbers.py render`` with the key's name, and tests/test_docs.py checks
that every key appears on the rendered page.

In templates: ``{{ schema.reference }}`` (every section, one table each),
``{{ schema.<section> }}`` (one section's table, e.g. ``schema.physics``) and
``{{ schema.limits }}`` (the fixed limits of ``config/limits.py``).
"""

from __future__ import annotations

import dataclasses
import math
import re
import types
import typing
from collections.abc import Iterator
from typing import Any, get_args, get_origin, get_type_hints

from assembly_sim.config import limits, scenario
from assembly_sim.config.schema import describe

#: ``[key pattern] -> one line``. ``{start,goal}.X`` is written ``formation.X``; a key of
#: a list of tables is written with ``[]`` (``parts[].start``).
MEANINGS: dict[str, str] = {
    # top level
    "name": "the scenario's name (reported in the summary; names files)",
    "description": "one line shown by `assembly-sim list`",
    "engine": "which plant: `discrete` (kinematic ensemble), `continuous` (ODE), `physics` "
              "(pymunk world), `segbot` (hardware or its emulation)",
    "seed": "seed of the run's only random generator",
    "steps": "control steps; one step = the commands the policy sends before it ends the "
             "step (the ensemble policy: a turn and a translation); the continuous engine "
             "uses `continuous.t_end` / `samples` instead",
    "obstacles": "circular obstacles, `[[obstacles]]` tables (below)",
    "parts": "physics: the parts, `[[parts]]` tables (below); without them "
             "`physics.parts` diamonds",
    "targets": "physics: group targets of several parts, `[[targets]]` tables (below)",
    # robots
    "robots.count": "n, the number of robots",
    "robots.delta": "eps evenly spread on [1 - delta, 1 + delta] (`linspace`; one robot "
                    "gets eps = 1)",
    "robots.epsilon": "explicit list of n eps values (overrides `delta`)",
    "robots.turning_radius": "> 0: car-like vehicles that turn on circles of this radius "
                             "(sec. 3.2, Fig. 3.3; discrete only, "
                             "[engines.md](engines.md))",
    # noise
    "noise.alpha1": "odometry noise of eq. 3.2 (discrete only): variance weight rot -> rot",
    "noise.alpha2": "variance weight trans -> rot",
    "noise.alpha3": "variance weight trans -> trans",
    "noise.alpha4": "variance weight rot -> trans",
    # control
    "control.turn": "phi, the turn stage's nominal angle [rad]",
    "control.saturation": "largest \\|u\\| of a translation (the MATLAB uses 20)",
    "control.inverse_epsilon": "weight the feedback by 1/eps (eq. 3.3) instead of uniformly "
                               "(eq. 2.14)",
    "control.unidirectional": "only forward translations, u >= 0 (eq. 3.1)",
    "control.dispersion": "drive with u = +F, spreading robots away from their goals "
                          "(sec. 5.1)",
    "control.horizon": "k > 0: least-squares k-step open-loop control instead of feedback "
                       "(eq. 2.17, discrete only, [engines.md](engines.md))",
    # formations
    "formation.shape": "`word`, `line`, `box` (outline), `grid` (filled rectangle), "
                       "`circle`, `point`, `points`; goals only: `trajectory`, `mean` "
                       "(below)",
    "formation.text": "`word`: the text sampled along its glyph outlines (DejaVu Sans Bold)",
    "formation.center": "centre of every shape [length]",
    "formation.width": "`word`: width of the text; `line`: its length; `box`, `grid`: "
                       "width [length]",
    "formation.height": "`box`, `grid`: height [length]",
    "formation.radius": "`circle`: radius [length]",
    "formation.angle": "`line`: its direction [rad]",
    "formation.points": "`points`: one [x, y] per robot; `trajectory`: where each goal starts",
    "formation.heading": "start only, `headings = \"constant\"`: every robot's heading [rad]",
    "formation.headings": "start only: `constant` (`heading`), `random` (uniform on "
                          "[0, 2 pi), from the seed) or `polar` (each robot's polar angle "
                          "about `center`, Fig. 3.2)",
    "formation.phases": "`trajectory` goals: `[[goal.phases]]` tables (below)",
    "formation.plan": "goal only, physics with part targets: `\"auto\"` has the automatic "
                      "planner write the goal phases (open loop); `\"closed\"` runs the "
                      "same plan checked against the parts and re-planned when one strays "
                      "(re-plans in the summary's `supervisor` block) "
                      "([physics.md](physics.md#the-automatic-planner-goalplan--auto-or-closed))",
    # goal phases
    "goal.phases[].until": "control step at which the phase ends (anchored phases: its "
                           "deadline, counted from its start); physics counts goal steps "
                           "(`physics.goal_steps_per_control_step` per control step)",
    "goal.phases[].segments": "`segments[i]` moves robot i's goal during the phase (below)",
    "goal.phases[].routes": "closed loop: where the phase pushes its parts (below)",
    "goal.phases[].settle": "closed loop: push the parts into their targets re-fitted to "
                            "where they are",
    "goal.phases[].segments[].move_to": "move the goal to [x, y]",
    "goal.phases[].segments[].move_by": "move the goal by [dx, dy]",
    "goal.phases[].segments[].arc": "move the goal along a circular arc (below)",
    "goal.phases[].segments[].hold": "`true`: the goal stays where it is",
    "goal.phases[].segments[].polyline": "trace these absolute vertices [[x, y], ...] at "
                                         "constant speed",
    "goal.phases[].segments[].start": "start the segment here instead of where the goal "
                                      "was (the goal jumps)",
    "goal.phases[].segments[].anchor": "closed loop: a goal tied to a part (below)",
    "goal.phases[].segments[].arc.centre": "the arc's centre, relative to the segment's "
                                           "start point [length]",
    "goal.phases[].segments[].arc.radius": "its radius [length]",
    "goal.phases[].segments[].arc.start_deg": "where on the circle it starts [deg]",
    "goal.phases[].segments[].arc.sweep_deg": "how far it turns [deg] (negative: clockwise)",
    "goal.phases[].segments[].anchor.part": "index of the part (in `[[parts]]` order)",
    "goal.phases[].segments[].anchor.point": "the goal's point in the part's own frame "
                                             "[length]",
    "goal.phases[].segments[].anchor.standoff": "pushed this far outward from the part's "
                                                "nearest edge [length]",
    "goal.phases[].segments[].anchor.push": "the robot pushes: its goal leads the anchor "
                                            "along the part's route (no standoff)",
    "goal.phases[].routes[].part": "index of the pushed part",
    "goal.phases[].routes[].poses": "[[x, y, angle], ...] the part is pushed through in "
                                    "turn [length, rad]",
    # record
    "record.error_samples": "how many points of the error curves to keep (first and last "
                            "step always)",
    "record.poses_every": "keep poses every k control steps (0: only start and end; "
                          "`--video` sets it)",
    # continuous
    "continuous.t_end": "end time of solve_ivp's RK45 (eq. 2.9 / 2.10)",
    "continuous.rtol": "relative solver tolerance (the thesis' `odeset`)",
    "continuous.atol": "absolute solver tolerance",
    "continuous.u2": "turning rate: `cos_sqrt` = cos(sqrt t) (sec. 3.1) or `constant` = 1 "
                     "(eq. 2.10)",
    "continuous.samples": "errors at t = 0 and at this many log-spaced times 1 .. t_end "
                          "(A.1.1's `logspace(0, 5, 1000)`)",
    # physics
    "physics.friction": "FRICTION (the thesis demo's): every body's top-down friction force "
                        "and torque; sets only the time scale",
    "physics.robot_radius": "robot disc radius [length] (robots start 2 apart)",
    "physics.robot_density": "robot mass per area (m = 3.39; a diamond is 5.77)",
    "physics.part_density": "part mass per area (the thesis' 0.2), also of every "
                            "`[[parts]]` entry without `density`",
    "physics.contact_friction": "robot-part and part-part Coulomb friction (Box2D's "
                                "default); walls are frictionless",
    "physics.dt": "fixed physics step [s] (the Box2D testbed's 60 Hz)",
    "physics.iterations": "solver iterations per step (pymunk's default 10; the demo sets "
                          "8, the Box2D testbed's velocity iterations)",
    "physics.translate_gain": "c: the translation impulse for a distance d slides c d",
    "physics.impulse_noise": "relative std of a Gaussian factor 1 + noise N(0, 1) on each "
                             "robot's impulse, per robot and command",
    "physics.impulse_solve": "fixed-step start speeds: Box2D's slide of the impulse "
                             "(`box2d`), the continuous-time one (`continuous`), or the raw "
                             "impulse (`none`)",
    "physics.wait": "a command lasts `wait_factor J / friction` with \\|J\\| (`abs`), or "
                    "with the signed J as `Assemble::Step` (`signed`)",
    "physics.wait_factor": "the factor of that wait",
    "physics.sleep_time": "seconds at rest before chipmunk puts a body to sleep (inf: never)",
    "physics.collision_slop": "allowed shape overlap [length] (pymunk's 0.1 would be a "
                              "third of the tolerance)",
    "physics.goal_steps_per_control_step": "goal-trajectory steps per control step; "
                                           "`goal.phases[].until` counts goal steps",
    "physics.phase_start": "a goal phase starts from the goal at step until - 1 "
                           "(`last_goal`, the C++), or from the previous segment's end "
                           "(`segment_end`)",
    "physics.box": "the closed box: x_min, y_min, x_max, y_max [length]",
    "physics.parts": "shorthand: one [x, y, angle] per demo diamond, any number (or "
                     "`[[parts]]`, not both; the `assembly` score needs 3)",
    "physics.spread_tol": "hexagon success: largest corner spread [length]",
    "physics.angle_tol_deg": "hexagon success: largest orientation error [deg]",
    # hardware
    "hardware.links": "serial ports or pyserial URLs (`COM15`, `/dev/ttyUSB0`, `loop://`; "
                      "`memory://` is in-process), one for all robots or one per robot",
    "hardware.baud": "serial speed, 8N1 (as the MATLAB)",
    "hardware.mocap_port": "UDP port where mocap frames arrive",
    "hardware.mocap_host": "address the mocap socket listens on",
    "hardware.mocap_format": "`relay` or `natnet` frames ([hardware.md](hardware.md))",
    "hardware.mocap_timeout": "longest wait for a frame [s], then a one-line error",
    "hardware.rigid_bodies": "mocap id of each robot, in robot order",
    "hardware.wheel_diameters_mm": "actual wheel diameters; eps_i = D_i / "
                                   "`nominal_diameter_mm`",
    "hardware.nominal_diameter_mm": "the firmware's nominal wheel diameter",
    "hardware.ticks_per_rev": "the firmware's encoder ticks per wheel turn",
    "hardware.wheel_base_mm": "the firmware's wheel base",
    "hardware.unit_m": "metres per scenario length unit",
    "hardware.heading_offset_deg": "mocap yaw to robot heading",
    "hardware.wait_scale": "after a command wait wait_scale x the firmware's motion time ...",
    "hardware.settle": "... + settle [s]",
    "hardware.emulate": "run against the emulated fleet (no hardware)",
    "hardware.slip": "emulator only: wheel-slip std per 50 ms",
    "hardware.mocap_noise": "emulator only: mocap position std [m]",
    "hardware.heading_noise": "emulator only: mocap heading std [rad]",
    "hardware.calibration_min_distance": "shorter translations [length] do not update the "
                                         "eps estimates (the MATLAB's guard); 0 = off",
    "hardware.timing": "`firmware`: turn first, wait as above; `matlab`: the MATLAB's loop, "
                       "straight first (`CL.state = 1`) and a fixed 3.0 s after every "
                       "command (motions are then cut short, as on the bench: a new packet "
                       "zeroes the firmware's odometry and retargets)",
    "hardware.workspace_ft": "[x_lim, y_lim], the MATLAB's mocap filter: bodies outside "
                             "\\|x\\| < x_lim, \\|y\\| < y_lim [ft] are ignored; `[]` = "
                             "no limit",
    "hardware.mocap_up_axis": "OptiTrack's default y-up frame (the floor is x, -z), or `z`",
    "hardware.stale_after": "a robot unseen by mocap for longer [s] pauses commanding: no "
                            "command is ever computed from stale poses",
    "hardware.on_stale": "`pause`: resume when it is seen again; `stop`: end the run (exit "
                         "3, log flushed)",
    "hardware.stale_limit": "`pause` gives up after this long [s]",
    # obstacles, avoidance, calibration, kinematic
    "obstacles[].x": "centre x [length]",
    "obstacles[].y": "centre y [length]",
    "obstacles[].radius": "radius [length]",
    "avoidance.eta": "potential-field gain eta (eq. 3.4-3.5)",
    "avoidance.q_star": "range Q* of the field [length]",
    "avoidance.law": "`appendix` (the MATLAB's `eta cos(phi) (eta/D - eta/Q*)^2`) or "
                     "`equation` (eq. 3.4's `eta/2 cos(phi) (1/D - 1/Q*)^2`)",
    "avoidance.margin": "inflate every obstacle by this much, for the field only [length]",
    "calibration.enabled": "online eps calibration (sec. 4.3; every engine but continuous)",
    "calibration.gain": "each estimate moves by gain \\|u\\| / max_distance (d_i / \\|u\\| "
                        "- eps_i) after a translation u",
    "calibration.max_distance": "the distance that scales the update (above)",
    "calibration.initial": "the policy's first estimates: the true eps (`known`), all ones "
                           "(`ones`, also without calibration: an uncalibrated policy), or "
                           "one number per robot",
    "kinematic.path": "discrete runs: `auto` takes the fused numba kernel when the scenario "
                      "allows, `plain` the numpy command loop, `fast` insists on the kernel "
                      "([performance.md](performance.md))",
    # parts
    "parts[].start": "[x, y, angle] where the part starts [length, length, rad]",
    "parts[].shape": "`diamond` (long diagonal on the part's x axis), `triangle` "
                     "(equilateral), `square`, `rect` (length along x) or `polygon`",
    "parts[].size": "`diamond`: [long] or [long, short] (default [10], short = long / "
                    "sqrt 3); `triangle`, `square`: [side]; `rect`: [length, width] (needed)",
    "parts[].vertices": "`polygon` only: its corners [[x, y], ...], convex, either winding",
    "parts[].density": "mass per area",
    "parts[].target": "[x, y, angle] where the part should end up, or none",
    "parts[].position_tol": "the target's position tolerance [length]",
    "parts[].angle_tol_deg": "the target's angle tolerance [deg], modulo the outline's own "
                             "symmetry",
    # targets
    "targets[].kind": "`hexagon`: three demo diamonds meeting at one 120-degree corner each",
    "targets[].parts": "indices of the parts (in `[[parts]]` order)",
    "targets[].centre": "where the corners meet; without it only the shape is judged",
    "targets[].rotation_deg": "the hexagon's rotation [deg] (needs `centre`)",
    "targets[].position_tol": "the meeting corners' centroid within this of `centre` [length]",
    "targets[].rotation_tol_deg": "the rotation within this [deg], modulo 120",
    # supervisor
    "supervisor.lead": "a pushing robot's goal is its contact point moved this far along "
                       "the part's route",
    "supervisor.lead_min": "near a route's end the lead is max(lead_min, lead_gain x "
                           "remaining route), if smaller",
    "supervisor.lead_gain": "see `lead_min`",
    "supervisor.lead_eps_power": "each robot's lead is scaled by (1 / eps_i) ^ power "
                                 "(1: weak and strong robots push equally fast)",
    "supervisor.lookahead": "the pursued pose is this far along the route from the closest",
    "supervisor.window": "the closest pose is searched this far along the route from the "
                         "last one",
    "supervisor.sync": "a part more than this many route legs ahead of the slowest pushed "
                       "part holds",
    "supervisor.arrive": "an approaching robot within this of its anchor has arrived",
    "supervisor.lost": "a pushing robot farther than this from its anchor has lost its part",
    "supervisor.lost_side": "... or one this far behind its edge's line (slid round a corner)",
    "supervisor.standoff": "a re-approaching robot goes this far out from its anchor first",
    "supervisor.step_limit": "no goal is farther than this from its robot (keeps "
                             "translations, and their impulse noise, small)",
    "supervisor.clearance": "approach routes go round a part this far outside its "
                            "circumcircle",
    "supervisor.route_tol": "a push phase is through when every pushed part is this close "
                            "(pose distance) to its route's end",
    "supervisor.max_repeats": "a phase that misses its deadline is repeated at most this "
                              "often, then the plan moves on",
    "supervisor.angle_radius": "length per radian in pose distances; default the largest "
                               "anchor radius of the part's pushing robots",
    "supervisor.backoff": "a holding robot's goal is its anchor moved this far outward",
    "supervisor.settle_margin": "a settle phase pushes until every target is met within "
                                "this fraction of its tolerances",
    "supervisor.turned_tol": '`goal.plan = "closed"`: at a checkpoint after a turn, the part '
                             "just turned farther than this off the plan's pose re-plans",
    "supervisor.turned_angle_tol_deg": "... or turned this many degrees off it (modulo its "
                                       "symmetry)",
    "supervisor.part_tol": '`goal.plan = "closed"`: any other part farther than this off the '
                           "plan's pose at a checkpoint re-plans (and is brought in again)",
    "supervisor.part_angle_tol_deg": "... or turned this many degrees off it (modulo its "
                                     "symmetry)",
}

#: defaults that are computed, or clearer in words
DEFAULT_TEXT: dict[str, str] = {
    "control.turn": "pi/2",
    "physics.dt": "1/60",
    "physics.wait_factor": "1 + `robots.delta`",
    "physics.parts": "the thesis' three, [-30, 35 + 15 i, -pi/2]",
    "hardware.rigid_bodies": "1 .. n",
    "hardware.wheel_diameters_mm": "all nominal",
    "hardware.calibration_min_distance": "0.084 ft",
    "calibration.max_distance": "`control.saturation`",
    "supervisor.angle_radius": "from the anchors",
    "parts[].density": "`physics.part_density`",
    "parts[].size": "[10] (diamond)",
    "robots.epsilon": "from `delta`",
}

#: one line above a section's table
NOTES: dict[str, str] = {
    "": "Top-level keys (before any `[table]`).",
    "formation": "`[start]` (where robots start) and `[goal]` (where their goals are) are "
                 "formations; the two differ only in their defaults. Lengths are scenario "
                 "units; `angle` and `heading` are radians (unlike the `_deg` keys). "
                 "`trajectory` goals start at `points` and move through `goal.phases`; "
                 "`mean` goals are the ensemble's mean position, re-measured every control "
                 "step (gathering and, with `control.dispersion`, dispersion, sec. 5.1).",
    "goal.phases[]": "`[[goal.phases]]`: the phases of a `trajectory` goal "
                     "([engines.md](engines.md), [physics.md](physics.md)).",
    "goal.phases[].segments[]": "A segment is exactly one of `move_to`, `move_by`, `arc`, "
                                "`hold = true`, `polyline` or `anchor`, optionally with "
                                "`start`.",
    "physics": "The pymunk world ([physics.md](physics.md)); lengths are scenario units, "
               "masses follow from the densities.",
    "hardware": "The Segbot links, mocap and wheel geometry ([hardware.md](hardware.md)).",
    "parts[]": "`[[parts]]`: one table per part (physics); poses are [x, y, angle] with the "
               "angle in radians, of the part's centroid.",
    "targets[]": "`[[targets]]`: parts that end up together; judged by `physics.spread_tol` "
                 "and `physics.angle_tol_deg`, and with `centre` by their placement too.",
    "supervisor": "`[supervisor]`: thresholds of closed-loop execution (physics; lengths "
                  "in scenario units; pose distances add `angle_radius` x the angle "
                  "difference).",
}

#: sections that have a title other than ``[name]``
TITLES = {"": "Top level", "formation": "`[start]` and `[goal]`",
          "goal.phases[].segments[]": "`segments` of a goal phase",
          "goal.phases[].segments[].arc": "`arc` of a segment",
          "goal.phases[].segments[].anchor": "`anchor` of a segment",
          "goal.phases[].routes[]": "`routes` of a goal phase"}


@dataclasses.dataclass
class Section:
    name: str          # "physics", "parts[]", "goal.phases[].segments[].arc"; "" = top
    cls: type
    default: Any       # an instance with the defaults, or None (a list entry)


def _table_class(hint: Any) -> tuple[type | None, bool]:
    """The dataclass inside ``hint`` (``X``, ``X | None``, ``tuple[X, ...]``) and whether
    it is a list of tables."""
    if isinstance(hint, type) and dataclasses.is_dataclass(hint):
        return hint, False
    origin = get_origin(hint)
    if origin in (types.UnionType, typing.Union):
        for arg in get_args(hint):
            found = _table_class(arg)
            if found[0] is not None:
                return found
    if origin is tuple:
        args = get_args(hint)
        if len(args) == 2 and args[1] is Ellipsis:
            inner, _ = _table_class(args[0])
            if inner is not None:
                return inner, True
    return None, False


def sections() -> list[Section]:
    """Every table of a scenario, depth first from the top level."""
    top = scenario.Scenario(name="x")
    out: list[Section] = []

    def walk(name: str, cls: type, default: Any) -> None:
        if cls is scenario.Formation:
            if name == "goal":
                return  # one table for both formations
            name = "formation"
        out.append(Section(name, cls, default))
        for f in dataclasses.fields(cls):
            inner, many = _table_class(get_type_hints(cls)[f.name])
            if inner is None:
                continue
            if name == "formation" and f.name == "phases":
                child = "goal.phases[]"
            else:
                child = (f"{name}." if name else "") + f.name + ("[]" if many else "")
            value = getattr(default, f.name) if default is not None and not many else None
            walk(child, inner, value)

    walk("", scenario.Scenario, top)
    return out


def _key(section: str, field: str) -> str:
    return f"{section}.{field}" if section else field


def _rows(section: Section) -> list[dataclasses.Field[Any]]:
    """A section's keys, without its sub-sections (``robots``: they have their own tables;
    optional tables such as ``arc`` and lists of tables stay, as keys of this one)."""
    hints = get_type_hints(section.cls)
    return [f for f in dataclasses.fields(section.cls)
            if not (isinstance(hints[f.name], type) and dataclasses.is_dataclass(hints[f.name]))]


def keys() -> list[str]:
    """Every documented key pattern (``formation.X`` stands for ``start.X`` and ``goal.X``)."""
    return [_key(s.name, f.name) for s in sections() for f in _rows(s)]


def shown_keys(pattern: str) -> list[str]:
    """The key names a row shows: ``formation.text`` -> ``start.text``, ``goal.text``."""
    if pattern.startswith("formation."):
        rest = pattern.partition(".")[2]
        return [f"start.{rest}", f"goal.{rest}"]
    return [pattern]


def _number(x: float | int) -> str:
    if isinstance(x, bool):
        return str(x).lower()
    if x == limits.MAX_SEED:
        return "2^63 - 1"
    if x == 2 * math.pi:
        return "2 pi"
    if isinstance(x, int):
        return f"{x:,}" if abs(x) >= 10_000 else str(x)
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if x == int(x) and abs(x) < 1e6:
        return str(int(x)) if abs(x) >= 1 or x == 0 else f"{x:g}"
    return f"{x:g}"


def _value(v: Any) -> str:
    if isinstance(v, (bool, int, float)):
        return _number(v)
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, tuple):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if dataclasses.is_dataclass(v):
        return "table"
    return str(v)


def _default(section: Section, f: dataclasses.Field[Any], pattern: str) -> str:
    if pattern in DEFAULT_TEXT:
        return DEFAULT_TEXT[pattern]
    if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
        return "required"
    if section.name == "formation":
        top = scenario.Scenario(name="x")
        start, goal = _value(getattr(top.start, f.name)), _value(getattr(top.goal, f.name))
        return f"`{start}`" if start == goal else f"`{start}` (start), `{goal}` (goal)"
    if section.default is not None:
        value = getattr(section.default, f.name)
    elif f.default is not dataclasses.MISSING:
        value = f.default
    else:
        return "required"
    if value is None:
        return "none"
    return f"`{_value(value)}`"


def _bounds(meta: typing.Mapping[str, Any], hint: Any) -> str:
    parts_ = []
    low = [f">= {_number(meta['min'])}"] if "min" in meta else []
    low += [f"> {_number(meta['gt'])}"] if "gt" in meta else []
    high = [f"<= {_number(meta['max'])}"] if "max" in meta else []
    high += [f"< {_number(meta['lt'])}"] if "lt" in meta else []
    if low or high:
        each = "each " if _is_list(hint) else ""
        parts_.append(each + ", ".join(low + high))
    if meta.get("inf"):
        parts_.append("inf allowed")
    if "choices" in meta:
        parts_.append("one of " + ", ".join(f"`{c}`" for c in meta["choices"]))
    if "items" in meta and meta["items"] != limits.MAX_ITEMS:
        parts_.append(f"at most {_number(meta['items'])} entries")
    if "chars" in meta:
        parts_.append(f"at most {meta['chars']} characters")
    return "; ".join(parts_)


def _is_list(hint: Any) -> bool:
    if get_origin(hint) in (types.UnionType, typing.Union):
        return any(_is_list(a) for a in get_args(hint))
    return get_origin(hint) is tuple


def _type(hint: Any) -> str:
    inner, many = _table_class(hint)
    if inner is not None:
        return "tables" if many else "a table"
    text = describe(hint).replace("'", '"')
    if get_origin(hint) in (types.UnionType, typing.Union) and type(None) in get_args(hint):
        text += " (optional)"
    return text


def table(section: Section, heading: bool = True) -> str:
    if section.name in TITLES:
        title = TITLES[section.name]
    elif section.name.endswith("[]"):
        title = f"`[[{section.name[:-2]}]]`"
    else:
        title = f"`[{section.name}]`"
    lines = [f"### {title}", ""] if heading else []
    if heading and section.name in NOTES:
        lines += [NOTES[section.name], ""]
    lines += ["| key | type | default | bounds | meaning |", "| --- | --- | --- | --- | --- |"]
    hints = get_type_hints(section.cls)
    for f in _rows(section):
        pattern = _key(section.name, f.name)
        meaning = MEANINGS.get(pattern)
        if not meaning:
            raise SystemExit(f"tools/_scenario_keys.py: no meaning for scenario key "
                             f"{pattern!r}; add one to MEANINGS")
        names = ", ".join(f"`{k}`" for k in shown_keys(pattern))
        lines.append(f"| {names} | {_type(hints[f.name])} | {_default(section, f, pattern)} | "
                     f"{_bounds(f.metadata, hints[f.name])} | {meaning} |")
    return "\n".join(lines) + "\n"


def check_meanings() -> None:
    """Every meaning belongs to a key of the schema."""
    orphans = sorted(set(MEANINGS) - set(keys()))
    if orphans:
        raise SystemExit(f"tools/_scenario_keys.py: meanings of keys the schema does not "
                         f"have: {', '.join(orphans)}")


def limits_table() -> str:
    """The fixed limits of ``config/limits.py`` with their ``#:`` comments."""
    source = (scenario.__file__.rsplit("/", 1)[0] + "/limits.py")
    comment: list[str] = []
    rows = []
    for line in open(source, encoding="utf-8").read().splitlines():
        if line.startswith("#:"):
            comment.append(line[2:].strip())
            continue
        match = re.match(r"([A-Z_0-9]+) = ", line)
        if match and comment:
            value = getattr(limits, match.group(1))
            what = " ".join(comment).replace("``", "`").replace("|", "\\|")
            rows.append(f"| `{match.group(1)}` | {_number(value)} | {what} |")
            if not line.startswith("MAX_NAME"):  # MAX_NAME and MAX_WORD share a comment
                comment = []
        elif not match:
            comment = [] if not line.strip() else comment
    return "\n".join(["| limit | value | what it bounds |", "| --- | --- | --- |", *rows]) + "\n"


def render(what: str) -> str:
    """``reference``, ``limits`` or one section's name (``physics``, ``parts[]``)."""
    check_meanings()
    if what == "limits":
        return limits_table()
    found = sections()
    if what == "reference":
        return "\n".join(table(s) for s in found)
    for s in found:
        if s.name == what or s.name == f"{what}[]":
            return table(s, heading=False)
    raise SystemExit(f"no scenario section {what!r} (sections: "
                     f"{', '.join(s.name or '(top)' for s in found)})")


def documented(page: str) -> Iterator[str]:
    """The scenario keys a rendered page leaves out (tests/test_docs.py)."""
    for pattern in keys():
        for name in shown_keys(pattern):
            if f"`{name}`" not in page:
                yield name


__all__ = ["MEANINGS", "documented", "keys", "render", "sections"]
