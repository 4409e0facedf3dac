"""Wire the plant-agnostic extensions into an engine's :class:`core.contracts.Setup`.

An engine builds its plant, goals and policy; :func:`extend` then returns the same setup
with what works alike on every plant: online calibration (a step observer updating the
shared eps belief), obstacle avoidance (a policy wrapper) with its clearance record, and
their summary entries. Nothing is modified in place.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

from ..config.scenario import Scenario
from ..config.schema import ScenarioError
from ..core.contracts import Setup
from .calibration import OnlineCalibration
from .obstacles import AvoidingPolicy, ClearanceMonitor, ObstacleAvoidance, clearance

__all__ = ["extend", "merge_reports", "merge_snapshots"]


def _estimate_error(estimate: np.ndarray, eps: np.ndarray) -> dict[str, float]:
    gap = np.abs(np.asarray(estimate) - eps)
    return {"mean": float(gap.mean()), "max": float(gap.max())}


def merge_reports(*reports: Callable[[], dict[str, Any]]) -> Callable[[], dict[str, Any]]:
    """One report callable whose entries are those of ``reports``, later ones winning."""
    return lambda: {k: v for report in reports for k, v in report().items()}


Snapshot = Callable[[int], dict[str, np.ndarray]]


def merge_snapshots(*snapshots: Snapshot | None) -> Snapshot | None:
    """One snapshot callable recording what each of ``snapshots`` records."""
    present = [s for s in snapshots if s is not None]
    if not present:
        return None
    return lambda step: {k: v for snap in present for k, v in snap(step).items()}


def extend(scenario: Scenario, setup: Setup) -> Setup:
    """``setup`` with the scenario's calibration and obstacles added."""
    reports = [setup.report]
    snapshots: list[Snapshot | None] = [setup.snapshot]
    observers = list(setup.observers)
    policy = setup.policy
    belief = setup.belief

    cal = scenario.calibration
    if cal.enabled:
        reach = cal.max_distance if cal.max_distance is not None else scenario.control.saturation
        observers.append(OnlineCalibration(belief, cal.gain, reach))
    if cal.enabled or cal.initial != "known":
        def calibration_report() -> dict[str, Any]:
            first, final = belief.initial, np.array(belief.estimate, dtype=float)
            return {"calibration": {
                "enabled": cal.enabled, "gain": cal.gain,
                "max_distance": reach if cal.enabled else None,
                "updates": belief.updates if cal.enabled else 0,
                "initial_estimate": first.tolist(), "final_estimate": final.tolist(),
                "initial_error": _estimate_error(first, setup.eps),
                "final_error": _estimate_error(final, setup.eps),
            }}

        reports.append(calibration_report)
        snapshots.append(lambda step: {"eps_estimate": np.array(belief.estimate, dtype=float)})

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
        a, c = scenario.avoidance, scenario.control
        hook = ObstacleAvoidance(centres, radii + a.margin, a.eta, a.q_star, a.law)
        policy = AvoidingPolicy(policy, (hook,), belief, c.saturation, c.unidirectional)
        monitor = ClearanceMonitor(centres, radii, setup.plant.poses())
        observers.append(monitor)
        reports.append(lambda: {
            "min_obstacle_clearance": monitor.minimum,
            "obstacles": [{"x": o.x, "y": o.y, "radius": o.radius} for o in scenario.obstacles],
        })

    return dataclasses.replace(
        setup, policy=policy, report=merge_reports(*reports),
        snapshot=merge_snapshots(*snapshots), observers=tuple(observers),
    )
