"""A run's peak memory and work, estimated from the scenario alone before anything runs.

The schema's fixed limits (:mod:`config.limits`) bound each number; products of them
(robots x steps, horizon x robots, goal steps x robots, samples x robots) can still ask
for more memory than a machine has. :func:`check_budget` adds up what a run allocates and
rejects a scenario whose estimate exceeds :data:`limits.MEMORY_LIMIT`, or whose work
exceeds the fixed work limits, with one line saying how much it would need and which keys
set it. The per-item sizes below were measured with ``tracemalloc`` on the discrete and
continuous engines (numbers, not imports: nothing here loads a plant).

An engine's own check (``core.registry``'s ``check``) may return an :class:`EngineLoad`:
what only that engine allocates or steps (pymunk bodies, physics steps), and how many goal
steps it takes per control step.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from ..core import registry
from ..core.errors import ScenarioError
from .limits import MAX_LSQ_FLOPS, MAX_ROBOT_STEPS, MEMORY_LIMIT

if TYPE_CHECKING:
    from .scenario import Scenario

__all__ = ["Budget", "EngineLoad", "check_budget", "estimate", "format_bytes"]

#: bytes of the interpreter and the modules a run imports (numpy, scipy, matplotlib's
#: font for words; the process's resident size before a run is ~150 MiB)
BASE = 256 * 1024**2
#: bytes per robot: the engines' per-robot working arrays (measured ~810 at 10^5 robots)
PER_ROBOT = 1024
#: bytes per control step: the recorder's command and error lists (measured ~380)
PER_STEP = 512
#: bytes per robot and pose sample: x, y, theta, goal_x, goal_y kept, then stacked (2 x 40)
PER_POSE = 80
#: bytes per pose sample besides: five array headers and the list slots
PER_POSE_SAMPLE = 1024
#: bytes per robot and goal step: the precomputed trajectory (T, n, 2) float64
PER_GOAL_STEP = 16
#: bytes per robot and horizon step: C_k (2n, k) and lstsq's copies (measured ~40)
PER_PLAN = 48
#: bytes per robot and obstacle: the (n, m) distance temporaries of one step
PER_OBSTACLE = 96


@dataclass(frozen=True)
class EngineLoad:
    """What an engine adds to the generic estimate (returned by its scenario check).

    Attributes
    ----------
    memory : extra bytes by item, e.g. ``{"pymunk bodies (robots.count + physics.parts)":
        ...}``.
    work : named step counts to report, e.g. ``{"physics steps": 1.2e6}``.
    goal_steps_per_control_step : goal-trajectory steps per control step.
    robot_starts : a check of the robots' (n, 2) start points the engine needs; config
        cannot compute formations (``goals`` sits above it), so the builder and
        ``assembly-sim validate`` call it with them.
    robot_bytes : (why, bytes) per robot in place of ``PER_ROBOT``, for an engine whose
        working arrays are smaller (the discrete engine's fused kernel).
    """

    memory: Mapping[str, int] = field(default_factory=dict)
    work: Mapping[str, float] = field(default_factory=dict)
    goal_steps_per_control_step: int = 1
    robot_starts: Callable[[Any], None] | None = None
    robot_bytes: tuple[str, int] | None = None


@dataclass(frozen=True)
class Budget:
    """The estimate: ``memory`` bytes by item, and the work of the run.

    Attributes
    ----------
    memory : estimated bytes by item (the peak is their sum).
    control_steps : control steps the run takes (0 for an engine with its own loop).
    robot_steps : robots x control steps (x obstacles, if any).
    plan_flops : 2 (2n) k^2, the least-squares solve's floating-point work.
    work : the engine's own counts (:attr:`EngineLoad.work`).
    """

    memory: Mapping[str, int]
    control_steps: int
    robot_steps: int
    plan_flops: float
    work: Mapping[str, float]

    @property
    def total(self) -> int:
        """Estimated peak memory [bytes]."""
        return sum(self.memory.values())


def format_bytes(n: float) -> str:
    """``n`` bytes in binary units, e.g. ``8.0 GiB``.

    >>> format_bytes(3 * 1024**3)
    '3.0 GiB'
    """
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024 or unit == "PiB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1024
    raise AssertionError


def estimate(s: Scenario, load: EngineLoad | None = None) -> Budget:
    """The estimated memory and work of scenario ``s`` (numbers only, nothing allocated)."""
    load = load or EngineLoad()
    n, steps = s.robots.count, s.steps
    commands = registry.engine(s.engine).kind == "commands"
    why, per_robot = load.robot_bytes or ("robots.count", PER_ROBOT)
    memory: dict[str, int] = {"interpreter and modules": BASE,
                              f"robots ({why})": per_robot * n}
    memory.update(load.memory)
    if not commands:
        return Budget(memory, 0, 0, 0.0, dict(load.work))
    memory["per-step history (steps)"] = PER_STEP * steps
    every = s.record.poses_every
    samples = 2 + (steps // every if every else 0)
    memory["pose samples (robots.count x steps / record.poses_every)"] = \
        samples * (PER_POSE * n + PER_POSE_SAMPLE)
    if s.goal.shape == "trajectory":
        last = s.goal.phases[-1].until if s.goal.phases else 0
        goal_steps = max(load.goal_steps_per_control_step * steps, last) + 1
        memory["goal trajectory (robots.count x goal.phases[].until or steps)"] = \
            PER_GOAL_STEP * n * goal_steps
    k = s.control.horizon
    if k:
        memory["least-squares plan (robots.count x control.horizon)"] = PER_PLAN * n * k
    m = len(s.obstacles)
    if m:
        memory["obstacle distances (robots.count x obstacles)"] = PER_OBSTACLE * n * m
    return Budget(memory, steps, n * steps * max(1, m), 2.0 * (2 * n) * k * k, dict(load.work))


def check_budget(s: Scenario, load: EngineLoad | None = None) -> Budget:
    """Raise a one-line :class:`ScenarioError` if ``s`` would need more than the limits.

    Returns the estimate when it fits.
    """
    budget = estimate(s, load)
    if budget.total > MEMORY_LIMIT:
        item, size = max(budget.memory.items(), key=lambda kv: kv[1])
        raise ScenarioError(
            f"the run would need about {format_bytes(budget.total)} of memory, more than the "
            f"limit of {format_bytes(MEMORY_LIMIT)}; the largest part is {item}: "
            f"{format_bytes(size)}")
    if budget.robot_steps > MAX_ROBOT_STEPS:
        raise ScenarioError(
            f"robots.count x steps{' x obstacles' if s.obstacles else ''} = "
            f"{budget.robot_steps:.3g} robot-steps exceeds the limit of {MAX_ROBOT_STEPS:.0e}")
    if budget.plan_flops > MAX_LSQ_FLOPS:
        raise ScenarioError(
            f"control.horizon = {s.control.horizon} with robots.count = {s.robots.count}: the "
            f"least-squares solve would take ~{budget.plan_flops:.2g} floating-point "
            f"operations (2 x 2n x k^2), more than the limit of {MAX_LSQ_FLOPS:.0e}")
    return budget
