"""Figures for Kröse, Vlassis and Bunschoten (2002): K-F1, K-F2, K-F3, K-C1, K-M2 and the model.

Every figure is at most 7.5 in wide with fonts of 8-9 pt, so that saved at 150 dpi and shown
at the book's column width (about 780 px) its text stays legible.
"""

from __future__ import annotations

import functools

import matplotlib.pyplot as plt
import numpy as np

from repro.plotting.common import draw_world

METHOD_STYLE = {
    "pca": dict(color="tab:blue", marker="o", label="PCA"),
    "supervised": dict(color="tab:red", marker="s", label="supervised"),
}
WIDTH = 7.5  # inches
STYLE = {"font.size": 9, "axes.titlesize": 9, "axes.labelsize": 9, "legend.fontsize": 8,
         "xtick.labelsize": 8, "ytick.labelsize": 8}


def styled(fn):
    """Draw ``fn``'s figure with :data:`STYLE`."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with plt.rc_context(STYLE):
            return fn(*args, **kwargs)

    return wrapper


@styled
def plot_scene(world_test, train_pos, run, moves, panoramas):
    """The world with the training grid, one test run, the moved objects and panoramas.

    ``moves`` maps object name -> (old centre, new centre); ``panoramas`` is a list of
    (grey image, title).
    """
    fig = plt.figure(figsize=(WIDTH, 5.0 + 0.7 * len(panoramas)), layout="constrained")
    gs = fig.add_gridspec(1 + len(panoramas), 1, height_ratios=[5.0] + [0.7] * len(panoramas))
    ax = fig.add_subplot(gs[0])
    draw_world(world_test, ax=ax, people=False)
    ax.scatter(train_pos[:, 0], train_pos[:, 1], marker="+", s=18, color="0.35", lw=0.7,
               label=f"training grid ({len(train_pos)} images)")
    ax.plot(run["positions"][:, 0], run["positions"][:, 1], ".-", color="tab:red", ms=3,
            lw=0.8, label=f"test run ({len(run['positions'])} images)")
    for p in range(run["people"].shape[1]):
        ax.plot(run["people"][:, p, 0], run["people"][:, p, 1], color="tab:purple", lw=0.6,
                alpha=0.5, label="people (paths)" if p == 0 else None)
    for k, (old, new) in enumerate(moves.values()):
        ax.annotate("", xy=new, xytext=old, arrowprops=dict(arrowstyle="->", color="tab:orange",
                                                            lw=1.2))
        ax.plot(*old, "x", color="tab:orange", ms=5,
                label="moved objects (from x)" if k == 0 else None)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3, frameon=False)
    ax.set_title("world (test time), training grid and one test run")
    for i, (img, title) in enumerate(panoramas):
        a = fig.add_subplot(gs[1 + i])
        a.imshow(img, cmap="gray", vmin=0, vmax=255, interpolation="nearest", aspect="auto")
        a.set_title(title, fontsize=8)
        a.axis("off")
    return fig


@styled
def plot_eigenimages(pca, image_shape, q_max=10, n_show=6):
    """K-F1: variance kept against q, and the first eigenimages as panoramas."""
    fig = plt.figure(figsize=(WIDTH, 0.7 * n_show + 0.8))
    gs = fig.add_gridspec(n_show, 2, width_ratios=[1, 2.2])
    ax = fig.add_subplot(gs[:, 0])
    curve = pca.variance_curve()[:pca.n_features]
    q = np.arange(1, len(curve) + 1)
    ax.plot(q, curve, "k.-", ms=4, label="variance kept")
    ax.axvspan(0.5, q_max + 0.5, color="0.9", zorder=0, label=f"q = 1..{q_max} studied")
    ax.set_xlabel("number of features q")
    ax.set_ylabel("fraction of variance kept")
    ax.set_ylim(0, 1)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    for k in range(n_show):
        a = fig.add_subplot(gs[k, 1])
        v = pca.components[:, k].reshape(image_shape)
        m = np.abs(v).max()
        a.imshow(v, cmap="RdBu_r", vmin=-m, vmax=m, interpolation="nearest", aspect="auto")
        share = pca.explained_variance[k] / pca.explained_variance.sum()
        a.set_title(f"eigenimage {k + 1} ({share:.1%} of the variance; red +, blue -)",
                    fontsize=8, pad=2)
        a.axis("off")
    fig.tight_layout()
    return fig


@styled
def plot_components(pca, sup, image_shape, n_show=3):
    """The first columns of the supervised W beside the eigenimages, as panoramas."""
    fig, axes = plt.subplots(n_show, 2, figsize=(WIDTH, 0.8 * n_show + 0.4))
    for k in range(n_show):
        for j, (v, name) in enumerate(((pca.components[:, k], "PCA"),
                                       (sup.components[:, k], "supervised"))):
            a = axes[k, j]
            img = v.reshape(image_shape)
            m = np.abs(img).max()
            a.imshow(img, cmap="RdBu_r", vmin=-m, vmax=m, interpolation="nearest",
                     aspect="auto")
            a.set_title(f"{name}, column {k + 1}", fontsize=8, pad=2)
            a.axis("off")
    fig.tight_layout()
    return fig


@styled
def plot_posterior(world, panels, train_pos):
    """The closed-form p(x | y) = sum_n w_n(y) g_x(x - x_n) for one test image, per projection.

    ``panels``: list of (title, weights w (N,), true position).  Each training position is
    drawn with its mixture weight (colour, log scale; size grows with the weight); g_x is a
    Gaussian of width h around each.
    """
    from matplotlib.colors import LogNorm

    fig, axes = plt.subplots(len(panels), 1, figsize=(WIDTH, 3.4 * len(panels)),
                             layout="constrained")
    for ax, (title, w, truth) in zip(np.atleast_1d(axes), panels, strict=True):
        draw_world(world, ax=ax, people=False, lights=False)
        ax.scatter(train_pos[:, 0], train_pos[:, 1], marker="+", s=6, color="0.6", lw=0.5,
                   label="training position")
        show = w > 1e-4
        order = np.argsort(w[show])
        sc = ax.scatter(train_pos[show][order, 0], train_pos[show][order, 1],
                        c=w[show][order], s=15 + 150 * np.sqrt(w[show][order]), cmap="viridis",
                        norm=LogNorm(1e-4, 1.0), edgecolor="k", lw=0.4, zorder=4,
                        label="weight > 1e-4")
        ax.plot(*truth, "r*", ms=12, mec="k", label="true position", zorder=5)
        ax.set_title(title.replace("pca", "PCA", 1))
        ax.legend(loc="upper right", fontsize=7)
    fig.colorbar(sc, ax=np.atleast_1d(axes).tolist(), shrink=0.8, label="weight w_n(y)")
    return fig


CURVES = {"loo": ("-", "training, leave-one-out", "k"),
          "noisy": (":", "noisy held-out training images", "tab:purple"),
          "test": ("--", "test runs (median)", "tab:red"),
          "test_mean": ("-.", "test runs, loss of the posterior mean", "tab:orange")}


@styled
def plot_kernel_width(scans, chosen, argmins, qs=(1, 2, 3, 5, 10)):
    """K-F3: risk against h for several q on several kinds of held-out data; the best h per q.

    ``scans``: curve name (keys of :data:`CURVES`) -> DataFrame (q, h, risk);
    ``chosen``: q -> the width used (training data only); ``argmins``: curve name -> list of
    the best h for q = 1, 2, ...
    """
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(WIDTH, 4.6), layout="constrained",
                                  gridspec_kw={"width_ratios": [1.6, 1]})
    colors = plt.cm.viridis(np.linspace(0, 0.9, len(qs)))
    for c, q in zip(colors, qs, strict=True):
        for name, (ls, _, _) in CURVES.items():
            d = scans[name][scans[name]["q"] == q].sort_values("h")
            ax.plot(d["h"], d["risk"], ls, color=c, lw=1.3 if ls == "-" else 1.0,
                    label=f"q = {q}" if name == "loo" else None)
        d = scans["loo"][scans["loo"]["q"] == q].set_index("h")
        ax.plot([chosen[q]], [d.loc[chosen[q], "risk"]], "o", color=c, mec="k", ms=5)
    for ls, label, _ in CURVES.values():
        ax.plot([], [], "k" + ls, label=label)
    ax.plot([], [], "ko", label="width used")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("kernel width h (feature units and m)")
    ax.set_ylabel("expected localization error (m²)")
    ax.set_title("risk against h, PCA features")
    ax.grid(alpha=0.3, which="both")
    q_all = sorted(chosen)
    for name, (ls, label, color) in CURVES.items():
        ax2.plot(q_all, argmins[name], ls, color=color, marker=".", lw=1.0, label=label)
    ax2.plot(q_all, [chosen[q] for q in q_all], "o", color="tab:green", mfc="none", ms=7,
             label="used (training, largest within 1%)")
    ax2.set_yscale("log")
    ax2.set_xlabel("q")
    ax2.set_xticks(q_all)
    ax2.set_ylabel("best h")
    ax2.set_title("best width per q")
    ax2.grid(alpha=0.3, which="both")
    h1, l1 = ax.get_legend_handles_labels()
    ax.legend(h1, l1, loc="upper center", bbox_to_anchor=(0.5, -0.17), ncol=3, fontsize=7,
              frameon=False)
    ax2.legend(loc="upper center", bbox_to_anchor=(0.5, -0.17), ncol=1, fontsize=7,
               frameon=False)
    return fig


@styled
def plot_risk_vs_q(curves):
    """K-F2: expected localization error against q; training (LOO) and test (median, IQR)."""
    fig, axes = plt.subplots(1, 2, figsize=(WIDTH, 3.3), sharey=True)
    for ax, (col, title) in zip(axes, (("train_loo", "training set, leave-one-out"),
                                       ("test_median", "test runs (median, quartiles)")),
                                strict=True):
        for m, style in METHOD_STYLE.items():
            d = curves[curves["method"] == m].sort_values("q")
            ax.plot(d["q"], d[col], lw=1.3, ms=4, **style)
            if col == "test_median":
                ax.fill_between(d["q"], d["test_q25"], d["test_q75"], color=style["color"],
                                alpha=0.15)
        ax.set_yscale("log")
        ax.set_xlabel("number of features q")
        ax.set_title(title)
        ax.grid(alpha=0.3, which="both")
        ax.set_xticks(sorted(curves["q"].unique()))
    axes[0].set_ylabel("expected localization error R (m²)")
    axes[0].legend()
    fig.tight_layout()
    return fig


DECIDING_STYLE = {
    "default": dict(color="tab:red", marker="o", label="default (clean training renders)"),
    "dist": dict(color="tab:orange", marker="s", label="training with the test's disturbances"),
    "sel": dict(color="tab:green", marker="^", label="held-out model selection"),
    "both": dict(color="tab:purple", marker="D", label="both"),
    "control": dict(color="0.4", marker="x", ls=":", label="control: random projection"),
}


@styled
def plot_c1(df, deciding=None, control=None):
    """K-C1: relative change of the test risk, supervised vs PCA, per q and run (left); with
    ``deciding`` (the K-C1/deciding results) and ``control`` (the control's K-C1 results),
    the median over runs for every training set and model selection (right)."""
    p = df.pivot_table(index=["seed", "q"], columns="method", values="test_risk").reset_index()
    p["rel"] = (p["supervised"] - p["pca"]) / p["pca"]
    tr = df.groupby(["q", "method"])["train_loo"].first().unstack()
    rel_tr = (tr["supervised"] - tr["pca"]) / tr["pca"]
    right = deciding is not None
    fig, axes = plt.subplots(1, 2 if right else 1, figsize=(WIDTH, 3.5), sharey=right,
                             squeeze=False)
    ax = axes[0, 0]
    rng = np.random.default_rng(0)
    ax.scatter(p["q"] + rng.uniform(-0.15, 0.15, len(p)), p["rel"], s=10, color="0.5",
               alpha=0.7, label="one test run")
    med = p.groupby("q")[["pca", "supervised"]].median()
    ax.plot(med.index, (med["supervised"] - med["pca"]) / med["pca"], "o-", color="tab:red",
            label="test, median over runs")
    ax.plot(rel_tr.index, rel_tr.values, "s--", color="tab:green", mfc="none",
            label="training, leave-one-out")
    ax.set_title("default: below 0, supervised is better")
    qs = sorted(p["q"].unique())
    if right:
        a2 = axes[0, 1]
        series = {"default": (med["supervised"] - med["pca"]) / med["pca"]}
        series.update({k: deciding[f"{k}_rel_change_test_by_q"] for k in ("dist", "sel",
                                                                          "both")})
        if control is not None:
            series["control"] = control["rel_change_test_by_q"]
        for k, v in series.items():
            a2.plot(qs, np.asarray(v, float), lw=1.1, ms=4, **{"ls": "-", **DECIDING_STYLE[k]})
        a2.set_title("test, median over runs")
        a2.set_xlabel("number of features q")
        a2.set_xticks(qs)
        a2.axhline(0, color="k", lw=0.8)
        a2.grid(alpha=0.3)
        a2.legend(fontsize=7)
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xlabel("number of features q")
    ax.set_ylabel("(R_supervised - R_PCA) / R_PCA")
    ax.set_xticks(qs)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


@styled
def plot_markov(world, markov_df, seed, train_pos):
    """K-M2: one run's true path and posterior means (top); error per step over runs (below)."""
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(WIDTH, 7.4), layout="constrained",
                                  gridspec_kw={"height_ratios": [1.25, 1]})
    draw_world(world, ax=ax, people=False, lights=False)
    ax.scatter(train_pos[:, 0], train_pos[:, 1], marker="+", s=6, color="0.6", lw=0.5,
               label="training position")
    run = markov_df[markov_df["seed"] == seed]
    truth = run[run["method"] == "pca"]
    ax.plot(truth["true_x"], truth["true_y"], "k-", lw=1.5, label="true path")
    for m, style in METHOD_STYLE.items():
        d = run[run["method"] == m]
        ax.plot(d["est_x"], d["est_y"], ".-", color=style["color"], ms=3, lw=0.7,
                label=f"posterior mean, {style['label']}")
    ax.plot(truth["true_x"].iloc[0], truth["true_y"].iloc[0], "go", ms=7, label="start")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=3, frameon=False)
    ax.set_title(f"run with seed {seed} (unknown start)")
    styles = {**METHOD_STYLE, "none": dict(color="0.45", label="no observations (map, odometry)")}
    for m, style in styles.items():
        if not (markov_df["method"] == m).any():
            continue
        g = markov_df[markov_df["method"] == m].groupby("step")["error_m"]
        med, lo, hi = g.median(), g.quantile(0.25), g.quantile(0.75)
        ax2.plot(med.index, med.values, color=style["color"], lw=1.3, label=style["label"],
                 ls="--" if m == "none" else "-")
        ax2.fill_between(med.index, lo.values, hi.values, color=style["color"], alpha=0.15)
    ax2.axhline(0.5, color="k", ls=":", lw=0.8, label="grid spacing 0.5 m")
    ax2.set_yscale("log")
    ax2.set_xlabel("image (step along the path)")
    ax2.set_ylabel("|posterior mean - truth| (m)")
    ax2.set_title(f"median and quartiles over {markov_df['seed'].nunique()} runs")
    ax2.grid(alpha=0.3, which="both")
    ax2.legend()
    return fig


