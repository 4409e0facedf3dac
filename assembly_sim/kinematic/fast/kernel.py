"""The fused kinematic kernel: many control steps of ``ApplyControlLaw`` in one call.

One control step is Turn(phi) then Translate(u), u = clip(-mean(w (dx cos th + dy sin th))),
executed with the odometry noise of eq. 3.2 exactly as ``KinematicEnsemble`` does. The
mean is the only coupling between robots, so each step is ONE pass over the robots that
finishes step k (translate, record) and starts step k + 1 (turn, feedback terms); u of
step k + 1 is then a scalar computed between passes.

Determinism: robots are cut into fixed blocks of ``BLOCK``; every block's partial sums are
added in block order, and every noise draw is a hash of (stream, step, robot, draw). The
threads only decide which block is computed where, never the bits.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .numerics import draw_key, pair_direction, pair_radius, sincos, step_key

__all__ = ["BLOCK", "run_batch", "run_one", "run_wide"]

#: Robots per block. Part of the result's definition (the order of the mean's additions).
BLOCK = 256
#: Blocks per parallel task of the wide driver (one scratch allocation per task).
TASK_BLOCKS = 16


@njit(cache=True, inline="always", error_model="numpy")
def _sum8(a, m):
    """Sum of a[:m] in a fixed order: 8 interleaved partial sums, then a fixed tree."""
    m8 = (m + 7) // 8 * 8
    for i in range(m, m8):
        a[i] = 0.0
    s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = 0.0
    for i in range(0, m8, 8):
        s0 += a[i]
        s1 += a[i + 1]
        s2 += a[i + 2]
        s3 += a[i + 3]
        s4 += a[i + 4]
        s5 += a[i + 5]
        s6 += a[i + 6]
        s7 += a[i + 7]
    return ((s0 + s1) + (s2 + s3)) + ((s4 + s5) + (s6 + s7))


@njit(cache=True, error_model="numpy")
def _draw(g0, m, k_tr, k_turn, z, hb, rb):
    """The block's noise: rows 0, 1 for the turn of step k + 1, rows 2..4 for step k.

    Row 0 turn rotation, 1 turn translation leak, 2 and 4 the translation's rotation
    leaks, 3 its translation (row 5 is drawn and unused). Three short loops (hashes,
    radii, directions) instead of one long one: LLVM interleaves them better. No fastmath
    anywhere (not even FMA contraction): every operation is a correctly rounded IEEE one,
    so the bits do not depend on the CPU, its vector width or libm.
    """
    for i in range(m):
        g = g0 + i
        hb[i] = draw_key(k_turn, g, 0)
        hb[BLOCK + i] = draw_key(k_tr, g, 1)
        hb[2 * BLOCK + i] = draw_key(k_tr, g, 2)
    for j in range(3):
        for i in range(j * BLOCK, j * BLOCK + m):
            rb[i] = pair_radius(hb[i])
    for j in range(3):
        za, zb = z[2 * j], z[2 * j + 1]
        for i in range(m):
            c, s = pair_direction(hb[j * BLOCK + i])
            r = rb[j * BLOCK + i]
            za[i] = r * c
            zb[i] = r * s


@njit(cache=True, error_model="numpy")
def _translate(x, y, th, eps, u, s2, s3, z2, z3, z4):
    """Translate(u): rotation leak, noisy advance, rotation leak (KinematicEnsemble)."""
    for i in range(x.size):
        e = eps[i]
        t = th[i] - e * (s2 * np.float64(z2[i]))
        sn, cs = sincos(t)
        step = e * (u - s3 * np.float64(z3[i]))
        x[i] = x[i] + step * cs
        y[i] = y[i] + step * sn
        th[i] = t - e * (s2 * np.float64(z4[i]))


@njit(cache=True, error_model="numpy")
def _metrics(x, y, eps, gx, gy, dist, sq, lv):
    """Per-robot distance, squared distance and Lyapunov term (eq. 2.11)."""
    for i in range(x.size):
        dx = x[i] - gx[i]
        dy = y[i] - gy[i]
        r2 = dx * dx + dy * dy
        dist[i] = math.sqrt(r2)
        sq[i] = r2
        lv[i] = r2 / (2.0 * eps[i])


@njit(cache=True, error_model="numpy")
def _turn(x, y, th, eps, w, gx, gy, phi, s1, s4, z0, z1, rad):
    """Turn(phi) with its translation leak, then each robot's feedback term."""
    for i in range(x.size):
        e = eps[i]
        t = th[i] + e * (phi - s1 * np.float64(z0[i]))
        sn, cs = sincos(t)
        step = e * -(s4 * np.float64(z1[i]))
        xi = x[i] + step * cs
        yi = y[i] + step * sn
        rad[i] = ((xi - gx[i]) * cs + (yi - gy[i]) * sn) * w[i]
        x[i] = xi
        y[i] = yi
        th[i] = t


