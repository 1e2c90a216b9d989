"""The robustness study of paper M (notebook 01): its open choices and seed counts.

Every item is recomputed by its registry function
(:mod:`repro.experiments.martin.analysis`) at the notebook's config with one choice changed.
"""

from __future__ import annotations

from dataclasses import replace

from repro.robustness.core import Choice, Studied, Study


def _config():
    from repro.experiments.martin.analysis import NotebookConfig

    return replace(NotebookConfig(), ablations=False)


def _m_study() -> Study:
    not_walks = ("martin.debounce",)  # the state-change detector: only M-C1 / M-F7 read it
    return Study(
        "M", ("M-C1", "M-F7", "M-F5/F6", "M-F9/F10", "M-F12/F13"), _config,
        studied=(Studied("M-C1", 10, ignores=("alpha",), keep=("accuracy_mean",)),
                 Studied("M-F7", 10, ignores=("alpha",)),
                 Studied("M-F5/F6", 10, ignores=(*not_walks, "alpha")),
                 Studied("M-F9/F10", 10, ignores=not_walks),
                 Studied("M-F12/F13", 10, ignores=not_walks)),
        choices=(
            Choice("martin.n_people", (0, 4, 8), "nb 01, Reconstruction: people are our choice"),
            Choice("martin.p_door_open", (0.1, 0.2, 0.4), "nb 01, Reconstruction: door rates",
                   unit="%", scale=100),
            Choice("martin.debounce", (1, 2, 3),
                   "nb 01, Reconstruction: the two-image confirmation (M-C1)"),
            Choice("alpha", (0.1, 0.5, 2.0),
                   "nb 01, Reconstruction: the sensor model's Laplace smoothing"),
        ), n_joint=1, seed=101,  # the joint draw of the parts form (the walks' root seed)
        notes={"deviation": "10 seeds per item instead of the notebook's 20 (walks and "
                            "localization) to fit the time budget; M-F5/F6 at the notebook's 10 "
                            "renders per state; the localization walks run the unknown- and "
                            "known-start filters only (ablations=False: the notebook's "
                            "landmarks-only and slipping-robot runs, which no verdict reads, "
                            "are left out)"})


STUDY = _m_study
