"""Run metrics of the Martín et al. experiments (M-C1, M-F9/F10, M-F12/F13).

The error of a step is the number of nodes between the mode of Bel and the true node (sec 4.2).
From the error series of one run:

* :func:`convergence_step` -- "when error stabilizes ... the robot has localized itself": the
  first step from which the error is 0 for a few consecutive steps;
* :func:`loss_episodes` / :func:`recovery` -- "lost for a few movements, ... then it recovers":
  maximal runs of non-zero error, and how many of them end within ``k`` steps.
"""

from __future__ import annotations

import numpy as np
import pandas as pd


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


def lost_after_convergence(df, conv) -> dict:
    """Per trial of ``df`` that converges (``conv``: its convergence step, NaN if never), the
    lengths of its lost episodes from the convergence step on."""
    return {t: lost_episodes(e.to_numpy(), int(conv[t]))
            for t, e in df.groupby("trial")["error"] if np.isfinite(conv[t])}


def unknown_start_stats(df, n_states: int) -> dict:
    """M-F9/F10 numbers of the unknown-start runs in ``df`` (columns trial, step, error,
    entropy): per-seed convergence step (``conv``, a Series), its median and the fraction of
    seeds that converge, the median normalised entropy at steps 0 and 2 and ``exp(H)`` at
    step 2 (the effective number of states), the mean length of the lost episodes after
    convergence, and the share of steps >= 20 with error 0.
    """
    conv = df.groupby("trial")["error"].apply(lambda e: convergence_step(e.to_numpy()))
    lost = [n for ep in lost_after_convergence(df, conv).values() for n in ep]
    h = df.groupby("step")["entropy"].median()
    return {"conv": conv, "entropy_step0": float(h[0]), "entropy_step2": float(h[2]),
            "exp_entropy_step2": float(np.exp(h[2] * np.log(n_states))),
            "convergence_median": float(conv.median()),
            "converged_fraction": float(np.isfinite(conv).mean()),
            "lost_mean": float(np.mean(lost)) if lost else 0.0,
            "late_error0": float((df[df["step"] >= 20]["error"] == 0).mean())}


def known_start_stats(kno, unk_same, k: int, min_len: int) -> dict:
    """M-F12/F13 numbers of the known-start runs ``kno``, paired with the unknown-start runs
    ``unk_same`` of the same walks (same trials and steps, in the same order).

    Returns the :func:`recovery` counts over all runs, ``longest`` (per trial, the longest
    lost episode, 0 if none), ``n_lost_runs``, ``max_episode``, ``error0_step0_known`` (share
    of seeds with error 0 at step 0), ``late_error0_known`` and ``same_mode_late`` (share of
    steps >= 20 where both filters have the same mode).
    """
    if len(kno) != len(unk_same) or not np.array_equal(kno[["trial", "step"]].to_numpy(),
                                                       unk_same[["trial", "step"]].to_numpy()):
        raise ValueError("known_start_stats: kno and unk_same must be the same walks, "
                         "row for row")
    eps = {t: loss_episodes(e.to_numpy()) for t, e in kno.groupby("trial")["error"]}
    rec = recovery([ep for t in eps for ep in eps[t]], k, min_len)
    late_k, late_u = kno[kno["step"] >= 20], unk_same[unk_same["step"] >= 20]
    longest = {t: max([n for n, _ in ep if n >= min_len], default=0) for t, ep in eps.items()}
    return {**rec, "longest": longest,
            "error0_step0_known": float((kno[kno["step"] == 0]["error"] == 0).mean()),
            "n_lost_runs": sum(v > 0 for v in longest.values()),
            "max_episode": max(longest.values()),
            "late_error0_known": float((late_k["error"] == 0).mean()),
            "same_mode_late": float((late_k["mode_state"].to_numpy()
                                     == late_u["mode_state"].to_numpy()).mean())}


def state_change_summary(df) -> dict:
    """The recorded M-C1 numbers of the corridor walks ``df`` (rows of
    :func:`trial_state_changes`, one per seed): mean / std accuracy, the pooled accuracy over
    all stops, mean recall and the wrong stops by kind."""
    return {"accuracy_mean": float(df["accuracy"].mean()),
            "accuracy_std": float(df["accuracy"].std()),
            "pooled": float(df["n_correct"].sum() / df["n_stops"].sum()),
            "recall_mean": float(df["recall"].mean()), "n_seeds": int(len(df)),
            "n_stops": int(df["n_stops"].sum()), "n_same_node": int(df["n_same_node"].sum()),
            "n_skipped": int(df["n_skipped"].sum())}


def unknown_units(df, stats: dict) -> dict:
    """Per-seed values behind the summary statistics of an unknown-start run ``df`` (for the
    notebook's spread checks), named as the statistic they guard."""
    at = {k: df[df["step"] == k].set_index("trial") for k in (0, 2)}
    lost = lost_after_convergence(df, stats["conv"])
    return {"entropy_step0": at[0]["entropy"], "entropy_step2": at[2]["entropy"],
            "n_states_90_step2": at[2]["n_states_90"],
            "convergence_median": stats["conv"].dropna(),
            "converged_fraction": np.isfinite(stats["conv"]),
            "lost_steps_per_seed": [sum(v) for v in lost.values()],
            "lost_episodes_per_seed": [len(v) for v in lost.values()],
            "late_error0": df[df["step"] >= 20].groupby("trial")["error"]
            .apply(lambda e: float((e == 0).mean()))}


def known_units(kno, unk, k: int, min_len: int) -> dict:
    """Per-seed values behind the known-start statistics (paired walks, as
    :func:`known_start_stats`), named as the statistic they guard (the counts over seeds are
    guarded by their mean per seed)."""
    late_k, late_u = kno[kno["step"] >= 20], unk[unk["step"] >= 20]
    eps = {t: loss_episodes(e.to_numpy()) for t, e in kno.groupby("trial")["error"]}
    rec = {t: recovery(ep, k, min_len) for t, ep in eps.items()}
    return {"error0_step0_known": kno[kno["step"] == 0]["error"].to_numpy() == 0,
            "late_error0_known": late_k.groupby("trial")["error"]
            .apply(lambda e: float((e == 0).mean())),
            "same_mode_late": pd.Series(late_k["mode_state"].to_numpy()
                                        == late_u["mode_state"].to_numpy())
            .groupby(late_k["trial"].to_numpy()).mean(),
            "n_recovered": [r["n_recovered"] for r in rec.values()],
            "n_decided": [r["n_decided"] for r in rec.values()],
            "n_censored": [r["n_censored"] for r in rec.values()],
            "n_lost_runs": [any(n >= min_len for n, _ in ep) for ep in eps.values()]}
