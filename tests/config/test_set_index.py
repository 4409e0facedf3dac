"""``--set name.INDEX.key`` reaches an entry of an array of tables (``[[obstacles]]``)."""

from __future__ import annotations

import pytest

from assembly_sim import ScenarioError, load


def test_an_index_reaches_an_entry_of_an_array_of_tables():
    s = load("thesis/obstacles", ["obstacles.1.radius=7", "obstacles.0.x=10"])
    assert s.obstacles[1].radius == 7.0 and s.obstacles[0].x == 10.0
    assert s.obstacles[0].radius == load("thesis/obstacles").obstacles[0].radius


def test_parts_and_targets_entries():
    s = load("boxes_row", ["parts.0.density=0.5"])
    assert s.parts[0].density == 0.5 and s.parts[1].density != 0.5
    s = load("assembly_hexagon", ["targets.0.centre=[1, 30]"])
    assert s.targets[0].centre == (1.0, 30.0)


def test_a_list_of_values_and_a_phase_can_be_indexed_too():
    s = load("thesis/three_trajectories", ["goal.phases.0.until=300"])
    assert s.goal.phases[0].until == 300
    base = load("assembly_hexagon")
    s = load("assembly_hexagon", ["physics.parts.2=[2.0, 3.0, 0.5]"])
    assert s.physics.parts[2] == (2.0, 3.0, 0.5) and s.physics.parts[:2] == base.physics.parts[:2]


def test_a_typed_override_mapping_takes_indices():
    s = load("thesis/obstacles", {"obstacles.0.radius": 12.5})
    assert s.obstacles[0].radius == 12.5


@pytest.mark.parametrize(("scenario", "key", "words"), [
    ("thesis/robotics_to_illinois", "obstacles.0.radius=3",
     'obstacles has no entries, so index 0 names none; to give the whole list, write it '
     'inline: --set "obstacles=[{x=1, y=2, radius=3}]"'),
    ("thesis/obstacles", "obstacles.5.radius=3", "obstacles has 2 entries (0..1)"),
])
def test_an_index_beyond_the_list_shows_the_inline_form(scenario, key, words):
    with pytest.raises(ScenarioError) as err:
        load(scenario, [key])
    assert words in str(err.value) and "\n" not in str(err.value)


def test_a_mistyped_entry_key_gets_the_entry_suggestion():
    with pytest.raises(ScenarioError, match="did you mean 'obstacles.0.radius'"):
        load("thesis/obstacles", ["obstacles.0.radus=3"])


def test_a_sweep_grid_over_an_entry():
    from assembly_sim.sweep.execute import load_scenario
    from assembly_sim.sweep.spec import build_sweep

    sweep, _ = build_sweep("thesis/obstacles", ["obstacles.0.radius=10,20"], "1", ["steps=5"])
    from assembly_sim.config.bundled import read_scenario_text

    text, _ = read_scenario_text("thesis/obstacles")
    radii = [load_scenario(text, "s", sweep.overrides(row)).obstacles[0].radius
             for row in sweep.rows()]
    assert radii == [10.0, 20.0]
