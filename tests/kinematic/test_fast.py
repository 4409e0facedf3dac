"""The fused kernel (kinematic.fast.run_steps) agrees with the plain path (KinematicEnsemble +
EnsemblePolicy, command by command).

* noise-free: the same trajectories to 1e-9 relative (the kernel's own sincos and the
  order of the mean's additions are the only differences);
* noisy: its own random stream, so the same statistics: means and variances of the final
  positions over many seeds agree within sampling error;
* its stream: same seed -> same bits, whatever the threads, the batch or the chunking.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest

from assembly_sim.control.ensemble import EnsemblePolicy
from assembly_sim.core.commands import Translate, Turn
from assembly_sim.core.contracts import Observation
from assembly_sim.kinematic.ensemble import KinematicEnsemble, OdometryNoise
from assembly_sim.kinematic.fast import run_steps, seed_key
from assembly_sim.kinematic.fast.floor import normals
from assembly_sim.kinematic.fast.numerics import log32, sincos


def plain_run(x, y, th, eps, belief, gx, gy, steps, *, alphas=(0, 0, 0, 0), rng=None,
              record=(), **policy):
    """Run the plain path command by command: Turn, then the policy's Translate(u)."""
    plant = KinematicEnsemble(x, y, th, eps, OdometryNoise(*alphas), rng)
    pol = EnsemblePolicy(belief, **policy)
    us, rec = [], {}

    def metrics():
        dx, dy = plant.x - gx, plant.y - gy
        r2 = dx * dx + dy * dy
        return np.hypot(dx, dy).mean(), r2.mean(), (r2 / (2.0 * eps)).mean()

    if 0 in record:
        rec[0] = metrics()
    for k in range(1, steps + 1):
        plant.execute(Turn(pol.turn))
        u = pol.translation(Observation(plant.x, plant.y, plant.theta, gx, gy))
        plant.execute(Translate(float(u)))
        us.append(float(u))
        if k in record:
            rec[k] = metrics()
    return plant, np.array(us), rec


def scene(n, seed=0, delta=0.5):
    rng = np.random.default_rng(seed)
    x, y = rng.uniform(0, 400, n), rng.uniform(0, 240, n)
    th = rng.uniform(-math.pi, math.pi, n)
    gx, gy = rng.uniform(100, 300, n), rng.uniform(60, 180, n)
    eps = np.linspace(1 - delta, 1 + delta, n)
    return x, y, th, eps, gx, gy


def rel(a, b):
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / max(1.0, np.max(np.abs(b))))


POLICIES = {
    "inverse_eps_saturated": dict(saturation=20.0),
    "uniform_unsaturated": dict(inverse_epsilon=False),
    "unidirectional": dict(saturation=20.0, unidirectional=True),
    "dispersion": dict(saturation=5.0, dispersion=True),
    "turn_1rad_wrong_belief": dict(turn=1.0, saturation=20.0),
}


@pytest.mark.parametrize("name", sorted(POLICIES))
def test_noise_free_runs_match_the_plain_path(name):
    kw = POLICIES[name]
    n, steps = 300, 400  # 300 robots: two blocks, the second one partial
    x, y, th, eps, gx, gy = scene(n)
    belief = eps * 1.1 if name == "turn_1rad_wrong_belief" else eps
    record = (0, 1, 17, 200, 400)
    plant, us, rec = plain_run(x, y, th, eps, belief, gx, gy, steps, record=record, **kw)
    fast = run_steps(x, y, th, eps, belief, gx, gy, steps, record_steps=record, **kw)
    assert np.ptp(us) > 1.0  # the run did move: not an agreement between two still ensembles
    for got, want in ((fast.x, plant.x), (fast.y, plant.y), (fast.theta, plant.theta),
                      (fast.u, us)):
        assert rel(got, want) < 1e-9
    want = np.array([rec[k] for k in record])
    got = np.stack([fast.mean_distance, fast.mean_squared_distance, fast.lyapunov], axis=1)
    assert rel(got, want) < 1e-9
    assert list(fast.error_step) == list(record)


def test_noise_free_headings_are_bit_identical():
    # Noise-free, theta += eps phi is the same float operation on both paths.
    x, y, th, eps, gx, gy = scene(50)
    plant, _, _ = plain_run(x, y, th, eps, eps, gx, gy, 100, saturation=20.0)
    fast = run_steps(x, y, th, eps, eps, gx, gy, 100, saturation=20.0)
    assert np.array_equal(fast.theta, plant.theta)


#: Each alpha alone, then all: small enough that the headings stay far from uniform, or the
#: spread would not see how much noise there was (alpha2 scales with u^2, u up to 20).
NOISE_CASES = {
    "alpha1": (0.01, 0.0, 0.0, 0.0),
    "alpha2": (0.0, 2e-4, 0.0, 0.0),
    "alpha3": (0.0, 0.0, 0.02, 0.0),
    "alpha4": (0.0, 0.0, 0.0, 0.02),
    "all": (0.005, 1e-4, 0.01, 0.01),
}