@njit(cache=True, error_model="numpy")
def _block(lo, hi, x, y, th, eps, w, gx, gy, u, s1, s2, s3, s4, phi, k_tr, k_turn, noisy,
           rec, pose, px, py, pth, z, hb, rb, rad, dist, sq, lv):
    """Finish one step and start the next for robots lo..hi-1; returns the block's sums.

    Translate(u) with stds s2 (rotation) and s3 (translation), record, then Turn(phi) with
    stds s1 (rotation) and s4 (translation). Zero u and stds make the translate an exact
    no-op (the first pass), zero phi and stds the turn (the last pass). The stages are
    separate loops over the block (it stays in L1) so that each one vectorizes.
    """
    m = hi - lo
    if noisy:
        _draw(lo, m, k_tr, k_turn, z, hb, rb)
    xs, ys, ts = x[lo:hi], y[lo:hi], th[lo:hi]
    es, gxs, gys = eps[lo:hi], gx[lo:hi], gy[lo:hi]
    _translate(xs, ys, ts, es, u, s2, s3, z[2], z[3], z[4])
    d = q = v = 0.0
    if rec:
        _metrics(xs, ys, es, gxs, gys, dist, sq, lv)
        d, q, v = _sum8(dist, m), _sum8(sq, m), _sum8(lv, m)
    if pose >= 0:
        px[pose, lo:hi] = xs
        py[pose, lo:hi] = ys
        pth[pose, lo:hi] = ts
    _turn(xs, ys, ts, es, w[lo:hi], gxs, gys, phi, s1, s4, z[0], z[1], rad)
    return _sum8(rad, m), d, q, v


@njit(cache=True, inline="always", error_model="numpy")
def _ordered_sum(a):
    s = 0.0
    for v in a:
        s += v
    return s


@njit(cache=True, inline="always", error_model="numpy")
def _stage_stds(p, steps, u, phi, alphas):
    """(u, s1, s2, s3, s4, phi) of pass p: translate u, turn phi; no-ops at the ends."""
    tu = 0.0 if p == 0 else u
    tp = 0.0 if p == steps else phi
    s1 = math.sqrt(alphas[0]) * abs(tp)
    s2 = math.sqrt(alphas[1]) * abs(tu)
    s3 = math.sqrt(alphas[2]) * abs(tu)
    s4 = math.sqrt(alphas[3]) * abs(tp)
    return tu, s1, s2, s3, s4, tp


@njit(cache=True, inline="always", error_model="numpy")
def _command(f, sign, saturation, low):
    """u = clip(-(sign F), low, saturation), as ``drive_distance`` (NaN stays NaN)."""
    u = -(-f if sign < 0.0 else f)
    if u < low:
        u = low
    if u > saturation:
        u = saturation
    return u


@njit(cache=True, error_model="numpy")
def run_one(x, y, th, eps, w, gx, gy, key, alphas, phi, saturation, low, sign, first,
            steps, rec_idx, pose_idx, u_out, md, msd, lv, px, py, pth):
    """Advance one ensemble (1-D arrays of n robots) by ``steps`` control steps, serially.

    ``rec_idx[p]`` / ``pose_idx[p]`` (p = 0..steps) is the output row of step first + p
    or -1; ``u_out[p]`` receives the translation of step first + p + 1.
    """
    n = x.size
    nb = (n + BLOCK - 1) // BLOCK
    rp = np.zeros(nb)
    dp = np.zeros(nb)
    qp = np.zeros(nb)
    vp = np.zeros(nb)
    z = np.zeros((6, BLOCK), np.float32)
    hb = np.zeros(3 * BLOCK, np.uint64)
    rb = np.empty(3 * BLOCK, np.float32)
    rad = np.empty(BLOCK + 8)
    dist = np.empty(BLOCK + 8)
    sq = np.empty(BLOCK + 8)
    lvb = np.empty(BLOCK + 8)
    noisy = alphas[0] > 0 or alphas[1] > 0 or alphas[2] > 0 or alphas[3] > 0
    u = 0.0
    for p in range(steps + 1):
        k = first + p
        k_tr = step_key(key, k)
        k_turn = step_key(key, k + 1)
        tu, s1, s2, s3, s4, tp = _stage_stds(p, steps, u, phi, alphas)
        rec = rec_idx[p] >= 0
        pose = pose_idx[p]
        for b in range(nb):
            lo = b * BLOCK
            hi = min(lo + BLOCK, n)
            rp[b], dp[b], qp[b], vp[b] = _block(
                lo, hi, x, y, th, eps, w, gx, gy, tu, s1, s2, s3, s4, tp, k_tr, k_turn,
                noisy, rec, pose, px, py, pth, z, hb, rb, rad, dist, sq, lvb)
        if rec:
            r = rec_idx[p]
            md[r] = _ordered_sum(dp) / n
            msd[r] = _ordered_sum(qp) / n
            lv[r] = _ordered_sum(vp) / n
        if p < steps:
            u = _command(_ordered_sum(rp) / n, sign, saturation, low)
            u_out[p] = u


