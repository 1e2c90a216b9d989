# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3 (ipykernel)
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 01 · Topological Markov localization of a legged robot
#
# *F. Martín, V. Matellán, J. M. Cañas, C. Agüero: "Visual based localization of a legged
# robot with a topological representation". In H. Yussof (ed.), Robot Localization and Map
# Building, chapter 22, InTech, 2010.* An AIBO walks an office using its camera as its
# main sensor. It does not track a metric pose; it keeps a **belief over a few dozen
# topological states** and updates it with two atomic steps each time it moves.
#
# **States.** The office is cut into *nodes*, stretches with similar observations (a piece of
# corridor with a door on the right and a wall on the left, a crossing, a room). Each node has
# four states, one per orientation N, E, S, W: node $k$ gives states $4k, \dots, 4k+3$.
#
# **Initial belief.** Unknown position: $Bel_0(s_i) = 1/|S|$ (eq 1). Known state $j$:
# $Bel_0(s_i) = 0 + \delta$ for $i \ne j$, $Bel_0(s_j) = 1-\delta$, $\delta \ll 0.01$ (eq 2-3).
#
# **Movement step** (eq 4), for an action $a \in \{F, T_L, T_R\}$ (go forward to the next
# state with the same orientation, turn 90° left or right):
# $$Bel_t(s') = \sum_{s\in S} p(s' \mid s, a)\, Bel_{t-1}(s).$$
# The action model $p(s'|s,a)$ (eq 7) comes from Table 1: an action may do nothing, once,
# twice or three times.
#
# **Observation step** (eq 6, 8, 9): three independent sensations from the camera,
# $$Bel(s) = \eta\; p(o_{lights}|s)\, p(o_{doors}|s)\, p(o_{landmarks}|s)\, Bel(s),$$
# the number of ceiling lights seen ahead (a depth cue), the number of doors seen ahead, and
# the landmarks beside the robot (door or wall, left and right). The paper prints the
# product without the normaliser $\eta$; a belief must sum to one, so we normalise.
#
# **Quality.** The error is the number of nodes between the mode of $Bel$ and the true node;
# the entropy $H(Bel) = -\sum_s Bel(s)\log Bel(s)$ (eq 10). The paper reads entropy on a
# 0..1 scale ("near 1: the position cannot be determined"), so we **divide by
# $\log|S|$**, the entropy of the uniform belief: 1 = uniform, 0 = one state.
#
# The implementation is `repro.estimation.markov` (filter, eq 1-10), `repro.estimation.topomap`
# (map → nodes → states), `repro.sensors.detectors_martin` (OpenCV detectors),
# `repro.experiments.martin` (the simulated office and the trials), `martin.sensor` (the
# estimated sensor model), `martin.truth` (what the camera could see, from the geometry) and
# `martin.metrics` (convergence and loss episodes).

# %% tags=["hide-input"]
# %matplotlib inline
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from repro import registry
from repro.claims import render_rows, write_claims  # rows from rules + results, via update_claims
from repro.estimation.markov import (
    TABLE1_FORWARD,
    TABLE1_TURN,
    SensorModel,
    TopologicalMarkov,
    build_action_model,
    entropy,
    known_belief,
)
from repro.estimation.topomap import LANDMARK_NAMES
from repro.experiments.martin import analysis as MA
from repro.experiments.martin import metrics as MM
from repro.experiments.martin import robustness as MR
from repro.plotting import martin as MP
from repro.plotting.common import save_animation, savefig
from repro.prose import say
from repro.reference import check, check_spread, record, record_control
from repro.runner import scaled
from repro.sensors.detectors_martin import draw_detections

plt.rcParams["figure.dpi"] = 60  # on screen; files are saved at MP.DPI
N_SEEDS = scaled(20)  # the paper shows one run per experiment; we add 20 seeds
N_RENDERS = 10  # labelled renders per state (the sensor model, M-SM and M-F5/F6)
conf = MA.NotebookConfig()  # the notebook's settings; conf.martin: the simulation's
cfg = conf.martin
world, tm = MA.office(conf)
summary = {}

# %% [markdown]
# ## The two steps in numpy
#
# Before the package does it, the filter written out for the reader on a node graph
# `nb[k, d]` (the node reached from node $k$ going in direction $d$ = N, E, S, W, or -1 for a
# wall). The forward action of Table 1 advances 0, 1, 2 or 3 nodes with probabilities 0.20,
# 0.60, 0.15, 0.05 and keeps the orientation; where a wall comes first the robot stays at the
# last node it reached (our reading, see M-T1). Eq 4 is then a matrix-vector product, and
# eq 9 an element-wise product with the likelihood of what was seen, normalised.

# %%
FORWARD = [0.20, 0.60, 0.15, 0.05]  # Table 1, F: N, F, FF, FFF


def forward_model(nb):
    """p(s' | s, F) (eq 7) as a matrix T[s', s] over the states s = 4 k + d."""
    T = np.zeros((4 * len(nb), 4 * len(nb)))
    for k in range(len(nb)):
        for d in range(4):
            node = k
            for n_moves, p in enumerate(FORWARD):
                if n_moves > 0 and nb[node, d] >= 0:
                    node = nb[node, d]  # one more node ahead, unless a wall comes first
                T[4 * node + d, 4 * k + d] += p
    return T


def predict_by_hand(bel, T):
    """Movement step (eq 4): Bel_t(s') = sum_s p(s' | s, a) Bel_{t-1}(s)."""
    return (T * bel[None, :]).sum(axis=1)


def update_by_hand(bel, likelihood):
    """Observation step (eq 6/9): Bel(s) = eta p(o | s) Bel(s), eta making it sum to one."""
    post = likelihood * bel
    return post / post.sum()


# %% [markdown]
# ## The core idea in a few lines
#
# A three-node corridor, a robot facing east that sees "door on the left" in the middle node
# only. One forward step and one observation give the belief below: eq 4 spreads the mass
# along the corridor as Table 1 says, eq 9 keeps what agrees with the observation.

