"""``PhysicsPlant``: global commands executed as epsilon-scaled impulses (Appendix A.1.3).

A command becomes one impulse per robot, then the world is stepped until the fastest
robot has stopped (``Assemble::Step``):

- ``Turn(phi)``: angular impulse ``L = sign(phi) sqrt(2 |phi| friction I)``, which is the
  thesis' ``sqrt(pi friction I)`` for a quarter turn: against the friction torque a body
  spinning at ``L / I`` stops after turning ``L^2 / (2 I friction) = |phi|``.
- ``Translate(d)``: linear impulse along the heading ``J = sign(d) sqrt(2 |d| c friction m)``
  with ``c = translate_gain``; it slides ``J^2 / (2 m friction) = c |d|``.

Robot i receives ``eps_i`` times the impulse (times ``1 + impulse_noise N(0, 1)`` if noise is
on), so it turns ``eps_i^2 phi`` and slides ``eps_i^2 c d``: the physical plant's scale is
eps squared, not the kinematic model's eps. The wait is ``tf = wait_factor |J| / friction``
seconds, rounded up to whole steps of ``dt``, as the Box2D testbed's frame counter did.
"""

from __future__ import annotations

import math

import numpy as np

from ..config.geometry import WALL_RADIUS
from ..core.commands import Command, Translate, Turn
from ..core.errors import RunError
from .world import AssemblyLayout, AssemblyWorld, PhysicsParams

__all__ = ["PhysicsPlant", "translate_impulse", "turn_impulse"]


def turn_impulse(angle: float, friction: float, moment: float) -> float:
    """Angular impulse [mass length^2 / s] that turns a body by ``angle`` [rad] against friction.

    >>> round(turn_impulse(math.pi / 2, 1.0, 2.0), 6) == round(math.sqrt(2 * math.pi), 6)
    True
    """
    return math.copysign(math.sqrt(2.0 * abs(angle) * friction * moment), angle)


def translate_impulse(distance: float, gain: float, friction: float, mass: float) -> float:
    """Linear impulse [mass length / s] that slides a body ``gain * distance`` against friction.

    >>> translate_impulse(-2.0, 0.5, 1.0, 2.0)
    -2.0
    """
    return math.copysign(math.sqrt(2.0 * abs(distance) * gain * friction * mass), distance)


