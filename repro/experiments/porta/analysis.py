"""The analyses of the Porta et al. (2003) experiment: what each item reads off the runs."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from repro.experiments.porta.config import PortaConfig
from repro.experiments.porta.scene import (
    appearance,
    pans,
    test_images,
    test_robot_pose,
    training_set,
)
from repro.geometry import wrap_angle

__all__ = ["desk_view_differences", "error_summary", "final_states", "median_run",
           "success_after", "success_summary"]


def success_after(df, moves: int = 3):
    """Success ratio per policy after ``moves`` camera movements (= moves + 1 images)."""
    return df[df["image"] == moves + 1].groupby("policy")["success"].mean()


def desk_view_differences(cfg: PortaConfig) -> dict:
    """P-F2: how much each of the 22 test views differs, at test pose ``cfg.test_index``.

    For every pan k: the mean absolute grey-level difference between the (noise-free) test
    image and the image at the closest training point (the paper's Fig. 2 comparison: the
    closest training point to the camera pose, found as in Fig. 1), and, for context, between
    the test image and the same view with the desk unchanged (the moved items alone).  The
    desk view is the initial pan of the test pose, which faces the desk.

    Returns
    -------
    dict with per-view arrays ``to_train`` and ``change`` (22,), ``closest`` (training
    index per view), ``k_desk``, and the summary numbers ``to_train_desk``,
    ``to_train_other_median``, ``train_ratio`` (desk / median of the other 21),
    ``change_desk``, ``change_other_median``, ``same_pose_ratio``, ``pans_changed`` (views
    in which the moved items change the image by > 0.5 grey levels).
    """
    imgs, _ = training_set(cfg)
    app = appearance(cfg)
    p = pans(cfg)
    robot = test_robot_pose(cfg)
    test = test_images(cfg)
    same = test_images(replace(cfg, desk_changed=False))
    k_desk = int(np.argmin(np.abs(np.rad2deg(p) - cfg.initial_pan_deg[cfg.test_index])))
    cams = np.column_stack([np.full(len(p), robot[0]), np.full(len(p), robot[1]),
                            wrap_angle(robot[2] + p)])
    closest = app.entropy.snap(cams)
    to_train = np.abs(test - imgs[closest]).mean(axis=(1, 2))
    change = np.abs(test - same).mean(axis=(1, 2))
    others = np.delete(np.arange(len(p)), k_desk)
    out = {"to_train": to_train, "change": change, "closest": closest, "k_desk": k_desk,
           "to_train_desk": float(to_train[k_desk]),
           "to_train_other_median": float(np.median(to_train[others])),
           "change_desk": float(change[k_desk]),
           "change_other_median": float(np.median(change[others])),
           "pans_changed": int((change > 0.5).sum())}
    out["train_ratio"] = out["to_train_desk"] / max(out["to_train_other_median"], 1e-9)
    out["same_pose_ratio"] = out["change_desk"] / max(out["change_other_median"], 1e-9)
    return out


def final_states(df, trigger_var: float):
    """P-F4: one row per run (policy, test, trial, seed) with its first and last state.

    Defined before running: a run has *collapsed* onto one hypothesis when the particle
    spread (trace of the weighted x-y covariance) after its last image is <= ``trigger_var``
    (the filter itself then stops asking for images); it is *correct* when the closest
    training point to the estimate is the closest training point to the truth (the success
    criterion of P-C1); ``several_at_start``: spread after the first image > 0.3 m^2.
    """
    keys = ["policy", "test", "trial", "seed"]
    g = df.sort_values("image").groupby(keys, sort=True)
    first, last = g.first(), g.last()
    out = last[["image", "error_cm", "spread_m2", "success"]].rename(
        columns={"image": "images", "error_cm": "final_error_cm",
                 "spread_m2": "final_spread_m2", "success": "correct"})
    out["first_spread_m2"] = first["spread_m2"]
    out["collapsed"] = out["final_spread_m2"] <= trigger_var
    out["collapsed_correct"] = out["collapsed"] & out["correct"]
    out["several_at_start"] = out["first_spread_m2"] > 0.3
    return out.reset_index()


def median_run(runs, by: str = "final_error_cm"):
    """The run with the median of ``by`` (the lower middle one for an even count; ties by
    trial), as a row of :func:`final_states`; None for no runs."""
    if not len(runs):
        return None
    order = runs.sort_values([by, "test", "trial"], kind="stable")
    return order.iloc[(len(order) - 1) // 2]


def error_summary(df) -> dict:
    """P-F3 numbers of the runs ``df`` (:func:`run_policies`): mean error (cm) after the first
    image over all policies, and after 4 images per policy (``error_img4_cm_<policy>``)."""
    e = df.groupby(["policy", "image"])["error_cm"].mean()
    return {"error_img1_cm": float(df[df["image"] == 1]["error_cm"].mean()),
            **{f"error_img4_cm_{p}": float(e[p, 4]) for p in df["policy"].unique()}}


def success_summary(df, moves: int = 3) -> dict:
    """P-C1 numbers of the runs ``df``: success ratio per policy after ``moves`` camera
    movements (``success_<policy>``)."""
    return {f"success_{p}": float(v) for p, v in success_after(df, moves).items()}


def bandwidths(cfg: PortaConfig) -> dict:
    """The feature bandwidth h of eq. (5)'s lambda_j: the median distance of a training image
    to its nearest other training image (for the even N = 352 the mean of the two middle
    ones), and the root of the median squared distance, used before a fix.

    Raises RuntimeError if the model's h is not the median nearest-neighbour distance.
    """
    sensor = appearance(cfg).sensor
    d2 = ((sensor.features[:, None, :] - sensor.features[None, :, :]) ** 2).sum(-1)
    np.fill_diagonal(d2, np.inf)
    d_near = np.sqrt(d2.min(axis=1))
    bw = {"bandwidth_h": sensor.feature_bandwidth,
          "bandwidth_h_before_fix": float(np.sqrt(np.median(d_near**2)))}
    if not np.isclose(bw["bandwidth_h"], np.median(d_near), rtol=1e-12, atol=0):
        raise RuntimeError(f"h = {bw['bandwidth_h']} is not the median nearest distance")
    return bw


def test_vs_training(cfg: PortaConfig) -> dict:
    """P-F2's numbers at test pose ``cfg.test_index`` (:func:`desk_view_differences`), with the
    number of views and the offset (cm) of the desk view's closest training point from the
    test pose."""
    d = desk_view_differences(cfg)
    _, poses = training_set(cfg)
    robot = test_robot_pose(cfg)
    n_close = int(d["closest"][d["k_desk"]])
    out = {k: d[k] for k in ("to_train_desk", "to_train_other_median", "train_ratio",
                             "change_desk", "change_other_median", "same_pose_ratio",
                             "pans_changed")}
    out["n_views"] = len(pans(cfg))
    out["offset_cm"] = float(100 * np.hypot(*(poses[n_close, :2] - robot[:2])))
    return out


def per_run(d, policy: str, image: int, column: str) -> np.ndarray:
    """One value per run (test position, trial) of ``policy`` after ``image`` images."""
    sel = d[(d["policy"] == policy) & (d["image"] == image)].sort_values(["test", "trial"])
    return sel[column].to_numpy(float)


def run_snapshots(cfg: PortaConfig, run, label: str) -> list:
    """First and last particle sets of one run (a row of :func:`final_states`), re-run with
    the particles kept, as the (particles, weights, camera, robot, title) pairs that
    :func:`repro.plotting.porta.plot_particles` draws; two Nones for no run."""
    from repro.experiments.porta.episode import run_episode

    if run is None:
        return [None, None]
    c = replace(cfg, test_index=int(run["test"]))
    e = run_episode(c, int(run["seed"]), keep_particles=True)
    n_img = 1 + sum(e["triggered"][:-1])  # images actually processed
    rob = test_robot_pose(c)
    state = ("collapsed, correct" if run["collapsed_correct"] else "collapsed, wrong cell"
             if run["collapsed"] else "not collapsed")
    return [(e["particles"][0], e["weights"][0], e["camera"][0], rob,
             f"{label} (test {c.test_index + 1})\nafter 1 image: spread {e['spread'][0]:.2f} m²"),
            (e["particles"][n_img - 1], e["weights"][n_img - 1], e["camera"][n_img - 1], rob,
             f"after {n_img} images: error {e['error_cm'][n_img - 1]:.0f} cm,\nspread "
             f"{e['spread'][n_img - 1]:.3f} m² ({state})")]


# ------------------------------------------------------------------------------ issue 22

#: P-F3's shape: the median error may rise by at most this much from one image to the next
#: (the resolution of "no higher"; stated with the rule before the run)
RISE_TOL_CM = 2.0
NEAR_CM = 75.0  # one grid spacing: "near" the truth


def image_medians(df, policy: str, suffix: str = "") -> dict:
    """The median error (cm) over the runs of ``policy`` after each image,
    ``median_img<k>_cm<suffix>``, and the whole curve as a list, ``median_cm<suffix>``."""
    sel = df[df["policy"] == policy]
    med = sel.groupby("image")["error_cm"].median()
    out = {f"median_img{int(k)}_cm{suffix}": float(v) for k, v in med.items()}
    out[f"median_cm{suffix}"] = [float(v) for v in med.to_numpy()]
    return out


def shape_holds(names: dict, suffix: str = "", n_images: int = 8) -> bool:
    """P-F3's shape on ``names`` (:func:`image_medians`): the median after each image at most
    :data:`RISE_TOL_CM` above the one before, and after 4 images at most half the first."""
    m = [names[f"median_img{k}_cm{suffix}"] for k in range(1, n_images + 1)]
    return (all(b <= a + RISE_TOL_CM for a, b in zip(m, m[1:], strict=False))
            and m[3] <= 0.5 * m[0])


def paired_difference(df, a: str, b: str, image: int = 4) -> tuple[float, float, np.ndarray]:
    """Mean and standard error of the per-run error difference ``a`` minus ``b`` after
    ``image`` images (same test position and seed: paired), and the differences."""
    d = per_run(df, a, image, "error_cm") - per_run(df, b, image, "error_cm")
    se = float(d.std(ddof=1) / np.sqrt(len(d))) if len(d) > 1 else 0.0
    return float(d.mean()), se, d


def collapse_summary(df, policy: str, trigger_var: float, suffix: str = "") -> dict:
    """P-F4 on the runs of ``policy``: the fractions that start spread (> 0.3 m^2 after the
    first image), end collapsed (spread <= ``trigger_var``), correct (the truth's cell), both,
    and collapsed within :data:`NEAR_CM` of the truth (``frac_collapsed_near``)."""
    runs = final_states(df[df["policy"] == policy], trigger_var)
    near = runs["collapsed"] & (runs["final_error_cm"] < NEAR_CM)
    fr = {"several_at_start": runs["several_at_start"].mean(),
          "collapsed": runs["collapsed"].mean(), "correct": runs["correct"].mean(),
          "collapsed_correct": runs["collapsed_correct"].mean(), "collapsed_near": near.mean()}
    return {f"frac_{k}{suffix}": float(v) for k, v in fr.items()}


def features_for_variance(cfg: PortaConfig, fraction: float) -> int:
    """The number of PCA features that keep at least ``fraction`` of the image variance."""
    return int(np.searchsorted(appearance(cfg).pca.variance_curve(), fraction) + 1)


def offset_of(cfg: PortaConfig) -> float:
    """Distance (cm) of test pose ``cfg.test_index`` (as in the world spec) from its closest
    training point."""
    from repro.experiments.porta.scene import _world_test_pose, closest_training_pose

    pose = _world_test_pose(cfg, cfg.test_index)
    return float(100 * np.hypot(*(pose[:2] - closest_training_pose(cfg, pose)[:2])))


def offset_sweep(cfg: PortaConfig, offsets_cm, threshold: float = 1.2) -> dict:
    """P-F2 against the test pose's offset from its closest training point.

    The pose is moved along the line from the closest training point to the test pose (x, y
    and heading together, ``test_offset_scale`` = offset / the test pose's offset); at each
    offset the desk view's difference from its closest training image over the median of
    the other views (:func:`desk_view_differences`).

    Returns
    -------
    dict with ``sweep_offsets_cm``, ``sweep_ratio`` (lists) and ``crossing_offset_cm``: the
    offset at which the ratio first falls below ``threshold`` (linear between the swept
    offsets; 0 if it is below at 0, the largest offset if it never falls below).
    """
    base = offset_of(cfg)
    offs = [float(d) for d in offsets_cm]
    ratios = [desk_view_differences(replace(cfg, test_offset_scale=d / base))["train_ratio"]
              for d in offs]
    cross = offs[-1]
    for k, (d, r) in enumerate(zip(offs, ratios, strict=True)):
        if r < threshold:
            if k == 0:
                cross = 0.0
            else:
                d0, r0 = offs[k - 1], ratios[k - 1]
                cross = d0 + (r0 - threshold) / (r0 - r) * (d - d0)
            break
    return {"sweep_offsets_cm": offs, "sweep_ratio": [float(r) for r in ratios],
            "crossing_offset_cm": float(cross), "threshold_ratio": threshold}
