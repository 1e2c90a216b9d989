"""Summaries of Kluge 2002 runs against the simulation's ground truth (scoring only: nothing
here feeds back into the robot).

- :func:`contact_events` / :func:`following_stats`: T-A2, every contact of the wheelchair and
  how well the guide was followed and re-acquired;
- :func:`pedestrian_coverage` / :func:`person_tracks`: T-F4, which pedestrians got a track;
- :func:`paired_differences` / :func:`tc1_summary`: T-C1, flow minus greedy per seed.
"""

from __future__ import annotations

import json
from dataclasses import asdict

import numpy as np
import pandas as pd

from repro.geometry import wrap_angle

__all__ = [
    "moved_into",
    "contact_events",
    "following_stats",
    "guide_on_track",
    "pedestrian_coverage",
    "person_tracks",
    "correspondence_errors",
    "paired_differences",
    "tc1_summary",
    "config_dict",
]


def config_dict(cfg) -> dict:
    """A scene config as plain JSON types (with the derived local-search radius)."""
    d = asdict(cfg)
    d["gate"] = cfg.gate
    return json.loads(json.dumps(d, default=str))


#: m/s: an approach slower than this does not count as moving into the other (T-A2)
INTO_SPEED = 0.1


def moved_into(robot_toward: float, obj_toward: float, speed: float = INTO_SPEED) -> str:
    """Who moved into whom at the onset of a contact: ``"wheelchair"`` if the wheelchair
    approached the object faster than ``speed`` and at least as fast as the object approached
    it, ``"object"`` if the object approached faster than ``speed`` and faster than the
    wheelchair, else ``"neither"`` (a graze, both slower than ``speed``)."""
    if robot_toward > speed and robot_toward >= obj_toward:
        return "wheelchair"
    if obj_toward > speed:
        return "object"
    return "neither"


def contact_events(contacts: list[dict], dt: float) -> list[dict]:
    """Merge the per-step contact records of a scene into events: one event per object and
    run of consecutive world steps (gap <= 1.5 dt) in contact.

    Returns a list of dicts: ``name``, ``kind``, ``t_start``, ``t_end``, ``steps``,
    ``min_clearance`` (m, negative = overlap), ``max_toward`` (the largest component of the
    robot's velocity toward the object during the event, m/s) and, from the event's first
    step, ``onset_robot_toward`` and ``onset_obj_toward`` (each one's approach speed, m/s)
    with ``into`` (:func:`moved_into`: who moved into whom).
    """
    events: list[dict] = []
    open_ev: dict[str, dict] = {}
    for c in sorted(contacts, key=lambda c: (c["t"], c["name"])):
        ev = open_ev.get(c["name"])
        if ev is not None and c["t"] - ev["t_end"] <= 1.5 * dt:
            ev["t_end"] = c["t"]
            ev["steps"] += 1
            ev["min_clearance"] = min(ev["min_clearance"], c["clearance"])
            ev["max_toward"] = max(ev["max_toward"], c["toward"])
            continue
        obj = c.get("obj_toward", 0.0)
        ev = {"name": c["name"], "kind": c["kind"], "t_start": c["t"], "t_end": c["t"],
              "steps": 1, "min_clearance": c["clearance"], "max_toward": c["toward"],
              "onset_robot_toward": c["toward"], "onset_obj_toward": obj,
              "into": moved_into(c["toward"], obj)}
        events.append(ev)
        open_ev[c["name"]] = ev
    return events


def guide_on_track(sc) -> np.ndarray:
    """Per cycle: True where the robot's guide track lies on the true guide (its centre of
    gravity within the CLEAR-MOT distance of the guide's centre)."""
    out = np.zeros(len(sc.log), dtype=bool)
    for k, c in enumerate(sc.log):
        if c.guide_track < 0 or "guide" not in c.gt_names:
            continue
        ids = c.ids[sc.lead_method]
        j = np.flatnonzero(ids == c.guide_track)
        if j.size:
            g = c.gt_pos[c.gt_names.index("guide")]
            out[k] = np.linalg.norm(c.cog[j[0]] - g) <= sc.cfg.mot_max_dist
    return out