# %%
nb = np.array([[-1, 1, -1, -1], [-1, 2, -1, 0], [-1, -1, -1, 1]])  # 3 nodes in a row, E-W
T = build_action_model(nb)
door_left = np.array([0.1, 0.8, 0.1])  # p(door on the left | node), facing east
lik = np.repeat(door_left, 4) * np.tile([0.05, 1, 0.05, 0.05], 3)  # only east-facing sees it
toy = TopologicalMarkov(T, SensorModel([np.vstack([1 - lik, lik])]))
bel = known_belief(12, 4 * 0 + 1, delta=1e-4)  # node 0, facing east
bel = toy.predict(bel, "F")
print("after eq 4:", np.round(bel.reshape(3, 4)[:, 1], 3), "(east-facing states of nodes 0-2)")
bel = toy.update(bel, (1,))
print("after eq 9:", np.round(bel.reshape(3, 4)[:, 1], 3), f"entropy {entropy(bel):.2f}")

# %% tags=["hide-input"]
# the reader's eqs 4, 7 and 9 against the package, on the same corridor and observation
bel0 = known_belief(12, 1, delta=1e-4)
np.testing.assert_allclose(forward_model(nb), T["F"].toarray(), rtol=0, atol=1e-15)
bel_pred = predict_by_hand(bel0, forward_model(nb))
np.testing.assert_allclose(bel_pred, toy.predict(bel0, "F"), rtol=1e-13, atol=1e-16)
np.testing.assert_allclose(update_by_hand(bel_pred, lik), bel, rtol=1e-13, atol=1e-16)
print("forward_model, predict_by_hand, update_by_hand == the package (rtol 1e-13)")

# %% [markdown]
# ## M-F2 · Map → nodes → states
#
# **Reconstruction:** the paper's office map is only shown as a figure we do not have, so we
# built our own office (`data/worlds/martin_office.json`, generated by
# `repro.experiments.martin.map.office_spec`): an L of two 2 m wide corridors (30 m east-west,
# then 10 m north-south) with 11 doors on both sides, a 3 × 3 m room behind each door, and
# ceiling lights every 2.5 m. The door pattern of the first 12 m of the long corridor repeats
# in the next 12 m, so several stretches look identical beside the robot, as the paper's
# office does ("presenting symmetry in many cases"); only the lights counted ahead differ.
#
# The decomposition is automatic (`build_topomap`): the corridor axis is cut at every door
# edge and at the crossing, so each piece has constant side landmarks (wall / door / opening);
# the crossing is one node and each room is one node, connected through its door.
#
# What can be checked here is not a result about the world: the number of states is 4 × the
# number of nodes *by definition* (a **configuration sanity check**), and the decomposition
# is checked against the geometry it was derived from: from five points along the centre
# line of every corridor node a ray is cast to each side (`side_landmarks_by_raycast`); what
# it hits first (door, wall, nothing within 1.5 m) must be the node's landmark in the map.

# %%
fig = MP.plot_topomap(world, tm)
savefig(fig, "M-F2_map_nodes_states", dpi=MP.DPI)
f2 = registry.compute("M-F2", conf)
record("M-F2", f2)
probe = MA.side_probes(conf)
print(pd.Series({k: f2[f"n_{k}"] for k in ("corridor", "room", "junction")}).to_string(),
      f"\nnodes {f2['n_nodes']}, states {f2['n_states']}")
print(f"side landmarks by ray casting equal to the map's: {f2['n_agree']}/{f2['n_probes']}"
      f" probes; disagreements: {probe['disagree'] or 'none'}")
summary["M-F2 nodes / states"] = f"{f2['n_nodes']} / {f2['n_states']}"
summary["M-F2 ray-cast side probes agreeing"] = f"{f2['n_agree']}/{f2['n_probes']}"

# %% tags=["hide-input"]
for name in ("n_nodes", "n_states", "n_probes", "n_agree", "n_corridor", "n_junction", "n_room"):
    check(f"M-F2/{name}", f2[name])  # n_states: a configuration sanity check (4 per node)
check("M-F2/n_probes_disagree", f2["n_probes"] - f2["n_agree"])

# %% [markdown]
# ## M-T1 · Table 1: action uncertainty as the transition matrix $p(s'|s,a)$
#
# | action | N | T / F | TT / FF | TTT / FFF |
# |---|---|---|---|---|
# | turn left / right | 0.15 | 0.70 | 0.15 | 0.0 |
# | go forward | 0.20 | 0.60 | 0.15 | 0.05 |
#
# `build_action_model` turns the node graph and Table 1 into three sparse column-stochastic
# matrices $T_a[s', s]$. A turn changes only the orientation (left: N→W→S→E). That the
# entries equal Table 1 holds **by construction**; the check below only guards the build.
#
# **Reconstruction:** the paper does not say what "go forward twice" means in front of a
# wall; we let the robot stop at the last node it can reach, so the missing outcomes' mass
# piles up there. The matrices below show the north- and east-facing states of the first
# six nodes of the long corridor.

# %%
T = MA.action_model(conf)
sel = np.array([4 * k + d for k in range(6) for d in (0, 1)])
labels = [MP.direction_label(s) for s in sel]
fig = MP.plot_action_model(T, sel, labels, {"turn (TL, TR)": TABLE1_TURN,
                                            "forward (F)": TABLE1_FORWARD})
savefig(fig, "M-T1_action_model", dpi=MP.DPI)
t1 = registry.compute("M-T1", conf)
record("M-T1", t1)
f_out = [t1[f"forward_{m}"] for m in range(4)]
tl_out = [t1[f"turn_{m}"] for m in range(4)]
print("forward from node 2 facing E -> nodes 2..5:", np.round(f_out, 3))
print("turn left from node 2 facing E -> E, N, W, S:", np.round(tl_out, 3))
print("forward from node 1 facing W: stay", t1["wall_stay"], " node 0", t1["wall_pileup"])
print("largest column-sum error", t1["max_column_sum_error"], "; nonzeros:",
      {a: t.nnz for a, t in T.items()})
summary["M-T1 F outcomes"] = " ".join(f"{v:.2f}" for v in f_out)
summary["M-T1 TL outcomes"] = " ".join(f"{v:.2f}" for v in tl_out)

# %% tags=["hide-input"]
for name in (*(f"forward_{m}" for m in range(4)), *(f"turn_{m}" for m in range(4)),
             "wall_stay", "wall_pileup", "max_column_sum_error", "nnz_F", "n_states"):
    check(f"M-T1/{name}", t1[name])