@njit(cache=True, parallel=True, error_model="numpy")
def run_wide(x, y, th, eps, w, gx, gy, key, alphas, phi, saturation, low, sign, first,
             steps, rec_idx, pose_idx, u_out, md, msd, lv, px, py, pth):
    """``run_one`` with each pass's blocks spread over threads: same bits, for large n."""
    n = x.size
    nb = (n + BLOCK - 1) // BLOCK
    ntask = (nb + TASK_BLOCKS - 1) // TASK_BLOCKS
    rp = np.zeros(nb)
    dp = np.zeros(nb)
    qp = np.zeros(nb)
    vp = np.zeros(nb)
    noisy = alphas[0] > 0 or alphas[1] > 0 or alphas[2] > 0 or alphas[3] > 0
    u = 0.0
    for p in range(steps + 1):
        k = first + p
        k_tr = step_key(key, k)
        k_turn = step_key(key, k + 1)
        tu, s1, s2, s3, s4, tp = _stage_stds(p, steps, u, phi, alphas)
        rec = rec_idx[p] >= 0
        pose = pose_idx[p]
        for t in prange(ntask):
            z = np.zeros((6, BLOCK), np.float32)
            hb = np.zeros(3 * BLOCK, np.uint64)
            rb = np.empty(3 * BLOCK, np.float32)
            rad = np.empty(BLOCK + 8)
            dist = np.empty(BLOCK + 8)
            sq = np.empty(BLOCK + 8)
            lvb = np.empty(BLOCK + 8)
            for b in range(t * TASK_BLOCKS, min((t + 1) * TASK_BLOCKS, nb)):
                lo = b * BLOCK
                hi = min(lo + BLOCK, n)
                rp[b], dp[b], qp[b], vp[b] = _block(
                    lo, hi, x, y, th, eps, w, gx, gy, tu, s1, s2, s3, s4, tp, k_tr, k_turn,
                    noisy, rec, pose, px, py, pth, z, hb, rb, rad, dist, sq, lvb)
        if rec:
            r = rec_idx[p]
            md[r] = _ordered_sum(dp) / n
            msd[r] = _ordered_sum(qp) / n
            lv[r] = _ordered_sum(vp) / n
        if p < steps:
            u = _command(_ordered_sum(rp) / n, sign, saturation, low)
            u_out[p] = u


@njit(cache=True, parallel=True, error_model="numpy")
def run_batch(x, y, th, eps, w, gx, gy, keys, alphas, phi, saturation, low, sign, first,
              steps, rec_idx, pose_idx, u_out, md, msd, lv, px, py, pth):
    """B independent ensembles (rows of (B, n) arrays), one thread per ensemble.

    ``eps``, ``w``, ``gx``, ``gy`` may have 1 row (shared) or B rows; ``keys`` (B,),
    ``alphas`` (B, 4). Row b gives the same bits as ``run_one`` on it alone.
    """
    nbatch = x.shape[0]
    for b in prange(nbatch):
        e = eps[0] if eps.shape[0] == 1 else eps[b]
        ww = w[0] if w.shape[0] == 1 else w[b]
        ggx = gx[0] if gx.shape[0] == 1 else gx[b]
        ggy = gy[0] if gy.shape[0] == 1 else gy[b]
        run_one(x[b], y[b], th[b], e, ww, ggx, ggy, keys[b], alphas[b], phi, saturation, low,
                sign, first, steps, rec_idx, pose_idx, u_out[b], md[b], msd[b], lv[b], px[b],
                py[b], pth[b])
