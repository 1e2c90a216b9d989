"""Figures of the Martín et al. notebook (M-*). Plotting only: no simulation here.

Every figure is laid out about 6.5 in wide with fonts of at least 9 pt, so that it stays
legible when shown 420 px wide (a 9 pt font then is about 8 px high); save with ``dpi=DPI``.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle

from repro.estimation.markov import DIR_NAMES
from repro.plotting.common import draw_world

KIND_COLOR = {"corridor": "#cfe3f5", "junction": "#f7d9a8", "room": "#e4e4e4"}
WIDTH = 6.5  # inches
DPI = 160  # 6.5 in -> 1040 px: sharp at 420 px and at 2x
STYLE = {"font.size": 10, "axes.titlesize": 10.5, "axes.labelsize": 10,
         "xtick.labelsize": 9, "ytick.labelsize": 9, "legend.fontsize": 9,
         "figure.titlesize": 11}
MAP_XLIM, MAP_YLIM = (-0.5, 33.5), (-3.5, 12.5)


def _style():
    return plt.rc_context(STYLE)


def direction_label(state: int) -> str:
    """``"<node><N|E|S|W>"`` for a state (node k -> states 4k..4k+3)."""
    return f"{state // 4}{DIR_NAMES[state % 4]}"


def plot_action_model(T: dict, states: np.ndarray, labels: list[str], table: dict):
    """M-T1: Table 1 as bars (top left) and p(s'|s,a) over a few states for F, TL, TR."""
    with _style():
        fig, axes = plt.subplots(2, 2, figsize=(WIDTH, 6.6), layout="constrained")
        ax = axes[0, 0]
        w = 0.38
        for i, (name, probs) in enumerate(table.items()):
            ax.bar(np.arange(len(probs)) + (i - 0.5) * w, probs, w, label=name)
        ax.set_xticks(range(4), ["N", "T/F", "TT/FF", "TTT/FFF"])
        ax.set_ylabel("probability")
        ax.set_title("Table 1: outcome of an action")
        ax.legend()
        im = None
        for ax, a in zip(axes.ravel()[1:], ("F", "TL", "TR"), strict=True):
            m = T[a].toarray()[np.ix_(states, states)]
            im = ax.imshow(m, cmap="viridis", vmin=0, vmax=1)
            ax.set_title(f"p(s' | s, {a})")
            ax.set_xticks(range(len(states)), labels, rotation=90)
            ax.set_yticks(range(len(states)), labels)
            ax.set_xlabel("s (before)")
            ax.set_ylabel("s' (after)")
        fig.colorbar(im, ax=axes[:, 1], shrink=0.7, label="probability")
    return fig


def _label_xy(tm, n) -> tuple[float, float]:
    """Where a node's number goes: off the corridor's centre line, where the lights are."""
    c = n.center
    if n.kind == "room":
        return c[0], c[1]
    nb = tm.neighbors[n.index]
    along_x = any(nb[d] >= 0 and tm.nodes[nb[d]].kind != "room" for d in (1, 3))
    x0, y0, x1, y1 = n.rect
    if along_x:
        return c[0], y0 + 0.78 * (y1 - y0)
    return x0 + 0.75 * (x1 - x0), c[1]


def _node_patches(ax, tm, label=True, alpha=1.0, fontsize=8):
    for n in tm.nodes:
        x0, y0, x1, y1 = n.rect
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor=KIND_COLOR[n.kind],
                               edgecolor="0.3", lw=0.6, alpha=alpha))
        if label:
            ax.text(*_label_xy(tm, n), str(n.index), ha="center", va="center",
                    fontsize=fontsize, clip_on=True)


def _kind_legend():
    return [Patch(facecolor=KIND_COLOR[k], edgecolor="0.3", label=lab)
            for k, lab in (("corridor", "corridor node"), ("junction", "crossing"),
                           ("room", "room"))]