# %% [markdown]
# ## The simulated legged robot
#
# `OfficeSim` (in `repro.experiments.martin`) moves the robot through the pymunk office:
#
# * an action's outcome is drawn from Table 1 (`DiscreteOutcomeModel`); going forward *k*
#   states walks until 0.5 m past the *k*-th node boundary; the walk itself has odometry
#   noise and a systematic slip of 0.08 rad/m (`OdometryNoise`), as legged odometry is poor;
# * the head sweeps [−90°, 90°] at 1 Hz; every half sweep the infrared on the head reads the
#   side wall (the centring controller steers by the left-right difference) and, passing the
#   middle, straight ahead (the robot waits while a person is closer than 0.45 m);
# * side images are taken in the "blue zone" within 10° of ±90°, one ahead image when at rest;
# * four people walk the corridors, doors open and close at random (20% open on average).
#
# **Reconstruction:** the walking speed (0.25 m/s), noise levels, camera (120 × 90 ahead,
# 48 × 36 sideways, 90° field of view, 0.3 m high), people and door rates are our choices;
# the paper gives none of them. In the localization runs a guide who sees the true state
# chooses the actions (the paper's operator led the robot "from position 1 to position 2"):
# back and forth between the west end of the long corridor and the north end of the short one.

# %% [markdown]
# ## M-F5/F6 · Detecting ceiling lights and doors in rendered images
#
# Fig. 5 of the paper: "Detecting 6 ceiling lights and 8 doors". Our detectors
# (`repro.sensors.detectors_martin`) run on the rendered pixels with OpenCV:
#
# * **ceiling lights**: pixels with every channel ≥ 235 above the horizon, connected
#   components (green boxes);
# * **doors**: an HSV colour filter for the door colour; a component counts as a door if it is
#   at least 3 px tall, reaches below the horizon (it stands on the floor), and is at least
#   1.2 times as tall as wide (a door leaf, narrower still seen at an angle down the
#   corridor, or a jamb: "the doors are supposed to be perpendicular to the floor and the
#   jambs parallel to them", sec 3.2) or, cut off by the top of the image, at least 0.4
#   times (a door seen face-on from close by) (blue boxes);
# * **nearby landmarks**: in a side image, the median row where the floor meets the first
#   surface in the central 40% of columns tells *near surface* from *opening*; a near surface
#   that is more than 30% door-coloured is a door, else a wall.
#
# The views are fixed poses chosen before looking at any count: the west end of the long
# corridor looking east, its middle, and the crossing looking north, with one door open.
#
# **What the camera could see, from the geometry** (`repro.experiments.martin.truth`, which
# does not look at pixels): sample points of every light (centre and rim) and every door
# (leaf and frame posts; an open door shows only its posts) are projected with the pinhole
# model, and each line of sight is ray cast for occlusion. An object is **in view** if one
# of its points is inside the image and unoccluded, and **resolved** if its visible points
# also span at least 1 px across and up. A correct detector counts at least what is resolved
# and at most what is in view: far down the corridor, lights and doors are in view but
# smaller than a pixel, and may or may not be hit by a pixel.
#
# **Rule (stated before the counts were computed):** over the labelled renders of the
# corridor and crossing states (sensor model section below), the detected count lies in the
# band *resolved ≤ detected ≤ in view* in ≥ 80% of renders, for lights and for doors:
# reproduced; within the band widened by one on each side in ≥ 80%: partly.
#
# **Negative control (chosen before it was run):** the same renders with the counts of
# another render (a seeded permutation over the corridor renders): counts with the same
# distribution that ignore the image. A rule that such counts pass as well could not tell a
# detector from a guess.
#
# **The door detector was fixed (issue 27).** Until then its shape test never used its
# `min_aspect` parameter: any region at least 0.4 × as tall as wide was kept, unlike its
# documentation (taller than wide, or a door seen face-on). It now does what it says; the
# row reports the counts of the rule as it was next to the fixed one, and every sensor model
# and localization run below was re-run with the fixed detector. (A first version of the
# fix kept only regions 1.2 × as tall as wide and lost the doors seen face-on from 1 m away,
# in the north- and south-facing states of the corridor's door stretches; the face-on case
# of the documentation, a region cut off by the top of the image, restored them.)

# %%
views = MA.fig5_views(conf)  # the three fixed views, one door open, nobody about
imgs, ann, titles = [], [], []
for name, v in views.items():
    L, D, gl, gd = v["lights"], v["doors"], v["lights_geo"], v["doors_geo"]
    imgs.append(v["image"])
    ann.append(draw_detections(v["image"], L, D, scale=3))
    titles.append(f"{name}: {L.count} lights ({gl.resolved} resolved, {gl.in_view} in view),"
                  f"\n{D.count} doors ({gd.resolved} resolved, {gd.in_view} in view)")
    print(titles[-1].replace("\n", " "))
fig = MP.plot_detections(imgs, ann, titles)
savefig(fig, "M-F5_F6_detections", dpi=MP.DPI)
west = views["A west end, facing E"]
summary["M-F5 lights / doors (A west end)"] = f"{west['lights'].count} / {west['doors'].count}"

# %% [markdown]
# ## The sensor model $p(o|s)$ (not in the paper)
#
# **Reconstruction:** the paper never gives $p(o|s)$. We estimate it the supervised way
# (`repro.experiments.martin.sensor`): for every state we render 10 labelled views from
# random poses inside its node (heading within a few degrees of its orientation, doors open
# with probability 0.2, people placed at random in the corridors), run the three detectors,
# and count. With additive (Laplace) smoothing $\alpha = 0.5$,
# $p(o_c = v \mid s) = (n_{s,v} + \alpha) / (n_s + \alpha V_c)$,
# so no observation is ever impossible (a **method check** below). The training renders use
# their own seed, different from every trial. (Should an all-zero likelihood reach the filter
# anyway, e.g. with $\alpha = 0$, `correct()` keeps the predicted belief and counts the event
# instead of producing NaN; `on_zero="uniform"` restarts from eq 1. Both are tested.)

# %%
sm = registry.compute("M-SM", conf, N_RENDERS)
record("M-SM", sm)
renders = MA.labelled(cfg, N_RENDERS, conf.sensor_seed)  # shared with M-F5/F6 below
model = MA.fit(conf, renders)
values = [[str(v) for v in range(cfg.max_lights + 1)], [str(v) for v in range(cfg.max_doors + 1)],
          [f"{LANDMARK_NAMES[v // 3][0]}/{LANDMARK_NAMES[v % 3][0]}" for v in range(9)]]
