"""The robustness study of paper K (notebook 02): its open choices and seed counts.

Every result row is recomputed by its registry function
(:mod:`repro.experiments.krose.items`) with 4 test runs (K-F2 is a method check: no verdict to
vary); the trained models and the test runs are cached within the study's
process, so a setting that changes only the motion model reuses them.
"""

from __future__ import annotations

from repro.robustness.core import Choice, Studied, Study

#: choices the risk and h-scan computations do not read (they enter K-M2's filter only)
K_TEST_SIDE = ("motion_sigma0", "motion_sigma_per_m")


def _k_study() -> Study:
    from repro.experiments.krose import KroseConfig

    return Study(
        "K", ("K-F3", "K-M2", "K-C1"), KroseConfig,
        studied=(Studied("K-F3", 4, ignores=K_TEST_SIDE),
                 Studied("K-M2", 4),
                 Studied("K-C1", 4, ignores=K_TEST_SIDE)),
        choices=(
            Choice("heading_sigma_deg", (3.0, 6.0),
                   "nb 02, Reconstruction: compass error (our choice)", unit="deg"),
            Choice("motion_sigma0", (0.025, 0.05, 0.1),
                   "nb 02, Reconstruction: the motion model's noise is ours", unit="m"),
            Choice("motion_sigma_per_m", (0.075, 0.15, 0.3),
                   "nb 02, Reconstruction: the motion model's noise is ours", unit="m/m"),
        ), n_joint=1, serial=True, seed=11,
        notes={"deviation": "4 test runs (the first 4 of the notebook's 8 seeds, root seed "
                            "11), to fit the time budget; a change of the compass error "
                            "re-renders the data and retrains the models, so it has one other "
                            "value and the number of walkers (also a data choice) is not "
                            "varied; the motion model's choices reuse the trained models and "
                            "enter K-M2 only"})


STUDY = _k_study
