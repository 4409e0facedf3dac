"""Scenario files: TOML loaded into frozen dataclasses, validated in one place.

The key names below are a public interface (documented in the README). Loading never
evaluates anything from the file; every problem is a :class:`ScenarioError` with one line
naming the file and the dotted key.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
import sys
import tomllib
import types
import typing
import unicodedata
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, get_args, get_origin

import numpy as np

from ..core.registry import DEFAULT_ENGINE, ENGINES, check_options
from . import limits as L
from .goalspec import GoalPhase
from .parts import (
    HEXAGON_ANGLE_TOL_DEG,
    HEXAGON_SPREAD_TOL,
    THESIS_BOX,
    THESIS_PARTS,
    Part,
    Supervisor,
    Target,
)
from .schema import (
    ScenarioError,
    bound,
    check_fields,
    describe,
    dotted_keys,
    parse,
    value_type_of,
)
from .validation import check_effect, check_scenario

if TYPE_CHECKING:
    import argparse

__all__ = [
    "Avoidance",
    "Calibration",
    "Continuous",
    "Control",
    "Formation",
    "Hardware",
    "Kinematic",
    "Noise",
    "Obstacle",
    "Part",
    "Physics",
    "Record",
    "Robots",
    "Scenario",
    "ScenarioError",
    "Supervisor",
    "THESIS_BOX",
    "THESIS_PARTS",
    "Target",
    "add_scenario_arguments",
    "apply_override",
    "apply_overrides",
    "key_type",
    "load",
    "load_command_line",
    "loads",
    "parse_value",
    "scenario_table",
    "takes_words",
    "toml_loads",
    "with_changes",
]


@dataclass(frozen=True)
class Robots:
    """The ensemble: ``count`` robots with wheel scales eps in ``[1 - delta, 1 + delta]``.

    ``epsilon``, when given, lists each robot's eps explicitly and overrides ``delta``.
    """

    count: int = bound(120, min=1, max=L.MAX_ROBOTS)
    delta: float = bound(0.5, min=0.0, lt=1.0)
    epsilon: tuple[float, ...] | None = bound(None, gt=0.0)
    #: > 0: car-like vehicles that turn on circles of this radius (sec. 3.2, Fig. 3.3);
    #: formations then place each vehicle's centre of rotation
    turning_radius: float = bound(0.0, min=0.0)

    def epsilons(self) -> np.ndarray:
        """The robots' true wheel scales: ``epsilon``, else ``linspace(1-d, 1+d, n)``.

        A single robot gets the nominal eps = 1 (the middle of the range), not 1 - delta.

        >>> Robots(count=3, delta=0.5).epsilons().tolist()
        [0.5, 1.0, 1.5]
        """
        if self.epsilon is not None:
            return np.array(self.epsilon, dtype=float)
        if self.count == 1:
            return np.ones(1)
        return np.linspace(1.0 - self.delta, 1.0 + self.delta, self.count)

    def __post_init__(self) -> None:
        if self.epsilon is not None and len(self.epsilon) != self.count:
            raise ScenarioError(
                f"epsilon has {len(self.epsilon)} values; expected robots.count = "
                f"{self.count}"
            )


@dataclass(frozen=True)
class Noise:
    """The odometry noise model of eq. 3.2 (Thrun et al.): variances scale with alpha.

    alpha1..alpha4: rot->rot, trans->rot, trans->trans, rot->trans. A command is a
    (rotation, translation, rotation) triple; each part is perturbed by a zero-mean
    Gaussian whose variance is a weighted sum of the squared commanded parts. The
    kinematic plant takes this section as it is (``kinematic.OdometryNoise``).
    """

    alpha1: float = bound(0.0, min=0.0, max=L.MAX_NOISE)
    alpha2: float = bound(0.0, min=0.0, max=L.MAX_NOISE)
    alpha3: float = bound(0.0, min=0.0, max=L.MAX_NOISE)
    alpha4: float = bound(0.0, min=0.0, max=L.MAX_NOISE)

    @property
    def is_zero(self) -> bool:
        return not (self.alpha1 or self.alpha2 or self.alpha3 or self.alpha4)


@dataclass(frozen=True)
class Control:
    """The two-stage policy of eq. 2.14 / 3.3."""

    turn: float = bound(math.pi / 2, gt=0.0, max=2 * math.pi)
    saturation: float = bound(20.0, gt=0.0, inf=True)
    inverse_epsilon: bool = True
    unidirectional: bool = False
    dispersion: bool = False
    #: k > 0: least-squares open-loop control over k steps (eq. 2.17) instead of feedback
    horizon: int = bound(0, min=0, max=L.MAX_HORIZON)


@dataclass(frozen=True)
class Kinematic:
    """How the ``discrete`` engine runs a whole run (``run()``, ``assembly-sim run``).

    ``path``: ``"auto"`` takes the fused numba kernel (``kinematic.fast``) when the
    scenario is eligible: fixed goals, no obstacles, calibration, turning radius or
    least squares, no policy of the caller's; ``"plain"`` always runs the numpy plant
    command by command; ``"fast"`` insists on the kernel (a scenario it cannot serve is
    an error naming the key). The choice depends on the scenario alone, so a scenario
    and seed give the same bits on every machine. The kernel's noise comes from its own
    random stream: a noisy run gives other samples than ``"plain"`` with the same
    statistics; noise-free runs agree to ~1e-15. Stepping a run (``Run``, ``view``, the
    Gymnasium environments) always uses the plain path.
    """

    path: Literal["auto", "plain", "fast"] = "auto"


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
    ``plan = "auto"`` (goal only, physics): the automatic planner (``assembly_sim.planning``)
    writes ``shape``, ``points`` and ``phases`` from the parts' starts and targets, as
    timed phases; ``"closed"``: the same plan run by the closed-loop supervisor, which
    checks the parts at checkpoints and re-plans through the planner from the observed
    poses when one strays (``planning.closed``).
    """

    shape: Shape = "word"
    text: str = bound("ROBOTICS", chars=L.MAX_WORD)
    center: tuple[float, float] = (200.0, 60.0)
    width: float = bound(400.0, gt=0.0)
    height: float = bound(100.0, gt=0.0)
    radius: float = bound(1.0, gt=0.0)
    angle: float = 0.0
    points: tuple[tuple[float, float], ...] = ()
    heading: float = 0.0
    headings: Headings = "constant"
    phases: tuple[GoalPhase, ...] = bound((), items=L.MAX_PHASES)
    plan: Literal["none", "auto", "closed"] = "none"

    def __post_init__(self) -> None:
        # Spaces, controls and format characters (a zero-width space) draw no outline.
        if self.shape == "word" and not any(
                unicodedata.category(c)[0] not in "ZC" for c in self.text):
            raise ScenarioError(f'text is empty: {self.text!r} has no visible letter; shape = '
                                '"word" needs letters')


