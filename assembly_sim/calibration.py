"""Online epsilon calibration (thesis 4.3), for any plant.

After every translation command u each robot's travelled distance d_i is measured from
its observed poses before and after, and its estimate is updated by

    eps_i(k+1) = eps_i(k) + K |u(k)| / M (d_i / |u(k)| - eps_i(k)),

K the weight of a new measurement, M the largest distance ever commanded. Written as
``eps + K (d - eps |u|) / M`` the rule needs no division, so u = 0 leaves the estimate
unchanged. The estimate lives in the policy (``EnsemblePolicy.eps_estimate``), which uses
it for the 1/eps weighting (eq. 3.3) and obstacle avoidance its noise-free prediction.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .commands import Command, Translate
from .policy import EnsemblePolicy

__all__ = ["OnlineCalibration", "calibrate"]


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

    >>> calibrate(np.array([1.0]), np.array([10.0]), 10.0, 0.1, 10.0).tolist()
    [1.9]
    """
    u = np.abs(np.asarray(u, dtype=float))
    u = u[..., None] if u.ndim else u
    return eps + gain * (distance - eps * u) / max_distance


class OnlineCalibration:
    """Step observer that updates ``policy.eps_estimate`` after every ``Translate``.

    Parameters
    ----------
    policy : the policy whose estimates to learn.
    gain, max_distance : K and M of sec. 4.3.
    """

    def __init__(self, policy: EnsemblePolicy, gain: float, max_distance: float) -> None:
        self.policy = policy
        self.gain = float(gain)
        self.max_distance = float(max_distance)
        self.updates = 0

    def __call__(self, command: Command, before: Sequence[np.ndarray],
                 after: Sequence[np.ndarray]) -> None:
        if not isinstance(command, Translate):
            return
        distance = np.hypot(after[0] - before[0], after[1] - before[1])
        self.policy.eps_estimate = calibrate(
            self.policy.eps_estimate, distance, command.distance, self.gain, self.max_distance
        )
        self.updates += 1
