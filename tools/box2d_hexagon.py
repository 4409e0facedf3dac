"""A minimal pybox2d port of the thesis' Box2D ``Assemble`` test (Appendix A.1.3).

The benchmark peer of the physics engine (issue 10): the same world and controller as the
C++ testbed demo, on the ``Box2D`` package (pybox2d), with nothing of ``assembly_sim`` in the
physics loop. Usage::

    .venv/bin/python tools/box2d_hexagon.py                  # the thesis' own constants
    .venv/bin/python tools/box2d_hexagon.py --preset project # assembly_hexagon.toml's numbers
    .venv/bin/python tools/box2d_hexagon.py --friction 1.5 --radius 0.6 --density 3 \
        --iterations 10 --wait abs --noise 0.05 --seed 3 --json

What is transcribed literally from ``Assemble``:

- a static body with a ``b2ChainShape`` loop (-40, 0)-(40, 80), fixture friction 0; no gravity;
- three diamonds (-5, 0), (0, -5/sqrt 3), (5, 0), (0, 5/sqrt 3) of density 0.2 at
  (-30, 35 + 15 i), angle -pi/2; six disc robots at (-6 + 2 i, 3), heading 0, with
  ``eps_i = 1 - DELTA + 2 DELTA i / 6 + DELTA / 6``;
- a ``b2FrictionJoint`` from a separate ground body to every dynamic body, zero anchors,
  ``maxForce = maxTorque = FRICTION``, ``collideConnected = true``;
- the goal table ``robGoals`` built by the C++ loops (each phase starts from the goal at
  step ``phase - 1``), with the listing's two typos read as meant (``robGoals[i][0][i]`` is
  ``[j]``, ``ss`` is ``s``);
- ``Step``: a frame counter ``subT``; when ``subT >= hz tf`` the goal index ``t`` advances
  (up to 4999) and the next command is issued, alternating a turn with angular impulse
  ``sqrt(pi FRICTION I)`` and a translation with linear impulse
  ``SIGN(d) sqrt(2 |d| 0.8 FRICTION m)``,
  ``d = mean_i -(1/eps_i)((x_i - gx) cos + (y_i - gy) sin)``;
  the wait is ``tf = (1 + DELTA) impulse / FRICTION`` with the *signed* impulse, so after a
  backward drive (tf < 0) the next command comes one frame later. A command therefore lasts
  ``max(1, ceil(hz tf))`` world steps (float32 arithmetic as in the C++);
- the testbed's ``Test::Step``: ``m_world->Step(1/hz, 8, 3)`` with sleeping, warm starting
  and continuous collision on (Box2D 2.2/2.3 testbed defaults).

What is assumed (the thesis does not print it): ``Robot`` (radius, density, how it applies the
impulse: robot i gets ``eps_i`` times the impulse, the linear one along its heading at its
centre, as ``assembly_sim.physics.plant`` also assumes), ``FRICTION = 50``, ``DELTA = 0.5``,
radius 1 and density 1 (issue 10's "own constants"). The ``Target`` marker bodies are left
out (drawing only). The run ends after ``--steps`` turn + translate pairs (2600 as the bundled
scenario: the 5000 goal steps end at pair 2500). ``--noise`` multiplies every robot's impulse
by ``1 + noise N(0, 1)`` (the project's ``physics.impulse_noise``; the C++ has none).

Deterministic: Box2D is single-threaded and the noise comes from ``numpy.random.default_rng(seed)``.
Units are the thesis' box units and seconds.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "PRESETS", "PortParams", "PortResult", "build_world", "run_port", "step_bare", "thesis_goals",
    "wait_frames",
]

SQRT3 = math.sqrt(3.0)
#: Goal steps of the C++ table and its phase ends (Assemble: timesteps, phase1..phase4).
TIMESTEPS = 5000
PHASES = (300, 800, 3000, 4500)


@dataclass(frozen=True)
class PortParams:
    """Constants of the port (defaults: the thesis demo as issue 10 states it).

    Parameters
    ----------
    friction : FRICTION, the friction joints' maxForce [mass length / s^2] and maxTorque.
    robot_radius : disc radius [length].
    robot_density : robot mass per area [mass / length^2].
    part_density : diamond density (the C++'s 0.2).
    contact_friction : fixture friction of robots and diamonds (Box2D's default 0.2; Box2D
        mixes two fixtures as sqrt(f1 f2), so the walls' 0 makes wall contacts frictionless).
    hz : frames (= world steps) per second.
    velocity_iterations, position_iterations : the testbed's 8 and 3.
    delta : DELTA, the eps spread and the wait margin 1 + DELTA.
    translate_gain : the 0.8 in the translation impulse.
    wait : "signed" (the C++: tf from the signed impulse) or "abs" (|impulse|, as the project).
    sleep : Box2D body sleeping (the testbed's enableSleep, on by default).
    steps : turn + translate pairs to run.
    noise : relative impulse noise (0: none).
    seed : seed of the noise stream.
    """

    friction: float = 50.0
    robot_radius: float = 1.0
    robot_density: float = 1.0
    part_density: float = 0.2
    contact_friction: float = 0.2
    hz: float = 60.0
    velocity_iterations: int = 8
    position_iterations: int = 3
    delta: float = 0.5
    translate_gain: float = 0.8
    wait: str = "signed"
    sleep: bool = True
    steps: int = 2600
    noise: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("friction", "robot_radius", "robot_density", "part_density", "hz"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        if self.velocity_iterations < 1 or self.position_iterations < 0:
            raise ValueError("iterations must be >= 1 (velocity) and >= 0 (position)")
        if self.wait not in ("signed", "abs"):
            raise ValueError(f"wait must be 'signed' or 'abs', got {self.wait!r}")
        if self.steps < 0 or self.noise < 0:
            raise ValueError("steps and noise must be >= 0")


#: "thesis": the demo's own constants; "project": scenarios/assembly_hexagon.toml's friction,
#: radius, density, dt and iterations (pymunk's single iteration count is taken as Box2D's
#: velocity iterations) and the project's |J| wait.
PRESETS: dict[str, PortParams] = {
    "thesis": PortParams(),
    "project": PortParams(
        friction=50.0, robot_radius=0.6, robot_density=3.0, velocity_iterations=8, wait="abs"
    ),
}


def thesis_eps(n: int = 6, delta: float = 0.5) -> np.ndarray:
    """``eps_i = 1 - DELTA + 2 DELTA i / n + DELTA / n``, shape (n,)."""
    i = np.arange(n, dtype=float)
    return 1.0 - delta + 2.0 * delta * i / n + delta / n


def thesis_goals(n: int = 6) -> np.ndarray:
    """The C++ goal table ``robGoals``, transcribed loop for loop, shape (TIMESTEPS, n, 2).

    >>> g = thesis_goals()
    >>> g[299, 0].tolist(), g[799, 5].tolist(), g[2999, 2].tolist()
    ([-34.88333333333333, 3.0], [-35.0, 67.9], [-10.011363636363637, 46.924])
    """
    p1, p2, p3, p4 = PHASES
    g = np.zeros((TIMESTEPS, n, 2))
    for j in range(TIMESTEPS):
        for i in range(n):
            if j < p1:
                s = j / p1
                g[j, i] = (s * -35.0, 3.0 + 3.0 * i)
            elif j < p2:
                s = (j - p1) / (p2 - p1)
                g[j, i] = (-35.0, (1 - s) * g[p1 - 1, i, 1] + s * (32 + 6 * i + (i // 2) * 3))
            elif j < p3:
                s = (j - p2) / (p3 - p2)
                g[j, i] = (g[p2 - 1, i, 0] + s * 25.0, g[p2 - 1, i, 1])
            elif j < p4:
                s = (j - p3) / (p4 - p3)
                x0, y0 = g[p3 - 1, i]
                if i in (0, 5):
                    a = -math.pi / 2 + s * math.pi / 2.1
                    sign = 1.0 if i == 0 else -1.0
                    g[j, i] = (x0 + 18 * math.cos(a), y0 + sign * (18 * math.sin(a) + 18))
                elif i in (1, 4):
                    a = -math.pi / 2 + s * math.pi / 2.5
                    sign = 1.0 if i == 1 else -1.0
                    g[j, i] = (x0 + 12 * math.cos(a), y0 + sign * (12 * math.sin(a) + 11))
                else:  # robots 2 and 3 push on
                    g[j, i] = (x0 + s * 8.0, y0)
            else:
                g[j, i] = g[j - 1, i]
    return g


def build_world(p: PortParams) -> tuple[Any, list[Any], list[Any]]:
    """The ``Assemble`` constructor: returns ``(world, parts, robots)`` (Box2D bodies)."""
    import Box2D as b2

    world = b2.b2World(gravity=(0.0, 0.0), doSleep=bool(p.sleep))
    world.warmStarting = True
    world.continuousPhysics = True
    world.subStepping = False
    box = world.CreateStaticBody(position=(0.0, 0.0))
    box.CreateFixture(
        shape=b2.b2ChainShape(vertices_loop=[(-40.0, 0.0), (40.0, 0.0), (40.0, 80.0),
                                             (-40.0, 80.0)]),
        density=0.0,
        friction=0.0,
    )
    ground = world.CreateStaticBody()

    def friction_joint(body: Any) -> None:
        world.CreateFrictionJoint(
            bodyA=ground, bodyB=body, localAnchorA=(0.0, 0.0), localAnchorB=(0.0, 0.0),
            maxForce=p.friction, maxTorque=p.friction, collideConnected=True,
        )

    diamond = [(-5.0, 0.0), (0.0, -5.0 / SQRT3), (5.0, 0.0), (0.0, 5.0 / SQRT3)]
    parts = []
    for i in range(3):
        body = world.CreateDynamicBody(position=(-30.0, 35.0 + 15.0 * i), angle=-math.pi / 2)
        friction_joint(body)  # joint before fixture, as the C++
        body.CreateFixture(shape=b2.b2PolygonShape(vertices=diamond), density=p.part_density,
                           friction=p.contact_friction)
        parts.append(body)
    robots = []
    for i in range(6):
        body = world.CreateDynamicBody(position=(-6.0 + 2.0 * i, 3.0), angle=0.0)
        body.CreateFixture(shape=b2.b2CircleShape(radius=p.robot_radius),
                           density=p.robot_density, friction=p.contact_friction)
        friction_joint(body)
        robots.append(body)
    return world, parts, robots


@dataclass
class PortResult:
    """What one port run measured.

    Attributes
    ----------
    wall_s : wall time of the control loop (world built before the clock starts) [s].
    build_s : wall time of building the world and the goal table [s].
    physics_steps : world steps taken.
    commands : commands issued (2 per control step).
    parts : (3, 3) final part poses ``[x, y, angle]``.
    robots : (6, 3) final robot poses.
    assembly : ``assembly_sim.physics.assembly`` score as a dict (None if unavailable).
    """

    params: PortParams
    wall_s: float
    build_s: float
    physics_steps: int
    commands: int
    parts: np.ndarray
    robots: np.ndarray
    assembly: dict[str, Any] | None

    @property
    def us_per_step(self) -> float:
        return 1e6 * self.wall_s / max(1, self.physics_steps)

    def to_dict(self) -> dict[str, Any]:
        return {
            "params": dataclasses.asdict(self.params),
            "wall_s": self.wall_s,
            "build_s": self.build_s,
            "physics_steps": self.physics_steps,
            "commands": self.commands,
            "us_per_step": self.us_per_step,
            "parts_final": self.parts.tolist(),
            "robots_final": self.robots.tolist(),
            "assembly": self.assembly,
        }


def _poses(bodies: list[Any]) -> np.ndarray:
    return np.array([(b.position[0], b.position[1], b.angle) for b in bodies], dtype=float)


def _score(parts: np.ndarray) -> dict[str, Any] | None:
    """The project's hexagon metric, if assembly_sim is importable (pure numpy)."""
    try:
        from assembly_sim.physics.assembly import assembly_score
    except Exception:  # the port must run without the project
        return None
    return assembly_score(parts).to_dict()


def wait_frames(impulse: float, p: PortParams) -> int:
    """World steps a command of ``impulse`` lasts: frames until ``subT >= hz tf`` (float32).

    ``tf = (1 + DELTA) impulse / FRICTION``; with the C++'s signed impulse a backward drive
    (tf < 0) lasts one frame, with ``p.wait == "abs"`` it lasts as long as a forward one.

    >>> wait_frames(-5.0, PRESETS["thesis"]), wait_frames(5.0, PRESETS["thesis"])
    (1, 9)
    """
    signed = impulse if p.wait == "signed" else abs(impulse)
    tf = np.float32(1.0 + p.delta) * np.float32(signed) / np.float32(p.friction)
    return max(1, math.ceil(float(np.float32(p.hz) * tf)))


def run_port(p: PortParams) -> PortResult:
    """Run ``Assemble::Step`` for ``p.steps`` turn + translate pairs."""
    began = time.perf_counter()
    world, parts, robots = build_world(p)
    goals = thesis_goals(len(robots))
    eps = thesis_eps(len(robots), p.delta)
    rng = np.random.default_rng(p.seed)
    mass, inertia = robots[0].mass, robots[0].inertia
    dt, vel_it, pos_it = 1.0 / p.hz, int(p.velocity_iterations), int(p.position_iterations)
    inv_eps = 1.0 / eps
    step = world.Step
    build_s = time.perf_counter() - began

    began = time.perf_counter()
    t, steps, commands = 0, 0, 0
    for k in range(2 * p.steps):
        if t < TIMESTEPS - 1:
            t += 1
        if k % 2 == 0:  # CONTROL_ROT
            impulse = math.sqrt(math.pi * p.friction * inertia)
        else:  # the control law on the goals of index t
            pose = _poses(robots)
            dx, dy = pose[:, 0] - goals[t, :, 0], pose[:, 1] - goals[t, :, 1]
            d = float(np.mean(-inv_eps * (dx * np.cos(pose[:, 2]) + dy * np.sin(pose[:, 2]))))
            impulse = math.copysign(
                math.sqrt(2.0 * abs(d) * p.translate_gain * p.friction * mass), d)
        scale = eps
        if p.noise > 0:
            scale = eps * (1.0 + p.noise * rng.standard_normal(eps.shape))
        if k % 2 == 0:
            for body, e in zip(robots, scale.tolist(), strict=True):
                body.ApplyAngularImpulse(e * impulse, True)
        else:
            for body, e in zip(robots, scale.tolist(), strict=True):
                a = body.angle
                j = e * impulse
                body.ApplyLinearImpulse((j * math.cos(a), j * math.sin(a)), body.worldCenter, True)
        n = wait_frames(impulse, p)
        for _ in range(n):
            step(dt, vel_it, pos_it)
        steps += n
        commands += 1
    wall_s = time.perf_counter() - began
    part_poses = _poses(parts)
    return PortResult(p, wall_s, build_s, steps, commands, part_poses, _poses(robots),
                      _score(part_poses))


def step_bare(p: PortParams, n_steps: int) -> float:
    """Wall time [s] of ``n_steps`` world steps with no controller (bodies at rest)."""
    world, _, _ = build_world(p)
    dt, vel_it, pos_it = 1.0 / p.hz, int(p.velocity_iterations), int(p.position_iterations)
    step = world.Step
    began = time.perf_counter()
    for _ in range(n_steps):
        step(dt, vel_it, pos_it)
    return time.perf_counter() - began


def _params_from_args(args: argparse.Namespace) -> PortParams:
    base = PRESETS[args.preset]
    changes: dict[str, Any] = {}
    for field, arg in (("friction", "friction"), ("robot_radius", "radius"),
                       ("robot_density", "density"), ("hz", "hz"),
                       ("velocity_iterations", "iterations"),
                       ("position_iterations", "pos_iterations"), ("noise", "noise"),
                       ("seed", "seed"), ("steps", "steps"), ("wait", "wait")):
        value = getattr(args, arg)
        if value is not None:
            changes[field] = value
    if args.no_sleep:
        changes["sleep"] = False
    return dataclasses.replace(base, **changes)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--preset", choices=sorted(PRESETS), default="thesis")
    parser.add_argument("--friction", type=float, help="FRICTION (thesis 50)")
    parser.add_argument("--radius", type=float, help="robot radius (thesis 1)")
    parser.add_argument("--density", type=float, help="robot density (thesis 1)")
    parser.add_argument("--hz", type=float, help="frames per second (60)")
    parser.add_argument("--iterations", type=int, help="velocity iterations (8)")
    parser.add_argument("--pos-iterations", type=int, help="position iterations (3)")
    parser.add_argument("--noise", type=float, help="relative impulse noise (0)")
    parser.add_argument("--seed", type=int, help="noise seed (0)")
    parser.add_argument("--steps", type=int, help="turn + translate pairs (2600)")
    parser.add_argument("--wait", choices=("signed", "abs"), help="tf from the signed (C++) "
                        "or absolute impulse")
    parser.add_argument("--no-sleep", action="store_true", help="disable Box2D body sleeping")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    try:
        import Box2D  # noqa: F401
    except ImportError:
        print("box2d_hexagon: the Box2D package (pybox2d) is not installed", file=sys.stderr)
        return 2
    try:
        params = _params_from_args(args)
    except ValueError as exc:
        print(f"box2d_hexagon: {exc}", file=sys.stderr)
        return 2
    result = run_port(params)
    if args.json:
        print(json.dumps(result.to_dict()))
        return 0
    print(f"params: {dataclasses.asdict(params)}")
    print(f"wall {result.wall_s:.3f} s (+ build {result.build_s:.3f} s), "
          f"{result.physics_steps} physics steps, {result.us_per_step:.2f} us/step, "
          f"{result.commands} commands")
    for i, (x, y, a) in enumerate(result.parts):
        print(f"part {i}: x {x:9.4f}  y {y:9.4f}  angle {math.degrees(a):9.3f} deg")
    if result.assembly is not None:
        s = result.assembly
        print(f"hexagon {'assembled' if s['success'] else 'NOT assembled'}: corner spread "
              f"{s['corner_spread']:.3f} (<= {s['spread_tol']}), orientation error "
              f"{s['orientation_error_deg']:.2f} deg (<= {s['angle_tol_deg']})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
