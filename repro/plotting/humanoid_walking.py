"""Figures of the humanoid notebook's part 2: the WPG, the open-loop walks (Fig. 1), the
closed-loop tasks (Fig. 7), the sweep of the open choices, the isotropy of eq 1 along a run,
and an animation of Algorithm 1 with its three predicted views."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon

from repro.plotting.humanoid import SIDE_COLOURS, draw_view

CONTROLLER_COLOURS = {"persistent": "tab:blue", "centroid": "tab:red", "target": "tab:purple",
                      "open-loop": "tab:green"}
FONT = 9


def _foot_patch(ax, x, y, th, half, **kw):
    c, s = np.cos(th), np.sin(th)
    R = np.array([[c, -s], [s, c]])
    corners = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * np.asarray(half)
    ax.add_patch(Polygon(corners @ R.T + [x, y], closed=True, **kw))


def plot_wpg(demo: dict, preview: dict):
    """The WPG at work: footprints with their ZMP rectangles, the ZMP and the CoM (QP), and
    Kajita's preview control on a given footstep sequence (ZMP reference, ZMP, CoM)."""
    fig, (a, b) = plt.subplots(2, 1, figsize=(7.5, 6.4))
    half = demo["params"].foot_half
    for x, y, th, side in demo["footprints"]:
        _foot_patch(a, x, y, th, half, fill=False,
                    color="tab:blue" if side > 0 else "tab:orange", lw=1.2)
    a.plot(demo["zmp"][:, 0], demo["zmp"][:, 1], ".-", color="tab:red", ms=3, lw=0.8,
           label="ZMP")
    a.plot(demo["com"][:, 0], demo["com"][:, 1], "-", color="k", lw=1.2, label="CoM")
    a.plot([], [], color="tab:blue", label="left foot (ZMP rectangle)")
    a.plot([], [], color="tab:orange", label="right foot")
    a.set_aspect("equal")
    a.set_xlabel("x (m)")
    a.set_ylabel("y (m)")
    a.legend(fontsize=FONT - 1, ncol=2, loc="upper left")
    a.set_title("velocity-reference QP (eq 10): footprints, ZMP and CoM", fontsize=FONT)
    t = np.arange(len(preview["ref"])) * preview["T"]
    b.plot(t, preview["ref"][:, 1], "k--", lw=1, label="ZMP reference (footsteps)")
    b.plot(t, preview["y"]["zmp"], color="tab:red", lw=1, label="ZMP")
    b.plot(t, preview["y"]["x"][:, 0], color="tab:blue", lw=1.2, label="CoM")
    b.set_xlabel("t (s)")
    b.set_ylabel("lateral y (m)")
    b.legend(fontsize=FONT - 1)
    b.set_title("Kajita's preview control, lateral axis", fontsize=FONT)
    fig.tight_layout()
    return fig


