"""Obstacle avoidance with potential fields (thesis 3.5, eq. 3.4-3.5, ``ApplyObstacleControlLaw``).

Obstacles are circles, given as arrays ``centres`` (m, 2) and ``radii`` (m,) [length].
Avoidance is a translation hook of :class:`policy.EnsemblePolicy`, so it adds to any
policy on any plant: it predicts where each robot would be after the nominal
translation u (noise-free, scaled by the policy's eps estimate), computes each robot's
repulsion from its closest obstacle, and subtracts the ensemble mean of the repulsions,
saturated to ``|u|``, from u.

Two notes on the sources. The MATLAB computes ``eta cos(phi) (eta/D - eta/Q*)^2``, which
is eq. 3.4's ``eta/2 cos(phi) (1/D - 1/Q*)^2`` times ``2 eta^2``; ``law`` selects either
(``appendix`` is the default, as the thesis' figure was made with it). And eq. 3.5 adds
the repulsion inside ``-mean(...)``, i.e. ``u = -F + mean(u_rep)``; with phi the angle
from the heading to the obstacle that would drive robots *towards* obstacles, so we follow
the MATLAB, which subtracts it: ``u = -F - mean(u_rep)``. As in the MATLAB, the angle
phi is taken from the *predicted* position, so the law assumes a step ``eps |u|`` shorter
than an obstacle's radius (30 < 50 in the thesis' setup): a prediction past the centre
would see the obstacle behind it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..control.ensemble import TranslationHook, apply_hooks
from ..core.commands import Command, Translate
from ..core.contracts import EpsilonBelief, Observation, Policy

__all__ = [
    "AvoidingPolicy", "ClearanceMonitor", "ObstacleAvoidance", "clearance", "path_clearance",
    "repulsion",
]


def clearance(x: np.ndarray, y: np.ndarray, centres: np.ndarray, radii: np.ndarray) -> np.ndarray:
    """Signed distance from each robot to each obstacle's boundary, shape (..., n, m).

    Negative inside an obstacle.

    >>> float(clearance(np.array([0.0]), np.array([0.0]), np.array([[3.0, 4.0]]),
    ...                 np.array([1.0]))[0, 0])
    4.0
    """
    dx = x[..., None] - centres[:, 0]
    dy = y[..., None] - centres[:, 1]
    return np.hypot(dx, dy) - radii


def path_clearance(
    x0: np.ndarray, y0: np.ndarray, x1: np.ndarray, y1: np.ndarray,
    centres: np.ndarray, radii: np.ndarray,
) -> np.ndarray:
    """Smallest signed clearance along each straight move (x0, y0) -> (x1, y1), shape (..., n).

    Checks the whole segment, not only its end, so a long step cannot jump across the
    rim of an obstacle unseen.
    """
    sx, sy = (x1 - x0)[..., None], (y1 - y0)[..., None]
    px, py = centres[:, 0] - x0[..., None], centres[:, 1] - y0[..., None]
    length2 = sx * sx + sy * sy
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(length2 > 0, (px * sx + py * sy) / length2, 0.0)
    t = np.clip(t, 0.0, 1.0)
    gap = np.hypot(px - t * sx, py - t * sy) - radii
    return gap.min(axis=-1)


def repulsion(
    x: np.ndarray, y: np.ndarray, theta: np.ndarray, centres: np.ndarray, radii: np.ndarray,
    eta: float, q_star: float, law: str = "appendix",
) -> np.ndarray:
    """Each robot's repulsion from its closest obstacle (eq. 3.4), shape (..., n).

    Parameters
    ----------
    x, y, theta : (..., n) positions [length] and headings [rad] at which to evaluate.
    centres, radii : (m, 2), (m,) the obstacles [length].
    eta, q_star : gain and largest effective distance Q* [length].
    law : ``appendix`` (MATLAB: ``eta a (eta/D - eta/Q*)^2``) or ``equation``
        (eq. 3.4: ``eta/2 a (1/D - 1/Q*)^2``), with ``a = cos(theta - angle to obstacle)``.

    Returns
    -------
    (..., n) repulsion along each robot's heading; 0 beyond Q*. A robot on or inside an
    obstacle (D = 0) gets +-inf, or NaN when it faces exactly sideways, as the MATLAB.
    """
    dx = centres[:, 0] - x[..., None]
    dy = centres[:, 1] - y[..., None]
    gap = np.maximum(np.hypot(dx, dy) - radii, 0.0)  # (..., n, m)
    if gap.min() > q_star:  # nobody in range: the common case, and cheap
        return np.zeros(np.shape(x))
    nearest = gap.argmin(axis=-1)[..., None]
    d = np.take_along_axis(gap, nearest, axis=-1)[..., 0]
    towards = np.take_along_axis(np.arctan2(dy, dx), nearest, axis=-1)[..., 0]
    a = np.cos(theta - towards)
    with np.errstate(divide="ignore", invalid="ignore"):
        if law == "appendix":
            field = eta * a * (eta / d - eta / q_star) ** 2
        elif law == "equation":
            field = 0.5 * eta * a * (1.0 / d - 1.0 / q_star) ** 2
        else:
            raise ValueError(f"unknown repulsion law {law!r}")
    return np.where(d <= q_star, field, 0.0)


class ObstacleAvoidance:
    """Translation hook ``(obs, u, eps_estimate) -> u`` that steers around obstacles.

    Parameters
    ----------
    centres, radii : (m, 2), (m,) the obstacles [length].
    eta, q_star, law : as :func:`repulsion`.
    """

    def __init__(self, centres: np.ndarray, radii: np.ndarray, eta: float, q_star: float,
                 law: str = "appendix") -> None:
        self.centres = np.asarray(centres, dtype=float).reshape(-1, 2)
        self.radii = np.asarray(radii, dtype=float).reshape(-1)
        self.eta, self.q_star, self.law = float(eta), float(q_star), law

    def __call__(self, obs: Observation, u: np.ndarray, eps_estimate: np.ndarray) -> np.ndarray:
        """The translation after avoidance, shape of ``u``."""
        u = np.asarray(u, dtype=float)
        step = eps_estimate * u[..., None]  # where each robot would go, noise-free
        px = obs.x + step * np.cos(obs.theta)
        py = obs.y + step * np.sin(obs.theta)
        field = repulsion(px, py, obs.theta, self.centres, self.radii, self.eta,
                          self.q_star, self.law)
        with np.errstate(invalid="ignore"):
            push = field.mean(axis=-1)
            push = np.sign(push) * np.minimum(np.abs(u), np.abs(push))
        # repulsions of +inf and -inf at once: nowhere to go (the MATLAB's NaN case)
        return np.where(np.isnan(push), 0.0, u - push)


class AvoidingPolicy:
    """Any policy, with its translations adjusted by avoidance hooks and re-saturated.

    Turns pass unchanged; a ``Translate(u)`` becomes ``Translate(hooks(u))`` saturated to
    ``saturation`` (and ``u >= 0`` if ``unidirectional``), exactly as the ensemble policy
    applies its own ``translation_hooks``.
    """

    def __init__(self, inner: Policy, hooks: tuple[TranslationHook, ...],
                 belief: EpsilonBelief, saturation: float, unidirectional: bool) -> None:
        self.inner, self.hooks, self.belief = inner, tuple(hooks), belief
        self.saturation, self.unidirectional = float(saturation), bool(unidirectional)

    def reset(self) -> None:
        self.inner.reset()

    def act(self, obs: Observation) -> Command | None:
        command = self.inner.act(obs)
        if not isinstance(command, Translate):
            return command
        u = apply_hooks(obs, np.asarray(command.distance, dtype=float), self.belief.estimate,
                        self.hooks, self.saturation, self.unidirectional)
        return Translate(float(u) if u.ndim == 0 else u)


class ClearanceMonitor:
    """Step observer keeping the smallest clearance any robot had to any obstacle.

    Each command's move is checked as a straight segment between the poses before and
    after it (:func:`path_clearance`); ``minimum`` is negative if a robot was ever inside.
    The exact segment test runs only when the cheap bound ``clearance(after) - |move|``
    could lower the minimum.
    """

    def __init__(self, centres: np.ndarray, radii: np.ndarray,
                 start: Sequence[np.ndarray]) -> None:
        self.centres = np.asarray(centres, dtype=float).reshape(-1, 2)
        self.radii = np.asarray(radii, dtype=float).reshape(-1)
        x, y = np.asarray(start[0]), np.asarray(start[1])
        self.minimum = float(clearance(x, y, self.centres, self.radii).min())

    def __call__(self, command: Command, before: Sequence[np.ndarray],
                 after: Sequence[np.ndarray]) -> None:
        x0, y0, x1, y1 = before[0], before[1], after[0], after[1]
        end = clearance(x1, y1, self.centres, self.radii).min(axis=-1)
        if float((end - np.hypot(x1 - x0, y1 - y0)).min()) >= self.minimum:
            return
        gap = path_clearance(x0, y0, x1, y1, self.centres, self.radii)
        self.minimum = min(self.minimum, float(gap.min()))
