"""Configs and trials of the Martín et al. reproduction (``trial(config, seed)`` for
:func:`repro.runner.run_trials`).

* :class:`MartinConfig` -- the simulation and filter parameters (the paper's where it gives
  them: Table 1, the 1 Hz head sweep, images near +-90 deg, delta << 0.01);
* :func:`trial_state_changes` (:func:`state_change_walk`) -- M-C1 / M-F7: walk the corridor
  and stop at each detected state change; each stop is judged against the ground-truth node;
* :func:`trial_localization` -- M-F9/F10 (unknown start) and M-F12/F13 (known start): a
  guided walk filtered with eq 4 and eq 9.

``TRIALS`` and ``TRIAL_CONFIGS`` are what ``python -m repro run martin`` offers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse.csgraph import shortest_path

from repro.estimation.markov import (
    DIR_NAMES,
    TABLE1_FORWARD,
    TABLE1_TURN,
    SensorModel,
    TopologicalMarkov,
    belief_mode,
    build_action_model,
    entropy,
    known_belief,
    uniform_belief,
)
from repro.estimation.topomap import TopoMap, dir_to_heading
from repro.experiments.martin.map import WORLD_PATH, topomap_from_spec
from repro.experiments.martin.scene import SENSATIONS, OfficeSim
from repro.sensors.detectors_martin import classify_side
from repro.world import DiscreteOutcomeModel, load_spec


@dataclass(frozen=True)
class MartinConfig:
    """Parameters of the simulation and of the filter (paper values where it gives them).

    Paper: Table 1 outcome probabilities, head sweep [-90, 90] deg at 1 Hz, images near
    +-90 deg, delta << 0.01 for the known start. Ours (the paper is silent): everything else.

    ``turn_probs`` / ``forward_probs`` are the filter's action model; the simulated robot
    draws its outcomes from ``sim_turn_probs`` / ``sim_forward_probs`` when they are given
    (an ablation in which the model is wrong), else from the same Table 1.

    Negative controls: ``stop_rule="chance"`` replaces the state-change detector of M-C1 /
    M-F7 by one that stops at random, as often as there are node boundaries on the walk;
    a localization variant with ``motion`` False skips the movement step (eq 4).
    """

    world: str = str(WORLD_PATH)
    turn_probs: tuple = TABLE1_TURN  # the filter's action model (eq 7)
    forward_probs: tuple = TABLE1_FORWARD
    sim_turn_probs: tuple | None = None  # what the simulated robot does; None: as the filter
    sim_forward_probs: tuple | None = None
    speed: float = 0.25  # m/s, an AIBO-like walking speed
    sweep_hz: float = 1.0  # head sweep frequency (paper: 1 Hz)
    sigma_d: float = 0.05  # relative distance noise per metre
    sigma_theta: float = 0.03  # heading noise per rad turned / per m walked
    slip: float = 0.08  # systematic heading drift (rad/m): legged odometry is poor
    eye_height: float = 0.3
    ahead_cam: tuple = (120, 90, 90.0)  # width, height, horizontal fov (deg)
    side_cam: tuple = (48, 36, 90.0)
    side_zone_deg: float = 10.0  # images are taken when |pan| > 90 - this ("blue zone")
    ir_range: float = 1.5
    centring_gain: float = 1.0  # rad of heading offset per metre off-centre
    obstacle_dist: float = 0.45  # IR ahead below this: wait
    corridor_width: float = 2.0
    n_people: int = 4
    p_door_open: float = 0.2  # stationary fraction of open doors
    door_close_rate: float = 0.02  # 1/s for an open door; opening rate keeps p_door_open
    stop_into_node: float = 0.5  # m past a node boundary where a forward action stops
    debounce: int = 2  # consecutive side images needed to accept a landmark change
    max_lights: int = 8
    max_doors: int = 8
    n_steps: int = 40
    initial: str = "uniform"  # or "known"
    delta: float = 1e-4
    on_zero: str = "keep"
    sensor_tables: tuple | None = None  # from estimate_sensor_model(...).tables
    use_sensations: tuple = (True, True, True)  # lights, doors, landmarks (for ablations)
    variants: tuple | None = None  # ((name, initial, use_sensations[, motion]), ...), one walk
    c1_x_end: float = 29.0
    stop_rule: str = "landmarks"  # or "chance" (negative control of M-C1 / M-F7)

    def __post_init__(self):
        if self.stop_rule not in STOP_RULES:
            raise ValueError(f"stop_rule must be one of {', '.join(STOP_RULES)}, got "
                             f"{self.stop_rule!r}")


STOP_RULES = ("landmarks", "chance")


# --------------------------------------------------------------------------- trials


def state_change_walk(cfg: MartinConfig, seed: int) -> dict:
    """M-C1 / M-F7: walk corridor A eastwards, stop at every detected state change.

    The robot keeps a memory of the landmark on each side; a side image whose class differs
    from the memory in ``debounce`` consecutive images of that side is a state change. At a
    change the robot stops, looks at both sides again (one sweep) and refreshes its memory.
    A stop is correct if the robot is then in the node that follows the node of its previous
    stop (it neither stopped inside the same node nor skipped one).

    With ``cfg.stop_rule == "chance"`` (a negative control) the side images are taken and
    classified as before, but a stop is decided at random: at each half sweep with the
    probability that gives, on average, one stop per node boundary of the walk (the rate of
    a perfect detector), from its own generator (seeded by ``seed``).

    Returns ``{"stops": list of dict, "path": (n, 2) ground-truth positions, "n_boundaries"}``.
    """
    rng = np.random.default_rng(seed)
    start = np.array([0.6, 1.0 + rng.uniform(-0.2, 0.2), rng.normal(0, 0.03)])
    sim = OfficeSim(cfg, rng, start)
    tm = sim.tm
    memory = {+1: classify_side(sim.side_image(+1)), -1: classify_side(sim.side_image(-1))}
    pending = {+1: [None, 0], -1: [None, 0]}
    prev = tm.node_at(sim.pose[:2])
    stops = []
    path = [sim.pose[:2].copy()]
    flag = {"hit": False}
    chance = None
    if cfg.stop_rule == "chance":
        end = tm.node_at(np.array([cfg.c1_x_end, start[1]]))
        per_m = _hops_along(tm, prev, end, 1) / max(1e-9, cfg.c1_x_end - start[0])
        chance = (np.random.default_rng([seed, 1]), per_m * cfg.speed * 0.5 / cfg.sweep_hz)

    def on_tick(s: OfficeSim, side: int) -> None:
        path.append(s.pose[:2].copy())
        c = classify_side(s.side_image(side))
        if chance is not None:
            flag["hit"] = bool(chance[0].random() < chance[1])
            return
        if c == memory[side]:
            pending[side] = [None, 0]
            return
        if pending[side][0] == c:
            pending[side][1] += 1
        else:
            pending[side] = [c, 1]
        if pending[side][1] >= cfg.debounce:
            flag["hit"] = True

    def stop(s: OfficeSim) -> bool:
        return flag["hit"] or s.robot.pose[0] >= cfg.c1_x_end

    while sim.robot.pose[0] < cfg.c1_x_end:
        flag["hit"] = False
        sim.walk(cfg.c1_x_end - sim.robot.pose[0] + 0.5, on_tick=on_tick, stop=stop)
        if not flag["hit"]:
            break
        node = tm.node_at(sim.pose[:2])
        correct = node == tm.neighbors[prev, 1]
        stops.append({"x": float(sim.pose[0]), "y": float(sim.pose[1]), "t": sim.t,
                      "node": int(node), "prev_node": int(prev), "correct": bool(correct)})
        prev = node
        memory[+1] = classify_side(sim.side_image(+1))
        memory[-1] = classify_side(sim.side_image(-1))
        pending[+1], pending[-1] = [None, 0], [None, 0]
        sim.advance(1.0 / cfg.sweep_hz)
        if len(stops) > 200:
            raise RuntimeError("state-change walk: more than 200 stops; detector unstable")
    path.append(sim.pose[:2].copy())
    n_bound = _hops_along(tm, tm.node_at(start[:2]), tm.node_at(sim.pose[:2]), 1)
    return {"stops": stops, "path": np.array(path), "n_boundaries": int(n_bound)}


def trial_state_changes(cfg: MartinConfig, seed: int) -> dict:
    """One corridor walk (see :func:`state_change_walk`) summarised as one row.

    accuracy = correct stops / all stops (the operator's verdict of the paper);
    recall = correct stops / node boundaries passed.
    """
    w = state_change_walk(cfg, seed)
    n = len(w["stops"])
    n_ok = sum(s["correct"] for s in w["stops"])
    n_same = sum(s["node"] == s["prev_node"] for s in w["stops"])
    return {"n_stops": n, "n_correct": n_ok, "n_boundaries": w["n_boundaries"],
            "n_same_node": n_same, "n_skipped": n - n_ok - n_same,
            "accuracy": n_ok / n if n else float("nan"),
            "recall": n_ok / w["n_boundaries"] if w["n_boundaries"] else float("nan")}


def _hops_along(tm: TopoMap, a: int, b: int, d: int) -> int:
    n, k = 0, a
    while k != b and k >= 0 and n <= tm.n_nodes:
        k = tm.neighbors[k, d]
        n += 1
    return n


def corridor_hops(tm: TopoMap) -> np.ndarray:
    """Shortest paths over corridor/junction nodes only (rooms excluded) for the route."""
    import scipy.sparse as sp

    rows, cols = np.nonzero(tm.neighbors >= 0)
    tgt = tm.neighbors[rows, cols]
    ok = np.array([tm.nodes[i].kind != "room" and tm.nodes[j].kind != "room"
                   for i, j in zip(rows, tgt, strict=True)], bool)
    adj = sp.coo_matrix((np.ones(ok.sum()), (rows[ok], tgt[ok])),
                        shape=(tm.n_nodes, tm.n_nodes)).tocsr()
    return shortest_path(adj, directed=True, unweighted=True)


def route_action(tm: TopoMap, hops: np.ndarray, state: int, goal: int) -> str:
    """The action a guide would command from the true state towards ``goal`` (corridors)."""
    k, d = divmod(int(state), 4)
    best = None
    for dd in range(4):
        nb = tm.neighbors[k, dd]
        if nb >= 0 and tm.nodes[nb].kind != "room" and hops[nb, goal] < hops[k, goal]:
            best = dd
            break
    if best is None:
        return "TL"
    if best == d:
        return "F"
    return "TR" if (best - d) % 4 == 1 else "TL"


def trial_localization(cfg: MartinConfig, seed: int, beliefs: list | None = None) -> list[dict]:
    """M-F9/F10 (``initial="uniform"``) and M-F12/F13 (``initial="known"``).

    The robot starts in a random node of corridor A facing east or west and is guided back
    and forth between the west end of A and the north end of B (the guide sees the true state,
    like the operator of the paper's runs). Each step: the guide's action is executed with
    Table 1 noise, the filter applies eq 4 for the *commanded* action, the robot looks (one
    head sweep) and the filter applies eq 9. The error is the number of nodes between the
    mode of Bel and the true node. The outcome is drawn from ``cfg.sim_*_probs`` when given
    (the filter keeps ``cfg.turn_probs`` / ``cfg.forward_probs``).

    With ``cfg.variants`` (tuples ``(name, initial, use_sensations)`` or ``(name, initial,
    use_sensations, motion)``) several filters run on the *same* simulated walk (a paired
    comparison) and each row carries its ``variant``; otherwise one filter with
    ``cfg.initial`` and ``cfg.use_sensations``. A variant with ``motion`` False skips eq 4
    (a negative control: the belief is not moved when the robot acts).

    ``beliefs``: if a list is given, ``{variant: Bel}`` of every step is appended to it (to
    show the belief itself, e.g. animated over the map).
    """
    if cfg.sensor_tables is None:
        raise ValueError("trial_localization needs cfg.sensor_tables (estimate_sensor_model)")
    variants = cfg.variants or (("main", cfg.initial, cfg.use_sensations),)
    for v in variants:
        if len(v) not in (3, 4):
            raise ValueError(f"a variant is (name, initial, use_sensations[, motion]), got {v!r}")
        name, initial, use = v[:3]
        if initial not in ("uniform", "known"):
            raise ValueError(f"initial must be 'uniform' or 'known', got {initial!r}")
        if len(use) != 3:
            raise ValueError(f"variant {name}: use_sensations needs 3 flags, got {use!r}")
    motion = [bool(v[3]) if len(v) == 4 else True for v in variants]
    rng = np.random.default_rng(seed)
    spec_tm = topomap_from_spec(load_spec(cfg.world))
    a_nodes = [n.index for n in spec_tm.nodes if n.corridor == "A"]
    k0 = int(rng.choice(a_nodes))
    d0 = int(rng.choice([1, 3]))
    x0, y0, x1, y1 = spec_tm.nodes[k0].rect
    start = np.array([rng.uniform(x0 + 0.2, x1 - 0.2), 1.0 + rng.uniform(-0.2, 0.2),
                      dir_to_heading(d0) + rng.normal(0, 0.03)])
    sim = OfficeSim(cfg, rng, start)
    tm = sim.tm
    hops = corridor_hops(tm)
    dist = tm.hop_distances()
    ends = [min(a_nodes), max(n.index for n in tm.nodes if n.corridor == "B")]
    goal = ends[1] if d0 == 1 else ends[0]
    T = build_action_model(tm.neighbors, cfg.turn_probs, cfg.forward_probs)
    sensor = SensorModel([np.asarray(t) for t in cfg.sensor_tables], names=SENSATIONS)
    turn_model = DiscreteOutcomeModel(dict(enumerate(cfg.sim_turn_probs or cfg.turn_probs)))
    fwd_model = DiscreteOutcomeModel(dict(enumerate(cfg.sim_forward_probs
                                                    or cfg.forward_probs)))
    s_true = tm.state_of_pose(sim.pose)
    filters, bels = [], []
    for _name, initial, *_ in variants:
        filters.append(TopologicalMarkov(T, sensor, on_zero=cfg.on_zero))
        bels.append(uniform_belief(tm.n_states) if initial == "uniform"
                    else known_belief(tm.n_states, s_true, cfg.delta))
    rows = []
    action, outcome = None, 0
    for step in range(cfg.n_steps + 1):
        if step > 0:
            s_now = tm.state_of_pose(sim.pose)
            if s_now // 4 == goal:
                goal = ends[0] if goal == ends[1] else ends[1]
            action = route_action(tm, hops, s_now, goal)
            if action == "F":
                outcome = fwd_model.sample(rng)
                sim.walk(sim.forward_distance(outcome))
            else:
                outcome = turn_model.sample(rng)
                sim.turn(outcome if action == "TL" else -outcome)
        obs = sim.observe()
        s_true = tm.state_of_pose(sim.pose)
        for i, (name, _initial, use, *_) in enumerate(variants):
            filt = filters[i]
            moved = action is not None and motion[i]
            bel = filt.predict(bels[i], action) if moved else bels[i]
            bel = filt.update(bel, [o if u else None for o, u in zip(obs, use, strict=True)])
            bels[i] = bel
            if beliefs is not None:
                if i == 0:
                    beliefs.append({})
                beliefs[-1][name] = bel.copy()
            mode = belief_mode(bel)
            node_marg = bel.reshape(-1, 4).sum(axis=1)
            rows.append({
                "variant": name, "step": step, "action": action or "",
                "outcome": int(outcome), "true_state": int(s_true),
                "true_node": int(s_true // 4), "true_dir": DIR_NAMES[s_true % 4],
                "mode_state": mode, "error": int(dist[mode // 4, s_true // 4]),
                "entropy": entropy(bel), "p_true": float(bel[s_true]),
                "p_true_node": float(node_marg[s_true // 4]),
                "n_states_90": int(np.searchsorted(np.cumsum(np.sort(bel)[::-1]), 0.9) + 1),
                "obs_lights": obs[0], "obs_doors": obs[1], "obs_landmarks": obs[2],
                "x": float(sim.pose[0]), "y": float(sim.pose[1]),
                "degenerate": filt.n_degenerate,
            })
    return rows


# --------------------------------------------------------------------------- command line

def default_config() -> MartinConfig:
    return MartinConfig()


def localization_config() -> MartinConfig:
    """The localization trial's config as notebook 01 builds it: the sensor tables estimated
    from labelled renders (10 per state, seed 20240, additive smoothing 0.5;
    :func:`repro.experiments.martin.analysis.sensor_model`), one filter from the uniform
    start."""
    from dataclasses import replace

    from repro.experiments.martin.analysis import NotebookConfig, sensor_model

    return replace(MartinConfig(), sensor_tables=tuple(sensor_model(NotebookConfig()).tables))


TRIALS = {"state_changes": trial_state_changes, "localization": trial_localization}
TRIAL_CONFIGS = {"localization": localization_config}
