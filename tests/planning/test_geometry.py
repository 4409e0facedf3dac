"""The planner's plane geometry: hulls, grown polygons, blocked segments, shortest paths."""

from __future__ import annotations

import math

import numpy as np

from assembly_sim.planning.geometry import (
    convex_hull,
    escape,
    grow,
    minkowski_difference,
    point_in_polygon,
    polygon_distance,
    polygon_gap,
    segment_blocked,
    shortest_path,
)

SQUARE = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
BOX = (-10.0, -10.0, 10.0, 10.0)


def test_hull_is_counter_clockwise_and_drops_inner_points():
    rng = np.random.default_rng(0)
    pts = np.vstack([SQUARE, rng.uniform(-0.9, 0.9, (50, 2))])
    hull = convex_hull(pts[rng.permutation(len(pts))])
    assert sorted(map(tuple, hull.tolist())) == sorted(map(tuple, SQUARE.tolist()))
    x, y = hull[:, 0], hull[:, 1]
    assert 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)) > 0


def test_grow_contains_every_point_within_the_distance():
    grown = grow(SQUARE, 0.5)
    a = np.linspace(0, 2 * math.pi, 200, endpoint=False)
    corner_ring = np.array([1.0, 1.0]) + 0.499 * np.stack([np.cos(a), np.sin(a)], -1)
    assert all(point_in_polygon(p, grown) for p in corner_ring)
    # and nothing much farther: every vertex within d / cos(15 deg)
    assert max(polygon_distance(v, SQUARE) for v in grown) <= 0.5 / math.cos(math.pi / 12) + 1e-9


def test_segments_along_an_edge_or_through_a_vertex_are_free():
    a = np.array([[-3.0, 0.0], [-3.0, 1.0], [-2.0, -2.0], [-3.0, 3.0]])
    b = np.array([[3.0, 0.0], [3.0, 1.0], [2.0, 2.0], [3.0, 3.0]])
    # through the middle; along the top edge; through two corners (a diagonal); clear
    assert segment_blocked(a, b, [SQUARE]).tolist() == [True, False, True, False]
    touching = segment_blocked(np.array([[-2.0, 0.0]]), np.array([[0.0, 2.0]]), [SQUARE])
    assert touching.tolist() == [False]  # touches the corner (-1, 1) only


def test_shortest_path_goes_round_the_obstacle_by_the_shorter_side():
    obstacle = SQUARE + [0.0, 0.3]  # the bottom side is nearer the straight line
    path = shortest_path((-5.0, 0.0), (5.0, 0.0), [obstacle], BOX)
    assert path is not None
    assert path[0].tolist() == [-5.0, 0.0] and path[-1].tolist() == [5.0, 0.0]
    assert path[1:-1, 1].max() < 0  # below
    assert not segment_blocked(path[:-1], path[1:], [obstacle]).any()
    length = float(np.hypot(*np.diff(path, axis=0).T).sum())
    expect = 2 * math.hypot(4.0, 0.7) + 2.0
    assert abs(length - expect) < 1e-9


def test_no_path_through_a_wall_of_obstacles():
    wall = np.array([[-1.0, -11.0], [1.0, -11.0], [1.0, 11.0], [-1.0, 11.0]])
    assert shortest_path((-5.0, 0.0), (5.0, 0.0), [wall], BOX) is None


def test_configuration_obstacle_and_gaps():
    # a unit square body may not put its centre within 2 of the square's centre
    c = minkowski_difference(SQUARE, SQUARE)
    assert point_in_polygon((1.9, 0.0), c) and not point_in_polygon((2.1, 0.0), c)
    assert polygon_gap(SQUARE, SQUARE + [5.0, 0.0]) == 3.0
    assert polygon_gap(SQUARE, SQUARE + [1.0, 1.0]) == 0.0


def test_escape_steps_to_the_nearest_edge():
    out = escape(np.array([0.9, 0.0]), [SQUARE])
    assert not point_in_polygon(out, SQUARE) and abs(out[0] - 1.0) < 1e-5
