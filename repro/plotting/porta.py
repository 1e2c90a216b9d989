"""Figures for Porta, Terwijn and Kröse (2003): P-F2, P-F3, P-F4, P-C2 and the model."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle

from repro.plotting.common import draw_world

POLICY_STYLE = {
    "entropy": dict(color="tab:blue", marker="o", label="entropy (Fig. 1)"),
    "random": dict(color="tab:orange", marker="s", label="random pan"),
    "fixed": dict(color="tab:green", marker="^", label="fixed pan sequence"),
}


def plot_test_vs_training(test_img, train_img, test_title="test image",
                          train_title="closest training point"):
    """P-F2: a test image (top) and the image at the closest training point (bottom)."""
    fig, axes = plt.subplots(2, 1, figsize=(3.2, 4.8))
    for ax, img, title in zip(axes, (test_img, train_img), (test_title, train_title),
                              strict=True):
        ax.imshow(img, cmap="gray", vmin=0, vmax=255, interpolation="nearest")
        ax.set_title(title, fontsize=8)
        ax.axis("off")
    fig.tight_layout()
    return fig


def plot_variance_and_eigenimages(pca, image_shape, n_show=5):
    """Variance kept vs number of features, and the first eigenimages."""
    fig = plt.figure(figsize=(9, 2.6))
    ax = fig.add_subplot(1, n_show + 2, (1, 2))
    curve = pca.variance_curve()[:30]
    ax.plot(np.arange(1, len(curve) + 1), curve, "k.-", ms=3)
    ax.axvline(pca.n_features, color="tab:red", lw=0.8)
    ax.set_xlabel("features q")
    ax.set_ylabel("variance kept")
    ax.set_ylim(0, 1)
    for k in range(min(n_show, pca.n_features)):
        a = fig.add_subplot(1, n_show + 2, k + 3)
        a.imshow(pca.components[:, k].reshape(image_shape), cmap="RdBu_r")
        a.set_title(f"eigenimage {k + 1}", fontsize=7)
        a.axis("off")
    fig.tight_layout()
    return fig


def plot_error_curves(df, tests=(0, 1)):
    """P-F3: mean and std of ||c - a|| (cm) vs number of processed images, per policy.

    ``df`` has columns policy, test, image, error_cm (one row per run and image).
    """
    panels = [("both test positions", df)] + [(f"test position {t + 1}", df[df["test"] == t])
                                             for t in tests]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.0 * len(panels), 3.2), sharey=True)
    for ax, (title, d) in zip(axes, panels, strict=True):
        for pol, style in POLICY_STYLE.items():
            g = d[d["policy"] == pol].groupby("image")["error_cm"]
            if not len(g):
                continue
            m, s = g.mean(), g.std(ddof=0)
            off = {"entropy": -0.1, "random": 0.0, "fixed": 0.1}[pol]
            ax.errorbar(m.index + off, m.values, yerr=s.values, capsize=2, lw=1.2, ms=4,
                        **style)
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("images processed")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("position error ||c - a|| (cm)")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_success(df):
    """Success ratio (closest training point of estimate == of truth) vs images, per policy."""
    fig, ax = plt.subplots(figsize=(4.2, 3.0))
    for pol, style in POLICY_STYLE.items():
        g = df[df["policy"] == pol].groupby("image")["success"].mean()
        if len(g):
            ax.plot(g.index, g.values, lw=1.2, ms=4, **style)
    ax.axhline(0.95, color="k", ls=":", lw=0.8, label="paper: > 95% after 3 moves")
    ax.axvline(4, color="0.6", lw=0.6)
    ax.set_xlabel("images processed")
    ax.set_ylabel("success ratio")
    ax.set_ylim(0, 1.02)
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def _draw_particles(ax, world, particles, weights, camera, robot, title):
    draw_world(ax=ax, world=world, people=False, lights=False)
    x, y, th = particles.T
    size = 0.18
    ax.quiver(x, y, np.cos(th) * size, np.sin(th) * size, color="tab:green", angles="xy",
              scale_units="xy", scale=1, width=0.004, alpha=0.8, label="particles")
    ax.scatter(x, y, s=4, color="tab:green")
    ax.quiver([camera[0]], [camera[1]], [np.cos(camera[2]) * 0.5], [np.sin(camera[2]) * 0.5],
              color="gold", angles="xy", scale_units="xy", scale=1, width=0.012,
              edgecolor="k", linewidth=0.5, label="camera", zorder=6)
    ax.quiver([robot[0]], [robot[1]], [np.cos(robot[2]) * 0.4], [np.sin(robot[2]) * 0.4],
              color="tab:red", angles="xy", scale_units="xy", scale=1, width=0.012,
              label="robot", zorder=6)
    mu = weights @ particles[:, :2]
    sd = np.sqrt(weights @ ((particles[:, :2] - mu) ** 2).sum(axis=1))
    ax.add_patch(Circle(mu, sd, fill=False, color="k", lw=1.0, label="1-sigma of particles"))
    ax.set_title(title, fontsize=9)


def plot_particles(world, snapshots, grid_positions=None):
    """P-F4: particle sets (green), camera (yellow), robot (red), 1-sigma circle.

    ``snapshots`` is a list of (particles, weights, camera_pose, robot_pose, title).
    """
    fig, axes = plt.subplots(len(snapshots), 1, figsize=(7.0, 2.9 * len(snapshots)))
    axes = np.atleast_1d(axes)
    for ax, (p, w, cam, rob, title) in zip(axes, snapshots, strict=True):
        _draw_particles(ax, world, p, w, cam, rob, title)
        if grid_positions is not None:
            ax.scatter(grid_positions[:, 0], grid_positions[:, 1], marker="+", s=20,
                       color="0.5", lw=0.7, label="training points")
    axes[0].legend(fontsize=6, loc="upper right", ncol=3)
    fig.tight_layout()
    return fig


def plot_entropies(pans_deg, h, chosen, current):
    """H(u) for the 22 candidate pans at one step, chosen action marked."""
    fig, ax = plt.subplots(figsize=(5, 2.4))
    ax.bar(pans_deg, h, width=10, color="0.7")
    ax.bar([pans_deg[chosen]], [h[chosen]], width=10, color="tab:blue", label="selected u*")
    ax.axvline(pans_deg[current], color="tab:red", lw=0.8, label="current pan")
    lo, hi = np.nanmin(h), np.nanmax(h)
    ax.set_ylim(lo - 0.1 * (hi - lo + 1e-9), hi + 0.1 * (hi - lo + 1e-9))
    ax.set_xlabel("pan of action u (deg)")
    ax.set_ylabel("H(u)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_bench(rows):
    """P-C2: time per evaluation of all actions (log scale), with targets."""
    fig, ax = plt.subplots(figsize=(7, 2.6))
    names = [r.name for r in rows]
    t = np.array([r.seconds for r in rows])
    ypos = np.arange(len(rows))[::-1]
    ax.barh(ypos, t, color="tab:blue")
    for y, r in zip(ypos, rows, strict=True):
        if r.target_s is not None:
            ax.plot([r.target_s] * 2, [y - 0.4, y + 0.4], color="tab:red", lw=1.5)
    ax.axvline(0.2, color="k", ls=":", lw=0.8, label="paper: 0.2 s (Pentium IV)")
    ax.set_yticks(ypos)
    ax.set_yticklabels(names, fontsize=7)
    ax.set_xscale("log")
    ax.set_xlabel("seconds per evaluation of all 22 actions (red: target)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig
