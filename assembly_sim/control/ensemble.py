"""The ensemble policy: one object that decides the global command for any plant.

The policy sees measured poses and the current goals, and answers each control step with
a ``Turn`` and then a ``Translate`` (eq. 2.14; turn first, as ``ApplyControlLaw`` in the
thesis' Appendix A.1.2 does). It never knows which plant executes them: the kinematic
engine, the pymunk world and the Segbot fleet all take the same commands.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from ..core.commands import Command, Translate, Turn
from ..core.contracts import EpsilonBelief, Observation
from .laws import drive_distance, ensemble_feedback

if TYPE_CHECKING:
    from ..config.scenario import Control

__all__ = ["EnsemblePolicy", "Observation", "TranslationHook", "apply_hooks"]

#: A translation adjuster: ``(observation, u, eps_estimate) -> u``. Obstacle avoidance
#: (eq. 3.5) plugs in here, so it adds to any policy instead of being a second copy of it.
TranslationHook = Callable[[Observation, np.ndarray, np.ndarray], np.ndarray]


def apply_hooks(obs: Observation, u: np.ndarray, eps_estimate: np.ndarray,
                hooks: tuple[TranslationHook, ...], saturation: float,
                unidirectional: bool) -> np.ndarray:
    """Adjust the translation ``u`` (shape ``(...)``) by each hook in turn, then saturate."""
    for hook in hooks:
        u = hook(obs, u, eps_estimate)
    return drive_distance(-u, saturation, unidirectional)


class EnsemblePolicy:
    """Each control step: ``Turn(turn)``, then ``Translate(u)`` with ``u = -F`` (eq. 2.14 / 3.3).

    Parameters
    ----------
    belief : the controller's eps estimates, an :class:`EpsilonBelief` shared with any
        learner (online calibration), or an ``(n,)`` array to start one from.
    turn : the turn stage's nominal angle phi [rad]; the thesis uses pi/2.
    saturation : largest |u| [length units]; the MATLAB uses 20.
    inverse_epsilon : weight the feedback by 1/eps (eq. 3.3) instead of uniformly (eq. 2.14).
    unidirectional : clip u to u >= 0 (eq. 3.1).
    dispersion : drive with u = +F, which spreads robots away from their goals (sec. 5.1).
    translation_hooks : adjusters applied to u in order, then u is saturated again.
    """

    def __init__(
        self,
        belief: EpsilonBelief | np.ndarray,
        *,
        turn: float = math.pi / 2,
        saturation: float = math.inf,
        inverse_epsilon: bool = True,
        unidirectional: bool = False,
        dispersion: bool = False,
        translation_hooks: tuple[TranslationHook, ...] = (),
    ) -> None:
        self.belief = belief if isinstance(belief, EpsilonBelief) else EpsilonBelief(belief)
        self.turn = float(turn)
        self.saturation = float(saturation)
        self.inverse_epsilon = bool(inverse_epsilon)
        self.unidirectional = bool(unidirectional)
        self.dispersion = bool(dispersion)
        self.translation_hooks = tuple(translation_hooks)

    @classmethod
    def from_control(cls, control: Control, belief: EpsilonBelief) -> EnsemblePolicy:
        """The policy of a scenario's ``[control]`` section."""
        return cls(belief, turn=control.turn, saturation=control.saturation,
                   inverse_epsilon=control.inverse_epsilon,
                   unidirectional=control.unidirectional, dispersion=control.dispersion)

    @property
    def eps_estimate(self) -> np.ndarray:
        """The current belief of each robot's epsilon, shape (n,)."""
        return self.belief.estimate

    def reset(self) -> None:
        """Nothing to forget: the policy is a function of its observation and belief."""

    def translation(self, obs: Observation) -> np.ndarray:
        """The saturated translation u for the current observation, shape (...)."""
        eps = self.belief.estimate
        weight = 1.0 / eps if self.inverse_epsilon else None
        feedback = ensemble_feedback(obs.x - obs.goal_x, obs.y - obs.goal_y, obs.theta, weight)
        if self.dispersion:
            feedback = -feedback
        u = drive_distance(feedback, self.saturation, self.unidirectional)
        if self.translation_hooks:
            u = apply_hooks(obs, u, eps, self.translation_hooks, self.saturation,
                            self.unidirectional)
        return u

    def drive(self, obs: Observation) -> Translate:
        """The control step's ``Translate`` for the observation after its turn."""
        u = self.translation(obs)
        return Translate(float(u) if u.ndim == 0 else u)

    def act(self, obs: Observation) -> Command | None:
        """Stage 0: ``Turn``; stage 1: ``Translate`` (:meth:`drive`); then the control
        step is over.

        ``runtime.loop.Run`` sends this class's two commands without calling ``act``
        (``Run._ensemble_step``, through :meth:`drive`): a subclass that overrides ``act``
        runs through ``act``.
        """
        if obs.stage == 0:
            return Turn(self.turn)
        if obs.stage == 1:
            return self.drive(obs)
        return None
