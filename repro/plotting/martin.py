"""Figures of the Martín et al. notebook (M-*). Plotting only: no simulation here."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Rectangle

from repro.estimation.markov import DIR_NAMES
from repro.plotting.common import draw_world

KIND_COLOR = {"corridor": "#cfe3f5", "junction": "#f7d9a8", "room": "#e4e4e4"}


def plot_action_model(T: dict, states: np.ndarray, labels: list[str], table: dict):
    """M-T1: Table 1 as bars and the matrices p(s'|s,a) over a few states."""
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.8),
                             gridspec_kw={"width_ratios": [0.8, 1, 1, 1]})
    ax = axes[0]
    w = 0.38
    for i, (name, probs) in enumerate(table.items()):
        ax.bar(np.arange(len(probs)) + (i - 0.5) * w, probs, w, label=name)
    ax.set_xticks(range(4), ["N", "T / F", "TT / FF", "TTT / FFF"], fontsize=7)
    ax.set_ylabel("probability")
    ax.set_title("Table 1: outcome of an action")
    ax.legend(fontsize=8)
    for ax, a in zip(axes[1:], ("F", "TL", "TR"), strict=True):
        m = T[a].toarray()[np.ix_(states, states)]
        im = ax.imshow(m, cmap="viridis", vmin=0, vmax=1)
        ax.set_title(f"p(s' | s, {a})")
        ax.set_xticks(range(len(states)), labels, rotation=90, fontsize=5)
        ax.set_yticks(range(len(states)), labels, fontsize=5)
        ax.set_xlabel("s (before)")
        ax.set_ylabel("s' (after)")
    fig.colorbar(im, ax=axes[1:], shrink=0.8)
    return fig


def _node_patches(ax, tm, label=True, alpha=1.0, fontsize=6):
    for n in tm.nodes:
        x0, y0, x1, y1 = n.rect
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor=KIND_COLOR[n.kind],
                               edgecolor="0.3", lw=0.6, alpha=alpha))
        if label:
            c = n.center
            ax.text(c[0], c[1], str(n.index), ha="center", va="center", fontsize=fontsize,
                    clip_on=True)


def plot_topomap(world, tm):
    """M-F2: the metric map, its nodes, and the four states of every node."""
    fig, axes = plt.subplots(3, 1, figsize=(11, 12))
    draw_world(world, axes[0], people=False)
    axes[0].set_title("office map: walls, doors (brown), ceiling lights (stars)")
    _node_patches(axes[1], tm)
    for k in range(tm.n_nodes):
        for d in range(4):
            j = tm.neighbors[k, d]
            if j > k:
                a, b = tm.nodes[k].center, tm.nodes[j].center
                axes[1].plot([a[0], b[0]], [a[1], b[1]], color="0.4", lw=0.6, zorder=0.5)
    axes[1].set_title(f"{tm.n_nodes} nodes (blue corridor, orange crossing, grey room) "
                      "and their connections")
    _node_patches(axes[2], tm, label=False)
    off = {0: (0, 0.28), 1: (0.28, 0), 2: (0, -0.28), 3: (-0.28, 0)}
    for n in tm.nodes:
        c = n.center
        for d in range(4):
            dx, dy = off[d]
            axes[2].text(c[0] + 1.3 * dx, c[1] + 1.3 * dy, str(4 * n.index + d), fontsize=4.5,
                         ha="center", va="center")
    axes[2].set_title(f"{tm.n_states} states: node k -> states 4k (N), 4k+1 (E), 4k+2 (S), "
                      "4k+3 (W)")
    for ax in axes:
        ax.set_aspect("equal")
        ax.set_xlim(-0.5, 33.5)
        ax.set_ylim(-3.5, 12.5)
    fig.tight_layout()
    return fig


def plot_detections(images: list, annotated: list, titles: list[str]):
    """M-F5/F6: rendered images (top) and the detections (bottom: lights green, doors blue)."""
    n = len(images)
    fig, axes = plt.subplots(2, n, figsize=(4.2 * n, 6.2), squeeze=False)
    for i in range(n):
        axes[0, i].imshow(images[i], interpolation="nearest")
        axes[0, i].set_title(titles[i], fontsize=9)
        axes[1, i].imshow(annotated[i], interpolation="nearest")
        for r in range(2):
            axes[r, i].axis("off")
    return fig


