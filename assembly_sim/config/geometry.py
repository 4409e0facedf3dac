"""The physics world's start geometry, checked with numpy before pymunk sees it.

pymunk separates overlapping shapes with large impulses: a part inside a wall, two parts
inside each other or a robot inside a part would be flung apart on the first step, and a
run would go on from that garbage. These checks reject such a start with a one-line
:class:`ScenarioError` naming the keys. Touching is allowed; overlapping is not.

The shapes are those of ``physics.world``: convex part outlines (:func:`part_outline` of a
``[[parts]]`` entry, :data:`DIAMOND` for the ``physics.parts`` shorthand, in the part
frame, posed ``[x, y, angle]``), discs of ``physics.robot_radius``, and the box's four
walls, segments of radius :data:`WALL_RADIUS` whose inner faces are the box edges.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..core.errors import ScenarioError

__all__ = ["DIAMOND", "WALL_RADIUS", "check_parts", "check_robot_starts", "is_hexagon_diamond",
           "part_outline", "part_polygons", "rotational_symmetry"]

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
#: Vertices per part, in the part frame: one (v_i, 2) outline per part.
Outlines = Sequence[Sequence[Sequence[float]]]


def part_outline(part: Any) -> tuple[tuple[float, float], ...]:
    """The convex outline of a ``[[parts]]`` entry (``config.parts.Part``) in its part
    frame, counter-clockwise, centroid at the origin [length].

    Raises a one-line :class:`ScenarioError` for a polygon that is not convex or has no
    area.

    >>> from types import SimpleNamespace as P
    >>> part_outline(P(shape="square", size=(2.0,), vertices=()))
    ((-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0))
    >>> [tuple(round(c, 6) for c in v) for v in part_outline(P(shape="diamond", size=(),
    ...                                                      vertices=()))] == [
    ...     tuple(round(c, 6) for c in v) for v in DIAMOND]
    True
    """
    shape, size = part.shape, tuple(part.size)
    if shape == "diamond":
        long = size[0] if size else 10.0
        short = size[1] if len(size) > 1 else long / math.sqrt(3.0)
        pts = [(-long / 2, 0.0), (0.0, -short / 2), (long / 2, 0.0), (0.0, short / 2)]
    elif shape == "triangle":
        r = size[0] / math.sqrt(3.0)  # circumradius of the equilateral triangle
        pts = [(r * math.cos(a), r * math.sin(a)) for a in (0.0, 2 * math.pi / 3,
                                                            4 * math.pi / 3)]
    elif shape in ("square", "rect"):
        length = size[0]
        width = size[1] if len(size) > 1 else length
        pts = [(-length / 2, -width / 2), (length / 2, -width / 2), (length / 2, width / 2),
               (-length / 2, width / 2)]
    else:
        pts = [(float(x), float(y)) for x, y in part.vertices]
        return _convex(pts)
    return tuple((float(x), float(y)) for x, y in pts)


def _convex(pts: list[tuple[float, float]]) -> tuple[tuple[float, float], ...]:
    """``pts`` as a counter-clockwise convex polygon about its centroid, or an error."""
    xy = np.array(pts, dtype=float)
    area2 = float(np.sum(xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1]))
    if area2 < 0:  # clockwise: reverse
        xy, area2 = xy[::-1], -area2
    span = float(np.ptp(xy, axis=0).max())
    if not area2 > 1e-12 * max(span, 1e-300) ** 2:
        raise ScenarioError(f"vertices {_show_list(pts)} enclose no area")
    edges = np.roll(xy, -1, axis=0) - xy
    turns = edges[:, 0] * np.roll(edges[:, 1], -1) - edges[:, 1] * np.roll(edges[:, 0], -1)
    if (turns < -1e-12 * span * span).any():
        raise ScenarioError(f"vertices {_show_list(pts)} are not convex (or cross); pymunk "
                            "takes convex outlines: split the part or give its hull")
    # centroid of the polygon (area-weighted), the centre pymunk turns the body about
    cross = xy[:, 0] * np.roll(xy[:, 1], -1) - np.roll(xy[:, 0], -1) * xy[:, 1]
    cx = float(np.sum((xy[:, 0] + np.roll(xy[:, 0], -1)) * cross) / (3.0 * area2))
    cy = float(np.sum((xy[:, 1] + np.roll(xy[:, 1], -1)) * cross) / (3.0 * area2))
    return tuple((float(x - cx), float(y - cy)) for x, y in xy)


def _show_list(pts: Sequence[Sequence[float]]) -> str:
    text = "[" + ", ".join(f"[{_show(p)}]" for p in pts) + "]"
    return text if len(text) <= 80 else text[:77] + "..."


def is_hexagon_diamond(outline: Sequence[Sequence[float]]) -> bool:
    """Whether an outline (:func:`part_outline`) is a 60/120-degree rhombus with its long
    diagonal on the part's x axis, as the demo's diamond: three of them tile a hexagon.

    >>> is_hexagon_diamond(DIAMOND), is_hexagon_diamond([(-1, -1), (1, -1), (1, 1), (-1, 1)])
    (True, False)
    """
    if len(outline) != 4:
        return False
    (x0, y0), (x1, y1), (x2, y2), (x3, y3) = outline
    long, short = x2 - x0, y3 - y1
    tiny = 1e-9 * max(abs(long), 1e-300)
    return bool(abs(y0) < tiny and abs(y2) < tiny and abs(x1) < tiny and abs(x3) < tiny
                and long > 0 and abs(short * math.sqrt(3.0) - long) <= 1e-9 * long)


def rotational_symmetry(vertices: Any, max_order: int = 12) -> int:
    """The largest k <= ``max_order`` such that turning the outline by 360/k degrees about
    its centroid maps its vertices onto themselves (1: none).

    The one definition of a part's symmetry: the planner aims a part's angle modulo it
    (``planning.shapes.PartShape.symmetry``, of the outline's convex hull), the assembly
    metric judges the angle error modulo it (``assembly.targets``) and the goldens record
    it, so all three agree. 12 is the most a golden file may record
    (``golden.MAX_SYMMETRY``): a regular 16-gon counts as 8-fold, a 13-gon as 1. A vertex
    must land within 1e-6 of the outline's size of another one.

    >>> rotational_symmetry(DIAMOND), rotational_symmetry([[1, 1], [-1, 1], [-1, -1], [1, -1]])
    (2, 4)
    """
    pts = np.asarray(vertices, dtype=float)
    pts = pts - pts.mean(axis=0)
    scale = max(float(np.abs(pts).max()), 1e-12)
    # k-fold symmetry needs k vertices at least (none is at the centroid of a convex part)
    for k in range(min(max_order, len(pts)), 1, -1):
        a = 2 * math.pi / k
        rot = pts @ np.array([[math.cos(a), math.sin(a)], [-math.sin(a), math.cos(a)]])
        gaps = np.linalg.norm(rot[:, None, :] - pts[None, :, :], axis=2).min(axis=1)
        if gaps.max() <= 1e-6 * scale:
            return k
    return 1


def _outlines(count: int, diamond: Sequence[Sequence[float]],
              shapes: Outlines | None) -> list[np.ndarray]:
    if shapes is None:
        return [np.asarray(diamond, dtype=float)] * count
    if len(shapes) != count:
        raise ValueError(f"{len(shapes)} outlines for {count} parts")
    return [np.asarray(v, dtype=float) for v in shapes]


def _padded(outlines: list[np.ndarray]) -> np.ndarray:
    """Outlines as one (k, v, 2) array: shorter ones repeat their last vertex (a
    zero-length edge, which the tests below skip)."""
    most = max((len(o) for o in outlines), default=3)
    return np.stack([np.concatenate([o, np.repeat(o[-1:], most - len(o), axis=0)])
                     for o in outlines]) if outlines else np.zeros((0, most, 2))


def part_polygons(parts: Any, diamond: Sequence[Sequence[float]] = DIAMOND,
                  shapes: Outlines | None = None) -> np.ndarray:
    """Every part's vertices in the world frame, shape (k, v, 2) [length].

    ``shapes`` gives each part its own outline (shorter ones are padded by repeating their
    last vertex); without it every part is ``diamond``.

    >>> part_polygons([(1.0, 2.0, math.pi / 2)])[0, 0].round(12).tolist()
    [1.0, -3.0]
    """
    poses = np.asarray(parts, dtype=float).reshape(-1, 3)
    shape = _padded(_outlines(len(poses), diamond, shapes)) if shapes is not None else \
        np.broadcast_to(np.asarray(diamond, dtype=float), (len(poses), len(diamond), 2))
    c, s = np.cos(poses[:, 2])[:, None], np.sin(poses[:, 2])[:, None]
    x = c * shape[..., 0] - s * shape[..., 1]
    y = s * shape[..., 0] + c * shape[..., 1]
    return np.stack([x + poses[:, None, 0], y + poses[:, None, 1]], axis=-1)


def _show(point: Sequence[float]) -> str:
    return ", ".join(f"{v:g}" for v in point)


def _check_in_box(polygons: np.ndarray, parts: np.ndarray, box: Box, key: str) -> None:
    x_min, y_min, x_max, y_max = box
    low, high = polygons.min(axis=1), polygons.max(axis=1)
    inside = (low[:, 0] >= x_min - _TOUCH) & (low[:, 1] >= y_min - _TOUCH) & \
        (high[:, 0] <= x_max + _TOUCH) & (high[:, 1] <= y_max + _TOUCH)
    for i in np.flatnonzero(~inside)[:1]:
        x, y, _ = parts[i]
        centre_in = x_min < x < x_max and y_min < y < y_max
        where = "straddles a wall of" if centre_in else "is outside"
        raise ScenarioError(
            f"{key}[{i}] = [{_show(parts[i])}] {where} physics.box = {list(box)} "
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
        length = np.linalg.norm(normals, axis=-1, keepdims=True)
        # a padded outline's zero-length edges take the closing edge's normal (a repeat)
        normals = np.where(length > 0, normals / np.where(length > 0, length, 1.0),
                           (normals[:, -1:] / length[:, -1:]))
        pa = np.einsum("pvd,pnd->pvn", a, normals)
        pb = np.einsum("pvd,pnd->pvn", b, normals)
        overlap = np.minimum(pa.max(axis=1), pb.max(axis=1)) - np.maximum(pa.min(axis=1),
                                                                          pb.min(axis=1))
        depth = np.minimum(depth, overlap.min(axis=1))
    return depth


def _radii(outlines: list[np.ndarray]) -> np.ndarray:
    """Circumradius of each outline about its part frame's origin, shape (k,)."""
    return np.array([float(np.max(np.hypot(o[:, 0], o[:, 1]))) for o in outlines])


def check_parts(box: Box, parts: Sequence[Sequence[float]],
                diamond: Sequence[Sequence[float]] = DIAMOND,
                shapes: Outlines | None = None, key: str = "physics.parts") -> None:
    """Every part inside ``box`` (not straddling a wall) and no two parts overlapping.

    ``shapes`` gives each part its own convex outline (default: all ``diamond``); ``key``
    names the parts in messages (``physics.parts``, or ``parts`` with ``.start``).
    """
    poses = np.asarray(parts, dtype=float).reshape(-1, 3)
    if not len(poses):
        return
    outlines = _outlines(len(poses), diamond, shapes)
    polygons = part_polygons(poses, diamond, shapes)
    _check_in_box(polygons, poses, box, key)
    # Only parts closer than their two circumradii can touch; test those pairs exactly.
    radius = _radii(outlines)
    i, j = np.triu_indices(len(poses), k=1)
    near = np.hypot(poses[i, 0] - poses[j, 0], poses[i, 1] - poses[j, 1]) < radius[i] + radius[j]
    i, j = i[near], j[near]
    depth = _overlap_depth(polygons[i], polygons[j])
    bad = np.flatnonzero(depth > _TOUCH)
    if len(bad):
        a, b = int(i[bad[0]]), int(j[bad[0]])
        raise ScenarioError(
            f"{key}[{a}] = [{_show(poses[a])}] and {key}[{b}] = "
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
    # a padded outline's zero-length edges measure the distance to their vertex
    t = np.clip(np.einsum("pvd,pvd->pv", rel, edge)
                / np.maximum(np.einsum("pvd,pvd->pv", edge, edge), 1e-300), 0.0, 1.0)
    closest = v0 + t[..., None] * edge
    distance = np.hypot(*(centres[:, None, :] - closest).transpose(2, 0, 1)).min(axis=1)
    cross = edge[..., 0] * rel[..., 1] - edge[..., 1] * rel[..., 0]
    inside = (cross >= 0).all(axis=1)
    return np.where(inside, -distance, distance)


def check_robot_starts(points: np.ndarray, radius: float, box: Box,
                       parts: Sequence[Sequence[float]] = (),
                       diamond: Sequence[Sequence[float]] = DIAMOND,
                       shapes: Outlines | None = None, key: str = "physics.parts") -> None:
    """Robots (discs of ``radius`` at ``points``, (n, 2)) inside the box, apart, off parts.

    ``shapes`` gives each part its own convex outline (default: all ``diamond``). Raises a
    one-line :class:`ScenarioError` naming the first robot (and part) at fault.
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
    polygons = part_polygons(poses, diamond, shapes)
    reach = radius + _radii(_outlines(len(poses), diamond, shapes))
    for j in range(len(poses)):
        near = np.flatnonzero(np.hypot(x - poses[j, 0], y - poses[j, 1]) < reach[j])
        if not len(near):
            continue
        gap = _disc_polygon_gap(points[near], np.broadcast_to(polygons[j], (len(near),)
                                                              + polygons[j].shape))
        bad = np.flatnonzero(gap < radius - _TOUCH)
        if len(bad):
            i = int(near[bad[0]])
            raise ScenarioError(
                f"start: robot {i} at ({x[i]:g}, {y[i]:g}) overlaps {key}[{j}] = "
                f"[{_show(poses[j])}] (physics.robot_radius = {radius:g})")