def following_stats(sc, toward_speed: float = 0.1) -> dict:
    """T-A2 summary of a guide-following run (plain numbers, so it pickles and records).

    Contacts: every event of :func:`contact_events` (people, the guide, pillars, walls),
    counted in full; ``contact_events_robot_toward`` is the subset in which the robot moved
    toward the object at more than ``toward_speed`` m/s at some step of the event;
    ``contact_events_by_wheelchair`` / ``_by_object`` / ``_by_neither`` split them by who
    moved into whom at the onset (:func:`moved_into`).  Guide: fraction of cycles with a
    guide track and with the track on the true guide, true robot-guide distance, losses and
    re-acquisitions (correct = the re-acquired track lies on the true guide).
    """
    ev = contact_events(sc.contacts, sc.world.dt)
    toward = [e for e in ev if e["max_toward"] > toward_speed]
    why = [_contact_context(sc, e) for e in toward]
    on = guide_on_track(sc)
    dist = [float(np.linalg.norm(c.gt_pos[c.gt_names.index("guide")] - c.pose[:2]))
            for c in sc.log if "guide" in c.gt_names]
    reacq = [e for e in sc.guide_events if e["kind"] == "reacquired"]
    reacq_ok = sum(1 for e in reacq if on[e["cycle"]])
    gaps = [e["gap_s"] for e in reacq]
    rav_empty = sum(1 for c in sc.log if c.vo is not None and c.vo["rav_empty"])
    n = max(len(sc.log), 1)
    end_guide = (float(np.linalg.norm(sc.guide.position - sc.pose[:2]))
                 if sc.guide is not None else float("nan"))
    return {
        "n_cycles": len(sc.log),
        "contact_events": len(ev),
        "contact_events_people": sum(1 for e in ev if e["kind"] == "person"
                                     and e["name"] != "guide"),
        "contact_events_guide": sum(1 for e in ev if e["name"] == "guide"),
        "contact_events_static": sum(1 for e in ev if e["kind"] != "person"),
        "contact_events_robot_toward": len(toward),
        "contact_events_toward_rav_empty": sum(1 for w in why if w == "rav_empty"),
        "contact_events_toward_out_of_view": sum(1 for w in why if w == "out_of_view"),
        "contact_events_by_wheelchair": sum(1 for e in ev if e["into"] == "wheelchair"),
        "contact_events_by_object": sum(1 for e in ev if e["into"] == "object"),
        "contact_events_by_neither": sum(1 for e in ev if e["into"] == "neither"),
        "contact_steps": sum(e["steps"] for e in ev),
        "min_clearance_m": min((e["min_clearance"] for e in ev), default=0.0),
        "guide_tracked_frac": float(np.mean([c.guide_track >= 0 for c in sc.log])) if sc.log
        else 0.0,
        "guide_on_true_frac": float(on.sum() / n),
        "median_guide_dist_m": float(np.median(dist)) if dist else float("nan"),
        "end_guide_dist_m": end_guide,
        "guide_losses": sum(1 for e in sc.guide_events if e["kind"] == "lost"),
        "reacquisitions": len(reacq),
        "reacquisitions_correct": reacq_ok,
        "reacquisitions_wrong": len(reacq) - reacq_ok,
        "reacquire_max_gap_s": max(gaps, default=0.0),
        "guide_given_up": sum(1 for e in sc.guide_events if e["kind"] == "given_up"),
        "rav_empty_cycles": rav_empty,
    }


def _contact_context(sc, ev: dict) -> str:
    """Why a contact with the wheelchair moving toward the object was not avoided, from the
    last cycle before it: ``out_of_view`` (outside the laser's field of view), ``rav_empty``
    (every reachable velocity collided already: braking) or ``other``."""
    ks = [k for k, c in enumerate(sc.log) if c.t <= ev["t_start"]]
    if not ks:
        return "other"
    c = sc.log[ks[-1]]
    if ev["name"] in c.gt_names:
        rel = c.gt_pos[c.gt_names.index(ev["name"])] - c.pose[:2]
        bearing = float(wrap_angle(np.arctan2(rel[1], rel[0]) - c.pose[2]))
        if abs(bearing) > np.radians(sc.cfg.fov_deg / 2):
            return "out_of_view"
    if c.vo is not None and c.vo["rav_empty"]:
        return "rav_empty"
    return "other"


