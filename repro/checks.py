"""Argument checks: one clear line naming the argument and its value.

Used at the boundary of the sensors, the filters and the association so that a bad argument
is refused where it enters instead of turning into a silent wrong result further down.
``TypeError`` for the wrong kind of value (a bool where a number is expected: ``True`` is not
1 here; a string; ``None``), ``ValueError`` for a value of the right kind that is out of range
(NaN, infinite, negative, wrong shape). The checks only look: they return the value converted
to the plain type (``float``, ``int``, ``numpy.ndarray`` of float64) and never round or clip.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

#: metres: positions further from the origin than this are refused (the worlds span tens of
#: metres; beyond ~1e150 m squared distances overflow and every sensor reading would be noise)
MAX_COORD = 1e9

__all__ = ["MAX_COORD", "as_array", "as_bool", "as_callable", "as_choice", "as_int",
           "as_points", "as_pose", "as_real", "as_rng", "show"]


def show(v) -> str:
    """``repr(v)`` on one line, cut to 80 characters (for error messages)."""
    s = " ".join(repr(v).split())  # one line, even for a printed array
    return s if len(s) <= 80 else s[:77] + "..."


def _is_bool(v) -> bool:
    return isinstance(v, (bool, np.bool_))


def _range_text(lo, hi, lo_open: bool, hi_open: bool) -> str:
    if lo is not None and hi is not None:
        return f"in {'(' if lo_open else '['}{lo}, {hi}{')' if hi_open else ']'}"
    if lo is not None:
        return f"{'>' if lo_open else '>='} {lo}"
    if hi is not None:
        return f"{'<' if hi_open else '<='} {hi}"
    return ""


def as_real(name: str, v, *, lo=None, hi=None, lo_open: bool = False, hi_open: bool = False,
            finite: bool = True) -> float:
    """``v`` as a float: a real number (not a bool), finite unless ``finite=False``, in range."""
    if isinstance(v, np.ndarray) and v.ndim == 0 and v.dtype.kind in "iuf":
        v = v.item()
    if _is_bool(v) or not isinstance(v, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {show(v)}")
    x = float(v)
    rng = _range_text(lo, hi, lo_open, hi_open)
    bad = math.isnan(x) or (finite and math.isinf(x))
    if lo is not None and not bad:
        bad = x <= lo if lo_open else x < lo
    if hi is not None and not bad:
        bad = x >= hi if hi_open else x > hi
    if bad:
        what = "a finite number" if finite else "a number (not NaN)"
        raise ValueError(f"{name} must be {what}{' ' + rng if rng else ''}, got {show(v)}")
    return x


def as_int(name: str, v, *, lo=None, hi=None) -> int:
    """``v`` as an int: an integer type (not a bool, not a float), within [lo, hi]."""
    if type(v) is int and (lo is None or v >= lo) and (hi is None or v <= hi):
        return v  # the common case, quickly
    if isinstance(v, np.ndarray) and v.ndim == 0 and v.dtype.kind in "iu":
        v = v.item()
    if _is_bool(v) or not isinstance(v, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {show(v)}")
    i = int(v)
    if (lo is not None and i < lo) or (hi is not None and i > hi):
        raise ValueError(f"{name} must be an integer {_range_text(lo, hi, False, False)}, "
                         f"got {show(v)}")
    return i


def as_bool(name: str, v) -> bool:
    """``v`` as a bool: only ``True`` / ``False`` (numpy bools included), not 0, 1 or "yes"."""
    if not _is_bool(v):
        raise TypeError(f"{name} must be True or False, got {show(v)}")
    return bool(v)


def as_choice(name: str, v, options) -> str:
    """``v`` if it is one of the strings ``options``."""
    if not isinstance(v, str) or v not in options:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, options))}; "
                         f"got {show(v)}")
    return v


def as_rng(name: str, v, *, optional: bool = False):
    """``v`` if it is a ``numpy.random.Generator`` (or None when ``optional``)."""
    if v is None and optional:
        return None
    if not isinstance(v, np.random.Generator):
        raise TypeError(f"{name} must be a numpy.random.Generator"
                        f"{' or None' if optional else ''}, got {show(v)}")
    return v


def as_callable(name: str, v, *, optional: bool = False):
    """``v`` if it is callable (or None when ``optional``)."""
    if (v is None and optional) or callable(v):
        return v
    raise TypeError(f"{name} must be callable, got {show(v)}")


def _shape_text(shape) -> str:
    inner = ", ".join("n" if s is None else str(s) for s in shape)
    return f"({inner},)" if len(shape) == 1 else f"({inner})"


def _has_bool(v) -> bool:
    """A bool anywhere in nested lists / tuples (numpy would silently turn it into 1.0)."""
    if isinstance(v, (list, tuple)):
        return any(_is_bool(x) or _has_bool(x) for x in v)
    return False


def as_array(name: str, v, *, shape=None, finite: bool = True, kind: str = "real",
             nonneg: bool = False) -> np.ndarray:
    """``v`` as a numpy array of real numbers (bool, string and object arrays refused).

    shape : tuple of ints and None (any length), checked exactly; or None for any shape.
    finite : refuse NaN and infinite entries.
    kind : ``"real"`` returns float64; ``"int"`` requires an integer dtype and returns int64.
    nonneg : refuse negative entries.
    """
    if type(v) is np.ndarray:
        a = v
    else:
        if isinstance(v, (str, bytes)) or v is None or _has_bool(v):
            raise TypeError(f"{name} must be an array of numbers, got {show(v)}")
        try:
            a = np.asarray(v)
        except (ValueError, TypeError):
            raise ValueError(f"{name} must be a rectangular array of numbers, got "
                             f"{show(v)}") from None
    want = "iu" if kind == "int" else "iuf"
    if a.dtype.kind not in want:
        what = "integers" if kind == "int" else "real numbers"
        raise TypeError(f"{name} must be an array of {what}, got dtype {a.dtype} "
                        f"({show(v)})")
    if shape is not None and (a.ndim != len(shape) or any(
            s is not None and n != s for n, s in zip(a.shape, shape, strict=False))):
        raise ValueError(f"{name} must have shape {_shape_text(shape)}, got {a.shape}")
    a = a.astype(np.int64 if kind == "int" else np.float64, copy=False)
    if finite and kind != "int" and not np.all(np.isfinite(a)):
        raise ValueError(f"{name} contains NaN or infinite values")
    if nonneg and np.any(a < 0):
        raise ValueError(f"{name} contains negative values")
    return a


def as_pose(name: str, v) -> np.ndarray:
    """A pose ``(x, y, theta)``: three finite real numbers (no bools), as a float64 array,
    with the position within ``MAX_COORD`` (1e9 m) of the origin."""
    try:
        p = as_array(name, v, shape=(3,))
    except (TypeError, ValueError) as exc:
        kind = TypeError if isinstance(exc, TypeError) else ValueError
        raise kind(f"{name} must be three finite numbers (x, y, theta), got {show(v)}"
                   ) from None
    if abs(p[0]) > MAX_COORD or abs(p[1]) > MAX_COORD:
        raise ValueError(f"{name} x, y must lie within {MAX_COORD:g} m of the origin, "
                         f"got {show(v)}")
    return p


def as_points(name: str, v, dim: int) -> np.ndarray:
    """(M, dim) finite positions within ``MAX_COORD`` of the origin, as float64."""
    a = as_array(name, v, shape=(None, dim))
    if a.size and np.abs(a).max() > MAX_COORD:
        raise ValueError(f"{name} must lie within {MAX_COORD:g} m of the origin, got a "
                         f"coordinate of {float(np.abs(a).max()):g}")
    return a
