"""Keys the user set that would have no effect are refused (config.validation.EFFECTS)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from assembly_sim import ScenarioError, load, loads
from assembly_sim.config.validation import EFFECTS

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(("scenario", "key", "value", "words"), [
    ("thesis/robotics_to_illinois", "physics.impulse_noise", "0.3",
     'engine = "discrete" has no physics; use engine = "physics"'),
    ("segbot_box", "physics.impulse_noise", "0.3", 'engine = "segbot" has no physics'),
    ("assembly_hexagon", "hardware.slip", "0.5", 'engine = "physics" drives no Segbots'),
    ("thesis/robotics_to_illinois", "continuous.t_end", "5", 'use engine = "continuous"'),
    ("thesis/robotics_to_illinois", "supervisor.lead", "2", "no goal phase runs closed loop"),
    ("thesis/robotics_to_illinois", "avoidance.eta", "5", "there are no [[obstacles]]"),
    ("thesis/robotics_to_illinois", "calibration.gain", "0.5",
     "calibration.enabled = false; set calibration.enabled = true"),
    ("thesis/robotics_to_illinois", "start.radius", "5",
     'start.shape = "word" has no radius; use start.shape = "circle"'),
    ("thesis/point_to_point", "steps", "5", 'engine = "continuous" integrates'),
    ("thesis/point_to_point", "record.error_samples", "10", "continuous.samples"),
    ("assembly_hexagon", "kinematic.path", "plain", 'use engine = "discrete"'),
    ("thesis/robotics_to_illinois", "goal.heading", "1", "goals are positions"),
])
def test_a_key_without_effect_is_refused_naming_it(scenario, key, value, words):
    with pytest.raises(ScenarioError) as err:
        load(scenario, [f"{key}={value}"])
    message = str(err.value)
    assert "\n" not in message
    assert f"{key} = " in message and "has no effect" in message and words in message
    assert message.endswith("or remove the key")


def test_emulation_noise_needs_the_emulated_fleet():
    for value in ("0.1", "0"):  # a zero too: it reads as if it did something
        with pytest.raises(ScenarioError, match=r"hardware\.\w+ .*set hardware\.emulate = true"):
            load("segbot_box", ["hardware.emulate=false", f"hardware.slip={value}"])


def test_a_key_in_the_file_counts_like_an_override():
    with pytest.raises(ScenarioError, match=r"^<string>: avoidance.eta = 5.0 has no effect"):
        loads('name = "x"\n[avoidance]\neta = 5\n')


def test_defaults_and_keys_that_count_are_accepted():
    load("thesis/robotics_to_illinois", ["goal.width=300", "start.center=[0,0]", "seed=2"])
    load("thesis/obstacles", ["avoidance.eta=5"])
    load("thesis/calibration", ["calibration.gain=0.05"])
    loads('name = "x"\nengine = "continuous"\n[continuous]\nt_end = 5\n')


def test_an_override_that_makes_a_file_key_dead_is_not_an_error():
    # the file sets start.text; no option could remove it, the new shape is what is meant
    s = load("thesis/robotics_to_illinois", ["start.shape=circle", "start.radius=20"])
    assert s.start.shape == "circle"
    with pytest.raises(ScenarioError, match="start.text"):
        load("thesis/robotics_to_illinois", ["start.shape=circle", "start.text=AB"])


def test_every_bundled_scenario_loads():
    for path in sorted((ROOT / "scenarios").rglob("*.toml")):
        if "sweeps" not in path.parts:
            load(path)


def test_every_rule_names_keys_of_the_schema():
    from assembly_sim.config.scenario import Scenario
    from assembly_sim.config.schema import dotted_keys

    keys = dotted_keys(Scenario)
    for rule in EFFECTS:
        for key in rule.keys:
            assert any(k == key or (key.endswith(".*") and k.startswith(key[:-1]))
                       for k in keys), key
        for key in rule.decided_by:
            assert any(k == key or k.startswith(key + ".") for k in keys), key


def test_a_sweep_grid_over_a_dead_key_is_refused():
    from assembly_sim.sweep.spec import build_sweep

    with pytest.raises(ScenarioError, match="physics.impulse_noise = 0.1 has no effect"):
        build_sweep("thesis/robotics_to_illinois", ["physics.impulse_noise=0.1,0.2"], "1", [])


def test_the_cli_exits_2_with_one_line():
    proc = subprocess.run([sys.executable, "-m", "assembly_sim", "run",
                           "thesis/robotics_to_illinois", "--set", "physics.impulse_noise=0.3",
                           "--steps", "500"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "physics.impulse_noise = 0.3 has no effect" in \
        proc.stderr


def test_turning_emulation_off_by_an_override_lets_the_files_noise_keys_through():
    # docs/hardware.md: the emulated file drives real robots with --set hardware.emulate=false
    s = load("segbot_box", ["hardware.emulate=false"])
    assert not s.hardware.emulate
    with pytest.raises(ScenarioError, match="hardware.slip = 0.0 has no effect"):
        load("segbot_box", ["hardware.emulate=false", "hardware.slip=0"])


def test_an_inline_table_override_counts_as_setting_its_keys():
    with pytest.raises(ScenarioError, match="avoidance.eta = 5.0 has no effect"):
        load("thesis/robotics_to_illinois", ["avoidance={eta=5}"])



def test_switching_the_engine_by_an_override_lets_the_files_other_engine_keys_through():
    text = 'name = "x"\nengine = "continuous"\n[continuous]\nt_end = 5\n'
    assert loads(text, overrides=["engine=discrete"]).engine == "discrete"
    with pytest.raises(ScenarioError, match="continuous.t_end = 5.0 has no effect"):
        loads(text.replace('"continuous"\n[', '"discrete"\n['))
