"""Figures for Kröse, Vlassis and Bunschoten (2002): K-F1, K-F2, K-F3, K-C1, K-M2 and the model."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from repro.plotting.common import draw_world

METHOD_STYLE = {
    "pca": dict(color="tab:blue", marker="o", label="PCA"),
    "supervised": dict(color="tab:red", marker="s", label="supervised"),
}


def plot_scene(world_test, train_pos, run, moves, panoramas):
    """The world with the training grid, one test run, the moved objects and panoramas.

    ``moves`` maps object name -> (old centre, new centre); ``panoramas`` is a list of
    (grey image, title).
    """
    fig = plt.figure(figsize=(10, 4.2 + 0.9 * len(panoramas)))
    gs = fig.add_gridspec(1 + len(panoramas), 1, height_ratios=[4.2] + [0.9] * len(panoramas))
    ax = fig.add_subplot(gs[0])
    draw_world(world_test, ax=ax, people=False)
    ax.scatter(train_pos[:, 0], train_pos[:, 1], marker="+", s=18, color="0.35", lw=0.7,
               label=f"training grid ({len(train_pos)} images)")
    ax.plot(run["positions"][:, 0], run["positions"][:, 1], ".-", color="tab:red", ms=3,
            lw=0.8, label=f"test run ({len(run['positions'])} images)")
    for p in range(run["people"].shape[1]):
        ax.plot(run["people"][:, p, 0], run["people"][:, p, 1], color="tab:purple", lw=0.6,
                alpha=0.5, label="people" if p == 0 else None)
    for k, (old, new) in enumerate(moves.values()):
        ax.annotate("", xy=new, xytext=old, arrowprops=dict(arrowstyle="->", color="tab:orange",
                                                            lw=1.2))
        ax.plot(*old, "x", color="tab:orange", ms=5, label="moved objects" if k == 0 else None)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    ax.set_title("world (test time), training grid and one test run", fontsize=9)
    for i, (img, title) in enumerate(panoramas):
        a = fig.add_subplot(gs[1 + i])
        a.imshow(img, cmap="gray", vmin=0, vmax=255, interpolation="nearest", aspect="auto")
        a.set_title(title, fontsize=8)
        a.axis("off")
    fig.tight_layout()
    return fig


def plot_eigenimages(pca, image_shape, q_max=10, n_show=6):
    """K-F1: variance kept against q, and the first eigenimages as panoramas."""
    fig = plt.figure(figsize=(10, 0.75 * n_show + 0.6))
    gs = fig.add_gridspec(n_show, 2, width_ratios=[1, 2.6])
    ax = fig.add_subplot(gs[:, 0])
    curve = pca.variance_curve()[:pca.n_features]
    q = np.arange(1, len(curve) + 1)
    ax.plot(q, curve, "k.-", ms=4)
    ax.axvspan(0.5, q_max + 0.5, color="0.9", zorder=0, label=f"q = 1..{q_max} studied")
    ax.set_xlabel("number of features q")
    ax.set_ylabel("fraction of variance kept")
    ax.set_ylim(0, 1)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    for k in range(n_show):
        a = fig.add_subplot(gs[k, 1])
        v = pca.components[:, k].reshape(image_shape)
        m = np.abs(v).max()
        a.imshow(v, cmap="RdBu_r", vmin=-m, vmax=m, interpolation="nearest", aspect="auto")
        share = pca.explained_variance[k] / pca.explained_variance.sum()
        a.set_title(f"eigenimage {k + 1} ({share:.1%} of the variance)", fontsize=7, pad=2)
        a.axis("off")
    fig.tight_layout()
    return fig


def plot_components(pca, sup, image_shape, n_show=3):
    """The first columns of the supervised W beside the eigenimages, as panoramas."""
    fig, axes = plt.subplots(n_show, 2, figsize=(10, 0.8 * n_show + 0.4))
    for k in range(n_show):
        for j, (v, name) in enumerate(((pca.components[:, k], "PCA"),
                                       (sup.components[:, k], "supervised"))):
            a = axes[k, j]
            img = v.reshape(image_shape)
            m = np.abs(img).max()
            a.imshow(img, cmap="RdBu_r", vmin=-m, vmax=m, interpolation="nearest",
                     aspect="auto")
            a.set_title(f"{name}, column {k + 1}", fontsize=7, pad=2)
            a.axis("off")
    fig.tight_layout()
    return fig


def plot_posterior(world, panels, train_pos):
    """The closed-form p(x | y) = sum_n w_n(y) g_x(x - x_n) for one test image, per projection.

    ``panels``: list of (title, weights w (N,), true position).  Each training position is
    drawn with its mixture weight (colour, log scale; size grows with the weight); g_x is a
    Gaussian of width h around each.
    """
    from matplotlib.colors import LogNorm

    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 3.8))
    for ax, (title, w, truth) in zip(np.atleast_1d(axes), panels, strict=True):
        draw_world(world, ax=ax, people=False, lights=False)
        ax.scatter(train_pos[:, 0], train_pos[:, 1], marker="+", s=6, color="0.6", lw=0.5)
        show = w > 1e-4
        order = np.argsort(w[show])
        sc = ax.scatter(train_pos[show][order, 0], train_pos[show][order, 1],
                        c=w[show][order], s=15 + 150 * np.sqrt(w[show][order]), cmap="viridis",
                        norm=LogNorm(1e-4, 1.0), edgecolor="k", lw=0.4, zorder=4)
        ax.plot(*truth, "r*", ms=12, mec="k", label="true position", zorder=5)
        ax.set_title(title, fontsize=9)
        ax.legend(fontsize=7, loc="upper right")
    fig.colorbar(sc, ax=np.atleast_1d(axes).tolist(), shrink=0.8, label="weight w_n(y)")
    return fig


def plot_kernel_width(scan, test_scan, chosen, best, qs=(1, 2, 3, 5, 10)):
    """K-F3: risk against h for several q (training LOO solid, test median dashed); h per q."""
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(10, 3.6),
                                  gridspec_kw={"width_ratios": [2, 1]})
    colors = plt.cm.viridis(np.linspace(0, 0.9, len(qs)))
    tmed = test_scan.groupby(["q", "h"])["test_risk"].median().reset_index()
    for c, q in zip(colors, qs, strict=True):
        d = scan[scan["q"] == q]
        ax.plot(d["h"], d["loo_risk"], "-", color=c, lw=1.4, label=f"q = {q}")
        t = tmed[tmed["q"] == q]
        if len(t):
            ax.plot(t["h"], t["test_risk"], "--", color=c, lw=1.0)
        ax.plot([chosen[q]], [d.set_index("h").loc[chosen[q], "loo_risk"]], "o", color=c,
                mec="k", ms=5)
    ax.plot([], [], "k-", label="training, leave-one-out")
    ax.plot([], [], "k--", label="test runs (median)")
    ax.plot([], [], "ko", label="width used")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("kernel width h (feature units and m)")
    ax.set_ylabel("expected localization error (m²)")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, ncol=2)
    q_all = sorted(chosen)
    ax2.plot(q_all, [best[q] for q in q_all], "k.-", label="minimum of the LOO risk")
    ax2.plot(q_all, [chosen[q] for q in q_all], "o-", color="tab:green", mfc="none",
             label="used (largest within 1%)")
    ax2.set_yscale("log")
    ax2.set_xlabel("q")
    ax2.set_ylabel("best h")
    ax2.grid(alpha=0.3, which="both")
    ax2.legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_risk_vs_q(curves):
    """K-F2: expected localization error against q; training (LOO) and test (median, IQR)."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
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
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3, which="both")
        ax.set_xticks(sorted(curves["q"].unique()))
    axes[0].set_ylabel("expected localization error R (m²)")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_c1(df):
    """K-C1: relative change of the test risk, supervised vs PCA, per q and run."""
    p = df.pivot_table(index=["seed", "q"], columns="method", values="test_risk").reset_index()
    p["rel"] = (p["supervised"] - p["pca"]) / p["pca"]
    tr = df.groupby(["q", "method"])["train_loo"].first().unstack()
    rel_tr = (tr["supervised"] - tr["pca"]) / tr["pca"]
    fig, ax = plt.subplots(figsize=(7, 3.4))
    rng = np.random.default_rng(0)
    ax.scatter(p["q"] + rng.uniform(-0.15, 0.15, len(p)), p["rel"], s=10, color="0.5",
               alpha=0.7, label="one test run")
    med = p.groupby("q")[["pca", "supervised"]].median()
    ax.plot(med.index, (med["supervised"] - med["pca"]) / med["pca"], "o-", color="tab:red",
            label="test, median over runs")
    ax.plot(rel_tr.index, rel_tr.values, "s--", color="tab:green", mfc="none",
            label="training, leave-one-out")
    ax.axhline(0, color="k", lw=0.8)
    ax.set_xlabel("number of features q")
    ax.set_ylabel("(R_supervised - R_PCA) / R_PCA")
    ax.set_xticks(sorted(p["q"].unique()))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_title("below 0: the supervised projection localizes better", fontsize=9)
    fig.tight_layout()
    return fig


