"""Branch-free scalar numerics that numba inlines and LLVM vectorizes.

Three pieces, each a pure function of its arguments so the kernels built on them give the
same bits however the work is split across threads:

* ``mix64`` / ``draw_key``: a counter-based generator. Draw ``j`` of robot ``i`` at control
  step ``k`` of stream ``key`` is ``mix64(step_key(key, k) + (3 i + j) * GOLDEN)``, i.e.
  SplitMix64 (Steele, Lea & Flood 2014) started at a hashed per-step key.
* ``normal_pair``: Box-Muller on one 64-bit hash, in float32 with Cephes polynomials. The
  upper 32 bits give the radius (|z| <= 6.8, the tail cut is at probability 3e-11), the
  lower 32 bits the angle. float32 is enough for a noise sample: its relative error
  (~1e-7) is a millionth of the noise itself.
* ``sincos``: float64 sine and cosine (Cephes minimax on [-pi/4, pi/4], fdlibm's three-part
  pi/2 reduction), within 1-2 ulp of libm while the reduction is exact: k pi/2 with
  k < 2^22 (_PIO2_1 has 31 significant bits), i.e. |x| < 6.5e6 rad
  (``eligibility.MAX_HEADING``). Headings grow by about turn x eps per
  control step, so the runner keeps longer runs on the plain path.

libm calls would not vectorize (numba has no SVML here), which is why trig and log are
written out.
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir  # type: ignore[import-untyped]
from numba import njit, types
from numba.extending import intrinsic

__all__ = ["bits_f32", "draw_key", "f32_bits", "log32", "mix64", "normal_pair", "pair_direction",
           "pair_radius", "sincos", "step_key"]

U64 = np.uint64
GOLDEN = U64(0x9E3779B97F4A7C15)  # SplitMix64's Weyl increment
STEP_GAMMA = U64(0xD1B54A32D192ED03)  # a second odd constant, for the per-step keys
M1 = U64(0xBF58476D1CE4E5B9)
M2 = U64(0x94D049BB133111EB)
S30, S27, S31, S32 = U64(30), U64(27), U64(31), U64(32)
LOW32 = U64(0xFFFFFFFF)
LOW30 = U64(0x3FFFFFFF)


@intrinsic
def f32_bits(typingctx, x):
    """The IEEE bits of a float32 as int32 (a bitcast, not a conversion)."""
    if x != types.float32:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(32))

    return types.int32(types.float32), codegen


@intrinsic
def bits_f32(typingctx, i):
    """The float32 whose IEEE bits are the int32 ``i``."""
    if i != types.int32:
        return None

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.FloatType())

    return types.float32(types.int32), codegen


@intrinsic
def fma(typingctx, a, b, c):
    """a * b + c rounded once (IEEE fusedMultiplyAdd), for float32 or float64 operands.

    Explicit, unlike fastmath contraction: LLVM emits vfmadd where the CPU has it and a
    correctly rounded libm fma elsewhere, so the result is the same on every CPU.
    """
    if not (a == b == c and a in (types.float32, types.float64)):
        return None

    def codegen(context, builder, signature, args):
        ty = context.get_value_type(signature.return_type)
        fn = builder.module.declare_intrinsic("llvm.fma", [ty], ir.FunctionType(ty, [ty] * 3))
        return builder.call(fn, args)

    return a(a, a, a), codegen


@njit(cache=True, inline="always", error_model="numpy")
def mix64(z):
    """SplitMix64's finalizer (Stafford's variant 13): a bijective 64-bit mixer."""
    z = (z ^ (z >> S30)) * M1
    z = (z ^ (z >> S27)) * M2
    return z ^ (z >> S31)


@njit(cache=True, inline="always", error_model="numpy")
def step_key(key, step):
    """The key of control step ``step`` (>= 1) of the stream ``key``."""
    return mix64(key + U64(step) * STEP_GAMMA)


@njit(cache=True, inline="always", error_model="numpy")
def draw_key(skey, robot, j):
    """Hash ``j`` (0..2) of robot ``robot`` at the step keyed ``skey``."""
    return mix64(skey + (U64(3) * U64(robot) + U64(j)) * GOLDEN)


_F = np.float32
_SQRTHF = _F(0.707106781186547524)
_LN2_HI = _F(0.693359375)
_LN2_LO = _F(-2.12194440e-4)
_LP = [_F(c) for c in (7.0376836292e-2, -1.1514610310e-1, 1.1676998740e-1,
                       -1.2420140846e-1, 1.4249322787e-1, -1.6668057665e-1,
                       2.0000714765e-1, -2.4999993993e-1, 3.3333331174e-1)]
LP0, LP1, LP2, LP3, LP4, LP5, LP6, LP7, LP8 = _LP
_HALF = _F(0.5)
_ONE = _F(1.0)
_MINUS2 = _F(-2.0)


@njit(cache=True, inline="always", error_model="numpy")
def log32(x):
    """Natural log of a positive normal float32 (Cephes logf, ~1e-7 relative)."""
    ix = f32_bits(x)
    e = ((ix >> np.int32(23)) & np.int32(0xFF)) - np.int32(126)
    m = bits_f32(np.int32((ix & np.int32(0x007FFFFF)) | np.int32(0x3F000000)))  # [0.5, 1)
    low = m < _SQRTHF
    e = e - np.int32(1) if low else e
    m = (m + m - _ONE) if low else (m - _ONE)
    fe = _F(e)
    z = m * m
    p = fma(LP0, m, LP1)
    p = fma(p, m, LP2)
    p = fma(p, m, LP3)
    p = fma(p, m, LP4)
    p = fma(p, m, LP5)
    p = fma(p, m, LP6)
    p = fma(p, m, LP7)
    p = fma(p, m, LP8)
    y = fma(fe, _LN2_LO, m * z * p)
    y = fma(-_HALF, z, y)
    return fma(fe, _LN2_HI, m + y)


_PIO2_F = _F(1.5707963267948966)
_SC1, _SC2, _SC3 = _F(-1.6666654611e-1), _F(8.3321608736e-3), _F(-1.9515295891e-4)
_CC1, _CC2, _CC3 = _F(4.166664568298827e-2), _F(-1.388731625493765e-3), _F(2.443315711809948e-5)
_INV_2_32 = _F(2.0**-32)
_INV_2_30 = _F(2.0**-30)


@njit(cache=True, inline="always", error_model="numpy")
def pair_radius(h):
    """Box-Muller's radius sqrt(-2 ln u1), u1 from the upper 32 bits of ``h`` (float32)."""
    u1 = (_F(h >> S32) + _HALF) * _INV_2_32  # (0, 1]
    return np.sqrt(_MINUS2 * log32(u1))


