"""``PhysicsPlant``: global commands executed as epsilon-scaled impulses (Appendix A.1.3).

A command becomes one impulse per robot, then the world is stepped until the fastest
robot has stopped (``Assemble::Step``):

- ``Turn(phi)``: nominal angular impulse ``L = sign(phi) sqrt(2 |phi| friction I)``, the
  thesis' ``sqrt(pi friction I)`` for a quarter turn: against the friction torque a body
  spinning at ``L / I`` stops after turning ``L^2 / (2 I friction) = |phi|``.
- ``Translate(d)``: nominal linear impulse along the heading
  ``J = sign(d) sqrt(2 |d| c friction m)`` with ``c = translate_gain``; it slides
  ``J^2 / (2 m friction) = c |d|``.

Robot i receives ``eps_i`` times the impulse (times ``1 + impulse_noise N(0, 1)`` if noise is
on), so in continuous time it turns ``eps_i^2 phi`` and slides ``eps_i^2 c d``: the physical
plant's scale is eps squared, not the kinematic model's eps.

Fixed steps (``physics.impulse_solve``): chipmunk moves a body by its velocity first and
then lets friction take ``loss = friction / mass * dt`` off its speed, so a body started
at ``v0 = n loss`` slides ``dt loss (n^2 + n) / 2`` (integer n) instead of the continuous
``dt loss n^2 / 2``: about ``1 / n`` too far, 8.6 % for a quarter turn at friction 50
(12 steps). Box2D lowers the speed first and then moves the body, ``dt loss (n^2 - n) / 2``:
about ``1 / n`` too short. Each robot therefore gets the start speed whose *pymunk* slide
(:func:`fixed_step_slide`) is the one wanted (:func:`solved_speed`): ``"box2d"`` (the
default) Box2D's slide of its impulse, so a free robot moves exactly as in the thesis'
testbed at the same dt; ``"continuous"`` the continuous-time ``eps_i^2 phi`` and
``eps_i^2 c d`` exactly; ``"none"`` applies the impulse as it is (pymunk's overshoot).

The wait (``physics.wait``) is ``tf = wait_factor J / friction`` seconds with the nominal
impulse J, rounded up to whole steps of ``dt``, as the Box2D testbed's frame counter did:
``"abs"`` uses |J|, ``"signed"`` the signed J as ``Assemble::Step`` does, so a backward
translation (tf < 0) lasts a single step and the next command lands on moving robots.
"""

from __future__ import annotations

import math

import numpy as np
from pymunk._chipmunk_cffi import lib

from ..config.geometry import WALL_RADIUS
from ..core.commands import Command, Translate, Turn
from ..core.errors import RunError
from .world import AssemblyLayout, AssemblyWorld, PhysicsParams

__all__ = ["PhysicsPlant", "discrete_speed", "fixed_step_slide", "solved_speed",
           "translate_impulse", "turn_impulse"]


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


def fixed_step_slide(speed: np.ndarray, loss: float, dt: float) -> np.ndarray:
    """How far a body started at ``speed`` moves under chipmunk's fixed steps, same shape.

    Each step first moves the body by ``v dt`` and then friction lowers ``v`` by ``loss``
    (never below 0): ``dt sum_k max(v0 - k loss, 0)`` over k = 0, 1, ...

    >>> fixed_step_slide(np.array([3.0, 2.5]), 1.0, 0.5).tolist()  # 0.5 (3+2+1), 0.5 (2.5+1.5+0.5)
    [3.0, 2.25]
    """
    n = np.abs(speed) / loss
    k = np.maximum(np.ceil(n) - 1.0, 0.0)  # the last step k with v0 - k loss > 0
    return np.sign(speed) * dt * loss * ((k + 1.0) * n - k * (k + 1.0) / 2.0)


def discrete_speed(distance: np.ndarray, loss: float, dt: float) -> np.ndarray:
    """The start speed whose fixed-step slide is ``distance`` (the inverse of
    :func:`fixed_step_slide`), same shape and sign.

    The slide is piecewise linear in ``n = v0 / loss``: for ``k < n <= k + 1`` it is
    ``dt loss ((k + 1) n - k (k + 1) / 2)``, so with ``T = |distance| / (dt loss)`` the
    interval is ``k = ceil((sqrt(1 + 8 T) - 1) / 2) - 1`` and ``n = T / (k + 1) + k / 2``.

    >>> v = discrete_speed(np.array([3.0, -2.25, 0.1]), 1.0, 0.5)
    >>> v.tolist(), fixed_step_slide(v, 1.0, 0.5).tolist()
    ([3.0, -2.5, 0.2], [3.0, -2.25, 0.1])
    """
    distance = np.asarray(distance, dtype=float)
    return np.copysign(loss * _steps_for(np.abs(distance) / (dt * loss)), distance)


