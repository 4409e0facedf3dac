"""The kinematic ensemble: discrete-time unicycles (eq. 2.15) with odometry noise (eq. 3.2).

State arrays have shape ``(..., n)``: n robots, and optionally leading axes of independent
ensembles (seeds, noise levels) that one call advances together. All per-stage work is a
handful of whole-array operations, so the cost per robot stays flat from 120 robots to a
million.
"""

from __future__ import annotations

import numpy as np

from ..config.scenario import Noise
from ..core.commands import Command, Translate, Turn

__all__ = ["KinematicEnsemble", "OdometryNoise"]


#: The noise model's one definition is the scenario's ``[noise]`` section.
OdometryNoise = Noise


class KinematicEnsemble:
    """n unicycles whose every motion is scaled by their own wheel scale eps.

    Executes commands exactly as ``ApplyControlLaw`` (thesis Appendix A.1.2) does:

    * ``Turn(phi)``: theta += eps (phi - N(0, a1 phi^2)); then the rotation leaks into
      translation: position += eps N(0, a4 phi^2) along the new heading.
    * ``Translate(u)``: theta += eps N(0, a2 u^2); position += eps (u - N(0, a3 u^2))
      along that heading; theta += eps N(0, a2 u^2).

    Parameters
    ----------
    x, y, theta : (..., n) initial poses [length units, rad]; copied.
    eps : (n,) or (..., n) true wheel scales.
    noise : the odometry noise model; all zero gives the exact eq. 2.15.
    rng : source of the noise; required unless ``noise.is_zero``.
    """

    def __init__(
        self,
        x: np.ndarray,
        y: np.ndarray,
        theta: np.ndarray,
        eps: np.ndarray,
        noise: OdometryNoise | None = None,
        rng: np.random.Generator | None = None,
    ) -> None:
        self.x = np.array(x, dtype=float)
        self.y = np.array(y, dtype=float)
        self.theta = np.array(theta, dtype=float)
        self.eps = np.array(eps, dtype=float)
        if not (self.x.shape == self.y.shape == self.theta.shape):
            raise ValueError("x, y and theta must have the same shape (..., n)")
        np.broadcast_shapes(self.eps.shape, self.x.shape)
        self.noise = noise or OdometryNoise()
        if rng is None and not self.noise.is_zero:
            raise ValueError("a noisy ensemble needs an rng (np.random.Generator)")
        self.rng = rng

    @property
    def shape(self) -> tuple[int, ...]:
        return self.x.shape

    def poses(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The current ``(x, y, theta)``; the plant's own arrays, not to be modified."""
        return self.x, self.y, self.theta

    def execute(self, command: Command) -> None:
        """Carry out one global command on every robot (of every ensemble)."""
        if isinstance(command, Turn):
            self._turn(float(command.angle))
        elif isinstance(command, Translate):
            self._translate(np.asarray(command.distance, dtype=float))
        else:
            raise TypeError(f"not a command: {command!r}")

    def close(self) -> None:
        """Nothing to release: the ensemble is arrays in memory."""

    def _gauss(self, std: float | np.ndarray) -> np.ndarray | float:
        """eps-scaled N(0, std^2) draws of the state's shape (0 without drawing if std == 0)."""
        if np.all(np.asarray(std) == 0):
            return 0.0
        assert self.rng is not None
        return std * self.rng.standard_normal(self.shape)

    def _advance(self, distance: np.ndarray | float) -> None:
        step = self.eps * distance
        self.x += step * np.cos(self.theta)
        self.y += step * np.sin(self.theta)

    def _turn(self, phi: float) -> None:
        a = self.noise
        turn = phi - self._gauss(np.sqrt(a.alpha1) * abs(phi))
        self.theta += self.eps * turn
        if a.alpha4:
            self._advance(-self._gauss(np.sqrt(a.alpha4) * abs(phi)))

    def _translate(self, u: np.ndarray) -> None:
        a = self.noise
        # A batch of ensembles gets one command per ensemble: (batch,) -> (batch, 1).
        u = u[..., None] if u.ndim else u
        rot_std = np.sqrt(a.alpha2) * np.abs(u)
        if a.alpha2:
            self.theta += self.eps * -self._gauss(rot_std)
        self._advance(u - self._gauss(np.sqrt(a.alpha3) * np.abs(u)))
        if a.alpha2:
            self.theta += self.eps * -self._gauss(rot_std)
