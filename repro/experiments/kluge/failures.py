"""The failure cases of section 6 (T-C3), each in a scripted scene.

1. a one-scan occlusion loses the track (no coasting);
2. simultaneous appear/disappear at the edges of the field of view shifts the assignments;
3. merged objects lose a track, and the size-capacity flow hints at the merge.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from repro.experiments.kluge.scene import Scene, SceneConfig
from repro.experiments.kluge.worlds import bare_spec, person_entry
from repro.tracking.association import merge_hints, weighted_flow

__all__ = ["failure_occlusion", "failure_shift", "failure_merge"]


def failure_occlusion(seed: int = 0, n_cycles: int = 24) -> dict:
    """A pedestrian walks between the laser and a standing person: the person is hidden for
    one scan and its track is lost (no coasting)."""
    cfg = SceneConfig(methods=("flow", "greedy"), guide=False, n_people=0)
    people = [person_entry("target", (4.0, 0.0), standing=True),
              person_entry("crosser", (1.5, -6.0), [(1.5, 6.0)], speed=1.6)]
    sc = Scene(cfg, bare_spec(people), seed, (0.0, 0.0, 0.0))
    return _follow_named(sc, "target", n_cycles)


def _follow_named(sc: Scene, name: str, n_cycles: int, method: str = "flow") -> dict:
    """Run without driving; record the id of the track nearest the named person per cycle."""
    rows = []
    for _ in range(n_cycles):
        objects, ids, _ = sc.step_cycle(drive=False)
        c = sc.log[-1]
        gi = c.gt_names.index(name)
        vis = bool(c.gt_visible[gi])
        tid = -1
        if len(objects) and vis:
            d = np.linalg.norm(objects.cog - c.gt_pos[gi], axis=1)
            j = int(np.argmin(d))
            if d[j] < 0.5:
                tid = int(ids[method][j])
        rows.append({"cycle": sc.cycle - 1, "visible": vis, "track": tid,
                     "n_objects": len(objects)})
    tracks = [r["track"] for r in rows if r["track"] >= 0]
    return {"rows": rows, "n_track_ids": len(set(tracks)),
            "hidden_cycles": sum(1 for r in rows if not r["visible"]), "scene": sc}


def failure_shift(seed: int = 0, gate: float | None = None, n_cycles: int = 4) -> dict:
    """Objects standing on a half circle around the robot, which turns by one angular spacing
    per scan: at one edge of the field of view an object disappears while another appears at
    the other edge.  With the local-search radius larger than the spacing, the maximum flow
    shifts every assignment by one object (section 6); the greedy search does not."""
    n, radius = 14, 3.0
    spacing_ang = np.pi / (n - 3)  # about 11 objects visible at once
    people = [person_entry(f"p{i:02d}", (radius * np.cos(a), radius * np.sin(a)), standing=True)
              for i, a in enumerate(-np.pi / 2 - spacing_ang + spacing_ang * np.arange(n))]
    cfg = SceneConfig(methods=("flow", "greedy"), guide=False, n_people=0, sigma=0.0,
                      max_range=5.0)
    if gate is not None:
        cfg = replace(cfg, v_obj_max=0.0, gate_margin=gate)
    sc = Scene(cfg, bare_spec(people), seed, (0.0, 0.0, -0.5 * spacing_ang))
    omega = spacing_ang * cfg.scan_hz  # one spacing per cycle
    out = []
    for _ in range(n_cycles):
        objects, ids, _ = sc.step_cycle(drive=False)
        c = sc.log[-1]
        # true identity of every object: the nearest person centre
        d = np.linalg.norm(objects.cog[:, None, :] - c.gt_pos[None, :, :], axis=2)
        who = [c.gt_names[j] if d[k, j] < 0.5 else "?" for k, j in
               enumerate(np.argmin(d, axis=1))]
        out.append({"who": who, "ids": {m: v.tolist() for m, v in ids.items()},
                    "cog": objects.cog.copy(), "pose": c.pose.copy()})
        sc.pose[2] += omega / cfg.scan_hz  # the robot turns in place between two scans
    # identity consistency: a track id should keep denoting the same person
    wrong = {}
    for m in cfg.methods:
        seen = {}
        bad = 0
        for fr in out:
            for tid, w in zip(fr["ids"][m], fr["who"], strict=True):
                if tid in seen and seen[tid] != w:
                    bad += 1
                seen.setdefault(tid, w)
        wrong[m] = bad
    return {"frames": out, "wrong_assignments": wrong, "gate": cfg.gate,
            "spacing": 2 * radius * np.sin(spacing_ang / 2), "scene": sc}


def failure_merge(seed: int = 0, n_cycles: int = 24) -> dict:
    """Two people approach each other and walk on together, one slightly behind the other, so
    that from the laser their outlines touch: object extraction merges them into one object and
    one of the two tracks is lost (section 6).  Their motion is scripted."""
    cfg = SceneConfig(methods=("flow",), guide=False, n_people=0)
    people = [person_entry("left", (3.0, 2.0)), person_entry("right", (3.3, -2.0))]
    sc = Scene(cfg, bare_spec(people), seed, (0.0, 0.0, 0.0))
    a, b = sc.world.person("left"), sc.world.person("right")
    dtc = 1.0 / cfg.scan_hz

    def target(k):  # formation reached after 8 cycles, then both walk away along +x
        s = min(k / 8.0, 1.0)
        fwd = max(0.0, k - 10) * 0.6 * dtc
        ta = np.array([3.0 + fwd, 2.0 + s * (0.25 - 2.0)])
        tb = np.array([3.3 + fwd, -2.0 + s * (-0.15 + 2.0)])
        return ta, tb

    rows = []
    prev = None
    for k in range(n_cycles):
        ta, tb = target(k + 1)
        for pers, tt in ((a, ta), (b, tb)):
            pers.override = (tt - pers.position) / dtc
        objects, ids, _ = sc.step_cycle(drive=False)
        c = sc.log[-1]
        pos = {n: c.gt_pos[c.gt_names.index(n)] for n in ("left", "right")}
        gap = float(np.linalg.norm(pos["left"] - pos["right"]) - 0.5)
        near_j = [j for j in range(len(objects))
                  if min(np.linalg.norm(objects.cog[j] - p) for p in pos.values()) < 0.6]
        near = [int(ids["flow"][j]) for j in near_j]
        hint = False
        if prev is not None:
            # section 6's suggestion: with object sizes as capacities, a merged object
            # receives a significant flow from two predecessors
            f = weighted_flow(prev.cog, objects.cog, prev.n_points, objects.n_points, cfg.gate)
            hint = bool(set(merge_hints(f, objects.n_points).tolist()) & set(near_j))
        prev = objects
        rows.append({"cycle": sc.cycle - 1, "gap": gap, "objects_near": len(near),
                     "tracks": sorted(set(near)), "merge_hint": hint})
    return {"rows": rows, "scene": sc}