fig = MP.plot_sensor_model(model, tm, values)
savefig(fig, "M-SM_sensor_model", dpi=MP.DPI)
print(f"labelled renders: {sm['n_renders']}; side-landmark code equal to the map's (corridor "
      f"states): {sm['landmark_agreement']:.2f}; smallest p(o|s) {sm['min_probability']:.2e}")
summary["M-SM landmark agreement"] = round(sm["landmark_agreement"], 3)

# %% [markdown]
# ### M-F5/F6 · Detected counts against the geometry
#
# The rule stated above, on the corridor and crossing renders: for each kind, the share of
# renders whose detected count lies in *[resolved, in view]*, and in the band widened by one.
# Shown too: where the count leaves the band (above: false or split detections; below:
# misses), and how often it equals the in-view count exactly.

# %%
f56 = registry.compute("M-F5/F6", conf, N_RENDERS)
record("M-F5/F6", f56)
ctl56 = registry.compute_control("M-F5/F6", conf, N_RENDERS)  # counts of another render
record_control("M-F5/F6", ctl56)
print(pd.DataFrame({k: [f56[f"{k}_{m}"] for m in ("in_band", "in_band1", "over", "under",
                                                  "exact_in_view")]
                    for k in ("light", "door")},
                   index=["in band", "band +-1", "above in view", "below resolved",
                          "= in view"]).round(3).to_string())
print(f"({f56['n_renders']} corridor and crossing renders)")
summary["M-F5 in band: lights / doors"] = (f"{f56['light_in_band']:.3f} / "
                                           f"{f56['door_in_band']:.3f}")

# %% tags=["hide-input"]
for name in ("fig5_lights", "fig5_doors", "fig5_doors_before", "fig5_lights_in_view",
             "fig5_lights_resolved", "fig5_doors_in_view", "fig5_doors_resolved", "n_renders",
             "n_doors_changed"):
    check(f"M-F5/{name}", f56[name])
in_band = MA.band_units(conf, renders)  # per render: the count against the geometry
before = renders["doors_before"][MA.corridor_renders(renders)]
for kind, u in in_band.items():
    for name, per_render in (("in_band", u["in_band"]), ("in_band1", u["in_band1"]),
                             ("over", u["det"] > u["hi"]), ("under", u["det"] < u["lo"]),
                             ("exact_in_view", u["det"] == u["hi"])):
        check_spread(f"M-F5/{kind}_{name}", per_render)
check_spread("M-F5/door_in_band_before",
             (in_band["door"]["lo"] <= before) & (before <= in_band["door"]["hi"]))
for name in ("landmark_agreement", "max_column_sum_error", "min_probability", "alpha",
             "n_renders"):
    check(f"M-SM/{name}", sm[name])

# %% tags=["remove-input"]
say("Over the {n_renders} corridor and crossing renders the light count lies between what "
    "is resolved and what is in view in {light_in_band:.0%} of renders and the door count in "
    "{door_in_band:.0%}. With the door detector's shape rule as it was before the fix the "
    "door count was in the band in {door_in_band_before:.0%} of renders (the fix changed the "
    "door count of {n_doors_changed} of them), and the Fig. 5 view shows "
    "{fig5_doors_before} doors with the old rule, {fig5_doors} with the new one. Counts "
    "taken from another render (the control) are in the band in "
    "{c_light_in_band:.0%} (lights) and {c_door_in_band:.0%} (doors) of renders.",
    "M-F5/F6", {f"c_{k}": v for k, v in ctl56.items()})

# %% [markdown]
# ## M-C1 · State-change detection accuracy (paper: 82%)
#
# The paper's test: the robot goes forward along the corridor and stops whenever it detects a
# new state; an operator judges each stop. Ours: the robot walks the long corridor from its
# west end to the crossing (13 node boundaries) with people about and doors opening. It keeps
# a memory of the landmark on each side; when a side image disagrees with the memory in two
# consecutive images of that side, it stops, looks at both sides again and refreshes its
# memory. A stop is **correct** if the robot is then in the node after the node of its
# previous stop (no stop inside the same node, no node skipped).
#
# **Reconstruction:** the two-image confirmation and the judging rule are ours; accuracy is
# correct stops / all stops (the operator's count). We also report recall (correct stops /
# boundaries passed).
#
# **Rule:** reproduced if the mean accuracy over seeds is within 10 points of 82%, partly
# within 20 points. (Pre-registration: this rule was written in the same commit as the first
# results, not before them; the row says so.)
#
# **Free parameters.** The accuracy is set by choices of ours that the paper does not give:
# how many people walk the corridor, how often doors are open, and the debounce (how many
# side images must agree before the robot accepts a change). The robustness study
# (`make robustness`, `results/robustness/M.json`) recomputes this item at each of them;
# the row reports the range of the accuracy over its settings.
#
# **Negative control:** a detector that stops at random, once per node boundary of the walk
# on average (the rate of a perfect detector), on walks with the same people and doors. It
# asks whether an accuracy near 82% could come from stopping at the right rate alone.

# %%
mc1 = registry.compute("M-C1", conf, N_SEEDS)
record("M-C1", mc1)
record("M-C1_range", MR.c1_range(MR.robustness_record()))  # over the free parameters
ctl_c1 = registry.compute_control("M-C1", conf)  # the chance detector, 10 walks
record_control("M-C1", ctl_c1)
c1 = MA.state_change_walks(conf, N_SEEDS)  # the walks behind it, one row per seed
print(c1[["n_stops", "n_correct", "n_same_node", "n_skipped", "accuracy", "recall"]].describe()
      .loc[["mean", "std", "min", "max"]].round(3).to_string())
print(f"pooled accuracy {mc1['pooled']:.3f} over {mc1['n_stops']} stops")
summary["M-C1 accuracy mean / std"] = (f"{mc1['accuracy_mean']:.3f} / "
                                       f"{mc1['accuracy_std']:.3f}")
summary["M-C1 recall mean"] = round(mc1["recall_mean"], 3)
summary["M-C1 wrong stops: same node / skipped"] = f"{mc1['n_same_node']} / {mc1['n_skipped']}"

# %% tags=["hide-input"]
check_spread("M-C1/accuracy_mean", c1["accuracy"])
check_spread("M-C1/recall_mean", c1["recall"])
for col in ("n_stops", "n_same_node", "n_skipped"):  # totals over seeds, guarded per seed
    check_spread(f"M-C1/{col}", c1[col])
