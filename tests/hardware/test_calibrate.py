"""Calibrate mode (A.2.1) on the emulated fleet: the MATLAB's moves, waits and median."""

import math
import tomllib

import numpy as np
import pytest

from assembly_sim.hardware import EmulatedFleet, ManualClock, MemoryLink, MemoryMocap, SegbotPlant
from assembly_sim.hardware.calibrate import MATLAB_WAIT, FixedWait, calibrate
from assembly_sim.hardware.packets import FOOT_M, parse_packet

DIAMETERS = [102.0, 108.0, 127.0, 152.0]  # the thesis' wheels
TRUE_EPS = np.array(DIAMETERS) / 101.6
START = np.array([[0.0, 0.0, 0.3], [0.5, 0.0, 1.0], [1.0, 0.0, 2.0], [1.5, 0.0, -1.0]])


def bench(noisy=True, seed=1, unit_m=1.0, diameters=DIAMETERS):
    clock, mocap, link = ManualClock(), MemoryMocap(), MemoryLink()
    rng = np.random.default_rng(seed)
    # the bundled segbot_box noise: 2 % wheel slip, 0.5 mm / 0.005 rad mocap noise
    noise = {"slip": 0.02, "mocap_noise": 0.0005, "heading_noise": 0.005} if noisy else {}
    fleet = EmulatedFleet(diameters, START * unit_m, [link], mocap, rng=rng,
                          **noise).attach(clock)
    plant = SegbotPlant([link], mocap, [1, 2, 3, 4], clock, unit_m=unit_m)
    return plant, fleet, clock, link


def test_the_matlab_sequence_of_moves_and_waits():
    plant, fleet, clock, link = bench(noisy=False)
    wait = plant.wait
    result = calibrate(plant)
    sent = [parse_packet(bytes(link.written[i:i + 5])) for i in range(0, len(link.written), 5)]
    # dpos = (-1)^count for count = 1..10: backward first, one foot each
    assert [(p.direction, p.magnitude) for p in sent] == [("B", 100), ("F", 100)] * 5
    assert result.commanded == pytest.approx([-FOOT_M, FOOT_M] * 5)
    assert clock.now() == pytest.approx(10 * MATLAB_WAIT)  # CL.CAL.wait after each
    assert plant.wait is wait  # the plant's own wait model is back
    assert result.distances.shape == (4, 10) and not result.short_moves.any()


def test_emulated_fleet_eps_ratios_within_5_percent():
    result = calibrate(bench()[0])
    relative = result.eps / result.eps.mean()
    assert np.all(np.abs(relative / (TRUE_EPS / TRUE_EPS.mean()) - 1) < 0.05)
    assert np.all(np.diff(result.eps) > 0)  # the wheel order is learned
    # the 2.5 s wait cuts every 1 ft move (3.7 s under the firmware's law) at the same
    # fraction, about 92 %: each estimate runs that much low, the ratios do not
    assert np.all((0.90 < result.eps / TRUE_EPS) & (result.eps / TRUE_EPS < 0.95))


def test_waiting_for_the_whole_motion_gives_eps_within_5_percent():
    result = calibrate(bench()[0], wait=None)
    assert np.all(np.abs(result.eps / TRUE_EPS - 1) < 0.05)


def test_same_eps_in_feet_as_in_metres():
    in_m = calibrate(bench(noisy=False)[0])
    in_ft = calibrate(bench(noisy=False, unit_m=FOOT_M)[0])
    assert in_ft.eps == pytest.approx(in_m.eps, rel=1e-6)
    assert in_ft.commanded == pytest.approx([-1.0, 1.0] * 5)


def test_median_resists_one_bad_move():
    plant, fleet, _, _ = bench(noisy=False)
    original = plant.poses

    calls = {"n": 0}

    def glitchy():
        x, y, t = original()
        calls["n"] += 1
        if calls["n"] == 4:  # a mocap glitch in one reading: two distances go wrong
            x = x + np.array([0.5, 0.0, 0.0, 0.0])
        return x, y, t

    plant.poses = glitchy
    clean = calibrate(bench(noisy=False)[0])
    result = calibrate(plant)
    assert np.sum(abs(result.ratios[0] - clean.ratios[0]) > 0.1) == 2
    assert result.eps == pytest.approx(clean.eps, rel=1e-6)


def test_toml_fragment_sets_the_initial_estimates():
    result = calibrate(bench()[0])
    text = result.toml()
    parsed = tomllib.loads(text)
    assert parsed == {"calibration": {"initial": pytest.approx(result.eps.tolist(), abs=1e-6)}}
    assert all(isinstance(v, float) for v in parsed["calibration"]["initial"])
    assert "body 4" in text and "first backward" in text


def test_a_robot_that_does_not_move_is_named():
    plant, fleet, _, _ = bench(noisy=False)
    fleet.robots[2].receive = lambda data: None  # its radio hears nothing
    result = calibrate(plant)
    assert result.short_moves.tolist() == [0, 0, 10, 0]
    with pytest.raises(ValueError, match=r"robot 2 \(rigid body 3\).*10 of 10 moves"):
        result.toml()


def test_bad_arguments_and_the_wait_is_restored_after_an_error():
    plant = bench(noisy=False)[0]
    for kwargs in ({"moves": 0}, {"distance": -1.0}, {"distance": 1e-4},
                   {"wait": -1.0}, {"wait": math.nan}):
        with pytest.raises(ValueError):
            calibrate(plant, **kwargs)
    wait = plant.wait

    def broken(command):
        raise RuntimeError("radio unplugged")

    plant.execute = broken
    with pytest.raises(RuntimeError):
        calibrate(plant)
    assert plant.wait is wait
    assert FixedWait(3.0).seconds(None) == 3.0
