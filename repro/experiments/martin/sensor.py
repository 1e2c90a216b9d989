"""Sensor model of the Martín et al. reproduction: p(o|s) estimated from labelled renders.

The paper never gives its sensor model (sec 3.2). We estimate it the supervised way: render
labelled views from random poses inside every state of the office, run the three detectors,
count, and smooth (additive / Laplace), so that no observation is ever impossible.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from repro.estimation.markov import SensorModel
from repro.estimation.topomap import TopoMap, dir_to_heading
from repro.experiments.martin.scene import (
    SENSATIONS,
    OfficeSim,
    corridor_rects,
    detect_counts,
    n_values,
    random_corridor_point,
    sensations,
)
from repro.experiments.martin.trials import MartinConfig
from repro.experiments.martin.truth import doors_in_view, lights_in_view
from repro.sensors.detectors_martin import detect_doors

#: ``min_aspect`` that gives the door detector's shape rule as it was before issue 27 (a region
#: dropped only when shorter than 0.4 x its width), to report how the fix moved the counts
WIDE_ASPECT = 0.4


def sample_state_pose(tm: TopoMap, state: int, rng: np.random.Generator, lateral=0.3,
                      heading_sd_deg=3.0) -> np.ndarray:
    """A metric pose inside ``state``'s node, facing its direction (for labelled renders)."""
    k, d = divmod(int(state), 4)
    node = tm.nodes[k]
    x0, y0, x1, y1 = node.rect
    if node.kind == "room":
        xy = np.array([rng.uniform(x0 + 0.6, x1 - 0.6), rng.uniform(y0 + 0.6, y1 - 0.6)])
    else:
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        long_x = (x1 - x0) >= (y1 - y0) and node.kind != "junction"
        if node.kind == "junction":
            xy = np.array([cx + rng.uniform(-lateral, lateral), cy + rng.uniform(-lateral,
                                                                                   lateral)])
        elif long_x:
            xy = np.array([rng.uniform(x0 + 0.05, x1 - 0.05), cy + rng.uniform(-lateral,
                                                                                  lateral)])
        else:
            xy = np.array([cx + rng.uniform(-lateral, lateral), rng.uniform(y0 + 0.05,
                                                                             y1 - 0.05)])
    th = dir_to_heading(d) + np.radians(heading_sd_deg) * rng.standard_normal()
    return np.array([xy[0], xy[1], th])


def labelled_observations(cfg: MartinConfig, n_per_state: int, seed: int) -> dict:
    """Labelled renders: for every state, ``n_per_state`` random poses inside it with random
    doors open (p_door_open) and people about.

    Returns ``state``, ``obs`` (the clipped sensations), ``det`` (unclipped detected lights and
    doors ahead), ``doors_before`` (the doors ahead as the detector counted them before its
    shape rule was fixed, :data:`WIDE_ASPECT`), and the geometric truth of the ahead view from
    :mod:`repro.experiments.martin.truth`: ``lights_in_view``, ``lights_resolved``,
    ``doors_in_view``, ``doors_resolved``; plus the ``topomap``.
    """
    rng = np.random.default_rng(seed)
    sim = OfficeSim(replace(cfg, n_people=0), rng, (1.0, 1.0, 0.0))
    world, tm = sim.world, sim.tm
    rects = corridor_rects(world.spec)
    people = [world.add_person((-50.0 - i, -50.0), [], name=f"extra{i}") for i in range(
        cfg.n_people)]
    states, obs, det, truth, before = [], [], [], [], []
    for s in range(tm.n_states):
        for _ in range(n_per_state):
            for d in world.doors:
                world.set_door(d.name, bool(rng.random() < cfg.p_door_open))
            for p in people:
                xy = random_corridor_point(rng, rects[int(rng.integers(len(rects)))])
                p.body.position = (float(xy[0]), float(xy[1]))
            sim.robot.pose = sample_state_pose(tm, s, rng)
            left, right = sim.side_image(+1), sim.side_image(-1)
            ahead = sim.ahead_image()
            counts = detect_counts(ahead)
            states.append(s)
            obs.append(sensations(cfg, ahead, left, right, counts))
            det.append(counts)
            before.append(detect_doors(ahead, min_aspect=WIDE_ASPECT).count)
            li = lights_in_view(world, sim.robot.pose, sim.ahead_cam, cfg.eye_height)
            do = doors_in_view(world, sim.robot.pose, sim.ahead_cam, cfg.eye_height)
            truth.append((li.in_view, li.resolved, do.in_view, do.resolved))
    truth = np.array(truth, int).reshape(-1, 4)
    return {"state": np.array(states), "obs": np.array(obs, int), "topomap": tm,
            "det": np.array(det, int).reshape(-1, 2), "doors_before": np.array(before, int),
            **{k: truth[:, i] for i, k in enumerate(("lights_in_view", "lights_resolved",
                                                     "doors_in_view", "doors_resolved"))}}


def fit_sensor_model(states, obs, n_states: int, sizes, alpha: float = 1.0) -> SensorModel:
    """Supervised estimate of ``p(o_c|s)`` per sensation: counts + ``alpha`` (Laplace).

    ``p(o_c = v | s) = (n(s, v) + alpha) / (n(s) + alpha * V_c)``; with alpha > 0 no
    observation is ever impossible, so the filter never meets an all-zero likelihood.
    """
    if alpha < 0:
        raise ValueError(f"alpha must be >= 0, got {alpha}")
    states = np.asarray(states, int)
    obs = np.asarray(obs, int)
    tabs = []
    for c, m in enumerate(sizes):
        cnt = np.zeros((m, n_states))
        np.add.at(cnt, (np.clip(obs[:, c], 0, m - 1), states), 1.0)
        cnt += alpha
        tot = cnt.sum(axis=0, keepdims=True)
        tot[tot == 0] = 1.0
        t = cnt / tot
        t[:, cnt.sum(axis=0) == 0] = 1.0 / m  # a state never rendered: uninformative
        tabs.append(t)
    return SensorModel(tabs, names=SENSATIONS)


def estimate_sensor_model(cfg: MartinConfig, n_per_state: int = 6, seed: int = 12345,
                          alpha: float = 1.0) -> tuple[SensorModel, dict]:
    """Labelled renders -> smoothed sensor model (the paper does not give p(o|s))."""
    data = labelled_observations(cfg, n_per_state, seed)
    model = fit_sensor_model(data["state"], data["obs"], data["topomap"].n_states,
                             n_values(cfg), alpha)
    return model, data