for name in ("accuracy_std", "pooled", "n_seeds"):
    check(f"M-C1/{name}", mc1[name])
c1_range = MR.c1_range(MR.robustness_record())
for name in ("acc_min", "acc_max", "n_settings", "study_seeds"):  # from the robustness study
    check(f"M-C1/{name}", c1_range[name])

# %% tags=["remove-input"]
say("Over {n_seeds} walks the state changes are {accuracy_mean:.0%} correct on average "
    "(paper: 82%), {pooled:.0%} of all {n_stops} stops pooled; the robot finds "
    "{recall_mean:.0%} of the boundaries it passes. The detector stopping at random at the "
    "boundary rate stops {c_n_stops} times and is right in {c_accuracy_mean:.0%}. Over the "
    "{n_settings} settings of the robustness study ({study_seeds} seeds each) our accuracy "
    "ranges from {acc_min:.0%} ({acc_min_at}) to {acc_max:.0%} ({acc_max_at}): the number is "
    "ours to set as much as the paper's to reproduce.", "M-C1", "M-C1_range",
    {f"c_{k}": v for k, v in ctl_c1.items()})

# %% [markdown]
# ## M-F7 · Correct (blue circles) and wrong (red boxes) state changes
#
# One walk: the typical run is the seed whose accuracy is closest to the median.
#
# **Rule (changed after seeing results, issue 27):** reproduced if that walk shows both kinds
# of stop and at least 72% of its stops are correct (M-C1's band, 10 points below the paper's
# 82%); partly if it shows more correct than wrong ones. Before, "both kinds, mostly correct"
# was enough, which any detector between 50% and 100% accuracy passes. **Negative control:**
# the chance detector of M-C1, its typical walk.

# %%
f7 = registry.compute("M-F7", conf, N_SEEDS)
record("M-F7", f7)
ctl_f7 = registry.compute_control("M-F7", conf)  # its typical walk
record_control("M-F7", ctl_f7)
i_typ, walk = MA.typical_walk(conf, N_SEEDS)
stops = pd.DataFrame(walk["stops"])
fig = MP.plot_state_changes(world, tm, stops, walk["path"],
                            f"state changes on the typical walk: {f7['typ_correct']} correct, "
                            f"{f7['typ_wrong']} wrong")
savefig(fig, "M-F7_state_changes", dpi=MP.DPI)
summary["M-F7 typical run correct/stops"] = f"{f7['typ_correct']}/{len(stops)}"

# %% tags=["hide-input"]
check("M-F7/typ_accuracy", stops["correct"].mean())
for name in ("typ_correct", "typ_wrong", "typ_trial"):
    check(f"M-F7/{name}", f7[name])
check_spread("M-F7/median_accuracy", c1["accuracy"])
# the walk is one seeded simulation: its ground-truth path is deterministic, so a changed
# motion, slip or centring constant moves it even when the stop counts stay the same
check("M-F7/path_mean_abs_dy_m", float(np.abs(np.diff(np.asarray(walk["path"])[:, 1])).mean()))

# %% tags=["remove-input"]
say("On the typical walk {typ_correct} stops are correct and {typ_wrong} "
    "{'is' if typ_wrong == 1 else 'are'} wrong ({typ_accuracy:.0%} correct). The typical "
    "walk of the chance detector: "
    "{c_typ_correct} correct and {c_typ_wrong} wrong stops ({c_typ_accuracy:.0%}).",
    "M-F7", {f"c_{k}": v for k, v in ctl_f7.items()})

# %% [markdown]
# ## M-F9/F10 · Unknown initial position: error and entropy per step
#
# The robot starts in a random node of the long corridor facing east or west with the uniform
# belief of eq 1 and is guided for 40 actions. Step 0 is the belief after the first look
# (before any observation the entropy is 1 by eq 1). Per seed we measure the step from which
# the error is 0 for three consecutive steps ("the robot has localized itself"), and
# afterwards the length of each episode with non-zero error ("recovers quickly").
#
# Each simulated walk is filtered three times side by side, from the same images: with the
# uniform start (this item), with the known start (M-F12/F13) and, as an ablation, with the
# side landmarks only. The comparisons between them are therefore paired.
#
# **Rule:** the *shape* of the claim is median entropy ≥ 0.5 after the first look and at
# least halved by step 2, ≥ 90% of seeds converge, lost episodes after convergence ≤ 3 steps
# on average; its *numbers* are ≤ 3 effective states (exp H) at step 2 and a median
# convergence step between 8 and 25 (around the paper's 15). Shape and numbers: reproduced;
# shape alone: partly. (Pre-registration: this rule was written after the first results of
# this item had been recorded; the row says so.)
#
# **Negative control:** a filter that skips the movement step (eq 4), run on the same walks:
# the belief is reweighted by each observation but never moved when the robot acts, as if
# localization were place recognition. We chose it over a filter that ignores the
# observations, which never leaves the uniform belief and would fail any rule: skipping eq 4
# is the plausible wrong reconstruction, and its entropy still falls quickly.

# %%
f9 = registry.compute("M-F9/F10", conf, N_SEEDS)  # walks filtered three ways; slipping robot
record("M-F9/F10", f9)
ctl_f9 = registry.compute_control("M-F9/F10", conf, N_SEEDS)  # the same walks, no eq 4
record_control("M-F9/F10", ctl_f9)
loc = MA.localization_walks(conf, N_SEEDS)
unk = MA.variant(loc, "unknown")
su = MM.unknown_start_stats(unk, tm.n_states)
sum_u = MM.per_step_summary(unk)
i_typ = MM.closest_to_median(su["conv"])
fig = MP.plot_error_entropy(unk[unk["trial"] == i_typ], sum_u, world, tm,
                            f"unknown start: typical run (trial {i_typ}, convergence "
                            f"closest to the median)", N_SEEDS)
savefig(fig, "M-F9_F10_unknown_start", dpi=MP.DPI)
conv_u = su["conv"]
print(f"median entropy: step 0 {f9['entropy_step0']:.2f}, step 2 {f9['entropy_step2']:.2f} "
      f"(exp(H) = {f9['exp_entropy_step2']:.1f} states); states holding 90% at step 2: "
      f"{f9['n_states_90_step2']:.0f}")