@styled
def animate_posterior(world, grid, rows, train_pos, method: str = "pca", every: int = 2):
    """The Markov belief over the localization grid along one run (K-M2), one frame per
    ``every`` images, for the filter with ``method`` features.

    ``rows``: :func:`repro.experiments.krose.study.markov_trial` rows with ``belief``.
    Returns ``(fig, update, frames)`` for :func:`repro.plotting.common.save_animation`.
    """
    from matplotlib.colors import LogNorm

    run = [r for r in rows if r["method"] == method]
    n = len(run)
    dx, dy = grid.xs[1] - grid.xs[0], grid.ys[1] - grid.ys[0]
    ext = (grid.xs[0] - dx / 2, grid.xs[-1] + dx / 2, grid.ys[0] - dy / 2, grid.ys[-1] + dy / 2)
    fig, ax = plt.subplots(figsize=(6.4, 4.3))
    draw_world(world, ax=ax, people=False, lights=False)
    im = ax.imshow(np.full(grid.free.shape, np.nan), origin="lower", extent=ext,
                   cmap="magma_r", norm=LogNorm(1e-4, 1.0), interpolation="nearest", zorder=1)
    path, = ax.plot([], [], "-", color="0.3", lw=0.8, label="true path so far", zorder=5)
    truth, = ax.plot([], [], "c*", ms=12, mec="k", label="true position", zorder=6)
    est, = ax.plot([], [], "o", mfc="none", mec=METHOD_STYLE[method]["color"], ms=10, mew=2,
                   label="posterior mean", zorder=6)
    title = ax.set_title("")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3, frameon=False)
    fig.colorbar(im, ax=ax, fraction=0.035, pad=0.02, label="belief / its largest value")
    fig.tight_layout()

    def update(k):
        r = run[k]
        b = np.asarray(r["belief"], float)
        img = np.where(grid.free, b / max(b.max(), 1e-300), np.nan)
        im.set_data(np.where(img > 0, img, np.nan))
        truth.set_data([r["true_x"]], [r["true_y"]])
        est.set_data([r["est_x"]], [r["est_y"]])
        path.set_data([q["true_x"] for q in run[:k + 1]], [q["true_y"] for q in run[:k + 1]])
        title.set_text(f"{METHOD_STYLE[method]['label']} features (q = 5), image {k + 1} of "
                       f"{n}: error {r['error_m']:.2f} m")
        return []

    return fig, update, list(range(0, n, every)) + ([n - 1] if (n - 1) % every else [])


@styled
def plot_brute_force(cases):
    """K-M1: closed-form expected loss against the numerical integral, one dot per case."""
    fig, ax = plt.subplots(figsize=(3.8, 3.4))
    a = np.array([c[0] for c in cases])
    b = np.array([c[1] for c in cases])
    ax.loglog(a, b, "o", ms=5, label="one sample")
    lim = [min(a.min(), b.min()) * 0.8, max(a.max(), b.max()) * 1.2]
    ax.plot(lim, lim, "k-", lw=0.6, label="equal")
    ax.set_xlabel("closed form E|x - x*|² (m²)")
    ax.set_ylabel("numerical integral of eq 5 (m²)")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    fig.tight_layout()
    return fig


__all__ = ["plot_scene", "plot_eigenimages", "plot_components", "plot_posterior",
           "plot_kernel_width", "plot_risk_vs_q", "plot_c1", "plot_markov", "plot_brute_force",
           "animate_posterior", "STYLE", "WIDTH"]
