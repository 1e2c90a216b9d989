"""Figures for Porta, Terwijn and Kröse (2003): P-F2, P-F3, P-F4, P-C2 and the model."""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle

from repro.plotting.common import draw_world, figure_files, savefig

MIN_WIDTH_PX = 840  # README shows figures 420 px wide: save them at twice that at least
MIN_DPI = 150  # the book's figures: >= 150 dpi
#: font sizes (pt) of the chapter's figures, drawn at widths of 6.5-8 inches so that they stay
#: legible at the book's column width (about 700 px)
FONT = {"title": 10, "label": 10, "tick": 9, "legend": 9}


def save(fig, name: str, min_width_px: int = MIN_WIDTH_PX) -> None:
    """:func:`repro.plotting.common.savefig` at a dpi that makes the saved PNG at least
    ``min_width_px`` pixels wide (legible when shown scaled down), and at least
    :data:`MIN_DPI`."""
    if not figure_files():  # no file: the width that sets the dpi is not needed
        savefig(fig, name)
        return
    fig.canvas.draw()
    width_in = fig.get_tightbbox(fig.canvas.get_renderer()).width
    savefig(fig, name, dpi=max(MIN_DPI, math.ceil(min_width_px / width_in)))


def _style(ax, title=None, xlabel=None, ylabel=None):
    if title:
        ax.set_title(title, fontsize=FONT["title"])
    if xlabel:
        ax.set_xlabel(xlabel, fontsize=FONT["label"])
    if ylabel:
        ax.set_ylabel(ylabel, fontsize=FONT["label"])
    ax.tick_params(labelsize=FONT["tick"])

POLICY_STYLE = {
    "entropy": dict(color="tab:blue", marker="o", label="entropy (Fig. 1)"),
    "random": dict(color="tab:orange", marker="s", label="random pan"),
    "fixed": dict(color="tab:green", marker="^", label="fixed pan sequence"),
}
FILTER_TITLE = {"sensor": "filter proposing from eq. 5's mixture (default)",
                "action": "filter proposing from the action model (before)"}


def plot_test_vs_training(test_img, train_img, diffs=None, test_title="test image",
                          train_title="closest training point"):
    """P-F2: a test image (top) and the image at the closest training point (bottom).

    ``diffs``, optional: dict with ``pans_deg``, ``to_train``, ``change`` (per view) and
    ``k_desk``, drawn to the right: the difference of every view to its closest training image
    (the paper's comparison) and, for context, the change the moved items alone cause.
    """
    if diffs is None:
        fig, axes = plt.subplots(2, 1, figsize=(3.2, 4.8))
        img_axes = axes
    else:
        fig = plt.figure(figsize=(7.5, 4.4))
        grid = fig.add_gridspec(2, 2, width_ratios=[1.0, 1.7])
        img_axes = [fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[1, 0])]
        ax = fig.add_subplot(grid[:, 1])
        pans = np.asarray(diffs["pans_deg"])
        k = diffs["k_desk"]
        ax.bar(pans - 3, diffs["to_train"], width=6, color="tab:blue",
               label="test vs closest training image\n(the paper's comparison)")
        ax.bar(pans + 3, diffs["change"], width=6, color="tab:orange",
               label="moved items alone\n(same pose, desk unchanged vs changed)")
        for key, colour in (("to_train", "tab:blue"), ("change", "tab:orange")):
            others = np.delete(np.asarray(diffs[key]), k)
            ax.axhline(np.median(others), color=colour, lw=0.8, ls="--")
        ax.annotate("desk view", (pans[k], max(diffs["to_train"][k], diffs["change"][k])),
                    xytext=(0, 12), textcoords="offset points", ha="center",
                    fontsize=FONT["tick"], arrowprops=dict(arrowstyle="->", lw=0.8))
        _style(ax, "every view from the test pose\n(dashed: median of the other views)",
               "pan of the view (deg)", "mean |grey-level difference|")
        ax.legend(fontsize=FONT["legend"] - 1, loc="upper left")
        ax.set_ylim(0, 1.35 * max(np.max(diffs["to_train"]), np.max(diffs["change"])))
        ax.grid(alpha=0.3, axis="y")
    for ax, img, title in zip(img_axes, (test_img, train_img), (test_title, train_title),
                              strict=True):
        ax.imshow(img, cmap="gray", vmin=0, vmax=255, interpolation="nearest")
        ax.set_title(title, fontsize=FONT["tick"])
        ax.axis("off")
    fig.tight_layout()
    return fig


