"""The fixed upper limits of a scenario: the same on every machine (README, Reliability).

Every number that sets how much memory or time a run takes has a limit here, and every
allocation that could still exceed memory is estimated (:mod:`config.budget`) before it is
made. The limits are constants, not read from the machine, so a scenario that validates on
a laptop validates on a cluster node and the other way round. Each is generous for the
thesis' experiments (its largest are 1000 robots, 20 000 control steps, a 600-step least
squares plan) and small enough that the work it allows finishes and fits in
:data:`MEMORY_LIMIT`.
"""

from __future__ import annotations

__all__ = [
    "MAX_ABS", "MAX_BAUD", "MAX_BODY_STEPS", "MAX_CONTROL_STEPS", "MAX_ERROR_SAMPLES",
    "MAX_GOAL_STEPS", "MAX_GOAL_STEPS_PER_CONTROL_STEP", "MAX_HORIZON", "MAX_ITEMS",
    "MAX_ITERATIONS", "MAX_LSQ_FLOPS", "MAX_NAME", "MAX_NOISE", "MAX_OBSTACLES", "MAX_PARTS",
    "MAX_PHASES", "MAX_PHYSICS_STEPS_PER_COMMAND", "MAX_PHYSICS_STEPS_PER_RUN",
    "MAX_POLYLINE", "MAX_RIGID_BODY_ID", "MAX_ROBOTS", "MAX_ROBOT_STEPS", "MAX_SAMPLES",
    "MAX_SEED", "MAX_SWEEP_RUNS", "MAX_T_END", "MAX_TEXT", "MAX_TICKS_PER_REV",
    "MAX_WHEEL_MM", "MAX_WORD",
    "MEMORY_LIMIT",
]

#: Estimated peak memory a run may need [bytes]: 8 GiB, a common laptop's RAM.
MEMORY_LIMIT = 8 * 1024**3

#: |x| of any finite number in a scenario: squares (1e24) and sums over every robot stay
#: far inside float64, so no input alone can overflow to inf or NaN.
MAX_ABS = 1e12
#: robots.count: 10^7 robots need ~8 GB at ~800 bytes each (the discrete engine).
MAX_ROBOTS = 10_000_000
#: steps: control steps of one run (the recorder keeps ~400 bytes per step).
MAX_CONTROL_STEPS = 10_000_000
#: robots x steps: about a day on one core at the noisy discrete engine's ~100 ns per
#: robot-step (10^6 robots x 100 steps took 10 s in tools/soak.py).
MAX_ROBOT_STEPS = 10**12
#: goal.phases[].until: goal steps of a trajectory (T x n x 2 floats are precomputed).
MAX_GOAL_STEPS = 100_000_000
#: physics.goal_steps_per_control_step.
MAX_GOAL_STEPS_PER_CONTROL_STEP = 1000
#: goal.phases: number of phases.
MAX_PHASES = 10_000
#: vertices of one goal polyline segment.
MAX_POLYLINE = 100_000
#: continuous.samples: solver output times (3 n floats each).
MAX_SAMPLES = 1_000_000
#: continuous.t_end [s]: the adaptive solver's work grows with it (the thesis uses 1e5).
MAX_T_END = 1e9
#: record.error_samples.
MAX_ERROR_SAMPLES = 1_000_000
#: control.horizon: the least-squares plan's C_k is (2n, k).
MAX_HORIZON = 100_000
#: 2 n k^2, the floating-point work of the least-squares solve (~10 minutes on one core).
MAX_LSQ_FLOPS = 1e12
#: noise.alpha1..4: a variance weight of 100 is a standard deviation of 10x the command.
MAX_NOISE = 100.0
#: physics.iterations: chipmunk's solver iterations are a C int; 100x pymunk's default.
MAX_ITERATIONS = 1000
#: physics.parts: diamonds in the box (the start-geometry check is pairwise).
MAX_PARTS = 1000
#: physics steps one command may wait (wait_factor |J| / friction / dt).
MAX_PHYSICS_STEPS_PER_COMMAND = 1_000_000
#: physics steps of one run (~10 minutes of chipmunk for the hexagon's nine bodies).
MAX_PHYSICS_STEPS_PER_RUN = 100_000_000
#: physics steps x bodies of one run.
MAX_BODY_STEPS = 10**10
#: obstacles.
MAX_OBSTACLES = 10_000
#: hardware.rigid_bodies: the relay frame carries ids as float32, exact up to 2^24.
MAX_RIGID_BODY_ID = 2**24
#: hardware.*diameter_mm, wheel_base_mm [mm]: a 1 m wheel is far beyond a Segbot's 101.6 mm.
MAX_WHEEL_MM = 1000.0
#: hardware.ticks_per_rev: the firmware's encoder counts are 16-bit.
MAX_TICKS_PER_REV = 65535
#: hardware.baud: the fastest common UART rate.
MAX_BAUD = 4_000_000
#: seed: numpy's generators take any non-negative int; int64 keeps it in every file format.
MAX_SEED = 2**63 - 1
#: runs of one sweep (grid points x seeds): its rows are planned in memory (~500 bytes
#: each; 10^7 rows took 5 GB before the first ran), and 10^6 runs of a one-second scenario
#: are already 12 days of one core.
MAX_SWEEP_RUNS = 1_000_000
#: characters of name (it names files), and of start/goal.text (glyph outlines per letter).
MAX_NAME = 128
MAX_WORD = 256
#: characters of any other string (description, links, mocap_host).
MAX_TEXT = 4096
#: items of any list not bounded above (robots.count bounds the per-robot lists).
MAX_ITEMS = MAX_ROBOTS
