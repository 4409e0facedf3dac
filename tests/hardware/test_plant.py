"""SegbotPlant on the emulated fleet: broadcast bytes, fake-clock waits, mocap mapping, errors."""

import math

import numpy as np
import pytest

from assembly_sim.core.commands import Translate, Turn
from assembly_sim.core.contracts import Plant
from assembly_sim.hardware import (
    EmulatedFleet,
    HardwareError,
    ManualClock,
    MemoryLink,
    MemoryMocap,
    SegbotPlant,
    encode,
)
from assembly_sim.hardware.firmware import motion_time
from assembly_sim.hardware.links import open_link
from assembly_sim.hardware.packets import parse_packet

DIAMETERS = [102.0, 108.0, 127.0, 152.0]
START = np.array([[0.0, 0.0, 0.0], [0.5, 0.0, 0.5], [1.0, 0.0, 1.0], [1.5, 0.0, 1.5]])


def bench(links, bodies=(1, 2, 3, 4), fleet_bodies=None):
    clock, mocap = ManualClock(), MemoryMocap()
    fleet = EmulatedFleet(DIAMETERS, START, links, mocap,
                          bodies=fleet_bodies or bodies).attach(clock)
    return SegbotPlant(links, mocap, bodies, clock), fleet, clock


def test_is_a_plant_and_broadcasts_one_packet_to_every_link():
    links = [MemoryLink() for _ in range(4)]
    plant, fleet, _ = bench(links)
    assert isinstance(plant, Plant)
    plant.execute(Turn(math.pi / 2))
    plant.execute(Translate(0.25))
    sent = encode(Turn(math.pi / 2)) + encode(Translate(0.25))
    assert all(bytes(link.written) == sent for link in links)
    assert [r.received for r in fleet.robots] == [[parse_packet(sent[:5]),
                                                    parse_packet(sent[5:])]] * 4


def test_pyserial_loop_link_shared_by_all_robots():
    link = open_link("loop://")
    plant, fleet, _ = bench([link])
    plant.execute(Translate(0.3))
    x, y, _ = plant.poses()
    eps = np.array(DIAMETERS) / 101.6
    moved = np.hypot(x - START[:, 0], y - START[:, 1])
    # each drives eps times what its firmware counts: 0.3 m, minus up to its 0.025 ft stop
    # tolerance and one packet step (0.005 ft)
    assert np.all(eps * (0.3 - 0.03 * 0.3048) <= moved) and np.all(moved <= eps * 0.3 + 1e-6)
    assert fleet.bytes_received == [5]


def test_waits_the_firmware_motion_time_on_the_injected_clock():
    plant, _, clock = bench([MemoryLink()])
    plant.execute(Turn(math.pi / 2))
    packet = parse_packet(encode(Turn(math.pi / 2)))
    assert clock.now() == pytest.approx(1.25 * motion_time(packet) + 0.5)


def test_robots_have_stopped_when_poses_are_read():
    plant, fleet, _ = bench([MemoryLink()])
    plant.execute(Translate(0.7))
    assert not any(r.busy for r in fleet.robots)
    assert plant.poses()[0] == pytest.approx(fleet.true_poses()[:, 0], abs=1e-6)


def test_poses_follow_rigid_body_ids_in_robot_order():
    plant, fleet, _ = bench([MemoryLink()], bodies=(3, 1, 4, 2), fleet_bodies=(1, 2, 3, 4))
    x, _, _ = plant.poses()
    assert x == pytest.approx(START[[2, 0, 3, 1], 0], abs=1e-6)


def test_missing_robot_and_timeout_are_clear_errors():
    plant, _, clock = bench([MemoryLink()], bodies=(1, 2, 3, 9), fleet_bodies=(1, 2, 3, 4))
    with pytest.raises(HardwareError, match=r"rigid body 9 \(robot 3\) is not tracked for "
                       r"30.\d s; bodies seen: 1, 2, 3, 4; gave up after 30 s"):
        plant.poses()
    assert 30.5 < clock.now() < 31  # stale_after, then the stale_limit pause
    stop, _, clock = bench([MemoryLink()], bodies=(1, 2, 3, 9), fleet_bodies=(1, 2, 3, 4))
    stop.on_stale = "stop"
    with pytest.raises(HardwareError, match=r"rigid body 9 \(robot 3\) is not tracked for "
                       r"0.55 s; .*stopped, as hardware.on_stale = 'stop'"):
        stop.poses()
    silent = SegbotPlant([MemoryLink()], MemoryMocap(), [1], ManualClock(), timeout=0.1,
                         stale_limit=2.0)
    with pytest.raises(HardwareError, match="no mocap frame for 2.6 s .*waiting for rigid "
                                            "body 1 \\(robot 0\\)"):
        silent.poses()


def test_corrupt_mocap_and_short_writes_are_clear_errors():
    mocap = MemoryMocap()
    mocap.send(b"\x07\x00")
    plant = SegbotPlant([MemoryLink()], mocap, [1], ManualClock(), mocap_format="natnet")
    with pytest.raises(HardwareError, match="mocap: NatNet frame truncated at byte 0"):
        plant.poses()

    class Short(MemoryLink):
        def write(self, data):
            return 3

    plant = SegbotPlant([MemoryLink(), Short()], MemoryMocap(), [1], ManualClock())
    with pytest.raises(HardwareError, match="link 1: wrote 3 of 5 packet bytes"):
        plant.execute(Turn(1.0))


def test_counts_clipped_commands():
    plant, _, _ = bench([MemoryLink()])
    plant.execute(Translate(2.0))
    assert plant.clipped == 1 and plant.packets_sent == 1