def plot_sensor_model(model, tm, value_labels):
    """The estimated sensor model p(o_c | s) for the three sensations (states on x)."""
    fig, axes = plt.subplots(len(model.tables), 1, figsize=(13, 8.5), sharex=True)
    for ax, t, name, labels in zip(axes, model.tables, model.names, value_labels, strict=True):
        im = ax.imshow(t, aspect="auto", cmap="magma", vmin=0, vmax=1, origin="lower",
                       interpolation="nearest")
        ax.set_ylabel(name)
        ax.set_yticks(range(t.shape[0]), labels, fontsize=6)
        fig.colorbar(im, ax=ax, pad=0.01)
    bounds = [4 * n.index for n in tm.nodes if n.kind == "room"]
    if bounds:
        for ax in axes:
            ax.axvline(min(bounds) - 0.5, color="cyan", lw=0.8)
    axes[-1].set_xlabel("state s (node k -> 4k..4k+3); cyan line: rooms start")
    axes[0].set_title("estimated p(o | s), additive smoothing")
    return fig


def plot_state_changes(world, tm, stops, path, title=""):
    """M-F7: the walk with correct (blue circles) and wrong (red boxes) state changes."""
    fig, ax = plt.subplots(figsize=(13, 3.2))
    _node_patches(ax, tm, alpha=0.5)
    draw_world(world, ax, people=False, lights=False)
    ax.plot(path[:, 0], path[:, 1], color="0.3", lw=0.8, label="ground-truth path")
    ok = stops[stops["correct"]]
    bad = stops[~stops["correct"]]
    ax.scatter(ok["x"], ok["y"], s=60, facecolors="none", edgecolors="tab:blue", lw=1.6,
               label="correct state change", zorder=5)
    ax.scatter(bad["x"], bad["y"], s=60, marker="s", facecolors="none", edgecolors="tab:red",
               lw=1.6, label="wrong state change", zorder=5)
    ax.set_xlim(-0.3, 30.3)
    ax.set_ylim(-0.5, 2.5)
    ax.legend(fontsize=7, loc="upper center", ncol=3, bbox_to_anchor=(0.5, -0.35))
    ax.set_title(title)
    return fig


def plot_error_entropy(typical, summary, world, tm, title):
    """M-F9/F10, M-F12/F13: path, error and normalised entropy per step (run + seeds)."""
    fig = plt.figure(figsize=(13, 7.5))
    gs = fig.add_gridspec(2, 2, height_ratios=[1.1, 1])
    ax0 = fig.add_subplot(gs[0, :])
    _node_patches(ax0, tm, alpha=0.5)
    draw_world(world, ax0, people=False, lights=False)
    ax0.plot(typical["x"], typical["y"], "-o", ms=2.5, lw=0.8, color="tab:purple")
    ax0.annotate("1", (typical["x"].iloc[0], typical["y"].iloc[0]), color="k", fontsize=12,
                 weight="bold")
    ax0.annotate("2", (typical["x"].iloc[-1], typical["y"].iloc[-1]), color="k", fontsize=12,
                 weight="bold")
    ax0.set_title(title)
    ax0.set_xlim(-0.5, 33.5)
    ax0.set_ylim(-3.5, 12.5)
    for j, (col, lab) in enumerate((("error", "error (nodes)"),
                                    ("entropy", "entropy H / log|S|"))):
        ax = fig.add_subplot(gs[1, j])
        s = summary[col]
        ax.fill_between(s.index, s["q25"], s["q75"], color="tab:gray", alpha=0.3,
                        label="seeds: 25-75%")
        ax.plot(s.index, s["mean"], color="k", lw=1.2, label="seeds: mean")
        ax.plot(typical["step"], typical[col], "-o", ms=3, color="tab:purple",
                label="typical run")
        ax.set_xlabel("step")
        ax.set_ylabel(lab)
        if col == "entropy":
            ax.set_ylim(0, 1)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def direction_label(state: int) -> str:
    return f"{state // 4}{DIR_NAMES[state % 4]}"
