"""The generic assembly block: per-part errors modulo symmetry, groups, the hexagon case."""

from __future__ import annotations

import math

import numpy as np
import pytest

import assembly_sim as a
from assembly_sim.assembly.hexagon import fitted_placement, slot_poses
from assembly_sim.assembly.targets import Targets
from assembly_sim.config.geometry import DIAMOND, part_outline
from assembly_sim.config.parts import Part, Target

SQUARE = Part(start=(0.0, 0.0, 0.0), shape="square", size=(2.0,), target=(5.0, 5.0, 0.0))
RECT = Part(start=(0.0, 0.0, 0.0), shape="rect", size=(4.0, 2.0), target=(0.0, 9.0, 0.0),
            position_tol=0.5, angle_tol_deg=2.0)
CENTRE, ROTATION = (2.49, 49.93), math.radians(28.5)


def targets_of(parts, groups=()):
    return Targets(tuple(parts), [part_outline(p) for p in parts], tuple(groups), 0.3, 3.0)


def diamonds():
    return [Part(start=(0.0, 0.0, 0.0)) for _ in range(3)]


def test_angle_errors_are_modulo_the_parts_own_symmetry():
    t = targets_of([SQUARE, RECT])
    # the square a quarter turn off looks the same; the rectangle a half turn off too
    report = t.report(np.array([[5.0, 5.0, math.pi / 2], [0.0, 9.0, math.pi + 0.01]]))
    square, rect = report["parts"]
    assert square["angle_error_deg"] == pytest.approx(0.0, abs=1e-9) and square["symmetry"] == 4
    assert rect["angle_error_deg"] == pytest.approx(math.degrees(0.01)) and rect["symmetry"] == 2
    assert report["success"] and report["groups"] == []
    assert "corner_spread" not in report  # the hexagon keys only with a hexagon


def test_each_part_has_its_own_tolerances():
    t = targets_of([SQUARE, RECT])
    report = t.report(np.array([[5.9, 5.0, 0.0], [0.0, 9.6, 0.0]]))
    square, rect = report["parts"]
    assert square["position_error"] == pytest.approx(0.9) and square["success"]  # tol 1.0
    assert rect["position_error"] == pytest.approx(0.6) and not rect["success"]  # tol 0.5
    assert not report["success"]
    ok, why = t.met(np.array([[5.9, 5.0, 0.0], [0.0, 9.6, 0.0]]))
    assert not ok and why.startswith("part 1 is 0.60 from its target")


def test_a_placed_hexagon_judges_shape_and_placement():
    group = Target(kind="hexagon", centre=CENTRE, rotation_deg=28.5)
    t = targets_of(diamonds(), [group])
    slots = slot_poses(CENTRE, ROTATION)
    shuffled = slots[[2, 0, 1]].copy()
    shuffled[1, 2] += math.pi  # a half-turned diamond fills the same slot
    report = t.report(shuffled)
    assert report["success"] and report["groups"][0]["formed"]
    assert max(r["position_error"] for r in report["parts"]) == pytest.approx(0, abs=1e-9)
    assert max(r["angle_error_deg"] for r in report["parts"]) == pytest.approx(0, abs=1e-9)
    assert report["corner_spread"] == pytest.approx(0.0, abs=1e-9)  # the special case
    # the same hexagon 3 units off: formed, but not where the target wants it
    moved = shuffled + np.array([3.0, 0.0, 0.0])
    block = t.report(moved)["groups"][0]
    assert block["formed"] and not block["success"]
    assert block["centre_error"] == pytest.approx(3.0)
    # turned by 120 degrees about its centre it is the same hexagon
    turned = slot_poses(CENTRE, ROTATION + 2 * math.pi / 3)
    assert t.report(turned)["groups"][0]["rotation_error_deg"] == pytest.approx(0.0, abs=1e-6)
    # turned by 15 degrees it is not
    assert not t.report(slot_poses(CENTRE, ROTATION + math.radians(15)))["success"]


def test_three_diamonds_without_targets_are_a_hexagon_anywhere():
    t = targets_of(diamonds())
    assert len(t.groups) == 1 and t.groups[0].centre is None
    report = t.report(slot_poses((-20.0, 10.0), 1.0))
    assert report["success"] and report["meeting_point"] == pytest.approx([-20.0, 10.0])
    assert not targets_of(diamonds()[:2])  # two diamonds: nothing to judge


def test_the_fitted_hexagon_is_where_the_diamonds_are():
    poses = slot_poses((1.0, 2.0), 0.4)
    noisy = poses + np.array([[0.1, -0.05, 0.01], [0.0, 0.08, -0.02], [-0.07, 0.0, 0.0]])
    centre, rotation, slots = fitted_placement(noisy)
    assert np.hypot(centre[0] - 1.0, centre[1] - 2.0) < 0.1
    assert abs(rotation - 0.4) < 0.05
    assert np.abs(slots[:, :2] - poses[:, :2]).max() < 0.15


def test_the_hand_written_hexagon_reports_the_generic_block():
    summary = a.run(a.load("assembly_hexagon", {"steps": 40})).summary
    block = summary["assembly"]
    assert set(block) >= {"success", "parts", "groups", "corner_spread",
                          "orientation_error_deg", "meeting_point"}
    assert [r["part"] for r in block["parts"]] == [0, 1, 2]
    assert block["success"] is False  # 40 steps in, the diamonds have not moved yet
    world = summary["world"]
    assert world["parts_vertices"] == [np.array(DIAMOND).tolist()] * 3
    assert len(world["targets"]) == 3 and all(len(t) == 3 for t in world["targets"])
