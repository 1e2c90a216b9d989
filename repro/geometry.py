"""Small geometry helpers shared by worlds, sensors and estimators."""

from __future__ import annotations

import numpy as np


def wrap_angle(a):
    """Wrap angles (rad) to [-pi, pi)."""
    return (np.asarray(a, dtype=np.float64) + np.pi) % (2.0 * np.pi) - np.pi
