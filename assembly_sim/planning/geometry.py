"""Plane geometry for the planner: convex polygons, discs, and shortest paths around them.

Pure functions on numpy arrays. Polygons are ``(v, 2)`` vertex arrays, counter-clockwise
and convex (a part's outline goes through :func:`convex_hull` first); poses are
``[x, y, angle]`` of a body's origin [length, length, rad]. Every function is
deterministic: ties are broken by index, never by hashing or set order.

Collision-free paths are shortest paths in a *visibility graph*: the nodes are the start,
the goal and the vertices of the obstacles (each a convex polygon, already grown by what
must keep clear of it, the configuration-space obstacle); an edge joins two nodes whose
segment enters no obstacle's interior and stays inside the free rectangle. Dijkstra on
that graph gives the shortest polyline that touches obstacles only at their boundary.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence

import numpy as np

__all__ = [
    "Rect",
    "area_centroid",
    "convex_hull",
    "disc_polygon",
    "grow",
    "escape",
    "minkowski_difference",
    "overlap",
    "point_in_polygon",
    "points_in_polygons",
    "points_to_polygon",
    "polygon_distance",
    "polygon_gap",
    "posed",
    "rotate",
    "segment_blocked",
    "shortest_path",
]

#: (x_min, y_min, x_max, y_max) [length].
Rect = tuple[float, float, float, float]
#: A point (2,) or pose (3,): an array or a sequence of floats.
Point = np.ndarray | Sequence[float]

#: Points closer than this [length] count as the same point; overlaps smaller count as touching.
TOL = 1e-9


def rotate(points: np.ndarray, angle: float) -> np.ndarray:
    """``points`` (..., 2) rotated by ``angle`` [rad] about the origin, same shape."""
    c, s = math.cos(angle), math.sin(angle)
    p = np.asarray(points, dtype=float)
    return np.stack([c * p[..., 0] - s * p[..., 1], s * p[..., 0] + c * p[..., 1]], axis=-1)


def posed(points: np.ndarray, pose: Point) -> np.ndarray:
    """Body-frame ``points`` (..., 2) in the world at ``pose`` ``[x, y, angle]``.

    >>> posed(np.array([[1.0, 0.0]]), (2.0, 3.0, math.pi / 2)).round(12).tolist()
    [[2.0, 4.0]]
    """
    return rotate(points, float(pose[2])) + np.asarray(pose[:2], dtype=float)


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull (Andrew's monotone chain), shape (h, 2).

    Collinear points are dropped; the first vertex is the lowest-x (then lowest-y) point.

    >>> convex_hull(np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]])).tolist()
    [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    """
    pts = np.unique(np.asarray(points, dtype=float).reshape(-1, 2), axis=0)  # sorted by x, y
    if len(pts) <= 2:
        return pts

    def half(seq: np.ndarray) -> list[np.ndarray]:
        chain: list[np.ndarray] = []
        for p in seq:
            while len(chain) >= 2:
                a, b = chain[-2], chain[-1]
                if (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) > TOL:
                    break
                chain.pop()
            chain.append(p)
        return chain

    lower, upper = half(pts), half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1])


def area_centroid(polygon: np.ndarray) -> tuple[float, np.ndarray]:
    """Signed area and centroid (2,) of a simple polygon (v, 2); area > 0 if counter-clockwise.

    >>> area, c = area_centroid(np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]))
    >>> area, c.tolist()
    (4.0, [1.0, 1.0])
    """
    p = np.asarray(polygon, dtype=float)
    q = np.roll(p, -1, axis=0)
    cross = p[:, 0] * q[:, 1] - q[:, 0] * p[:, 1]
    area = 0.5 * float(cross.sum())
    if abs(area) < TOL:
        return 0.0, p.mean(axis=0)
    c = ((p + q) * cross[:, None]).sum(axis=0) / (6.0 * area)
    return area, c


