"""How fast an ensemble follows goals, and so how long each planned phase must last.

All robots receive one global command; robot i slides ``eps_i^2 c u`` along its own
heading and turns ``eps_i^2 phi`` (the physics plant's scale), and the controller weighs
its error by ``1 / eps_i``. Robot i's own term in the feedback therefore shrinks its error
along its heading by ``c eps_i / n`` per control step: with headings that keep turning,
its error decays with a time constant proportional to ``n / (c eps_i)`` control steps.
The other robots' errors enter its motion as disturbances of the same size over n.

The planner uses that model in three ways:

- **Goal speed.** A goal moving at v per control step is followed with a lag of about
  ``v tau_i``; the slowest robot of a phase (smallest eps) lags most. Each kind of phase
  has a lag budget (free travel may lag more than a push that must stay in contact), and
  the goal speed of the phase is the budget over the largest tau of the robots that move.
- **Holds.** After goals stop, a phase holds them for a few tau of its slowest robot, so
  every robot arrives before the next phase relies on it.
- **Rigid teams.** Robots that push one part get the same speed and phase length, so
  their goals keep their relative positions (the part is not twisted by goals that
  disagree); robots of similar eps are paired, so their lags are similar too.

``TAU`` was measured on the physics plant (six robots, eps 0.58..1.42, friction 50,
goals in a straight line at 0.02..0.05 per control step): the steady lag is
``1.5 v n / (c eps)``, and after the goals stop the error falls by e about every
``1.5 n / (c eps)`` steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Timing", "TAU"]

#: Measured time constant factor: tau_i = TAU n / (c eps_i) control steps.
TAU = 1.5


@dataclass(frozen=True)
class Timing:
    """Time constants of one ensemble.

    Parameters
    ----------
    eps : (n,) the eps the controller believes (its 1/eps weights) [-].
    gain : c, ``physics.translate_gain``.
    hold_taus : holds last this many time constants of the slowest robot involved.
    min_steps : no phase is shorter [control steps].
    """

    eps: np.ndarray
    gain: float = 0.8
    hold_taus: float = 3.0
    min_steps: int = 10

    @property
    def n(self) -> int:
        return int(np.size(self.eps))

    def tau(self, robots: list[int] | np.ndarray | None = None) -> float:
        """The largest time constant among ``robots`` (all if None) [control steps]."""
        eps = np.asarray(self.eps, dtype=float)
        chosen = eps if robots is None or len(robots) == 0 else eps[np.asarray(robots, int)]
        return TAU * self.n / (self.gain * float(chosen.min()))

    def speed(self, lag: float, robots: list[int] | np.ndarray | None = None) -> float:
        """Goal speed [length per control step] whose lag for ``robots`` is ``lag``."""
        return lag / self.tau(robots)

    def move_steps(self, length: float, lag: float,
                   robots: list[int] | np.ndarray | None = None) -> int:
        """Control steps for goals to cover ``length`` with at most ``lag`` behind."""
        steps = math.ceil(length / self.speed(lag, robots) - 1e-9)
        return max(self.min_steps, steps)

    def hold_steps(self, robots: list[int] | np.ndarray | None = None,
                   taus: float | None = None) -> int:
        """Control steps to hold goals still until the slowest of ``robots`` has arrived."""
        return max(self.min_steps, math.ceil((taus or self.hold_taus) * self.tau(robots)))
