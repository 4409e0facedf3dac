"""Stale mocap: dropped frames, a robot vanishing, the MATLAB's id and workspace filter."""

import json
import math

import numpy as np
import pytest

from assembly_sim import Turn, load
from assembly_sim.hardware import (
    EmulatedFleet,
    HardwareError,
    ManualClock,
    MemoryLink,
    MemoryMocap,
    SegbotPlant,
)
from assembly_sim.hardware.mocap import Body, MocapFrame, MocapTimeout, encode_frame, parse_frame
from assembly_sim.hardware.packets import FOOT_M
from assembly_sim.hardware.runlog import read_log
from assembly_sim.hw_command import run_mode
from assembly_sim.runtime.loop import build


class Dropout:
    """Frames lost on the way: ``drop`` of them at random, and body ``body`` for
    ``hide_for`` seconds from the first frame after ``after_packets`` packets."""

    def __init__(self, inner, plant, rng, drop=0.3, body=3, after_packets=6, hide_for=5.0):
        self.inner, self.plant, self.rng = inner, plant, rng
        self.drop, self.body, self.after, self.hide_for = drop, body, after_packets, hide_for
        self.hidden_from = None
        self.offered = self.dropped = 0

    def latest(self, timeout):
        data = self.inner.latest(timeout)
        now = self.plant.clock.now()
        if self.hidden_from is None and self.plant.packets_sent >= self.after:
            self.hidden_from = now
        self.offered += 1
        if self.rng.random() < self.drop:
            self.dropped += 1
            raise MocapTimeout("dropped")
        if self.hidden_from is not None and now < self.hidden_from + self.hide_for:
            frame = parse_frame(data, "relay")
            kept = tuple(b for b in frame.bodies if b.id != self.body)
            data = encode_frame(MocapFrame(frame.frame, kept), "relay")
        return data

    def close(self):
        self.inner.close()


def dropout_run(tmp_path, on_stale):
    scenario = load("segbot_box", {"steps": 60, "hardware.on_stale": on_stale})
    setup = build(scenario, np.random.default_rng(scenario.seed))
    plant = setup.plant
    plant.mocap = Dropout(plant.mocap, plant, np.random.default_rng(7))
    return scenario, setup, plant


def records(folder):
    return list(read_log(folder / "log.jsonl"))


def assert_no_command_on_stale_poses(log, n=4):
    seen = set()
    for r in log:
        if r["type"] == "frame":
            seen |= {i for i, p in enumerate(r["poses"]) if p is not None}
        elif r["type"] == "command":
            assert seen == set(range(n)), f"command at t = {r['t']} without robots " \
                                          f"{set(range(n)) - seen} seen since the last one"
            seen = set()


def test_dropout_and_a_vanished_robot_pause_then_resume(tmp_path):
    scenario, setup, plant = dropout_run(tmp_path, "pause")
    folder = run_mode(scenario, tmp_path / "run", setup=setup, quiet=True)
    log = records(folder)
    dropout = plant.mocap
    assert 0.25 < dropout.dropped / dropout.offered < 0.35
    events = [r for r in log if r["type"] == "event"]
    # the 30 % dropout alone never pauses (10 lost frames in a row: 6e-6); the vanished
    # robot pauses once, after stale_after, until it is back 5 s after it went
    assert [e["kind"] for e in events] == ["pause", "resume"]
    pause, resume = events
    assert "rigid body 3 (robot 2)" in pause["message"] and pause["robots"] == [2]
    assert 4.4 < resume["t"] - pause["t"] < 5.0
    assert resume["t"] == pytest.approx(dropout.hidden_from + 5.0, abs=0.06)
    assert not [r for r in log if r["type"] == "command" and pause["t"] <= r["t"] < resume["t"]]
    assert_no_command_on_stale_poses(log)
    assert log[-1]["status"] == "ok" and log[-1]["commands"] == 120
    summary = json.loads((folder / "summary.json").read_text())
    assert summary["steps"] == 60 and summary["hardware"]["stale_pauses"] == 1
    assert summary["final_error"] < 0.2 * summary["initial_error"]


def test_dropout_with_stop_ends_cleanly_without_sending_on_stale_poses(tmp_path):
    scenario, setup, plant = dropout_run(tmp_path, "stop")
    with pytest.raises(HardwareError, match=r"rigid body 3 \(robot 2\) is not tracked for "
                       r"0.5\d s.*stopped, as hardware.on_stale = 'stop'"):
        run_mode(scenario, tmp_path / "run", setup=setup, quiet=True)
    log = records(tmp_path / "run")
    assert [r["kind"] for r in log if r["type"] == "event"] == ["stop"]
    assert log[-1]["type"] == "end" and log[-1]["status"] == "error"
    assert log[-1]["commands"] == plant.packets_sent == 6  # nothing after it vanished
    assert_no_command_on_stale_poses(log)
    assert not (tmp_path / "run" / "summary.json").exists()
    assert not plant.links[0].is_open