def person_tracks(sc, method: str = "flow", max_extent: float = 1.2, min_len: int = 3) -> int:
    """Number of person-sized tracks with at least ``min_len`` cycles."""
    return sum(1 for tr in sc.trackers[method].tracks.values()
               if len(tr) >= min_len and np.median(tr.extent) <= max_extent)


def _longest_run(ids: list[int]) -> tuple[int, int, int]:
    """(length, start, track id) of the longest run of one track id (>= 0) in ``ids``."""
    best = (0, 0, -1)
    k = 0
    while k < len(ids):
        j = k
        while j < len(ids) and ids[j] == ids[k]:
            j += 1
        if ids[k] >= 0 and j - k > best[0]:
            best = (j - k, k, ids[k])
        k = j
    return best


def pedestrian_coverage(sc, method: str = "flow", min_cycles: int = 5) -> dict:
    """T-F4: which pedestrians were tracked, and how their tracked paths run.

    A pedestrian (a person other than the guide) counts as *seen* if visible (>= 2 beams) in
    at least ``min_cycles`` cycles, and as *tracked* if one track stays on it (nearest
    person-sized object within the CLEAR-MOT distance) for ``min_cycles`` consecutive cycles.
    The longest such run is classified against the robot's overall direction of travel:
    *parallel* (within 30 deg, either way), *crossing* (more than 60 deg) or *oblique*;
    runs shorter than 0.5 m are *standing*.  Static pillars: the drift of each pillar track's
    centre of gravity (max distance from its first value), although the pillar never moves.
    The units behind the fractions and the median, for tolerances over them:
    ``pedestrian_classes`` (one class per pedestrian seen, "untracked" if not tracked) and
    ``pillar_drift_m`` (one drift per pillar track).
    """
    cfg = sc.cfg
    names = [n for n, k in zip(sc.world.circles().name, sc.world.circles().kind, strict=True)
             if k == "person" and n != "guide"]
    pillars = [n for n, k in zip(sc.world.circles().name, sc.world.circles().kind, strict=True)
               if k == "pillar"]
    ids = {n: [] for n in names + pillars}
    pos = {n: [] for n in names}
    for c in sc.log:
        small = c.extent <= cfg.hyp_max_extent
        for n in ids:
            i = c.gt_names.index(n)
            tid = -1
            if c.gt_visible[i] and small.any():
                d = np.where(small, np.linalg.norm(c.cog - c.gt_pos[i], axis=1), np.inf)
                j = int(np.argmin(d))
                if d[j] <= cfg.mot_max_dist:
                    tid = int(c.ids[method][j])
            ids[n].append(tid)
            if n in pos:
                pos[n].append(c.gt_pos[i].copy())
    travel = sc.log[-1].pose[:2] - sc.log[0].pose[:2]
    u = travel / max(np.linalg.norm(travel), 1e-9)
    seen = tracked = 0
    kinds = {"parallel": 0, "crossing": 0, "oblique": 0, "standing": 0}
    per_ped = []  # the class of each pedestrian seen: one of kinds, or "untracked"
    for n in names:
        vis = sum(1 for c in sc.log if c.gt_visible[c.gt_names.index(n)])
        if vis < min_cycles:
            continue
        seen += 1
        length, start, _ = _longest_run(ids[n])
        if length < min_cycles:
            per_ped.append("untracked")
            continue
        tracked += 1
        disp = pos[n][start + length - 1] - pos[n][start]
        if np.linalg.norm(disp) < 0.5:
            kinds["standing"] += 1
            per_ped.append("standing")
            continue
        cos = abs(float(disp @ u)) / float(np.linalg.norm(disp))
        kind = ("parallel" if cos >= np.cos(np.radians(30)) else
                "crossing" if cos <= np.cos(np.radians(60)) else "oblique")
        kinds[kind] += 1
        per_ped.append(kind)
    tracks = sc.trackers[method].tracks
    drift = []
    for n in pillars:
        for tid in {t for t in ids[n] if t >= 0}:
            p = np.asarray(tracks[tid].cog)
            if len(p) >= min_cycles:
                drift.append(float(np.linalg.norm(p - p[0], axis=1).max()))
    return {"pedestrians_seen": seen, "pedestrians_tracked": tracked,
            "frac_pedestrians_tracked": tracked / seen if seen else float("nan"),
            **{f"tracked_{k}": v for k, v in kinds.items()},
            "pillar_tracks": len(drift),
            "pillar_drift_median_m": float(np.median(drift)) if drift else float("nan"),
            "pedestrian_classes": per_ped, "pillar_drift_m": drift}


