"""Logarithm and exponential that a compiler can vectorise, for the compiled H(u) kernel.

The library ``log`` and ``exp`` are opaque calls to LLVM's loop vectoriser (numba has no vector
maths library here), so a loop that calls them runs one element at a time. These are
branch-free and table-free (no gathers): bit manipulation, one comparison, and a polynomial.

* :func:`log_pos` (x a positive normal double): x = 2^e m with m in [sqrt(1/2), sqrt(2)) from
  the bits; m is scaled by 2^(1/3), 1 or 2^(-1/3) (two comparisons) so that f = m r - 1 lies
  in [2^(-1/6) - 1, 2^(1/6) - 1]; then log(1 + f) = f - f^2/2 + f^3 P(f), P of degree 9,
  and log x = e ln 2 - log r + log(1 + f) (exactly 0 at x = 1).  No division.
* :func:`exp_neg` (x <= 0): x = k ln 2 + r with |r| <= ln(2)/2, e^r = 1 + r + r^2/2 +
  r^3 Q(r), Q of degree 8, times 2^k from the bits; 0 below -708.39 (where e^x is below
  the smallest normal double).

P and Q interpolate the remainder at Chebyshev nodes (``tools/fit_fast_log.py``, 150-digit
decimal arithmetic): their own error is below 1.1e-16 (log) and 2.6e-17 (exp); with the
rounding of the double evaluation the measured error is below 1e-15 x max(1, |log x|) for the
logarithm and 1e-15 relative for the exponential (``tests/active/test_fastmath.py`` against
``math.log`` / ``math.exp`` over the whole double range).
"""

from __future__ import annotations

import math

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

__all__ = ["TINY", "fast_log", "fast_exp", "log_pos", "exp_neg"]

TINY = 2.2250738585072014e-308  # smallest normal double

_SQRT_HALF_BITS = 0x3FE6A09E667F3BCD  # bits of sqrt(1/2)
_THIRD_UP = 2.0 ** (1.0 / 3.0)
_THIRD_DOWN = 2.0 ** (-1.0 / 3.0)
_SIXTH_DOWN = 2.0 ** (-1.0 / 6.0)  # sub-interval boundaries of m
_SIXTH_UP = 2.0 ** (1.0 / 6.0)
_LN2 = math.log(2.0)
_LN2_THIRD = math.log(2.0) / 3.0
_INV_LN2 = 1.0 / math.log(2.0)
_LN2_HI = 6.93147180369123816490e-01  # fdlibm: ln 2 = hi + lo, hi with 11 trailing zero bits
_LN2_LO = 1.90821492927058770002e-10
_EXP_MIN = -708.39  # e^x < smallest normal double below this

# log(1 + f) = f - f^2/2 + f^3 P(f), f in [2^(-1/6) - 1, 2^(1/6) - 1]
_P0 = 0.33333333333338605
_P1 = -0.24999999999707778
_P2 = 0.19999999979921487
_P3 = -0.16666667005048103
_P4 = 0.14285726682880903
_P5 = -0.12499898385695321
_P6 = 0.11108399737489837
_P7 = -0.10010545535968648
_P8 = 0.09335163100341994
_P9 = -0.08062987741507628
# e^r = 1 + r + r^2/2 + r^3 Q(r), |r| <= ln(2)/2
_Q0 = 0.16666666666666666
_Q1 = 0.041666666666651364
_Q2 = 0.008333333333332157
_Q3 = 0.0013888888905871347
_Q4 = 0.0001984126985433077
_Q5 = 2.4801536409064087e-05
_Q6 = 2.7557280082684685e-06
_Q7 = 2.761379555451986e-07
_Q8 = 2.509554598170022e-08


@intrinsic
def _f64_bits(typingctx, x):
    """The bits of a double as an int64 (a register move, vectorisable)."""
    sig = types.int64(types.float64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.IntType(64))

    return sig, codegen


@intrinsic
def _bits_f64(typingctx, x):
    """The double with these bits."""
    sig = types.float64(types.int64)

    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], ir.DoubleType())

    return sig, codegen


@njit(inline="always", fastmath={"contract"})
def log_pos(x):
    """log(x) for a positive normal double x (see module doc); inlined into loops."""
    bits = _f64_bits(x)
    t = (bits - _SQRT_HALF_BITS) >> 52  # exponent e with m = x / 2^e in [sqrt(1/2), sqrt(2))
    m = _bits_f64(bits - (t << 52))
    low = m < _SIXTH_DOWN
    high = m >= _SIXTH_UP
    r = _THIRD_UP if low else (_THIRD_DOWN if high else 1.0)
    lr = -_LN2_THIRD if low else (_LN2_THIRD if high else 0.0)  # -log r
    f = m * r - 1.0  # one rounding (fused multiply-add); exact for r = 1
    p = _P9
    p = p * f + _P8
    p = p * f + _P7
    p = p * f + _P6
    p = p * f + _P5
    p = p * f + _P4
    p = p * f + _P3
    p = p * f + _P2
    p = p * f + _P1
    p = p * f + _P0
    f2 = f * f
    return np.float64(t) * _LN2 + (lr + (f + f2 * (p * f - 0.5)))


@njit(inline="always", fastmath={"contract"})
def exp_neg(x):
    """e^x for x <= 0 (0 below -708.39; see module doc); inlined into loops."""
    xc = max(x, _EXP_MIN)
    k = np.rint(xc * _INV_LN2)
    r = (xc - k * _LN2_HI) - k * _LN2_LO
    q = _Q8
    q = q * r + _Q7
    q = q * r + _Q6
    q = q * r + _Q5
    q = q * r + _Q4
    q = q * r + _Q3
    q = q * r + _Q2
    q = q * r + _Q1
    q = q * r + _Q0
    er = 1.0 + (r + r * r * (0.5 + r * q))
    scale = _bits_f64((np.int64(k) + 1023) << 52)
    return er * scale if x >= _EXP_MIN else 0.0


@njit(cache=True, fastmath={"contract"})
def _log_array(x, out):
    for i in range(x.shape[0]):
        out[i] = log_pos(x[i])


@njit(cache=True, fastmath={"contract"})
def _exp_array(x, out):
    for i in range(x.shape[0]):
        out[i] = exp_neg(x[i])


def fast_log(x) -> np.ndarray:
    """:func:`log_pos` over an array of finite numbers >= the smallest normal double."""
    x = np.ascontiguousarray(x, dtype=np.float64).ravel()
    if not np.all(np.isfinite(x)) or np.any(~(x >= TINY)):
        raise ValueError("fast_log needs finite numbers >= the smallest normal double")
    out = np.empty_like(x)
    _log_array(x, out)
    return out


def fast_exp(x) -> np.ndarray:
    """:func:`exp_neg` over an array of finite numbers <= 0."""
    x = np.ascontiguousarray(x, dtype=np.float64).ravel()
    if not np.all(np.isfinite(x)) or np.any(x > 0):
        raise ValueError("fast_exp needs finite numbers <= 0")
    out = np.empty_like(x)
    _exp_array(x, out)
    return out
