"""The robustness study of paper H (notebook 05): its open choices and seed counts.

Each setting recomputes H-F1, H-F7 and H-C1 through their registry functions
(:mod:`repro.experiments.humanoid.items_walking`). The choices are what the paper leaves
open in the closed loop (issue 21): where the reach target is, the gap between the clusters
and map points in it, the commitment between steps, the isotropy hold, the orientation of
the eccentricity term, the lost threshold, the turning gains, and our slip model. H-C1 keeps
its counts per setting (the notebook's figure); H-F7's panels over seeds are H-C1's runs per
initialisation.
"""

from __future__ import annotations

import numpy as np

from repro.robustness.core import Choice, Studied, Study

CLOSED_LOOP = ("target_wall_m", "cluster_shift", "gap_points", "eccentricity",
               "control.commitment", "control.iso_hold", "control.lam_theta",
               "control.omega_max")
#: H-C1's numbers kept per setting: success/loss rates per task and initialisation, and
#: what preceded the persistent losses
C1_KEEP = ("pers_reach", "pers_circle", "cent_lost_reach", "cent_lost_circle",
           "pers_reach_left", "pers_reach_right", "pers_circle_left", "pers_circle_right",
           "cent_lost_reach_left", "cent_lost_reach_right", "cent_lost_circle_left",
           "cent_lost_circle_right", "n_reach_left", "n_reach_right", "n_pers_lost",
           "loss_winner", "loss_flip", "loss_leaving", "flip_iso", "iso_step_frac",
           "pers_lost_reach", "loss_winner_reach", "loss_flip_reach", "loss_leaving_reach",
           "flip_iso_reach", "jump_iso_reach", "iso_step_frac_reach")


def _h_study() -> Study:
    from repro.experiments.humanoid.walking import WalkConfig

    return Study(
        "H", ("H-F1", "H-F7", "H-C1"), WalkConfig,
        studied=(Studied("H-F1", 24, ignores=CLOSED_LOOP),
                 Studied("H-F7", 20, keep=("pers_success", "cent_lost")),
                 Studied("H-C1", 20, keep=C1_KEEP)),
        choices=(
            Choice("target_wall_m", (1.0, 1.5, 2.0, 2.5, 3.0),
                   "nb 05, Reconstruction: reach target halfway to the wall", unit="m"),
            Choice("cluster_shift", (-0.5, 0.0, 0.5),
                   "nb 05: each cluster moved away from the middle (gap 1.6 / 2.6 / 3.6 m)",
                   unit="m"),
            Choice("gap_points", (0, 10), "nb 05: map points on the wall between the "
                   "clusters (PTAM's map grows, Fig. 7 caption)"),
            Choice("control.commitment", (0.0, 0.1, 0.2),
                   "nb 05: keep the current direction unless another beats it by this "
                   "fraction (0 as printed)"),
            Choice("control.iso_hold", (1.0, 0.8),
                   "nb 05: keep the previous heading while lambda_2/lambda_1 of eq 1 >= this "
                   "(1 = never, as printed)"),
            Choice("eccentricity", ("reward", "penalise"),
                   "nb 05: eq 7 rewards eccentricity (Table 1 follows only so)"),
            Choice("control.min_points", (8, 15, 20, 30),
                   "nb 05, Reconstruction: lost below 20 points (PTAM's CoarseMin)"),
            Choice("control.lam_theta", (0.25, 0.5, 1.0),
                   "nb 05, Reconstruction: heading gain lambda_theta", unit="1/s"),
            Choice("control.omega_max", (0.15, 0.3, 0.6),
                   "nb 05, Reconstruction: top yaw rate", unit="rad/s"),
            Choice("slippage.mu_theta", tuple(np.radians(d) for d in (-0.5, -1.0, -1.5)),
                   "nb 05, Reconstruction: slip yaw N(-1.0 deg, 1.5 deg) per step",
                   unit="deg", scale=180 / np.pi),
        ), n_joint=0,  # no random joint setting: each costs as much as a closed-loop choice
        notes={"deviation": "H-C1 over 20 seeds per task and controller (the notebook's "
                            "count); H-F1 as the notebook (24 open-loop walks and its slip "
                            "sweep); H-F7's panels are H-C1's runs at the first seed of each "
                            "initialisation (no runs of their own), its panels over seeds "
                            "H-C1's runs per initialisation"})


STUDY = _h_study