print(f"convergence step: median {conv_u.median():.1f}, IQR {conv_u.quantile(0.25):.1f}-"
      f"{conv_u.quantile(0.75):.1f}, converged in {f9['converged_fraction']:.0%} of seeds")
print(f"after convergence: lost episodes last {f9['lost_mean']:.2f} steps on average; "
      f"steps 20-40: error 0 in {f9['late_error0']:.0%}")
summary["M-F9 entropy step 0 / step 2 (median)"] = (f"{f9['entropy_step0']:.3f} / "
                                                    f"{f9['entropy_step2']:.3f}")
summary["M-F9 exp(H) / states for 90% at step 2"] = (f"{f9['exp_entropy_step2']:.2f} / "
                                                     f"{f9['n_states_90_step2']:.0f}")
summary["M-F9 convergence step (median)"] = f9["convergence_median"]
summary["M-F9 lost episode length (mean)"] = round(f9["lost_mean"], 3)
summary["M-F9 error-0 rate steps 20-40"] = round(f9["late_error0"], 3)

# %% tags=["hide-input"]
for name, v in MM.unknown_units(unk, su).items():
    check_spread(f"M-F9/{name}", v)
for name in ("exp_entropy_step2", "lost_mean", "n_seeds"):  # seeded; a ratio, a transform
    check(f"M-F9/{name}", f9[name])

# %% [markdown]
# ### The belief over the map, step by step
#
# The typical unknown-start run again, now with the belief itself (its first 25 steps): each
# node is shaded by its share of $Bel$ (summed over its four states), the purple dot is the
# robot, the red box the node of the mode. After the first look the belief covers every
# stretch that looks like the start; each move and look removes some of them.

# %%
run, beliefs = MA.belief_run(conf, N_SEEDS, i_typ)  # the same walk, simulated again
run_u = run[run["variant"] == "unknown"]
fig, update, frames = MP.animate_belief(world, tm, run_u, beliefs, "unknown",
                                        f"unknown start, trial {i_typ}: ")
save_animation(fig, update, frames[:25], "M-F9_F10_belief", fps=3, dpi=80)  # steps 0-24

# %% [markdown]
# ![The belief over the map as the robot walks (unknown start)](../figures/M-F9_F10_belief.gif)

# %% [markdown]
# ### Which sensation breaks the symmetry? (ablation, beyond the paper)
#
# The same walks with the filter using only the nearby-landmark sensation: the symmetric
# stretches of the long corridor now look the same, so the belief stays split between them
# until the robot reaches a corridor end or the crossing.

# %%
abl = MA.variant(loc, "landmarks only")
sa = MM.unknown_start_stats(abl, tm.n_states)


def localized_share(df):
    return df.groupby("step")["error"].apply(lambda e: float((e == 0).mean()))


fig = MP.plot_variants({"all three sensations": (localized_share(unk), sum_u["entropy"]),
                        "side landmarks only": (localized_share(abl),
                                                MM.per_step_summary(abl)["entropy"])},
                       "unknown start, same walks: which sensation breaks the symmetry")
savefig(fig, "M-F9_F10_ablation_landmarks_only", dpi=MP.DPI)
first_u = MM.first_below(unk.groupby("step")["error"].mean(), 1.0)
print(f"mean error over seeds first <= 1 node at step {first_u} (all sensations) / "
      f"{f9['abl_first_below1']} (landmarks only)")
print(f"landmarks only: convergence step median {f9['abl_convergence_median']:.1f} (converged "
      f"{sa['converged_fraction']:.0%}); entropy at step 2 {sa['entropy_step2']:.2f} "
      f"(exp H {f9['abl_exp_entropy_step2']:.1f})")
summary["M-F9 landmarks only: convergence (median)"] = f9["abl_convergence_median"]
summary["M-F9 landmarks only: exp(H) at step 2"] = round(f9["abl_exp_entropy_step2"], 2)

# %% tags=["hide-input"]
units_a = MM.unknown_units(abl, sa)
for name in ("convergence_median", "converged_fraction", "entropy_step2"):
    check_spread(f"M-F9/abl_{name}", units_a[name])
for name in ("abl_exp_entropy_step2", "abl_first_below1"):
    check(f"M-F9/{name}", f9[name])

# %% [markdown]
# ### The filter's action model is wrong (ablation, beyond the paper)
#
# So far the simulated robot draws its outcomes from the same Table 1 the filter uses, so
# the filter's motion model is exactly right, which flatters it. Here the **simulated legs
# slip more often than the filter believes**: 10 points of the intended outcome (one node
# forward, one quarter turn) move to "nothing happened" (N), while the filter keeps Table 1:
#
# | simulated robot | N | T / F | TT / FF | TTT / FFF |
# |---|---|---|---|---|
# | turn left / right | 0.25 | 0.60 | 0.15 | 0.0 |
# | go forward | 0.30 | 0.50 | 0.15 | 0.05 |
#
# The mismatch was chosen before running, not tuned. New walks are simulated (the same
# seeds, but the outcomes differ, so the walks are not paired with the ones above); each is
# filtered from the uniform and from the known start. We report the same numbers as for the
# matched runs and whether the shape rule of M-F9/F10 and the recovery rule of M-F12/F13
# still hold; the verdicts themselves stay with the matched runs, the setting the paper
# describes.

# %%
loc_mm = MA.slip_walks(conf, N_SEEDS)  # conf.sim_*_probs: 10 points more "nothing happened"
unk_mm = MA.variant(loc_mm, "unknown")
smm = MM.unknown_start_stats(unk_mm, tm.n_states)
fwd = unk_mm[unk_mm["action"] == "F"]["outcome"]
print("simulated forward outcomes N/F/FF/FFF:", np.round(np.bincount(fwd, minlength=4)
                                                        / len(fwd), 2))
print(pd.DataFrame({"matched (Table 1)": su, "slipping robot": smm}).drop("conv")
      .astype(float).round(3).to_string())

