"""The same policy drives the emulated Segbot fleet: convergence, calibration, same bytes."""

import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from assembly_sim import load, run
from assembly_sim.cli import main
from assembly_sim.config.scenario import ScenarioError, loads
from assembly_sim.control.ensemble import EnsemblePolicy
from assembly_sim.core.commands import Translate
from assembly_sim.hardware import EmulatedFleet, ManualClock, SegbotPlant, encode
from assembly_sim.hardware.links import open_link
from assembly_sim.hardware.mocap import UdpMocapReceiver, UdpMocapSender
from assembly_sim.hardware.packets import parse_packet, quantize
from assembly_sim.runtime.loop import build, run_commands

ROOT = Path(__file__).resolve().parents[2]
BOX = ROOT / "scenarios" / "segbot_box.toml"
EPS = np.array([102.0, 108.0, 127.0, 152.0]) / 101.6


@pytest.fixture(scope="module")
def box_run():
    return run(load(BOX))


def test_bundled_box_converges(box_run):
    s = box_run.summary
    assert s["engine"] == "segbot" and s["hardware"]["emulated"]
    assert s["epsilon"] == pytest.approx(EPS.tolist())
    assert s["final_error"] < 0.03 < 1.5 < s["initial_error"]
    assert s["hardware"]["clipped_commands"] == 0
    assert s["hardware"]["firmware_rejected"] == [0, 0, 0, 0]
    assert s["hardware"]["packets_sent"] == 2 * s["steps"]


def test_calibration_learns_the_wheel_scales(box_run):
    c = box_run.summary["calibration"]
    final = np.array(c["final_estimate"])
    assert c["initial_estimate"] == [1.0] * 4 and c["updates"] > 20
    assert np.all(np.diff(final) > 0)  # the order of the wheel sizes is learned
    assert c["final_error"]["mean"] < 0.75 * c["initial_error"]["mean"]
    # the estimates run about 5-18 % low (drives stop up to 0.025 ft short), but their
    # relative sizes, which set the policy's 1/eps weighting, are well learned
    shape = np.abs(final / final.mean() - EPS / EPS.mean())
    assert shape.mean() < 0.5 * np.abs(1.0 - EPS / EPS.mean()).mean()


def test_same_scenario_same_summary():
    a = run(load(BOX, ("steps=30",))).summary
    b = run(load(BOX, ("steps=30",))).summary
    a.pop("wall_seconds"), b.pop("wall_seconds")
    assert a == b


def test_the_same_policy_drives_kinematic_and_segbot_plants():
    segbot = load(BOX, ("steps=120",))
    setup = build(segbot, np.random.default_rng(0))
    kinematic = replace(segbot, engine="discrete", robots=replace(segbot.robots,
                        epsilon=tuple(EPS)))
    other = build(kinematic, np.random.default_rng(0))
    assert type(setup.policy) is type(other.policy) is EnsemblePolicy
    for s in (setup, other):
        h = run_commands(s, 120)
        assert h["mean_distance"][-1] < 0.1 * h["mean_distance"][0]


def recorder(log):
    def observe(command, before, after):
        log.append(command)
    return observe


def test_bytes_on_every_link_are_what_the_policy_decided():
    scenario = load(BOX, ("steps=25", "hardware.links=['memory://', 'memory://', "
                          "'memory://', 'memory://']"))
    setup = build(scenario, np.random.default_rng(0))
    decided = []
    setup = replace(setup, observers=(*setup.observers, recorder(decided)))
    run_commands(setup, scenario.steps)
    expected = b"".join(encode(c) for c in decided)
    assert len(decided) == 50
    assert all(bytes(link.written) == expected for link in setup.plant.links)


