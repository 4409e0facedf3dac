"""The physics world's start geometry, checked with numpy before pymunk sees it.

pymunk separates overlapping shapes with large impulses: a part inside a wall, two parts
inside each other or a robot inside a part would be flung apart on the first step, and a
run would go on from that garbage. These checks reject such a start with a one-line
:class:`ScenarioError` naming the keys. Touching is allowed; overlapping is not.

The shapes are those of ``physics.world``: diamonds (:data:`DIAMOND` in the part frame,
posed ``[x, y, angle]``), discs of ``physics.robot_radius``, and the box's four walls,
segments of radius :data:`WALL_RADIUS` whose inner faces are the box edges.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..core.errors import ScenarioError

__all__ = ["DIAMOND", "WALL_RADIUS", "check_parts", "check_robot_starts", "part_polygons"]

#: A part: (4, 2) diamond vertices in the part frame [length], counter-clockwise; the long
#: axis (10) is the part's x axis, the 120-degree corners are at (0, +-5 / sqrt(3)).
DIAMOND: tuple[tuple[float, float], ...] = (
    (-5.0, 0.0), (0.0, -5.0 / math.sqrt(3.0)), (5.0, 0.0), (0.0, 5.0 / math.sqrt(3.0)),
)
#: Radius of the wall segments [length]; a wall is 2 WALL_RADIUS thick. Thick walls cost
#: nothing (only their inner faces are ever touched) and keep a fast robot from tunnelling:
#: a body is pushed back out only while its centre has not crossed the wall's centre line.
WALL_RADIUS = 5.0
#: Overlaps smaller than this [length] count as touching (rounding of the poses).
_TOUCH = 1e-9

Box = Sequence[float]


def part_polygons(parts: Any,
                  diamond: Sequence[Sequence[float]] = DIAMOND) -> np.ndarray:
    """Every part's vertices in the world frame, shape (k, v, 2) [length].

    >>> part_polygons([(1.0, 2.0, math.pi / 2)])[0, 0].round(12).tolist()
    [1.0, -3.0]
    """
    poses = np.asarray(parts, dtype=float).reshape(-1, 3)
    shape = np.asarray(diamond, dtype=float)
    c, s = np.cos(poses[:, 2]), np.sin(poses[:, 2])
    x = c[:, None] * shape[None, :, 0] - s[:, None] * shape[None, :, 1]
    y = s[:, None] * shape[None, :, 0] + c[:, None] * shape[None, :, 1]
    return np.stack([x + poses[:, None, 0], y + poses[:, None, 1]], axis=-1)


def _show(point: Sequence[float]) -> str:
    return ", ".join(f"{v:g}" for v in point)


def _check_in_box(polygons: np.ndarray, parts: np.ndarray, box: Box) -> None:
    x_min, y_min, x_max, y_max = box
    low, high = polygons.min(axis=1), polygons.max(axis=1)
    inside = (low[:, 0] >= x_min - _TOUCH) & (low[:, 1] >= y_min - _TOUCH) & \
        (high[:, 0] <= x_max + _TOUCH) & (high[:, 1] <= y_max + _TOUCH)
    for i in np.flatnonzero(~inside)[:1]:
        x, y, _ = parts[i]
        centre_in = x_min < x < x_max and y_min < y < y_max
        where = "straddles a wall of" if centre_in else "is outside"
        raise ScenarioError(
            f"physics.parts[{i}] = [{_show(parts[i])}] {where} physics.box = {list(box)} "
            f"(its corners span x {low[i, 0]:g} .. {high[i, 0]:g}, y {low[i, 1]:g} .. "
            f"{high[i, 1]:g})")


def _overlap_depth(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Separating-axis overlap of convex polygon pairs, shape (p,); <= 0: apart or touching.

    ``a``, ``b``: (p, v, 2). The depth is the smallest overlap of the two projections over
    every edge normal of both polygons.
    """
    depth = np.full(len(a), np.inf)
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=1) - poly
        normals = np.stack([-edges[..., 1], edges[..., 0]], axis=-1)
        normals /= np.linalg.norm(normals, axis=-1, keepdims=True)
        pa = np.einsum("pvd,pnd->pvn", a, normals)
        pb = np.einsum("pvd,pnd->pvn", b, normals)
        overlap = np.minimum(pa.max(axis=1), pb.max(axis=1)) - np.maximum(pa.min(axis=1),
                                                                          pb.min(axis=1))
        depth = np.minimum(depth, overlap.min(axis=1))
    return depth


