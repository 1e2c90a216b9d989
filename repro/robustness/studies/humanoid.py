"""The robustness study of paper H (notebook 05): its open choices and seed counts.

Each setting recomputes H-F1, H-F7 and H-C1 through their registry functions
(:mod:`repro.experiments.humanoid.items_walking`).
"""

from __future__ import annotations

import numpy as np

from repro.robustness.core import Choice, Studied, Study


def _h_study() -> Study:
    from repro.experiments.humanoid.walking import WalkConfig

    return Study(
        "H", ("H-F1", "H-F7", "H-C1"), WalkConfig,
        studied=(Studied("H-F1", 24), Studied("H-F7", 1), Studied("H-C1", 6)),
        choices=(
            Choice("slippage.mu_theta", tuple(np.radians(d) for d in (-0.5, -1.0, -1.5)),
                   "nb 05, Reconstruction: slip yaw N(-1.0 deg, 1.5 deg) per step",
                   unit="deg", scale=180 / np.pi),
            Choice("slippage.sigma_theta", tuple(np.radians(d) for d in (0.75, 1.5, 3.0)),
                   "nb 05, Reconstruction: slip yaw spread", unit="deg", scale=180 / np.pi),
            Choice("slippage.mu_side", (-0.0015, -0.003, -0.006),
                   "nb 05, Reconstruction: sideways slip N(-0.3, 0.5) cm", unit="cm",
                   scale=100.0),
        ), n_joint=1, joint_seed=1,  # the joint draw of the former parts form (root seed 1)
        notes={"deviation": "H-C1: 6 seeds per task and controller instead of the "
                            "notebook's 20, to fit the time budget; H-F1 and H-F7 as the "
                            "notebook (24 open-loop walks, one run per H-F7 case)"})


STUDY = _h_study