def spread_samples(alphas, runs, n=12, steps=25):
    """Final positions (runs, 2, n) of both paths and their noise-free final positions."""
    x, y, th, eps, gx, gy = scene(n, seed=7, delta=0.3)
    kw = dict(saturation=20.0)
    plain = np.empty((runs, 2, n))
    for s in range(runs):
        plant, _, _ = plain_run(x, y, th, eps, eps, gx, gy, steps, alphas=alphas,
                                rng=np.random.default_rng(s), **kw)
        plain[s] = plant.x, plant.y
    b = (runs, n)
    fast = run_steps(np.broadcast_to(x, b), np.broadcast_to(y, b), np.broadcast_to(th, b),
                     eps, eps, gx, gy, steps, alphas=alphas, seed=list(range(runs)), **kw)
    still = run_steps(x, y, th, eps, eps, gx, gy, steps, **kw)
    return plain, np.stack([fast.x, fast.y], axis=1), np.stack([still.x, still.y])


def z_scores(a, b):
    """z of the difference of the means and of the log-variances of samples a and b (axis 0)."""
    na, nb = len(a), len(b)
    ma, mb, va, vb = a.mean(0), b.mean(0), a.var(0, ddof=1), b.var(0, ddof=1)
    z_mean = (ma - mb) / np.sqrt(va / na + vb / nb)
    ka, kb = ((a - ma) ** 4).mean(0) / va**2, ((b - mb) ** 4).mean(0) / vb**2
    return z_mean, np.log(va / vb) / np.sqrt((ka - 1) / na + (kb - 1) / nb)


@pytest.mark.parametrize("case", sorted(NOISE_CASES))
def test_noisy_statistics_match_the_plain_path(case):
    # Each alpha alone, so a term on the wrong stage or with the wrong std shows up. Checked
    # by mutation: 1.25 x any one alpha on the fast path moves the spread's mean by 5.7 to
    # 10 sigma, 0.8 x by 3.5 to 11 sigma.
    plain, fast, still = spread_samples(NOISE_CASES[case], runs=500)
    # the final-position spread of a run: mean squared distance from the noise-free end
    spread = lambda p: ((p - still) ** 2).sum(1).mean(1)  # noqa: E731
    z_mean, z_var = z_scores(spread(plain), spread(fast))
    assert abs(z_mean) < 4.5 and abs(z_var) < 4.5
    # per robot and coordinate: 24 means and variances (4.5 sigma: false alarms < 2e-4)
    z_mean, z_var = z_scores(plain, fast)
    assert np.max(np.abs(z_mean)) < 4.5 and np.max(np.abs(z_var)) < 4.5
    assert np.median(spread(fast)) > 0.1  # the noise moved the robots: there is a spread


def test_normals_are_standard_and_independent():
    z = normals(seed_key(3), 5, 400_000).astype(np.float64)  # 2.4e6 draws
    flat = z.ravel()
    m, v = flat.mean(), flat.var()
    assert abs(m) < 5 / math.sqrt(flat.size)
    assert abs(v - 1) < 5 * math.sqrt(2 / flat.size)
    assert abs(((flat - m) ** 3).mean() / v**1.5) < 5 * math.sqrt(6 / flat.size)
    assert abs(((flat - m) ** 4).mean() / v**2 - 3) < 5 * math.sqrt(24 / flat.size)
    assert np.abs(flat).max() < 7.0
    # Kolmogorov-Smirnov against the normal CDF (critical value 1.95/sqrt(N) at 0.1 %)
    s = np.sort(flat[::4])
    cdf = 0.5 * (1 + np.vectorize(math.erf)(s / math.sqrt(2)))
    ks = np.max(np.abs(cdf - np.arange(1, s.size + 1) / s.size))
    assert ks < 1.95 / math.sqrt(s.size)
    # no correlation between the two members of a pair, between pairs, robots or steps
    other = normals(seed_key(3), 6, 400_000).astype(np.float64)
    for a, b in ((z[0], z[1]), (z[0], z[2]), (z[1], z[3]), (z[0, :-1], z[0, 1:]),
                 (z[0], other[0])):
        assert abs(np.corrcoef(a, b)[0, 1]) < 5 / math.sqrt(a.size)
    # the squared radius of a pair is exponential with mean 2
    r2 = z[0] ** 2 + z[1] ** 2
    assert abs(np.mean(r2 > 2 * math.log(10)) - 0.1) < 5 * math.sqrt(0.09 / r2.size)