def plot_markov(world, markov_df, seed, train_pos):
    """K-M2: one run's true path and posterior means (left); error per step over runs (right)."""
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(11, 3.8),
                                  gridspec_kw={"width_ratios": [1.4, 1]})
    draw_world(world, ax=ax, people=False, lights=False)
    ax.scatter(train_pos[:, 0], train_pos[:, 1], marker="+", s=6, color="0.6", lw=0.5)
    run = markov_df[markov_df["seed"] == seed]
    truth = run[run["method"] == "pca"]
    ax.plot(truth["true_x"], truth["true_y"], "k-", lw=1.5, label="true path")
    for m, style in METHOD_STYLE.items():
        d = run[run["method"] == m]
        ax.plot(d["est_x"], d["est_y"], ".-", color=style["color"], ms=3, lw=0.7,
                label=f"posterior mean, {style['label']}")
    ax.plot(truth["true_x"].iloc[0], truth["true_y"].iloc[0], "go", ms=7, label="start")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(0.0, -0.16), ncol=2)
    ax.set_title(f"run with seed {seed} (unknown start)", fontsize=9)
    for m, style in METHOD_STYLE.items():
        g = markov_df[markov_df["method"] == m].groupby("step")["error_m"]
        med, lo, hi = g.median(), g.quantile(0.25), g.quantile(0.75)
        ax2.plot(med.index, med.values, color=style["color"], lw=1.3, label=style["label"])
        ax2.fill_between(med.index, lo.values, hi.values, color=style["color"], alpha=0.15)
    ax2.axhline(0.5, color="k", ls=":", lw=0.8, label="grid spacing 0.5 m")
    ax2.set_yscale("log")
    ax2.set_xlabel("image (step along the path)")
    ax2.set_ylabel("|posterior mean - truth| (m)")
    ax2.set_title(f"median and quartiles over {markov_df['seed'].nunique()} runs", fontsize=9)
    ax2.grid(alpha=0.3, which="both")
    ax2.legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_brute_force(cases):
    """K-M1: closed-form expected loss against the numerical integral, one dot per case."""
    fig, ax = plt.subplots(figsize=(3.8, 3.4))
    a = np.array([c[0] for c in cases])
    b = np.array([c[1] for c in cases])
    ax.loglog(a, b, "o", ms=5)
    lim = [min(a.min(), b.min()) * 0.8, max(a.max(), b.max()) * 1.2]
    ax.plot(lim, lim, "k-", lw=0.6)
    ax.set_xlabel("closed form E|x - x*|² (m²)")
    ax.set_ylabel("numerical integral of eq 5 (m²)")
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    return fig


__all__ = ["plot_scene", "plot_eigenimages", "plot_components", "plot_posterior",
           "plot_kernel_width", "plot_risk_vs_q", "plot_c1", "plot_markov", "plot_brute_force",
]
