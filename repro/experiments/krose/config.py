"""Parameters of the Kröse, Vlassis and Bunschoten (2002) experiments (ours where it is silent)."""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

__all__ = ["KroseConfig", "default_config", "H_GRID"]

#: kernel widths scanned for K-F3 and for choosing h per q (log-spaced)
H_GRID = tuple(float(v) for v in np.round(np.geomspace(0.001, 0.4, 27), 6))

#: fields that change the rendered data (training set, test runs, grid)
_DATA_FIELDS = ("world", "width", "height", "vfov_deg", "step_m", "speed", "n_people",
                "heading_sigma_deg", "pixel_noise", "sigma_d", "sigma_theta", "markov_cell",
                "markov_clearance")


@dataclass(frozen=True)
class KroseConfig:
    """One experiment's settings.

    Attributes
    ----------
    world : str
        World spec relative to the repository root; its ``meta`` has the rooms, the training
        grid (spacing, clearance), the test path and the objects moved for testing.
    width, height, vfov_deg : panoramic camera; d = width * height pixels (grey).
    n_components : int
        K, the number of principal components whose span holds the supervised projection.
    q_max : int
        Largest number of features studied (q = 1 .. q_max).
    h_grid : tuple of float
        Kernel widths scanned (K-F3); the width used for q is chosen from these for PCA
        features by the leave-one-out training risk (see ``h_tolerance``).
    h_tolerance : float
        The width used for q is the largest in ``h_grid`` whose leave-one-out risk is within
        this fraction of the minimum (prefer the smoother model where the risk is flat).
    step_m, speed : test run: distance between images (m) and driving speed (m/s).
    n_people : walkers in the test runs.
    heading_sigma_deg : compass error (deg) left in the aligned test panoramas and odometry.
    pixel_noise : std of Gaussian pixel noise on test images (grey levels).
    sigma_d, sigma_theta : odometry noise of the driven robot (per metre / per radian + metre).
    motion_sigma0, motion_sigma_per_m : the filter's motion model, sigma = s0 + k |u|.
    markov_q : number of features used for Markov localization along the test path.
    markov_cell, markov_clearance : localization grid spacing and clearance (m).
    maxiter : optimiser iteration cap for the supervised projection.
    """

    world: str = "data/worlds/krose_lab.json"
    width: int = 128
    height: int = 16
    vfov_deg: float = 60.0
    n_components: int = 30
    q_max: int = 10
    h_grid: tuple = H_GRID
    h_tolerance: float = 0.01
    step_m: float = 0.4
    speed: float = 0.5
    n_people: int = 4
    heading_sigma_deg: float = 3.0
    pixel_noise: float = 2.0
    sigma_d: float = 0.05
    sigma_theta: float = 0.05
    motion_sigma0: float = 0.05
    motion_sigma_per_m: float = 0.15
    markov_q: int = 5
    markov_cell: float = 0.1
    markov_clearance: float = 0.25
    maxiter: int = 500

    def __post_init__(self):
        for name in ("width", "height", "n_components", "q_max", "n_people", "markov_q",
                     "maxiter"):
            v = getattr(self, name)
            if int(v) != v or v < (0 if name == "n_people" else 1):
                raise ValueError(f"KroseConfig.{name} must be a whole number >= 1, got {v!r}")
        if self.q_max > self.n_components:
            raise ValueError(f"q_max ({self.q_max}) must not exceed n_components "
                             f"({self.n_components})")
        if not 1 <= self.markov_q <= self.q_max:
            raise ValueError(f"markov_q must be in [1, q_max = {self.q_max}], got "
                             f"{self.markov_q}")
        for name in ("step_m", "speed", "markov_cell", "motion_sigma0"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise ValueError(f"KroseConfig.{name} must be positive, got {v!r}")
        if len(self.h_grid) < 3 or min(self.h_grid) <= 0:
            raise ValueError("h_grid needs at least 3 positive kernel widths")

    def data_key(self) -> KroseConfig:
        """The config with only the fields that change the rendered data (for caching)."""
        keep = {f.name: getattr(self, f.name) for f in fields(self) if f.name in _DATA_FIELDS}
        return replace(KroseConfig(markov_q=1), **keep)


def default_config() -> KroseConfig:
    return KroseConfig()