def _noisy(n=5000, steps=12, **kw):
    x, y, th, eps, gx, gy = scene(n, seed=1)
    return run_steps(x, y, th, eps, eps, gx, gy, steps, saturation=20.0,
                     alphas=(1e-3, 2e-3, 3e-3, 4e-3), seed=11, record_steps=(0, 5, steps),
                     pose_steps=(0, 6), **kw)


def _same(a, b):
    for field in ("x", "y", "theta", "u", "mean_distance", "lyapunov", "pose_x", "pose_theta"):
        assert np.array_equal(getattr(a, field), getattr(b, field)), field


def test_threads_do_not_change_bits():
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs 2 numba threads")
    one = _noisy(threads=1)  # the serial driver
    two = _noisy(threads=2, wide_min=1000)  # the wide driver, blocks on both threads
    _same(one, two)
    x, y, th, eps, gx, gy = scene(40, seed=2)
    b = (6, 40)
    args = (np.broadcast_to(x, b), np.broadcast_to(y, b), np.broadcast_to(th, b), eps, eps,
            gx, gy, 30)
    kw = dict(alphas=[1e-2] * 4, seed=list(range(6)), record_steps=(0, 30))
    _same(run_steps(*args, threads=1, **kw), run_steps(*args, threads=2, **kw))


def test_a_batch_row_is_the_run_alone():
    x, y, th, eps, gx, gy = scene(70, seed=3)
    eps_rows = np.stack([eps, eps[::-1], np.ones(70)])
    alphas = np.array([[1e-3] * 4, [0.0, 1e-2, 0.0, 1e-2], [0.0] * 4])
    seeds = [5, 9, 5]
    b = (3, 70)
    batch = run_steps(np.broadcast_to(x, b), np.broadcast_to(y, b), np.broadcast_to(th, b),
                      eps_rows, eps_rows, gx, gy, 40, saturation=20.0, alphas=alphas,
                      seed=seeds, record_steps=range(0, 41, 10), pose_steps=(20,))
    for r in range(3):
        alone = run_steps(x, y, th, eps_rows[r], eps_rows[r], gx, gy, 40, saturation=20.0,
                          alphas=alphas[r], seed=seeds[r], record_steps=range(0, 41, 10),
                          pose_steps=(20,))
        for field in ("x", "theta", "u", "mean_squared_distance", "pose_y"):
            assert np.array_equal(getattr(batch, field)[r], getattr(alone, field)), field
    assert not np.array_equal(batch.x[0], batch.x[1])


def test_two_calls_give_the_bits_of_one():
    whole = _noisy(n=300, steps=12)
    x, y, th, eps, gx, gy = scene(300, seed=1)
    kw = dict(saturation=20.0, alphas=(1e-3, 2e-3, 3e-3, 4e-3), seed=11)
    a = run_steps(x, y, th, eps, eps, gx, gy, 5, record_steps=(0, 5), **kw)
    b = run_steps(a.x, a.y, a.theta, eps, eps, gx, gy, 7, first_step=5, record_steps=(5, 12),
                  **kw)
    assert np.array_equal(b.x, whole.x) and np.array_equal(b.theta, whole.theta)
    assert np.array_equal(np.concatenate([a.u, b.u]), whole.u)
    assert np.array_equal(b.mean_distance, whole.mean_distance[1:])


def test_the_seed_decides_the_bits():
    a, b, c = _noisy(n=200), _noisy(n=200), _noisy(n=200, steps=12)
    _same(a, b)
    x, y, th, eps, gx, gy = scene(200, seed=1)
    other = run_steps(x, y, th, eps, eps, gx, gy, 12, saturation=20.0,
                      alphas=(1e-3, 2e-3, 3e-3, 4e-3), seed=12)
    assert not np.array_equal(other.x, c.x)


def test_inputs_are_not_modified_and_zero_steps_is_identity():
    x, y, th, eps, gx, gy = scene(20)
    copies = [a.copy() for a in (x, y, th)]
    r = run_steps(x, y, th, eps, eps, gx, gy, 0, alphas=[1e-2] * 4, record_steps=(0,))
    assert all(np.array_equal(a, b) for a, b in zip((x, y, th), copies, strict=True))
    assert np.array_equal(r.x, x) and r.u.shape == (0,)
    run_steps(x, y, th, eps, eps, gx, gy, 5, alphas=[1e-2] * 4)
    assert all(np.array_equal(a, b) for a, b in zip((x, y, th), copies, strict=True))


def test_bad_arguments_are_refused():
    x, y, th, eps, gx, gy = scene(10)
    b = (2, 10)
    with pytest.raises(ValueError, match="B seeds"):
        run_steps(np.broadcast_to(x, b), np.broadcast_to(y, b), np.broadcast_to(th, b), eps,
                  eps, gx, gy, 3, seed=1)
    with pytest.raises(ValueError, match="record_steps"):
        run_steps(x, y, th, eps, eps, gx, gy, 3, record_steps=(4,))
    with pytest.raises(ValueError, match="goal_x"):
        run_steps(x, y, th, eps, eps, gx[:5], gy, 3)


