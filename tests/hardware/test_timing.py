"""``hardware.timing``: the MATLAB's fixed 3.0 s waits cut motions short, as the firmware would."""

import math

import numpy as np
import pytest

from assembly_sim import Translate, Turn, load
from assembly_sim.hardware import EmulatedFleet, ManualClock, MemoryLink, MemoryMocap, SegbotPlant
from assembly_sim.hardware.engine import StraightFirst
from assembly_sim.hardware.firmware import SegbotFirmware, motion_time
from assembly_sim.hardware.packets import FOOT_M, parse_packet
from assembly_sim.hardware.plant import MATLAB_WAIT, FixedWait, WaitModel
from assembly_sim.runtime.loop import Run

DIAMETERS = [102.0, 108.0, 127.0, 152.0]
EPS = np.array(DIAMETERS) / 101.6
START = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.5], [1.0, 0.0, 1.0], [1.5, 0.0, 1.5]])


def bench(wait):
    clock, mocap, link = ManualClock(), MemoryMocap(), MemoryLink()
    fleet = EmulatedFleet(DIAMETERS, START, [link], mocap).attach(clock)
    plant = SegbotPlant([link], mocap, [1, 2, 3, 4], clock, wait=wait)
    arrivals = []  # (robot, mode, DISTpos, THETApos) when each packet arrived, then after

    for i, robot in enumerate(fleet.robots):
        def start(packet, robot=robot, i=i, original=robot.start):
            before = (robot.mode, robot.dist_pos, robot.theta_pos)
            original(packet)
            arrivals.append((i, before, (robot.mode, robot.dist_pos, robot.theta_pos,
                                         robot.dist, robot.turn)))
        robot.start = start
    return plant, fleet, clock, arrivals


def test_the_firmware_needs_longer_than_the_matlab_waits():
    quarter = parse_packet(bytes((253, ord("L"), 157, 157, 255)))
    longest = parse_packet(bytes((253, ord("F"), 252, 252, 255)))
    assert motion_time(quarter) == pytest.approx(4.4) and motion_time(longest) == 4.55
    assert MATLAB_WAIT == 3.0 < motion_time(quarter)


def test_matlab_wait_cuts_a_quarter_turn_short_and_the_next_packet_retargets():
    plant, fleet, clock, arrivals = bench(FixedWait())
    _, _, theta0 = plant.poses()
    plant.execute(Turn(math.pi / 2))
    assert clock.now() == 3.0
    assert all(r.busy and r.mode == 2 for r in fleet.robots)  # still turning
    x1, y1, theta1 = plant.poses()
    turned = theta1 - theta0
    # cut before the firmware's own stop (within 0.05 rad of its odometry's pi/2)
    assert np.all(turned < EPS * (math.pi / 2 - 0.05) - 0.1)
    assert np.all(turned > 0.5 * EPS * math.pi / 2)
    arrivals.clear()
    plant.execute(Translate(0.3))
    for _, (mode, _, theta_pos), after in arrivals:
        assert mode == 2 and theta_pos > 1.0  # it arrived mid-turn ...
        assert after == (1, 0.0, 0.0, pytest.approx(0.3 / FOOT_M, abs=0.005), 0.0)
    x2, y2, theta2 = plant.poses()
    # ... the rest of the turn is dropped (heading holds), and the drive starts from zeroed
    # odometry: each robot covers exactly what the same robot at rest covers in 3.0 s of
    # the same packet (itself cut short: 0.98 ft needs 3.7 s)
    assert theta2 == pytest.approx(theta1, abs=1e-9)
    moved = np.hypot(x2 - x1, y2 - y1)
    packet = parse_packet(bytes(plant.links[0].written[-5:]))
    for i, d in enumerate(DIAMETERS):
        rest = SegbotFirmware(d)
        rest.start(packet)
        for _ in range(60):
            rest.tick()
        tick = math.pi * d / 1000 / 564  # the encoders are not reset: a tick's remainder
        assert rest.busy and moved[i] == pytest.approx(rest.pose[0], abs=tick)
    assert np.all(moved < 0.96 * EPS * 0.3)


def test_firmware_timing_lets_every_motion_finish():
    plant, fleet, _, arrivals = bench(WaitModel())
    plant.execute(Turn(math.pi / 2))
    plant.execute(Translate(0.7))
    plant.execute(Turn(-2.0))
    assert len(arrivals) == 12 and all(before[0] == 0 for _, before, _ in arrivals)


@pytest.mark.parametrize("timing, first", [("matlab", "FB"), ("firmware", "LR")])
def test_scenario_timing_sets_the_order_and_the_waits(timing, first):
    scenario = load("segbot_box", {"steps": 6, "hardware.timing": timing,
                                   "hardware.links": ["memory://"]})
    with Run(scenario) as run:
        run.reset()
        plant = run.setup.plant
        for _ in run:
            pass
        wire = bytes(plant.links[0].written)
        summary = run.result().summary
    kinds = [chr(wire[i + 1]) for i in range(0, len(wire), 5)]
    assert len(kinds) == 12 and kinds[0] in first
    assert all((k in "FB") == (i % 2 == (0 if timing == "matlab" else 1))
               for i, k in enumerate(kinds))
    seconds = summary["hardware"]["run_seconds"]
    if timing == "matlab":
        assert seconds == pytest.approx(12 * 3.0) and summary["hardware"]["timing"] == "matlab"
        assert isinstance(run.setup.policy, StraightFirst)
    else:
        assert seconds > 12 * 3.0


def test_matlab_timing_still_brings_the_box_home():
    scenario = load("segbot_box", {"steps": 150, "hardware.timing": "matlab",
                                   "calibration.enabled": False})
    with Run(scenario) as run:
        for _ in run:
            pass
        s = run.result().summary
    # thesis 4.4.2, uncalibrated: summed error of the four robots well under 0.5 ft
    assert 4 * s["final_error"] < 0.5 * FOOT_M < 4 * s["initial_error"]
