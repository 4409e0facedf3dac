"""Physics start geometry: parts in the box, nothing overlapping, before pymunk sees it."""

from __future__ import annotations

import math

import numpy as np
import pytest

import assembly_sim as a
from assembly_sim.config.geometry import (
    DIAMOND,
    WALL_RADIUS,
    check_parts,
    check_robot_starts,
    part_polygons,
)
from assembly_sim.config.scenario import THESIS_BOX, THESIS_PARTS
from assembly_sim.core.errors import ScenarioError

HALF = math.pi / 2
THESIS_ROBOTS = np.array([(-6.0 + 2.0 * i, 3.0) for i in range(6)])


def test_the_thesis_layout_passes():
    check_parts(THESIS_BOX, THESIS_PARTS)
    check_robot_starts(THESIS_ROBOTS, 0.6, THESIS_BOX, THESIS_PARTS)
    a.load("assembly_hexagon")


def test_the_world_builds_the_shapes_checked_here():
    world = pytest.importorskip("assembly_sim.physics.world")
    assert world.AssemblyLayout().diamond == DIAMOND
    w = world.AssemblyWorld()
    walls = [s for s in w.space.shapes if s.body is w.space.static_body]
    assert walls and all(s.radius == WALL_RADIUS for s in walls)


@pytest.mark.parametrize(("parts", "words"), [
    ([(-30.0, 35.0, 0.0), (-30.0, 38.0, 0.0)], ["parts[0]", "parts[1]", "overlap"]),
    ([(0.0, 40.0, 0.0), (4.0, 40.0, HALF)], ["overlap"]),
    ([(-37.0, 40.0, 0.0)], ["parts[0]", "straddles a wall"]),
    ([(0.0, 79.0, HALF)], ["straddles a wall"]),
    ([(-60.0, 40.0, 0.0)], ["is outside physics.box"]),
])
def test_bad_part_layouts_are_one_line_errors(parts, words):
    with pytest.raises(ScenarioError) as info:
        check_parts(THESIS_BOX, parts)
    for word in words:
        assert word in str(info.value)


def test_touching_parts_and_walls_are_allowed():
    # tip to tip along the long axis, and a tip on the left wall
    check_parts(THESIS_BOX, [(-35.0, 40.0, 0.0), (-25.0, 40.0, 0.0)])
    # short-axis neighbours 2 * 5 / sqrt(3) apart touch corner to corner; closer overlap
    gap = 2 * 5 / math.sqrt(3)
    check_parts(THESIS_BOX, [(0.0, 20.0, 0.0), (0.0, 20.0 + gap, 0.0)])
    with pytest.raises(ScenarioError):
        check_parts(THESIS_BOX, [(0.0, 20.0, 0.0), (0.0, 20.0 + 0.99 * gap, 0.0)])


def test_polygons_are_posed_diamonds():
    poly = part_polygons([(1.0, 2.0, HALF)])[0]
    assert poly.shape == (4, 2)
    # the long axis turned to y: tips at (1, 2 -+ 5)
    assert np.allclose(poly[[0, 2]], [[1.0, -3.0], [1.0, 7.0]])


@pytest.mark.parametrize(("points", "words"), [
    ([(-30.0, 35.0)], ["robot 0", "overlaps physics.parts[0]"]),       # at a part's centre
    ([(-30.0, 40.5)], ["overlaps physics.parts[0]"]),                  # 0.5 from its tip
    ([(0.0, 3.0), (1.0, 3.0)], ["robots 0 and 1 overlap"]),
    ([(-39.5, 3.0)], ["robot 0", "not inside physics.box"]),
])
def test_bad_robot_starts_are_one_line_errors(points, words):
    with pytest.raises(ScenarioError) as info:
        check_robot_starts(np.array(points), 0.6, THESIS_BOX, THESIS_PARTS)
    for word in words:
        assert word in str(info.value)
    assert "\n" not in str(info.value)


def test_a_robot_just_off_a_part_tip_is_fine():
    check_robot_starts(np.array([(-30.0, 40.61)]), 0.6, THESIS_BOX, THESIS_PARTS)


def test_large_ensembles_use_the_tree_and_find_the_one_overlap():
    side = np.arange(-35.0, 35.0, 1.5)
    grid = np.stack(np.meshgrid(side, side + 40.0), axis=-1).reshape(-1, 2)
    assert len(grid) > 1024  # the k-d tree path
    check_robot_starts(grid, 0.7, THESIS_BOX)
    grid[777] = grid[778] + [0.1, 0.0]
    with pytest.raises(ScenarioError, match="robots 777 and 778 overlap"):
        check_robot_starts(grid, 0.7, THESIS_BOX)


def test_the_physics_build_rejects_a_robot_inside_a_part():
    points = [[-30.0, 35.0]] + [[-4.0 + 2 * i, 3.0] for i in range(5)]
    # loading cannot check starts (formations sit above config); the build does
    s = a.load("assembly_hexagon", [f"start.points={points}"])
    with pytest.raises(ScenarioError, match="overlaps physics.parts"):
        a.run(s.with_changes(steps=1))
