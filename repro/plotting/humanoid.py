"""Figures of the humanoid notebook, part 1 (Figs. 2, 3, 4, 6 and Table 1 of the paper; PnP
errors); part 2 is :mod:`repro.plotting.humanoid_walking`."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Ellipse, Rectangle

from repro.humanoid.criteria import dispersion_ellipse, image_centre
from repro.plotting.common import draw_pose, draw_world

SIDE_COLOURS = {"left": "tab:blue", "middle": "tab:green", "right": "tab:orange"}


def plot_setting(world, pose, extra, image, uv, image_scale: float, fig1=None):
    """Fig. 6 analogue: the room from above (map points, scenario-2 points, robot) and the
    robot's camera image with the visible map points reprojected as crosses."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(8.6, 3.4), gridspec_kw={"width_ratios": [1, 1.1]})
    draw_world(world, ax=a, lights=False)
    a.scatter(world.map_points[:, 0], world.map_points[:, 1], s=6, color="k", zorder=5,
              label="map points (two clusters)")
    if fig1 is not None:
        a.scatter(fig1[:, 0], fig1[:, 1], s=26, facecolor="none", edgecolor="tab:green",
                  zorder=6, label="Fig. 1 map (scenario 1)")
    a.scatter(extra[:, 0], extra[:, 1], s=6, color="tab:purple", marker="x", zorder=5,
              label="added points (scenario 2)")
    draw_pose(a, pose, label="robot camera")
    a.legend(fontsize=8, loc="lower left")
    a.set_xlabel("x (m)", fontsize=8)
    a.set_ylabel("y (m)", fontsize=8)
    a.set_title("the room from above", fontsize=9)
    b.imshow(image)
    b.scatter(uv[:, 0] * image_scale, uv[:, 1] * image_scale, marker="x", s=18, color="w",
              lw=1)
    b.set_title(f"camera image at the start, {len(uv)} reprojected map points", fontsize=9)
    b.axis("off")
    fig.tight_layout()
    return fig


def plot_pnp_errors(df):
    """Position and heading error of PnP against the pixel noise (median and quartiles)."""
    g = df[df["sigma_px"] > 0].groupby("sigma_px")
    fig, axes = plt.subplots(1, 2, figsize=(9, 3))
    for ax, col, scale, unit in ((axes[0], "pos_err_m", 100, "position error (cm)"),
                                 (axes[1], "head_err_deg", 1, "heading error (deg)")):
        q = g[col].quantile([0.25, 0.5, 0.75]).unstack() * scale
        ax.fill_between(q.index, q[0.25], q[0.75], alpha=0.3, label="quartiles")
        ax.plot(q.index, q[0.5], "o-", label="median")
        ax.set_xlabel("pixel noise sigma (px)")
        ax.set_ylabel(unit)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def _directions(ax, d, reach):
    for side, th in zip(("left", "middle", "right"), d.thetas, strict=True):
        if np.isfinite(th):
            ax.plot([0, reach * np.cos(th)], [0, reach * np.sin(th)], "--",
                    color=SIDE_COLOURS[side], lw=1.4,
                    label=f"$\\theta_{side[0]}$ = {np.degrees(th):.0f}°")


def plot_directions(panels):
    """Fig. 2 analogue: walking-plane points in camera coordinates and the three directions.

    ``panels``: list of (title, X (n, 2), Directions, left-mask or None).
    """
    ncol = min(2, len(panels))
    nrow = int(np.ceil(len(panels) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.9 * ncol, 3.7 * nrow), squeeze=False)
    for ax, (title, X, d) in zip(axes.ravel(), panels, strict=True):
        ax.scatter(X[d.left, 0], X[d.left, 1], s=7, color="0.15", label="left half (t = 1)")
        ax.scatter(X[~d.left, 0], X[~d.left, 1], s=7, facecolor="none", edgecolor="0.35",
                   label="right half")
        _directions(ax, d, 1.1 * np.max(np.hypot(X[:, 0], X[:, 1])))
        ax.plot(0, 0, "r^", ms=8)
        ax.set_aspect("equal")
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("camera x (m)", fontsize=8)
        ax.set_ylabel("camera z (m, optical axis)", fontsize=8)
        ax.legend(fontsize=8, loc="lower right")
        ax.grid(alpha=0.2)
    fig.tight_layout()
    return fig


def draw_view(ax, uv, image_size, title="", *, whole_ellipse=False, ellipse=True):
    """One synthetic view: reprojected points, the eccentricity line (image centre to the mean
    point) and the dispersion ellipse of eq 6 (semi-axes sqrt of the eigenvalues of U^T U).

    With ``whole_ellipse`` the axes extend beyond the image (grey frame) to show the whole
    ellipse; otherwise it is clipped at the image border, as on a camera image.
    """
    w, h = image_size
    frame = Rectangle((-0.5, -0.5), w, h, facecolor="0.94", edgecolor="0.3", lw=1.2)
    ax.add_patch(frame)
    lo, hi = np.array([-0.5, -0.5]), np.array([w - 0.5, h - 0.5])
    if len(uv):
        ax.scatter(uv[:, 0], uv[:, 1], marker="x", s=10, color="k", lw=0.8)
        centre, axes, ang = dispersion_ellipse(uv)
        c = image_centre(image_size)
        ax.plot([c[0], centre[0]], [c[1], centre[1]], "--", color="tab:red", lw=1.2)
        ax.plot(*c, "+", color="tab:red", ms=8)
        if ellipse and axes[0] > 0:
            e = Ellipse(centre, 2 * axes[0], 2 * axes[1], angle=np.degrees(ang), fill=False,
                        color="tab:blue", lw=1.2)
            ax.add_patch(e)
            if whole_ellipse:
                ca, sa = np.cos(ang), np.sin(ang)
                half = np.array([np.hypot(axes[0] * ca, axes[1] * sa),
                                 np.hypot(axes[0] * sa, axes[1] * ca)])
                lo, hi = np.minimum(lo, centre - half), np.maximum(hi, centre + half)
            else:
                e.set_clip_path(frame)
    pad = 0.03 * (hi - lo)
    ax.set_xlim(lo[0] - pad[0], hi[0] + pad[0])
    ax.set_ylim(hi[1] + pad[1], lo[1] - pad[1])
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for spine in ax.spines.values():
        spine.set_visible(False)
    ax.set_title(title, fontsize=8)


