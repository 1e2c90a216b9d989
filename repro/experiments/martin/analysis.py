"""Notebook 01's computations: the sweeps several items read and one function per item.

Every function ``m_*(config, n_seeds) -> dict`` returns exactly what ``results/<ITEM>.json``
records (the registry entries are in :mod:`repro.experiments.martin.items`). The notebook,
the robustness study, ``repro item`` and the tests call them; the notebook then plots from
the same sweeps, which :func:`repro.registry.shared` keeps per process:

* :func:`labelled` -- labelled renders of every state (the sensor model, M-SM, and the
  detector counts against the geometry, M-F5/F6);
* :func:`state_change_walks` -- the corridor walks of M-C1 and M-F7;
* :func:`localization_walks` and :func:`slip_walks` -- the guided walks of M-F9/F10 and
  M-F12/F13, with the Table 1 robot and with the robot that slips more than Table 1 says
  (:func:`walks`).

:class:`NotebookConfig` holds the notebook's settings around the simulation config
(:class:`~repro.experiments.martin.trials.MartinConfig`): the sensor model's estimation, the
root seeds, the recovery window, the ablations, and which negative control to compute.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd

from repro.estimation.markov import build_action_model
from repro.experiments.martin import metrics as MM
from repro.experiments.martin.map import topomap_from_spec
from repro.experiments.martin.scene import OfficeSim, render
from repro.experiments.martin.sensor import (
    WIDE_ASPECT,
    fit_sensor_model,
    labelled_observations,
)
from repro.experiments.martin.trials import (
    MartinConfig,
    state_change_walk,
    trial_localization,
    trial_state_changes,
)
from repro.experiments.martin.truth import (
    doors_in_view,
    lights_in_view,
    side_landmarks_by_raycast,
)
from repro.registry import shared
from repro.sensors.detectors_martin import detect_ceiling_lights, detect_doors
from repro.world import load_world

#: the localization filters run side by side on each walk: (name, initial belief, sensations
#: used[, motion step]); the last four are the negative controls of M-F9/F10 and M-F12/F13
VARIANTS = (("unknown", "uniform", (True, True, True)),
            ("known", "known", (True, True, True)),
            ("landmarks only", "uniform", (False, False, True)),
            ("unknown, no motion", "uniform", (True, True, True), False),
            ("known, no motion", "known", (True, True, True), False),
            ("unknown, no observations", "uniform", (False, False, False)),
            ("known, no observations", "known", (False, False, False)))
FILTERS = ("markov", "no motion", "no observations")
COUNTS = ("detected", "shuffled")


@dataclass(frozen=True)
class NotebookConfig:
    """Notebook 01's settings.

    ``martin``: the simulation and filter (:class:`MartinConfig`). ``alpha``: the sensor
    model's additive smoothing; ``n_per_state``: labelled renders per state for the sensor
    model the localization filters use (M-SM and M-F5/F6 take their render count from their
    seed count, 10 in the notebook, so the two share the renders); ``sensor_seed``,
    ``walks_seed``, ``localization_seed``: root seeds. ``k_recover`` / ``min_lost``: an
    episode of at least ``min_lost`` steps with error > 0 is "lost" and recovers if it ends
    within ``k_recover`` steps (M-F12/F13). ``sim_turn_probs`` / ``sim_forward_probs``: what
    the robot of the slipping-robot ablation draws (the filter keeps Table 1).
    ``ablations``: report the landmarks-only filter and run the slipping robot (read by the
    text, not by any verdict).

    Negative controls: ``filter`` "no motion" (the filters skip eq 4) or "no observations"
    (they skip eq 9), read from the same walks (:data:`VARIANTS`); ``counts`` "shuffled" (each
    render gets the detected counts of another render, M-F5/F6); the chance detector of
    M-C1 / M-F7 is ``martin.stop_rule``.
    """

    martin: MartinConfig = field(default_factory=MartinConfig)
    alpha: float = 0.5
    n_per_state: int = 10
    sensor_seed: int = 20240
    walks_seed: int = 101
    localization_seed: int = 202
    k_recover: int = 5
    min_lost: int = 2
    sim_turn_probs: tuple = (0.25, 0.60, 0.15, 0.0)
    sim_forward_probs: tuple = (0.30, 0.50, 0.15, 0.05)
    ablations: bool = True
    filter: str = "markov"
    counts: str = "detected"

    def __post_init__(self):
        if self.filter not in FILTERS:
            raise ValueError(f"filter must be one of {', '.join(FILTERS)}, got {self.filter!r}")
        if self.counts not in COUNTS:
            raise ValueError(f"counts must be one of {', '.join(COUNTS)}, got {self.counts!r}")


# ------------------------------------------------------------------------------ the map

def office(c: NotebookConfig):
    """``(world, topomap)`` of the office (seed 0, doors as in the file)."""
    world = load_world(c.martin.world, seed=0)
    return world, topomap_from_spec(world.spec)


def action_model(c: NotebookConfig) -> dict:
    """``p(s'|s,a)`` (eq 7) of the office from the filter's Table 1."""
    _, tm = office(c)
    return build_action_model(tm.neighbors, c.martin.turn_probs, c.martin.forward_probs)


def m_t1(c: NotebookConfig, n_seeds: int = 1) -> dict:
    """M-T1: the Table 1 outcomes as they land in p(s'|s,a), from node 2 of corridor A facing
    east (``forward_m``: m nodes ahead; ``turn_m``: m quarter turns left), one node from a
    wall (``wall_stay``, ``wall_pileup``: the blocked outcomes piled up on the last node),
    and the column sums."""
    _, tm = office(c)
    T = action_model(c)
    s_mid = 4 * 2 + 1  # node 2 (corridor A) facing east
    col = T["F"][:, s_mid].toarray().ravel()
    f_out = [col[4 * (2 + m) + 1] for m in range(4)]
    col_tl = T["TL"][:, s_mid].toarray().ravel()
    tl_out = [col_tl[4 * 2 + (1 - m) % 4] for m in range(4)]
    col_end = T["F"][:, 4 * 1 + 3].toarray().ravel()  # node 1 facing W: the wall 1 node away
    sums = np.concatenate([np.asarray(t.sum(axis=0)).ravel() for t in T.values()])
    return {**{f"forward_{m}": v for m, v in enumerate(f_out)},
            **{f"turn_{m}": v for m, v in enumerate(tl_out)},
            "wall_stay": col_end[7], "wall_pileup": col_end[3],
            "max_column_sum_error": float(np.abs(sums - 1).max()),
            "nnz_F": T["F"].nnz, "n_states": tm.n_states}


def side_probes(c: NotebookConfig) -> dict:
    """The ray-cast check of every corridor node's side landmarks, five probes along its
    centre line (:func:`~repro.experiments.martin.truth.side_landmarks_by_raycast`)."""
    world, tm = office(c)
    return side_landmarks_by_raycast(world, tm, n_probe=5)


def m_f2(c: NotebookConfig, n_seeds: int = 1) -> dict:
    """M-F2: nodes and states of the office, and :func:`side_probes`."""
    _, tm = office(c)
    kinds = pd.Series([n.kind for n in tm.nodes]).value_counts()
    probe = side_probes(c)
    return {"n_nodes": tm.n_nodes, "n_states": tm.n_states,
            "n_corridor": int(kinds.get("corridor", 0)),
            "n_junction": int(kinds.get("junction", 0)), "n_room": int(kinds.get("room", 0)),
            "n_probes": probe["n_probes"], "n_agree": probe["n_agree"]}


# ------------------------------------------------------------------------------ detections

#: the fixed views of Fig. 5, chosen before any count was computed
FIG5_VIEWS = {"A west end, facing E": (1.0, 1.0, 0.0), "A middle, facing E": (12.5, 1.0, 0.0),
              "crossing, facing N": (29.0, 1.0, np.pi / 2)}


def fig5_views(c: NotebookConfig) -> dict:
    """The Fig. 5 views: no people, every door closed but ``dN1``; per view the image, the
    lights and doors detected and what is in view and resolved by the geometry."""
    cfg = c.martin
    sim = OfficeSim(replace(cfg, n_people=0, p_door_open=0.0), np.random.default_rng(0),
                    (1.0, 1.0, 0.0))
    sim.world.set_door("dN1", True)
    out = {}
    for name, pose in FIG5_VIEWS.items():
        img = render(sim.ahead_cam, sim.world, pose, 0.0, cfg.eye_height)
        out[name] = {"image": img, "lights": detect_ceiling_lights(img),
                     "doors": detect_doors(img),
                     "lights_geo": lights_in_view(sim.world, pose, sim.ahead_cam,
                                                  cfg.eye_height),
                     "doors_geo": doors_in_view(sim.world, pose, sim.ahead_cam, cfg.eye_height)}
    return out


@shared
def labelled(martin: MartinConfig, n_per_state: int, seed: int) -> dict:
    """Labelled renders of every state (:func:`~repro.experiments.martin.sensor.
    labelled_observations`), kept per process."""
    return labelled_observations(martin, n_per_state, seed)


def corridor_renders(data: dict) -> np.ndarray:
    """Which labelled renders are of a corridor or crossing state (not a room)."""
    tm = data["topomap"]
    return np.array([tm.nodes[s // 4].kind != "room" for s in data["state"]])


def band_units(c: NotebookConfig, data: dict) -> dict:
    """Per corridor render and kind (``light``, ``door``): the detected count (shuffled over
    the renders for the ``counts="shuffled"`` control), the geometry's resolved and in-view
    counts, and whether the count is in the band [resolved, in view] and in the band widened
    by one."""
    corr = corridor_renders(data)
    det = data["det"][corr]
    if c.counts == "shuffled":  # another render's counts: the null of "counts follow the image"
        det = det[np.random.default_rng(c.sensor_seed).permutation(len(det))]
    out = {}
    for j, kind in enumerate(("light", "door")):
        lo, hi = data[f"{kind}s_resolved"][corr], data[f"{kind}s_in_view"][corr]
        d = det[:, j]
        out[kind] = {"det": d, "lo": lo, "hi": hi, "in_band": (lo <= d) & (d <= hi),
                     "in_band1": (lo - 1 <= d) & (d <= hi + 1)}
    return out


def m_f5_f6(c: NotebookConfig, n_seeds: int) -> dict:
    """M-F5/F6: the Fig. 5 view's counts, and over the corridor renders (``n_seeds`` labelled
    renders per state) the share of counts in the band [resolved, in view], in the band
    widened by one, above it, below it, and equal to the in-view count; ``*_before``: the
    door counts with the detector's shape rule as it was before issue 27 (not shuffled)."""
    v = fig5_views(c)["A west end, facing E"]
    out = {"fig5_lights": v["lights"].count, "fig5_doors": v["doors"].count,
           "fig5_doors_before": detect_doors(v["image"], min_aspect=WIDE_ASPECT).count,
           "fig5_lights_in_view": v["lights_geo"].in_view,
           "fig5_lights_resolved": v["lights_geo"].resolved,
           "fig5_doors_in_view": v["doors_geo"].in_view,
           "fig5_doors_resolved": v["doors_geo"].resolved}
    data = labelled(c.martin, n_seeds, c.sensor_seed)
    units = band_units(c, data)
    out["n_renders"] = int(len(units["light"]["det"]))
    before = data["doors_before"][corridor_renders(data)]
    out["n_doors_changed"] = int(np.sum(before != data["det"][corridor_renders(data), 1]))
    out["door_in_band_before"] = float(np.mean((units["door"]["lo"] <= before)
                                               & (before <= units["door"]["hi"])))
    for kind, u in units.items():
        out[f"{kind}_in_band"] = float(np.mean(u["in_band"]))
        out[f"{kind}_in_band1"] = float(np.mean(u["in_band1"]))
        out[f"{kind}_over"] = float(np.mean(u["det"] > u["hi"]))
        out[f"{kind}_under"] = float(np.mean(u["det"] < u["lo"]))
        out[f"{kind}_exact_in_view"] = float(np.mean(u["det"] == u["hi"]))
    return out


# ------------------------------------------------------------------------------ sensor model

def fit(c: NotebookConfig, data: dict):
    """The smoothed sensor model (additive ``c.alpha``) of labelled renders ``data``."""
    from repro.experiments.martin.scene import n_values

    return fit_sensor_model(data["state"], data["obs"], data["topomap"].n_states,
                            n_values(c.martin), c.alpha)


def sensor_model(c: NotebookConfig):
    """The sensor model the localization filters use (``c.n_per_state`` renders per state)."""
    return fit(c, labelled(c.martin, c.n_per_state, c.sensor_seed))


def m_sm(c: NotebookConfig, n_seeds: int) -> dict:
    """M-SM: the sensor model estimated from ``n_seeds`` labelled renders per state: how often
    the side-landmark code equals the map's (corridor states), its column sums and smallest
    entry."""
    data = labelled(c.martin, n_seeds, c.sensor_seed)
    model = fit(c, data)
    tm, st, obs = data["topomap"], data["state"], data["obs"]
    corr = corridor_renders(data)
    marks = np.array([3 * tm.landmarks(s)[0] + tm.landmarks(s)[1] for s in st])
    return {"n_renders": len(st), "alpha": c.alpha,
            "landmark_agreement": float(np.mean(obs[corr, 2] == marks[corr])),
            "max_column_sum_error": max(float(np.abs(t.sum(axis=0) - 1).max())
                                        for t in model.tables),
            "min_probability": min(float(t.min()) for t in model.tables)}


# ------------------------------------------------------------------------------ state changes

@shared
def state_change_walks(c: NotebookConfig, n_seeds: int) -> pd.DataFrame:
    """The corridor walks of M-C1 / M-F7 (one row per seed, :func:`trial_state_changes`)."""
    from repro.runner import run_trials

    return run_trials(trial_state_changes, c.martin, n_seeds, root_seed=c.walks_seed,
                      desc="M-C1 corridor walks")


def m_c1(c: NotebookConfig, n_seeds: int) -> dict:
    """M-C1: state-change accuracy over ``n_seeds`` corridor walks
    (:func:`~repro.experiments.martin.metrics.state_change_summary`)."""
    return MM.state_change_summary(state_change_walks(c, n_seeds))


@shared
def typical_walk(c: NotebookConfig, n_seeds: int) -> tuple[int, dict]:
    """``(position, walk)`` of the typical corridor walk, the one whose accuracy is closest to
    the median, simulated again with its seed to get its stops and path."""
    c1 = state_change_walks(c, n_seeds)
    i = MM.closest_to_median(c1["accuracy"])
    return i, state_change_walk(c.martin, int(c1.loc[i, "seed"]))


def m_f7(c: NotebookConfig, n_seeds: int) -> dict:
    """M-F7: the correct and wrong stops of the typical walk."""
    c1 = state_change_walks(c, n_seeds)
    i, walk = typical_walk(c, n_seeds)
    ok = [s["correct"] for s in walk["stops"]]
    n_ok = int(sum(ok))
    return {"typ_trial": int(c1.loc[i, "trial"]), "typ_correct": n_ok,
            "typ_wrong": len(ok) - n_ok, "typ_accuracy": n_ok / len(ok),
            "median_accuracy": float(c1["accuracy"].median())}


# ------------------------------------------------------------------------------ localization

def localization_config(c: NotebookConfig, sim_probs: bool = False) -> MartinConfig:
    """The localization walks' config: the estimated sensor tables and the filters of
    :data:`VARIANTS` side by side; with ``sim_probs`` the robot draws from
    ``c.sim_*_probs`` (the slipping robot) and only the unknown- and known-start filters run."""
    cfg = replace(c.martin, sensor_tables=tuple(sensor_model(c).tables),
                  variants=VARIANTS[:2] if sim_probs else VARIANTS)
    if sim_probs:
        cfg = replace(cfg, sim_turn_probs=c.sim_turn_probs,
                      sim_forward_probs=c.sim_forward_probs)
    return cfg


@shared
def walks(cfg: MartinConfig, n_seeds: int, root_seed: int, desc: str) -> pd.DataFrame:
    """:func:`trial_localization` over ``n_seeds`` seeds, kept per process."""
    from repro.runner import run_trials

    return run_trials(trial_localization, cfg, n_seeds, root_seed=root_seed, desc=desc)


def localization_walks(c: NotebookConfig, n_seeds: int) -> pd.DataFrame:
    """The guided walks of M-F9/F10 and M-F12/F13, each filtered by every filter of
    :data:`VARIANTS` (so the controls are paired with ours)."""
    return walks(localization_config(c), n_seeds, c.localization_seed,
                 "M-F9/F12 localization walks")


def slip_walks(c: NotebookConfig, n_seeds: int) -> pd.DataFrame:
    """The same seeds with the robot slipping more than the filter's Table 1 says."""
    return walks(localization_config(c, sim_probs=True), n_seeds, c.localization_seed,
                 "slipping robot, Table 1 filter")


def filters(c: NotebookConfig) -> tuple[str, str]:
    """The names of the unknown- and known-start variants of ``c.filter``."""
    if c.filter == "markov":
        return "unknown", "known"
    return f"unknown, {c.filter}", f"known, {c.filter}"


def belief_run(c: NotebookConfig, n_seeds: int, trial: int) -> tuple[pd.DataFrame, list]:
    """Walk ``trial`` of :func:`localization_walks` simulated again with its seed: its rows
    and the belief of every filter at every step (for the animation)."""
    loc = localization_walks(c, n_seeds)
    seed = int(loc.loc[loc["trial"] == trial, "seed"].iloc[0])
    beliefs: list = []
    rows = trial_localization(localization_config(c), seed, beliefs=beliefs)
    return pd.DataFrame(rows), beliefs


def variant(df: pd.DataFrame, name: str) -> pd.DataFrame:
    """The rows of one filter of the walks ``df``."""
    return df[df["variant"] == name].reset_index(drop=True)


def n_states(c: NotebookConfig) -> int:
    return office(c)[1].n_states


def m_f9_f10(c: NotebookConfig, n_seeds: int) -> dict:
    """M-F9/F10: the unknown-start statistics
    (:func:`~repro.experiments.martin.metrics.unknown_start_stats`), the states holding 90%
    of the belief at step 2, and (``c.ablations``) the landmarks-only filter and the slipping
    robot (keys ``abl_*``, ``mm_*``)."""
    loc = localization_walks(c, n_seeds)
    ns = n_states(c)
    unk = variant(loc, filters(c)[0])
    su = MM.unknown_start_stats(unk, ns)
    out = {**{k: su[k] for k in su if k != "conv"},
           "n_states_90_step2": unk.groupby("step")["n_states_90"].median()[2],
           "n_seeds": n_seeds}
    if not c.ablations or c.filter != "markov":
        return out
    abl = variant(loc, "landmarks only")
    sa = MM.unknown_start_stats(abl, ns)
    mean_err = abl.groupby("step")["error"].mean()
    smm = MM.unknown_start_stats(variant(slip_walks(c, n_seeds), "unknown"), ns)
    return {**out, "abl_convergence_median": sa["convergence_median"],
            "abl_exp_entropy_step2": sa["exp_entropy_step2"],
            "abl_first_below1": MM.first_below(mean_err, 1.0),
            "mm_forward_0": c.sim_forward_probs[0], "mm_turn_0": c.sim_turn_probs[0],
            **{f"mm_{k}": smm[k] for k in smm if k != "conv"}}


#: the known-start numbers M-F12/F13 records (for the matched and the slipping robot)
KNOWN_SHOWN = ("error0_step0_known", "n_lost_runs", "n_episodes", "n_recovered", "n_censored",
               "n_decided", "max_episode", "late_error0_known", "same_mode_late")
KNOWN_SLIP = ("n_episodes", "n_recovered", "n_censored", "n_decided", "late_error0_known",
              "same_mode_late", "max_episode")


def known_stats(c: NotebookConfig, loc: pd.DataFrame) -> dict:
    """:func:`~repro.experiments.martin.metrics.known_start_stats` of the walks ``loc``
    (the filters of ``c.filter``)."""
    unknown, known = filters(c)
    return MM.known_start_stats(variant(loc, known), variant(loc, unknown), c.k_recover,
                                c.min_lost)


def m_f12_f13(c: NotebookConfig, n_seeds: int) -> dict:
    """M-F12/F13: the known-start statistics paired with the unknown start on the same walks,
    and (``c.ablations``) the same for the slipping robot (keys ``mm_*``)."""
    sk = known_stats(c, localization_walks(c, n_seeds))
    out = {**{k: sk[k] for k in KNOWN_SHOWN}, "k_recover": c.k_recover,
           "min_lost_len": c.min_lost, "n_seeds_known": n_seeds}
    if not c.ablations or c.filter != "markov":
        return out
    skm = known_stats(c, slip_walks(c, n_seeds))
    return {**out, **{f"mm_{k}": skm[k] for k in KNOWN_SLIP}}