def disc_polygon(centre: Point, radius: float, sides: int = 12) -> np.ndarray:
    """A regular polygon that contains the disc (its edges touch the circle), (sides, 2)."""
    k = np.arange(sides)
    a = 2.0 * math.pi * (k + 0.5) / sides
    r = radius / math.cos(math.pi / sides)
    return np.stack([centre[0] + r * np.cos(a), centre[1] + r * np.sin(a)], axis=-1)


def grow(polygon: np.ndarray, distance: float, arc_step: float = math.pi / 6) -> np.ndarray:
    """A convex polygon containing ``polygon`` grown by ``distance`` (its Minkowski sum with
    a disc), with each rounded corner replaced by edges tangent to the arc; (m, 2).

    ``polygon`` must be convex and counter-clockwise. Every point of the result is within
    ``distance / cos(arc_step / 2)`` of the polygon, and every point within ``distance``
    is inside the result.
    """
    p = convex_hull(polygon)
    if distance <= 0:
        return p
    if len(p) < 3:
        return convex_hull(np.vstack([disc_polygon(v, distance) for v in p]))
    edges = np.roll(p, -1, axis=0) - p
    normals = np.stack([edges[:, 1], -edges[:, 0]], axis=-1)  # outward for CCW
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    out = []
    v = len(p)
    for i in range(v):
        n_in = normals[i - 1]  # the edge ending at vertex i
        n_out = normals[i]  # the edge starting at vertex i
        a0 = math.atan2(n_in[1], n_in[0])
        a1 = math.atan2(n_out[1], n_out[0])
        sweep = (a1 - a0) % (2.0 * math.pi)
        steps = max(1, math.ceil(sweep / arc_step - 1e-9))
        # tangent-edge polygon of the arc: corners at radius d / cos(half step)
        half = 0.5 * sweep / steps
        r = distance / math.cos(half)
        for k in range(steps):
            a = a0 + (2 * k + 1) * half
            out.append(p[i] + r * np.array([math.cos(a), math.sin(a)]))
    return convex_hull(np.array(out))


def minkowski_difference(obstacle: np.ndarray, body: np.ndarray) -> np.ndarray:
    """The configuration-space obstacle of a translating convex ``body`` (body frame,
    relative to its reference point) against a convex ``obstacle``: the reference points
    at which the two overlap, ``hull(obstacle - body)``, shape (m, 2)."""
    diff = np.asarray(obstacle, float)[:, None, :] - np.asarray(body, float)[None, :, :]
    return convex_hull(diff.reshape(-1, 2))


def point_in_polygon(point: Point, polygon: np.ndarray, margin: float = TOL) -> bool:
    """Whether ``point`` is strictly inside the convex CCW ``polygon`` by more than ``margin``."""
    p = np.asarray(polygon, dtype=float)
    e = np.roll(p, -1, axis=0) - p
    rel = np.asarray(point, dtype=float) - p
    cross = e[:, 0] * rel[:, 1] - e[:, 1] * rel[:, 0]
    lengths = np.hypot(e[:, 0], e[:, 1])
    return bool(np.all(cross > margin * lengths))


def polygon_distance(point: Point, polygon: np.ndarray) -> float:
    """Distance from ``point`` to the convex ``polygon`` (0 inside) [length]."""
    p = np.asarray(polygon, dtype=float)
    q = np.roll(p, -1, axis=0)
    x = np.asarray(point, dtype=float)
    if point_in_polygon(x, p, 0.0):
        return 0.0
    d = q - p
    t = np.clip(((x - p) * d).sum(axis=1) / np.maximum((d * d).sum(axis=1), TOL), 0.0, 1.0)
    closest = p + t[:, None] * d
    return float(np.hypot(*(closest - x).T).min())


