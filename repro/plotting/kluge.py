"""Figures of notebook 04 (Kluge 2002).  Plotting only: every number comes from the caller.

Figures are about 6-7.5 in wide with fonts of 10-11 pt (:data:`STYLE`), so that they stay
legible when the README shows them 420 px wide.
"""

from __future__ import annotations

from functools import wraps
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import to_rgb
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Polygon

from repro.plotting.common import draw_world

__all__ = [
    "STYLE",
    "plot_assignment_example",
    "plot_tc1",
    "plot_cost_growth",
    "plot_tracks",
    "plot_obstruction",
    "plot_vo",
    "plot_failures",
    "plot_contacts",
    "plot_loss_times",
    "station_gif",
]

#: Font sizes for figures about 6-7.5 in wide shown at 420 px (README): >= 8 px on screen.
STYLE = {"font.size": 11, "axes.titlesize": 11, "axes.labelsize": 11, "legend.fontsize": 9.5,
         "xtick.labelsize": 10, "ytick.labelsize": 10, "figure.titlesize": 12}

METRIC_LABEL = {"num_switches": "ID switches", "num_fragmentations": "fragmentations",
                "mota": "MOTA", "motp": "MOTP [m]", "corr_errors": "correspondence errors"}
#: +1 where a larger value is better, -1 where smaller is better
METRIC_SENSE = {"num_switches": -1, "num_fragmentations": -1, "mota": 1, "motp": -1,
                "corr_errors": -1}


def _styled(fn):
    @wraps(fn)
    def inner(*args, **kwargs):
        with plt.rc_context(STYLE):
            return fn(*args, **kwargs)
    return inner


@_styled
def plot_assignment_example(old, new, pairs: dict, gate: float):
    """Old (o) and new (x) centres of gravity with the pairs of each method, one panel each."""
    fig, axes = plt.subplots(1, len(pairs), figsize=(7.5, 3.9), sharey=True)
    for ax, (name, (r, c)) in zip(np.atleast_1d(axes), pairs.items(), strict=True):
        ax.scatter(old[:, 0], old[:, 1], marker="o", facecolors="none", edgecolors="C0",
                   label="scan t-1")
        ax.scatter(new[:, 0], new[:, 1], marker="x", color="C3", label="scan t")
        for i, j in zip(r, c, strict=True):
            ax.plot([old[i, 0], new[j, 0]], [old[i, 1], new[j, 1]], "k-", lw=1)
        ax.set_title(f"{name}: {len(r)} pairs")
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
    np.atleast_1d(axes)[0].set_ylabel("y [m]")
    np.atleast_1d(axes)[0].legend(loc="lower left")
    fig.suptitle(f"correspondences, local search radius {gate:.2f} m")
    fig.tight_layout()
    return fig


@_styled
def plot_tc1(diffs, metrics=("num_switches", "num_fragmentations", "mota")):
    """Paired per-seed differences flow - greedy (one point per seed and scan rate), with the
    median of each rate; points coloured by which method the seed favours."""
    rates = sorted(diffs["scan_hz"].unique())
    fig, axes = plt.subplots(1, len(metrics), figsize=(7.5, 3.6))
    colours = {1: "C0", -1: "C3", 0: "0.55"}
    for ax, met in zip(np.atleast_1d(axes), metrics, strict=True):
        for k, hz in enumerate(rates):
            d = diffs[diffs.scan_hz == hz][met].to_numpy()
            better = np.sign(d) * METRIC_SENSE[met]
            x = k + np.linspace(-0.22, 0.22, len(d)) if len(d) > 1 else np.full(len(d), k)
            ax.scatter(x, d, s=16, c=[colours[int(b)] for b in better], zorder=3)
            med = float(np.median(d))
            ax.plot([k - 0.32, k + 0.32], [med, med], "k-", lw=2.2, zorder=4)
        ax.axhline(0.0, color="0.3", lw=0.8, ls="--")
        ax.set_xticks(range(len(rates)), [f"{hz:g} Hz" for hz in rates])
        ax.set_xlim(-0.6, len(rates) - 0.4)
        ax.set_title(METRIC_LABEL.get(met, met))
        ax.grid(True, axis="y", alpha=0.3)
    np.atleast_1d(axes)[0].set_ylabel("flow − greedy, per seed")
    handles = [Line2D([], [], marker="o", ls="", color=colours[1], label="seed favours flow"),
               Line2D([], [], marker="o", ls="", color=colours[-1], label="favours greedy"),
               Line2D([], [], marker="o", ls="", color=colours[0], label="equal"),
               Line2D([], [], color="k", lw=2.2, label="median")]
    fig.legend(handles=handles, loc="lower center", ncol=4, frameon=False)
    fig.suptitle("same scans, flow minus sequential greedy")
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    return fig


