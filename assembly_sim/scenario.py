"""Scenario files: TOML loaded into frozen dataclasses, validated in one place.

The key names below are a public interface (documented in the README). Loading never
evaluates anything from the file; every problem is a :class:`ScenarioError` with one line
naming the file and the dotted key.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal, get_origin

from .goalspec import GoalPhase
from .schema import ScenarioError, bound, describe, dotted_keys, parse, value_type_of

__all__ = [
    "Avoidance",
    "Calibration",
    "Continuous",
    "Control",
    "Formation",
    "Hardware",
    "Noise",
    "Obstacle",
    "Physics",
    "Record",
    "Robots",
    "Scenario",
    "ScenarioError",
    "apply_override",
    "load",
    "loads",
]


@dataclass(frozen=True)
class Robots:
    """The ensemble: ``count`` robots with wheel scales eps in ``[1 - delta, 1 + delta]``.

    ``epsilon``, when given, lists each robot's eps explicitly and overrides ``delta``.
    """

    count: int = bound(120, min=1)
    delta: float = bound(0.5, min=0.0, lt=1.0)
    epsilon: tuple[float, ...] | None = bound(None, gt=0.0)
    #: > 0: car-like vehicles that turn on circles of this radius (sec. 3.2, Fig. 3.3);
    #: formations then place each vehicle's centre of rotation
    turning_radius: float = bound(0.0, min=0.0)

    def __post_init__(self) -> None:
        if self.epsilon is not None and len(self.epsilon) != self.count:
            raise ScenarioError(
                f"epsilon has {len(self.epsilon)} values; expected robots.count = "
                f"{self.count}"
            )


@dataclass(frozen=True)
class Noise:
    """The odometry noise model of eq. 3.2 (Thrun et al.): variances scale with alpha."""

    alpha1: float = bound(0.0, min=0.0)
    alpha2: float = bound(0.0, min=0.0)
    alpha3: float = bound(0.0, min=0.0)
    alpha4: float = bound(0.0, min=0.0)


@dataclass(frozen=True)
class Control:
    """The two-stage policy of eq. 2.14 / 3.3."""

    turn: float = bound(math.pi / 2, gt=0.0, max=2 * math.pi)
    saturation: float = bound(20.0, gt=0.0, inf=True)
    inverse_epsilon: bool = True
    unidirectional: bool = False
    dispersion: bool = False
    #: k > 0: least-squares open-loop control over k steps (eq. 2.17) instead of feedback
    horizon: int = bound(0, min=0)


Shape = Literal[
    "word", "line", "box", "circle", "grid", "point", "points", "trajectory", "mean"
]
Headings = Literal["constant", "random", "polar"]


@dataclass(frozen=True)
class Formation:
    """Where robots start, or where their goals are.

    ``word`` samples ``text`` along its glyph outlines, ``width`` wide; ``line`` is
    ``width`` long at ``angle``; ``box`` is the outline and ``grid`` the filled rectangle
    ``width`` x ``height``; ``circle`` has ``radius``; ``point`` puts every robot at
    ``center``; ``points`` lists one (x, y) per robot. All are centred on ``center``.
    Goals only: ``trajectory`` starts at ``points`` and moves through ``phases``
    (see :mod:`goalspec`); ``mean`` is the ensemble's mean position, re-measured every
    control step (gathering, and dispersion with ``control.dispersion``, sec. 5.1).
    Headings (start only): ``constant`` = ``heading``, ``random`` = uniform on [0, 2 pi),
    ``polar`` = each robot's polar angle about ``center`` (Fig. 3.2).
    """

    shape: Shape = "word"
    text: str = "ROBOTICS"
    center: tuple[float, float] = (200.0, 60.0)
    width: float = bound(400.0, gt=0.0)
    height: float = bound(100.0, gt=0.0)
    radius: float = bound(1.0, gt=0.0)
    angle: float = 0.0
    points: tuple[tuple[float, float], ...] = ()
    heading: float = 0.0
    headings: Headings = "constant"
    phases: tuple[GoalPhase, ...] = ()

    def __post_init__(self) -> None:
        if self.shape == "word" and not self.text.strip():
            raise ScenarioError('text is empty; shape = "word" needs letters')


@dataclass(frozen=True)
class Record:
    """What the run keeps: ``error_samples`` points of the error curves (first and last
    step always included), and the poses every ``poses_every`` control steps (0 = only
    the start and the end; rendering sets it)."""

    error_samples: int = bound(2000, min=2)
    poses_every: int = bound(0, min=0)


@dataclass(frozen=True)
class Obstacle:
    """A circular obstacle (``[[obstacles]]``): centre ``x``, ``y`` and ``radius``."""

    x: float
    y: float
    radius: float = bound(gt=0.0)


@dataclass(frozen=True)
class Avoidance:
    """Potential-field repulsion from ``obstacles`` (eq. 3.4-3.5): gain ``eta``, range
    ``q_star``; ``law`` = ``appendix`` (the MATLAB's ``eta cos(phi) (eta/D - eta/Q*)^2``)
    or ``equation`` (eq. 3.4's ``eta/2 cos(phi) (1/D - 1/Q*)^2``). ``margin`` inflates
    every obstacle by that much for the field only: the field's prediction is noise-free,
    so under actuation noise a margin of a few noise deviations keeps robots outside."""

    eta: float = bound(20.0, gt=0.0)
    q_star: float = bound(30.0, gt=0.0)
    law: Literal["appendix", "equation"] = "appendix"
    margin: float = bound(0.0, min=0.0)


@dataclass(frozen=True)
class Calibration:
    """Online epsilon calibration (sec. 4.3): after every translation u each estimate
    moves by ``gain |u| / max_distance (d_i / |u| - eps_i)``; ``max_distance`` defaults
    to ``control.saturation``. ``initial``: the policy's first estimates, the true eps
    (``known``) or all ones (``ones``, also without calibration: an uncalibrated policy)."""

    enabled: bool = False
    gain: float = bound(0.1, gt=0.0, max=1.0)
    max_distance: float | None = bound(None, gt=0.0)
    initial: Literal["known", "ones"] = "known"


@dataclass(frozen=True)
class Continuous:
    """The ``continuous`` engine (eq. 2.9 / 2.10): solve_ivp's RK45 from t = 0 to ``t_end``.

    ``u2`` is the turning rate: ``constant`` (u2 = 1, eq. 2.10) or ``cos_sqrt``
    (u2 = cos(sqrt(t)), sec. 3.1). Errors are kept at t = 0 and at ``samples`` times
    spaced logarithmically from min(1, t_end) to ``t_end`` (Appendix A.1.1's
    ``logspace(0, 5, 1000)``).
    """

    t_end: float = bound(1e5, gt=0.0)
    rtol: float = bound(1e-7, gt=0.0, lt=1.0)
    atol: float = bound(1e-7, gt=0.0)
    u2: Literal["constant", "cos_sqrt"] = "cos_sqrt"
    samples: int = bound(1000, min=2)


_THESIS_PARTS = tuple((-30.0, 35.0 + 15.0 * i, -math.pi / 2) for i in range(3))


@dataclass(frozen=True)
class Physics:
    """The ``physics`` engine: the pymunk assembly world of Appendix A.1.3.

    See :class:`assembly_sim.physics.world.PhysicsParams` for what each number means and
    why its default was chosen. ``wait_factor`` defaults to ``1 + robots.delta``.
    ``goal_steps_per_control_step``: goal-trajectory steps per control step (2: one per
    command, as the original). ``box`` = (x_min, y_min, x_max, y_max); ``parts`` = one
    ``[x, y, angle]`` per diamond. ``spread_tol`` [length] and ``angle_tol_deg`` [deg] are
    the hexagon's success thresholds.
    """

    friction: float = bound(1.5, gt=0.0)
    robot_radius: float = bound(0.6, gt=0.0)
    robot_density: float = bound(3.0, gt=0.0)
    part_density: float = bound(0.2, gt=0.0)
    contact_friction: float = bound(0.2, min=0.0)
    dt: float = bound(1.0 / 60.0, gt=0.0)
    iterations: int = bound(10, min=1)
    translate_gain: float = bound(0.8, gt=0.0, max=10.0)
    impulse_noise: float = bound(0.0, min=0.0)
    wait_factor: float | None = bound(None, gt=0.0)
    collision_slop: float = bound(0.01, min=0.0)
    goal_steps_per_control_step: int = bound(2, min=1)
    box: tuple[float, float, float, float] = (-40.0, 0.0, 40.0, 80.0)
    parts: tuple[tuple[float, float, float], ...] = _THESIS_PARTS
    spread_tol: float = bound(0.3, gt=0.0)
    angle_tol_deg: float = bound(3.0, gt=0.0)


@dataclass(frozen=True)
class Hardware:
    """The ``segbot`` engine: Segbots on serial links, observed by motion capture.

    See :mod:`assembly_sim.hardware` for the packet, firmware and mocap formats. ``links``:
    serial ports or pyserial URLs (``loop://``; ``memory://`` is in-process), one for all
    robots or one per robot; ``baud`` 8N1. ``mocap_*``: where frames arrive (UDP) and their
    format, and the longest wait for one [s]. ``rigid_bodies``: each robot's mocap id
    (default 1..n). ``wheel_diameters_mm`` (default: all nominal), ``nominal_diameter_mm``,
    ``ticks_per_rev``, ``wheel_base_mm``: wheel geometry; eps_i = D_i / nominal.
    ``unit_m``: metres per scenario length unit. ``heading_offset_deg``: mocap yaw to robot
    heading. After a command the plant waits ``wait_scale`` x the firmware's motion time +
    ``settle`` [s]. ``emulate``: run against the emulated fleet (no hardware), with
    ``slip`` (wheel slip std per 50 ms), ``mocap_noise`` [m] and ``heading_noise`` [rad].
    ``calibration_min_distance``: shorter translations do not update the eps estimates.
    """

    links: tuple[str, ...] = ("loop://",)
    baud: int = bound(57600, min=1)
    mocap_port: int = bound(3500, min=1, max=65535)
    mocap_host: str = "127.0.0.1"
    mocap_format: Literal["relay", "natnet"] = "relay"
    mocap_timeout: float = bound(1.0, gt=0.0, max=60.0)
    rigid_bodies: tuple[int, ...] = bound((), min=1)
    wheel_diameters_mm: tuple[float, ...] = bound((), gt=0.0)
    nominal_diameter_mm: float = bound(101.6, gt=0.0)
    ticks_per_rev: int = bound(564, min=1)
    wheel_base_mm: float = bound(138.86, gt=0.0)
    unit_m: float = bound(1.0, gt=0.0)
    heading_offset_deg: float = bound(90.0, min=-360.0, max=360.0)
    wait_scale: float = bound(1.25, min=1.0, max=10.0)
    settle: float = bound(0.5, min=0.0, max=60.0)
    emulate: bool = False
    slip: float = bound(0.0, min=0.0, lt=1.0)
    mocap_noise: float = bound(0.0, min=0.0)
    heading_noise: float = bound(0.0, min=0.0)
    #: online calibration skips translations shorter than this [length units]; default
    #: the MATLAB's ``abs(EpsilonCal.cmddist) > 0.084`` ft guard; 0 turns the guard off
    calibration_min_distance: float | None = bound(None, min=0.0)

    def __post_init__(self) -> None:
        if not self.links:
            raise ScenarioError("links is empty; give one serial port or URL per robot or one "
                                "for all")
        if len(set(self.rigid_bodies)) != len(self.rigid_bodies):
            raise ScenarioError(f"rigid_bodies has repeated ids: {list(self.rigid_bodies)}")


@dataclass(frozen=True)
class Scenario:
    """One experiment: which plant, which ensemble, which task, which policy."""

    name: str
    description: str = ""
    engine: Literal["discrete", "continuous", "physics", "segbot"] = "discrete"
    seed: int = bound(0, min=0)
    steps: int = bound(1000, min=1, max=10_000_000)
    robots: Robots = field(default_factory=Robots)
    noise: Noise = field(default_factory=Noise)
    control: Control = field(default_factory=Control)
    start: Formation = field(default_factory=Formation)
    goal: Formation = field(
        default_factory=lambda: Formation(text="ILLINOIS", center=(200.0, 180.0))
    )
    record: Record = field(default_factory=Record)
    continuous: Continuous = field(default_factory=Continuous)
    physics: Physics = field(default_factory=Physics)
    hardware: Hardware = field(default_factory=Hardware)
    obstacles: tuple[Obstacle, ...] = ()
    avoidance: Avoidance = field(default_factory=Avoidance)
    calibration: Calibration = field(default_factory=Calibration)

    def __post_init__(self) -> None:
        from .validation import check_scenario

        check_scenario(self)


def _parse_value(key: str, text: str, hint: Any) -> Any:
    """A ``--set`` value, typed by its key: TOML syntax, or a bare word for strings."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        if hint is str or get_origin(hint) is Literal:
            return text
        raise ScenarioError(f"--set {key}={text}: expected {describe(hint)}") from None


def apply_override(table: dict[str, Any], assignment: str) -> None:
    """Apply one ``KEY=VALUE`` to a raw scenario table, in place."""
    key, sep, text = assignment.partition("=")
    key = key.strip()
    if not sep or not key:
        raise ScenarioError(f"--set {assignment!r}: expected KEY=VALUE, e.g. robots.count=60")
    try:
        hint = value_type_of(Scenario, key)
    except KeyError:
        import difflib

        close = difflib.get_close_matches(key, dotted_keys(Scenario), n=1)
        hint_text = f"; did you mean {close[0]!r}?" if close else ""
        raise ScenarioError(f"--set: unknown key {key!r}{hint_text}") from None
    value = _parse_value(key, text.strip(), hint)
    *parents, leaf = key.split(".")
    node = table
    for part in parents:
        child = node.setdefault(part, {})
        if not isinstance(child, dict):
            raise ScenarioError(f"--set {key}: {part!r} is not a table in the scenario")
        node = child
    node[leaf] = value


def loads(text: str, source: str = "<string>", overrides: tuple[str, ...] = ()) -> Scenario:
    """Parse scenario TOML ``text``; ``source`` names it in error messages."""
    try:
        table = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError(f"{source}: not valid TOML: {err}") from None
    for assignment in overrides:
        apply_override(table, assignment)
    return parse(Scenario, table, source)


def load(path: str | Path, overrides: tuple[str, ...] = ()) -> Scenario:
    """Load and validate the scenario file at ``path``, then apply ``--set`` overrides."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such scenario file") from None
    except IsADirectoryError:
        raise ScenarioError(f"{path}: is a directory, expected a .toml scenario file") from None
    except UnicodeDecodeError as err:
        raise ScenarioError(f"{path}: not UTF-8 text (byte {err.start})") from None
    return loads(text, str(path), overrides)


def with_changes(scenario: Scenario, **changes: Any) -> Scenario:
    """A copy of ``scenario`` with top-level fields replaced (e.g. ``seed``, ``steps``)."""
    return replace(scenario, **changes)
