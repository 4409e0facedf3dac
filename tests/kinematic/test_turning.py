"""Vehicles with a minimum turning radius, steered through their centres of rotation."""

from __future__ import annotations

import dataclasses

import numpy as np

from assembly_sim import load, run
from assembly_sim.core.commands import Translate, Turn
from assembly_sim.kinematic.ensemble import KinematicEnsemble
from assembly_sim.kinematic.turning import (
    CentreOfRotation,
    TurningRadiusVehicles,
    to_centre,
    to_vehicle,
)
from assembly_sim.runtime.loop import build, run_commands

from ..conftest import SCENARIOS

TURNING = SCENARIOS / "thesis" / "turning_radius.toml"


def test_centre_transform_round_trips():
    rng = np.random.default_rng(0)
    x, y, t = rng.normal(size=(3, 5))
    back = to_vehicle(*to_centre(x, y, t, 3.0), 3.0)
    np.testing.assert_allclose(np.stack(back), np.stack([x, y, t]))


def test_a_turn_drives_the_vehicle_forward_on_its_circle():
    eps = np.array([0.5, 1.5])
    cx, cy, t = np.zeros(2), np.zeros(2), np.zeros(2)
    cars = TurningRadiusVehicles(KinematicEnsemble(cx, cy, t, eps), 4.0)
    x0, y0, _ = (a.copy() for a in cars.poses())
    for _ in range(20):
        cars.execute(Turn(0.05))
        x, y, th = cars.poses()
        np.testing.assert_allclose(np.hypot(x, y), 4.0)  # always radius r from the centre
        heading = np.stack([np.cos(th), np.sin(th)], -1)
        # the position moved along (not against) the heading: forward only
        assert (np.einsum("ij,ij->i", np.stack([x - x0, y - y0], -1), heading) > 0).all()
        x0, y0 = x.copy(), y.copy()
    np.testing.assert_allclose(th, eps * 1.0)


def test_the_view_shows_centres_that_turn_in_place():
    cars = TurningRadiusVehicles(KinematicEnsemble(np.ones(1), np.ones(1), np.zeros(1),
                                                   np.ones(1)), 2.0)
    view = CentreOfRotation(cars, 2.0)
    view.execute(Turn(1.0))
    np.testing.assert_allclose(view.poses()[0:2], [[1.0], [1.0]])
    view.execute(Translate(3.0))
    np.testing.assert_allclose(view.poses()[0], 1.0 + 3.0 * np.cos(1.0))


def test_turning_radius_vehicles_converge_with_unidirectional_control():
    s = run(load(TURNING, ("steps=3000", "robots.count=40"))).summary
    assert min(s["error"]["mean_distance"]) == s["final_error"]
    assert s["final_error"] < 0.01 * s["initial_error"]
    assert len(s["vehicles_final"]) == 40 and s["turning_radius"] == 10.0


def test_observing_the_vehicles_instead_of_their_centres_stalls_at_the_radius():
    s = load(TURNING, ("robots.count=40",))
    setup = build(s, np.random.default_rng(s.seed))
    setup = dataclasses.replace(setup, plant=setup.plant.plant)  # no change of centre
    error = run_commands(setup, 3000)["mean_distance"]
    assert error[-1] > 0.9 * s.robots.turning_radius