@_styled
def plot_cost_growth(rows, fits: dict | None = None):
    """Seconds per association vs number of objects (log-log), with fitted power laws
    ``fits = {"flow": b, "networkx": b}`` in the legend."""
    fits = fits or {}
    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    n = np.array([r["n"] for r in rows], dtype=float)
    t = np.array([r["flow_s"] for r in rows])
    lab = "flow (scipy assignment)" + (f", b = {fits['flow']:.2f}" if "flow" in fits else "")
    ax.loglog(n, t, "o-", label=lab)
    nx_rows = [r for r in rows if r["networkx_s"] is not None]
    lab = "networkx max_flow_min_cost" + (f", b = {fits['networkx']:.2f}"
                                          if "networkx" in fits else "")
    ax.loglog([r["n"] for r in nx_rows], [r["networkx_s"] for r in nx_rows], "s--", label=lab)
    ref = t[0] * n / n[0]
    ax.loglog(n, ref, ":", color="0.5", label="slope 1 (linear)")
    ax.set_xlabel("objects per scan n")
    ax.set_ylabel("seconds per association")
    ax.set_title("association cost ~ n^b (this machine)")
    ax.legend(loc="upper left")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    return fig


@_styled
def plot_tracks(scene, method="flow", ax=None, max_extent=1.2, min_len=3, title=""):
    """Trajectories (centres of gravity) of every track of ``method`` that was person-sized,
    with the robot's path (black) and the guide's track(s) (red)."""
    if ax is None:
        fig, ax = plt.subplots(figsize=(7.5, 4.8))
    else:
        fig = ax.figure
    draw_world(scene.world, ax, people=False, lights=False)
    tracks = scene.trackers[method].tracks
    guide_ids = {c.guide_track for c in scene.log if c.guide_track >= 0}
    for tid, tr in tracks.items():
        if len(tr) < min_len or np.median(tr.extent) > max_extent:
            continue
        p = np.asarray(tr.cog)
        if tid in guide_ids:
            ax.plot(p[:, 0], p[:, 1], "-", color="red", lw=1.8, zorder=4)
        else:
            ax.plot(p[:, 0], p[:, 1], "-", lw=0.8, alpha=0.8)
    robot = np.array([c.pose[:2] for c in scene.log])
    ax.plot(robot[:, 0], robot[:, 1], "k-", lw=2.0, label="wheelchair", zorder=5)
    ax.plot([], [], "r-", lw=1.8, label="guide track")
    ax.plot([], [], "-", color="C0", lw=0.8, label="other tracks")
    ax.legend(loc="upper right", framealpha=0.9)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title)
    fig.tight_layout()
    return fig


@_styled
def plot_obstruction(results: dict):
    """Robot speed over time with obstruction events, one panel per scenario."""
    fig, axes = plt.subplots(1, len(results), figsize=(7.5, 3.4), sharey=True)
    colors = {"inform": "C2", "stop_and_ask": "C1", "give_up": "C3"}
    for ax, (name, r) in zip(np.atleast_1d(axes), results.items(), strict=True):
        t = [x["t"] for x in r["log"]]
        v = [x["v"] for x in r["log"]]
        ax.plot(t, v, "k-", lw=1)
        for e in r["events"]:
            ax.axvline(e["t"], color=colors[e["response"]], ls="--", lw=1.5)
        ax.set_title(f"{name}: {r['detections']} detections,\n{r['false_alarms']} false alarms")
        ax.set_xlabel("time [s]")
    np.atleast_1d(axes)[0].set_ylabel("robot speed [m/s]")
    handles = [Line2D([], [], color=c, ls="--", lw=1.5, label=k.replace("_", " "))
               for k, c in colors.items()]
    fig.legend(handles=handles, loc="lower center", ncol=3, frameon=False)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    return fig


