"""CLEAR-MOT scoring of a tracker against simulation ground truth (motmetrics).

MOTA = 1 - (misses + false positives + ID switches) / ground-truth objects;
MOTP = mean distance (m) between matched ground-truth objects and hypotheses;
fragmentations = number of times a ground-truth trajectory goes from tracked to untracked.
"""

from __future__ import annotations

import warnings

import numpy as np

__all__ = ["clear_mot", "MOT_COLUMNS"]

MOT_COLUMNS = (
    "mota",
    "motp",
    "num_switches",
    "num_fragmentations",
    "num_misses",
    "num_false_positives",
    "num_objects",
    "mostly_tracked",
)


def clear_mot(frames, max_dist: float = 0.5) -> dict:
    """Score a sequence of frames.

    Parameters
    ----------
    frames : iterable of (gt_ids, gt_pos, hyp_ids, hyp_pos)
        Per cycle: ground-truth object ids (k,) and positions (k, 2); hypothesis (track) ids
        (h,) and positions (h, 2).  Empty arrays are allowed.
    max_dist : float
        A hypothesis farther than this from a ground-truth object cannot match it (m).

    Returns
    -------
    dict with the keys of :data:`MOT_COLUMNS` (floats).  With no ground truth at all, MOTA and
    MOTP are NaN (undefined) and the counts are still reported.
    """
    import motmetrics as mm

    acc = mm.MOTAccumulator(auto_id=True)
    gmap: dict = {}
    hmap: dict = {}  # motmetrics wants numeric ids: map any hashable id to 0, 1, ...
    for gt_ids, gt_pos, hyp_ids, hyp_pos in frames:
        g = np.asarray(gt_pos, dtype=float).reshape(-1, 2)
        h = np.asarray(hyp_pos, dtype=float).reshape(-1, 2)
        d = np.sqrt(((g[:, None, :] - h[None, :, :]) ** 2).sum(-1))
        d[d > max_dist] = np.nan
        g_ids = [gmap.setdefault(k, len(gmap)) for k in np.asarray(gt_ids).tolist()]
        h_ids = [hmap.setdefault(k, len(hmap)) for k in np.asarray(hyp_ids).tolist()]
        acc.update(g_ids, h_ids, d)
    mh = mm.metrics.create()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        s = mh.compute(acc, metrics=list(MOT_COLUMNS), name="x")
    out = {k: float(s[k].iloc[0]) for k in MOT_COLUMNS}
    if out["num_objects"] == 0:
        out["mota"] = float("nan")
        out["motp"] = float("nan")
    return out
