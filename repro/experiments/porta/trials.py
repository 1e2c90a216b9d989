"""The sweeps of the Porta et al. (2003) experiment: every policy at both test positions on
the same seeds (P-F3, P-F4, P-C1), and the paper's H(u) beside the merged variant.

:func:`policy_runs` and :func:`merged_decisions` are memoised per process
(:func:`repro.registry.shared`): several items, and the notebook's figures and checks, read the
same sweep without running it twice.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from repro.active.entropy import entropy_fast, entropy_merged, entropy_snapped_fast, select_action
from repro.experiments.porta.config import POLICIES, PortaConfig
from repro.experiments.porta.episode import pan_shifts, run_episode, trial
from repro.experiments.porta.scene import appearance
from repro.registry import shared

__all__ = ["merged_choices", "merged_decisions", "policy_runs", "run_policies", "sweep"]


def run_policies(cfg: PortaConfig, n_seeds: int, tests=(0, 1), policies=POLICIES,
                 root_seed: int = 0, progress: bool = True):
    """P-F3 runs: every policy at every test position on the same seeds (serial, cached model).

    Returns the tidy DataFrame of :func:`trial` rows (columns policy, test, image, ...).
    One progress bar over the (policy, test) sweeps.
    """
    import pandas as pd

    from repro.progress import progress as bar
    from repro.runner import run_trials

    configs = [replace(cfg, policy=p, test_index=t) for p in policies for t in tests]
    appearance(cfg)  # build the training set and model once, before the progress bar
    frames = [run_trials(trial, c, n_seeds, root_seed=root_seed, workers=1, progress=False)
              for c in bar(configs, desc=f"{len(configs)} x {n_seeds} runs",
                           disable=not progress, leave=False)]
    return pd.concat(frames, ignore_index=True)


def policy_runs(cfg: PortaConfig, n_seeds: int, root_seed: int = 0, tests=(0, 1),
                policies=POLICIES):
    """The rows of :func:`run_policies` (same order, same numbers), each (policy, test
    position) sweep memoised per process, so that items asking for different subsets of
    policies share their runs; treat the frame as read-only."""
    import pandas as pd

    frames = [sweep(replace(cfg, policy=p, test_index=t), n_seeds, root_seed)
              for p in policies for t in tests]
    return pd.concat(frames, ignore_index=True)


def sweep(cfg: PortaConfig, n_seeds: int, root_seed: int = 0):
    """:func:`trial` over ``n_seeds`` seeds at ``cfg`` (one policy, one test position),
    serial, memoised per process (read-only)."""
    return _sweep(cfg, int(n_seeds), int(root_seed))


@shared
def _sweep(cfg, n_seeds, root_seed):
    from repro.runner import run_trials

    appearance(cfg)  # build the training set and model before the trials
    return run_trials(trial, cfg, n_seeds, root_seed=root_seed, workers=1, progress=False)


def merged_choices(cfg: PortaConfig, n_seeds: int, tests=(0, 1), root_seed: int = 0,
                   progress: bool = False):
    """The paper's H(u) and the merged variant on the same beliefs: one row per decision.

    Runs the entropy policy with the paper's (literal) H(u) and, at every decision, also
    evaluates H(u) with identical particles merged (summed weights) on the same particle set.

    Returns
    -------
    pandas.DataFrame with columns test, trial, seed, image (the decision follows this image),
    n_distinct, chosen_literal, chosen_merged, same_choice, offset_range (max - min over the
    actions of H_literal - H_merged: how much the duplicates tilt the choice).
    """
    import pandas as pd

    from repro.progress import progress as bar
    from repro.runner import trial_seeds

    cfg = replace(cfg, policy="entropy", merge_duplicates=False)
    app = appearance(cfg)
    fn = entropy_fast if cfg.variant == "exact" else entropy_snapped_fast
    rows = []
    runs = [(t, i, s) for t in tests for i, s in enumerate(trial_seeds(n_seeds, root_seed))]
    for t, trial_index, seed in bar(runs, desc="merged vs Fig. 1", disable=not progress,
                                    leave=False):
        c = replace(cfg, test_index=t)
        ep = run_episode(c, seed, keep_particles=True)
        for k, h in enumerate(ep["entropies"]):  # decision k follows image k + 1
            x, w = ep["particles"][k], ep["weights"][k]
            shifts = pan_shifts(c, ep["pan_index"][k])
            hm = entropy_merged(app.entropy, x, w, shifts, fn)
            off = h - hm
            rows.append({"test": t, "trial": trial_index, "seed": seed, "image": k + 1,
                         "n_distinct": int(len(np.unique(x, axis=0))),
                         "chosen_literal": select_action(h),
                         "chosen_merged": select_action(hm),
                         "offset_range": float(off.max() - off.min())})
    df = pd.DataFrame(rows)
    df["same_choice"] = df["chosen_literal"] == df["chosen_merged"]
    return df


def merged_decisions(cfg: PortaConfig, n_seeds: int, root_seed: int = 0, tests=(0, 1)):
    """:func:`merged_choices` memoised per process (read-only)."""
    return _merged_decisions(cfg, int(n_seeds), int(root_seed), tuple(tests))


@shared
def _merged_decisions(cfg, n_seeds, root_seed, tests):
    return merged_choices(cfg, n_seeds, tests=tests, root_seed=root_seed)