@_styled
def plot_vo(info, v_goal, v_chosen, robot_pos, obst_pts, guide_pos=None):
    """Velocity space: RV points, CV (red), RAV (green), v_g and the chosen v; and the scene."""
    fig, (a0, a1) = plt.subplots(1, 2, figsize=(7.5, 4.0))
    rv, cv = info["rv"], info["cv"]
    a1.scatter(rv[cv, 0], rv[cv, 1], s=10, color="C3", label="CV (collide)")
    a1.scatter(rv[~cv, 0], rv[~cv, 1], s=10, color="C2", label="RAV = RV \\ CV")
    a1.plot(*v_goal, "b*", ms=12, label="$v_g$")
    a1.plot(*v_chosen, "ko", ms=8, mfc="none", mew=2, label="chosen $v$")
    a1.set_aspect("equal")
    a1.set_xlabel("$v_x$ [m/s]")
    a1.set_ylabel("$v_y$ [m/s]")
    a1.legend(loc="best", fontsize=8.5)
    a1.set_title("velocity space")
    a0.plot(obst_pts[:, 0], obst_pts[:, 1], ".", ms=2.5, color="0.3", label="scan points")
    if guide_pos is not None:
        a0.plot(*guide_pos, "r^", ms=8, label="guide (true)")
    a0.add_patch(Circle(robot_pos, 0.45, fill=False, color="k"))
    a0.annotate("", robot_pos + 2.0 * np.asarray(v_chosen), robot_pos,
                arrowprops=dict(arrowstyle="->", color="k", lw=1.5))
    a0.annotate("", robot_pos + 2.0 * np.asarray(v_goal), robot_pos,
                arrowprops=dict(arrowstyle="->", color="b", lw=1.5))
    a0.plot([], [], "k-", label="2 s of chosen $v$")
    a0.plot([], [], "b-", label="2 s of $v_g$")
    a0.legend(loc="lower left", fontsize=8.5, framealpha=0.9)
    a0.set_aspect("equal")
    a0.set_xlim(robot_pos[0] - 4, robot_pos[0] + 4)
    a0.set_ylim(robot_pos[1] - 4, robot_pos[1] + 4)
    a0.set_xlabel("x [m]")
    a0.set_ylabel("y [m]")
    a0.set_title("scene (wheelchair circle)")
    fig.tight_layout()
    return fig


@_styled
def plot_failures(occ: dict, shift: dict, merge: dict):
    """T-C3: the three failure cases of section 6, one row each."""
    fig, axes = plt.subplots(3, 1, figsize=(6.5, 10.0))
    ax = axes[0]
    rows = occ["rows"]
    cyc = [r["cycle"] for r in rows]
    ax.step(cyc, [r["track"] for r in rows], where="mid", label="track id on the person")
    hid = [r["cycle"] for r in rows if not r["visible"]]
    for h in hid:
        ax.axvspan(h - 0.5, h + 0.5, color="0.8")
    ax.set_xlabel("cycle")
    ax.set_ylabel("track id (-1: none)")
    h, _ = ax.get_legend_handles_labels()
    ax.legend(handles=[*h, Patch(color="0.8", label="person hidden")], loc="upper left")
    ax.set_title(f"1. occlusion: hidden {len(hid)} scan(s), {occ['n_track_ids']} track ids")
    ax = axes[1]
    fr0, fr1 = shift["frames"][0], shift["frames"][1]
    for fr, mk, col, lab in ((fr0, "o", "C0", "scan t-1"), (fr1, "x", "C3", "scan t")):
        ax.scatter(fr["cog"][:, 0], fr["cog"][:, 1], marker=mk, color=col, label=lab)
    id0 = dict(zip(fr0["ids"]["flow"], range(len(fr0["ids"]["flow"])), strict=True))
    for j, tid in enumerate(fr1["ids"]["flow"]):
        if tid in id0:
            i = id0[tid]
            ax.annotate("", fr1["cog"][j], fr0["cog"][i],
                        arrowprops=dict(arrowstyle="->", color="k", lw=0.8))
    for fr, ls in ((fr0, "C0:"), (fr1, "C3:")):
        th = fr["pose"][2]
        for e in (-np.pi / 2, np.pi / 2):
            ax.plot([0, 4 * np.cos(th + e)], [0, 4 * np.sin(th + e)], ls, lw=1)
    ax.plot([], [], "k-", lw=0.8, label="flow assignment")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(loc="center left", fontsize=8.5)
    w = shift["wrong_assignments"]
    ax.set_title(f"2. edge of view (dotted: field of view): wrong assignments "
                 f"flow {w['flow']}, greedy {w['greedy']}", fontsize=10)
    ax = axes[2]
    rows = merge["rows"]
    ax.plot([r["cycle"] for r in rows], [r["objects_near"] for r in rows], "o-",
            label="objects extracted")
    ax.plot([r["cycle"] for r in rows], [len(r["tracks"]) for r in rows], "s--",
            label="distinct tracks")
    hints = [r["cycle"] for r in rows if r.get("merge_hint")]
    ax.plot(hints, [1.0] * len(hints), "r*", ms=14, label="merge hint (size-capacity flow)")
    ax2 = ax.twinx()
    ax2.plot([r["cycle"] for r in rows], [r["gap"] for r in rows], "k:", label="gap [m]")
    ax2.set_ylabel("gap between the people [m]")
    ax.plot([], [], "k:", label="gap between the people")
    ax.set_xlabel("cycle")
    ax.set_ylabel("count")
    ax.set_ylim(0, 3.2)
    ax.legend(loc="upper right", fontsize=8.5)
    ax.set_title("3. merged objects: two people, one object")
    fig.tight_layout()
    return fig


