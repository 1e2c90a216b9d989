"""Kröse, Vlassis and Bunschoten (2002): omnidirectional appearance-based localization.

``config`` (parameters), ``scene`` (world, training set, test runs), ``study`` (features,
kernel width, supervised projections, risks, Markov localization, ``trial``), ``analysis``
(the recorded summaries).  ``python -m repro run krose`` runs :func:`study.trial`.
"""

from repro.experiments.krose.config import H_GRID, KroseConfig, default_config
from repro.experiments.krose.study import change_trial, markov_trial, risk_trial, trial

__all__ = ["KroseConfig", "default_config", "H_GRID", "trial", "risk_trial", "markov_trial",
           "change_trial"]
