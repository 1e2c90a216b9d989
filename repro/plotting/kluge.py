"""Figures of notebook 04 (Kluge 2002).  Plotting only: every number comes from the caller."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation, PillowWriter
from matplotlib.patches import Circle, Polygon

from repro.plotting.common import draw_world

__all__ = [
    "plot_assignment_example",
    "plot_tc1",
    "plot_cost_growth",
    "plot_tracks",
    "plot_obstruction",
    "plot_vo",
    "plot_failures",
    "station_gif",
]


def plot_assignment_example(old, new, pairs: dict, gate: float):
    """Old (o) and new (x) centres of gravity with the pairs of each method, one panel each."""
    fig, axes = plt.subplots(1, len(pairs), figsize=(4.2 * len(pairs), 3.6), sharey=True)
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
    np.atleast_1d(axes)[0].legend(loc="lower left", fontsize=8)
    fig.suptitle(f"correspondences, local search radius {gate:.2f} m")
    return fig


def plot_tc1(df, metrics=("mota", "num_switches", "num_fragmentations")):
    """Per-seed CLEAR-MOT metrics, flow vs greedy, per scan rate (box + points)."""
    fig, axes = plt.subplots(1, len(metrics), figsize=(4.6 * len(metrics), 3.8))
    groups = sorted(df.groupby(["scan_hz", "method"]).groups)
    for ax, met in zip(axes, metrics, strict=True):
        data = [df[(df.scan_hz == hz) & (df.method == m)][met].to_numpy() for hz, m in groups]
        ax.boxplot(data, showfliers=False)
        for k, d in enumerate(data):
            ax.plot(np.full(len(d), k + 1) + np.linspace(-0.15, 0.15, len(d)), d, ".",
                    color="C1" if "greedy" in groups[k][1] else "C0", alpha=0.7)
        ax.set_xticks(range(1, len(groups) + 1),
                      [f"{m} {hz:g} Hz" for hz, m in groups], fontsize=7, rotation=60,
                      ha="right")
        ax.set_title(met)
    fig.tight_layout()
    return fig


def plot_cost_growth(rows):
    """Seconds per association vs number of objects (log-log)."""
    fig, ax = plt.subplots(figsize=(5, 3.5))
    n = [r["n"] for r in rows]
    ax.loglog(n, [r["flow_s"] for r in rows], "o-", label="flow (scipy assignment)")
    nx_rows = [r for r in rows if r["networkx_s"] is not None]
    ax.loglog([r["n"] for r in nx_rows], [r["networkx_s"] for r in nx_rows], "s--",
              label="networkx max_flow_min_cost")
    ax.axhline(50e-3, color="0.5", ls=":", label="paper cycle, Pentium II (~50 ms)")
    ax.set_xlabel("objects per scan")
    ax.set_ylabel("seconds per association")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    return fig


def plot_tracks(scene, method="flow", ax=None, max_extent=1.2, min_len=3, title=""):
    """Trajectories (centres of gravity) of every track of ``method`` that was person-sized,
    with the robot's path (black) and the guide's track(s) (red)."""
    if ax is None:
        fig, ax = plt.subplots(figsize=(8, 5))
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
    ax.plot([], [], "r-", label="guide track")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title)
    return fig


def plot_obstruction(results: dict):
    """Robot speed over time with obstruction events, one panel per scenario."""
    fig, axes = plt.subplots(1, len(results), figsize=(5.0 * len(results), 3.2), sharey=True)
    colors = {"inform": "C2", "stop_and_ask": "C1", "give_up": "C3"}
    for ax, (name, r) in zip(np.atleast_1d(axes), results.items(), strict=True):
        t = [x["t"] for x in r["log"]]
        v = [x["v"] for x in r["log"]]
        ax.plot(t, v, "k-", lw=1)
        for e in r["events"]:
            ax.axvline(e["t"], color=colors[e["response"]], ls="--")
            ax.text(e["t"], 0.95, f" {e['response']}\n ({e['counter']})", fontsize=7,
                    color=colors[e["response"]], va="top", transform=ax.get_xaxis_transform())
        ax.set_title(f"{name}: {r['detections']} detections, {r['false_alarms']} false alarms")
        ax.set_xlabel("time [s]")
    np.atleast_1d(axes)[0].set_ylabel("robot speed [m/s]")
    fig.tight_layout()
    return fig


def plot_vo(info, v_goal, v_chosen, robot_pos, obst_pts, guide_pos=None):
    """Velocity space: RV points, CV (red), RAV (green), v_g and the chosen v; and the scene."""
    fig, (a0, a1) = plt.subplots(1, 2, figsize=(9, 4))
    rv, cv = info["rv"], info["cv"]
    a1.scatter(rv[cv, 0], rv[cv, 1], s=10, color="C3", label="CV (collide)")
    a1.scatter(rv[~cv, 0], rv[~cv, 1], s=10, color="C2", label="RAV = RV \\ CV")
    a1.plot(*v_goal, "b*", ms=12, label="$v_g$")
    a1.plot(*v_chosen, "ko", ms=8, mfc="none", mew=2, label="chosen $v$")
    a1.set_aspect("equal")
    a1.set_xlabel("$v_x$ [m/s]")
    a1.set_ylabel("$v_y$ [m/s]")
    a1.legend(fontsize=7, loc="best")
    a1.set_title("velocity space")
    a0.plot(obst_pts[:, 0], obst_pts[:, 1], ".", ms=2, color="0.3")
    if guide_pos is not None:
        a0.plot(*guide_pos, "r^", ms=8, label="guide")
        a0.legend(fontsize=7)
    a0.add_patch(Circle(robot_pos, 0.45, fill=False, color="k"))
    a0.annotate("", robot_pos + 2.0 * np.asarray(v_chosen), robot_pos,
                arrowprops=dict(arrowstyle="->", color="k"))
    a0.annotate("", robot_pos + 2.0 * np.asarray(v_goal), robot_pos,
                arrowprops=dict(arrowstyle="->", color="b"))
    a0.set_aspect("equal")
    a0.set_xlim(robot_pos[0] - 4, robot_pos[0] + 4)
    a0.set_ylim(robot_pos[1] - 4, robot_pos[1] + 4)
    a0.set_title("scan points; arrows: 2 s of $v$ (black), $v_g$ (blue)", fontsize=9)
    fig.tight_layout()
    return fig


def plot_failures(occ: dict, shift: dict, merge: dict):
    """T-C3: the three failure cases of section 6."""
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    ax = axes[0]
    rows = occ["rows"]
    cyc = [r["cycle"] for r in rows]
    ax.step(cyc, [r["track"] for r in rows], where="mid", label="track id on the person")
    hid = [r["cycle"] for r in rows if not r["visible"]]
    for h in hid:
        ax.axvspan(h - 0.5, h + 0.5, color="0.8")
    ax.set_xlabel("cycle")
    ax.set_ylabel("track id (-1: none)")
    ax.set_title(f"occlusion: hidden {len(hid)} scan(s), {occ['n_track_ids']} track ids")
    ax = axes[1]
    fr0, fr1 = shift["frames"][0], shift["frames"][1]
    for fr, mk, col in ((fr0, "o", "C0"), (fr1, "x", "C3")):
        ax.scatter(fr["cog"][:, 0], fr["cog"][:, 1], marker=mk, color=col)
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
    ax.set_aspect("equal")
    w = shift["wrong_assignments"]
    ax.set_title(f"edge of view: wrong assignments\nflow {w['flow']}, greedy {w['greedy']}",
                 fontsize=10)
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
    ax2.set_ylabel("gap between the two people [m]")
    ax.set_xlabel("cycle")
    ax.set_ylim(0, 2.5)
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title("merged objects: two people, one object")
    fig.tight_layout()
    return fig


def station_gif(scene, path, method="flow", frames=range(0, 240, 8), fps=5, dpi=50):
    """A small animation of the station scene: scan points, tracks, robot and guide."""
    log = scene.log
    fig, ax = plt.subplots(figsize=(6, 4))
    draw_world(scene.world, ax, people=False, lights=False)
    pts = ax.plot([], [], ".", ms=3, color="0.3")[0]
    robot = ax.plot([], [], "ks", ms=6)[0]
    trail = ax.plot([], [], "k-", lw=1)[0]
    fov = Polygon(np.zeros((3, 2)), closed=True, alpha=0.08, color="C0")
    ax.add_patch(fov)
    lines = []
    ax.set_aspect("equal")
    title = ax.set_title("")
    frames = [k for k in frames if k < len(log)]
    tracks = scene.trackers[method].tracks

    def draw(k):
        for ln in lines:
            ln.remove()
        lines.clear()
        c = log[k]
        if c.points is not None:
            pts.set_data(c.points[:, 0], c.points[:, 1])
        robot.set_data([c.pose[0]], [c.pose[1]])
        rp = np.array([x.pose[:2] for x in log[: k + 1]])
        trail.set_data(rp[:, 0], rp[:, 1])
        th = c.pose[2] + np.linspace(-np.pi / 2, np.pi / 2, 20)
        fov.set_xy(np.vstack([c.pose[:2], c.pose[:2] + 10 * np.column_stack(
            [np.cos(th), np.sin(th)])]))
        for j, tid in enumerate(c.ids[method]):
            if c.extent[j] > 1.2:
                continue
            tr = tracks[int(tid)]
            hist = np.asarray([p for t, p in zip(tr.t, tr.cog, strict=True) if t <= c.t][-12:])
            col = "red" if tid == c.guide_track else f"C{int(tid) % 10}"
            lines.append(ax.plot(hist[:, 0], hist[:, 1], "-", color=col, lw=1.5)[0])
        title.set_text(f"cycle {k}, t = {c.t:.1f} s, {len(c.cog)} objects")
        return [pts, robot, trail, fov, title, *lines]

    anim = FuncAnimation(fig, draw, frames=frames, blit=False)
    anim.save(str(path), writer=PillowWriter(fps=fps), dpi=dpi)
    plt.close(fig)
    return path