def points_to_polygon(points: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    """Distance of each of ``points`` (m, 2) to the convex ``polygon`` (0 inside), (m,)."""
    x = np.asarray(points, dtype=float).reshape(-1, 2)
    p = np.asarray(polygon, dtype=float)
    d = np.roll(p, -1, axis=0) - p
    rel = x[:, None, :] - p[None, :, :]
    t = np.clip((rel * d).sum(axis=-1) / np.maximum((d * d).sum(axis=1), TOL), 0.0, 1.0)
    closest = p[None] + t[..., None] * d[None]
    dist = np.hypot(*(closest - x[:, None, :]).transpose(2, 0, 1)).min(axis=1)
    return np.where(points_in_polygons(x, [p], 0.0), 0.0, dist)


def segment_blocked(a: np.ndarray, b: np.ndarray, polygons: Sequence[np.ndarray]) -> np.ndarray:
    """For each segment ``a[j] -> b[j]`` (m, 2), whether it enters any polygon's interior;
    shape (m,) bool.

    Cyrus-Beck clipping against each convex CCW polygon: the segment enters the interior
    when the clipped parameter interval is longer than a tolerance, so segments that run
    along an edge or touch a vertex are free. Only segments whose bounding box meets the
    polygon's are clipped.
    """
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    b = np.asarray(b, dtype=float).reshape(-1, 2)
    d = b - a
    length = np.hypot(d[:, 0], d[:, 1])
    low, high = np.minimum(a, b), np.maximum(a, b)
    blocked = np.zeros(len(a), dtype=bool)
    for poly in polygons:
        p = np.asarray(poly, dtype=float)
        pl, ph = p.min(axis=0), p.max(axis=0)
        near = np.flatnonzero(~blocked & (high[:, 0] > pl[0]) & (low[:, 0] < ph[0])
                              & (high[:, 1] > pl[1]) & (low[:, 1] < ph[1]))
        if not len(near):
            continue
        e = np.roll(p, -1, axis=0) - p
        n = np.stack([e[:, 1], -e[:, 0]], axis=-1)  # outward normals
        n /= np.maximum(np.hypot(n[:, 0], n[:, 1]), TOL)[:, None]
        # inside: n . (x - p_i) < 0 for all i; x = a + t d
        an, dn = a[near], d[near]
        num = -((an[:, None, :] - p[None, :, :]) * n[None, :, :]).sum(axis=-1)  # (m, v)
        den = (dn[:, None, :] * n[None, :, :]).sum(axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = num / den
        enter = np.where(den < 0, t, -np.inf).max(axis=1)
        leave = np.where(den > 0, t, np.inf).min(axis=1)
        parallel_out = ((np.abs(den) <= TOL) & (num <= TOL)).any(axis=1)
        lo, hi = np.maximum(enter, 0.0), np.minimum(leave, 1.0)
        inside = (hi - lo) * length[near] > 1e-7
        blocked[near] |= inside & ~parallel_out
    return blocked


def points_in_polygons(points: np.ndarray, polygons: Sequence[np.ndarray],
                       margin: float = TOL) -> np.ndarray:
    """For each of ``points`` (m, 2), whether it is strictly inside any of the convex CCW
    ``polygons`` (by more than ``margin``); shape (m,) bool."""
    x = np.asarray(points, dtype=float).reshape(-1, 2)
    inside = np.zeros(len(x), dtype=bool)
    for poly in polygons:
        p = np.asarray(poly, dtype=float)
        e = np.roll(p, -1, axis=0) - p
        rel = x[:, None, :] - p[None, :, :]
        cross = e[None, :, 0] * rel[..., 1] - e[None, :, 1] * rel[..., 0]
        inside |= np.all(cross > margin * np.hypot(e[:, 0], e[:, 1])[None, :], axis=1)
    return inside


def _inside_rect(points: np.ndarray, rect: Rect) -> np.ndarray:
    x0, y0, x1, y1 = rect
    return ((points[:, 0] >= x0 - TOL) & (points[:, 0] <= x1 + TOL)
            & (points[:, 1] >= y0 - TOL) & (points[:, 1] <= y1 + TOL))


def shortest_path(start: Point, goal: Point,
                  obstacles: Sequence[np.ndarray], rect: Rect) -> np.ndarray | None:
    """Shortest polyline from ``start`` to ``goal`` around convex ``obstacles`` inside
    ``rect``, shape (p, 2) with the start first and the goal last; None if there is none.

    Obstacles containing the start or the goal are left out (the caller grew them so far
    that its own end point is inside: leaving the region straight is the best it can do).
    """
    s = np.asarray(start, dtype=float)
    g = np.asarray(goal, dtype=float)
    polys = [np.asarray(o, dtype=float) for o in obstacles
             if not point_in_polygon(s, o) and not point_in_polygon(g, o)]
    direct = segment_blocked(s[None], g[None], polys)[0]
    if not direct:
        return np.array([s, g])
    verts = [v for o in polys for v in o]
    nodes = np.array([s, g] + verts) if verts else np.array([s, g])
    keep = _inside_rect(nodes, rect) & ~points_in_polygons(nodes, polys)
    keep[:2] = True
    pts = nodes[np.flatnonzero(keep)]
    m = len(pts)
    # A* with the straight distance to the goal; a node's edges are checked only when it
    # is expanded (most of the graph never is)
    h = np.hypot(*(pts - g).T)
    best = [math.inf] * m
    prev = [-1] * m
    done = [False] * m
    best[0] = 0.0
    heap = [(float(h[0]), 0)]
    while heap:
        _, u = heapq.heappop(heap)
        if done[u]:
            continue
        done[u] = True
        if u == 1:
            break
        others = np.flatnonzero(~np.array(done))
        if not len(others):
            continue
        free = ~segment_blocked(np.broadcast_to(pts[u], (len(others), 2)), pts[others], polys)
        cost = np.hypot(*(pts[others] - pts[u]).T)
        for w, c in zip(others[free].tolist(), cost[free].tolist(), strict=True):
            nd = best[u] + c
            if nd < best[w] - 1e-12:
                best[w], prev[w] = nd, u
                heapq.heappush(heap, (nd + float(h[w]), w))
    if not math.isfinite(best[1]):
        return None
    path = [1]
    while path[-1] != 0:
        path.append(prev[path[-1]])
    return pts[path[::-1]]


def overlap(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether convex polygons ``a`` and ``b`` overlap by more than touching (separating
    axes: they are apart when some edge normal of either separates their projections)."""
    for p, q in ((a, b), (b, a)):
        e = np.roll(p, -1, axis=0) - p
        n = np.stack([e[:, 1], -e[:, 0]], axis=-1)
        n /= np.maximum(np.hypot(n[:, 0], n[:, 1]), TOL)[:, None]
        if np.any((q @ n.T).min(axis=0) - (p @ n.T).max(axis=0) >= -1e-7):
            return False
    return True


def polygon_gap(a: np.ndarray, b: np.ndarray) -> float:
    """Distance between two convex polygons, 0 if they overlap [length].

    Two disjoint convex polygons are closest at a vertex of one of them.

    >>> sq = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    >>> polygon_gap(sq, sq + [3.0, 0.0]), polygon_gap(sq, sq + [0.5, 0.5])
    (2.0, 0.0)
    """
    if overlap(a, b):
        return 0.0
    return min(min(polygon_distance(v, b) for v in a), min(polygon_distance(v, a) for v in b))


def escape(point: np.ndarray, polygons: Sequence[np.ndarray], margin: float = 1e-6
           ) -> np.ndarray:
    """The nearest point to ``point`` outside every polygon, found by stepping out of each
    polygon that contains it to its nearest edge (a few rounds), shape (2,)."""
    x = np.asarray(point, dtype=float).copy()
    for _ in range(4):
        inside = [p for p in polygons if point_in_polygon(x, p)]
        if not inside:
            break
        p = np.asarray(inside[0], dtype=float)
        q = np.roll(p, -1, axis=0)
        d = q - p
        t = np.clip(((x - p) * d).sum(axis=1) / np.maximum((d * d).sum(axis=1), TOL), 0.0, 1.0)
        closest = p + t[:, None] * d
        j = int(np.argmin(np.hypot(*(closest - x).T)))
        n = np.array([d[j, 1], -d[j, 0]]) / max(math.hypot(d[j, 0], d[j, 1]), TOL)
        x = closest[j] + margin * n
    return x