def _steps_for(t: np.ndarray) -> np.ndarray:
    """``n = v0 / loss`` whose fixed-step slide is ``t`` (in units of ``dt loss``)."""
    k = np.sqrt(8.0 * t + 1.0)
    k -= 1.0
    k *= 0.5
    np.ceil(k, out=k)
    k -= 1.0
    np.maximum(k, 0.0, out=k)
    return t / (k + 1.0) + 0.5 * k


def solved_speed(speed: np.ndarray, loss: float, rule: str) -> np.ndarray:
    """The fixed-step start speed for the continuous-time start ``speed``, same shape.

    ``rule = "continuous"``: the one whose chipmunk slide is the continuous-time slide
    ``v^2 / (2 a)``; ``"box2d"``: the one whose chipmunk slide is Box2D's for ``speed``
    (Box2D lowers the speed before it moves the body: ``dt sum_{k >= 1} max(v0 - k loss, 0)``).

    >>> v = solved_speed(np.array([2.0, -2.0]), 1.0, "continuous")
    >>> [round(x, 12) for x in fixed_step_slide(v, 1.0, 1.0).tolist()]  # v^2 / 2
    [2.0, -2.0]
    >>> v = solved_speed(np.array([3.0]), 1.0, "box2d")  # Box2D: 2 + 1
    >>> [round(x, 12) for x in fixed_step_slide(v, 1.0, 1.0).tolist()]
    [3.0]
    """
    n = np.abs(speed) / loss
    if rule == "box2d":
        k = np.ceil(n)
        k -= 1.0
        np.maximum(k, 0.0, out=k)
        t = k * (n - 0.5 * (k + 1.0))
    else:
        t = 0.5 * n * n
    return np.copysign(loss * _steps_for(t), speed)


def _solved_floats(speed: list[float], loss: float, rule: str) -> list[float]:
    """:func:`solved_speed` on a short list, bit for bit the same, without numpy's per-call
    cost (IEEE arithmetic and correctly rounded sqrt in the same order give the same bits).
    """
    sqrt, ceil, copysign = math.sqrt, math.ceil, math.copysign
    box2d = rule == "box2d"
    out = []
    for v in speed:
        n = abs(v) / loss
        if box2d:
            k = ceil(n) - 1.0  # as max(ceil(n) - 1, 0); a NaN n raises in ceil
            if k < 0.0:
                k = 0.0
            t = k * (n - 0.5 * (k + 1.0))
        else:
            t = 0.5 * n * n
        m = ceil((sqrt(8.0 * t + 1.0) - 1.0) * 0.5) - 1.0
        if m < 0.0:
            m = 0.0
        out.append(copysign(loss * (t / (m + 1.0) + 0.5 * m), v))
    return out


