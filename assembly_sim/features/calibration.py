"""Online epsilon calibration (thesis 4.3), for any plant.

After every translation command u each robot's travelled distance d_i is measured from
its observed poses before and after, and its estimate is updated by

    eps_i(k+1) = eps_i(k) + K |u(k)| / M (d_i / |u(k)| - eps_i(k)),

K the weight of a new measurement, M the largest distance ever commanded. Written as
``eps + K (d - eps |u|) / M`` the rule needs no division, so u = 0 leaves the estimate
unchanged. The estimate is a shared :class:`core.contracts.EpsilonBelief`: the learner
replaces it, and any policy reads it (the ensemble policy for its 1/eps weighting, eq. 3.3,
and obstacle avoidance for its noise-free prediction).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Protocol

import numpy as np

from ..core.commands import Command, Translate
from ..core.contracts import EpsilonBelief

if TYPE_CHECKING:
    from ..config.scenario import Calibration

__all__ = ["OnlineCalibration", "calibrate", "initial_belief"]


def calibrate(
    eps: np.ndarray, distance: np.ndarray, u: np.ndarray | float, gain: float,
    max_distance: float,
) -> np.ndarray:
    """One calibration update, shape (..., n).

    Parameters
    ----------
    eps : (..., n) current estimates.
    distance : (..., n) measured distances travelled d_i [length].
    u : () or (...) the commanded translation [length].
    gain, max_distance : K and M of sec. 4.3 (M in length units).

    A robot believed at 1.0 that travelled 20 for a command of 10 (it is really 2.0)
    moves a tenth of the way:

    >>> calibrate(np.array([1.0]), np.array([20.0]), 10.0, 0.1, 10.0).tolist()
    [1.1]
    """
    command = np.abs(np.asarray(u, dtype=float))
    command = command[..., None] if command.ndim else command
    return eps + gain * (distance - eps * command) / max_distance


def initial_belief(calibration: Calibration, eps: np.ndarray) -> EpsilonBelief:
    """The controller's first eps estimates: the true ``eps`` (``initial = "known"``), all
    ones (``"ones"``: an uncalibrated controller), or the listed values (e.g. from
    ``assembly-sim hw calibrate``)."""
    initial = calibration.initial
    if initial == "ones":
        return EpsilonBelief(np.ones_like(eps, dtype=float))
    if isinstance(initial, tuple):
        return EpsilonBelief(np.array(initial, dtype=float))
    return EpsilonBelief(eps)


class OnlineCalibration:
    """Step observer that updates an :class:`EpsilonBelief` after every ``Translate``.

    Parameters
    ----------
    belief : the shared estimates to learn (or any object with a ``belief``, e.g. a
        policy).
    gain, max_distance : K and M of sec. 4.3.
    """

    def __init__(self, belief: EpsilonBelief | HasBelief, gain: float,
                 max_distance: float) -> None:
        self.belief = belief if isinstance(belief, EpsilonBelief) else belief.belief
        self.gain = float(gain)
        self.max_distance = float(max_distance)

    @property
    def updates(self) -> int:
        return self.belief.updates

    def __call__(self, command: Command, before: Sequence[np.ndarray],
                 after: Sequence[np.ndarray]) -> None:
        if not isinstance(command, Translate):
            return
        distance = np.hypot(after[0] - before[0], after[1] - before[1])
        self.belief.update(calibrate(
            self.belief.estimate, distance, command.distance, self.gain, self.max_distance
        ))


class HasBelief(Protocol):
    belief: EpsilonBelief
