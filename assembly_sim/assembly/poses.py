"""Rigid poses ``[x, y, angle]`` in the plane: frames, angle wrapping, pose distances.

A pose places a part frame in the world: a point ``(u, v)`` of the part's own frame is at
``(x, y) + R(angle) (u, v)`` in the world. Lengths in scenario units, angles in radians.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["Placed", "pose_distance", "to_local", "to_world", "wrap"]


def wrap(angle: float | np.ndarray, period: float = 2.0 * math.pi) -> np.ndarray | float:
    """``angle`` in ``[-period / 2, period / 2)``, same shape.

    >>> round(float(wrap(3 * math.pi / 2)), 6), round(float(wrap(100.0, 60.0)), 6)
    (-1.570796, -20.0)
    """
    if isinstance(angle, float) and isinstance(period, float) and period:
        # one angle (the supervisor wraps several per control step): Python floats, the
        # same floats as numpy's (float % is fmod, then the divisor's sign, in both)
        a, p = float(angle), float(period)
        return (a + p / 2) % p - p / 2
    out = (np.asarray(angle, dtype=float) + period / 2) % period - period / 2
    return float(out) if np.ndim(out) == 0 else out


def to_world(pose: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Part-frame ``points`` (..., 2) placed at ``pose`` (3,): world points, same shape.

    >>> to_world(np.array([1.0, 2.0, math.pi / 2]), np.array([1.0, 0.0])).round(12).tolist()
    [1.0, 3.0]
    """
    c, s = math.cos(float(pose[2])), math.sin(float(pose[2]))
    p = np.asarray(points, dtype=float)
    if p.ndim == 1:  # one point: Python floats (the supervisor asks for a few per step)
        u, v = float(p[0]), float(p[1])
        return np.array([float(pose[0]) + c * u - s * v, float(pose[1]) + s * u + c * v])
    return np.stack([pose[0] + c * p[..., 0] - s * p[..., 1],
                     pose[1] + s * p[..., 0] + c * p[..., 1]], axis=-1)


class Placed:
    """One pose's frame with its cosine and sine computed once, for several single points:
    :meth:`world` and :meth:`local` give the same floats as :func:`to_world` and
    :func:`to_local` of one point (the supervisor places a few per part each step).

    >>> Placed(np.array([1.0, 2.0, math.pi / 2])).world(1.0, 0.0).round(12).tolist()
    [1.0, 3.0]
    """

    __slots__ = ("c", "s", "x", "y")

    def __init__(self, pose: np.ndarray | tuple[float, float, float]) -> None:
        self.x, self.y = float(pose[0]), float(pose[1])
        self.c, self.s = math.cos(float(pose[2])), math.sin(float(pose[2]))

    def world(self, u: float, v: float) -> np.ndarray:
        """The part-frame point ``(u, v)`` in the world (2,)."""
        c, s = self.c, self.s
        return np.array([self.x + c * u - s * v, self.y + s * u + c * v])

    def world_xy(self, u: float, v: float) -> tuple[float, float]:
        """:meth:`world` as two floats."""
        c, s = self.c, self.s
        return self.x + c * u - s * v, self.y + s * u + c * v

    def local(self, point: np.ndarray) -> np.ndarray:
        """The world ``point`` (2,) in the part frame (2,)."""
        c, s = self.c, self.s
        x, y = float(point[0]) - self.x, float(point[1]) - self.y
        return np.array([c * x + s * y, -s * x + c * y])


def to_local(pose: np.ndarray, points: np.ndarray) -> np.ndarray:
    """World ``points`` (..., 2) in the frame of ``pose`` (3,): the inverse of :func:`to_world`.

    >>> to_local(np.array([1.0, 2.0, math.pi / 2]), np.array([1.0, 3.0])).round(12).tolist()
    [1.0, 0.0]
    """
    c, s = math.cos(float(pose[2])), math.sin(float(pose[2]))
    p = np.asarray(points, dtype=float)
    if p.ndim == 1:
        x, y = float(p[0]) - float(pose[0]), float(p[1]) - float(pose[1])
        return np.array([c * x + s * y, -s * x + c * y])
    dx, dy = p[..., 0] - pose[0], p[..., 1] - pose[1]
    return np.stack([c * dx + s * dy, -s * dx + c * dy], axis=-1)


def pose_distance(a: np.ndarray, b: np.ndarray, radius: float) -> float:
    """``|position difference| + radius |angle difference|`` [length]: how far a point
    ``radius`` from the part's centre moves between the two poses, at most.

    >>> pose_distance(np.array([0.0, 0.0, 0.0]), np.array([3.0, 4.0, 0.5]), 2.0)
    6.0
    """
    return float(math.hypot(b[0] - a[0], b[1] - a[1])
                 + radius * abs(float(wrap(b[2] - a[2]))))