# %%
kno = MA.variant(loc, "known")
kno_mm = MA.variant(loc_mm, "known")
fig = MP.plot_variants({"matched, unknown start": (localized_share(unk), sum_u["entropy"]),
                        "slipping, unknown start": (localized_share(unk_mm),
                                                    MM.per_step_summary(unk_mm)["entropy"]),
                        "matched, known start": (localized_share(kno),
                                                 MM.per_step_summary(kno)["entropy"]),
                        "slipping, known start": (localized_share(kno_mm),
                                                  MM.per_step_summary(kno_mm)["entropy"])},
                       "filter on Table 1; simulated robot as Table 1 or slipping 10 points more",
                       bands=False, styles={
                           "matched, known start": {"color": "k", "ls": "--", "lw": 1.0},
                           "slipping, known start": {"color": "tab:orange", "ls": "--",
                                                     "lw": 1.0}})
savefig(fig, "M-F9_F10_ablation_slip", dpi=MP.DPI)

# %% tags=["hide-input"]
summary["M-F9 slip: convergence (median) / converged"] = (f"{f9['mm_convergence_median']} / "
                                                          f"{f9['mm_converged_fraction']:.3f}")
summary["M-F9 slip: error-0 rate steps 20-40"] = round(f9["mm_late_error0"], 3)

# %% tags=["hide-input"]
units_mm = MM.unknown_units(unk_mm, smm)
for name in ("late_error0", "entropy_step0", "entropy_step2", "convergence_median",
             "converged_fraction"):
    check_spread(f"M-F9/mm_{name}", units_mm[name])
for name in ("mm_exp_entropy_step2", "mm_lost_mean", "mm_forward_0", "mm_turn_0"):
    check(f"M-F9/{name}", f9[name])

# %% tags=["remove-input"]
say("Unknown start: the median entropy falls from {entropy_step0:.2f} after the first look "
    "to {entropy_step2:.2f} at step 2 ({exp_entropy_step2:.1f} effective states, the paper "
    "says about 2), and the error settles from step {convergence_median:.1f} (median; paper: "
    "about 15) in {converged_fraction:.0%} of seeds; later losses last {lost_mean:.1f} steps "
    "on average. The filter without eq 4 (the control) reaches {c_entropy_step2:.2f} at step "
    "2, converges in {c_converged_fraction:.0%} of seeds (median step "
    "{c_convergence_median:.1f}) and its losses last {c_lost_mean:.1f} steps.",
    "M-F9/F10", {f"c_{k}": v for k, v in ctl_f9.items()})

# %% [markdown]
# ## M-F12/F13 · Known initial position
#
# The same simulated walks, people and doors, the robot now knowing its start state
# (eq 2-3 with $\delta = 10^{-4}$, normalised), compared with the unknown start on the same
# seeds: the fraction of steps 20-40 where both filters have the same mode.
#
# **Lost and recovered.** A *lost episode* is a run of at least two consecutive steps with
# error > 0 (one wrong mode is not yet "lost"). The paper: "lost for a few movements, ...
# then the robot recovers". We take *a few* as **k = 5 steps** (fixed before running): an
# episode recovers if the error is back to 0 within 5 steps of its start. An episode still
# open at the last step fails if it already lasted more than k steps, else it is undecided
# and left out.
#
# **Rule (changed after seeing results, issue 27):** judged on what the delta prior does not
# decide: reproduced if the robot gets lost at least once and ≥ 90% of the lost episodes
# recover within k steps, and the known- and unknown-start filters agree on the mode in
# ≥ 90% of steps 20-40; partly if one of the two holds. Error 0 at step 0 follows from the
# delta prior of eq 2-3 and is a sanity check (before, it was one of three criteria).
#
# **Negative control:** a filter that skips the observation step (eq 9), on the same walks:
# dead reckoning with Table 1 from the known (and from the uniform) start. Recovery after a
# perception error can only come from observations, so this is the null method for the
# claim; the filter that skips eq 4 is M-F9/F10's control.

# %% [markdown]
# **Reconstruction:** as printed, eq 2-3 give $1-\delta + (|S|-1)\delta = 1 + (|S|-2)\delta$,
# not 1; we normalise (`known_belief`), so the true state keeps $\approx 0.988$ of the mass.

# %%
f12 = registry.compute("M-F12/F13", conf, N_SEEDS)  # the same walks; k, min_lost of conf
record("M-F12/F13", f12)
ctl_f12 = registry.compute_control("M-F12/F13", conf, N_SEEDS)  # the same walks, no eq 9
record_control("M-F12/F13", ctl_f12)
sk = MA.known_stats(conf, loc)
lost_runs = [t for t, n in sk["longest"].items() if n > 0]
i_typ = (lost_runs[MM.closest_to_median([sk["longest"][t] for t in lost_runs])]
         if lost_runs else int(MM.closest_to_median(kno.groupby("trial")["error"].mean())))

# %%
fig = MP.plot_error_entropy(kno[kno["trial"] == i_typ], MM.per_step_summary(kno), world, tm,
                            f"known start: trial {i_typ} (longest loss closest to the median "
                            f"of the runs that get lost)", N_SEEDS)
savefig(fig, "M-F12_F13_known_start", dpi=MP.DPI)

# %% tags=["hide-input"]
print(pd.DataFrame({"matched (Table 1)": [f12[k] for k in MA.KNOWN_SHOWN],
                    "slipping robot": [MA.known_stats(conf, loc_mm)[k] for k in MA.KNOWN_SHOWN]},
                   index=MA.KNOWN_SHOWN).astype(float).round(3).to_string())
summary["M-F12 error 0 at step 0"] = round(f12["error0_step0_known"], 3)
summary["M-F12 episodes recovered within k / decided"] = (f"{f12['n_recovered']}/"
                                                          f"{f12['n_decided']}")
summary["M-F12 same mode as unknown, steps 20-40"] = round(f12["same_mode_late"], 3)
summary["M-F12 slip: recovered / decided"] = f"{f12['mm_n_recovered']}/{f12['mm_n_decided']}"

# %% tags=["hide-input"]
for name, v in MM.known_units(kno, unk, conf.k_recover, conf.min_lost).items():
    check_spread(f"M-F12/{name}", v)
units_kmm = MM.known_units(kno_mm, unk_mm, conf.k_recover, conf.min_lost)
for name in ("n_recovered", "n_decided", "same_mode_late"):
    check_spread(f"M-F12/mm_{name}", units_kmm[name])
for name in ("k_recover", "min_lost_len", "n_seeds_known", "max_episode", "mm_max_episode"):
    check(f"M-F12/{name}", f12[name])