@_styled
def plot_contacts(groups: dict):
    """T-A2: contacts per setting, split by who moved into whom at the onset (stacked bars):
    ``groups`` maps a label to a results dict with ``contact_events_by_wheelchair_total``,
    ``_by_object_total`` and ``_by_neither_total``."""
    fig, ax = plt.subplots(figsize=(6.5, 3.8))
    parts = (("by_wheelchair", "wheelchair moved into it", "C3"),
             ("by_object", "the other moved into the wheelchair", "C0"),
             ("by_neither", "graze (both < 0.1 m/s)", "0.6"))
    labels = list(groups)
    bottom = np.zeros(len(labels))
    for key, lab, col in parts:
        v = np.array([groups[g][f"contact_events_{key}_total"] for g in labels], dtype=float)
        ax.bar(labels, v, bottom=bottom, color=col, label=lab)
        bottom += v
    for x, total in enumerate(bottom):
        ax.text(x, total, f"{total:.0f}", ha="center", va="bottom")
    ax.set_ylabel("contacts in all runs")
    ax.set_ylim(0, max(1.0, bottom.max()) * 1.6)
    ax.set_title("T-A2: who moved into whom (the same seeds)")
    ax.legend(loc="upper right", framealpha=0.9)
    fig.tight_layout()
    return fig


@_styled
def plot_loss_times(res: dict, control: dict | None = None, paper_cycles: int = 1073,
                    control_name: str = "control"):
    """T-F3: the share of guide runs still tracking after t cycles (Kaplan-Meier, runs stopped
    at the cap are censored) against the constant-hazard fit exp(-h t) with its 95 % band, for
    ours and the control; the paper's one run marked."""
    fig, ax = plt.subplots(figsize=(6.8, 4.0))
    for r, col, name in ((res, "C0", "ours"), (control, "C1", control_name)):
        if r is None:
            continue
        t = np.asarray(r["cycles_tracked"], dtype=float)
        lost = np.asarray([c != "not lost" for c in r["causes"]])
        order = np.argsort(t, kind="stable")
        t, lost = t[order], lost[order]
        at_risk = len(t) - np.arange(len(t))
        surv = np.cumprod(np.where(lost, 1 - 1 / at_risk, 1.0))
        ax.step(np.r_[0, t], np.r_[1, surv], where="post", color=col,
                label=f"{name}: runs still tracking ({int(lost.sum())} losses)")
        grid = np.linspace(0, max(t.max(), paper_cycles) * 1.05, 200)
        ax.plot(grid, np.exp(-r["hazard"] * grid), "--", color=col, lw=1.2,
                label=f"{name}: exp(-h t), mean {r['mean_cycles_to_loss']:.0f} cycles")
        ax.fill_between(grid, np.exp(-r["hazard_ci_high"] * grid),
                        np.exp(-r["hazard_ci_low"] * grid), color=col, alpha=0.15)
    ax.axvline(paper_cycles, color="k", ls=":", lw=1.5, label=f"paper: one run, {paper_cycles}")
    ax.set_xlabel("cycles tracked (3 per second)")
    ax.set_ylabel("share of runs still tracking")
    ax.set_ylim(0, 1.02)
    ax.legend(loc="upper right", fontsize=8.5, framealpha=0.9)
    ax.set_title("T-F3: losing the guide (band: 95 % interval of h)")
    fig.tight_layout()
    return fig


