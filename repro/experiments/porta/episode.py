"""One localization run of the Porta et al. (2003) experiment: the particle filter, the
trigger and the pan policy, image by image (sec. III-B, IV-B)."""

from __future__ import annotations

import numpy as np

from repro.active.entropy import (
    entropy_fast,
    entropy_merged,
    entropy_snapped_fast,
    select_action,
    should_trigger,
)
from repro.estimation.particle import AuxiliaryParticleFilter, distinct_rows, uniform_poses
from repro.experiments.porta.config import PortaConfig
from repro.experiments.porta.scene import (
    Appearance,
    _spec,
    appearance,
    closest_grid_position,
    config_space,
    pans,
    test_images,
    test_robot_pose,
)
from repro.geometry import wrap_angle

__all__ = ["pan_shifts", "run_episode", "trial"]


def _choose(cfg: PortaConfig, app: Appearance, pf: AuxiliaryParticleFilter, pan_idx: int,
            rng_policy: np.random.Generator) -> tuple[int, np.ndarray | None]:
    p = pans(cfg)
    if cfg.policy == "entropy":
        shifts = pan_shifts(cfg, pan_idx)
        fn = entropy_fast if cfg.variant == "exact" else entropy_snapped_fast
        if cfg.merge_duplicates:
            h = entropy_merged(app.entropy, pf.particles, pf.weights, shifts, fn)
        else:
            h = fn(app.entropy, pf.particles, pf.weights, shifts)
        return select_action(h), h
    if cfg.policy == "random":
        return int(rng_policy.integers(len(p))), None
    if cfg.policy == "static":
        return pan_idx, None
    return (pan_idx + cfg.fixed_stride) % len(p), None


def pan_shifts(cfg: PortaConfig, pan_idx: int) -> np.ndarray:
    """Displacement (0, 0, pan_u - current pan) of each of the 22 candidate actions."""
    p = pans(cfg)
    shifts = np.zeros((len(p), 3))
    shifts[:, 2] = p - p[pan_idx]
    return shifts


