"""The engine registry: the one table that names every engine.

Each entry says where the engine's code is (a ``"module:function"`` string, resolved only
when a run needs it, as Gymnasium's registry does), which scenario features it supports,
and which cross-key check its scenarios get. Validation, the run loop, the CLI and the
renderer all read this table; an engine's name appears nowhere else. Resolving the check
imports no plant package, so loading a scenario never loads pymunk, scipy or pyserial.

Adding an engine is one module with a builder plus one entry here. An engine may also
name a fast path (:class:`FastPath`): whole runs of the scenarios it serves, without the
per-command loop; :func:`fast_path` decides, from the scenario alone, whether a run takes it.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

__all__ = ["DEFAULT_ENGINE", "ENGINES", "FEATURES", "HARDWARE_ENGINE", "EngineSpec", "FastPath",
           "check_options", "engine", "fast_blocker", "fast_path", "resolve"]

#: Every scenario feature an engine may or may not support (see ``config.validation``).
FEATURES = (
    "noise",
    "control.horizon",
    "goal.shape = 'trajectory'",
    "goal.shape = 'mean'",
    "obstacles",
    "calibration.enabled",
    "robots.turning_radius",
    "[[parts]]",
    "anchored goal segments",
)
#: Features of plants that have parts.
_PARTS = frozenset({"[[parts]]", "anchored goal segments"})


@dataclass(frozen=True)
class FastPath:
    """An engine's fast path: ``"module:function"`` strings, resolved when a run needs them.

    Attributes
    ----------
    run : ``run(scenario, *, error_steps, pose_steps, progress=None, threads=None) -> Trace``,
        the whole run; the history has the run loop's keys.
    blocker : ``blocker(scenario) -> str | None``: the first scenario key that needs the
        plain path, or None; must import nothing heavy (it runs when a scenario loads).
    batch : ``batch(scenarios, *, error_steps, pose_steps, threads=None) -> list[Trace]``,
        several runs in one call, each identical to its run alone.
    batch_key : ``batch_key(scenario) -> hashable``: runs with equal keys can share a batch.
    """

    run: str
    blocker: str
    batch: str | None = None
    batch_key: str | None = None


@dataclass(frozen=True)
class EngineSpec:
    """One engine.

    Attributes
    ----------
    name : the scenario's ``engine`` value.
    entry : ``"module:function"``. For ``kind = "commands"`` it is
        ``build(scenario, rng) -> core.contracts.Setup``, driven command by command by
        the run loop; for ``kind = "trace"`` it is ``trace(scenario, rng) -> Trace``, an
        engine that integrates in its own loop (continuous time).
    features : the :data:`FEATURES` it supports.
    check : ``"module:function"`` of its own scenario check, ``check(scenario)`` raising
        ``ScenarioError``; it must import no plant package.
    instead : per unsupported feature, what this engine offers instead (error hint).
    time_axis : what one sample of its error curves is, for axis labels.
    options : command-line options that do not apply to this engine, each with what to
        do instead; giving one is a one-line error (``assembly-sim run``, ``check``,
        ``render``, ``view``).
    description : one line for ``assembly-sim list`` and the README.
    fast : its fast path, if it has one (taken as the scenario's ``kinematic.path`` says).
    """

    name: str
    entry: str
    kind: Literal["commands", "trace"] = "commands"
    features: frozenset[str] = frozenset()
    check: str | None = None
    instead: Mapping[str, str] = field(default_factory=dict)
    time_axis: str = "control step"
    options: Mapping[str, str] = field(default_factory=dict)
    description: str = ""
    fast: FastPath | None = None

    def load(self) -> Callable[..., Any]:
        """The engine's entry point (imports its package)."""
        return resolve(self.entry)


def resolve(reference: str) -> Callable[..., Any]:
    """The object named by ``"package.module:attribute"``."""
    module, _, attribute = reference.partition(":")
    target: Callable[..., Any] = getattr(importlib.import_module(module), attribute)
    return target


_ALL_GOALS = frozenset({"goal.shape = 'trajectory'", "obstacles", "calibration.enabled"})

#: The engine the ``hw`` commands drive (``assembly_sim.hw_command``): the Segbot fleet.
HARDWARE_ENGINE = "segbot"

ENGINES: dict[str, EngineSpec] = {
    spec.name: spec
    for spec in (
        EngineSpec(
            "discrete", "assembly_sim.kinematic.engine:build_discrete",
            features=frozenset(FEATURES) - _PARTS,
            description="kinematic unicycles, eq. 2.15 with odometry noise (numpy; a fused "
                        "numba kernel for the core policy)",
            check="assembly_sim.config.checks:check_discrete",
            fast=FastPath(
                run="assembly_sim.kinematic.fast.runner:run_fast",
                blocker="assembly_sim.kinematic.fast.eligibility:blocker",
                batch="assembly_sim.kinematic.fast.runner:run_fast_batch",
                batch_key="assembly_sim.kinematic.fast.runner:batch_key",
            ),
        ),
        EngineSpec(
            "continuous", "assembly_sim.kinematic.continuous:continuous_trace", kind="trace",
            time_axis="solver sample", check="assembly_sim.config.checks:check_continuous",
            options={"--steps": "it integrates to continuous.t_end and samples it "
                                "continuous.samples times; set those with --set",
                     "view": "it integrates in one solver call, so there is no run to step "
                             "through; run it and use render or plot"},
            description="continuous-time unicycles, eq. 2.9 / 2.10 (scipy RK45)",
        ),
        EngineSpec(
            "physics", "assembly_sim.physics.engine:build_physics",
            features=_ALL_GOALS | _PARTS, check="assembly_sim.config.checks:check_physics",
            instead={"noise": "; use physics.impulse_noise"},
            options={"--trails": "its frames draw the discs and the parts; plot --kind "
                                 "trajectories draws the paths",
                     "--glyph": "its robots are always drawn as discs"},
            description="pymunk world: disc robots push parts by impulses (Box2D demo)",
        ),
        EngineSpec(
            HARDWARE_ENGINE, "assembly_sim.hardware.engine:build_segbot",
            features=_ALL_GOALS | {"goal.shape = 'mean'"},
            check="assembly_sim.config.checks:check_hardware",
            instead={"noise": "; the emulated fleet has hardware.slip and hardware.mocap_noise"},
            description="Segbot robots over serial radio with mocap feedback, or emulated",
        ),
    )
}

DEFAULT_ENGINE = "discrete"


def engine(name: str) -> EngineSpec:
    """The registry entry of engine ``name`` (``KeyError`` if there is none)."""
    return ENGINES[name]


def fast_blocker(scenario: Any) -> str | None:
    """Why ``scenario`` cannot take its engine's fast path (a key, worded), or None."""
    spec = ENGINES[scenario.engine]
    if spec.fast is None:
        return f"engine {spec.name!r} has no fast path"
    why: str | None = resolve(spec.fast.blocker)(scenario)
    return why


def fast_path(scenario: Any, policy: Any = None) -> FastPath | None:
    """The fast path a run of ``scenario`` takes, or None for the plain path.

    ``kinematic.path``: ``"plain"`` never takes it; ``"auto"`` takes it when the scenario
    is eligible (:func:`fast_blocker`) and no policy of the caller's replaces the engine's;
    ``"fast"`` takes it or raises a one-line ``ScenarioError`` naming what needs the plain
    path. The choice depends on the scenario alone, never on the machine.
    """
    from .errors import ScenarioError

    path = scenario.kinematic.path
    if path == "plain":
        return None
    why = fast_blocker(scenario)
    if why is None and policy is not None:
        why = "a policy of your own (run(scenario, policy=...))"
    if why is not None:
        if path == "fast":
            raise ScenarioError(f"kinematic.path = 'fast': {why} needs the plain path; set "
                                "kinematic.path = 'auto' or 'plain'")
        return None
    return ENGINES[scenario.engine].fast


def check_options(name: str, given: Iterable[str]) -> None:
    """Refuse, in one line, a command-line option that does not apply to engine ``name``.

    >>> check_options("continuous", ["--seed"])
    >>> check_options("continuous", ["--steps"])  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    assembly_sim.core.errors.ScenarioError: --steps does not apply to the continuous engine: ...
    """
    from .errors import ScenarioError

    spec = ENGINES.get(name)
    for option in given:
        if spec is not None and option in spec.options:
            raise ScenarioError(f"{option} does not apply to the {name} engine: "
                                f"{spec.options[option]}")
