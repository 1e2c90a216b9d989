"""The robustness study of paper P (notebook 03): its open choices and seed counts.

Each setting recomputes P-F3, P-F4 and P-C1 through their registry functions
(:mod:`repro.experiments.porta.items`) with the default filter and without the deciding
experiments (``deciding=False``: the other filter, the ablations and merged H(u) explain a
verdict, they do not make it), over 50 runs per test position and policy (the notebook: 100).
The fixed pan sequence's stride, a choice before issue 22, is no longer read by any verdict
(P-F3 compares the entropy policy with random pans) and is not varied.
"""

from __future__ import annotations

from dataclasses import replace

from repro.robustness.core import Choice, Studied, Study


def _config():
    from repro.experiments.porta import default_config

    return replace(default_config(), deciding=False)


def _p_study() -> Study:
    return Study(
        "P", ("P-F3", "P-F4", "P-C1"), _config,
        studied=(Studied("P-F3", 50), Studied("P-F4", 50), Studied("P-C1", 50)),
        choices=(
            Choice("n_particles", (75, 100, 150), "paper: 'up to 150 particles'"),
            Choice("trigger_var", (0.01, 0.02, 0.04), "nb 03, Reconstruction: trigger",
                   unit="m²"),
            Choice("sigma_xy", (0.25, 0.375, 0.5), "nb 03, Reconstruction: phi's spread",
                   unit="m"),
            Choice("sigma_theta_deg", (3.67, 7.33, 14.67),
                   "nb 03, Reconstruction: phi's angular spread", unit="deg"),
            Choice("pixel_noise", (1.5, 3.0, 6.0), "nb 03, Reconstruction: image noise",
                   unit="grey levels"),
        ), n_joint=3, serial=True, seed=1,
        notes={"deviation": "50 runs per test position and policy (root seed 1, the main "
                            "sweep's first 50) instead of the notebook's 100, to fit the time "
                            "budget; the deciding experiments are the notebook's"})


STUDY = _p_study
