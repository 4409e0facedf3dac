"""The pymunk assembly world of the thesis' Box2D "Assemble" demo (Appendix A.1.3).

A closed, frictionless box from (-40, 0) to (40, 80) without gravity holds three diamond
parts and n disc robots. Motion on the table top is resisted by *top-down friction*: every
dynamic body is tied to the static body by a ``PivotJoint`` and a ``GearJoint`` with
``max_bias = 0`` (no position correction, only velocity) and ``max_force`` set to the
friction force / torque. A body given an impulse therefore decelerates at a constant rate
``friction / mass`` (linear) and ``friction / moment`` (angular) and stops, exactly like
Box2D's ``b2FrictionJoint`` with ``maxForce = maxTorque = FRICTION``.

Repeatability: a fresh ``pymunk.Space`` per world, bodies added in a fixed order (parts,
then robots), a fixed time step and a single-threaded solver, so the same inputs give
bit-identical poses.

Units: lengths in the thesis' box units, time in seconds of simulated time, masses in
density x area, angles in radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pymunk

from ..config.scenario import THESIS_BOX, THESIS_PARTS, Physics

__all__ = ["AssemblyLayout", "AssemblyWorld", "PhysicsParams", "thesis_eps"]

_SQRT3 = math.sqrt(3.0)


#: The world's numbers are the scenario's ``[physics]`` section itself.
PhysicsParams = Physics


def thesis_eps(n: int = 6, delta: float = 0.5) -> np.ndarray:
    """The demo's wheel scales ``eps_i = 1 - delta + 2 delta i / n + delta / n``, shape (n,).

    >>> np.round(thesis_eps(), 4).tolist()
    [0.5833, 0.75, 0.9167, 1.0833, 1.25, 1.4167]
    """
    i = np.arange(n, dtype=float)
    return 1.0 - delta + 2.0 * delta * i / n + delta / n


@dataclass(frozen=True)
class AssemblyLayout:
    """Geometry and start poses of the assembly world (defaults: the thesis demo).

    Parameters
    ----------
    box : (x_min, y_min, x_max, y_max) of the closed box [length].
    diamond : (4, 2) diamond vertices in the part frame [length]; the long axis is the
        part's x axis, the 120-degree corners are at ``(0, +-5/sqrt(3))``.
    part_starts : (k, 3) initial ``[x, y, angle]`` of the parts.
    robot_starts : (n, 3) initial ``[x, y, theta]`` of the robots.
    """

    box: tuple[float, float, float, float] = THESIS_BOX
    diamond: tuple[tuple[float, float], ...] = (
        (-5.0, 0.0),
        (0.0, -5.0 / _SQRT3),
        (5.0, 0.0),
        (0.0, 5.0 / _SQRT3),
    )
    part_starts: tuple[tuple[float, float, float], ...] = THESIS_PARTS
    robot_starts: tuple[tuple[float, float, float], ...] = tuple(
        (-6.0 + 2.0 * i, 3.0, 0.0) for i in range(6)
    )

    @property
    def n_robots(self) -> int:
        return len(self.robot_starts)


def _add_friction_joints(space: pymunk.Space, body: pymunk.Body, friction: float) -> None:
    """Tie ``body`` to the static body: velocity-only joints whose force/torque is capped."""
    pivot = pymunk.PivotJoint(space.static_body, body, (0.0, 0.0), (0.0, 0.0))
    gear = pymunk.GearJoint(space.static_body, body, 0.0, 1.0)
    for joint in (pivot, gear):
        joint.max_bias = 0.0
        joint.max_force = friction
    space.add(pivot, gear)


class AssemblyWorld:
    """A fresh pymunk space holding the box, the parts and the robots, in that order.

    Parameters
    ----------
    params : physics numbers.
    layout : geometry and start poses.

    Attributes
    ----------
    space : the ``pymunk.Space`` (single-threaded, no gravity, no damping).
    parts, robots : the dynamic bodies in creation order.
    robot_mass, robot_moment : of every robot (all robots are identical discs).
    steps : physics steps taken so far; ``time = steps * dt`` [s].
    """

    def __init__(self, params: PhysicsParams | None = None, layout: AssemblyLayout | None = None):
        self.params = params or PhysicsParams()
        self.layout = layout or AssemblyLayout()
        p = self.params
        space = pymunk.Space(threaded=False)
        space.gravity = (0.0, 0.0)
        space.damping = 1.0
        space.iterations = int(p.iterations)
        space.collision_slop = float(p.collision_slop)
        self.space = space
        self._add_walls()
        shape_friction = math.sqrt(p.contact_friction)
        self.parts = tuple(
            self._add_body(
                pymunk.Poly(None, self.layout.diamond), p.part_density, pose, shape_friction
            )
            for pose in self.layout.part_starts
        )
        self.robots = tuple(
            self._add_body(
                pymunk.Circle(None, p.robot_radius), p.robot_density, pose, shape_friction
            )
            for pose in self.layout.robot_starts
        )
        self.robot_mass = float(self.robots[0].mass) if self.robots else 0.0
        self.robot_moment = float(self.robots[0].moment) if self.robots else 0.0
        self.steps = 0

    def _add_walls(self) -> None:
        """Four frictionless segments whose inner faces are the box edges."""
        x0, y0, x1, y1 = self.layout.box
        r = 1.0
        corners = [(x0 - r, y0 - r), (x1 + r, y0 - r), (x1 + r, y1 + r), (x0 - r, y1 + r)]
        static = self.space.static_body
        for a, b in zip(corners, corners[1:] + corners[:1], strict=True):
            wall = pymunk.Segment(static, a, b, r)
            wall.friction = 0.0
            wall.elasticity = 0.0
            self.space.add(wall)

    def _add_body(
        self, shape: pymunk.Shape, density: float, pose: tuple[float, float, float], friction: float
    ) -> pymunk.Body:
        body = pymunk.Body()
        body.position = (float(pose[0]), float(pose[1]))
        body.angle = float(pose[2])
        shape.body = body
        shape.density = float(density)
        shape.friction = friction
        shape.elasticity = 0.0
        self.space.add(body, shape)
        _add_friction_joints(self.space, body, self.params.friction)
        return body

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return self.steps * self.params.dt

    def step(self, n: int = 1) -> None:
        """Advance ``n`` fixed steps of ``params.dt``."""
        step, dt = self.space.step, float(self.params.dt)
        for _ in range(int(n)):
            step(dt)
        self.steps += int(n)

    def robot_poses(self) -> np.ndarray:
        """Robot ``[x, y, theta]``, shape (n, 3) [length, length, rad]."""
        return _poses(self.robots)

    def part_poses(self) -> np.ndarray:
        """Part ``[x, y, angle]`` (the pymunk body pose), shape (k, 3)."""
        return _poses(self.parts)


def _poses(bodies: tuple[pymunk.Body, ...]) -> np.ndarray:
    out = np.empty((len(bodies), 3))
    for row, body in zip(out, bodies, strict=True):
        pos = body.position
        row[0], row[1], row[2] = pos.x, pos.y, body.angle
    return out