#: Up to this many robots the impulses are solved on Python floats, above with numpy.
_SCALAR_ROBOTS = 32
#: Noise-free runs remember the speeds of this many distinct commands (the turn repeats).
_SOLVED_CACHE = 64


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
        self._pointers = [body._body for body in self.world.robots]
        self._eps = self.eps.tolist()
        self._floats = self.eps.size <= _SCALAR_ROBOTS
        #: (turn, nominal impulse) -> (speeds, wait steps), for noise-free runs
        self._solved: dict[tuple[bool, float], tuple[list[float], int]] = {}
        x_min, y_min, x_max, y_max = self.world.layout.box
        margin = 2 * WALL_RADIUS
        self._bounds = (x_min - margin, y_min - margin, x_max + margin, y_max + margin)
        self._wait = self.params.wait_factor_for()
        self._poses: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    # -- Plant protocol -------------------------------------------------------------------

    def close(self) -> None:
        """Nothing to release: the pymunk space is freed with the plant."""

    def poses(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Measured robot ``(x, y, theta)``, each shape (n,) [length, length, rad].

        Read once per command; the arrays are replaced, never changed, by later commands.
        """
        if self._poses is None:
            pose = self.world.robot_poses()
            self._poses = (pose[:, 0], pose[:, 1], pose[:, 2])
        return self._poses

    def execute(self, command: Command) -> None:
        """Give every robot its share of the command's impulse, then wait until all stop."""
        p, world = self.params, self.world
        turn = isinstance(command, Turn)
        if turn:
            inertia = world.robot_moment
            nominal = turn_impulse(float(command.angle), p.friction, inertia)  # type: ignore[union-attr]
        elif isinstance(command, Translate):
            distance = command.distance
            if type(distance) is not float:  # numpy scalars and arrays: one ensemble only
                distance = np.asarray(distance, dtype=float)
                if distance.ndim != 0:
                    raise ValueError("the physics plant runs one ensemble: "
                                     "Translate.distance must be a scalar")
            inertia = world.robot_mass
            nominal = translate_impulse(float(distance), p.translate_gain, p.friction, inertia)
        else:
            raise TypeError(f"unknown command {command!r}")
        key = (turn, nominal)
        solved = self._solved.get(key)
        if solved is not None:  # noise free: the same command gives the same speeds
            values, steps = solved
        else:
            values = self._speeds(nominal, inertia)
            steps = self.wait_steps(nominal)
            if p.impulse_noise == 0 and len(self._solved) < _SOLVED_CACHE:
                self._solved[key] = (values, steps)
        if turn:
            spins = world.state()[len(world.parts):, 5].tolist()
            spin = lib.cpBodySetAngularVelocity
            for body, w, dw in zip(self._pointers, spins, values, strict=True):
                spin(body, w + dw)
        else:
            push, origin = lib.cpBodyApplyImpulseAtLocalPoint, (0.0, 0.0)  # at the centre
            for body, dv in zip(self._pointers, values, strict=True):
                push(body, (dv * inertia, 0.0), origin)
        world.step(steps)  # forgets the cached state, which the velocities above changed
        self._poses = None
        self.commands += 1
        self._check_inside()

    def _speeds(self, nominal: float, inertia: float) -> list[float]:
        """Each robot's start speed (linear or angular) for a command of impulse ``nominal``:
        ``eps_i nominal / inertia`` (times the noise factor), solved for the fixed steps."""
        p = self.params
        if self._floats:  # a few robots: Python floats, the same bits as the numpy path
            if p.impulse_noise > 0:
                assert self.rng is not None
                noise = p.impulse_noise
                z = self.rng.standard_normal(self.eps.shape).tolist()
                values = [e * nominal * (1.0 + noise * g) / inertia
                          for e, g in zip(self._eps, z, strict=True)]
            else:
                values = [e * nominal / inertia for e in self._eps]
            if p.impulse_solve != "none":
                values = _solved_floats(values, p.friction / inertia * p.dt, p.impulse_solve)
            return values
        speeds = self._robot_impulses(nominal) / inertia
        if p.impulse_solve != "none":
            speeds = solved_speed(speeds, p.friction / inertia * p.dt, p.impulse_solve)
        solved: list[float] = speeds.tolist()
        return solved

    # -- helpers --------------------------------------------------------------------------

    def _check_inside(self) -> None:
        """Raise ``RunError`` if a body's centre is not finite or beyond a wall's outer face.

        One vectorised test on the state the next ``poses()`` reads anyway (issue 11: a
        body flung out of the box must fail the run, not yield a result).
        """
        world = self.world
        state = world.state()
        lx, ly, hx, hy = self._bounds
        if state.shape[0] <= 2 * _SCALAR_ROBOTS:  # few bodies: Python beats numpy's per-call cost
            xs, ys = state[:, 0].tolist(), state[:, 1].tolist()
            # min/max may skip a NaN, the sum never does (x * 0 is NaN for NaN and inf)
            if (not xs or (lx <= min(xs) and max(xs) <= hx and ly <= min(ys)
                           and max(ys) <= hy and (sum(xs) + sum(ys)) * 0.0 == 0.0)):
                return
        elif state.size:
            # two reductions first (NaN propagates into them and fails the test below)
            low, high = state[:, :2].min(axis=0), state[:, :2].max(axis=0)
            if lx <= low[0] and ly <= low[1] and high[0] <= hx and high[1] <= hy:
                return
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
        signed = nominal if self.params.wait == "signed" else abs(nominal)
        tf = self._wait * signed / self.params.friction
        return max(1, math.ceil(tf / self.params.dt - 1e-9))

    def part_poses(self) -> np.ndarray:
        """Part ``[x, y, angle]``, shape (k, 3) [length, length, rad]."""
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
        ((4, 2) vertices in the part frame: the first part's outline, or the demo diamond
        without parts), ``outlines`` (each part's (v_i, 2) outline) and ``n_parts``.
        """
        layout = self.world.layout
        outlines = [np.array(layout.outline(i), dtype=float)
                    for i in range(len(layout.part_starts))]
        return {
            "box": tuple(layout.box),
            "robot_radius": float(self.params.robot_radius),
            "diamond": outlines[0] if outlines else np.array(layout.diamond, dtype=float),
            "outlines": outlines,
            "n_parts": len(layout.part_starts),
        }
