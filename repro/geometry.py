"""Small geometry helpers shared by worlds, sensors and estimators."""

from __future__ import annotations

import numpy as np

from repro.checks import as_array


def wrap_angle(a):
    """Wrap angles (rad) to [-pi, pi).

    ``a`` is a finite real number or an array of them (bools, strings, NaN and infinities are
    refused: an infinite angle has no direction).
    """
    a = as_array("angle", a)
    w = (a + np.pi) % (2.0 * np.pi) - np.pi
    # just below -pi, a + pi rounds to a tiny negative number whose remainder rounds up to
    # 2 pi, which would give +pi: map that back to -pi, the same direction
    return np.where(w >= np.pi, w - 2.0 * np.pi, w)
