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
    return (a + np.pi) % (2.0 * np.pi) - np.pi