def plot_variance_and_eigenimages(pca, image_shape, n_show=5):
    """Variance kept vs number of features, and the first eigenimages."""
    fig = plt.figure(figsize=(7.5, 2.4))
    ax = fig.add_subplot(1, n_show + 2, (1, 2))
    curve = pca.variance_curve()[:30]
    ax.plot(np.arange(1, len(curve) + 1), curve, "k.-", ms=3)
    ax.axvline(pca.n_features, color="tab:red", lw=0.8)
    _style(ax, None, "features q", "variance kept")
    ax.set_ylim(0, 1)
    for k in range(min(n_show, pca.n_features)):
        a = fig.add_subplot(1, n_show + 2, k + 3)
        a.imshow(pca.components[:, k].reshape(image_shape), cmap="RdBu_r")
        a.set_title(f"eigenimage {k + 1}", fontsize=FONT["tick"])
        a.axis("off")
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
    ax.set_title(title, fontsize=FONT["tick"])
    ax.tick_params(labelsize=FONT["tick"] - 1)


def plot_particles(world, snapshots, grid_positions=None, ncols: int = 1):
    """P-F4: particle sets (green), camera (yellow), robot (red), 1-sigma circle.

    ``snapshots`` is a list of (particles, weights, camera_pose, robot_pose, title), drawn
    column by column (``ncols`` columns; None entries leave a panel with a note).
    """
    nrows = math.ceil(len(snapshots) / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.6 * ncols, 2.6 * nrows + 0.5),
                             squeeze=False)
    for n, snap in enumerate(snapshots):
        ax = axes[n % nrows, n // nrows]
        if snap is None:
            ax.text(0.5, 0.5, "no run qualifies", ha="center", va="center",
                    transform=ax.transAxes)
            ax.axis("off")
            continue
        p, w, cam, rob, title = snap
        _draw_particles(ax, world, p, w, cam, rob, title)
        if grid_positions is not None:
            ax.scatter(grid_positions[:, 0], grid_positions[:, 1], marker="+", s=20,
                       color="0.5", lw=0.7, label="training points")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=FONT["tick"],
               frameon=False)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    return fig


def plot_entropies(pans_deg, h, chosen, current):
    """H(u) for the 22 candidate pans at one step, chosen action marked."""
    fig, ax = plt.subplots(figsize=(6.0, 2.8))
    ax.bar(pans_deg, h, width=10, color="0.7")
    ax.bar([pans_deg[chosen]], [h[chosen]], width=10, color="tab:blue", label="selected u*")
    ax.axvline(pans_deg[current], color="tab:red", lw=0.8, label="current pan")
    lo, hi = np.nanmin(h), np.nanmax(h)
    ax.set_ylim(lo - 0.1 * (hi - lo + 1e-9), hi + 0.1 * (hi - lo + 1e-9))
    _style(ax, None, "pan of action u (deg)", "H(u)")
    ax.legend(fontsize=FONT["legend"])
    fig.tight_layout()
    return fig


