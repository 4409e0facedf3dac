"""Goals anchored to parts: points of a part's frame, its edges, and ways round it.

An anchor is a point ``(u, v)`` of a part's own frame (``config.goalspec.Anchor``): the
goal follows the part wherever it is. :class:`AnchorFrame` resolves it against the part's
outline once: the nearest edge's point and outward normal, so that "1.6 units off the
edge" (``standoff``) and "past the edge's line" (a robot that slid round a corner) are
plain vector arithmetic each control step. :func:`detour` keeps an approaching robot from
driving through the part it approaches. Lengths in scenario units, part frames as
``assembly.poses``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .poses import Placed, to_local, to_world, wrap

__all__ = ["AnchorFrame", "detour", "segment_polygon_distance"]


@dataclass(frozen=True)
class AnchorFrame:
    """An anchor point with its part's nearest edge, in the part frame [length].

    Attributes
    ----------
    point : the anchor ``(u, v)``.
    edge_point : the closest point of the outline to it.
    normal : the outward unit normal of that edge.
    """

    point: np.ndarray
    edge_point: np.ndarray
    normal: np.ndarray

    @classmethod
    def of(cls, outline: np.ndarray, point: tuple[float, float]) -> AnchorFrame:
        """Resolve ``point`` against a counter-clockwise convex ``outline`` (v, 2).

        >>> square = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
        >>> f = AnchorFrame.of(square, (0.2, -1.5))
        >>> f.edge_point.round(12).tolist(), f.normal.tolist()
        ([0.2, -1.0], [0.0, -1.0])
        """
        m = np.asarray(point, dtype=float)
        best: tuple[float, np.ndarray, np.ndarray] | None = None
        for i in range(len(outline)):
            a, b = outline[i], outline[(i + 1) % len(outline)]
            e = b - a
            t = float(np.clip(np.dot(m - a, e) / max(float(np.dot(e, e)), 1e-300), 0.0, 1.0))
            foot = a + t * e
            d = float(np.linalg.norm(m - foot))
            normal = np.array([e[1], -e[0]]) / max(float(np.linalg.norm(e)), 1e-300)
            if best is None or d < best[0] - 1e-12:
                best = (d, foot, normal)
        assert best is not None
        return cls(m, best[1], best[2])

    def offset(self, distance: float) -> np.ndarray:
        """The anchor moved ``distance`` outward along the edge normal (part frame)."""
        return self.point + distance * self.normal

    def side(self, pose: np.ndarray, robot: np.ndarray) -> float:
        """How far ``robot`` (world) is outside the edge's line [length]; < 0: behind it."""
        return float(np.dot(to_local(pose, robot) - self.edge_point, self.normal))

    def distance(self, pose: np.ndarray, robot: np.ndarray) -> float:
        """How far ``robot`` (world) is from the anchor placed at ``pose``."""
        return float(np.linalg.norm(to_world(pose, self.point) - robot))

    def world(self, placed: Placed) -> np.ndarray:
        """The anchor in the world, its part's frame ``placed`` (:func:`poses.to_world`)."""
        return placed.world(float(self.point[0]), float(self.point[1]))

    def world_xy(self, placed: Placed) -> tuple[float, float]:
        """:meth:`world` as two floats."""
        return placed.world_xy(float(self.point[0]), float(self.point[1]))

    def side_at(self, placed: Placed, robot: np.ndarray) -> float:
        """:meth:`side`, the part's frame ``placed`` once for all its anchors."""
        return float(np.dot(placed.local(robot) - self.edge_point, self.normal))

    def distance_at(self, placed: Placed, robot: np.ndarray) -> float:
        """:meth:`distance`, the part's frame ``placed`` once for all its anchors (the
        norm as ``np.linalg.norm`` takes it: the square root of the vector's dot)."""
        d = self.world(placed) - robot
        return math.sqrt(d.dot(d))


def _point_segment(x: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    e = b - a
    t = float(np.clip(np.dot(x - a, e) / max(float(np.dot(e, e)), 1e-300), 0.0, 1.0))
    return float(np.linalg.norm(x - (a + t * e)))


def _cross(u: np.ndarray, v: np.ndarray) -> float:
    return float(u[0] * v[1] - u[1] * v[0])


def segment_polygon_distance(p: np.ndarray, q: np.ndarray, polygon: np.ndarray) -> float:
    """Distance between segment ``pq`` and a convex counter-clockwise ``polygon`` (v, 2),
    0 if they meet (world frame, [length]).

    >>> square = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    >>> segment_polygon_distance(np.array([-3.0, 0.0]), np.array([3.0, 0.0]), square)
    0.0
    >>> segment_polygon_distance(np.array([-3.0, 2.0]), np.array([3.0, 2.0]), square)
    1.0
    """
    def inside(x: np.ndarray) -> bool:
        return all(_cross(polygon[(i + 1) % len(polygon)] - polygon[i], x - polygon[i]) >= 0
                   for i in range(len(polygon)))

    if inside(p) or inside(q):
        return 0.0
    best = math.inf
    r = q - p
    for i in range(len(polygon)):
        a, b = polygon[i], polygon[(i + 1) % len(polygon)]
        s = b - a
        den = _cross(r, s)
        if abs(den) > 1e-12:
            t, u = _cross(a - p, s) / den, _cross(a - p, r) / den
            if 0.0 <= t <= 1.0 and 0.0 <= u <= 1.0:
                return 0.0
        best = min(best, _point_segment(p, a, b), _point_segment(q, a, b),
                   _point_segment(a, p, q), _point_segment(b, p, q))
    return best


def detour(robot: np.ndarray, target: np.ndarray, pose: np.ndarray, outline: np.ndarray,
           radius: float, clearance: float, turn: float = math.radians(50.0)) -> np.ndarray:
    """Where a disc of ``radius`` at ``robot`` heads for ``target`` without crossing the
    part (``outline`` at ``pose``): ``target`` itself if the way is clear, else a point
    ``clearance`` outside the part's circumcircle, at most ``turn`` round it from the
    robot towards the target (re-evaluated each control step, the robot circles the part).

    >>> square = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    >>> pose = np.zeros(3)
    >>> detour(np.array([-3.0, 0.0]), np.array([-3.0, 2.0]), pose, square, 0.5, 0.5).tolist()
    [-3.0, 2.0]
    >>> w = detour(np.array([-3.0, 0.0]), np.array([3.0, 0.0]), pose, square, 0.5, 0.5)
    >>> bool(np.hypot(*w) > 2.3 and w[1] != 0.0)
    True
    """
    polygon = to_world(pose, outline)
    if segment_polygon_distance(robot, target, polygon) > radius + 0.2:
        return target
    centre = pose[:2]
    ar = math.atan2(robot[1] - centre[1], robot[0] - centre[0])
    at = math.atan2(target[1] - centre[1], target[0] - centre[0])
    step = float(np.clip(wrap(at - ar), -turn, turn))
    if step == 0.0:  # exactly opposite: go round counter-clockwise
        step = turn
    reach = float(np.max(np.hypot(outline[:, 0], outline[:, 1]))) + radius + clearance
    return centre + reach * np.array([math.cos(ar + step), math.sin(ar + step)])