@_styled
def station_gif(scene, path, method="flow", frames=None, fps=6, dpi=90):
    """An animation of the station scene: scan points, recent tracks, robot, guide, field of
    view, with a legend.  ``frames`` defaults to every second cycle.

    The static background (walls, axes, legend) is drawn once; each frame redraws only the
    moving artists on top of it (blitting) and is written with Pillow.
    """
    from PIL import Image

    log = scene.log
    frames = [k for k in (range(0, len(log), 2) if frames is None else frames) if k < len(log)]
    if not frames:
        raise ValueError("station_gif: no frame index falls inside the scene's log")
    fig, ax = plt.subplots(figsize=(6.4, 4.4), dpi=dpi)
    draw_world(scene.world, ax, people=False, lights=False)
    pts = ax.plot([], [], ".", ms=2.5, color="0.3", animated=True)[0]
    trail = ax.plot([], [], "k-", lw=1.2, zorder=5, animated=True)[0]
    robot = ax.plot([], [], "ks", ms=6, zorder=6, animated=True)[0]
    fov = Polygon(np.zeros((3, 2)), closed=True, alpha=0.10, color="C0", animated=True)
    ax.add_patch(fov)
    handles = [Line2D([], [], marker="s", ls="-", color="k", ms=6, label="wheelchair + path"),
               Line2D([], [], color="red", lw=1.8, label="guide track"),
               Line2D([], [], color="C2", lw=1.5, label="other tracks (last 4 s)"),
               Line2D([], [], marker=".", ls="", color="0.3", label="laser points"),
               Patch(color="C0", alpha=0.2, label="field of view (180°)")]
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=9, frameon=False)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]", labelpad=1)
    ax.set_ylabel("y [m]")
    title = ax.text(0.5, 1.02, "", transform=ax.transAxes, ha="center", va="bottom",
                    animated=True)
    fig.subplots_adjust(left=0.1, right=0.99, top=0.93, bottom=0.24)
    fig.canvas.draw()
    background = fig.canvas.copy_from_bbox(fig.bbox)
    tracks = scene.trackers[method].tracks
    # one fixed palette for every frame (no flicker): the background plus every track colour
    cols = [to_rgb(f"C{i}") for i in range(10)] + [(1.0, 0.0, 0.0)]
    cols += [tuple(0.9 + 0.1 * v for v in to_rgb("C0"))]  # the field of view over white
    cols += [tuple(0.9 * g + 0.1 * v for v in to_rgb("C0")) for g in (0.3, 0.6)]
    swatch = np.repeat(np.array([[int(255 * v) for v in c] for c in cols],
                                dtype=np.uint8)[None], 8, axis=0)
    bg = np.asarray(fig.canvas.buffer_rgba())[..., :3]
    ref = np.zeros((bg.shape[0] + 8, bg.shape[1], 3), dtype=np.uint8)
    ref[: bg.shape[0]] = bg
    ref[bg.shape[0]:, : swatch.shape[1] * 20] = np.repeat(swatch, 20, axis=1)
    palette = Image.fromarray(ref).quantize(colors=96)
    images = []
    for k in frames:
        fig.canvas.restore_region(background)
        c = log[k]
        if c.points is not None:
            pts.set_data(c.points[:, 0], c.points[:, 1])
        rp = np.array([x.pose[:2] for x in log[: k + 1]])
        trail.set_data(rp[:, 0], rp[:, 1])
        robot.set_data([c.pose[0]], [c.pose[1]])
        th = c.pose[2] + np.linspace(-np.pi / 2, np.pi / 2, 20)
        fov.set_xy(np.vstack([c.pose[:2], c.pose[:2] + scene.cfg.max_range * np.column_stack(
            [np.cos(th), np.sin(th)])]))
        title.set_text(f"cycle {k}, t = {c.t:.1f} s, {len(c.cog)} objects")
        artists = [fov, pts, trail, robot, title]
        for j, tid in enumerate(c.ids[method]):
            if c.extent[j] > scene.cfg.hyp_max_extent:
                continue
            tr = tracks[int(tid)]
            hist = np.asarray([p for t, p in zip(tr.t, tr.cog, strict=True)
                               if c.t - 4.0 <= t <= c.t])
            guide = tid == c.guide_track
            artists.append(Line2D(hist[:, 0], hist[:, 1], color="red" if guide else
                                  f"C{int(tid) % 10}", lw=1.8 if guide else 1.2, zorder=4))
        for a in artists:
            if a.axes is None:
                a.axes = ax
                a.set_transform(ax.transData)
            ax.draw_artist(a)
        buf = np.asarray(fig.canvas.buffer_rgba())[..., :3]
        images.append(Image.fromarray(buf.copy()).quantize(palette=palette,
                                                           dither=Image.Dither.NONE))
    plt.close(fig)
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    images[0].save(str(path), save_all=True, append_images=images[1:], loop=0,
                   duration=int(round(1000 / fps)), optimize=True)