def check_parts(box: Box, parts: Sequence[Sequence[float]],
                diamond: Sequence[Sequence[float]] = DIAMOND) -> None:
    """Every part inside ``box`` (not straddling a wall) and no two parts overlapping."""
    poses = np.asarray(parts, dtype=float).reshape(-1, 3)
    if not len(poses):
        return
    polygons = part_polygons(poses, diamond)
    _check_in_box(polygons, poses, box)
    # Only parts closer than two circumradii can touch; test those pairs exactly.
    reach = 2 * float(np.max(np.hypot(*np.asarray(diamond, dtype=float).T)))
    i, j = np.triu_indices(len(poses), k=1)
    near = np.hypot(poses[i, 0] - poses[j, 0], poses[i, 1] - poses[j, 1]) < reach
    i, j = i[near], j[near]
    depth = _overlap_depth(polygons[i], polygons[j])
    bad = np.flatnonzero(depth > _TOUCH)
    if len(bad):
        a, b = int(i[bad[0]]), int(j[bad[0]])
        raise ScenarioError(
            f"physics.parts[{a}] = [{_show(poses[a])}] and physics.parts[{b}] = "
            f"[{_show(poses[b])}] overlap by {depth[bad[0]]:.3g}; pymunk would fling them apart")


def _nearest_pair(points: np.ndarray) -> tuple[int, int, float]:
    """The two closest points (a < b) and their distance; brute force or a k-d tree."""
    n = len(points)
    if n <= 1024:
        gaps = np.hypot(points[:, None, 0] - points[None, :, 0],
                        points[:, None, 1] - points[None, :, 1])
        np.fill_diagonal(gaps, np.inf)
        row, col = (int(v) for v in np.unravel_index(int(np.argmin(gaps)), gaps.shape))
        return min(row, col), max(row, col), float(gaps[row, col])
    from scipy.spatial import cKDTree

    distance, index = cKDTree(points).query(points, k=2)
    a = int(np.argmin(distance[:, 1]))
    b = int(index[a, 1])
    return min(a, b), max(a, b), float(distance[a, 1])


def _disc_polygon_gap(centres: np.ndarray, polygons: np.ndarray) -> np.ndarray:
    """Signed distance from each centre to its convex CCW polygon, shape (p,): < 0 inside."""
    v0 = polygons
    v1 = np.roll(polygons, -1, axis=1)
    edge = v1 - v0
    rel = centres[:, None, :] - v0
    t = np.clip(np.einsum("pvd,pvd->pv", rel, edge) / np.einsum("pvd,pvd->pv", edge, edge),
                0.0, 1.0)
    closest = v0 + t[..., None] * edge
    distance = np.hypot(*(centres[:, None, :] - closest).transpose(2, 0, 1)).min(axis=1)
    cross = edge[..., 0] * rel[..., 1] - edge[..., 1] * rel[..., 0]
    inside = (cross >= 0).all(axis=1)
    return np.where(inside, -distance, distance)


def check_robot_starts(points: np.ndarray, radius: float, box: Box,
                       parts: Sequence[Sequence[float]] = (),
                       diamond: Sequence[Sequence[float]] = DIAMOND) -> None:
    """Robots (discs of ``radius`` at ``points``, (n, 2)) inside the box, apart, off parts.

    Raises a one-line :class:`ScenarioError` naming the first robot (and part) at fault.
    """
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    x_min, y_min, x_max, y_max = box
    x, y = points[:, 0], points[:, 1]
    outside = ~((x >= x_min + radius) & (x <= x_max - radius)
                & (y >= y_min + radius) & (y <= y_max - radius))
    for i in np.flatnonzero(outside)[:1]:
        raise ScenarioError(f"start: robot {i} at ({x[i]:g}, {y[i]:g}) with physics.robot_radius"
                            f" = {radius:g} is not inside physics.box = {list(box)}")
    if len(points) > 1:
        a, b, apart = _nearest_pair(points)
        if apart < 2 * radius - _TOUCH:
            raise ScenarioError(f"start: robots {a} and {b} overlap (centres {apart:g} apart, "
                                f"physics.robot_radius = {radius:g})")
    poses = np.asarray(parts, dtype=float).reshape(-1, 3)
    if not len(poses):
        return
    polygons = part_polygons(poses, diamond)
    reach = radius + float(np.max(np.hypot(*np.asarray(diamond, dtype=float).T)))
    for j in range(len(poses)):
        near = np.flatnonzero(np.hypot(x - poses[j, 0], y - poses[j, 1]) < reach)
        if not len(near):
            continue
        gap = _disc_polygon_gap(points[near], np.broadcast_to(polygons[j], (len(near),)
                                                              + polygons[j].shape))
        bad = np.flatnonzero(gap < radius - _TOUCH)
        if len(bad):
            i = int(near[bad[0]])
            raise ScenarioError(
                f"start: robot {i} at ({x[i]:g}, {y[i]:g}) overlaps physics.parts[{j}] = "
                f"[{_show(poses[j])}] (physics.robot_radius = {radius:g})")