# %% tags=["remove-input"]
say("Known start: error 0 at step 0 in {error0_step0_known:.0%} of the {n_seeds_known} "
    "seeds (the delta prior's doing); {n_lost_runs} runs get lost at least once, and "
    "{n_recovered} of {n_decided} lost episodes end within {k_recover} steps (longest: "
    "{max_episode} steps). From step 20 on the known- and unknown-start filters have the same "
    "mode in {same_mode_late:.0%} of steps: the start does not matter in the long term. "
    "Without eq 9 (the control) {c_n_recovered} of {c_n_decided} episodes end within "
    "{k_recover} steps and the modes agree in {c_same_mode_late:.0%} of late steps.",
    "M-F12/F13", {f"c_{k}": v for k, v in ctl_f12.items()})

# %% [markdown]
# ## Exercises
#
# Each asks for a prediction first; the answer is folded below it. The calls that run the
# experiment are given, at a small seed count (a minute or two each).
#
# **1. The debounce.** The robot accepts a state change after two consecutive side images of
# one side disagree with its memory (`debounce = 2`). Predict how the accuracy of M-C1 moves
# with `debounce = 1` and with `debounce = 3`, and why.
# `registry.compute("M-C1", replace(conf, martin=replace(cfg, debounce=1)), 10)`
# (with `from dataclasses import replace`).

# %% tags=["hide-output"]
rob = MR.robustness_record()
say("**Answer.** With one image, every flicker of the side classifier (a person passing, a "
    "door opening, one misread image) is a state change, and stops inside the same node "
    "multiply: the robustness study (10 seeds) measures an accuracy of {d1:.0%} with "
    "`debounce = 1`, against {d2:.0%} with 2 and {d3:.0%} with 3. One might expect a longer "
    "debounce to skip short nodes, but three images are still fewer than the shortest node "
    "gives: at 0.25 m/s with one image per side per second, a 1 m door stretch shows each "
    "side about four. So the accuracy keeps rising, and with it the distance to the paper's "
    "82%: at `debounce = 3` the row would read partly (more than 10 points above). The "
    "paper's number sits between our settings; it does not pin the debounce down.",
    {f"d{k}": MR.setting_value(rob, "M-C1", "accuracy_mean", {"martin.debounce": k})
     for k in (1, 2, 3)})

# %% [markdown]
# **2. A motion model that trusts the legs.** Give the filter a deterministic action model
# (forward always exactly one node, a turn always exactly a quarter) while the simulated legs
# keep Table 1: `replace(cfg, forward_probs=(0, 1, 0, 0), turn_probs=(0, 1, 0, 0),
# sim_forward_probs=TABLE1_FORWARD, sim_turn_probs=TABLE1_TURN)`. Predict what happens to
# the lost episodes of M-F12/F13.
#
# <details><summary>Answer</summary>
#
# Four forward actions in ten do not end one node ahead (Table 1: nothing 0.20, two or three
# nodes 0.20). Each time, the deterministic prediction moves all of the belief to the node
# the robot did not reach, and the state it did reach keeps no belief at all: eq 4 with a
# deterministic model never spreads mass to a neighbour. The observation step only reweights
# states that still have belief, so it cannot bring the true state back; the filter stays
# lost until the belief piles up against a corridor end. Episodes stop being "a few
# movements" and the recovery criterion fails. The spread of Table 1 is what lets eq 9 find
# the robot again.
#
# </details>
#
# **3. Stopping at chance.** The negative control of M-C1 stops at random, as often as there
# are node boundaries. If the boundaries were evenly spaced, what share of its stops would be
# correct (exactly one boundary since the previous stop)?

# %% tags=["hide-output"]
say("**Answer.** With stops at random (a Poisson process) at the mean spacing $L$ of the "
    "boundaries, the gap $g$ between stops is exponential with mean $L$; a gap shorter than "
    "$L$ crosses one boundary with probability $g/L$, a gap between $L$ and $2L$ with "
    "probability $2 - g/L$. Integrating: $1 - 2/e + 1/e^2 \\approx$ {p:.0%}. Our corridor's "
    "nodes are of uneven length (1 m door stretches between longer walls), and the control "
    "measures {c_accuracy_mean:.0%} over its walks, far from the {accuracy_mean:.0%} of "
    "the landmark detector: the rate alone does not make a detector.",
    "M-C1", {"p": 1 - 2 / np.e + np.exp(-2)}, {f"c_{k}": v for k, v in ctl_c1.items()})

# %% [markdown]
# ## Reproduction table
#
# Every row is rendered by `repro.claims` from the rule stated in `data/reference/M.json`
# (`"_claims"`) and the results recorded above; nothing in it is typed. The rules, as stated
# in each section before its results:
#
# * **M-T1** (*by construction*, n/a): the matrices carry the Table 1 numbers (to 1e-12) and
#   every column sums to 1.
# * **M-F2** (*configuration sanity check*, n/a): states = 4 × nodes; every ray-cast side
#   probe of a corridor node sees the map's landmark.
# * **M-F5/F6**: resolved ≤ detected ≤ in view in ≥ 80% of corridor renders for lights and
#   doors: reproduced; in the band widened by one: partly. Control: shuffled counts.
# * **M-SM** (*method check*, n/a): the estimated tables are distributions with no zero entry.
# * **M-C1**: mean accuracy within 10 points of 82%: reproduced; within 20: partly. Control:
#   a detector stopping at random at the boundary rate.
# * **M-F7**: the typical walk shows correct and wrong stops, at least 72% correct:
#   reproduced; mostly correct: partly. Control: the same chance detector.
# * **M-F9/F10**: shape and numbers (see its section): reproduced; shape: partly. The
#   ablations (side landmarks only; slipping robot) are reported in the text. Control: a
#   filter without eq 4. A partly row names its cause and the deciding experiment.
# * **M-F12/F13**: recovery within k = 5 steps (at least one lost episode) and mode agreement
#   late, each in ≥ 90%: reproduced; one of the two: partly; error 0 at step 0 is a sanity
#   check. The slipping-robot ablation is reported in the text. Control: a filter without
#   eq 9.

# %% tags=["hide-input"]
write_claims("M")
rows = render_rows("M")
rows[["item", "ours", "verdict"]]

# %%
for _, r in rows.iterrows():
    print(f"{r['item']} [{r['verdict']}]: {r['explanation']}\n")

# %% tags=["hide-input"]
# NBVAL_CHECK_OUTPUT
for key, value in summary.items():
    print(f"{key:46s} {value}")