def _unambiguous_objects(c, names: list[str], cfg) -> dict[str, int]:
    """The object of each visible circle of ``names`` in one cycle's log, where it is
    unambiguous: the person-sized object nearest to it within ``cfg.mot_max_dist`` whose
    nearest visible circle (person or pillar) is it."""
    small = c.extent <= cfg.hyp_max_extent
    vis = np.flatnonzero(c.gt_visible)
    if not len(vis) or not small.any():
        return {}
    d = np.linalg.norm(c.gt_pos[vis][:, None, :] - c.cog[None, :, :], axis=2)
    d[:, ~small] = np.inf
    out = {}
    for a, i in enumerate(vis):
        name = c.gt_names[i]
        if name not in names:
            continue
        j = int(np.argmin(d[a]))
        if d[a, j] <= cfg.mot_max_dist and int(np.argmin(d[:, j])) == a:
            out[name] = j
    return out


def correspondence_errors(sc, method: str = "flow") -> dict:
    """T-C1: the correspondence errors of ``method`` between consecutive scans.

    For every person (pedestrians and the guide) visible in two consecutive scans whose
    object is unambiguous in both (:func:`_unambiguous_objects`), the tracker should carry
    the object's track id from the first scan to the second (``corr_due`` such links).  An
    error is a different id in the second scan: ``corr_wrong`` if it is the id of another
    object of the first scan (a swap: the correspondence went to someone else),
    ``corr_broken`` if it is a new track although the person stayed in view.  A person
    hidden in one of the two scans is not counted: its re-birth after an occlusion is the
    same for every association rule (no coasting, T-C3).
    """
    names = [p.name for p in sc.world.people]
    due = wrong = broken = 0
    prev = None
    for c in sc.log:
        cur = _unambiguous_objects(c, names, sc.cfg)
        if prev is not None:
            pc, pm = prev
            ids_prev = set(pc.ids[method].tolist())
            for name, j in cur.items():
                if name not in pm:
                    continue
                due += 1
                a, b = int(pc.ids[method][pm[name]]), int(c.ids[method][j])
                if a != b:
                    if b in ids_prev:
                        wrong += 1
                    else:
                        broken += 1
        prev = (c, cur)
    return {"corr_due": due, "corr_errors": wrong + broken, "corr_wrong": wrong,
            "corr_broken": broken}


def paired_differences(df: pd.DataFrame, metrics=("mota", "num_switches", "num_fragmentations",
                                                  "corr_errors"),
                       a: str = "flow", b: str = "greedy") -> pd.DataFrame:
    """Per scan rate and seed: ``metric(a) - metric(b)`` for each metric (same scans, so the
    comparison is paired).  Columns ``scan_hz``, ``seed``, one per metric, and ``<metric>_b``
    (the baseline's value, for relative changes)."""
    rows = []
    for (hz, seed), g in df.groupby(["scan_hz", "seed"], sort=True):
        by = g.set_index("method")
        r = {"scan_hz": float(hz), "seed": int(seed)}
        for m in metrics:
            if m not in by.columns:
                continue
            r[m] = float(by.loc[a, m] - by.loc[b, m])
            r[f"{m}_b"] = float(by.loc[b, m])
        rows.append(r)
    return pd.DataFrame(rows)