def plot_open_loop(runs, points, localized, sweep=None, paper=(0.77, 0.11)):
    """Fig. 1 analogue: the open-loop straight walks (camera positions) and where each was
    first lost; with ``sweep`` (H-F1's deciding sweep: map, mu_theta_deg, lost_mean_m) a
    second panel with the loss distance against the mean slip for both maps."""
    n = 2 if sweep is not None else 1
    fig, axes = plt.subplots(1, n, figsize=(9.0 if n == 2 else 5.5, 5.0),
                             gridspec_kw={"width_ratios": [1, 1.1][:n]})
    ax = np.atleast_1d(axes)[0]
    ax.scatter(points[:, 0], points[:, 1], s=8, color="0.5", label="map points (left cluster)")
    for r, ok in zip(runs, localized, strict=True):
        cam = np.array(r.walker.log["camera"])
        ax.plot(cam[:, 0], cam[:, 1], color="tab:green" if ok else "tab:red", lw=1.2)
        lost = [s for s in r.steps if s["lost"]]
        if lost:
            ax.plot(lost[0]["x"], lost[0]["y"], "x", color="tab:red", ms=8, mew=1.5)
    start = np.array(runs[0].walker.log["camera"])[0]
    ax.plot(*start[:2], "k^", ms=8, label="start, facing +y")
    ax.plot([], [], color="tab:red", label="walk lost (x: first loss)")
    ax.plot([], [], color="tab:green", label="localized throughout")
    ax.set_aspect("equal")
    ax.legend(fontsize=FONT - 1, loc="lower left")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("open-loop 1 m walks with slippage (first 8)", fontsize=FONT)
    if sweep is not None:
        b = axes[1]
        for m, d in sweep.groupby("map"):
            label = {"left": "our map (left cluster)", "ptam": "PTAM's first map"}[m]
            b.plot(d["mu_theta_deg"], d["lost_mean_m"], "o-", label=label)
            none = d[d["lost_mean_m"].isna()]
            if len(none):
                b.plot(none["mu_theta_deg"], np.full(len(none), 1.02), "v", color="0.3",
                       label="no walk lost (PTAM map)" if m == "ptam" else None)
        lo, hi = paper[0] - paper[1], paper[0] + paper[1]
        b.axhspan(lo, hi, color="0.85", label=f"paper {paper[0]} ± {paper[1]} m")
        b.set_xlabel("mean yaw slip per step (deg; negative: right)")
        b.set_ylabel("mean distance when first lost (m)")
        b.set_ylim(0, 1.08)
        b.legend(fontsize=FONT - 1, loc="center left")
        b.grid(alpha=0.3)
        b.set_title("loss distance against the slip, first 8 walks", fontsize=FONT)
    fig.tight_layout()
    return fig


def _trajectory(ax, r, *, every: int = 20, colour="tab:blue"):
    cam = np.array(r.walker.log["camera"])
    ax.plot(cam[:, 0], cam[:, 1], color=colour, lw=1.3)
    for x, y, th in cam[::every]:
        ax.arrow(x, y, 0.32 * np.cos(th), 0.32 * np.sin(th), head_width=0.12, color="k",
                 lw=0.7, length_includes_head=True)
    if r.outcome == "lost":
        ax.plot(*cam[-1, :2], "x", color="k", ms=8, mew=1.5)


def plot_fig7(runs: dict, points, targets: dict, centroid):
    """Fig. 7 analogue: trajectories with orientation arrows every 20 positions (WPG samples),
    one panel per (task, controller, initialisation) of ``runs``."""
    keys = list(runs)
    ncol = len(keys) // 2
    fig, axes = plt.subplots(2, ncol, figsize=(2.1 * ncol, 4.9), sharex=True, sharey=True)
    for ax, key in zip(axes.ravel(), keys, strict=True):
        r = runs[key]
        task, ctl, init = key
        ax.scatter(points[:, 0], points[:, 1], s=4, color="0.6")
        _trajectory(ax, r, colour=CONTROLLER_COLOURS.get(ctl, "k"))
        if task == "reach":
            ax.plot(*targets["reach"], "k+", ms=12, mew=2)
        else:
            c, rad = targets["circle"]
            a = np.linspace(0, 2 * np.pi, 100)
            ax.plot(c[0] + rad * np.cos(a), c[1] + rad * np.sin(a), "k:", lw=0.9)
        if ctl == "centroid":
            ax.plot(*centroid, "k*", ms=11)
        ax.set_aspect("equal")
        ax.set_xlim(0.5, 7.5)
        ax.set_ylim(1.6, 6.3)
        ax.set_title(f"{task}, {ctl},\ninit {init}: {r.outcome}", fontsize=FONT - 1)
        ax.tick_params(labelsize=FONT - 1)
    for ax in axes[-1]:
        ax.set_xlabel("x (m)", fontsize=FONT)
    for ax in axes[:, 0]:
        ax.set_ylabel("y (m)", fontsize=FONT)
    handles = [Line2D([], [], color=CONTROLLER_COLOURS[c], lw=1.5, label=f"{c} controller")
               for c in dict.fromkeys(k[1] for k in keys)]
    handles += [Line2D([], [], ls="", marker="+", color="k", ms=10, mew=2, label="reach target"),
                Line2D([], [], ls=":", color="k", label="circle to follow"),
                Line2D([], [], ls="", marker="*", color="k", ms=10,
                       label="centroid of the map points"),
                Line2D([], [], ls="", marker=r"$\rightarrow$", color="k", ms=10,
                       label="orientation every 20 samples"),
                Line2D([], [], ls="", marker="x", color="k", ms=8, label="lost here"),
                Line2D([], [], ls="", marker="o", color="0.6", ms=4, label="map points")]
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=FONT - 1,
               frameon=False)
    fig.tight_layout(rect=(0, 0.16, 1, 1))
    return fig


