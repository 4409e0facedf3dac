"""A discrete scenario on the fast path: the same start, the same records, one kernel call.

The registry's fast entry points for the ``discrete`` engine. A run starts exactly as
``kinematic.engine.build_discrete`` starts it (``discrete_start``: formations, headings
drawn from the run's numpy generator, eps; ``goals_for``), runs ``run_steps`` in chunks
(bit-identical to one call, so progress can be reported), and leaves the history the
plain path's recorder leaves, under the same keys:

* ``error_step``, ``mean_distance``, ``mean_squared_distance``, ``lyapunov`` (E,);
* ``u`` (steps,); ``command_step``, ``command_kind``, ``command_value`` (2 steps,): the
  fast path's commands are Turn(control.turn) then Translate(u) every step, so they are
  written out from ``u``;
* ``pose_step`` (S,), ``x``, ``y``, ``theta``, ``goal_x``, ``goal_y`` (S, n).

Noise comes from the kernel's own stream keyed by the scenario's seed (``api.seed_key``),
not from numpy's: the same seed gives other samples than the plain path, with the same
statistics, and the same bits on every machine and thread count.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ...core.results import Trace
from .api import FastRun, run_steps

if TYPE_CHECKING:
    from ...config.scenario import Scenario

__all__ = ["CHUNK_ROBOT_STEPS", "batch_key", "run_fast", "run_fast_batch", "start_arrays"]

#: Robot-steps per kernel call when progress is reported (~0.2 s at 20 ns each); at most
#: 1000 control steps per call.
CHUNK_ROBOT_STEPS = 10_000_000
_CHUNK_STEPS = 1000


def start_arrays(scenario: Scenario) -> tuple[np.ndarray, ...]:
    """``x, y, theta, eps, goal_x, goal_y`` (n,) as ``build_discrete`` makes them."""
    from ...goals.fixed import goals_for
    from ..engine import discrete_start

    rng = np.random.default_rng(scenario.seed)  # as runtime.loop.Run.reset
    start, theta, eps = discrete_start(scenario, rng)
    goal = goals_for(scenario).at(0, None)
    c = np.ascontiguousarray
    return (c(start[:, 0]), c(start[:, 1]), c(theta, dtype=float), c(eps, dtype=float),
            c(goal[:, 0]), c(goal[:, 1]))


def _policy(scenario: Scenario) -> dict[str, Any]:
    c = scenario.control
    return dict(turn=c.turn, saturation=c.saturation, inverse_epsilon=c.inverse_epsilon,
                unidirectional=c.unidirectional, dispersion=c.dispersion)


def _alphas(scenario: Scenario) -> tuple[float, float, float, float]:
    a = scenario.noise
    return (a.alpha1, a.alpha2, a.alpha3, a.alpha4)


def _commands(turn: float, u: np.ndarray) -> dict[str, np.ndarray]:
    """The commands the fast path sent: Turn(turn), Translate(u[k-1]) at every step k."""
    steps = u.shape[-1]
    value = np.empty(u.shape[:-1] + (2 * steps,))
    value[..., 0::2] = turn
    value[..., 1::2] = u
    return {"command_step": np.repeat(np.arange(1, steps + 1), 2),
            "command_kind": np.tile(np.array([0, 1], dtype=np.int8), steps),
            "command_value": value}


def _trace(scenario: Scenario, fr: FastRun, eps: np.ndarray, gx: np.ndarray,
           gy: np.ndarray) -> Trace:
    samples = len(fr.pose_step)
    history = {
        "error_step": np.asarray(fr.error_step, dtype=int),
        "mean_distance": fr.mean_distance,
        "mean_squared_distance": fr.mean_squared_distance,
        "lyapunov": fr.lyapunov,
        "u": fr.u,
        **_commands(scenario.control.turn, fr.u),
        "pose_step": np.asarray(fr.pose_step, dtype=int),
        "x": fr.pose_x, "y": fr.pose_y, "theta": fr.pose_theta,
        # the goals are fixed: one row repeated per sample (a view, not S copies)
        "goal_x": np.broadcast_to(gx, (samples, gx.size)),
        "goal_y": np.broadcast_to(gy, (samples, gy.size)),
    }
    return Trace(history, fr.x, fr.y, fr.theta, np.stack([gx, gy], axis=-1), eps,
                 scenario.steps)


def _chunks(steps: int, n: int, progress: bool) -> list[tuple[int, int]]:
    """(first_step, steps) pieces of a run: one piece without progress to report."""
    if not progress:
        return [(0, steps)]
    size = int(min(_CHUNK_STEPS, max(1, CHUNK_ROBOT_STEPS // n)))
    return [(first, min(size, steps - first)) for first in range(0, steps, size)]


def _between(wanted: np.ndarray, first: int, count: int) -> np.ndarray:
    """The wanted steps this piece records: (first, first + count], and 0 in the first."""
    low = -1 if first == 0 else first
    return wanted[(wanted > low) & (wanted <= first + count)]


def run_fast(scenario: Scenario, *, error_steps: Sequence[int], pose_steps: Sequence[int],
             progress: Callable[[int], None] | None = None,
             threads: int | None = None) -> Trace:
    """Run an eligible discrete ``scenario`` (``eligibility.blocker`` is None) on the kernel.

    ``error_steps`` / ``pose_steps`` are the steps the run loop records (``sample_steps``;
    0, the last step and every ``record.poses_every``). ``progress`` is called with the
    control step after each piece; ``threads`` as in ``run_steps`` (never changes bits).
    """
    x, y, theta, eps, gx, gy = start_arrays(scenario)
    steps, n = scenario.steps, x.size
    errors, poses = np.asarray(error_steps, dtype=np.int64), np.asarray(pose_steps, np.int64)
    kw = dict(_policy(scenario), alphas=_alphas(scenario), seed=scenario.seed,
              threads=threads, inplace=True)
    pieces: list[FastRun] = []
    for first, count in _chunks(steps, n, progress is not None):
        pieces.append(run_steps(x, y, theta, eps, eps, gx, gy, count, first_step=first,
                                record_steps=_between(errors, first, count),
                                pose_steps=_between(poses, first, count), **kw))
        if progress is not None:
            progress(first + count)
    whole = pieces[0] if len(pieces) == 1 else _joined(pieces)
    return _trace(scenario, whole, eps, gx, gy)


def _joined(pieces: list[FastRun]) -> FastRun:
    """One FastRun of consecutive pieces (the final poses are the last piece's)."""
    last = pieces[-1]

    def cat(field: str) -> np.ndarray:
        return np.concatenate([getattr(p, field) for p in pieces], axis=0)

    return FastRun(last.x, last.y, last.theta, cat("u"), cat("error_step"),
                   cat("mean_distance"), cat("mean_squared_distance"), cat("lyapunov"),
                   cat("pose_step"), cat("pose_x"), cat("pose_y"), cat("pose_theta"))


def batch_key(scenario: Scenario) -> tuple[Any, ...]:
    """Scenarios with equal keys can share one ``run_fast_batch`` call: the same n, steps
    and policy (their seeds, noise, formations and eps may differ)."""
    return (scenario.robots.count, scenario.steps, tuple(sorted(_policy(scenario).items())),
            scenario.record.error_samples, scenario.record.poses_every)


def run_fast_batch(scenarios: Sequence[Scenario], *, error_steps: Sequence[int],
                   pose_steps: Sequence[int], threads: int | None = None) -> list[Trace]:
    """Eligible scenarios with one :func:`batch_key` in one batched kernel call.

    Row b gets its own stream (its seed) and is bit-identical to ``run_fast`` on it alone.
    """
    if len({batch_key(s) for s in scenarios}) != 1:
        raise ValueError("a batch needs scenarios with one batch_key (n, steps, policy, record)")
    first = scenarios[0]
    if len(scenarios) == 1:
        return [run_fast(first, error_steps=error_steps, pose_steps=pose_steps,
                         threads=threads)]
    x, y, theta, eps, gx, gy = (np.stack(rows) for rows in
                                zip(*(start_arrays(s) for s in scenarios), strict=True))
    fr = run_steps(x, y, theta, eps, eps, gx, gy, first.steps, **_policy(first),
                   alphas=np.array([_alphas(s) for s in scenarios]),
                   seed=[s.seed for s in scenarios], record_steps=error_steps,
                   pose_steps=pose_steps, threads=threads, inplace=True)
    traces = []
    for b, s in enumerate(scenarios):
        row = FastRun(fr.x[b], fr.y[b], fr.theta[b], fr.u[b], fr.error_step,
                      fr.mean_distance[b], fr.mean_squared_distance[b], fr.lyapunov[b],
                      fr.pose_step, fr.pose_x[b], fr.pose_y[b], fr.pose_theta[b])
        traces.append(_trace(s, row, eps[b], gx[b], gy[b]))
    return traces
