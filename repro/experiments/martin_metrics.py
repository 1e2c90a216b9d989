"""Run metrics of the Martín et al. localization experiments (M-F9/F10, M-F12/F13).

The error of a step is the number of nodes between the mode of Bel and the true node (sec 4.2).
From the error series of one run:

* :func:`convergence_step` -- "when error stabilizes ... the robot has localized itself": the
  first step from which the error is 0 for a few consecutive steps;
* :func:`loss_episodes` / :func:`recovery` -- "lost for a few movements, ... then it recovers":
  maximal runs of non-zero error, and how many of them end within ``k`` steps.
"""

from __future__ import annotations

import numpy as np


def convergence_step(errors, run: int = 3) -> float:
    """First step from which the error is 0 for ``run`` consecutive steps (NaN if never)."""
    e = np.asarray(errors)
    for t in range(len(e) - run + 1):
        if np.all(e[t:t + run] == 0):
            return float(t)
    return float("nan")


def loss_episodes(errors, start: int = 0) -> list[tuple[int, bool]]:
    """``(length, ended)`` of each maximal run of non-zero error from step ``start`` on.

    ``ended`` is False for a run still going at the last step (its length is a lower bound).
    """
    out, n = [], 0
    for e in np.asarray(errors)[int(start):]:
        if e > 0:
            n += 1
        elif n:
            out.append((n, True))
            n = 0
    if n:
        out.append((n, False))
    return out


def lost_episodes(errors, start: int = 0) -> list[int]:
    """Lengths of the maximal runs of non-zero error from ``start`` on (open runs included)."""
    return [n for n, _ in loss_episodes(errors, start)]


def recovery(episodes: list[tuple[int, bool]], k: int, min_len: int = 1) -> dict:
    """How many lost episodes end within ``k`` steps.

    Only episodes of at least ``min_len`` steps count as "lost". An episode ends within ``k``
    if it ended (error back to 0) after at most ``k`` steps. One still open at the last step
    is a failure if it has already lasted more than ``k`` steps; otherwise it is undecided
    (censored) and left out.

    Returns
    -------
    dict
        ``n_episodes`` (lost episodes), ``n_recovered`` (ended within k), ``n_censored``
        (undecided), ``n_decided = n_episodes - n_censored``.
    """
    if k < 1 or min_len < 1:
        raise ValueError(f"k and min_len must be >= 1, got k={k}, min_len={min_len}")
    lost = [(n, ended) for n, ended in episodes if n >= min_len]
    rec = sum(1 for n, ended in lost if ended and n <= k)
    cens = sum(1 for n, ended in lost if not ended and n <= k)
    return {"n_episodes": len(lost), "n_recovered": rec, "n_censored": cens,
            "n_decided": len(lost) - cens}


def per_step_summary(df, cols=("error", "entropy")) -> dict:
    """Median, mean and quartiles over seeds of each column, per step."""
    g = df.groupby("step")
    return {c: g[c].agg(median="median", mean="mean", q25=lambda x: x.quantile(0.25),
                        q75=lambda x: x.quantile(0.75)) for c in cols}


def stable_from(values, threshold: float = 1.0) -> int:
    """First index after which ``values`` never exceed ``threshold`` again (len if never)."""
    v = np.asarray(values, float)
    above = np.nonzero(v > threshold)[0]
    return int(above[-1] + 1) if len(above) else 0


def first_below(values, threshold: float = 1.0) -> int:
    """First index where ``values`` is at most ``threshold`` (len if never)."""
    v = np.asarray(values, float)
    idx = np.nonzero(v <= threshold)[0]
    return int(idx[0]) if len(idx) else len(v)


def closest_to_median(values) -> int:
    """Position of the value closest to the median (the lowest position on ties).

    The typical run to show is the one whose metric is closest to the median over seeds.
    """
    v = np.asarray(values, float)
    if v.size == 0 or not np.isfinite(v).any():
        raise ValueError("closest_to_median: no finite values")
    d = np.abs(v - np.nanmedian(v))
    return int(np.nanargmin(d))
