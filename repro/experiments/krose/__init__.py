"""Kröse, Vlassis and Bunschoten (2002): omnidirectional appearance-based localization.

``config`` (parameters), ``scene`` (world, training set, test runs), ``study`` (features,
kernel width, supervised projections, risks, Markov localization, ``trial``).
"""

from repro.experiments.krose.config import H_GRID, KroseConfig, default_config

__all__ = ["KroseConfig", "default_config", "H_GRID"]
