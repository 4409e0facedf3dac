"""Ensemble control laws as pure functions on arrays.

Shapes: ``(..., n)`` for n robots; any leading axes are independent ensembles (a batch of
seeds or noise levels) and are reduced separately. Lengths are in scenario units, angles
in radians.
"""

from __future__ import annotations

from typing import cast

import numpy as np

__all__ = ["drive_distance", "ensemble_feedback", "lyapunov", "mean_distance", "mean_squared"]


def ensemble_feedback(
    dx: np.ndarray, dy: np.ndarray, theta: np.ndarray, weight: np.ndarray | None = None
) -> np.ndarray:
    """F of eq. 2.14 (``weight=None``) or eq. 3.3 (``weight = 1/eps``).

    Parameters
    ----------
    dx, dy : (..., n) position minus goal.
    theta : (..., n) measured headings [rad].
    weight : (..., n) or (n,), optional per-robot weight, e.g. ``1 / eps_estimate``.

    Returns
    -------
    (...) array: ``mean_i w_i (dx_i cos theta_i + dy_i sin theta_i)``.

    >>> float(ensemble_feedback(np.array([1.0, 3.0]), np.zeros(2), np.zeros(2)))
    2.0
    """
    radial = dx * np.cos(theta) + dy * np.sin(theta)
    if weight is not None:
        radial = radial * weight
    return _mean(radial)  # once per command: mean()'s own cost would be most of it


def drive_distance(
    feedback: np.ndarray | float, saturation: float = np.inf, unidirectional: bool = False
) -> np.ndarray:
    """The translation command u = -F, saturated to ``|u| <= saturation``.

    With ``unidirectional`` the command is clipped to ``0 <= u`` (eq. 3.1): robots such as
    nanocars and scratch-drive robots only move forward.

    >>> float(drive_distance(30.0, saturation=20.0))
    -20.0
    >>> float(drive_distance(5.0, unidirectional=True))
    0.0
    """
    # a float64 scalar (one ensemble's feedback) is negated as it is: the same bits as
    # through a 0-d array, without making one
    u = (cast(np.ndarray, -feedback) if type(feedback) is np.float64
         else -np.asarray(feedback, dtype=float))
    low = 0.0 if unidirectional else -saturation
    if low == -np.inf and saturation == np.inf:
        return u  # clip to (-inf, inf) changes nothing (NaN stays NaN): skip its cost
    return np.clip(u, low, saturation)


def _mean(values: np.ndarray) -> np.ndarray:
    """``values.mean(axis=-1)`` bit for bit (the same sum, divided by the count) without
    mean's Python-level bookkeeping, which costs more than the sum for a few robots."""
    if values.dtype != np.float64:  # mean() accumulates some dtypes in another one
        return values.mean(axis=-1)
    total: np.ndarray = np.add.reduce(values, axis=-1)
    return total / values.shape[-1]


def lyapunov(dx: np.ndarray, dy: np.ndarray, eps: np.ndarray) -> np.ndarray:
    """V of eq. 2.11: ``mean_i (dx_i^2 + dy_i^2) / (2 eps_i)``, shape (...)."""
    return _mean((dx * dx + dy * dy) / (2.0 * eps))


def mean_distance(dx: np.ndarray, dy: np.ndarray) -> np.ndarray:
    """Mean robot-to-goal distance (the thesis' error measure), shape (...)."""
    return _mean(np.hypot(dx, dy))


def mean_squared(dx: np.ndarray, dy: np.ndarray) -> np.ndarray:
    """Mean squared robot-to-goal distance (what the MATLAB plots), shape (...)."""
    return _mean(dx * dx + dy * dy)
