"""The pymunk assembly world of the thesis' Box2D "Assemble" demo (Appendix A.1.3).

A closed, frictionless box (the demo's (-40, 0) to (40, 80) by default) without gravity
holds any number of convex parts (each with its own outline and density; by default the
demo's diamond) and n disc robots. Motion on the table top is resisted
by *top-down friction*: every dynamic body is tied to the static body by a ``PivotJoint``
and a ``GearJoint`` with ``max_bias = 0`` (no position correction, only velocity) and
``max_force`` set to the friction force / torque. A body given an impulse therefore
decelerates at a constant rate ``friction / mass`` (linear) and ``friction / moment``
(angular) and stops, exactly like Box2D's ``b2FrictionJoint`` with
``maxForce = maxTorque = FRICTION``.

Speed: the world steps chipmunk's ``cpSpaceStep`` directly (pymunk's ``Space.step`` adds
about half a microsecond of Python per step for add/remove queues this world never uses)
and reads every body's state in one ``pymunk.batch`` call per command, cached until the
next step. Bodies may sleep (``physics.sleep_time``), which reorders chipmunk's body list,
so batch rows are matched to bodies by id.

Repeatability: a fresh ``pymunk.Space`` per world, bodies added in a fixed order (parts,
then robots), a fixed time step and a single-threaded solver, so the same inputs give
bit-identical poses.

Units: lengths in the thesis' box units, time in seconds of simulated time, masses in
density x area, angles in radians.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import pymunk
import pymunk.batch as batch
from pymunk._chipmunk_cffi import ffi, lib

from ..config.geometry import DIAMOND, WALL_RADIUS
from ..config.scenario import THESIS_BOX, THESIS_PARTS, Physics

__all__ = ["AssemblyLayout", "AssemblyWorld", "PhysicsParams", "thesis_eps"]

_SQRT3 = math.sqrt(3.0)

#: The world's numbers are the scenario's ``[physics]`` section itself.
PhysicsParams = Physics

#: What one batch read returns per body; ``AssemblyWorld.state`` columns are
#: ``[x, y, angle, vx, vy, angular_velocity]``.
_FIELDS = (batch.BodyFields.BODY_ID | batch.BodyFields.POSITION | batch.BodyFields.ANGLE
           | batch.BodyFields.VELOCITY | batch.BodyFields.ANGULAR_VELOCITY)
_LAYOUT = batch.get_body_layout(_FIELDS)
_STRIDE = _LAYOUT.float_stride
_COLUMNS = np.array([
    _LAYOUT[batch.BodyFields.POSITION][0], _LAYOUT[batch.BodyFields.POSITION][0] + 1,
    _LAYOUT[batch.BodyFields.ANGLE][0],
    _LAYOUT[batch.BodyFields.VELOCITY][0], _LAYOUT[batch.BodyFields.VELOCITY][0] + 1,
    _LAYOUT[batch.BodyFields.ANGULAR_VELOCITY][0],
])


class _BodyReader:
    """Every body's state in one ``pymunk.batch`` read, rows in the order of ``bodies``.

    chipmunk lists the static body too, and lists sleeping bodies after the awake ones,
    so rows are matched to ``bodies`` by id (again whenever the id sequence changes).
    The read goes straight to chipmunk's body iterator with preallocated arguments
    (``batch.get_space_bodies`` allocates them per call), falling back to that public
    function if pymunk's batch internals change.
    """

    def __init__(self, space: pymunk.Space, bodies: tuple[pymunk.Body, ...]) -> None:
        self.space = space
        self.ids = np.array([body.id for body in bodies], dtype=np.uintp)
        self.sorter = np.argsort(self.ids)
        self.buffer = batch.Buffer()
        self.seen = b""
        self.take = np.arange(0)
        self.fast: tuple | None = None
        self.views: tuple = (None, -1, None, None, -1, None)
        try:
            floats, ints = self.buffer._float_arr, self.buffer._int_arr
            args = ffi.new("pmBatchedData *")
            args.fields = _FIELDS.value
            args.floatArray, args.intArray = floats, ints
            visit = ffi.addressof(lib, "pmSpaceBodyGetIteratorFuncBatched")
            self.fast = (space._space, visit, args, floats, ints)
        except (AttributeError, TypeError, ffi.error):
            self.fast = None

    def read(self) -> np.ndarray:
        """``[x, y, angle, vx, vy, w]`` of every body, shape (len(bodies), 6), a new array."""
        if self.fast is not None:
            space, visit, args, floats, ints = self.fast
            floats.num = 0
            ints.num = 0
            lib.cpSpaceEachBody(space, visit, args)
            fptr, fnum, fview, iptr, inum, iview = self.views
            if floats.arr != fptr or floats.num != fnum or ints.arr != iptr or ints.num != inum:
                # (re)map numpy views onto chipmunk's arrays; they move only when they grow
                fview = np.frombuffer(ffi.buffer(floats.arr, _FLOAT * floats.num), np.float64)
                iview = np.frombuffer(ffi.buffer(ints.arr, _UINTPTR * ints.num), np.uintp)
                self.views = (floats.arr, floats.num, fview, ints.arr, ints.num, iview)
        else:
            self.buffer.clear()
            batch.get_space_bodies(self.space, _FIELDS, self.buffer)
            fview = np.frombuffer(self.buffer.float_buf(), np.float64)
            iview = np.frombuffer(self.buffer.int_buf(), np.uintp)
        key = iview.tobytes()
        if key != self.seen:
            self._match(iview)
            self.seen = key
        return fview.take(self.take).reshape(self.ids.size, 6)

    def _match(self, listed: np.ndarray) -> None:
        where = np.minimum(np.searchsorted(self.ids, listed, sorter=self.sorter),
                           self.ids.size - 1)
        body = self.sorter[where]
        known = self.ids[body] == listed
        if np.count_nonzero(known) != self.ids.size:
            raise RuntimeError(f"batch read found {np.count_nonzero(known)} of "
                               f"{self.ids.size} bodies")
        row = np.empty(self.ids.size, dtype=np.intp)
        row[body[known]] = np.flatnonzero(known)
        self.take = (row[:, None] * _STRIDE + _COLUMNS[None, :]).ravel()


_FLOAT = ffi.sizeof("cpFloat")
_UINTPTR = ffi.sizeof("uintptr_t")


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
        part's x axis, the 120-degree corners are at ``(0, +-5/sqrt(3))``: the outline of
        every part when ``shapes`` is not given.
    part_starts : (k, 3) initial ``[x, y, angle]`` of the parts, any k >= 0.
    robot_starts : (n, 3) initial ``[x, y, theta]`` of the robots.
    shapes : one convex outline (v_i, 2) per part, in its frame, centroid at the origin
        (``config.geometry.part_outline``), or None: all ``diamond``.
    densities : one density per part, or None: all ``physics.part_density``.
    """

    box: tuple[float, float, float, float] = THESIS_BOX
    diamond: tuple[tuple[float, float], ...] = DIAMOND
    part_starts: tuple[tuple[float, float, float], ...] = THESIS_PARTS
    robot_starts: tuple[tuple[float, float, float], ...] = tuple(
        (-6.0 + 2.0 * i, 3.0, 0.0) for i in range(6)
    )
    shapes: tuple[tuple[tuple[float, float], ...], ...] | None = None
    densities: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        k = len(self.part_starts)
        for name, values in (("shapes", self.shapes), ("densities", self.densities)):
            if values is not None and len(values) != k:
                raise ValueError(f"{name} has {len(values)} entries for {k} parts")

    @property
    def n_robots(self) -> int:
        return len(self.robot_starts)

    def outline(self, i: int) -> tuple[tuple[float, float], ...]:
        """Part i's outline in its frame."""
        return self.shapes[i] if self.shapes is not None else self.diamond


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
    step_seconds : wall time spent inside chipmunk's step [s] (for the benchmarks).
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
        if math.isfinite(p.sleep_time):
            # chipmunk's idle test is kinetic energy <= m v_idle^2; friction stops a body to
            # exactly zero speed, so v_idle = 0 sends only bodies truly at rest to sleep
            space.sleep_time_threshold = float(p.sleep_time)
            space.idle_speed_threshold = 0.0
        self.space = space
        self._add_walls()
        shape_friction = math.sqrt(p.contact_friction)
        layout = self.layout
        self.parts = tuple(
            self._add_body(
                pymunk.Poly(None, layout.outline(i)),
                layout.densities[i] if layout.densities is not None else p.part_density,
                pose, shape_friction,
            )
            for i, pose in enumerate(layout.part_starts)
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
        self.step_seconds = 0.0
        self._reader = _BodyReader(space, self.parts + self.robots)
        self._state: np.ndarray | None = None
        self._parts: np.ndarray | None = None

    def _add_walls(self) -> None:
        """Four frictionless segments whose inner faces are the box edges."""
        x0, y0, x1, y1 = self.layout.box
        r = WALL_RADIUS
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
        """Advance ``n`` fixed steps of ``params.dt``.

        Calls ``cpSpaceStep`` directly: valid because this world never queues additions,
        removals or post-step callbacks (nothing is added while the space is locked), and
        every body has a positive mass and moment (densities and sizes are validated > 0),
        which is all ``pymunk.Space.step`` checks besides.
        """
        n = int(n)
        step, space, dt = lib.cpSpaceStep, self.space._space, float(self.params.dt)
        began = time.perf_counter()
        for _ in range(n):
            step(space, dt)
        self.step_seconds += time.perf_counter() - began
        self.steps += n
        self._state = None

    def touched(self) -> None:
        """Forget the cached state (call after changing a body's velocity or pose)."""
        self._state = None

    def state(self) -> np.ndarray:
        """Every dynamic body's ``[x, y, angle, vx, vy, angular_velocity]``, shape (k + n, 6).

        Rows are parts then robots in creation order. One batch read per change of the
        world; the array is new after every step, so earlier results stay valid.
        """
        if self._state is None:
            state = self._reader.read()
            state.flags.writeable = False  # shared by every reader until the next step
            self._state = state
            self._parts = None
        return self._state

    def robot_poses(self) -> np.ndarray:
        """Robot ``[x, y, theta]``, shape (n, 3) [length, length, rad] (a read-only view)."""
        return self.state()[len(self.parts):, :3]

    def part_poses(self) -> np.ndarray:
        """Part ``[x, y, angle]`` (the pymunk body pose), shape (k, 3) (read-only, a new
        array after every step)."""
        state = self.state()
        if self._parts is None:  # a view of the read-only state: read-only too
            self._parts = state[: len(self.parts), :3]
        return self._parts