def bench(bodies=(1, 2), **kwargs):
    clock, mocap, link = ManualClock(), MemoryMocap(), MemoryLink()
    plant = SegbotPlant([link], mocap, list(bodies), clock, **kwargs)
    return plant, mocap, clock


def body(i, x_m, y_m, q=(0.0, 0.0, 0.0, 1.0)):
    return Body(i, (x_m, 0.1, -y_m), q)


def test_only_our_ids_inside_the_workspace_count():
    # the MATLAB: id > 0 && id <= nRobots && abs(x) < xLim && abs(y) < yLim (12 x 16 ft)
    limit = (12 * FOOT_M, 16 * FOOT_M)
    plant, mocap, clock = bench(workspace=limit, on_stale="stop")
    mocap.send(encode_frame(MocapFrame(1, (body(1, 1.0, 2.0), body(2, -3.0, 4.0),
                                           body(7, 0.0, 0.0))), "relay"))
    x, y, _ = plant.poses()
    assert x.tolist() == pytest.approx([1.0, -3.0]) and y.tolist() == pytest.approx([2.0, 4.0])
    for outside in (body(2, 3.7, 0.0), body(2, 0.0, -4.9)):
        plant, mocap, clock = bench(workspace=limit, on_stale="stop")
        mocap.send(encode_frame(MocapFrame(5, (body(1, 0.0, 0.0), outside)), "relay"))
        with pytest.raises(HardwareError, match=r"rigid body 2 \(robot 1\) is not tracked .*"
                           r"bodies seen: 1, 2 \(outside hardware.workspace_ft: 2\)"):
            plant.poses()


def test_untracked_and_non_finite_bodies_are_not_poses():
    for bad in (body(2, 1.0, 1.0, (0.0, 0.0, 0.0, 0.0)), body(2, math.nan, 1.0)):
        plant, mocap, _ = bench(on_stale="stop")
        frame = MocapFrame(1, (body(1, 0.0, 0.0), bad))
        mocap.send(encode_frame(frame, "natnet"))
        plant.mocap_format = "natnet"
        with pytest.raises(HardwareError, match=r"rigid body 2 \(robot 1\) is not tracked"):
            plant.poses()


def test_a_pose_from_before_the_last_command_is_never_returned():
    clock, mocap, link = ManualClock(), MemoryMocap(), MemoryLink()
    start = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]])
    fleet = EmulatedFleet([101.6, 101.6], start, [link], mocap).attach(clock)
    plant = SegbotPlant([link], mocap, [1, 2], clock, on_stale="stop")
    plant.poses()
    fleet.bodies = [1, 5]  # robot 2's markers fall off during the turn
    plant.execute(Turn(1.0))
    with pytest.raises(HardwareError, match=r"rigid body 2 \(robot 1\)"):
        plant.poses()


def test_dropped_frames_are_waited_for_quietly(caplog):
    clock, mocap, link = ManualClock(), MemoryMocap(), MemoryLink()
    fleet = EmulatedFleet([101.6], np.zeros((1, 3)), [link], mocap).attach(clock)
    plant = SegbotPlant([link], mocap, [1], clock, poll=0.05)
    lossy = Dropout(mocap, plant, np.random.default_rng(0), drop=0.6, after_packets=10**9)
    plant.mocap = lossy
    for _ in range(20):
        plant.execute(Turn(0.2))
        plant.poses()
    assert lossy.dropped > 5 and plant.pauses == 0 and not caplog.records
    assert fleet.frame_number > plant.frames_read


def test_pauses_are_logged_as_warnings(caplog):
    plant, mocap, clock = bench(bodies=(1,), stale_limit=1.0)
    with pytest.raises(HardwareError, match="gave up after 1 s"):
        plant.poses()
    assert [r.levelname for r in caplog.records] == ["WARNING"]
    assert "paused: mocap: no mocap frame" in caplog.records[0].getMessage()


def test_scenario_keys_reach_the_plant():
    s = load("segbot_box", {"hardware.stale_after": 0.2, "hardware.on_stale": "stop",
                            "hardware.stale_limit": 9.0, "hardware.workspace_ft": [],
                            "hardware.mocap_up_axis": "z"})
    plant = build(s, np.random.default_rng(0)).plant
    assert (plant.stale_after, plant.on_stale, plant.stale_limit) == (0.2, "stop", 9.0)
    assert plant.workspace is None and plant.up_axis == "z"
    assert plant.poses()[0] == pytest.approx(np.linspace(-0.75, 1.05, 4), abs=0.01)
    plant.close()
    default = build(load("segbot_box"), np.random.default_rng(0)).plant
    default.close()
    assert default.workspace == pytest.approx((12 * FOOT_M, 16 * FOOT_M))