def plot_topomap(world, tm, zoom_nodes=range(6)):
    """M-F2: the map with its numbered nodes (top); the states of a few nodes (bottom).

    The bottom panel zooms on ``zoom_nodes`` (and the rooms they open onto), as the lower part
    of the paper's Fig. 2: each node k has the states 4k (N), 4k+1 (E), 4k+2 (S), 4k+3 (W).
    """
    with _style():
        fig, axes = plt.subplots(2, 1, figsize=(WIDTH, 6.4), layout="constrained",
                                 gridspec_kw={"height_ratios": [1.0, 1.05]})
        ax = axes[0]
        _node_patches(ax, tm, fontsize=8)
        draw_world(world, ax, people=False)
        ax.set_xlim(*MAP_XLIM)
        ax.set_ylim(*MAP_YLIM)
        ax.set_title(f"office: {tm.n_nodes} nodes (numbers), doors brown, lights stars")
        ax.legend(handles=_kind_legend(), loc="upper left", fontsize=8.5, frameon=False)
        ax = axes[1]
        zoom = [tm.nodes[k] for k in zoom_nodes]
        rooms = {int(j) for n in zoom for j in tm.neighbors[n.index] if j >= 0
                 and tm.nodes[j].kind == "room"}
        show = zoom + [tm.nodes[j] for j in sorted(rooms)]
        for n in show:
            x0, y0, x1, y1 = n.rect
            ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, facecolor=KIND_COLOR[n.kind],
                                   edgecolor="0.3", lw=0.8))
            c = n.center
            ax.text(x0 + 0.06, y0 + 0.06, f"node {n.index}" if x1 - x0 >= 2 else str(n.index),
                    ha="left", va="bottom", fontsize=8, color="0.35")
            hx, hy = 0.36 * min(x1 - x0, 2.0), 0.3 * min(y1 - y0, 2.0)
            for d, (dx, dy) in enumerate(((0, 1), (1, 0), (0, -1), (-1, 0))):
                ax.text(c[0] + dx * hx, c[1] + dy * hy, str(4 * n.index + d),
                        ha="center", va="center", fontsize=8.5, weight="bold")
        xs = [v for n in show for v in (n.rect[0], n.rect[2])]
        ys = [v for n in show for v in (n.rect[1], n.rect[3])]
        ax.set_xlim(min(xs) - 0.2, max(xs) + 0.2)
        ax.set_ylim(min(ys) - 0.2, max(ys) + 0.2)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_title(f"states of nodes {zoom[0].index}-{zoom[-1].index} and their rooms "
                     "(grey: node number)\nnode k -> states 4k (N, top), 4k+1 (E, right), "
                     "4k+2 (S), 4k+3 (W)")
    return fig


def plot_detections(images: list, annotated: list, titles: list[str]):
    """M-F5/F6: each view (one row): the rendered image and its detections (lights green,
    doors blue)."""
    n = len(images)
    with _style():
        fig = plt.figure(figsize=(WIDTH, 2.75 * n), layout="constrained")
        subs = np.atleast_1d(fig.subfigures(n, 1))
        for i, sf in enumerate(subs):
            axes = sf.subplots(1, 2)
            axes[0].imshow(images[i], interpolation="nearest")
            axes[1].imshow(annotated[i], interpolation="nearest")
            axes[0].set_title("rendered", fontsize=9)
            axes[1].set_title("detected: lights green, doors blue", fontsize=9)
            for ax in axes:
                ax.axis("off")
            sf.suptitle(titles[i], fontsize=10)
    return fig


def plot_sensor_model(model, tm, value_labels):
    """The estimated sensor model p(o_c | s) for the three sensations (states on x)."""
    with _style():
        fig, axes = plt.subplots(len(model.tables), 1, figsize=(WIDTH, 7.2), sharex=True,
                                 layout="constrained")
        im = None
        for ax, t, name, labels in zip(axes, model.tables, model.names, value_labels,
                                       strict=True):
            im = ax.imshow(t, aspect="auto", cmap="magma", vmin=0, vmax=1, origin="lower",
                           interpolation="nearest")
            ax.set_ylabel(name)
            ax.set_yticks(range(t.shape[0]), labels, fontsize=8.5)
        bounds = [4 * n.index for n in tm.nodes if n.kind == "room"]
        if bounds:
            for ax in axes:
                ax.axvline(min(bounds) - 0.5, color="cyan", lw=1.0)
        fig.colorbar(im, ax=axes, shrink=0.6, label="p(o | s)")
        axes[-1].set_xlabel("state s (node k -> 4k..4k+3); right of the cyan line: rooms")
        axes[0].set_title("estimated p(o | s) of the three sensations, additive smoothing")
    return fig


