"""``discrete``: the kinematic ensemble of a scenario, with its goals and policy.

The registry's entry point for the discrete engine. Feedback runs the ensemble policy
(eq. 2.14 / 3.3); ``control.horizon > 0`` runs the least-squares open-loop plan instead
(eq. 2.17). Vehicles with a turning radius (sec. 3.2) are observed at their centres of
rotation, which behave as unicycles, so the unchanged policy steers them.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..config.scenario import Scenario
from ..control.ensemble import EnsemblePolicy
from ..control.least_squares import OpenLoopPolicy
from ..core.contracts import Plant, Policy, Setup
from ..features.calibration import initial_belief
from ..features.extend import extend, merge_reports, merge_snapshots
from ..goals.fixed import goals_for
from ..goals.formations import formation_headings, formation_points
from .ensemble import KinematicEnsemble
from .turning import CentreOfRotation, TurningRadiusVehicles

__all__ = ["build_discrete", "discrete_start"]


def discrete_start(scenario: Scenario,
                   rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The start points ``(n, 2)``, headings ``(n,)`` (drawn from ``rng`` if random) and
    true eps ``(n,)`` of a discrete scenario; the plain and the fast path both start here."""
    start = formation_points(scenario.start, scenario.robots.count)
    theta = formation_headings(scenario.start, start, rng)
    return start, theta, scenario.robots.epsilons()


def build_discrete(scenario: Scenario, rng: np.random.Generator,
                   policy: Policy | None = None) -> Setup:
    """The ``Setup`` of a ``discrete`` scenario; ``policy`` replaces the engine's own."""
    start, theta, eps = discrete_start(scenario, rng)
    ensemble = KinematicEnsemble(start[:, 0], start[:, 1], theta, eps, scenario.noise, rng)
    goals = goals_for(scenario)
    belief = initial_belief(scenario.calibration, eps)
    c = scenario.control
    if c.horizon and policy is None:
        ols = OpenLoopPolicy(belief.estimate, c.horizon, c.turn)
        return Setup(plant=ensemble, policy=ols, goals=goals, eps=eps, belief=belief,
                     report=ols.report)
    plant: Plant = ensemble
    chosen = policy or EnsemblePolicy.from_control(c, belief)
    setup = Setup(plant=plant, policy=chosen, goals=goals, eps=eps, belief=belief)
    radius = scenario.robots.turning_radius
    if radius > 0:
        vehicles = TurningRadiusVehicles(ensemble, radius)

        def report() -> dict[str, Any]:
            return {"turning_radius": radius,
                    "vehicles_final": np.stack(vehicles.poses(), axis=-1).tolist()}

        def snapshot(step: int) -> dict[str, np.ndarray]:
            x, y, _ = vehicles.poses()
            return {"vehicle_x": x, "vehicle_y": y}

        setup = Setup(plant=CentreOfRotation(vehicles, radius), policy=setup.policy,
                      goals=goals, eps=eps, belief=belief, report=merge_reports(report),
                      snapshot=merge_snapshots(snapshot))
    return extend(scenario, setup)