@dataclass(frozen=True)
class Record:
    """What the run keeps: ``error_samples`` points of the error curves (first and last
    step always included), and the poses every ``poses_every`` control steps (0 = only
    the start and the end; rendering sets it)."""

    error_samples: int = bound(2000, min=2, max=L.MAX_ERROR_SAMPLES)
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
    (``known``), all ones (``ones``, also without calibration: an uncalibrated policy), or
    one number per robot (e.g. written by ``assembly-sim hw calibrate``)."""

    enabled: bool = False
    gain: float = bound(0.1, gt=0.0, max=1.0)
    max_distance: float | None = bound(None, gt=0.0)
    initial: Literal["known", "ones"] | tuple[float, ...] = bound("known", gt=0.0)


@dataclass(frozen=True)
class Continuous:
    """The ``continuous`` engine (eq. 2.9 / 2.10): solve_ivp's RK45 from t = 0 to ``t_end``.

    ``u2`` is the turning rate: ``constant`` (u2 = 1, eq. 2.10) or ``cos_sqrt``
    (u2 = cos(sqrt(t)), sec. 3.1). Errors are kept at t = 0 and at ``samples`` times
    spaced logarithmically from 1 (t_end / 1000 if t_end <= 1) to ``t_end`` (Appendix A.1.1's
    ``logspace(0, 5, 1000)``).
    """

    t_end: float = bound(1e5, gt=0.0, max=L.MAX_T_END)
    rtol: float = bound(1e-7, gt=0.0, lt=1.0)
    atol: float = bound(1e-7, gt=0.0)
    u2: Literal["constant", "cos_sqrt"] = "cos_sqrt"
    samples: int = bound(1000, min=2, max=L.MAX_SAMPLES)


#: The hexagon's success thresholds: corner spread [length] and orientation error [deg]
#: (``config.parts``; the box and the demo's diamonds, ``THESIS_BOX`` and
#: ``THESIS_PARTS``, are defined there too).
SPREAD_TOL = HEXAGON_SPREAD_TOL
ANGLE_TOL_DEG = HEXAGON_ANGLE_TOL_DEG


@dataclass(frozen=True)
class Physics:
    """The ``physics`` engine: the pymunk assembly world of Appendix A.1.3.

    This section is the object the world and the plant take (``physics.PhysicsParams``
    is this class). The thesis does not print the robot radius or density; they are
    chosen (and tuned) so that the bundled hexagon scenario assembles.

    Attributes
    ----------
    friction : FRICTION, the top-down friction force [mass length / s^2] *and* torque
        [mass length^2 / s^2] of every dynamic body (the same number for both, as the
        original sets ``maxForce = maxTorque = FRICTION``). It sets the time scale only:
        without gravity, scaling friction by s^2 scales every velocity by s and every
        duration by 1 / s and leaves the paths unchanged (impulses go as sqrt(friction)).
        50 is the demo's value (issue 10): a quarter turn lasts ``sqrt(pi I / friction)``
        = 0.196 s = 11.7 steps at 60 Hz, a whole demo run ~96k steps (1.5 took ~534k).
    robot_radius : disc radius [length]. Robots start 2 apart, so it must be < 1. 0.6
        was tuned: 0.4 and 0.5 let the weak robots 0 and 1 slip past the bottom diamond
        in phase 4; 0.8 knocks diamonds over while the robots line up in phase 2.
    robot_density : robot mass per area [mass / length^2]; 3.0 gives m = 3.39 (0.59 of
        a diamond's 5.77) and I = m r^2 / 2 = 0.61. Tuned over 20 noisy seeds: light
        robots (density 1 at r = 0.5) push the diamonds too weakly, the robots lag and
        the hexagon does not close; density 2 (friction 1) closed 19 of 20, 3 all 20,
        4 (friction 2) all 20 but with corner spreads up to 0.27.
    part_density : part mass per area (the original's 0.2; a diamond weighs 5.77): of the
        ``physics.parts`` diamonds, and of every ``[[parts]]`` entry that gives no density.
    contact_friction : Coulomb friction coefficient of a robot-part or part-part contact
        (Box2D's default 0.2). pymunk multiplies the two shapes' coefficients, so each
        shape gets its square root. Walls are frictionless.
    dt : fixed physics time step [s]; the Box2D testbed ran at 60 Hz.
    iterations : solver iterations per step (pymunk's default 10; 5 closed 19 of 20
        noisy hexagon seeds).
    translate_gain : c, the fraction of the commanded distance the translation impulse
        aims for: ``J = sign(d) sqrt(2 |d| c friction m)`` travels ``c |d|`` (eps = 1).
    impulse_noise : relative standard deviation of a Gaussian factor ``1 + noise N(0, 1)``
        on every robot's impulse, drawn per robot and command (0 = noise free).
    impulse_solve : how a robot's continuous-time impulse becomes its start speed under
        fixed steps (``physics.plant``). ``"box2d"``: the speed whose pymunk slide (or
        turn) is the one Box2D makes of that impulse at this ``dt`` (Box2D applies
        friction before it moves a body, pymunk after, so pymunk alone overshoots by
        ~1/n and Box2D undershoots by ~1/n, n = steps to stop), i.e. free robots move as
        in the thesis' testbed; ``"continuous"``: the continuous-time turn and slide
        exactly (``eps^2 phi``, ``eps^2 c d``); ``"none"``: the impulse as it is.
        ``"continuous"`` fails the noise-free hexagon: robot 5 (eps^2 = 2.007) then turns
        180.6 degrees per quarter turn and can hardly steer (17 of 20 noisy seeds close).
    wait : a command lasts ``wait_factor J / friction`` seconds of the nominal impulse J:
        ``"abs"`` with |J|; ``"signed"`` with the signed J, as ``Assemble::Step``, so
        after a backward translation (tf < 0) the next command comes one frame later,
        onto moving robots (24 % fewer steps; 20 of 20 noisy seeds close, but with
        spreads up to 0.28 of the 0.3 tolerance against 0.07 with ``"abs"``).
    wait_factor : default ``1 + robots.delta`` (the thesis' ``1 + DELTA`` = 1.5; its
        largest eps is 1.42).
    sleep_time : seconds a body must rest before chipmunk puts it to sleep (``inf``:
        never). Sleeping skips resting bodies (faster with many idle parts) and changes
        the contact history (0.1 closed 19 of 20 noisy hexagon seeds).
    collision_slop : allowed shape overlap [length]; pymunk's default 0.1 would let the
        diamonds interpenetrate by a third of the assembly tolerance, so it is smaller.
    goal_steps_per_control_step : goal-trajectory steps per control step (2: one per
        command, as the original).
    phase_start : where a goal phase starts (``goals.trajectory.GoalPlan``):
        ``"last_goal"``, the goal at the previous phase's last step ``until - 1`` as the
        C++ loops do; ``"segment_end"``, the previous segment's end point (0.10 off the
        C++ plan from goal step 800 on).
    box : (x_min, y_min, x_max, y_max) of the closed box [length].
    parts : shorthand: one ``[x, y, angle]`` per demo diamond, any number (default: the
        thesis' three). ``[[parts]]`` tables describe parts of any shape, with targets
        (``config.parts``); give one or the other. Three diamonds without targets are
        judged as a hexagon anywhere (the ``assembly`` block).
    spread_tol, angle_tol_deg : the hexagon's shape thresholds [length], [deg] (corner
        spread and orientation error; ``[[targets]]`` of kind ``hexagon``).
    """

    friction: float = bound(50.0, gt=0.0)
    robot_radius: float = bound(0.6, gt=0.0)
    robot_density: float = bound(3.0, gt=0.0)
    part_density: float = bound(0.2, gt=0.0)
    contact_friction: float = bound(0.2, min=0.0)
    dt: float = bound(1.0 / 60.0, gt=0.0)
    iterations: int = bound(10, min=1, max=L.MAX_ITERATIONS)
    translate_gain: float = bound(0.8, gt=0.0, max=10.0)
    impulse_noise: float = bound(0.0, min=0.0)
    impulse_solve: Literal["box2d", "continuous", "none"] = "box2d"
    wait: Literal["abs", "signed"] = "abs"
    wait_factor: float | None = bound(None, gt=0.0)
    sleep_time: float = bound(math.inf, gt=0.0, inf=True)
    collision_slop: float = bound(0.01, min=0.0)
    goal_steps_per_control_step: int = bound(2, min=1, max=L.MAX_GOAL_STEPS_PER_CONTROL_STEP)
    phase_start: Literal["last_goal", "segment_end"] = "last_goal"
    box: tuple[float, float, float, float] = THESIS_BOX
    parts: tuple[tuple[float, float, float], ...] | None = bound(None, items=L.MAX_PARTS)
    spread_tol: float = bound(SPREAD_TOL, gt=0.0)
    angle_tol_deg: float = bound(ANGLE_TOL_DEG, gt=0.0)

    def __post_init__(self) -> None:
        check_fields(self, "physics")

    def wait_factor_for(self, delta: float = 0.5) -> float:
        """The wait factor: ``wait_factor``, else ``1 + delta`` (``robots.delta``)."""
        return self.wait_factor if self.wait_factor is not None else 1.0 + delta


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
    ``timing``: ``"firmware"`` waits as above, so every motion ends before the next packet;
    ``"matlab"`` runs the thesis' loop: a straight first (``CL.state = 1``), then the turn,
    and a fixed 3.0 s after every command, which cuts longer motions short.
    ``workspace_ft``: mocap bodies outside ``|x| < x_lim, |y| < y_lim`` [ft] are ignored
    (the MATLAB's ``xLim = 12, yLim = 16``); ``[]``: no limit. ``mocap_up_axis``: ``"y"``
    (OptiTrack's default; floor = x, -z) or ``"z"``. A robot not tracked for longer than
    ``stale_after`` [s] pauses commanding; ``on_stale = "pause"`` resumes when it is back
    (stopping after ``stale_limit`` s), ``"stop"`` ends the run at once (exit code 3).
    """

    links: tuple[str, ...] = ("loop://",)
    baud: int = bound(57600, min=1, max=L.MAX_BAUD)
    mocap_port: int = bound(3500, min=1, max=65535)
    mocap_host: str = bound("127.0.0.1", chars=253)  # the longest DNS name
    mocap_format: Literal["relay", "natnet"] = "relay"
    mocap_timeout: float = bound(1.0, gt=0.0, max=60.0)
    rigid_bodies: tuple[int, ...] = bound((), min=1, max=L.MAX_RIGID_BODY_ID)
    wheel_diameters_mm: tuple[float, ...] = bound((), gt=0.0, max=L.MAX_WHEEL_MM)
    nominal_diameter_mm: float = bound(101.6, gt=0.0, max=L.MAX_WHEEL_MM)
    ticks_per_rev: int = bound(564, min=1, max=L.MAX_TICKS_PER_REV)
    wheel_base_mm: float = bound(138.86, gt=0.0, max=L.MAX_WHEEL_MM)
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
    timing: Literal["firmware", "matlab"] = "firmware"
    workspace_ft: tuple[float, ...] = bound((12.0, 16.0), gt=0.0)
    mocap_up_axis: Literal["y", "z"] = "y"
    stale_after: float = bound(0.5, gt=0.0, max=60.0)
    on_stale: Literal["pause", "stop"] = "pause"
    stale_limit: float = bound(30.0, gt=0.0, max=86400.0)

    def __post_init__(self) -> None:
        if len(self.workspace_ft) not in (0, 2):
            raise ScenarioError(f"workspace_ft has {len(self.workspace_ft)} entries; expected "
                                "[x_lim, y_lim] in feet, or [] for no limit")
        if not self.links:
            raise ScenarioError("links is empty; give one serial port or URL per robot or one "
                                "for all")
        if len(set(self.rigid_bodies)) != len(self.rigid_bodies):
            raise ScenarioError(f"rigid_bodies has repeated ids: {list(self.rigid_bodies)}")


@dataclass(frozen=True)
class Scenario:
    """One experiment: which plant, which ensemble, which task, which policy."""

    name: str = bound(chars=L.MAX_NAME)
    description: str = ""
    #: one of the registry's engines (``core.registry.ENGINES``)
    engine: str = bound(DEFAULT_ENGINE, choices=tuple(ENGINES))
    seed: int = bound(0, min=0, max=L.MAX_SEED)
    steps: int = bound(1000, min=1, max=L.MAX_CONTROL_STEPS)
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
    obstacles: tuple[Obstacle, ...] = bound((), items=L.MAX_OBSTACLES)
    avoidance: Avoidance = field(default_factory=Avoidance)
    calibration: Calibration = field(default_factory=Calibration)
    kinematic: Kinematic = field(default_factory=Kinematic)
    #: physics: the parts (``config.parts``); without them ``physics.parts`` diamonds
    parts: tuple[Part, ...] = bound((), items=L.MAX_PARTS)
    #: physics: group targets of the parts
    targets: tuple[Target, ...] = bound((), items=L.MAX_PARTS)
    #: physics: thresholds of closed-loop execution (anchored goal segments)
    supervisor: Supervisor = field(default_factory=Supervisor)

    def __post_init__(self) -> None:
        check_scenario(self)

    def with_changes(self, changes: Mapping[str, Any] | None = None, **top: Any) -> Scenario:
        """A validated copy with keys replaced (see :func:`with_changes`)."""
        return with_changes(self, changes, **top)


def takes_words(hint: Any) -> bool:
    """Whether a key of type ``hint`` accepts a bare word (a string or a choice), also as
    one arm of a union (``calibration.initial``: ``"known"``, ``"ones"`` or numbers).

    >>> takes_words(str), takes_words(Literal["known", "ones"] | tuple[float, ...])
    (True, True)
    >>> takes_words(float | None)
    False
    """
    if hint is str or get_origin(hint) is Literal:
        return True
    return get_origin(hint) in (types.UnionType, typing.Union) and any(
        takes_words(arg) for arg in get_args(hint))


def toml_loads(text: str) -> dict[str, Any]:
    """``tomllib.loads``, with every syntax problem a ``TOMLDecodeError``.

    tomllib reads a decimal integer with ``int()``, which raises a plain ``ValueError``
    beyond ``sys.get_int_max_str_digits()`` digits; that is a bad file, not a bug.
    """
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        raise
    except ValueError:
        raise tomllib.TOMLDecodeError(f"an integer has more than "
                                      f"{sys.get_int_max_str_digits()} digits") from None


def parse_value(text: str, hint: Any, where: str) -> Any:
    """One value in ``--set`` syntax, typed by its key's ``hint``: TOML, or a bare word for
    a key that takes strings (``start.text=ROBOT``). The one parser of ``--set``,
    ``--grid`` and sweep values; ``where`` starts its one-line errors.

    An integer for a float key becomes a float, so a sweep row shows the value the run
    used. Lists stay lists.

    >>> parse_value("[1, 2]", tuple[float, float], "--set start.center")
    [1, 2]
    >>> parse_value("3", float, "--set noise.alpha1"), parse_value("AB", str, "--set start.text")
    (3.0, 'AB')
    """
    if "\n" in text or "\r" in text:
        raise ScenarioError(f"{where}: a value must be on one line")
    try:
        value = toml_loads(f"v = {text}")["v"]
    except RecursionError:
        raise ScenarioError(f"{where}: the value is nested too deeply") from None
    except tomllib.TOMLDecodeError:
        if takes_words(hint):
            return text
        raise ScenarioError(f"{where}: {text!r} is not {describe(hint)}") from None
    floats = (float, float | None)
    if hint in floats and isinstance(value, int) and not isinstance(value, bool):
        try:
            value = float(value)
        except OverflowError:  # 10**400: left for the key's range check to name
            pass
    return value


def key_type(key: str, origin: str) -> Any:
    """The type hint of scenario key ``key`` (dotted), or a one-line ``ScenarioError``
    ``"{origin}: unknown key ..."`` with the closest known key.

    >>> key_type("noise.alpha1", "--set")
    <class 'float'>
    >>> key_type("robots.cout", "--set")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    assembly_sim...ScenarioError: --set: unknown key 'robots.cout'; did you mean 'robots.count'?
    """
    try:
        return value_type_of(Scenario, key)
    except KeyError:
        close = difflib.get_close_matches(key, _known_keys(key), n=1)
        hint_text = f"; did you mean {close[0]!r}?" if close else ""
        raise ScenarioError(f"{origin}: unknown key {key!r}{hint_text}") from None


def _known_keys(key: str) -> list[str]:
    """The dotted keys to suggest for ``key``; with an index (``obstacles.0.radus``), the
    keys of that entry (``obstacles.0.radius``) too."""
    keys = dotted_keys(Scenario)
    parts = key.split(".")
    for i, part in enumerate(parts):
        if part.isdecimal() and i:
            prefix = ".".join(parts[:i + 1])
            try:
                entry = value_type_of(Scenario, prefix)
            except KeyError:
                break
            if isinstance(entry, type) and dataclasses.is_dataclass(entry):
                keys += [f"{prefix}.{k}" for k in dotted_keys(entry)]
            break
    return keys


def _assign(table: dict[str, Any], key: str, value: Any, origin: str) -> None:
    """Set dotted ``key`` in a raw table; a whole-number part indexes an existing list
    entry (``obstacles.0.radius``)."""
    *parents, leaf = key.split(".")
    node: Any = table
    for i, part in enumerate(parents):
        if isinstance(node, list):
            node = node[_index(node, part, ".".join(parents[:i]), key, origin)]
        else:
            below = (parents[i + 1:] + [leaf])[0]
            node = node.setdefault(part, [] if below.isdecimal() else {})
        if not isinstance(node, (dict, list)):
            raise ScenarioError(f"{origin} {key}: {part!r} is not a table in the scenario")
    if isinstance(node, list):
        node[_index(node, leaf, ".".join(parents), key, origin)] = value
    else:
        node[leaf] = value


def _index(entries: list[Any], part: str, name: str, key: str, origin: str) -> int:
    """``part`` as an index of the existing ``entries`` of list ``name``, or a one-line
    error showing how to give the whole list inline."""
    index = int(part)
    if index < len(entries):
        return index
    have = f"{len(entries)} entries (0..{len(entries) - 1})" if entries else "no entries"
    raise ScenarioError(f"{origin} {key}: {name} has {have}, so index {index} names none; "
                        f"to give the whole list, write it inline: {_inline_example(name)}")


def _inline_example(name: str) -> str:
    """``--set "obstacles=[{x=1, y=2, radius=3}]"``: the inline form of list ``name``."""
    examples = {"obstacles": "{x=1, y=2, radius=3}", "parts": "{start=[0, 0, 0]}",
                "targets": '{kind="hexagon", parts=[0, 1, 2]}'}
    text = f"{name}=[{examples.get(name, '...')}]"
    return f"--set '{text}'" if '"' in text else f'--set "{text}"'


def apply_override(table: dict[str, Any], assignment: str) -> str:
    """Apply one ``KEY=VALUE`` string (the CLI's ``--set``) to a raw scenario table; return
    the key."""
    key, sep, text = assignment.partition("=")
    key = key.strip()
    if any(c != "\t" and unicodedata.category(c) == "Cc" for c in assignment):
        # TOML would read a line break as the end of the value and drop the rest silently
        raise ScenarioError(f"--set {assignment!r}: holds a line break or another control "
                            "character; give the value on one line")
    if not sep or not key:
        raise ScenarioError(f"--set {assignment!r}: expected KEY=VALUE, e.g. robots.count=60")
    hint = key_type(key, "--set")
    _assign(table, key, parse_value(text.strip(), hint, f"--set {key}={text.strip()}"), "--set")
    return key


#: Overrides: a mapping of dotted keys to typed values, or the CLI's ``KEY=VALUE`` strings.
Overrides = Mapping[str, Any] | Sequence[str]


def apply_overrides(table: dict[str, Any], overrides: Overrides) -> list[str]:
    """Apply ``overrides`` to a raw scenario table, in place (validated when parsed);
    return the dotted keys they set."""
    if isinstance(overrides, Mapping):
        for key, value in overrides.items():
            key_type(key, "override")
            _assign(table, key, _plain(value), "override")
        return list(overrides)
    if isinstance(overrides, str):
        overrides = (overrides,)
    return [apply_override(table, assignment) for assignment in overrides]


def _plain(value: Any) -> Any:
    """Typed override values as TOML would give them (tuples as lists, numpy as Python)."""
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _raw_table(text: str, source: str, overrides: Overrides) -> tuple[dict[str, Any], list[str]]:
    """The scenario file's table with ``overrides`` applied, and the keys they set."""
    try:
        table = toml_loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ScenarioError(f"{source}: not valid TOML: {err}") from None
    except RecursionError:  # tomllib recurses once per level of [ and {
        raise ScenarioError(f"{source}: not valid TOML: arrays or tables nested too deeply")\
            from None
    return table, apply_overrides(table, overrides)


def _build(table: dict[str, Any], source: str, overridden: Sequence[str]) -> Scenario:
    """Parse a raw table; then every key it sets must have an effect (``check_effect``)."""
    try:
        scenario: Scenario = parse(Scenario, table, source)
    except RecursionError:
        raise ScenarioError(f"{source}: values nested too deeply") from None
    try:
        check_effect(scenario, given_keys(table), overridden)
    except ScenarioError as err:
        raise ScenarioError(f"{source}: {err}") from None
    return scenario


def loads(text: str, source: str = "<string>", overrides: Overrides = ()) -> Scenario:
    """Parse scenario TOML ``text``; ``source`` names it in error messages.

    Every key the text or ``overrides`` set must have an effect on the scenario (a
    one-line ``ScenarioError`` otherwise, ``config.validation.EFFECTS``); defaults are
    never checked.
    """
    table, overridden = _raw_table(text, source, overrides)
    return _build(table, source, overridden)


def given_keys(table: Mapping[str, Any], cls: type | None = None,
               prefix: str = "") -> list[str]:
    """The dotted keys a raw scenario table sets, in order: sections are walked into,
    anything else (a value, a list of tables such as ``[[parts]]``) is one key.

    >>> given_keys({"seed": 1, "robots": {"count": 3}, "obstacles": [{"x": 0}]})
    ['seed', 'robots.count', 'obstacles']
    """
    from .schema import _hints, _section_hint

    hints = _hints(cls or Scenario)
    keys: list[str] = []
    for name, value in table.items():
        full = f"{prefix}{name}"
        section = _section_hint(hints.get(name))
        if section is not None and isinstance(value, Mapping):
            keys.extend(given_keys(value, section, f"{full}."))
        else:
            keys.append(full)
    return keys


def load(source: str | Path, overrides: Overrides = ()) -> Scenario:
    """Load and validate a scenario file, or a bundled scenario by name, with overrides.

    ``source`` is a path to a TOML file, or the name of a bundled scenario
    (``assembly_hexagon``, ``thesis/least_squares``; ``assembly-sim list`` shows them).
    ``overrides`` maps dotted keys to values (``{"noise.alpha1": 0.01}``) or lists the
    CLI's ``"KEY=VALUE"`` strings; either way the result is validated as a whole.
    """
    from .bundled import read_scenario_text

    text, origin = read_scenario_text(source)
    return loads(text, origin, overrides)


def add_scenario_arguments(parser: argparse.ArgumentParser) -> None:
    """Add a command's ``SCENARIO``, ``--seed``, ``--steps`` and ``--set``, the options
    :func:`load_command_line` reads."""
    parser.add_argument("scenario",
                        help="scenario file, or a bundled name (see `assembly-sim list`)")
    parser.add_argument("--seed", type=int, help="override the scenario's seed")
    parser.add_argument("--steps", type=int, help="override the number of control steps")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE",
                        help="override any scenario key by its dotted name, e.g. --set "
                             "robots.count=60")


def load_command_line(source: str | Path, sets: Sequence[str] | None = None,
                      seed: int | None = None, steps: int | None = None,
                      given: Iterable[str] = ()) -> Scenario:
    """:func:`load` as a command's options ask: ``--set`` overrides, then ``--seed`` and
    ``--steps`` (after them, so they win over a ``--set`` of the same key); then each
    option in ``given`` (``"--steps"``, ``"view"``, ...) that does not apply to the
    scenario's engine is a one-line ``ScenarioError`` (:func:`core.registry.check_options`).
    """
    from .bundled import read_scenario_text

    overrides = list(sets or ())
    overrides += [f"{key}={value}" for key, value in (("seed", seed), ("steps", steps))
                  if value is not None]
    text, origin = read_scenario_text(source)
    table, overridden = _raw_table(text, origin, tuple(overrides))
    # the option's own message (e.g. --steps on the continuous engine) before the keys'
    engine = table.get("engine", DEFAULT_ENGINE)
    check_options(engine if isinstance(engine, str) else DEFAULT_ENGINE, given)
    return _build(table, origin, overridden)


def _table_value(value: Any, json_safe: bool) -> Any:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _table_value(getattr(value, f.name), json_safe)
                for f in dataclasses.fields(value)
                if getattr(value, f.name) is not None}
    if isinstance(value, tuple):
        return [_table_value(v, json_safe) for v in value]
    if json_safe and isinstance(value, float) and not math.isfinite(value):
        return str(value)  # "inf": JSON has no infinity, TOML reads it back
    return value


def scenario_table(scenario: Scenario, json_safe: bool = False) -> dict[str, Any]:
    """Every key of ``scenario`` as a nested table (``None`` values left out).

    ``loads`` of this table gives the same scenario back. ``json_safe`` writes infinite
    numbers as the strings ``"inf"`` / ``"-inf"``, which JSON can hold.
    """
    table = _table_value(scenario, json_safe)
    assert isinstance(table, dict)
    return table


def with_changes(scenario: Scenario, changes: Mapping[str, Any] | None = None,
                 **top: Any) -> Scenario:
    """A validated copy of ``scenario`` with keys replaced.

    ``changes`` maps dotted keys to values (``{"physics.impulse_noise": 0.1}``); keyword
    arguments replace top-level keys (``seed=3``). Unlike ``dataclasses.replace``, the
    copy is checked as a whole, exactly as a loaded scenario is.
    """
    table = scenario_table(scenario)
    apply_overrides(table, {**(changes or {}), **top})
    return parse(Scenario, table, f"{scenario.name} (changed)")