def plot_state_changes(world, tm, stops, path, title="", split_x: float = 15.0):
    """M-F7: the walk with correct (blue circles) and wrong (red boxes) state changes.

    The corridor is drawn in two rows (west and east of ``split_x``) to keep it readable.
    """
    with _style():
        fig, axes = plt.subplots(2, 1, figsize=(WIDTH, 3.6), layout="constrained")
        ok = stops[stops["correct"]]
        bad = stops[~stops["correct"]]
        for ax, (x0, x1) in zip(axes, ((-0.3, split_x + 0.2), (split_x - 0.2, 30.3)),
                                strict=True):
            _node_patches(ax, tm, label=False, alpha=0.5)
            draw_world(world, ax, people=False, lights=False)
            ax.plot(path[:, 0], path[:, 1], color="0.3", lw=0.9)
            ax.scatter(ok["x"], ok["y"], s=70, facecolors="none", edgecolors="tab:blue",
                       lw=1.8, zorder=5)
            ax.scatter(bad["x"], bad["y"], s=70, marker="s", facecolors="none",
                       edgecolors="tab:red", lw=1.8, zorder=5)
            ax.set_xlim(x0, x1)
            ax.set_ylim(-0.4, 2.4)
            ax.set_ylabel("y (m)")
        axes[0].set_xlabel("")
        handles = [Line2D([], [], color="0.3", lw=0.9, label="ground-truth path"),
                   Line2D([], [], ls="", marker="o", mfc="none", mec="tab:blue", mew=1.8,
                          ms=8, label="correct state change"),
                   Line2D([], [], ls="", marker="s", mfc="none", mec="tab:red", mew=1.8,
                          ms=8, label="wrong state change")]
        fig.legend(handles=handles, loc="outside lower center", ncol=3, frameon=False)
        fig.suptitle(title)
    return fig


def _band(ax, s, label_band, label_line, color="k"):
    ax.fill_between(s.index, s["q25"], s["q75"], color=color, alpha=0.18, lw=0,
                    label=label_band)
    ax.plot(s.index, s["median"], color=color, lw=1.6, label=label_line)


def plot_error_entropy(typical, summary, world, tm, title, n_seeds: int):
    """M-F9/F10, M-F12/F13: the typical run's path, error and normalised entropy per step.

    Top: the true path of the shown run from its start (1) to its end after the last action
    (2), as in the paper's Figs. 8 and 11. Bottom: error and entropy per step, the median
    over seeds with the 25-75% band, and the shown run.
    """
    with _style():
        fig = plt.figure(figsize=(WIDTH, 6.6), layout="constrained")
        gs = fig.add_gridspec(2, 2, height_ratios=[1.15, 1])
        ax0 = fig.add_subplot(gs[0, :])
        _node_patches(ax0, tm, label=False, alpha=0.45)
        draw_world(world, ax0, people=False, lights=False)
        ax0.plot(typical["x"], typical["y"], "-", lw=1.2, color="tab:purple",
                 label="true path (one dot per step)")
        ax0.plot(typical["x"], typical["y"], "o", ms=2.5, color="tab:purple")
        for lab, i, col in (("1", 0, "tab:green"), ("2", -1, "tab:red")):
            xy = (typical["x"].iloc[i], typical["y"].iloc[i])
            ax0.plot(*xy, "o", ms=11, color=col, zorder=6)
            ax0.text(*xy, lab, color="w", weight="bold", ha="center", va="center",
                     fontsize=8, zorder=7)
        n_act = int(typical["step"].max())
        handles = [Line2D([], [], color="tab:purple", lw=1.2, marker="o", ms=2.5,
                          label="true path, one dot per step"),
                   Line2D([], [], ls="", marker="o", ms=9, color="tab:green",
                          label="1: start"),
                   Line2D([], [], ls="", marker="o", ms=9, color="tab:red",
                          label=f"2: end, after {n_act} actions")]
        ax0.legend(handles=handles, loc="upper left", fontsize=8.5, frameon=False)
        ax0.set_title(title)
        ax0.set_xlim(*MAP_XLIM)
        ax0.set_ylim(*MAP_YLIM)
        for j, (col, lab) in enumerate((("error", "error (nodes)"),
                                        ("entropy", "entropy H / log|S|"))):
            ax = fig.add_subplot(gs[1, j])
            _band(ax, summary[col], "seeds: 25-75%", f"seeds: median ({n_seeds})")
            ax.plot(typical["step"], typical[col], "-o", ms=2.5, lw=1.0, color="tab:purple",
                    label="shown run")
            ax.set_xlabel("step (action)")
            ax.set_ylabel(lab)
            if col == "entropy":
                ax.set_ylim(0, 1)
            else:
                ax.set_ylim(bottom=-0.3)
            ax.legend(loc="upper right")
    return fig