def plot_predicted_views(evals, image_size):
    """Fig. 4 analogue: rows left / middle / right, one column per scenario; the grey frame is
    the image, drawn inside the whole dispersion ellipse."""
    fig, axes = plt.subplots(3, len(evals), figsize=(3.9 * len(evals), 8.6))
    axes = np.atleast_2d(axes.T).T if len(evals) > 1 else axes[:, None]
    for j, (name, ev) in enumerate(evals.items()):
        for i, side in enumerate(("left", "middle", "right")):
            e, d, p = ev.C[i]
            star = " (best)" if ev.best == i else ""
            draw_view(axes[i, j], ev.views[i], image_size,
                      f"{name}, {side}{star}: e {e:.0f} px, d {d:.2f}, p {p:.0f}, "
                      f"f {ev.f[i]:.2f}", whole_ellipse=True)
    fig.tight_layout()
    return fig


def plot_weights(df, summary, pts, views, poses, image_size, eye_height):
    """Fig. 3 analogue: (a) the setting from the side, (b) normalised criteria against the
    distance, (c) weighted criteria, (d)-(f) views at max dispersion, max eccentricity and at
    the crossing."""
    fig = plt.figure(figsize=(8.8, 6.4))
    gs = fig.add_gridspec(2, 3, height_ratios=[1, 1])
    a = fig.add_subplot(gs[0, 0])
    a.scatter(pts[:, 1], pts[:, 2], s=3, color="k", label="object cloud")
    cam_y = poses[:, 1]
    a.plot(cam_y, np.full(len(cam_y), eye_height), "-", color="tab:red", lw=3, alpha=0.5,
           label=f"camera track ({len(cam_y)} poses)")
    a.plot(cam_y[0], eye_height, ">", color="tab:red")
    a.set_xlabel("y (m)")
    a.set_ylabel("height (m)")
    a.set_title("(a) lateral view of the setting", fontsize=9)
    a.legend(fontsize=8, loc="lower left")
    a.set_ylim(0, 0.85)
    for ax, suffix, title in ((fig.add_subplot(gs[0, 1]), "_n", "(b) normalised criteria"),
                              (fig.add_subplot(gs[0, 2]), "_w", "(c) weighted criteria")):
        for name, col in (("eccentricity", "e"), ("dispersion", "d"), ("population", "p")):
            ax.plot(df["distance_m"], df[col + suffix], label=name)
        ax.invert_xaxis()
        ax.set_xlabel("distance to the centroid (m)")
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3)
        for key, ls, label in (("dist_d_peak", ":", "max dispersion"),
                               ("dist_e_peak", "--", "max eccentricity"),
                               ("dist_crossing", "-.", "crossing")):
            ax.axvline(summary[key], color="0.5", ls=ls, lw=0.8, label=label)
        ax.legend(fontsize=8)
    for k, (key, title) in enumerate((("i_d_peak", "(d) maximum dispersion"),
                                      ("i_e_peak", "(e) maximum eccentricity"),
                                      ("i_crossing", "(f) crossing"))):
        ax = fig.add_subplot(gs[1, k])
        i = summary[key]
        row = df.iloc[i]
        draw_view(ax, views[i], image_size, f"{title}\n{row['distance_m']:.2f} m: e "
                  f"{row['e']:.0f} px, d {row['d']:.2f}, p {row['p']:.0f}", ellipse=False)
    fig.tight_layout()
    return fig


def plot_table1(t1, ours):
    """Table 1: printed goodness, goodness recomputed from the printed criteria (with its
    range under input rounding), and ours on the simulated scenarios."""
    fig, axes = plt.subplots(1, 2, figsize=(8.2, 3.2), sharey=True)
    for ax, sc in zip(axes, (1, 2), strict=True):
        rows = t1[t1["scenario"] == sc]
        x = np.arange(3)
        ax.bar(x - 0.27, rows["f_printed"], 0.25, label="paper, printed", color="0.6")
        ax.bar(x, rows["f_recomputed"], 0.25, label="paper's e, d, p recomputed",
               color="tab:blue", yerr=[rows["f_recomputed"] - rows["f_min"],
                                       rows["f_max"] - rows["f_recomputed"]], capsize=3)
        ax.bar(x + 0.27, ours[sc], 0.25, label="our scenario", color="tab:green")
        for k, ok in enumerate(rows["follows_within_rounding"]):
            if not ok:
                ax.annotate("does not follow", (k - 0.14, rows["f_printed"].iloc[k] + 0.03),
                            fontsize=8, color="tab:red", ha="center")
        ax.set_xticks(x, ["left", "middle", "right"])
        ax.set_title(f"scenario {sc}", fontsize=9)
        ax.grid(alpha=0.3, axis="y")
    axes[0].set_ylabel("goodness f")
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    return fig
