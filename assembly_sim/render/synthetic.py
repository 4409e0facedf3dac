"""A made-up physics run with the shapes of the real one, for tests and the benchmark.

The robots circle, the parts drift towards the middle of the box and turn; nothing is
simulated. It has exactly the summary ``world`` block and history keys that a physics run
carries (see :mod:`assembly_sim.render.frames`), so the renderer can be exercised without
pymunk.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = ["synthetic_physics_run"]

_H = 5.0 / math.sqrt(3.0)
DIAMOND = [[-5.0, 0.0], [0.0, -_H], [5.0, 0.0], [0.0, _H]]


def synthetic_physics_run(
    samples: int = 60, robots: int = 6, *, seed: int = 0
) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """``(summary, history)`` of a fake assembly run with ``samples`` pose samples.

    Box (-40, 0)-(40, 80), robot radius 0.8, three diamond parts with the vertices of
    the thesis' part, one pose sample per control step, three goal phases.
    """
    rng = np.random.default_rng(seed)
    s = np.arange(samples)
    u = s / max(samples - 1, 1)
    phase0 = rng.uniform(0, 2 * np.pi, robots)
    radius = 25.0 - 10.0 * u[:, None]
    angle = phase0[None] + 4 * np.pi * u[:, None]
    x = radius * np.cos(angle)
    y = 40.0 + radius * np.sin(angle)
    theta = angle + np.pi / 2
    part_start = np.array([[-20.0, 60.0, 0.3], [20.0, 60.0, 1.2], [0.0, 15.0, 2.0]])
    part_end = np.array([[-5.0, 42.0, 0.0], [5.0, 42.0, np.pi / 3], [0.0, 34.0, 2 * np.pi / 3]])
    parts = part_start[None] + u[:, None, None] * (part_end - part_start)[None]
    phase = np.minimum((3 * u).astype(int), 2)
    goal_r = np.array([28.0, 18.0, 10.0])[phase]
    goal_a = phase0[None] + np.pi * phase[:, None]
    goal_x = goal_r[:, None] * np.cos(goal_a)
    goal_y = 40.0 + goal_r[:, None] * np.sin(goal_a)
    dist = np.hypot(x - goal_x, y - goal_y).mean(axis=1)
    history = {
        "pose_step": s,
        "x": x,
        "y": y,
        "theta": theta,
        "goal_x": goal_x,
        "goal_y": goal_y,
        "parts": parts,
        "time": s * 0.9,
        "phase": phase,
        "error_step": s,
        "mean_distance": dist,
        "mean_squared_distance": dist**2,
        "lyapunov": dist**2 / 2,
    }
    summary = {
        "scenario": "synthetic_assembly",
        "engine": "physics",
        "seed": seed,
        "robots": robots,
        "steps": int(s[-1]),
        "world": {"box": [-40.0, 0.0, 40.0, 80.0], "robot_radius": 0.8,
                  "part_vertices": DIAMOND},
    }
    return summary, history
