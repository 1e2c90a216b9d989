"""Coefficients of the polynomial parts of repro.active.fastmath (printed, not imported).

log: log(1 + f) = f - f^2/2 + f^3 P(f) on the reduced range f in [2^(-1/6) - 1, 2^(1/6) - 1]
(see :func:`repro.active.fastmath.log_pos`); exp: e^r = 1 + r + r^2/2 + r^3 Q(r) on
|r| <= ln(2)/2.  P and Q interpolate the remainder at Chebyshev nodes, computed in 150-digit
decimal arithmetic (``decimal``), which is within a small factor of the minimax polynomial of
the same degree; the coefficients are rounded to double.  Run:

    .venv/bin/python tools/fit_fast_log.py
"""

from __future__ import annotations

import math
from decimal import Decimal, getcontext
from fractions import Fraction

getcontext().prec = 150


def _solve(a, b):
    """Gaussian elimination in exact fractions."""
    n = len(b)
    m = [row[:] + [b[i]] for i, row in enumerate(a)]
    for c in range(n):
        p = next(r for r in range(c, n) if m[r][c] != 0)
        m[c], m[p] = m[p], m[c]
        for r in range(n):
            if r != c and m[r][c] != 0:
                f = m[r][c] / m[c][c]
                m[r] = [x - f * y for x, y in zip(m[r], m[c], strict=True)]
    return [m[i][n] / m[i][i] for i in range(n)]


def fit(fn, lo: float, hi: float, degree: int) -> list[float]:
    """Monomial coefficients c_0..c_degree of the interpolant of ``fn`` (Decimal -> Decimal)
    at degree + 1 Chebyshev nodes of [lo, hi]."""
    n = degree + 1
    nodes = [Fraction((lo + hi) / 2) + Fraction((hi - lo) / 2) * Fraction(
        math.cos(math.pi * (k + 0.5) / n)) for k in range(n)]
    vals = [Fraction(fn(Decimal(x.numerator) / Decimal(x.denominator))) for x in nodes]
    a = [[x ** j for j in range(n)] for x in nodes]
    return [float(c) for c in _solve(a, vals)]


def log_rest(f: Decimal) -> Decimal:
    """(log(1 + f) - f + f^2 / 2) / f^3."""
    return ((1 + f).ln() - f + f * f / 2) / (f ** 3)


def exp_rest(r: Decimal) -> Decimal:
    """(e^r - 1 - r - r^2 / 2) / r^3."""
    return (r.exp() - 1 - r - r * r / 2) / (r ** 3)


def max_error(coef, fn_exact, lo, hi, head, n=2001) -> float:
    """Largest |poly - exact| over n points of [lo, hi] (50 digits), for head(x) + x^3 P(x)."""
    worst = 0.0
    for k in range(n):
        x = Decimal(lo + (hi - lo) * k / (n - 1))
        p = Decimal(0)
        for c in reversed(coef):
            p = p * x + Decimal(c)
        worst = max(worst, abs(float(head(x) + x ** 3 * p - fn_exact(x))))
    return worst


def report() -> None:
    lo, hi = 2.0 ** (-1 / 6) - 1.0, 2.0 ** (1 / 6) - 1.0
    for deg in (8, 9, 10):
        c = fit(log_rest, lo, hi, deg)
        err = max_error(c, lambda f: (1 + f).ln(), lo, hi, lambda f: f - f * f / 2)
        print(f"log degree {deg}: max |error| {err:.2e}")
    h = math.log(2.0) / 2
    for deg in (6, 7, 8, 9):
        c = fit(exp_rest, -h, h, deg)
        err = max_error(c, lambda r: r.exp(), -h, h, lambda r: 1 + r + r * r / 2)
        print(f"exp degree {deg}: max |error| {err:.2e}")


if __name__ == "__main__":
    report()
    print("log P (degree 9):", fit(log_rest, 2.0 ** (-1 / 6) - 1.0, 2.0 ** (1 / 6) - 1.0, 9))
    print("exp Q (degree 8):", fit(exp_rest, -math.log(2.0) / 2, math.log(2.0) / 2, 8))