def plot_bench(rows, growth=None):
    """P-C2: time per evaluation of all actions (log scale), with targets; with ``growth``
    (from :func:`repro.benchmarks.entropy.growth`) also the cost against I and J, log-log."""
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    if growth is None:
        fig, ax = plt.subplots(figsize=(7, 2.6))
    else:
        fig = plt.figure(figsize=(9.5, 5.6))
        grid = fig.add_gridspec(2, 2, height_ratios=[1.1, 1.0])
        ax_i, ax_j = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[0, 1])
        ax = fig.add_subplot(grid[1, :])
        for a, dim in ((ax_i, "I"), (ax_j, "J")):
            sizes = np.asarray(growth[f"sizes_{dim}"], float)
            for name, colour in (("literal", "tab:blue"), ("snapped", "tab:green")):
                t = np.asarray(growth[f"seconds_{dim}_{name}"]) * 1e3
                b = growth[f"exponent_{dim}_{name}"]
                a.loglog(sizes, t, "o-", color=colour, ms=4,
                         label=f"{name}: slope {b:.2f}")
            ref = 2.0 if dim == "I" else 1.0
            t0 = growth[f"seconds_{dim}_literal"][0] * 1e3
            a.loglog(sizes, t0 * (sizes / sizes[0]) ** ref, "k:", lw=0.8,
                     label=f"slope {ref:.0f} (paper)")
            a.set_xticks(sizes)
            a.xaxis.set_major_formatter(ScalarFormatter())
            a.xaxis.set_minor_formatter(NullFormatter())
            fixed = (f"J = {growth['J_fixed']}" if dim == "I"
                     else f"I = {growth['I_fixed']}")
            a.set_xlabel(f"{'particles I' if dim == 'I' else 'neighbours J'} ({fixed})")
            a.set_ylabel("CPU ms per evaluation")
            a.legend(fontsize=7)
            a.grid(alpha=0.3, which="both")
            a.set_title(f"cost growth of Fig. 1 in {dim} (worst case |Y_u| = I)", fontsize=8)
    t = np.array([r.seconds for r in rows])
    ypos = np.arange(len(rows))[::-1]
    ax.barh(ypos, t, color="tab:blue")
    for y, r in zip(ypos, rows, strict=True):
        if r.target_s is not None:
            ax.plot([r.target_s] * 2, [y - 0.4, y + 0.4], color="tab:red", lw=1.5)
    ax.axvline(0.2, color="k", ls=":", lw=0.8, label="paper: 0.2 s (Pentium IV)")
    ax.set_yticks(ypos)
    ax.set_yticklabels([r.name for r in rows], fontsize=7)
    ax.set_xscale("log")
    ax.set_xlabel("seconds per evaluation of all 22 actions (red: target; this machine)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_duplicates(pans_deg, h_literal, h_merged, change, predicted, k):
    """H(u) of Fig. 1 on a belief with resampled copies, with copies merged, and the change
    when one particle is split into ``k`` copies (measured vs log k sum_y g)."""
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(7.5, 3.0))
    pans_deg = np.asarray(pans_deg)
    for h, off, colour, label in ((h_literal, -2.5, "0.5", "Fig. 1 (as the paper)"),
                                  (h_merged, 2.5, "tab:purple", "identical particles merged")):
        ax1.bar(pans_deg + off, h, width=5, color=colour, label=label)
        u = int(np.nanargmin(h))
        ax1.plot(pans_deg[u] + off, h[u], "v", color="k", ms=6)
    _style(ax1, None, "pan of action u (deg)", "H(u)  (v: chosen)")
    ax1.legend(fontsize=FONT["legend"] - 1)
    ax2.plot(pans_deg, change, "o", color="tab:red", ms=4,
             label=f"measured, one particle\nin {k} copies")
    ax2.plot(pans_deg, predicted, "k_", ms=10, mew=1.5, label=f"log {k} x sum over Y_u of g")
    _style(ax2, None, "pan of action u (deg)", "change of H(u)")
    ax2.legend(fontsize=FONT["legend"] - 1)
    ax2.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def plot_median_curves(runs: dict, band=(0.25, 0.75)):
    """P-F3: the median position error after each image, per policy, with the band between
    the ``band`` quantiles of the runs; one panel per filter.

    ``runs`` maps a filter name (``"sensor"``, ``"action"``) to its runs (columns policy,
    image, error_cm).
    """
    fig, axes = plt.subplots(1, len(runs), figsize=(4.0 * len(runs), 3.6), sharey=True,
                             squeeze=False)
    top = 0.0
    for ax, (name, d) in zip(axes[0], runs.items(), strict=True):
        for pol, style in POLICY_STYLE.items():
            g = d[d["policy"] == pol].groupby("image")["error_cm"]
            if not len(g):
                continue
            m, lo, hi = g.median(), g.quantile(band[0]), g.quantile(band[1])
            ax.fill_between(m.index, lo.values, hi.values, color=style["color"], alpha=0.12,
                            lw=0)
            ax.plot(m.index, m.values, lw=1.5, ms=5, **style)
            top = max(top, float(hi.max()))
        _style(ax, FILTER_TITLE.get(name, name), "images processed")
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylim(0, 1.05 * top)
    _style(axes[0, 0], ylabel="position error ||c - a|| (cm)")
    axes[0, 0].legend(fontsize=FONT["legend"], title=f"median; band: {band[0]:.0%}-"
                      f"{band[1]:.0%} of runs", title_fontsize=FONT["legend"])
    fig.tight_layout()
    return fig


