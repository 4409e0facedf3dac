"""The seams of the system: what a plant, a policy and a goal source are.

One loop drives every engine::

    observe poses -> the policy picks ONE global command -> every robot executes it,
    scaled by its own epsilon

The run loop (:mod:`assembly_sim.runtime`) talks only to these protocols, and every
engine builds a :class:`Setup` of them. This module imports no engine, so engines,
features and user code can all depend on it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from .commands import Command

__all__ = [
    "EpsilonBelief",
    "GoalSource",
    "Observation",
    "Plant",
    "Policy",
    "Poses",
    "Setup",
    "StepObserver",
]

#: Measured ``(x, y, theta)``, each of shape ``(..., n)`` [length, length, rad].
Poses = tuple[np.ndarray, np.ndarray, np.ndarray]


@dataclass(frozen=True)
class Observation:
    """What a policy sees before each command: measured poses and current goals.

    ``x``, ``y``, ``theta``, ``goal_x``, ``goal_y`` have shape ``(..., n)``; leading axes,
    if any, are independent ensembles advanced together. ``step`` is the control step
    (1-based while running), ``stage`` the number of commands already sent in this step.
    ``parts`` holds the part poses ``(k, 3)`` ``[x, y, angle]`` on plants that have parts
    (read from the world in simulation, from mocap rigid bodies on hardware), else None.
    """

    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    goal_x: np.ndarray
    goal_y: np.ndarray
    step: int = 0
    stage: int = 0
    parts: np.ndarray | None = None


@runtime_checkable
class Plant(Protocol):
    """A plant of n robots that executes global commands and can be observed.

    ``poses`` returns the measured ``(x, y, theta)``, each of shape ``(..., n)``.
    ``execute`` carries out one global command on every robot. ``close`` releases what
    the plant holds (serial ports, sockets); the run loop calls it in ``finally``.
    """

    def poses(self) -> Poses: ...

    def execute(self, command: Command) -> None: ...

    def close(self) -> None: ...


@runtime_checkable
class Policy(Protocol):
    """Decides the global commands of each control step.

    The run loop calls ``act`` with ``observation.stage`` = 0, 1, 2, ... and executes
    each command it returns, observing again in between, until ``act`` returns None:
    that ends the control step. Nothing else is assumed: the ensemble policy answers a
    turn then a translation (eq. 2.14), a user's policy may turn three times and then
    drive. ``reset`` is called once before the first step.
    """

    def reset(self) -> None: ...

    def act(self, observation: Observation) -> Command | None: ...


@runtime_checkable
class GoalSource(Protocol):
    """The goals ``(..., n, 2)`` at control step ``step``, given the measured poses."""

    def at(self, step: int, poses: Poses | None = None) -> np.ndarray: ...


class EpsilonBelief:
    """What the controller believes each robot's epsilon is: one object, shared.

    Policies read :attr:`estimate` (for the 1/eps weighting and noise-free predictions);
    online calibration replaces it after each translation. Sharing one belief instead of
    patching policy attributes lets any policy and any learner work together.

    Parameters
    ----------
    estimate : (n,) or (..., n) initial estimates; copied.
    """

    def __init__(self, estimate: np.ndarray) -> None:
        self.estimate = np.array(estimate, dtype=float)
        self.initial = self.estimate.copy()
        self.updates = 0

    def update(self, estimate: np.ndarray) -> None:
        """Replace the estimate (a learner's new belief)."""
        self.estimate = np.asarray(estimate, dtype=float)
        self.updates += 1

    def __repr__(self) -> str:
        return f"EpsilonBelief(n={self.estimate.shape[-1]}, updates={self.updates})"


#: Called after every command as ``observer(command, poses_before, poses_after)``.
StepObserver = Callable[[Command, Poses, Poses], None]


def _no_report() -> dict[str, Any]:
    return {}


@dataclass(frozen=True)
class Setup:
    """What an engine builds from a scenario, for the run loop.

    Attributes
    ----------
    plant, policy, goals : the three contracts above.
    eps : (n,) the robots' true wheel scales (for the Lyapunov record).
    belief : the controller's eps estimates, shared by the policy and any learner.
    report : extra summary entries, computed after the run (part poses, metrics).
    snapshot : extra arrays recorded with each pose sample, called with the control step.
    observers : called after every command (calibration, clearance records).
    parts : the part poses ``(k, 3)`` now, on plants that have parts.
    """

    plant: Plant
    policy: Policy
    goals: GoalSource
    eps: np.ndarray
    belief: EpsilonBelief
    report: Callable[[], dict[str, Any]] = _no_report
    snapshot: Callable[[int], dict[str, np.ndarray]] | None = None
    observers: tuple[StepObserver, ...] = ()
    parts: Callable[[], np.ndarray] | None = field(default=None)