def tc1_summary(df: pd.DataFrame, under_test: str = "flow") -> dict:
    """T-C1 numbers for the record, per scan rate ``<h>hz``: seeds, mean metrics of flow,
    greedy and global greedy, and the paired per-seed differences of the method under test
    (the flow; keys say ``flow``) minus greedy (lists, in seed order) with their medians and
    the seeds in which it is better; and its correspondence errors against greedy's
    (:func:`_correspondence_summary`)."""
    out: dict = {"method_under_test": under_test}
    d = paired_differences(df, a=under_test)
    for hz, g in d.groupby("scan_hz"):
        s = f"{hz:g}hz"
        sub = df[df.scan_hz == hz]
        out[f"n_seeds_{s}"] = int(len(g))
        for m in ("mota", "num_switches", "num_fragmentations"):
            for meth in ("flow", "greedy", "greedy_global"):
                vals = sub[sub.method == meth][m]
                if len(vals):
                    out[f"{m}_{meth}_{s}"] = float(vals.mean())
            out[f"d_{m}_{s}"] = [float(x) for x in g[m]]
            out[f"median_d_{m}_{s}"] = float(g[m].median())
        rel = -g["num_switches"] / g["num_switches_b"].where(g["num_switches_b"] > 0)
        out[f"median_switch_reduction_{s}"] = float(rel.median())
        out[f"switch_reduction_{s}"] = [float(x) for x in rel.dropna()]  # the median's units
        out[f"seeds_flow_fewer_switches_{s}"] = int((g["num_switches"] < 0).sum())
        out[f"seeds_flow_more_switches_{s}"] = int((g["num_switches"] > 0).sum())
        out[f"seeds_flow_fewer_frag_{s}"] = int((g["num_fragmentations"] < 0).sum())
        out[f"seeds_flow_more_frag_{s}"] = int((g["num_fragmentations"] > 0).sum())
        out[f"seeds_flow_higher_mota_{s}"] = int((g["mota"] > 0).sum())
        per_seed = sub[sub.method == sub.method.iloc[0]]["objects_per_scan"]  # same scans
        out[f"objects_per_scan_{s}"] = float(sub["objects_per_scan"].mean())
        out[f"objects_per_scan_per_seed_{s}"] = [float(x) for x in per_seed]
        if "corr_errors" in sub.columns:
            out.update(_correspondence_summary(sub, g, s, under_test))
    return out


def _correspondence_summary(sub: pd.DataFrame, g: pd.DataFrame, s: str,
                            under_test: str) -> dict:
    """T-C1's correspondence errors at one scan rate (suffix ``s``): per method the mean per
    seed and the rate per due link; for the method under test against greedy (keys say
    ``flow``), paired per seed: the differences, the seeds with fewer and with more errors,
    the two-sided sign test over the seeds that differ, and the reduction of the total."""
    from scipy.stats import binomtest

    out: dict = {}
    for meth in ("flow", "greedy", "greedy_global"):
        m = sub[sub.method == meth]
        if len(m):
            out[f"corr_errors_{meth}_{s}"] = float(m.corr_errors.mean())
            out[f"corr_wrong_{meth}_{s}"] = float(m.corr_wrong.mean())
            out[f"corr_error_rate_{meth}_{s}"] = float(m.corr_errors.sum() / m.corr_due.sum())
    a, b = sub[sub.method == under_test], sub[sub.method == "greedy"]
    out[f"corr_due_{s}"] = float(b.corr_due.mean())
    diff = g["corr_errors"]
    fewer, more = int((diff < 0).sum()), int((diff > 0).sum())
    out[f"d_corr_errors_{s}"] = [float(x) for x in diff]
    out[f"median_d_corr_errors_{s}"] = float(diff.median())
    out[f"seeds_flow_fewer_corr_{s}"] = fewer
    out[f"seeds_flow_more_corr_{s}"] = more
    out[f"corr_sign_p_{s}"] = float(binomtest(fewer, fewer + more, 0.5).pvalue
                                    if fewer + more else 1.0)
    tot_a, tot_b = float(a.corr_errors.sum()), float(b.corr_errors.sum())
    out[f"corr_errors_total_flow_{s}"] = tot_a
    out[f"corr_errors_total_greedy_{s}"] = tot_b
    out[f"corr_error_reduction_{s}"] = 1.0 - tot_a / tot_b if tot_b > 0 else float("nan")
    return out