@numba.njit
def _sincos_many(t):
    s, c = np.empty_like(t), np.empty_like(t)
    for i in range(t.size):
        s[i], c[i] = sincos(t[i])
    return s, c


@numba.njit
def _log_many(u):
    out = np.empty_like(u)
    for i in range(u.size):
        out[i] = log32(u[i])
    return out


def test_sincos_and_log_are_accurate():
    t = np.concatenate([np.random.default_rng(0).uniform(-2e4, 2e4, 200_000),
                        np.linspace(-10, 10, 10_001)])
    s, c = _sincos_many(t)
    # within 2 ulp of 1 of libm on |t| <= 2e4 rad (10^4 steps of pi/2 at eps 1.5)
    assert np.max(np.abs(s - np.sin(t))) < 4.5e-16
    assert np.max(np.abs(c - np.cos(t))) < 4.5e-16
    u = np.random.default_rng(1).uniform(1e-10, 1, 100_000).astype(np.float32)
    assert np.max(np.abs(_log_many(u) / np.log(u.astype(np.float64)) - 1)) < 2e-7


def test_inplace_advances_the_given_arrays_to_the_same_bits():
    x, y, th, eps, gx, gy = scene(300, seed=4)
    kw = dict(saturation=20.0, alphas=[1e-3] * 4, seed=2)
    copied = run_steps(x, y, th, eps, eps, gx, gy, 9, **kw)
    inplace = run_steps(x, y, th, eps, eps, gx, gy, 9, inplace=True, **kw)
    assert np.array_equal(x, copied.x) and np.array_equal(th, copied.theta)
    assert np.shares_memory(inplace.x, x)
    with pytest.raises(ValueError, match="inplace"):
        run_steps(x[::2], y[::2], th[::2], eps[::2], eps[::2], gx[::2], gy[::2], 1,
                  inplace=True)


def test_the_stream_is_pinned():
    # The bits of a seed are part of the results' definition (goldens, reruns): this
    # fails if the generator, the key derivation or the order of operations changes.
    # No libm, no fastmath (explicit fma only): the same bits on any IEEE CPU.
    assert int(seed_key(0)) == 7544526304723863510
    z = normals(seed_key(0), 1, 3)[:, 1].astype(np.float64)
    assert z.tolist() == [1.1488169431686401, -0.44938138127326965, -0.015405724756419659,
                          -1.2865544557571411, -1.4072012901306152, 0.31974321603775024]
    x, y, th, eps, gx, gy = scene(20)
    r = run_steps(x, y, th, eps, eps, gx, gy, 30, saturation=20.0,
                  alphas=(1e-3, 2e-3, 3e-3, 4e-3), seed=5)
    assert (float(r.x[7]), float(r.theta[19])) == (262.01381279221795, 79.01833809154161)


def test_a_signal_during_the_kernel_call_is_not_lost(monkeypatch) -> None:
    """numba's compiler calls back into Python (llvmlite's object cache), where the
    exception a SIGINT handler raises is printed and dropped; the kernel call holds the
    signal until it returns, so the interrupt still ends the run."""
    import ctypes
    import signal

    from assembly_sim.kinematic.fast import kernel

    @ctypes.CFUNCTYPE(None)
    def callback() -> None:  # a C library calling back into Python, as llvmlite does
        signal.raise_signal(signal.SIGINT)
        sum(range(1000))  # Python runs the handler here, inside the callback

    def compiling_kernel(*args) -> None:
        callback()

    monkeypatch.setattr(kernel, "run_one", compiling_kernel)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        with pytest.raises(KeyboardInterrupt):
            run_steps(np.zeros(3), np.zeros(3), np.zeros(3), np.ones(3), np.ones(3),
                      np.ones(3), np.ones(3), 5, threads=1)
    finally:
        signal.signal(signal.SIGINT, previous)


def test_numba_is_imported_with_signals_held(monkeypatch) -> None:
    """A signal handled inside an extension module's import comes back as an ImportError
    (seen: 'numba._devicearray failed to import', exit 70 instead of 130), so the kernel's
    import runs with SIGINT held like the call."""
    import signal

    from assembly_sim.kinematic.fast import api

    seen = []
    monkeypatch.setattr(api, "_skip_blas_probe",
                        lambda: seen.append(signal.getsignal(signal.SIGINT)))
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        run_steps(np.zeros(3), np.zeros(3), np.zeros(3), np.ones(3), np.ones(3), np.ones(3),
                  np.ones(3), 2, threads=1)
    finally:
        signal.signal(signal.SIGINT, previous)
    assert seen and seen[0] is not signal.default_int_handler
