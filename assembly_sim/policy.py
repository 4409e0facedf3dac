"""The ensemble policy: one object that decides the global command for any plant.

The policy sees measured poses and the current goals, and emits ``Turn`` and
``Translate`` commands alternately (eq. 2.14; a control step is one of each, turn first,
as ``ApplyControlLaw`` in the thesis' Appendix A.1.2 does). It never knows which plant
executes them: the kinematic engine, the pymunk world and the Segbot fleet all take the
same commands.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .commands import Command, Translate, Turn
from .control import drive_distance, ensemble_feedback

__all__ = ["EnsemblePolicy", "Observation"]


@dataclass(frozen=True)
class Observation:
    """Measured poses and current goals, shapes ``(..., n)``.

    Leading axes, if any, are independent ensembles advanced together.
    """

    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    goal_x: np.ndarray
    goal_y: np.ndarray


#: A translation adjuster: ``(observation, u, eps_estimate) -> u``. Obstacle avoidance
#: (eq. 3.5) plugs in here, so it adds to any policy instead of being a second copy of it.
TranslationHook = Callable[[Observation, np.ndarray, np.ndarray], np.ndarray]


class EnsemblePolicy:
    """Alternate ``Turn(turn)`` and ``Translate(u)`` with ``u = -F`` (eq. 2.14 / 3.3).

    Parameters
    ----------
    eps_estimate : (n,) the policy's belief of each robot's epsilon (used for the 1/eps
        weighting; online calibration updates it in place).
    turn : the turn stage's nominal angle phi [rad]; the thesis uses pi/2.
    saturation : largest |u| [length units]; the MATLAB uses 20.
    inverse_epsilon : weight the feedback by 1/eps (eq. 3.3) instead of uniformly (eq. 2.14).
    unidirectional : clip u to u >= 0 (eq. 3.1).
    dispersion : drive with u = +F, which spreads robots away from their goals (sec. 5.1).
    translation_hooks : adjusters applied to u in order, then u is saturated again.
    """

    def __init__(
        self,
        eps_estimate: np.ndarray,
        *,
        turn: float = math.pi / 2,
        saturation: float = math.inf,
        inverse_epsilon: bool = True,
        unidirectional: bool = False,
        dispersion: bool = False,
        translation_hooks: tuple[TranslationHook, ...] = (),
    ) -> None:
        self.eps_estimate = np.array(eps_estimate, dtype=float)
        self.turn = float(turn)
        self.saturation = float(saturation)
        self.inverse_epsilon = bool(inverse_epsilon)
        self.unidirectional = bool(unidirectional)
        self.dispersion = bool(dispersion)
        self.translation_hooks = tuple(translation_hooks)
        self._next_is_turn = True

    def reset(self) -> None:
        """Start the next control step with a turn."""
        self._next_is_turn = True

    @property
    def next_is_turn(self) -> bool:
        return self._next_is_turn

    def translation(self, obs: Observation) -> np.ndarray:
        """The saturated translation u for the current observation, shape (...)."""
        weight = 1.0 / self.eps_estimate if self.inverse_epsilon else None
        feedback = ensemble_feedback(obs.x - obs.goal_x, obs.y - obs.goal_y, obs.theta, weight)
        if self.dispersion:
            feedback = -feedback
        u = drive_distance(feedback, self.saturation, self.unidirectional)
        if self.translation_hooks:
            for hook in self.translation_hooks:
                u = hook(obs, u, self.eps_estimate)
            u = drive_distance(-u, self.saturation, self.unidirectional)
        return u

    def act(self, obs: Observation) -> Command:
        """The next command: a ``Turn`` and a ``Translate`` alternately, turn first."""
        if self._next_is_turn:
            self._next_is_turn = False
            return Turn(self.turn)
        self._next_is_turn = True
        u = self.translation(obs)
        return Translate(float(u) if u.ndim == 0 else u)
