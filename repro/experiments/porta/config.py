"""The configuration of the Porta et al. (2003) experiment: the paper's parameters (sec. V)
and ours where it is silent (each stated in notebook 03 as a reconstruction)."""

from __future__ import annotations

from dataclasses import dataclass, replace

__all__ = ["POLICIES", "PROPOSALS", "ROOMS", "STATIC", "PortaConfig", "default_config",
           "with_policy"]

POLICIES = ("entropy", "random", "fixed")  # the policies every sweep compares
#: a null method beside them: the camera never moves (the first view again and again)
STATIC = "static"
PROPOSALS = ("action", "sensor")
ROOMS = ("aliased", "distinct")


@dataclass(frozen=True)
class PortaConfig:
    """Parameters of one experiment (defaults: the paper's, sec. V; ours where it is silent).

    Attributes
    ----------
    world : str
        World spec (relative to the repository root); its ``meta`` holds the training grid,
        the test poses and the desk-object moves.
    width, height, fov_deg : camera (fov 90 deg as in the paper; 64 x 48 is ours).
    n_features : int
        PCA features (paper: 5).
    n_neighbours : int
        J (paper: 10).
    n_particles : int
        I (paper: up to 150).
    n_images : int
        Images processed per run (x axis of Fig. 3; ours).
    policy : "entropy" | "random" | "fixed" | "static" (a null method: the camera stays)
    variant : "exact" (Fig. 1, O(U I^2 J)) | "snapped" (O(U I^2))
    test_index : which test pose of the world's ``meta.test_poses``.
    initial_pan_deg : first pan of each test pose (one per test pose; ours: toward the desk).
    pixel_noise : std of Gaussian noise added to test images (grey levels; ours).
    sigma_xy, sigma_theta_deg : widths of phi (ours: half the grid spacing).
    trigger_var : particle variance (m^2) above which action selection runs (ours).
    fixed_stride : the fixed policy advances this many pan positions each time (ours).
    desk_changed : move the desk objects between training and testing (paper: yes).
    colour : flatten RGB images instead of grey ones.
    collapse_floor : the weights count as collapsed (filter re-initialised from the sensor
        model) when the best particle's p(y|x) is below this fraction of phi's peak (ours).
    merge_duplicates : evaluate H(u) with identical particles merged (weights summed), a
        variant of Fig. 1 (:func:`repro.active.entropy.entropy_merged`); the paper's method is
        False.
    proposal : where the auxiliary particle filter (Pitt and Shephard 1999, the paper's [11])
        draws its particles: "action", from the action model (a pan is noise-free, so the
        particles are resampled copies of the ones drawn from p(x_0));
        "sensor", fully adapted, from the sensor-model mixture of eq. (5) times the action
        model (:meth:`repro.estimation.particle.AuxiliaryParticleFilter.step_adapted`; the
        first image's particles are drawn from the mixture itself, the posterior under the
        uniform p(x_0)). Notebook 03 states which is the default and why.
    pan_sigma_xy, pan_sigma_deg : the action noise the filter assumes for a pan (m, deg; the
        paper: none, "pan-and-tilt movements do not add error"); the camera itself pans
        exactly.
    test_offset_scale : the test poses are moved toward their closest training point: pose =
        closest + scale * (pose - closest) in x, y and heading (1: the world's test poses, 0:
        on the training point).
    room : "aliased" (the world as specified: identical posters, bookshelves and windows
        repeat) or "distinct" (the repeated items given distinct colours and textures, an
        ablation of the aliasing; :func:`repro.experiments.porta.scene.room_spec`).
    swap_images : the camera sees the views of the paired test pose (0 <-> 1, 2 <-> 3)
        instead of its own: a negative control, a camera that looks at another place.
    deciding : the item functions also run the deciding experiments (the other filter, the
        ablations, merged H(u)) beside the numbers the verdict reads; the robustness study,
        which recomputes verdicts only, turns this off. No episode reads it.
    """

    world: str = "data/worlds/porta_room.json"
    width: int = 64
    height: int = 48
    fov_deg: float = 90.0
    n_features: int = 5
    n_neighbours: int = 10
    n_particles: int = 150
    n_images: int = 8
    policy: str = "entropy"
    variant: str = "exact"
    test_index: int = 0
    initial_pan_deg: tuple = (-37.0, -110.0, -37.0, -110.0)
    pixel_noise: float = 3.0
    sigma_xy: float = 0.375
    sigma_theta_deg: float = 7.33
    trigger_var: float = 0.02
    fixed_stride: int = 7
    desk_changed: bool = True
    colour: bool = False
    collapse_floor: float = 1e-12
    merge_duplicates: bool = False
    proposal: str = "sensor"  # notebook 03, "Reconstruction: the particle filter, as cited"
    pan_sigma_xy: float = 0.0
    pan_sigma_deg: float = 0.0
    test_offset_scale: float = 1.0
    room: str = "aliased"
    swap_images: bool = False
    deciding: bool = True

    def __post_init__(self):
        if self.policy not in (*POLICIES, STATIC):
            raise ValueError(f"policy must be one of {(*POLICIES, STATIC)}, got "
                             f"{self.policy!r}")
        if self.variant not in ("exact", "snapped"):
            raise ValueError(f"variant must be 'exact' or 'snapped', got {self.variant!r}")
        for name in ("n_features", "n_neighbours", "n_particles", "n_images"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be >= 1, got {getattr(self, name)!r}")
        if self.proposal not in PROPOSALS:
            raise ValueError(f"proposal must be one of {PROPOSALS}, got {self.proposal!r}")
        if self.room not in ROOMS:
            raise ValueError(f"room must be one of {ROOMS}, got {self.room!r}")
        for name in ("pan_sigma_xy", "pan_sigma_deg"):
            v = getattr(self, name)
            if not 0.0 <= float(v) < float("inf"):
                raise ValueError(f"{name} must be finite and >= 0, got {v!r}")
        if not -1.0 <= float(self.test_offset_scale) <= 3.0:
            raise ValueError(f"test_offset_scale must be in [-1, 3], got "
                             f"{self.test_offset_scale!r}")



def default_config() -> PortaConfig:
    return PortaConfig()


def with_policy(cfg: PortaConfig, policy: str, **kw) -> PortaConfig:
    return replace(cfg, policy=policy, **kw)
