"""Vehicles with a minimum turning radius (thesis 3.2, Fig. 3.3): the change of robot centre.

A car-like vehicle cannot turn in place; it turns by driving forward on its tightest
circle, of radius r. The policy only ever turns one way (phi > 0, counter-clockwise), so
every turn is a drive around the same centre of rotation, which lies r to the vehicle's
left: ``c = p + r (-sin theta, cos theta)`` (the thesis' translation ``(-r_min, 0)`` in
its figure's robot frame). During a turn c stays put; during a straight drive c moves
exactly as p does. So c behaves as a unicycle turning in place, and the unchanged policy
steers the centres when it observes them instead of the vehicles; with unidirectional
control (u >= 0) the vehicles only ever drive forward.

:class:`CentreOfRotation` is that observation change for any plant whose robots turn
this way; :class:`TurningRadiusVehicles` is the kinematic plant of such vehicles.
"""

from __future__ import annotations

import numpy as np

from ..core.commands import Command
from ..core.contracts import Plant, Poses
from .ensemble import KinematicEnsemble

__all__ = ["CentreOfRotation", "TurningRadiusVehicles", "to_centre", "to_vehicle"]



def to_centre(x: np.ndarray, y: np.ndarray, theta: np.ndarray, radius: float) -> Poses:
    """Centres of rotation of vehicles at (x, y, theta), each (..., n) [length, rad].

    >>> [round(float(v), 12) for v in to_centre(np.array(0.0), np.array(0.0), np.array(0.0), 2.0)]
    [0.0, 2.0, 0.0]
    """
    return x - radius * np.sin(theta), y + radius * np.cos(theta), theta


def to_vehicle(cx: np.ndarray, cy: np.ndarray, theta: np.ndarray, radius: float) -> Poses:
    """Vehicle poses whose centres of rotation are (cx, cy) at heading theta (inverse)."""
    return cx + radius * np.sin(theta), cy - radius * np.cos(theta), theta


class TurningRadiusVehicles:
    """Car-like vehicles that turn forward on circles of ``radius`` (a plant).

    ``Turn(phi)`` drives each vehicle forward on its circle through eps_i phi; a
    ``Translate(u)`` drives it straight. The odometry noise model (eq. 3.2) acts on the
    centres' motion, which is a unicycle's, so ``centres`` is a
    :class:`kinematic.KinematicEnsemble` of the centres of rotation; ``poses`` reports
    the vehicles themselves, as a tracker mounted on them would.
    """

    def __init__(self, centres: KinematicEnsemble, radius: float) -> None:
        self.centres = centres
        self.radius = float(radius)

    def poses(self) -> Poses:
        return to_vehicle(*self.centres.poses(), self.radius)

    def execute(self, command: Command) -> None:
        self.centres.execute(command)

    def close(self) -> None:
        self.centres.close()


class CentreOfRotation:
    """A view of ``plant`` whose observed poses are the robots' centres of rotation."""

    def __init__(self, plant: Plant, radius: float) -> None:
        self.plant = plant
        self.radius = float(radius)

    def poses(self) -> Poses:
        return to_centre(*self.plant.poses(), self.radius)

    def execute(self, command: Command) -> None:
        self.plant.execute(command)

    def close(self) -> None:
        self.plant.close()