class PhysicsPlant:
    """The pymunk assembly world as a ``Plant`` (see ``assembly_sim.core.contracts``).

    Parameters
    ----------
    eps : (n,) each robot's impulse scale epsilon (``world.thesis_eps`` for the demo).
    params : physics numbers; ``PhysicsParams()`` if omitted.
    layout : geometry and start poses; the thesis demo if omitted.
    rng : generator for the impulse noise; required only when ``params.impulse_noise > 0``.

    Attributes
    ----------
    world : the ``AssemblyWorld`` (a new pymunk space per plant, i.e. per run).
    commands : number of commands executed.
    """

    def __init__(
        self,
        eps: np.ndarray,
        params: PhysicsParams | None = None,
        layout: AssemblyLayout | None = None,
        rng: np.random.Generator | None = None,
    ) -> None:
        self.world = AssemblyWorld(params, layout)
        self.params = self.world.params
        self.eps = np.array(eps, dtype=float).reshape(-1)
        if self.eps.shape != (self.world.layout.n_robots,):
            raise ValueError(
                f"eps has {self.eps.size} entries but the layout has "
                f"{self.world.layout.n_robots} robots"
            )
        if self.params.impulse_noise > 0 and rng is None:
            raise ValueError("physics.impulse_noise > 0 needs an np.random.Generator (rng=)")
        self.rng = rng
        self.commands = 0

    # -- Plant protocol -------------------------------------------------------------------

    def close(self) -> None:
        """Nothing to release: the pymunk space is freed with the plant."""

    def poses(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Measured robot ``(x, y, theta)``, each shape (n,) [length, length, rad]."""
        pose = self.world.robot_poses()
        return pose[:, 0], pose[:, 1], pose[:, 2]

    def execute(self, command: Command) -> None:
        """Give every robot its share of the command's impulse, then wait until all stop."""
        p, world = self.params, self.world
        if isinstance(command, Turn):
            nominal = turn_impulse(float(command.angle), p.friction, world.robot_moment)
        elif isinstance(command, Translate):
            distance = np.asarray(command.distance, dtype=float)
            if distance.ndim != 0:
                raise ValueError(
                    "the physics plant runs one ensemble: Translate.distance must be a scalar"
                )
            nominal = translate_impulse(
                float(distance), p.translate_gain, p.friction, world.robot_mass
            )
        else:
            raise TypeError(f"unknown command {command!r}")
        impulses = self._robot_impulses(nominal)
        if isinstance(command, Turn):
            for body, L in zip(world.robots, impulses, strict=True):
                body.angular_velocity += float(L) / body.moment
        else:
            for body, J in zip(world.robots, impulses, strict=True):
                body.apply_impulse_at_local_point((float(J), 0.0), (0.0, 0.0))
        world.step(self.wait_steps(nominal))
        self.commands += 1
        self._check_inside()

    # -- helpers --------------------------------------------------------------------------

    def _check_inside(self) -> None:
        """Raise ``RunError`` if a body's centre is not finite or beyond a wall's outer face.

        One vectorised test on the state the next ``poses()`` reads anyway (issue 11: a
        body flung out of the box must fail the run, not yield a result).
        """
        world = self.world
        state = world.state()
        x_min, y_min, x_max, y_max = world.layout.box
        margin = 2 * WALL_RADIUS
        x, y = state[:, 0], state[:, 1]
        with np.errstate(invalid="ignore"):
            inside = ((x >= x_min - margin) & (x <= x_max + margin)
                      & (y >= y_min - margin) & (y <= y_max + margin))
        if inside.all():
            return
        i = int(np.flatnonzero(~inside)[0])
        k = len(world.parts)
        body = f"part {i}" if i < k else f"robot {i - k}"
        raise RunError(f"physics step {world.steps} (command {self.commands}): {body} is at "
                       f"({x[i]:g}, {y[i]:g}), outside physics.box = {list(world.layout.box)}")


    def _robot_impulses(self, nominal: float) -> np.ndarray:
        """Each robot's impulse ``eps_i * nominal`` (times the noise factor), shape (n,)."""
        impulses = self.eps * nominal
        if self.params.impulse_noise > 0:
            assert self.rng is not None
            impulses = impulses * (
                1.0 + self.params.impulse_noise * self.rng.standard_normal(self.eps.shape)
            )
        return impulses

    def wait_steps(self, nominal: float) -> int:
        """Physics steps a command of nominal impulse ``nominal`` lasts (at least 1)."""
        tf = self.params.wait() * abs(nominal) / self.params.friction
        return max(1, math.ceil(tf / self.params.dt - 1e-9))

    def part_poses(self) -> np.ndarray:
        """Part ``[x, y, angle]``, shape (3, 3) for the demo [length, length, rad]."""
        return self.world.part_poses()

    @property
    def physics_steps(self) -> int:
        """Physics steps taken so far."""
        return self.world.steps

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return self.world.time

    def geometry(self) -> dict[str, object]:
        """What a renderer needs, as plain data (no pymunk objects).

        Returns
        -------
        dict with ``box`` (x_min, y_min, x_max, y_max), ``robot_radius``, ``diamond``
        ((4, 2) vertices in the part frame) and ``n_parts``.
        """
        layout = self.world.layout
        return {
            "box": tuple(layout.box),
            "robot_radius": float(self.params.robot_radius),
            "diamond": np.array(layout.diamond, dtype=float),
            "n_parts": len(layout.part_starts),
        }
