"""Parts as data: [[parts]] outlines and densities in the world, the shorthand, the checks."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import assembly_sim as a
from assembly_sim.config.geometry import DIAMOND, part_outline, rotational_symmetry
from assembly_sim.config.parts import Part, scenario_parts
from assembly_sim.core.errors import ScenarioError

HEXAGON = "assembly_hexagon"


def parts_toml(*tables: str) -> str:
    """A small physics scenario with the given [[parts]] tables."""
    return "\n".join([
        'name = "parts"', 'engine = "physics"', "steps = 5",
        "[robots]", "count = 2", "[start]", 'shape = "points"',
        "points = [[-30.0, 3.0], [30.0, 3.0]]", "[goal]", 'shape = "points"',
        "points = [[-30.0, 3.0], [30.0, 3.0]]", *tables])


def test_named_shapes_have_their_sizes_and_are_centred():
    square = part_outline(Part(start=(0, 0, 0), shape="square", size=(2.0,)))
    rect = np.array(part_outline(Part(start=(0, 0, 0), shape="rect", size=(6.0, 4.0))))
    tri = np.array(part_outline(Part(start=(0, 0, 0), shape="triangle", size=(3.0,))))
    assert np.ptp(np.array(square), axis=0).tolist() == [2.0, 2.0]
    assert np.ptp(rect, axis=0).tolist() == [6.0, 4.0]
    sides = np.linalg.norm(np.roll(tri, -1, axis=0) - tri, axis=1)
    assert sides == pytest.approx([3.0] * 3) and tri.mean(axis=0) == pytest.approx([0, 0])
    assert np.array_equal(part_outline(Part(start=(0, 0, 0))), DIAMOND)  # the shorthand's
    assert [rotational_symmetry(o) for o in (square, rect, tri, DIAMOND)] == [4, 2, 3, 2]


def test_a_polygon_is_centred_on_its_centroid_and_made_counter_clockwise():
    # a clockwise right triangle whose centroid is (1, 1)
    out = np.array(part_outline(Part(start=(0, 0, 0), shape="polygon",
                                     vertices=((0.0, 0.0), (0.0, 3.0), (3.0, 0.0)))))
    assert out.mean(axis=0) == pytest.approx([0.0, 0.0])
    x, y = out[:, 0], out[:, 1]
    assert np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) > 0  # counter-clockwise


@pytest.mark.parametrize(("table", "words"), [
    ('shape = "polygon"\nvertices = [[0.0, 0.0], [2.0, 0.0], [1.0, 0.2], [1.0, 2.0]]\n',
     "not convex"),
    ('shape = "polygon"\nvertices = [[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]\n', "no area"),
    ('shape = "rect"\n', "size = [length, width]"),
    ('shape = "square"\nsize = [1.0, 2.0]\n', "takes 1"),
    ('shape = "square"\nsize = [2.0]\nvertices = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]\n',
     'apply to shape = "polygon" only'),
])
def test_bad_outlines_are_one_line_errors(table, words):
    text = parts_toml("[[parts]]", table + "start = [0.0, 40.0, 0.0]")
    with pytest.raises(ScenarioError, match=re.escape(words)) as err:
        a.loads(text)
    assert "\n" not in str(err.value)


def test_the_world_builds_each_parts_own_polygon_and_density():
    pymunk = pytest.importorskip("pymunk")
    text = parts_toml(
        "[[parts]]", 'shape = "rect"', "size = [6.0, 4.0]", "density = 0.5",
        "start = [-10.0, 40.0, 0.3]",
        "[[parts]]", 'shape = "triangle"', "size = [3.0]", "start = [10.0, 40.0, 0.0]",
        "[physics]", "part_density = 0.25")
    scenario = a.loads(text)
    from assembly_sim.runtime.loop import build

    setup = build(scenario, np.random.default_rng(0))
    world = setup.plant.world
    rect, tri = world.parts
    assert rect.mass == pytest.approx(0.5 * 24.0)           # its own density x area
    assert tri.mass == pytest.approx(0.25 * math.sqrt(3) / 4 * 9.0)  # physics.part_density
    verts = [tuple(round(c, 9) for c in v) for v in next(iter(rect.shapes)).get_vertices()]
    assert sorted(verts) == sorted([(-3.0, -2.0), (3.0, -2.0), (3.0, 2.0), (-3.0, 2.0)])
    assert isinstance(next(iter(tri.shapes)), pymunk.Poly)
    assert setup.plant.part_poses()[0].tolist() == pytest.approx([-10.0, 40.0, 0.3])


def test_physics_parts_is_shorthand_for_diamonds_bit_for_bit():
    """The hexagon written with [[parts]] tables runs exactly as with physics.parts."""
    short = a.load(HEXAGON, {"steps": 60})
    parts = scenario_parts(short)
    assert len(parts) == 3 and all(p.shape == "diamond" and p.density == 0.2 for p in parts)
    explicit = a.loads(_with_parts_tables(short), "explicit")
    assert explicit.physics.parts is None and scenario_parts(explicit) == parts
    assert a.run(explicit).summary["parts_final"] == a.run(short).summary["parts_final"]


def _with_parts_tables(s) -> str:
    """``s`` (a loaded hexagon) written with [[parts]] tables instead of physics.parts."""
    import tomllib

    from assembly_sim.config.bundled import read_scenario_text

    text, _ = read_scenario_text(HEXAGON)
    # without its [[targets]] table: the three diamonds are then a hexagon anywhere
    head, _, rest = text.partition("[[targets]]")
    text = head + rest[rest.index("\n["):] if rest else text
    lines = [line for line in text.splitlines() if not line.startswith("parts = ")]
    lines = [line.replace("steps = 2600", f"steps = {s.steps}") for line in lines]
    for x, y, angle in s.physics.parts:
        lines += ["[[parts]]", f"start = [{x!r}, {y!r}, {angle!r}]"]
    out = "\n".join(lines)
    tomllib.loads(out)  # well-formed
    return out


def test_both_physics_parts_and_parts_tables_is_an_error():
    text = parts_toml("[physics]", "parts = [[0.0, 40.0, 0.0]]",
                      "[[parts]]", "start = [10.0, 40.0, 0.0]")
    with pytest.raises(ScenarioError, match="physics.parts and \\[\\[parts\\]\\] both"):
        a.loads(text)


def test_start_geometry_is_checked_for_any_convex_outline():
    overlap = parts_toml("[[parts]]", 'shape = "rect"', "size = [6.0, 4.0]",
                         "start = [0.0, 40.0, 0.0]",
                         "[[parts]]", 'shape = "square"', "size = [2.0]",
                         "start = [3.5, 40.0, 0.7853981633974483]")  # a corner inside
    with pytest.raises(ScenarioError, match=r"parts\[0\] .* and parts\[1\] .* overlap"):
        a.loads(overlap)
    robot_in = parts_toml("[[parts]]", 'shape = "triangle"', "size = [6.0]",
                          "start = [-30.0, 4.0, 0.0]")
    with pytest.raises(ScenarioError, match=r"robot 0 .* overlaps parts\[0\]"):
        a.run(a.loads(robot_in))
    wall = parts_toml("[[parts]]", 'shape = "rect"', "size = [10.0, 2.0]",
                      "start = [37.0, 40.0, 0.0]")
    with pytest.raises(ScenarioError, match=r"parts\[0\] .* straddles a wall"):
        a.loads(wall)


@pytest.mark.parametrize(("extra", "words"), [
    ('[[targets]]\nkind = "hexagon"\nparts = [0, 1, 5]', "names part 5"),
    ('[[targets]]\nkind = "hexagon"\nparts = [0, 1]', "takes 3 parts"),
    ('[[targets]]\nkind = "hexagon"\nrotation_deg = 10.0', "rotation_deg needs centre"),
])
def test_target_groups_are_checked(extra, words):
    with pytest.raises(ScenarioError, match=words):
        a.loads(_with_parts_tables(a.load(HEXAGON)) + "\n" + extra)


def test_a_hexagon_takes_demo_diamonds_only():
    text = parts_toml(*[f'[[parts]]\nshape = "square"\nsize = [2.0]\nstart = [{x}, 40.0, 0.0]'
                        for x in (-10.0, 0.0, 10.0)], '[[targets]]\nkind = "hexagon"')
    with pytest.raises(ScenarioError, match="60/120-degree"):
        a.loads(text)


def test_anchors_and_pushes_are_checked():
    base = _with_parts_tables(a.load(HEXAGON))
    phase3 = "{move_by = [25.0, 0.0]}, {move_by = [25.0, 0.0]}, {move_by = [25.0, 0.0]},\n"
    assert phase3 in base
    far = base.replace(phase3, "{anchor = {part = 7}}, {move_by = [25.0, 0.0]}, "
                               "{move_by = [25.0, 0.0]},\n", 1)
    with pytest.raises(ScenarioError, match=r"anchor.part = 7; the scenario has 3 parts"):
        a.loads(far)
    # a fourth part ends the implicit hexagon: part 1 then has no target to be pushed to
    push = far.replace("{anchor = {part = 7}}", "{anchor = {part = 1, push = true}}")
    push += '\n[[parts]]\nshape = "square"\nsize = [2.0]\nstart = [30.0, 70.0, 0.0]\n'
    with pytest.raises(ScenarioError, match="part 1 is pushed but has no target"):
        a.loads(push)
    routed = far.replace("{anchor = {part = 7}}", "{anchor = {part = 1, standoff = 1.0}}")
    routed = routed.replace("[[goal.phases]]  # 3: push right by 25\nuntil = 3000",
                            "[[goal.phases]]  # 3: push right by 25\nuntil = 3000\n"
                            "routes = [{part = 1, poses = [[0.0, 50.0, 0.0]]}]")
    with pytest.raises(ScenarioError, match="part 1 has a route but no segment pushes it"):
        a.loads(routed)