def plot_offset_sweep(offsets_cm, ratios, threshold, ours_cm, crossing_cm):
    """P-F2: desk view / median of the other views (test vs closest training image) against
    the test pose's offset from its training point."""
    fig, ax = plt.subplots(figsize=(6.5, 3.2))
    ax.plot(offsets_cm, ratios, "o-", color="tab:blue", lw=1.5, ms=5,
            label="desk view / median of the other 21 views")
    ax.axhline(threshold, color="k", ls=":", lw=1.0, label=f"rule: {threshold}")
    ax.axvline(ours_cm, color="tab:red", lw=1.0, label=f"our test pose ({ours_cm:.0f} cm)")
    ax.axvline(crossing_cm, color="0.5", ls="--", lw=1.0,
               label=f"falls below {threshold} at {crossing_cm:.1f} cm")
    _style(ax, None, "offset of the test pose from its closest training point (cm)",
           "difference ratio")
    ax.legend(fontsize=FONT["legend"])
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def plot_success_bars(rows: dict, paper: float = 0.95, partly: float = 0.75):
    """P-C1: success ratio after 3 movements for each labelled run set (horizontal bars),
    with the paper's value and the rule's partly threshold."""
    fig, ax = plt.subplots(figsize=(7.0, 0.42 * len(rows) + 1.2))
    names = list(rows)
    vals = [rows[n] for n in names]
    ax.barh(range(len(names)), vals, color="tab:blue", alpha=0.8)
    for k, v in enumerate(vals):
        ax.text(v + 0.01, k, f"{v:.0%}", va="center", fontsize=FONT["tick"])
    ax.set_yticks(range(len(names)), names)
    ax.invert_yaxis()
    ax.axvline(paper, color="k", ls=":", lw=1.0, label="paper: > 95%")
    ax.axvline(partly, color="0.5", ls="--", lw=1.0, label="rule's partly: 75%")
    ax.set_xlim(0, 1.12)
    _style(ax, None, "success ratio after 3 camera movements")
    ax.legend(fontsize=FONT["legend"], loc="upper right")
    fig.tight_layout()
    return fig


def animate_particles(world, episode, robot, grid_positions, name: str, title: str = ""):
    """A GIF of one run: the particles (green), the camera (yellow) and the robot (red) after
    each image (:func:`repro.plotting.common.save_animation`); returns its path.

    ``episode`` is a :func:`repro.experiments.porta.run_episode` result with the particles
    kept.
    """
    from repro.plotting.common import save_animation

    n = 1 + sum(episode["triggered"][:-1])  # images processed
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    fig.subplots_adjust(bottom=0.24, top=0.92)

    def update(k):
        ax.clear()
        for lg in fig.legends:
            lg.remove()
        _draw_particles(ax, world, episode["particles"][k], episode["weights"][k],
                        episode["camera"][k], robot,
                        f"{title}image {k + 1}: pan {episode['pan_deg'][k]:.0f}°, error "
                        f"{episode['error_cm'][k]:.0f} cm, spread {episode['spread'][k]:.2f} m²")
        ax.scatter(grid_positions[:, 0], grid_positions[:, 1], marker="+", s=20, color="0.5",
                   lw=0.7, label="training points")
        handles, labels = ax.get_legend_handles_labels()
        fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=FONT["tick"],
                   frameon=False)

    frames = [k for k in range(n) for _ in range(2)]  # each image shown twice as long
    return save_animation(fig, update, frames, name, fps=2, dpi=100)
