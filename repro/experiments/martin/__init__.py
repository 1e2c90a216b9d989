"""Martín et al.: a legged robot localizing itself in an office with a topological Markov filter.

One module per job:

* :mod:`~repro.experiments.martin.map` -- the office world (``data/worlds/martin_office.json``)
  and its topological map;
* :mod:`~repro.experiments.martin.scene` -- the simulated office (:class:`OfficeSim`): people
  walking, doors opening and closing, the legged robot with Table 1 outcomes, odometry noise
  and slip, its head sweep, infrared centring and cameras, and the three sensations of eq 9;
* :mod:`~repro.experiments.martin.trials` -- :class:`MartinConfig` and the trials
  ``trial(config, seed)``: :func:`trial_state_changes` (M-C1 / M-F7) and
  :func:`trial_localization` (M-F9/F10, M-F12/F13);
* :mod:`~repro.experiments.martin.sensor` -- the sensor model p(o|s) estimated from labelled
  renders; :mod:`~repro.experiments.martin.truth` -- what the camera could see, from the
  geometry; :mod:`~repro.experiments.martin.metrics` -- convergence, loss episodes and the
  state-change summary;
* :mod:`~repro.experiments.martin.analysis` -- notebook 01's sweeps and one function per item;
  :mod:`~repro.experiments.martin.items` -- the registry entries.

``from repro.experiments import martin as M`` gives the simulation and the trials under the
names below; ``TRIALS`` / ``TRIAL_CONFIGS`` are what ``python -m repro run martin`` offers.
"""

from __future__ import annotations

from repro.experiments.martin.metrics import state_change_summary
from repro.experiments.martin.scene import (
    SENSATIONS,
    OfficeSim,
    cameras,
    corridor_rects,
    detect_counts,
    n_values,
    random_corridor_point,
    render,
    sensations,
)
from repro.experiments.martin.trials import (
    STOP_RULES,
    TRIAL_CONFIGS,
    TRIALS,
    MartinConfig,
    corridor_hops,
    default_config,
    localization_config,
    route_action,
    state_change_walk,
    trial_localization,
    trial_state_changes,
)

__all__ = [
    "SENSATIONS", "STOP_RULES", "TRIALS", "TRIAL_CONFIGS", "MartinConfig", "OfficeSim",
    "cameras", "corridor_hops", "corridor_rects", "default_config", "detect_counts",
    "localization_config", "n_values", "random_corridor_point", "render", "route_action",
    "sensations", "state_change_summary", "state_change_walk", "trial_localization",
    "trial_state_changes",
]
