"""Wire the thesis' extensions into a built :class:`runner.Setup`, for any plant.

An engine builds its plant, goals and policy; :func:`extend` then adds, from the
scenario, what works the same on every plant: obstacle avoidance (a translation hook)
and the clearance record, online calibration (a step observer), the change of robot
centre for vehicles with a turning radius (an observation view), and their summary
entries. :func:`goals_for` builds fixed, trajectory or ensemble-mean goals.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .calibration import OnlineCalibration
from .formations import formation_points
from .kinematic import KinematicEnsemble
from .obstacles import ClearanceMonitor, ObstacleAvoidance, clearance
from .runner import Goals, Setup
from .scenario import Scenario
from .schema import ScenarioError
from .tracking import EnsembleMean, goal_plan
from .turning import CentreOfRotation, TurningRadiusVehicles

__all__ = ["extend", "goals_for"]


def goals_for(scenario: Scenario) -> Goals | EnsembleMean:
    """The goals of ``scenario.goal``: fixed points, a trajectory, or the ensemble mean."""
    goal = scenario.goal
    if goal.shape == "mean":
        return EnsembleMean()
    if goal.shape == "trajectory":
        return Goals(goal_plan(goal, scenario.steps).evaluate())
    return Goals(formation_points(goal, scenario.robots.count))


def _estimate_error(estimate: np.ndarray, eps: np.ndarray) -> dict[str, float]:
    gap = np.abs(np.asarray(estimate) - eps)
    return {"mean": float(gap.mean()), "max": float(gap.max())}


def extend(scenario: Scenario, setup: Setup) -> Setup:
    """Add the scenario's turning radius, calibration and obstacles to ``setup`` (in place)."""
    reports: list[Callable[[], dict[str, Any]]] = [setup.report]
    snapshots = [setup.snapshot] if setup.snapshot is not None else []
    observers = list(setup.observers)
    policy = setup.policy

    radius = scenario.robots.turning_radius
    if radius > 0:
        if not isinstance(setup.plant, KinematicEnsemble):
            raise ScenarioError(
                f"{scenario.name}: robots.turning_radius is modelled by the discrete engine only"
            )
        vehicles = TurningRadiusVehicles(setup.plant, radius)
        setup.plant = CentreOfRotation(vehicles, radius)
        reports.append(lambda: {"turning_radius": radius, "vehicles_final": np.stack(
            vehicles.poses(), axis=-1).tolist()})
        snapshots.append(lambda: dict(zip(("vehicle_x", "vehicle_y"), vehicles.poses()[:2],
                                          strict=True)))

    cal = scenario.calibration
    if cal.initial == "ones":
        policy.eps_estimate = np.ones_like(setup.eps)
    first = np.array(policy.eps_estimate, dtype=float)
    if cal.enabled:
        reach = cal.max_distance if cal.max_distance is not None else scenario.control.saturation
        learner = OnlineCalibration(policy, cal.gain, reach)
        observers.append(learner)
    if cal.enabled or cal.initial != "known":
        def calibration_report() -> dict[str, Any]:
            final = np.array(policy.eps_estimate, dtype=float)
            return {"calibration": {
                "enabled": cal.enabled, "gain": cal.gain,
                "max_distance": reach if cal.enabled else None,
                "updates": learner.updates if cal.enabled else 0,
                "initial_estimate": first.tolist(), "final_estimate": final.tolist(),
                "initial_error": _estimate_error(first, setup.eps),
                "final_error": _estimate_error(final, setup.eps),
            }}

        reports.append(calibration_report)
        snapshots.append(lambda: {"eps_estimate": np.array(policy.eps_estimate, dtype=float)})

    if scenario.obstacles:
        centres = np.array([(o.x, o.y) for o in scenario.obstacles])
        radii = np.array([o.radius for o in scenario.obstacles])
        x, y, _ = setup.plant.poses()
        inside = np.argwhere(clearance(np.asarray(x), np.asarray(y), centres, radii) < 0)
        if len(inside):
            i, j = inside[0]
            raise ScenarioError(
                f"{scenario.name}: robot {i} starts at ({float(x[i]):.4g}, {float(y[i]):.4g}),"
                f" inside obstacles[{j}]; move the start formation"
            )
        a = scenario.avoidance
        hook = ObstacleAvoidance(centres, radii + a.margin, a.eta, a.q_star, a.law)
        policy.translation_hooks = (*policy.translation_hooks, hook)
        monitor = ClearanceMonitor(centres, radii, setup.plant.poses())
        observers.append(monitor)
        reports.append(lambda: {
            "min_obstacle_clearance": monitor.minimum,
            "obstacles": [{"x": o.x, "y": o.y, "radius": o.radius} for o in scenario.obstacles],
        })

    setup.report = lambda: {k: v for report in reports for k, v in report().items()}
    if snapshots:
        setup.snapshot = lambda: {k: v for snap in snapshots for k, v in snap().items()}
    setup.observers = tuple(observers)
    return setup
