"""Parameters of the Kröse, Vlassis and Bunschoten (2002) experiments (ours where it is silent)."""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

__all__ = ["KroseConfig", "default_config", "H_GRID", "H_SCAN_GRID", "PROJECTIONS",
           "OBSERVATIONS", "TRAIN_DISTURBANCES", "MODEL_SELECTIONS"]

#: kernel widths scanned for choosing h per q (log-spaced, 0.001 to 0.4)
H_GRID = tuple(float(v) for v in np.round(np.geomspace(0.001, 0.4, 27), 6))

#: kernel widths of the K-F3 scan: H_GRID continued down to 1e-6 at its log spacing (below
#: 0.001 the risk approaches its nearest-neighbour limit; the scan shows whether it has a
#: minimum inside)
_STEP = (0.4 / 0.001) ** (1 / 26)
H_SCAN_GRID = tuple(float(f"{0.001 / _STEP ** k:.6g}") for k in range(30, 0, -1)) + H_GRID

PROJECTIONS = ("supervised", "random")
OBSERVATIONS = ("images", "none")
TRAIN_DISTURBANCES = ("none", "sensor", "test")
MODEL_SELECTIONS = ("training", "holdout")

#: fields that change the rendered data (training set, test runs, grid)
_DATA_FIELDS = ("world", "width", "height", "vfov_deg", "step_m", "speed", "n_people",
                "heading_sigma_deg", "pixel_noise", "sigma_d", "sigma_theta", "markov_cell",
                "markov_clearance", "train_disturbance", "train_seed")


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
    projection : str
        The projection compared with PCA: ``"supervised"`` (the paper's) or ``"random"``, a
        seeded random orthonormal projection of the same q inside the span of the first K
        principal components (the negative control of K-C1; ``random_seed``).
    observation : str
        ``"images"``, or ``"none"``: every feature is 0, so p(y | x) is the same everywhere
        (an uninformative observation model: the negative control of K-F3 and K-M2).
    train_disturbance : str
        How the training panoramas are rendered: ``"none"`` (nobody around, nothing moved, no
        noise: the default), ``"sensor"`` (the test's pixel noise and compass error) or
        ``"test"`` (the test's disturbances: the moved objects, ``n_people`` walkers, pixel
        noise and compass error; a deciding experiment of K-C1). ``train_seed`` seeds them.
    model_selection : str
        ``"training"`` (the default: h from the leave-one-out PCA curve, K =
        ``n_components``, the fit run to convergence) or ``"holdout"``: h, the number of free
        directions (K in ``selection_components``) and the number of optimiser iterations
        (early stopping) chosen by the risk on a held-out part (``holdout_fraction``, seeded
        by ``train_seed``) of the training grid, then refitted on the whole grid.
    h_scan_grid : tuple of float
        Kernel widths of the K-F3 scan (training leave-one-out, noisy held-out and test).
    qs : tuple of int
        The q compared in the risk trials (empty: 1 .. ``q_max``).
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
    projection: str = "supervised"
    random_seed: int = 0
    observation: str = "images"
    train_disturbance: str = "none"
    train_seed: int = 0
    model_selection: str = "training"
    holdout_fraction: float = 0.25
    selection_components: tuple = (10, 20, 30)
    h_scan_grid: tuple = H_SCAN_GRID
    qs: tuple = ()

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
        for name in ("h_grid", "h_scan_grid"):
            v = getattr(self, name)
            if len(v) < 3 or min(v) <= 0:
                raise ValueError(f"KroseConfig.{name} needs at least 3 positive kernel widths")
        for name, allowed in (("projection", PROJECTIONS), ("observation", OBSERVATIONS),
                              ("train_disturbance", TRAIN_DISTURBANCES),
                              ("model_selection", MODEL_SELECTIONS)):
            if getattr(self, name) not in allowed:
                raise ValueError(f"KroseConfig.{name} must be one of {allowed}, got "
                                 f"{getattr(self, name)!r}")
        if not 0.0 < self.holdout_fraction < 1.0:
            raise ValueError(f"KroseConfig.holdout_fraction must be in (0, 1), got "
                             f"{self.holdout_fraction!r}")
        if not self.selection_components or any(
                int(k) != k or not 1 <= k <= self.n_components for k in self.selection_components):
            raise ValueError(f"KroseConfig.selection_components must be whole numbers in [1, "
                             f"n_components = {self.n_components}], got "
                             f"{self.selection_components!r}")
        if any(int(q) != q or not 1 <= q <= self.q_max for q in self.qs):
            raise ValueError(f"KroseConfig.qs must be whole numbers in [1, q_max = "
                             f"{self.q_max}], got {self.qs!r}")

    @property
    def q_values(self) -> tuple[int, ...]:
        """The q compared: ``qs``, or 1 .. ``q_max``."""
        return tuple(int(q) for q in self.qs) or tuple(range(1, self.q_max + 1))

    def data_key(self) -> KroseConfig:
        """The config with only the fields that change the rendered data (for caching)."""
        keep = {f.name: getattr(self, f.name) for f in fields(self) if f.name in _DATA_FIELDS}
        return replace(KroseConfig(markov_q=1), **keep)

    def test_key(self) -> KroseConfig:
        """The config with only the fields that change the test runs and the localization grid
        (not the training set's)."""
        return replace(self.data_key(), train_disturbance="none", train_seed=0)


def default_config() -> KroseConfig:
    return KroseConfig()