def plot_variants(per_step: dict, title: str, bands: bool = True, styles: dict | None = None):
    """Ablations: share of seeds localized (error 0) and median entropy per step.

    ``per_step`` maps a label to ``(share0, entropy_summary)``: a Series over steps of the
    share of seeds with error 0, and a per-step frame with median, q25 and q75 (the 25-75%
    band is drawn if ``bands``). ``styles`` may give line keywords (color, ls) per label.
    """
    colors = ("k", "tab:orange", "tab:blue", "tab:red")
    with _style():
        fig, axes = plt.subplots(1, 2, figsize=(WIDTH, 3.0), layout="constrained")
        for (lab, (share0, ent)), c in zip(per_step.items(), colors, strict=False):
            kw = {"color": c, "lw": 1.5, **(styles or {}).get(lab, {})}
            axes[0].plot(share0.index, share0.to_numpy(), label=lab, **kw)
            if bands:
                _band(axes[1], ent, None, lab, color=kw["color"])
            else:
                axes[1].plot(ent.index, ent["median"], label=lab, **kw)
        axes[0].set_ylabel("share of seeds with error 0")
        axes[0].set_ylim(0, 1.02)
        axes[1].set_ylabel("entropy H / log|S|, median" + (" and 25-75%" if bands else ""))
        axes[1].set_ylim(0, 1)
        for ax in axes:
            ax.set_xlabel("step (action)")
        axes[0].legend(loc="lower right")
        fig.suptitle(title)
    return fig


def animate_belief(world, tm, run, beliefs: list, variant: str = "unknown", title: str = ""):
    """The belief over the map as the robot walks, one frame per step (M-F9/F10).

    Each node is shaded by its share of Bel (the sum over its four states N, E, S, W), the
    true position is the purple dot with its path so far, and the node of the mode of Bel is
    outlined in red. ``run`` holds the rows of the shown filter (``variant``) of one walk,
    ``beliefs`` its per-step ``{variant: Bel}`` (``trial_localization(..., beliefs=[])``).
    Returns ``(fig, update, frames)`` for :func:`repro.plotting.common.save_animation`.
    """
    from matplotlib.colors import PowerNorm

    run = run.reset_index(drop=True)
    mass = np.array([b[variant].reshape(-1, 4).sum(axis=1) for b in beliefs])
    norm = PowerNorm(0.5, vmin=0.0, vmax=1.0)  # small shares stay visible
    cmap = plt.get_cmap("YlOrRd")
    with _style():
        fig, ax = plt.subplots(figsize=(WIDTH, 3.9), layout="constrained")
        patches = []
        for n in tm.nodes:
            x0, y0, x1, y1 = n.rect
            patches.append(ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0,
                                                  facecolor=cmap(0.0), edgecolor="0.6",
                                                  lw=0.5)))
        draw_world(world, ax, people=False, lights=False)
        mode_box = ax.add_patch(Rectangle((0, 0), 1, 1, fill=False, edgecolor="tab:red",
                                          lw=2.2, zorder=6))
        (trail,) = ax.plot([], [], "-", color="tab:purple", lw=1.2, zorder=7)
        (robot,) = ax.plot([], [], "o", ms=8, color="tab:purple", zorder=8)
        ax.set_xlim(*MAP_XLIM)
        ax.set_ylim(*MAP_YLIM)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        sm = plt.cm.ScalarMappable(norm=norm, cmap=cmap)
        fig.colorbar(sm, ax=ax, shrink=0.8, label="Bel of the node (sum of its 4 states)")
        ax.legend(handles=[Line2D([], [], ls="", marker="o", ms=8, color="tab:purple",
                                  label="robot (true position)"),
                           Patch(fill=False, edgecolor="tab:red", lw=2.2,
                                 label="node of the mode of Bel")],
                  loc="upper left", frameon=False)
        head = ax.set_title(title)
        fig.canvas.draw()
        fig.set_layout_engine("none")  # the layout is fixed: frames only change colours

    def update(k):
        for p, m in zip(patches, mass[k], strict=True):
            p.set_facecolor(cmap(norm(m)))
        r = run.iloc[k]
        x0, y0, x1, y1 = tm.nodes[int(r["mode_state"]) // 4].rect
        mode_box.set_bounds(x0, y0, x1 - x0, y1 - y0)
        trail.set_data(run["x"].iloc[:k + 1], run["y"].iloc[:k + 1])
        robot.set_data([r["x"]], [r["y"]])
        act = f"after {r['action']}" if r["action"] else "first look"
        head.set_text(f"{title}step {int(r['step'])} ({act}): error {int(r['error'])} "
                      f"nodes, entropy {r['entropy']:.2f}")
        return [*patches, mode_box, trail, robot, head]

    return fig, update, range(len(run))