@njit(cache=True, inline="always", error_model="numpy")
def pair_direction(h):
    """Box-Muller's (cos A, sin A) for a uniform angle A from the lower 32 bits of ``h``.

    A = q pi/2 + a with q the top two bits of the lower word and a uniform on
    [-pi/4, pi/4): a uniform angle whose sine and cosine need only the short polynomials.
    """
    lo = h & LOW32
    q = np.int32(lo >> S30)
    a = (_F(lo & LOW30) * _INV_2_30 - _HALF) * _PIO2_F
    z = a * a
    s = fma(a * z, fma(fma(_SC3, z, _SC2), z, _SC1), a)
    c = fma(z * z, fma(fma(_CC3, z, _CC2), z, _CC1), fma(-_HALF, z, _ONE))
    odd = (q & np.int32(1)) != np.int32(0)
    first = s if odd else c
    second = c if odd else s
    # rotation by q pi/2: (c, s), (-s, c), (-c, -s), (s, -c)
    neg1 = ((q + np.int32(1)) & np.int32(2)) != np.int32(0)
    neg2 = (q & np.int32(2)) != np.int32(0)
    first = -first if neg1 else first
    second = -second if neg2 else second
    return first, second


@njit(cache=True, inline="always", error_model="numpy")
def normal_pair(h):
    """Two independent standard normals (float32) from one 64-bit hash, by Box-Muller."""
    r = pair_radius(h)
    c, s = pair_direction(h)
    return r * c, r * s


_TWO_OVER_PI = 0.63661977236758134308
_PIO2_1 = 1.57079632673412561417e00  # first 33 bits of pi/2: k * _PIO2_1 is exact
_PIO2_2 = 6.07710050630396597660e-11  # next 33 bits
_PIO2_3 = 2.02226624879595063154e-21  # the rest
_S0, _S1, _S2 = 1.58962301576546568060e-10, -2.50507477628578072866e-8, 2.75573136213857245213e-6
_S3, _S4, _S5 = -1.98412698295895385996e-4, 8.33333333332211858878e-3, -1.66666666666666307295e-1
_C0, _C1, _C2 = -1.13585365213876817300e-11, 2.08757008419747316778e-9, -2.75573141792967388112e-7
_C3, _C4, _C5 = 2.48015872888517045348e-5, -1.38888888888730564116e-3, 4.16666666666665929218e-2


@njit(cache=True, inline="always", error_model="numpy")
def sincos(x):
    """``(sin x, cos x)`` in float64, branch-free (1-2 ulp for |x| < 6.5e6)."""
    k = np.floor(x * _TWO_OVER_PI + 0.5)
    r = ((x - k * _PIO2_1) - k * _PIO2_2) - k * _PIO2_3
    q = np.int64(k) & 3
    z = r * r
    ps = fma(fma(fma(fma(fma(_S0, z, _S1), z, _S2), z, _S3), z, _S4), z, _S5)
    pc = fma(fma(fma(fma(fma(_C0, z, _C1), z, _C2), z, _C3), z, _C4), z, _C5)
    s = fma(r * z, ps, r)
    c = fma(z * z, pc, fma(-0.5, z, 1.0))
    odd = (q & 1) == 1
    sa = c if odd else s
    ca = s if odd else c
    sa = -sa if (q & 2) == 2 else sa
    ca = -ca if ((q + 1) & 2) == 2 else ca
    return sa, ca
