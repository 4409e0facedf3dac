"""The floor of a noisy kinematic step: its random draws and trig alone, nothing else.

A noisy control step needs, per robot, 5 standard normals (3 Box-Muller pairs, from 3
hashes) and 2 float64 sine/cosine pairs. These kernels do exactly that much work, with
the same functions as the kernel and in the same blocks, and keep a running sum so that
nothing is optimized away. ``normals`` exposes the kernel's draws for tests.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .kernel import BLOCK, _draw
from .numerics import sincos, step_key

__all__ = ["floor_draws", "floor_trig", "normals"]


@njit(cache=True, error_model="numpy")
def normals(key, step, n):
    """(6, n) float32: the kernel's own draws (its ``_draw``) for robots 0..n-1 at ``step``.

    All three pairs are keyed by ``step`` here; in the kernel, rows 0 and 1 (the turn)
    come from the next step's key.
    """
    out = np.empty((6, n), np.float32)
    z = np.zeros((6, BLOCK), np.float32)
    hb = np.zeros(3 * BLOCK, np.uint64)
    rb = np.empty(3 * BLOCK, np.float32)
    k = step_key(key, step)
    for lo in range(0, n, BLOCK):
        m = min(BLOCK, n - lo)
        _draw(lo, m, k, k, z, hb, rb)
        out[:, lo:lo + m] = z[:, :m]
    return out


@njit(cache=True, error_model="numpy")
def floor_draws(n, steps, key):
    """The kernel's draws (its own ``_draw``) for n robots x steps; returns a checksum."""
    z = np.zeros((6, BLOCK), np.float32)
    hb = np.zeros(3 * BLOCK, np.uint64)
    rb = np.empty(3 * BLOCK, np.float32)
    total = 0.0
    for k in range(1, steps + 1):
        k1 = step_key(key, k)
        k2 = step_key(key, k + 1)
        for lo in range(0, n, BLOCK):
            m = min(BLOCK, n - lo)
            _draw(lo, m, k1, k2, z, hb, rb)
            total += z[4, m - 1]
    return total


@njit(cache=True, error_model="numpy")
def _trig_block(th, eps, acc):
    for i in range(th.size):
        s, c = sincos(th[i])
        t = th[i] + eps[i] * c
        s2, c2 = sincos(t)
        th[i] = t + eps[i] * s2
        acc[i] += s + c2


@njit(cache=True, error_model="numpy")
def floor_trig(theta, eps, steps):
    """2 float64 sincos per robot-step on evolving headings; returns a checksum."""
    th = theta.copy()
    acc = np.zeros(th.size)
    n = th.size
    for _ in range(steps):
        for lo in range(0, n, BLOCK):
            hi = min(lo + BLOCK, n)
            _trig_block(th[lo:hi], eps[lo:hi], acc[lo:hi])
    return acc.sum()
