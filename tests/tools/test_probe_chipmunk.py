"""tools/probe_chipmunk_scaling.py measures the project's own friction joints, and tells a
deterministic variant from one that is not."""

from __future__ import annotations

import pymunk

from assembly_sim.physics.world import _add_friction_joints

from ._tool import load_tool

probe = load_tool("probe_chipmunk_scaling")


def _joint_settings(space: pymunk.Space) -> list[tuple[str, float, float]]:
    return sorted((type(c).__name__, c.max_force, c.max_bias) for c in space.constraints)


def test_the_probe_ties_each_disc_as_the_world_ties_a_body() -> None:
    space, bodies = probe.build(4, "tree")
    world = pymunk.Space()
    for _ in bodies:
        body = pymunk.Body(1.0, 1.0)
        world.add(body)
        _add_friction_joints(world, body, probe.FRICTION)
    assert _joint_settings(space) == _joint_settings(world)
    assert len(space.constraints) == 2 * len(bodies) == 8


def test_each_variant_is_reported_with_its_growth_and_determinism() -> None:
    result = probe.probe([9, 16], steps=60, verbose=False)
    assert set(result["variants"]) == set(probe.VARIANTS)
    tree = result["variants"]["tree"]
    assert tree["deterministic"] is True
    assert [row["bodies"] for row in tree["rows"]] == [9, 16]
    assert tree["growth"] == tree["rows"][1]["cpu_us"] / tree["rows"][0]["cpu_us"] > 0
