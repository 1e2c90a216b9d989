"""The robustness study of paper T (notebook 04): its open choices and seed counts.

Each item is recomputed by its registry function (:mod:`repro.experiments.kluge.items`) at
the study's config; only the choices and the seed counts are stated here.
"""

from __future__ import annotations

from dataclasses import replace

from repro.robustness.core import Choice, Studied, Study


def _config():
    from repro.experiments.kluge import KlugeConfig

    # T-C1 at the paper's 3 Hz only, flow against the sequential greedy (the rule's two);
    # T-A2 with the crowd that sees the wheelchair only (its rule's runs)
    return replace(KlugeConfig(), tc1_rates=(3.0,), tc1_methods=("flow", "greedy"),
                   a2_blind_too=False)


def _t_study() -> Study:
    return Study(
        "T", ("T-F3", "T-A2", "T-C1"), _config,
        # T-F3: the notebook's 20 runs (and its control) at our setting, kept in the record
        # for the notebook, which has no time for them; 2 runs at every other setting
        studied=(Studied("T-F3", 2, ignores=("scene.n_people",), ours_seeds=20, store=True),
                 Studied("T-A2", 3),
                 Studied("T-C1", 6)),
        choices=(
            Choice("scene.n_people", (20, 40, 60),
                   "nb 04: crowd density of the station (our choice; T-F3's parking place "
                   "keeps its six passers-by)"),
            Choice("scene.split_dist", (0.2, 0.3, 0.45),
                   "nb 04, Reconstruction: object extraction", unit="m"),
            Choice("scene.gate_margin", (0.15, 0.3, 0.5),
                   "nb 04: the local-search radius's margin (our choice)", unit="m"),
        ), n_joint=1, seed=1,
        notes={"deviation": "to fit the time budget, T-C1: the 3 Hz runs with 6 seeds "
                            "instead of 20, flow vs greedy (greedy_global is not in the rule); "
                            "T-A2: 3 runs instead of 10, without the blind-crowd comparison; "
                            "T-F3: 20 guide runs at our setting (stored in 'results' for the "
                            "notebook, with its control in 'controls'), 2 at the others; "
                            "T-F4 is a method check since its control passed (no verdict to "
                            "vary)"})


STUDY = _t_study
