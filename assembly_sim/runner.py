"""The run loop: observe, let the policy pick ONE command, let the plant execute it.

``run(scenario)`` is the library's entry point and what ``assembly-sim run`` calls. It makes
the only random generator of the run from the scenario's seed and passes it down.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import __version__
from .commands import Command
from .control import lyapunov, mean_distance, mean_squared
from .formations import formation_headings, formation_points
from .kinematic import KinematicEnsemble, OdometryNoise
from .plant import Plant
from .policy import EnsemblePolicy, Observation
from .scenario import Robots, Scenario

__all__ = [
    "Goals", "Result", "Setup", "Trace", "epsilons", "run", "run_commands", "run_setup",
    "sample_steps", "summarize",
]

Progress = Callable[[int], None]
Poses = tuple[np.ndarray, np.ndarray, np.ndarray]
#: Called after every command with the poses before and after it (calibration, clearance).
StepObserver = Callable[[Command, Poses, Poses], None]


def epsilons(robots: Robots) -> np.ndarray:
    """The robots' true wheel scales: the explicit list, else ``linspace(1-d, 1+d, n)``.

    A single robot gets the nominal eps = 1 (the middle of the range), not 1 - delta.
    """
    if robots.epsilon is not None:
        return np.array(robots.epsilon, dtype=float)
    if robots.count == 1:
        return np.ones(1)
    return np.linspace(1.0 - robots.delta, 1.0 + robots.delta, robots.count)


class Goals:
    """Goals per control step: fixed ``(n, 2)``, or a trajectory ``(T, n, 2)``.

    Step k uses ``trajectory[min(k, T - 1)]``: a trajectory holds its last goal. Goals
    that depend on the ensemble (e.g. its mean, ``tracking.EnsembleMean``) have the same
    ``at(step, poses)`` and read the measured ``poses``; these fixed ones ignore them.
    """

    def __init__(self, points: np.ndarray) -> None:
        points = np.asarray(points, dtype=float)
        if points.ndim == 2:
            points = points[None]
        if points.ndim != 3 or points.shape[-1] != 2:
            raise ValueError("goals must have shape (n, 2) or (T, n, 2)")
        self.trajectory = points

    @property
    def moving(self) -> bool:
        return len(self.trajectory) > 1

    def at(self, step: int, poses: Poses | None = None) -> np.ndarray:
        return self.trajectory[min(step, len(self.trajectory) - 1)]


@dataclass
class Setup:
    """What an engine builds from a scenario: a plant, its goals and the policy."""

    plant: Plant
    policy: EnsemblePolicy
    goals: Goals
    eps: np.ndarray
    #: extra summary entries, computed after the run (e.g. part poses, assembly metric)
    report: Callable[[], dict[str, Any]] = field(default=lambda: {})
    #: extra arrays to record with each pose sample (e.g. part poses for rendering)
    snapshot: Callable[[], dict[str, np.ndarray]] | None = None
    #: called after every command as ``observer(command, poses_before, poses_after)``
    observers: tuple[StepObserver, ...] = ()


@dataclass
class Result:
    """A finished run: ``summary`` (JSON-ready) and ``history`` (arrays for history.npz)."""

    summary: dict[str, Any]
    history: dict[str, np.ndarray]


def sample_steps(steps: int, samples: int) -> np.ndarray:
    """At most ``samples`` control steps in 0..steps, first and last always included."""
    return np.unique(np.linspace(0, steps, min(samples, steps + 1)).round().astype(int))


def policy_for(scenario: Scenario, eps: np.ndarray) -> EnsemblePolicy:
    """The scenario's ``[control]`` as a policy that believes the robots' eps are ``eps``."""
    c = scenario.control
    return EnsemblePolicy(
        eps,
        turn=c.turn,
        saturation=c.saturation,
        inverse_epsilon=c.inverse_epsilon,
        unidirectional=c.unidirectional,
        dispersion=c.dispersion,
    )


def build_discrete(scenario: Scenario, rng: np.random.Generator) -> Setup:
    """The kinematic ensemble of a ``discrete`` scenario."""
    from .extensions import extend, goals_for

    n = scenario.robots.count
    start = formation_points(scenario.start, n)
    theta = formation_headings(scenario.start, start, rng)
    goal = goals_for(scenario)
    eps = epsilons(scenario.robots)
    noise = OdometryNoise(**vars(scenario.noise))
    plant = KinematicEnsemble(start[:, 0], start[:, 1], theta, eps, noise, rng)
    c = scenario.control
    if c.horizon:
        from .least_squares import OpenLoopPolicy

        ols = OpenLoopPolicy(eps, c.horizon, c.turn)
        return Setup(plant=plant, policy=ols, goals=goal, eps=eps,  # type: ignore[arg-type]
                     report=ols.report)
    return extend(scenario, Setup(plant=plant, policy=policy_for(scenario, eps), goals=goal,
                                  eps=eps))


def build_physics(scenario: Scenario, rng: np.random.Generator) -> Setup:
    """The pymunk assembly world of a ``physics`` scenario (pymunk is imported only here)."""
    from .physics.engine import build_physics as build

    return build(scenario, rng)


def build_segbot(scenario: Scenario, rng: np.random.Generator) -> Setup:
    """The Segbot fleet of a ``segbot`` scenario, real or emulated (pyserial lazily)."""
    from .hardware.engine import build_segbot as build

    return build(scenario, rng)


BUILDERS: dict[str, Callable[[Scenario, np.random.Generator], Setup]] = {
    "discrete": build_discrete,
    "physics": build_physics,
    "segbot": build_segbot,
}


def run_commands(
    setup: Setup,
    steps: int,
    *,
    error_samples: int = 2000,
    poses_every: int = 0,
    progress: Progress | None = None,
) -> dict[str, np.ndarray]:
    """Drive ``setup.plant`` for ``steps`` control steps (a turn and a translation each).

    Returns the history: ``error_step``, ``mean_distance``, ``mean_squared_distance``,
    ``lyapunov`` at the sampled steps; ``pose_step``, ``x``, ``y``, ``theta``,
    ``goal_x``, ``goal_y`` (pose samples x robots) at every ``poses_every`` steps (plus
    the first and last), and the translations ``u`` of every step.
    """
    plant, policy, goals = setup.plant, setup.policy, setup.goals
    error_at = set(sample_steps(steps, error_samples).tolist())
    errors: dict[str, list] = {"step": [], "md": [], "msd": [], "v": []}
    poses: dict[str, list] = {"pose_step": [], "x": [], "y": [], "theta": []}
    poses.update(goal_x=[], goal_y=[])
    extras: dict[str, list] = {}
    translations = np.empty(steps)

    def record(k: int, goal: np.ndarray) -> None:
        x, y, theta = plant.poses()
        if k in error_at:
            dx, dy = x - goal[:, 0], y - goal[:, 1]
            errors["step"].append(k)
            errors["md"].append(float(mean_distance(dx, dy)))
            errors["msd"].append(float(mean_squared(dx, dy)))
            errors["v"].append(float(lyapunov(dx, dy, setup.eps)))
        if k == 0 or k == steps or (poses_every and k % poses_every == 0):
            for key, value in (("x", x), ("y", y), ("theta", theta)):
                poses[key].append(np.array(value))
            poses["goal_x"].append(goal[:, 0].copy())
            poses["goal_y"].append(goal[:, 1].copy())
            poses["pose_step"].append(k)
            if setup.snapshot is not None:
                for key, value in setup.snapshot().items():
                    extras.setdefault(key, []).append(np.array(value))

    policy.reset()
    record(0, goals.at(0, plant.poses()))
    for k in range(1, steps + 1):
        goal = goals.at(k, plant.poses())
        for _stage in range(2):
            x, y, theta = plant.poses()
            obs = Observation(x, y, theta, goal[:, 0], goal[:, 1])
            command = policy.act(obs)
            before = (x.copy(), y.copy(), theta.copy()) if setup.observers else None
            plant.execute(command)
            for observer in setup.observers:
                observer(command, before, plant.poses())  # type: ignore[arg-type]
        translations[k - 1] = command.distance
        record(k, goal)
        if progress is not None:
            progress(k)
    history = {
        "error_step": np.array(errors["step"]),
        "mean_distance": np.array(errors["md"]),
        "mean_squared_distance": np.array(errors["msd"]),
        "lyapunov": np.array(errors["v"]),
        "u": translations,
    }
    history.update({key: np.array(value) for key, value in poses.items()})
    history.update({key: np.array(value) for key, value in extras.items()})
    return history


def _rows(*columns: np.ndarray) -> list[list[float]]:
    return np.stack(columns, axis=-1).tolist()


@dataclass
class Trace:
    """What any engine's loop leaves behind, for :func:`summarize`.

    ``history`` holds at least ``error_step``, ``mean_distance``,
    ``mean_squared_distance`` and ``lyapunov`` (and ``error_time`` for engines in
    continuous time); ``x``, ``y``, ``theta`` (n,) are the final poses, ``goal`` (n, 2)
    the final goals, ``steps`` the last entry of ``error_step``.
    """

    history: dict[str, np.ndarray]
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    goal: np.ndarray
    eps: np.ndarray
    steps: int
    report: dict[str, Any] = field(default_factory=dict)


def _continuous(scenario: Scenario, rng: np.random.Generator) -> Trace:
    from .continuous import continuous_trace  # scipy is imported only here

    return continuous_trace(scenario, rng)


#: Engines that run their own loop instead of executing commands one by one.
LOOPS: dict[str, Callable[[Scenario, np.random.Generator], Trace]] = {
    "continuous": _continuous,
}


def run_setup(scenario: Scenario, rng: np.random.Generator, progress: Progress | None) -> Trace:
    """Build the scenario's plant and policy and drive them command by command."""
    setup = BUILDERS[scenario.engine](scenario, rng)
    history = run_commands(
        setup,
        scenario.steps,
        error_samples=scenario.record.error_samples,
        poses_every=scenario.record.poses_every,
        progress=progress,
    )
    x, y, theta = setup.plant.poses()
    goal = setup.goals.at(scenario.steps, (x, y, theta))
    return Trace(history, x, y, theta, goal, setup.eps, scenario.steps, setup.report())