def run_episode(cfg: PortaConfig, seed: int, keep_particles: bool = False) -> dict:
    """One localization run at test pose ``cfg.test_index``.

    Random streams (spawned from ``seed``): initial particles, image noise, filter resampling,
    policy.  The first three are shared by all policies for the same seed.

    Returns
    -------
    dict with per-image lists: ``error_cm``, ``success``, ``spread``, ``pan_deg``,
    ``triggered``, ``collapsed``, ``n_distinct``, ``estimate``, ``pan_index``; ``entropies``
    (the H(u) that chose the next pan, entropy policy); ``particles``/``weights`` if
    ``keep_particles``.
    """
    n_tests = len(_spec(cfg.world)["meta"]["test_poses"])
    if not 0 <= cfg.test_index < min(n_tests, len(cfg.initial_pan_deg)):
        raise ValueError(f"test_index {cfg.test_index} out of range: the world has {n_tests} "
                         f"test poses and initial_pan_deg {len(cfg.initial_pan_deg)} entries")
    seen = cfg.test_index ^ 1 if cfg.swap_images else cfg.test_index  # whose views it sees
    if seen >= n_tests:
        raise ValueError(f"swap_images: test pose {cfg.test_index} has no pair (the world "
                         f"has {n_tests} test poses)")
    app = appearance(cfg)
    p = pans(cfg)
    imgs = test_images(cfg, seen)
    robot = test_robot_pose(cfg)
    s_init, s_noise, s_filter, s_policy = np.random.SeedSequence(seed).spawn(4)
    rng_init, rng_noise = np.random.default_rng(s_init), np.random.default_rng(s_noise)
    rng_filter, rng_policy = np.random.default_rng(s_filter), np.random.default_rng(s_policy)
    low, high = config_space(cfg)
    per = np.array([False, False, True])
    adapted = cfg.proposal == "sensor"
    pf = AuxiliaryParticleFilter(uniform_poses(cfg.n_particles, low, high, rng_init, per),
                                 rng_filter, periodic=per, bounds=(low, high),
                                 collapse_floor=cfg.collapse_floor * app.sensor.peak_density,
                                 prior="uniform" if adapted else None)
    noise = np.array([cfg.pan_sigma_xy, cfg.pan_sigma_xy, np.deg2rad(cfg.pan_sigma_deg)])
    noise = noise if np.any(noise > 0) else None
    init_deg = cfg.initial_pan_deg[cfg.test_index]
    pan_idx = int(np.argmin(np.abs(np.rad2deg(p) - init_deg)))
    truth_cell = closest_grid_position(cfg, robot[:2])
    out = {k: [] for k in ("error_cm", "success", "spread", "pan_deg", "triggered",
                           "collapsed", "n_distinct", "estimate", "entropies", "camera",
                           "particles", "weights", "pan_index")}
    delta = 0.0
    active = True
    for _k in range(cfg.n_images):
        collapsed = False
        if active:
            img = imgs[pan_idx] + rng_noise.normal(0.0, cfg.pixel_noise, size=imgs[pan_idx].shape)
            y = app.pca.transform(img)
            idx, lam = app.sensor.neighbours(y)

            def lik(x, idx=idx, lam=lam):
                return app.sensor.likelihood_from(idx, lam, x)

            def recover(n, rng, y=y):
                return app.sensor.sample(y, n, rng)

            move = np.array([0.0, 0.0, delta])
            if adapted:  # fully adapted: particles from eq. (5)'s mixture x the action model
                centres, lam_y = app.sensor.mixture(y)
                info = pf.step_adapted(centres, lam_y, app.sensor.pose_sigma, delta=move,
                                       noise_sigma=noise, recover=recover)
            else:
                info = pf.step(lik, delta=move, noise_sigma=noise, recover=recover)
            collapsed = info.collapsed
        est = pf.mean()
        err = float(np.hypot(*(est[:2] - robot[:2])) * 100.0)
        cam_pose = np.array([robot[0], robot[1], wrap_angle(robot[2] + p[pan_idx])])
        out["error_cm"].append(err)
        out["success"].append(closest_grid_position(cfg, est[:2]) == truth_cell)
        out["spread"].append(pf.spread())
        out["pan_deg"].append(float(np.rad2deg(p[pan_idx])))
        out["pan_index"].append(pan_idx)
        out["collapsed"].append(collapsed)
        out["n_distinct"].append(distinct_rows(pf.particles))
        out["estimate"].append(est)
        out["camera"].append(cam_pose)
        if keep_particles:
            out["particles"].append(pf.particles.copy())
            out["weights"].append(pf.weights.copy())
        # decide the next action: only while the localisation error estimate is large
        active = should_trigger(pf.particles, pf.weights, cfg.trigger_var)
        out["triggered"].append(active)
        if active and _k < cfg.n_images - 1:  # no action after the last image
            new_idx, h = _choose(cfg, app, pf, pan_idx, rng_policy)
            out["entropies"].append(h)
            delta = float(p[new_idx] - p[pan_idx])
            pan_idx = new_idx
    return out


def trial(config: PortaConfig, seed: int) -> list[dict]:
    """One episode as tidy rows: one per processed image (``image`` = 1, 2, ...)."""
    res = run_episode(config, seed)
    rows = []
    for k in range(config.n_images):
        rows.append({
            "policy": config.policy, "variant": config.variant, "test": config.test_index,
            "image": k + 1, "error_cm": res["error_cm"][k], "success": bool(res["success"][k]),
            "spread_m2": res["spread"][k], "pan_deg": res["pan_deg"][k],
            "triggered": bool(res["triggered"][k]), "collapsed": bool(res["collapsed"][k]),
            "n_distinct": res["n_distinct"][k],
        })
    return rows