SERIES = (("pers_reach", "persistent, reach: reached", "tab:blue", "o", "-"),
          ("pers_circle", "persistent, circle: completed", "tab:blue", "s", "--"),
          ("cent_ok_reach", "centroid, reach: reached", "tab:red", "o", "-"),
          ("cent_ok_circle", "centroid, circle: completed", "tab:red", "s", "--"))
VERDICT_LETTER = {"reproduced": "R", "partly": "P", "not reproduced": "N"}


def plot_sweep(table, choices, n_seeds: int):
    """H-C1 per setting of the open choices, one at a time: successes of each controller on
    each task (of ``n_seeds``), our value shaded, H-C1's verdict letter on top.

    ``table``: :func:`repro.experiments.humanoid.sweep.setting_rows` of H-C1 (with the ours
    row); ``choices``: the study record's choices."""
    ours = table[table["kind"] == "ours"].iloc[0]
    n = len(choices)
    ncol = 3
    nrow = int(np.ceil(n / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(8.4, 2.35 * nrow + 0.6), sharey=True,
                             squeeze=False)
    for ax, c in zip(axes.ravel(), choices, strict=False):
        rows = []
        for v, shown in zip(c["values"], c["shown"], strict=True):
            if v == c["ours"]:
                rows.append((shown, ours))
            else:
                hit = table[(table["kind"] == "one") & (table["choice"] == c["name"])
                            & (table["value"] == shown)]
                if len(hit):
                    rows.append((shown, hit.iloc[0]))
        x = np.arange(len(rows))
        for key, label, col, mk, ls in SERIES:
            if key.startswith("cent_ok_"):
                y = [(1 - r[f"cent_lost_{key[8:]}"]) * n_seeds for _, r in rows]
            else:
                y = [r[key] * n_seeds for _, r in rows]
            ax.plot(x, y, marker=mk, ls=ls, color=col, ms=5, lw=1, label=label,
                    mfc=col if key.endswith("reach") else "white")
        for j, (shown, r) in enumerate(rows):
            ax.text(j, n_seeds * 1.08, VERDICT_LETTER[r["verdict"]], ha="center",
                    fontsize=FONT - 1, color="k")
            if shown == c["shown"][c["values"].index(c["ours"])]:
                ax.axvspan(j - 0.4, j + 0.4, color="0.9", zorder=0)
        ax.set_xticks(x, [s for s, _ in rows], fontsize=FONT - 2)
        ax.set_xlim(-0.5, len(rows) - 0.5)
        ax.set_ylim(-1, n_seeds * 1.18)
        ax.set_title(c["name"], fontsize=FONT - 1)
        ax.tick_params(axis="y", labelsize=FONT - 2)
        ax.grid(alpha=0.3, axis="y")
    for ax in axes.ravel()[n:]:
        ax.axis("off")
    for ax in axes[:, 0]:
        ax.set_ylabel(f"successes of {n_seeds}", fontsize=FONT - 1)
    h, lab = axes[0, 0].get_legend_handles_labels()
    fig.legend(h, lab, loc="lower center", ncol=2, fontsize=FONT - 1, frameon=False)
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    return fig


def plot_isotropy(run, jump_deg: float, isotropic: float):
    """One run of Algorithm 1: the eigenvalue ratio lambda_2/lambda_1 of eq 1 and the
    commanded heading at each step, the direction taken, and the points in view."""
    st = [s for s in run.steps if "heading" in s]
    t = np.array([s["t"] for s in st])
    ratio = np.array([s["eig_ratio"] for s in st])
    head = np.degrees(np.unwrap([s["heading"] for s in st]))
    taken = np.array([s.get("taken", s["best"]) for s in st])
    vis = np.array([s["n_visible"] for s in st])
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 6.0), sharex=True)
    axes[0].plot(t, ratio, ".-", color="k")
    axes[0].axhline(isotropic, color="tab:red", ls="--", lw=1,
                    label=f"nearly isotropic (>= {isotropic})")
    axes[0].set_ylabel(r"$\lambda_2/\lambda_1$ of eq 1")
    axes[0].set_ylim(0, 1.05)
    axes[0].legend(fontsize=FONT - 1, loc="lower left")
    for k, side in enumerate(("left", "middle", "right")):
        m = taken == k
        axes[1].scatter(t[m], head[m], color=SIDE_COLOURS[side], s=14, label=f"{side} taken")
    axes[1].plot(t, head, color="0.6", lw=0.8, zorder=0)
    axes[1].set_ylabel("commanded heading (deg)")
    axes[1].legend(fontsize=FONT - 1, ncol=3, loc="best")
    axes[2].plot([s["t"] for s in run.steps], [s["n_visible"] for s in run.steps], ".-",
                 color="tab:green")
    axes[2].axhline(20, color="0.4", ls=":", lw=1, label="lost below 20 points")
    axes[2].set_ylabel("map points in view")
    axes[2].set_xlabel("t (s)")
    axes[2].legend(fontsize=FONT - 1)
    axes[0].set_title(f"one reach run lost after a heading jump > {jump_deg:.0f} deg "
                      f"({run.outcome}, {len(vis)} steps)", fontsize=FONT)
    for a in axes:
        a.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def animate_walk(run, points, target, image_size, evaluations, *, every: int = 2):
    """Figure and update function of an animation of Algorithm 1: the walk from above with
    the three promising directions of each step (the one taken bold), and the three
    predicted views of that step with their goodness.

    ``evaluations``: per controlled step, the :class:`repro.humanoid.evaluate.Evaluation`
    recomputed at the estimated pose; frames are every ``every``-th of them."""
    st = [s for s in run.steps if "heading" in s]
    cam = np.array(run.walker.log["camera"])
    ts = np.array(run.walker.log["t"])
    fig = plt.figure(figsize=(8.0, 4.4))
    gs = fig.add_gridspec(3, 2, width_ratios=[1.35, 1])
    top = fig.add_subplot(gs[:, 0])
    views = [fig.add_subplot(gs[k, 1]) for k in range(3)]
    frames = list(range(0, len(st), every))

    def update(i):
        s, ev = st[i], evaluations[i]
        top.clear()
        top.scatter(points[:, 0], points[:, 1], s=5, color="0.55")
        upto = cam[: int(np.searchsorted(ts, s["t"])) + 1]
        top.plot(upto[:, 0], upto[:, 1], color="tab:blue", lw=1.3)
        top.plot(*target, "k+", ms=12, mew=2)
        for k, side in enumerate(("left", "middle", "right")):
            h = ev.headings[k]
            if np.isfinite(h):
                lw = 2.6 if s.get("taken", s["best"]) == k else 1.0
                top.plot([s["est_x"], s["est_x"] + 1.5 * np.cos(h)],
                         [s["est_y"], s["est_y"] + 1.5 * np.sin(h)], color=SIDE_COLOURS[side],
                         lw=lw, label=f"{side}: f = {ev.f[k]:.2f}")
        top.set_xlim(0, 8)
        top.set_ylim(1.2, 6.2)
        top.set_aspect("equal")
        top.set_xlabel("x (m)")
        top.set_ylabel("y (m)")
        top.legend(fontsize=FONT - 1, loc="lower left", title=f"t = {s['t']:.1f} s",
                   title_fontsize=FONT - 1)
        for k, (ax, side) in enumerate(zip(views, ("left", "middle", "right"), strict=True)):
            ax.clear()
            e, d, p = ev.C[k]
            draw_view(ax, ev.views[k], image_size, f"{side}: e {e:.0f} px, d {d:.1f}, p {p:.0f}"
                      if np.isfinite(p) else f"{side}: no points")
            for sp in ax.spines.values():
                sp.set_visible(True)
                sp.set_color(SIDE_COLOURS[side])
        fig.tight_layout()

    return fig, update, frames