def summarize(scenario: Scenario, trace: Trace) -> dict[str, Any]:
    """The JSON-ready summary of a finished run (without timing and version)."""
    history = trace.history
    error = {
        "step": history["error_step"].tolist(),
        "mean_distance": history["mean_distance"].tolist(),
        "mean_squared_distance": history["mean_squared_distance"].tolist(),
        "lyapunov": history["lyapunov"].tolist(),
    }
    if "error_time" in history:
        error["time"] = history["error_time"].tolist()
    summary: dict[str, Any] = {
        "scenario": scenario.name,
        "engine": scenario.engine,
        "seed": scenario.seed,
        "robots": int(np.shape(trace.x)[-1]),
        "steps": trace.steps,
        "initial_error": float(history["mean_distance"][0]),
        "final_error": float(history["mean_distance"][-1]),
        "error": error,
        "epsilon": trace.eps.tolist(),
        "robots_final": _rows(trace.x, trace.y, trace.theta),
        "goals_final": np.asarray(trace.goal).tolist(),
        "parts_final": [],
    }
    summary.update(trace.report)
    return summary


def run(scenario: Scenario, *, progress: Progress | None = None) -> Result:
    """Run ``scenario`` to the end; deterministic for a given scenario and seed."""
    # Wall time is reported, never used: simulated time is counted in steps.
    began = time.perf_counter()
    rng = np.random.default_rng(scenario.seed)
    if scenario.engine in LOOPS:
        trace = LOOPS[scenario.engine](scenario, rng)
    else:
        trace = run_setup(scenario, rng, progress)
    summary = summarize(scenario, trace)
    history = trace.history
    summary["wall_seconds"] = round(time.perf_counter() - began, 3)
    summary["version"] = __version__
    return Result(summary=summary, history=history)