def test_kinematic_commands_reach_the_fleet_byte_for_byte():
    kinematic = load(BOX, ("engine='discrete'", "steps=40"))
    kinematic = replace(kinematic, robots=replace(kinematic.robots, epsilon=tuple(EPS)))
    setup = build(kinematic, np.random.default_rng(0))
    decided = []
    setup = replace(setup, observers=(*setup.observers, recorder(decided)))
    run_commands(setup, kinematic.steps)
    links = [open_link("memory://") for _ in range(4)]
    clock = ManualClock()
    from assembly_sim.hardware.mocap import MemoryMocap

    mocap = MemoryMocap()
    fleet = EmulatedFleet(EPS * 101.6, np.zeros((4, 3)), links, mocap).attach(clock)
    plant = SegbotPlant(links, mocap, [1, 2, 3, 4], clock)
    for command in decided:
        plant.execute(command)
    wire = b"".join(encode(c) for c in decided)
    assert all(bytes(link.written) == wire for link in links)
    heard = [parse_packet(wire[i:i + 5]) for i in range(0, len(wire), 5)]
    assert all(robot.received == heard for robot in fleet.robots)
    assert all(quantize(c) == quantize(quantize(c)) for c in decided)
    assert any(isinstance(c, Translate) and c.distance < 0 for c in decided)


def test_loopback_udp_mocap_and_pyserial_loop_run_the_policy():
    scenario = load(BOX, ("steps=15",))
    receiver = UdpMocapReceiver(0, "127.0.0.1")
    sender = UdpMocapSender(receiver.port, "127.0.0.1")
    links = [open_link("loop://") for _ in range(4)]
    clock = ManualClock()
    began = time.monotonic()
    try:
        start = np.column_stack([np.linspace(-0.75, 1.05, 4), np.full(4, -1.2),
                                 np.full(4, np.pi / 2)])
        EmulatedFleet(EPS * 101.6, start, links, sender).attach(clock)
        plant = SegbotPlant(links, receiver, [1, 2, 3, 4], clock, timeout=1.0)
        setup = build(scenario, np.random.default_rng(0))
        setup.plant.close()
        setup = replace(setup, plant=plant)
        h = run_commands(setup, scenario.steps)
    finally:
        sender.close()
        receiver.close()
    assert time.monotonic() - began < 20
    assert h["mean_distance"][-1] < 0.5 * h["mean_distance"][0]
    assert plant.frames_read >= 2 * scenario.steps


BAD = [
    ("hardware.wheel_diameters_mm = [102.0]", "wheel_diameters_mm has 1 entries; expected 0 or 4"),
    ("hardware.links = []", "links is empty"),
    ("hardware.links = ['a', 'b']", "hardware.links has 2 entries; expected 1 or 4"),
    ("hardware.rigid_bodies = [1, 1, 2, 3]", "rigid_bodies has repeated ids"),
    ("hardware.mocap_port = 70000", "mocap_port = 70000 is out of range"),
    ("hardware.mocap_format = 'vicon'", "mocap_format = 'vicon' is not allowed"),
    ("control.saturation = 1.0", "exceeds the largest distance a packet carries, 2.52 ft"),
    ("noise.alpha1 = 0.1", "noise is not supported by engine 'segbot'"),
    ("robots.epsilon = [1.0, 1.0, 1.0, 1.0]", "robots.epsilon is not used by engine 'segbot'"),
    ("hardware.baud = 0", "baud = 0 is out of range"),
    ("hardware.wheel_diameter_mm = 1", "did you mean 'hardware.wheel_diameters_mm'"),
]


@pytest.mark.parametrize("assignment, message", BAD, ids=[b[0].split(" =")[0] for b in BAD])
def test_bad_hardware_keys_are_one_line_errors(assignment, message):
    with pytest.raises(ScenarioError, match=message) as err:
        load(BOX, (assignment.replace(" = ", "="),))
    assert "\n" not in str(err.value)


def test_slip_needs_emulation_and_a_missing_port_is_named():
    text = BOX.read_text()
    with pytest.raises(ScenarioError, match="hardware.slip = 0.02 has no effect: hardware.emulate"):
        loads(text.replace("emulate = true", "emulate = false"), "box")
    scenario = load(BOX, ("hardware.links=['/dev/no-such-segbot-radio']",))
    with pytest.raises(ScenarioError, match=r"hardware.links\[0\]: cannot open link"):
        run(scenario)


def test_cli_runs_the_emulated_box(tmp_path, capsys):
    assert main(["run", str(BOX), "--out", str(tmp_path / "r"), "--steps", "20"]) == 0
    assert (tmp_path / "r" / "summary.json").exists()
    assert "segbot_box: 4 robots, 20 control steps" in capsys.readouterr().out


def test_hardware_package_does_not_import_pyserial():
    code = "import sys, assembly_sim.hardware.engine; print('serial' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT, check=True).stdout.strip()
    assert out == "False"
