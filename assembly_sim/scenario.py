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

from .schema import ScenarioError, bound, describe, dotted_keys, parse, value_type_of

__all__ = [
    "Continuous",
    "Control",
    "Formation",
    "Noise",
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

    def __post_init__(self) -> None:
        if self.epsilon is not None and len(self.epsilon) != self.count:
            raise ScenarioError(
                f"robots.epsilon has {len(self.epsilon)} values; expected robots.count = "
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
    saturation: float = bound(20.0, gt=0.0)
    inverse_epsilon: bool = True
    unidirectional: bool = False
    dispersion: bool = False
    #: k > 0: least-squares open-loop control over k steps (eq. 2.17) instead of feedback
    horizon: int = bound(0, min=0)


Shape = Literal["word", "line", "box", "circle", "grid", "point", "points"]
Headings = Literal["constant", "random", "polar"]


@dataclass(frozen=True)
class Formation:
    """Where robots start, or where their goals are.

    ``word`` samples ``text`` along its glyph outlines, ``width`` wide; ``line`` is
    ``width`` long at ``angle``; ``box`` is the outline and ``grid`` the filled rectangle
    ``width`` x ``height``; ``circle`` has ``radius``; ``point`` puts every robot at
    ``center``; ``points`` lists one (x, y) per robot. All are centred on ``center``.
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

    def __post_init__(self) -> None:
        if self.shape == "word" and not self.text.strip():
            raise ScenarioError("text is empty; a word formation needs letters")


@dataclass(frozen=True)
class Record:
    """What the run keeps: ``error_samples`` points of the error curves (first and last
    step always included), and the poses every ``poses_every`` control steps (0 = only
    the start and the end; rendering sets it)."""

    error_samples: int = bound(2000, min=2)
    poses_every: int = bound(0, min=0)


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


@dataclass(frozen=True)
class Scenario:
    """One experiment: which plant, which ensemble, which task, which policy."""

    name: str
    description: str = ""
    engine: Literal["discrete", "continuous"] = "discrete"
    seed: int = bound(0, min=0)
    steps: int = bound(1000, min=1)
    robots: Robots = field(default_factory=Robots)
    noise: Noise = field(default_factory=Noise)
    control: Control = field(default_factory=Control)
    start: Formation = field(default_factory=Formation)
    goal: Formation = field(
        default_factory=lambda: Formation(text="ILLINOIS", center=(200.0, 180.0))
    )
    record: Record = field(default_factory=Record)
    continuous: Continuous = field(default_factory=Continuous)

    def __post_init__(self) -> None:
        for key in ("start", "goal"):
            formation = getattr(self, key)
            if formation.shape == "points" and len(formation.points) != self.robots.count:
                raise ScenarioError(
                    f"{key}.points has {len(formation.points)} points; expected robots.count"
                    f" = {self.robots.count}"
                )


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
