"""``run_steps``: the fused fast path of the kinematic engine, for the core policy only.

It runs Turn/Translate control steps with fixed goals, feedback (1/eps or uniform),
saturation, unidirectional and dispersion drives and the odometry noise of eq. 3.2.
Anything that must observe every command (obstacles, calibration, moving goals, turning
radius, least squares) stays on the general path.

Its random stream is its own (a counter-based hash keyed by the seed), so its runs are
not bit-identical to the plain path's numpy stream; their statistics are the same, and
noise-free runs agree to ~1e-15 relative (tests/kinematic/test_fast.py asserts 1e-9).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...core.signals import held_signals

__all__ = ["FastRun", "run_steps", "seed_key"]


@dataclass(frozen=True)
class FastRun:
    """What ``run_steps`` returns. Shapes without the leading B for an unbatched call.

    x, y, theta : (B, n) final poses [length units, rad].
    u : (B, steps) the translation of every step (u[..., j] is step first_step + j + 1).
    error_step : (R,) the recorded steps.
    mean_distance, mean_squared_distance, lyapunov : (B, R) at ``error_step``
        (lyapunov is eq. 2.11 with the TRUE eps).
    pose_step : (P,); pose_x, pose_y, pose_theta : (B, P, n) at ``pose_step``.
    """

    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    u: np.ndarray
    error_step: np.ndarray
    mean_distance: np.ndarray
    mean_squared_distance: np.ndarray
    lyapunov: np.ndarray
    pose_step: np.ndarray
    pose_x: np.ndarray
    pose_y: np.ndarray
    pose_theta: np.ndarray


#: SeedSequence spawn key of the fast path's stream: the same scenario seed also seeds the
#: numpy Generator that draws the initial headings, and the two must not share state.
FAST_STREAM = 0x6661_7374  # "fast"


def seed_key(seed: int | Sequence[int]) -> np.uint64:
    """The 64-bit stream key of a seed (an int or a sequence of ints), via SeedSequence.

    A run's key depends on its own seed only, so a run in a batch draws exactly what it
    draws alone.
    """
    ss = np.random.SeedSequence(seed, spawn_key=(FAST_STREAM,))
    return ss.generate_state(1, np.uint64)[0]


def _skip_blas_probe() -> None:
    """Let numba import its array maths without probing scipy's BLAS (before a first call).

    The first call of any numba function imports numba's implementation registries, and
    ``numba.np.arraymath`` then imports ``scipy.linalg`` (0.1-0.15 s and 12 MB here, a
    tenth of a 10^6-robot run's whole process) only to choose the inner product of
    ``np.correlate`` / ``np.convolve``. The kernels use neither; ``np.dot`` in numba
    probes BLAS again itself when it is compiled, so it still finds it. Done once, before
    numba loads its registries; if numba's internals differ, nothing is changed.
    """
    if "numba.np.arraymath" in sys.modules or "scipy.linalg.cython_blas" in sys.modules:
        return
    try:
        import numba.np.linalg as linalg

        probe = linalg.ensure_blas

        def absent() -> None:
            raise ImportError("BLAS probe skipped by assembly_sim.kinematic.fast")

        linalg.ensure_blas = absent
        try:
            import numba.np.arraymath as arraymath
        finally:
            linalg.ensure_blas = probe
        if getattr(arraymath, "ensure_blas", None) is absent:
            arraymath.ensure_blas = probe
    except Exception:  # noqa: BLE001, S110 - another numba: its own import, as always
        pass


def _rows(a, n: int, name: str, batch: int) -> np.ndarray:
    """(n,) or (B, n) -> C-contiguous float64 (1 or B, n), without copying if possible."""
    a = np.asarray(a, dtype=np.float64)
    if a.ndim == 1:
        a = a[None]
    if a.ndim != 2 or a.shape[-1] != n or a.shape[0] not in (1, batch):
        raise ValueError(f"{name} must have shape (n,) or (B, n) with n = {n}, B = {batch}")
    return np.ascontiguousarray(a)


def _index(steps_wanted, first: int, steps: int, name: str) -> tuple[np.ndarray, np.ndarray]:
    want = np.unique(np.asarray(steps_wanted, dtype=np.int64).ravel())
    if want.size and (want[0] < first or want[-1] > first + steps):
        raise ValueError(f"{name} must lie in {first}..{first + steps}")
    idx = np.full(steps + 1, -1, dtype=np.int64)
    idx[want - first] = np.arange(want.size)
    return want, idx


def run_steps(
    x, y, theta, eps, eps_belief, goal_x, goal_y, steps: int, *,
    turn: float = math.pi / 2,
    saturation: float = math.inf,
    inverse_epsilon: bool = True,
    unidirectional: bool = False,
    dispersion: bool = False,
    alphas=(0.0, 0.0, 0.0, 0.0),
    seed: int | Sequence[int] | Sequence[Sequence[int]] = 0,
    first_step: int = 0,
    record_steps=(),
    pose_steps=(),
    threads: int | None = None,
    wide_min: int = 32768,
    inplace: bool = False,
) -> FastRun:
    """Advance n unicycles (or B independent ensembles of n) by ``steps`` control steps.

    Parameters
    ----------
    x, y, theta : (n,) or (B, n) poses after step ``first_step``; copied unless ``inplace``.
    eps : (n,) or (B, n) true wheel scales; eps_belief : the policy's belief of them.
    goal_x, goal_y : (n,) or (B, n) fixed goals.
    steps : control steps to run (a Turn and a Translate each).
    turn, saturation, inverse_epsilon, unidirectional, dispersion : as ``EnsemblePolicy``.
    alphas : (4,) or (B, 4) alpha1..alpha4 of eq. 3.2.
    seed : an int (or an entropy sequence of ints); a batch takes a sequence of B of them,
        one stream per row (rows sharing a seed would be copies of each other).
    first_step : the number of steps already run, so that two calls of 10 steps give the
        bits of one call of 20 (the generator is keyed by the absolute step).
    record_steps, pose_steps : absolute steps (first_step..first_step+steps) at which to
        record the error metrics and the poses.
    threads : numba threads for this call (None: numba's default). Never changes bits.
        1 runs the serial driver only (row by row for a batch): no parallel region and no
        threading layer, so any number of Python threads may call it at once.
    wide_min : from this n up an unbatched run spreads each step over the threads.
    inplace : advance x, y and theta themselves (C-contiguous float64 arrays), which saves
        their copies (24 MB at 10^6 robots); the result's x, y, theta are then views of them.
    """
    steps = int(steps)
    first_step = int(first_step)
    if steps < 0 or first_step < 0:
        raise ValueError("steps and first_step must be >= 0")
    batched = np.ndim(x) == 2
    if inplace:
        for a in (x, y, theta):
            if not (isinstance(a, np.ndarray) and a.dtype == np.float64
                    and a.flags.c_contiguous and a.flags.writeable):
                raise ValueError("inplace needs writeable C-contiguous float64 x, y, theta")
    xs, ys, ths = (np.array(a, dtype=np.float64, ndmin=2, order="C", copy=not inplace)
                   for a in (x, y, theta))
    batch, n = xs.shape
    if n == 0:
        raise ValueError("run_steps needs at least one robot")
    if ys.shape != xs.shape or ths.shape != xs.shape:
        raise ValueError("x, y and theta must have the same shape (n,) or (B, n)")
    eps_r = _rows(eps, n, "eps", batch)
    if inverse_epsilon:
        w = 1.0 / _rows(eps_belief, n, "eps_belief", batch)
    else:
        w = np.ones((1, n))
    gx = _rows(goal_x, n, "goal_x", batch)
    gy = _rows(goal_y, n, "goal_y", batch)
    al = np.array(alphas, dtype=np.float64, ndmin=2)
    if al.shape[-1] != 4 or al.shape[0] not in (1, batch) or np.any(al < 0):
        raise ValueError("alphas must be 4 non-negative numbers, or (B, 4)")
    al = np.ascontiguousarray(np.broadcast_to(al, (batch, 4)))
    seeds: list[Any] | None = ([seed] if not batched else
                               None if np.isscalar(seed) else list(np.atleast_1d(seed)))
    if seeds is None or len(seeds) != batch:
        raise ValueError("a batch of B runs needs B seeds (one stream each)")
    keys = np.array([seed_key(s) for s in seeds], dtype=np.uint64)
    rec_step, rec_idx = _index(record_steps, first_step, steps, "record_steps")
    pose_step, pose_idx = _index(pose_steps, first_step, steps, "pose_steps")
    nrec, npose = rec_step.size, pose_step.size
    u = np.zeros((batch, steps))
    md, msd, lv = (np.full((batch, nrec), np.nan) for _ in range(3))
    px, py, pth = (np.empty((batch, npose, n)) for _ in range(3))
    low = 0.0 if unidirectional else -float(saturation)
    sign = -1.0 if dispersion else 1.0
    common = (float(turn), float(saturation), low, sign, first_step, steps, rec_idx, pose_idx)

    # Signals are held while numba is imported and the kernel runs: a signal handled inside
    # an extension module's import comes back as an ImportError ("numba._devicearray failed
    # to import": exit 70, not 130), and numba's compiler (or its cache loader) calls back
    # into Python, where the exception a handler raises is printed and dropped, so the run
    # would go on. The compiled loop itself never runs Python: the hold delays no interrupt.
    with held_signals():
        _skip_blas_probe()
        from .kernel import run_batch, run_one, run_wide

        if threads == 1:
            for b in range(batch):  # the same bits as run_batch's row b

                def row(a: np.ndarray, b: int = b) -> np.ndarray:
                    return a[0] if a.shape[0] == 1 else a[b]

                run_one(xs[b], ys[b], ths[b], row(eps_r), row(w), row(gx), row(gy), keys[b],
                        al[b], *common, u[b], md[b], msd[b], lv[b], px[b], py[b], pth[b])
        else:
            _threaded(threads, batch, n, wide_min, run_batch, run_one, run_wide,
                      (xs, ys, ths, eps_r, w, gx, gy, keys, al), common,
                      (u, md, msd, lv, px, py, pth))
    return _result(batched, [xs, ys, ths, u, md, msd, lv, px, py, pth], rec_step, pose_step)


def _threaded(threads: int | None, batch: int, n: int, wide_min: int, run_batch: Any,
              run_one: Any, run_wide: Any, inputs: tuple[np.ndarray, ...], common: tuple,
              outputs: tuple[np.ndarray, ...]) -> None:
    """The kernel call with numba's thread count set to ``threads`` for it (None: as is)."""
    import numba

    before = numba.get_num_threads()
    if threads is not None:
        numba.set_num_threads(int(threads))
    try:
        if batch > 1:
            run_batch(*inputs, *common, *outputs)
        else:
            fn = run_wide if (n >= wide_min and numba.get_num_threads() > 1) else run_one
            fn(*(a[0] for a in inputs), *common, *(a[0] for a in outputs))
    finally:
        numba.set_num_threads(before)


def _result(batched: bool, out: list[np.ndarray], rec_step: np.ndarray,
            pose_step: np.ndarray) -> FastRun:
    if not batched:
        out = [a[0] for a in out]
    xs, ys, ths, u, md, msd, lv, px, py, pth = out
    return FastRun(xs, ys, ths, u, rec_step, md, msd, lv, pose_step, px, py, pth)
