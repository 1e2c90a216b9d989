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
# # 04 · Tracking multiple moving objects in a crowded station (Kluge 2002)
#
# *B. Kluge: "Tracking multiple moving objects in populated, public environments".  In
# G. D. Hager, H. I. Christensen, H. Bunke, R. Klein (eds.), Sensor Based Intelligent Robots,
# LNCS 2238, Springer, 2002.*
#
# A robotic wheelchair with a SICK laser (180°, 361 beams, 0.5° apart) tracks the people
# around it in the railway station of Ulm, detects people who deliberately obstruct it and
# accompanies a guide.  The surviving text of the paper (end of section 3, sections 4-7) says:
#
# * objects are extracted from every scan; each has a **centre of gravity**;
# * the motion of object shapes between successive scans is represented as **flows in
#   bipartite graphs**; "by optimization (maximum flow, minimum cost, maximum weighted
#   matching) we get plausible assignments of objects from successive scans" (section 7);
# * the edge costs are **metric** (end of section 3: L1, L2, L∞ costs between points of the
#   plane admit faster matching algorithms);
# * the search for correspondents is **restricted to a local neighbourhood** (section 3.2,
#   cited in section 6);
# * it is "considerably more robust" than the predecessor, a **greedy nearest-neighbour search
#   among the objects' centres of gravity**; 10-20 objects per scan take about 50 ms on a
#   Pentium II 333 MHz, while the serial link limits the laser to **3 scans per second**.
#
# Sections 1-3 (the tracker itself) are missing from every available source, so the method
# below is a reconstruction, marked as such.  Everything runs in a pymunk station world with a
# crowd; the ground truth (who is where) comes from the simulation and is used for scoring
# only, with one exception stated in T-A2 (the user points at the guide once, at the start).
#
# The code: `repro.tracking` (segmentation, association, tracker, CLEAR-MOT scoring,
# obstruction detection, velocity obstacles), `repro.experiments.kluge` (worlds, the scene,
# the runs and their scoring) and `repro.plotting.kluge`.

# %% tags=["hide-input"]
# %matplotlib inline
import time

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.patches import Wedge

from repro import registry
from repro.benchmarks.tracking import crowd_pair
from repro.claims import render_rows, write_claims  # rows from rules + results, via update_claims
from repro.experiments import kluge as K
from repro.experiments.kluge import items as KI  # the item functions (what each row records)
from repro.experiments.kluge import runs as KR  # the runs behind them, computed once
from repro.paths import figures_dir
from repro.plotting import kluge as KP
from repro.plotting.common import savefig
from repro.reference import check, check_spread, record
from repro.runner import scaled
from repro.tracking.association import assignment_cost, cost_matrix, flow_assign, greedy_assign

plt.rcParams["figure.dpi"] = 80
T0 = time.perf_counter()
SUMMARY = {}
CFG = K.KlugeConfig()  # every item's settings (the defaults of repro.experiments.kluge.config)

# %% [markdown]
# ## The method
#
# **Reconstruction: object extraction.**  Walking along the beams in angular order, a new
# object starts wherever two consecutive echoes are more than `split_dist = 0.3 m` apart (a
# range discontinuity) or a beam returns nothing.  Each object is its point set
# $P_k = \{p_i\}$ with centre of gravity $g_k = \frac{1}{|P_k|}\sum_{p_i\in P_k} p_i$.  The paper
# only says objects are extracted and have centres of gravity, and that extraction sometimes
# "fails to properly split composed objects" (section 6), which is exactly the failure of a
# distance-threshold rule; 0.3 m is below the shoulder gap of two people walking apart and
# above the 7 cm spacing of neighbouring echoes at 8 m.
#
# **Reconstruction: the network.**  For the objects $U$ of scan $t-1$ and $V$ of scan $t$ we
# build the network
#
# $$ s \xrightarrow{\;1,\,0\;} u \xrightarrow{\;1,\; c(u,v)=\|g_u-g_v\|_2\;} v
#    \xrightarrow{\;1,\,0\;} t, \qquad \text{edge } (u,v) \text{ only if } c(u,v) \le r, $$
#
# (capacity, cost on the arrows) and compute a **maximum flow of minimum cost**.  With unit
# capacities the optimal flow is integral, so it is a **maximum weighted matching**: first as
# many correspondences as possible (maximum flow), then the smallest total displacement
# (minimum cost); these are the three optimisation words of section 7.  The cost is the L2
# metric between centres of gravity (section 3's metric costs).  The **local search** radius is
# $r = v_{\max}\,\Delta t + 0.3$ m with $v_{\max} = 2$ m/s: at 3 Hz, $r = 0.97$ m.  The text
# in section 6 confirms the maximum-flow character: with three objects in a row, losing the
# leftmost and gaining one on the right, "a flow computed as described above induces a false
# assignment, that is a shift to the right", which happens only if the optimiser prefers more
# correspondences over shorter ones; the local search restriction "partially" cures it.
# There is **no motion prediction** (section 6 reports that prediction behaved poorly) and no
# coasting: an object without a correspondent ends its track (section 6: a guide "hidden for
# exactly one scan" was lost).
#
# **Reconstruction: unit capacities.**  Section 6 mentions "a significant flow into one node
# from two predecessors", so the original capacities were probably object sizes, with a
# matching extracted from the flow afterwards.  We use one unit per object, which makes the
# flow itself a matching; the consequence the paper describes for merged objects ("either of
# them is lost") is the same, and section T-C3 shows it.  The size-capacity variant is
# implemented too (`weighted_flow`, capacities = number of scan points) and used in T-C3 to
# test the paper's suggestion of detecting merged objects from the flow.
#
# **Solver.**  The network is solved as a rectangular assignment problem
# (`scipy.optimize.linear_sum_assignment`) in which non-edges cost
# $B > \min(|U|,|V|)\,r$, so that every optimum maximises the number of real pairs first.
# For large scenes the network is split into connected components (k-d tree for the gated
# edges); `networkx.max_flow_min_cost` on the literal network is the reference.
#
# **Baseline (Prassler et al. 1998).**  Greedy nearest neighbour on centres of gravity: old
# objects in scan order each take the nearest still-free new object within the same radius.

# %% [markdown]
# ## The rules, stated before the runs
#
# Every row of the reproduction table is computed from the results this notebook records
# (`results/T-*.json`) by a rule written beforehand in `data/reference/T.json` (`"_claims"`);
# the last section renders them.  In words:
#
# * **T-M1** (method check, n/a): the fast flow must equal the brute-force optimum on every
#   small case, as networkx does.  An exact optimiser is optimal on its own objective, so this
#   checks the code, not a claim about the world.
# * **T-C1** ("considerably more robust"): paired, flow minus greedy on the same scans of each
#   seed at the paper's 3 Hz.  *Reproduced* if the flow has fewer ID switches in ≥ 80 % of the
#   seeds, the median per-seed reduction of ID switches is ≥ 20 % ("considerably") and the
#   median fragmentation difference is ≤ 0; *partly* if the first and the last hold.
# * **T-C2**: the paper's ~50 ms on a Pentium II measures 2002 hardware and is reported as
#   context only.  Judged are the algorithmic points: the association's cost grows as $n^b$
#   over 10-1000 objects at constant density with $b = 1.0 \pm 0.3$ (log-log fit; expected
#   linear because the gated network falls apart into small components), its assignments equal
#   networkx's `max_flow_min_cost` on the literal network at every size, and networkx takes
#   ≥ 50× longer at 1000 objects in the same run.  *Partly*: identical assignments and a
#   smaller exponent than networkx's.
# * **T-A2**: 10 station runs; *reproduced* if in every run the guide's track lies on the
#   true guide in ≥ 90 % of the cycles and the wheelchair ends within 3 m of the guide, with
#   **no contact at all** (every contact with a person, the guide, a pillar or a wall
#   counts, whoever moved); *partly* if that following holds in ≥ 80 % of the runs.  A lost
#   guide is re-acquired only from the tracker's estimate.
# * **T-F4** (result): ≥ 80 % of the pedestrians seen in ≥ 5 scans keep one track for ≥ 5
#   consecutive scans, crossing and parallel paths both occur, and the static pillars' tracks
#   drift (median > 5 cm); *partly* if ≥ 50 % are tracked.  **T-F4/setup** (configuration
#   sanity check, n/a): the 247 cycles and the end point near (30, -10) are our settings.
# * **T-F3**: *reproduced* if the median run lasts ≥ 1000 cycles and every early end is an
#   occlusion; *partly* if the median run lasts ≥ 200 cycles and some run ends by occlusion.
# * **T-A1**: every blocker run detected with the full escalation, no false alarm, and
#   passers-by did enter the area; *partly*: ≥ 80 % of blocker runs detected, ≤ 1 false alarm.
# * **T-C3**: each failure of section 6 happens in its scripted scene; *partly*: two of three.

# %% [markdown]
# ## One flow assignment in numpy
#
# Before the package solves it, the network above for the reader on a small case: the metric
# costs $c(u, v) = \lVert g_u - g_v \rVert_2$, the gate $r$ that removes every edge longer
# than $r$, and the flow that is **maximum first, of minimum cost second**. With unit
# capacities a flow is a set of pairs in which every object appears at most once, so on a
# few objects every such set can simply be tried: each old object takes one new object or
# none, and the best set is the one with the most pairs, then the smallest total cost.

# %%
from itertools import permutations


def flow_by_hand(old, new, gate):
    """Max flow of min cost in the gated network, by trying every matching (small cases)."""
    c = np.sqrt(((old[:, None, :] - new[None, :, :]) ** 2).sum(axis=2))  # c(u, v), metric L2
    n, m = c.shape
    best_key, best = (0, 0.0), ()
    choices = list(range(m)) + [None] * n       # None: u gets no correspondent
    for pick in set(permutations(choices, n)):  # every way to give each u a distinct v or none
        pairs = tuple((u, v) for u, v in enumerate(pick) if v is not None)
        if any(c[u, v] > gate for u, v in pairs):
            continue                            # an edge longer than the gate does not exist
        key = (len(pairs), -sum(c[u, v] for u, v in pairs))   # more flow, then less cost
        if key > best_key:
            best_key, best = key, pairs
    rows = np.array([u for u, _ in best], dtype=int)
    cols = np.array([v for _, v in best], dtype=int)
    return rows, cols, -best_key[1]


# %% tags=["hide-input"]
# the reader's flow against the package's solver, on the same 5 old and 6 new objects
rng_demo = np.random.default_rng(7)
old_demo = rng_demo.uniform(0, 2, (5, 2))
new_demo = old_demo[rng_demo.permutation(5)[:4]] + rng_demo.normal(0, 0.3, (4, 2))
new_demo = np.vstack([new_demo, rng_demo.uniform(0, 2, (2, 2))])
r_hand, c_hand, cost_hand = flow_by_hand(old_demo, new_demo, 0.97)
r_pkg, c_pkg = flow_assign(old_demo, new_demo, 0.97)
n_pkg, cost_pkg = assignment_cost(cost_matrix(old_demo, new_demo), r_pkg, c_pkg)
np.testing.assert_array_equal(r_hand, r_pkg)
np.testing.assert_array_equal(c_hand, c_pkg)
np.testing.assert_allclose(cost_hand, cost_pkg, rtol=1e-12)
pairs_demo = [(int(u), int(v)) for u, v in zip(r_hand, c_hand, strict=True)]
print(f"flow_by_hand == flow_assign: {len(r_hand)} pairs {pairs_demo}, "
      f"total cost {cost_hand:.3f} m")

# %% [markdown]
# ## T-M1 · Correspondence by network flows vs the greedy search
#
# First on small random cases against brute force (every partial matching enumerated), then a
# concrete example where greedy strands an object.

# %%
tm1 = registry.compute("T-M1")  # KI.t_m1: 300 random cases of 1-5 objects per scan
print(tm1)

old, new = crowd_pair(14, seed=3, step=0.35, density=1.2)
gate = CFG.scene.gate
pairs = {"flow": flow_assign(old, new, gate), "greedy": greedy_assign(old, new, gate)}
fig = KP.plot_assignment_example(old, new, pairs, gate)
savefig(fig, "T-M1_assignment")

# %% tags=["hide-input"]
# seeded cases and deterministic solvers: exact checks
check("T-M1/flow_optimal_frac", tm1["flow_optimal_frac"])
check("T-M1/networkx_optimal_frac", tm1["networkx_optimal_frac"])
check("T-M1/greedy_optimal_frac", tm1["greedy_optimal_frac"])
record("T-M1", tm1)
SUMMARY["T-M1 flow optimal (frac)"] = tm1["flow_optimal_frac"]
SUMMARY["T-M1 greedy optimal (frac)"] = tm1["greedy_optimal_frac"]

# %% [markdown]
# ## The station world
#
# `data/worlds/kluge_station.json`: a 46 × 26 m concourse with two rows of pillars, three free
# pillars and a kiosk.  The wheelchair starts at (0, 0) heading toward (30, -10) like Fig. 4.
# Per seed, 40 pedestrians are drawn (every seventh stands still); they walk through goals and
# avoid each other and the walls (foundation crowd), and collide with the wheelchair, a
# kinematic pymunk disc.  A guide walks the route of the spec's `meta.guide_route` (and waits
# when the wheelchair falls more than 3 m behind).  The laser has a 10 m range and 1 cm
# noise.  World step 1/15 s (the crowd's cost dominates the run time), so a 3 Hz cycle is 5
# steps, 1 Hz 15 steps and 15 Hz one.
#
# **Reconstruction: scoring.**  Ground-truth objects are the people and pillars hit by at
# least 2 beams in the scan (what a tracker could see).  Hypotheses are the tracks whose
# current object is at most 1.2 m wide (walls are tracked too, as in Fig. 4, but not scored).
# CLEAR-MOT with a 0.5 m matching threshold (the centre of gravity of a visible arc lies about
# 0.2 m in front of a person's centre).  MOTP is the mean matched distance in metres.

# %% [markdown]
# ## T-C1 · Flow vs greedy over 20 seeds (CLEAR-MOT), paired
#
# The same scans are tracked by both methods in every trial, so the comparison is **paired**:
# for each seed we take flow minus greedy.  Each trial is 30 s of the station with 40
# pedestrians and the guide (20 s at 15 Hz).  The claim is tested at the paper's 3 Hz over 20
# seeds; 10 seeds at 1 Hz and 6 at 15 Hz show how the difference depends on the displacement
# between scans (the local-search radius scales with it).  `REPRO_SCALE=k` multiplies the
# seed counts.  Besides the paper's baseline (sequential greedy, `greedy`) we also score a
# stronger greedy that takes the globally closest pairs first (`greedy_global`), to see where
# the flow's advantage comes from.  Robustness is read from the ID switches (a track jumps to
# another person), the fragmentations (a person's track is interrupted) and MOTA.

# %%
N_TC1 = scaled(registry.item("T-C1").n_seeds)  # 20 at 3 Hz; 10 at 1 Hz and 6 at 15 Hz
tc1 = KR.tc1_sweeps(CFG, N_TC1)  # one row per trial and method
tc1.groupby(["scan_hz", "method"])[
    ["mota", "motp", "num_switches", "num_fragmentations", "objects_per_scan"]
].mean().round(3)

# %% [markdown]
# Per seed at 3 Hz: the greedy's counts and the paired differences flow minus greedy.

# %%
diffs = K.paired_differences(tc1)
d3 = diffs[diffs.scan_hz == 3.0]
pd.DataFrame({"switches greedy": d3["num_switches_b"].to_numpy(),
              "switches flow - greedy": d3["num_switches"].to_numpy(),
              "fragm. greedy": d3["num_fragmentations_b"].to_numpy(),
              "fragm. flow - greedy": d3["num_fragmentations"].to_numpy(),
              "MOTA flow - greedy": d3["mota"].round(4).to_numpy()})

# %%
tc1_res = registry.compute("T-C1")  # KI.t_c1: summary of the same sweeps (not re-run)
print({k: round(v, 4) if isinstance(v, float) else v for k, v in tc1_res.items()
       if not isinstance(v, list)})
fig = KP.plot_tc1(diffs)
savefig(fig, "T-C1_clear_mot")

# %% tags=["hide-input"]
# tolerances from the spread over the seeds (3 bootstrap standard errors, data/reference)
check_spread("T-C1/median_switch_reduction_3hz", tc1_res["switch_reduction_3hz"])
check_spread("T-C1/frac_seeds_flow_fewer_switches_3hz",
             np.array(tc1_res["d_num_switches_3hz"]) < 0)
check("T-C1/seeds_flow_fewer_switches_3hz", tc1_res["seeds_flow_fewer_switches_3hz"])
check_spread("T-C1/median_d_num_fragmentations_3hz", tc1_res["d_num_fragmentations_3hz"])
check_spread("T-C1/median_d_mota_3hz", tc1_res["d_mota_3hz"])
check_spread("T-C1/median_switch_reduction_1hz", tc1_res["switch_reduction_1hz"])
check_spread("T-C1/median_d_mota_1hz", tc1_res["d_mota_1hz"])
record("T-C1", tc1_res)
SUMMARY["T-C1 3Hz median switch reduction"] = tc1_res["median_switch_reduction_3hz"]
SUMMARY["T-C1 3Hz seeds flow fewer switches"] = tc1_res["seeds_flow_fewer_switches_3hz"]
SUMMARY["T-C1 3Hz median d fragmentations"] = tc1_res["median_d_num_fragmentations_3hz"]
SUMMARY["T-C1 3Hz median d MOTA"] = tc1_res["median_d_mota_3hz"]
SUMMARY["T-C1 1Hz median switch reduction"] = tc1_res["median_switch_reduction_1hz"]
SUMMARY["T-C1 1Hz median d MOTA"] = tc1_res["median_d_mota_1hz"]

# %% [markdown]
# Both methods share most of their ID switches: without coasting, a person hidden in the
# crowd for one scan loses its track whatever the association (T-C3), and with 0.4 m of
# motion per scan people rarely come close enough for the greedy choice to go wrong; the
# per-seed differences above show how often and by how much the flow is ahead.  At 1 Hz (1.2 m per
# scan, 2.3 m search radius) many correspondences compete inside the search radius; at 15 Hz
# the two methods are indistinguishable.  The globally greedy variant shows where a
# difference comes from: the sequential greedy's weakness is its order (an early object takes
# a later object's correspondent), which any global rule fixes.  The paper's "considerably"
# may reflect a denser scene, a slower effective scan rate in its predecessor, or differences
# in that predecessor we cannot know.

# %% [markdown]
# ## T-C2 · Cycle time and the growth of the association's cost
#
# The paper's ~50 ms per cycle on a Pentium II 333 MHz measures 2002 hardware and language:
# we report our cycle time as context and do not judge it.  What carries over is algorithmic:
# how the cost of the association grows with the number of objects, and whether the fast
# solver computes the same flow as a generic one.  The association of $n$ objects at a
# constant density (`crowd_pair`): one dense assignment up to 150 objects, component-wise
# above (the gated network falls apart into many small connected components); networkx's
# network simplex on the literal network is the reference, in the same run, and the
# assignments are compared pair for pair.  Expected exponent, stated before running:
# $b = 1.0 \pm 0.3$.  `python -m repro bench tracking` measures the same.

# %%
growth = KR.cost_runs(CFG)["growth"]  # seconds per association, flow and networkx
pd.DataFrame(growth)

# %%
tc2 = registry.compute("T-C2")  # KI.t_c2: exponents, same-run ratios, identical assignments
fits = {"flow": tc2["exp_flow"], "networkx": tc2["exp_networkx"]}
fig = KP.plot_cost_growth(growth, fits)
savefig(fig, "T-C2_cost_growth")
print({k: round(v, 3) if isinstance(v, float) else v for k, v in tc2.items()})

# %% tags=["hide-input"]
# times are reported, not checked (they depend on the machine); the checks are on the
# exponent and on the ratio against networkx measured in the same run
check("T-C2/exp_flow", tc2["exp_flow"])
check("T-C2/networkx_ratio_1000", tc2["networkx_ratio_1000"])
check("T-C2/identical_all", float(tc2["identical_all"]))
check_spread("T-C2/objects_per_scan_station", tc1_res["objects_per_scan_per_seed_3hz"])
record("T-C2", tc2)
SUMMARY["T-C2 identical to networkx"] = float(tc2["identical_all"])
SUMMARY["T-C2 objects per scan"] = tc1_res["objects_per_scan_3hz"]

# %% [markdown]
# ## T-C2 scale · The station at 500 people
#
# The cycle of the tracker at scale: the station scene once with 500 pedestrians instead of
# 40, each cycle the simulation step (the crowd's social forces and the pymunk step), the
# laser, the segmentation and the association by the flow (with the track bookkeeping),
# timed part by part, and the tracks scored with CLEAR-MOT against the ground truth as in
# T-C1.  The same scene with 40 pedestrians, same seed and settings, is the reference.
#
# **Reconstruction: 500 people in the station.**  The pedestrians are placed by the same
# rule as the 40 of the other sections (`station_spec`): uniform rejection sampling in the
# concourse's box $[-4, 38] \times [-16, 6]$ m, starts at least 0.7 m apart, 1.5 m from
# pillars and kiosk, 2.5 m from the wheelchair's start, 1 m from the guide's route; every
# seventh stands still, the others walk through three goals drawn the same way.  The world
# is large enough for that (the placement would raise an error otherwise); the density it
# gives is printed below.  There is no guide and no controller: the wheelchair stands at its
# start, so a cycle's cost is the world's and the tracker's.
#
# **Budget.**  nbval re-executes this notebook in `make test`, so the run is one seed of
# 90 cycles (30 s at 3 Hz, the length of a T-C1 trial); the crowd and the laser make
# a cycle at 500 people several times as expensive as at 40.  The times are from this run
# on a shared machine (context, not checked); the tracking numbers are seeded and checked.
# `python -m repro run kluge --trial scale` runs the same trial from the command line.

# %%
sc_scale = KR.scale_runs(CFG)  # the station with 40 and with 500 pedestrians, seed 0
scale = {n: K.scale_summary(sc) for n, sc in sc_scale.items()}
area = np.prod(np.subtract([38, 6], [-4, -16]))  # the placement box of station_spec
cost_cols = [f"{k}_ms" for k in (*K.COST_PARTS, "total")]
pd.DataFrame(scale).T[["objects_per_scan", "visible_per_scan", *cost_cols, "mota", "motp",
                       "num_switches", "num_fragmentations", "person_tracks"]].round(2)

# %%
fig, (ax_cost, ax_scene) = plt.subplots(1, 2, figsize=(11, 4.4),
                                        gridspec_kw={"width_ratios": [1, 2.6]})
bottom = np.zeros(len(scale))
for part in K.COST_PARTS:
    ms = np.array([scale[n][f"{part}_ms"] for n in scale])
    ax_cost.bar([f"{n} people" for n in scale], ms, bottom=bottom, label=part)
    bottom += ms
ax_cost.set_ylabel("ms per cycle (median)")
ax_cost.set_title("cost of a cycle, by part")
ax_cost.legend(fontsize=8)
big = sc_scale[500]
KP.plot_tracks(big, ax=ax_scene, title=f"station, 500 people, {len(big.log)} cycles: "
               "person-sized tracks")
last = big.log[-1]
people = np.array([n.startswith("ped") for n in last.gt_names])
ax_scene.scatter(*last.gt_pos[people].T, s=2, color="0.5", zorder=3)
ax_scene.scatter(*last.gt_pos[people & last.gt_visible].T, s=8, color="C3", zorder=6)
ax_scene.plot(*last.pose[:2], "ks", ms=6, zorder=7)  # the wheelchair stands at its start
heading = np.degrees(last.pose[2])
ax_scene.add_patch(Wedge(last.pose[:2], K.scale_config().max_range, heading - 90, heading + 90,
                         fill=False, ls=":", label="laser, 180° × 10 m"))
ax_scene.plot([], [], "o", ms=2, color="0.5", label="people (last cycle)")
ax_scene.plot([], [], "o", ms=3, color="C3", label="seen by the laser")
handles = [(h, lab) for h, lab in zip(*ax_scene.get_legend_handles_labels(), strict=True)
           if lab != "guide track"]  # no guide in this scene
ax_scene.legend(*zip(*handles, strict=True), loc="upper right", fontsize=8, framealpha=0.9)
savefig(fig, "T-C2_scale_station")

# %%
s40, s500 = scale[40], scale[500]
main_part = max(K.COST_PARTS, key=lambda k: s500[f"{k}_ms"])
print(f"Density: {s500['n_people'] / area:.2f} pedestrians per m² at 500 (placement box "
      f"{area:.0f} m²), {s40['n_people'] / area:.3f} at 40.  The laser sees "
      f"{s500['visible_per_scan']:.1f} of them per scan (≥ 2 beams; "
      f"{s40['visible_per_scan']:.1f} at 40): in a dense crowd the nearest people hide the "
      f"others, so the tracker gets {s500['objects_per_scan']:.1f} objects per scan "
      f"(max {s500['max_objects_per_scan']}), "
      f"{s500['objects_per_scan'] / s40['objects_per_scan']:.1f}x as many as at 40 people "
      f"for {s500['n_people'] / s40['n_people']:.1f}x the people.")
ratio = {k: s500[f"{k}_ms"] / s40[f"{k}_ms"] for k in K.COST_PARTS}
own = (s500["segmentation_ms"] + s500["association_ms"]) / s500["total_ms"]
print(f"Cost of a cycle at 500 people (median over the cycles): {s500['total_ms']:.0f} ms "
      f"in all: " + ", ".join(f"{k} {s500[f'{k}_ms']:.2f} ms ({ratio[k]:.1f}x the 40-people "
                               f"scene)" for k in K.COST_PARTS)
      + f"; the largest part is the {main_part}.  Segmentation and association together "
      f"take {own:.1%} of the cycle: the tracker works on the {s500['objects_per_scan']:.0f} "
      f"objects the laser sees, not on the {s500['n_people']} people in the world, while the "
      f"crowd step and the ray casting grow with every person.")
print(f"Tracking at 500 people: MOTA {s500['mota']:.3f} (40 people: {s40['mota']:.3f}), "
      f"{s500['num_switches']:.0f} ID switches for {s500['num_objects']:.0f} visible "
      f"person-cycles ({s500['num_switches'] / s500['num_objects']:.1%}; 40 people: "
      f"{s40['num_switches']:.0f}, {s40['num_switches'] / s40['num_objects']:.1%}), "
      f"{s500['num_false_positives']:.0f} false positives, {s500['num_misses']:.0f} misses. "
      f"Inside the local search ({K.scale_config().gate:.2f} m) an object has "
      f"{s500['gate_candidates']:.2f} candidates from the previous scan on average at 500 "
      f"people and {s40['gate_candidates']:.2f} at 40: the laser sees only the nearest "
      f"ring of the crowd, whose members stay about as far apart as at 40 people, so the "
      f"association has hardly more choices.  What grows is occlusion: people came back "
      f"into view after a hidden scan {s500['reappearances']} times "
      f"({s500['reappearances'] / s500['num_objects']:.1%} of the visible person-cycles; "
      f"40 people: {s40['reappearances']}, {s40['reappearances'] / s40['num_objects']:.1%}); "
      f"without coasting each such return starts a new track (T-C3), which CLEAR-MOT counts "
      f"as an ID switch when the person had been tracked before.")

# %% tags=["hide-input"]
# seeded runs: the tracking numbers are checked exactly (times are reported only)
for n in (40, 500):
    check(f"T-C2/scale_{n}_mota", scale[n]["mota"])
    check(f"T-C2/scale_{n}_num_switches", scale[n]["num_switches"])
    check(f"T-C2/scale_{n}_objects_per_scan", scale[n]["objects_per_scan"])
record("T-C2/scale", KI.scale_results(CFG))
SUMMARY["T-C2 scale 500 MOTA"] = scale[500]["mota"]
SUMMARY["T-C2 scale 500 ID switches"] = scale[500]["num_switches"]
SUMMARY["T-C2 scale 500 objects per scan"] = scale[500]["objects_per_scan"]

# %% [markdown]
# ## T-A2 · Guide following by velocity obstacles
#
# Each cycle the reachable velocities $RV = \{v: \|v - v_c\| \le a_{\max}\Delta t,
# \|v\| \le v_{\max}\}$ are sampled on a grid; a velocity is in $CV$ if moving with it for the
# horizon $T = 2$ s brings the wheelchair (radius 0.45 m with margin) closer than its radius to
# any scan point of a tracked object, each moving with its track's velocity (walls: at rest);
# $v$ is the velocity of $RAV = RV \setminus CV$ closest to
# $v_g = v_{guide} + k\,(x_{guide} + R(\varphi_{guide})\,\delta - x_{robot})$, with the desired
# position $\delta$ = 0.6 m behind and 1 m to the right of the guide, $k$ = 0.8 1/s.  The
# guide's position and velocity are those of its **track** (the tracker's estimate).
#
# **Reconstruction:** the paper gives only the idea (details in its ref. [9]); the horizon,
# grid, gains and offset are our choices.  The velocity is holonomic (a simplification of the
# wheelchair's kinematics); the heading follows the velocity but keeps the guide within ±60°.
# The guide is an obstacle like any other (the paper's $CV$ covers collisions with all moving
# obstacles); it enters the choice of $v$ only through $v_g$.
#
# **Reconstruction: indicating and re-acquiring the guide.**  "It is sufficient to indicate
# the guiding person" (section 4.2): the user points at the guide once, at the start (the
# track nearest the person pointed at; the only use of the ground truth by the robot).  When
# the guide's track ends (an occlusion, a merge), the robot waits ($v_g = 0$) and re-acquires
# the guide from its own last estimate: the nearest track *born after* that estimate, within
# 1 m of the estimated position extrapolated with the estimated velocity, for up to 3 s;
# after that it gives the guide up.  Whether a re-acquisition picked the right person is
# scored afterwards from the ground truth.
#
# **Contacts** are read from the ground truth at every world step (15 Hz): every overlap of
# the wheelchair's disc (0.35 m) with a person, the guide, a pillar or a wall counts; one
# contact event is one object touched over consecutive steps.
#
# Ten runs of 247 cycles with 40 pedestrians (independent seeds), and one run (seed 0, the
# run of T-F4) in detail.

# %%
sc_f4 = KR.station_run(CFG)  # seed 0, the run of T-F4
df_a2 = KR.following_runs(CFG, scaled(registry.item("T-A2").n_seeds))  # the 10 runs
df_a2[["followed", "guide_on_true_frac", "median_guide_dist_m", "end_guide_dist_m",
       "contact_events", "contact_events_robot_toward", "contact_events_toward_rav_empty",
       "contact_events_toward_out_of_view", "guide_losses", "reacquisitions",
       "reacquisitions_wrong", "guide_given_up", "rav_empty_cycles"]].round(3)

# %% [markdown]
# The contacts of the detailed run: who, when, for how many world steps, how deep (negative
# clearance, m), and the largest component of the wheelchair's velocity toward the object
# during the contact (m/s).

# %%
pd.DataFrame(K.contact_events(sc_f4.contacts, sc_f4.world.dt)).round(3)

# %%
# one cycle of the controller in detail: the cycle in which closest to half of the reachable
# velocities collide, while the guide was tracked
k_vo = min((k for k, c in enumerate(sc_f4.log) if c.vo is not None and c.guide_track >= 0),
           key=lambda k: (abs(sc_f4.log[k].vo["cv"].mean() - 0.5), k))
c = sc_f4.log[k_vo]
info = c.vo
fig = KP.plot_vo(info, info["v_goal"], info["v"], c.pose[:2], info["obst_pts"],
                 guide_pos=c.gt_pos[c.gt_names.index("guide")])
savefig(fig, "T-A2_velocity_obstacles")
print(f"cycle {k_vo}: {info['cv'].mean():.0%} of RV collide")

# %%
ta2 = registry.compute("T-A2")  # KI.t_a2: the same 10 runs, summarised
print({k: v for k, v in ta2.items() if k != "per_run"})

# %% tags=["hide-input"]
# per run, over the 10 runs: tolerances from their spread (data/reference)
per = ta2["per_run"]
check_spread("T-A2/frac_runs_followed", per["followed"])
check_spread("T-A2/median_guide_dist_m", per["median_guide_dist_m"])
for k in ("contact_events", "contact_events_robot_toward", "reacquisitions",
          "reacquisitions_wrong"):
    check_spread(f"T-A2/{k}_per_run", per[k])
record("T-A2", ta2)
SUMMARY["T-A2 runs followed"] = ta2["runs_followed"]
SUMMARY["T-A2 contacts (all)"] = ta2["contact_events_total"]
SUMMARY["T-A2 contacts, robot moving toward"] = ta2["contact_events_robot_toward_total"]
SUMMARY["T-A2 re-acquisitions"] = ta2["reacquisitions_total"]
SUMMARY["T-A2 re-acquisitions wrong"] = ta2["reacquisitions_wrong_total"]

# %% [markdown]
# The velocity chosen from RAV never collides with the tracked obstacles in the brute-force
# check of `tests/tracking/test_velocity_obstacles.py` (fine time sampling of every
# candidate).  The contacts above are counted in full, whoever moved.  Most come from the
# simulated pedestrians, who do not avoid the wheelchair and walk into it (`max_toward` ≤ 0:
# the wheelchair was not moving toward them).  The others are split by their situation in
# the cycle before (`contact_events_toward_*` above): an object outside the laser's 180°
# (the paper's wheelchair had a sonar ring for that), or RAV already empty, when a pedestrian
# is closer than the safety radius and every reachable velocity collides; the controller then
# brakes as hard as it can (the fallback of `choose_velocity`), which takes a cycle or two.

# %% [markdown]
# ## T-F4 · The station scene, 247 cycles (82 s)
#
# Trajectories of all person-sized tracks of the detailed run (seed 0) while the wheelchair
# follows the guide from (0, 0) toward (30, -10); the guide stops at the end of its route.
# Tracks are short: without coasting every occlusion in the crowd ends a track (T-C3), so one
# pedestrian leaves several track pieces.  Pillars appear as short tracks that drift as their
# visible part changes with the viewpoint, as the paper's static obstacles do.  For each
# pedestrian in view for ≥ 5 scans: did one track stay on it for ≥ 5 consecutive scans, and
# does that tracked path run parallel to the wheelchair's travel (< 30°), across it (> 60°)
# or in between?  The cycle count and the end point are our settings (T-F4/setup).

# %%
fig = KP.plot_tracks(sc_f4, title=f"station, {len(sc_f4.log)} cycles "
                     f"({len(sc_f4.log) / sc_f4.cfg.scan_hz:.0f} s)")
savefig(fig, "T-F4_station_tracks")
gif = figures_dir() / "T-F4_station.gif"
KP.station_gif(sc_f4, gif)
tf4 = registry.compute("T-F4")  # KI.t_f4: coverage of the pedestrians in this run
tf4_setup = registry.compute("T-F4/setup")  # its cycles and end point (our settings)
print({k: round(v, 3) if isinstance(v, float) else v for k, v in tf4.items()
       if not isinstance(v, list)})

# %% [markdown]
# The animation (every second cycle), `figures/T-F4_station.gif`:
#
# ![station animation](../figures/T-F4_station.gif)

# %% tags=["hide-input"]
# one seeded run: over the pedestrians seen (and the pillar tracks) as units where the
# number is a fraction (median) of them, exact where it is one count or position of the run
classes = np.array(tf4["pedestrian_classes"])
check_spread("T-F4/frac_pedestrians_tracked", classes != "untracked")
check_spread("T-F4/frac_tracked_crossing", classes == "crossing")
check_spread("T-F4/frac_tracked_parallel", classes == "parallel")
check_spread("T-F4/pillar_drift_median_m", tf4["pillar_drift_m"])
check("T-F4/person_tracks", tf4["person_tracks"])
check("T-F4/cycles", tf4_setup["cycles"])
check("T-F4/end_dist_to_30_m10", tf4_setup["end_dist_to_30_m10"])
check("T-F4/gif_kb", gif.stat().st_size / 1024)  # the animation stays small
record("T-F4", tf4)
record("T-F4/setup", tf4_setup)
SUMMARY["T-F4 pedestrians tracked (frac)"] = tf4["frac_pedestrians_tracked"]
SUMMARY["T-F4 person tracks"] = tf4["person_tracks"]
SUMMARY["T-F4 end dist to (30,-10) m"] = tf4_setup["end_dist_to_30_m10"]

# %% [markdown]
# ## T-F3 · Following a guide on the parking place until the track is lost
#
# An open parking place in front of the lab (built in code: a row of parked cars, six
# passers-by); the guide walks a counter-clockwise tour with a small loop.  As in the paper's
# run, the guide is indicated once and **not** re-acquired: the run ends when the guide's
# track has no correspondent, or after 1100 cycles (just above the paper's 1073).  The cause
# is read from the ground truth of that scan.  Five seeds; the figure shows the median run.

# %%
runs = KR.guide_runs(CFG, scaled(registry.item("T-F3").n_seeds))  # seeds 0-4, with scenes
pd.DataFrame([{k: r[k] for k in ("cycles_tracked", "cause", "seconds")} for r in runs])

# %%
tf3 = registry.compute("T-F3")  # KI.t_f3: the same runs, summarised
med = KR.median_run(runs)
fig = KP.plot_tracks(med["scene"], title=f"parking place, median run: guide tracked "
                     f"{med['cycles_tracked']} cycles ({med['cause']})")
savefig(fig, "T-F3_guide_trajectory")
print(tf3)

# %% tags=["hide-input"]
# over the 5 seeds: tolerances from their spread (data/reference), and at least one
# occlusion (the previous one-sided guard, tighter than the spread on that side)
causes = np.array(tf3["causes"])
check_spread("T-F3/median_cycles_tracked", tf3["cycles_tracked"])
check_spread("T-F3/frac_occluded", causes == "occluded")
check_spread("T-F3/frac_lost_other", ~np.isin(causes, ["occluded", "not lost"]))
check("T-F3/n_occluded", tf3["n_occluded"])
record("T-F3", tf3)
SUMMARY["T-F3 median cycles tracked"] = tf3["median_cycles_tracked"]

# %% [markdown]
# ## T-A1 · Obstruction detection
#
# Supervised area: 1.5 m × 1.2 m in front of the wheelchair.  An object is *blocking* if its
# centre of gravity is inside and it moves slower than 0.3 m/s along the desired direction.
# Counters per object: (1) entrances, (2) current blocking time, (3) overall blocking time;
# thresholds 3 entrances, 4 s, 8 s; counters 1 and 3 forget blockings older than 30 s
# (dynamic window).  Each detection consumes the evidence and escalates: **inform**, then
# **stop and ask** (the wheelchair waits 5 s), then **give up** (the run ends).
#
# **Reconstruction:** area size, speed threshold, counter thresholds and window are not in
# the surviving text; they are our choices, set once and not tuned per scenario.  Five seeds
# per scenario (50 s each unless the robot gives up); the figure shows seed 0.
#
# Scenario *blocker*: one pedestrian keeps walking to a point 0.9 m in front of the
# wheelchair.  Scenario *passers*: eight pedestrians cross its path at their own pace.

# %%
obs_runs = KR.obstruction_runs(CFG, scaled(registry.item("T-A1").n_seeds))  # seeds 0-4 each
fig = KP.plot_obstruction({m: r[0] for m, r in obs_runs.items()})
savefig(fig, "T-A1_obstruction")
ta1 = registry.compute("T-A1")  # KI.t_a1: the same runs, summarised
print({k: v for k, v in ta1.items() if k != "per_run"})
KI.obstruction_table(obs_runs)

# %% tags=["hide-input"]
# over the runs (5 per scenario): tolerances from their spread (data/reference), and the
# previous one-sided guards on the counts, tighter than the spread's value range
per = ta1["per_run"]
check_spread("T-A1/frac_blocker_runs_detected", per["blocker_detected"])
check_spread("T-A1/frac_blocker_runs_gave_up", per["blocker_gave_up"])
check_spread("T-A1/false_alarms_per_run", per["false_alarms"])
check_spread("T-A1/passers_in_area_per_run", per["passers_in_area"])
check("T-A1/blocker_runs_detected", ta1["blocker_runs_detected"])
check("T-A1/false_alarms_total", ta1["false_alarms_total"])
record("T-A1", ta1)
SUMMARY["T-A1 blocker runs detected (of 5)"] = ta1["blocker_runs_detected"]
SUMMARY["T-A1 false alarms (10 runs)"] = ta1["false_alarms_total"]

# %% [markdown]
# ## T-C3 · The failure cases of section 6, shown happening
#
# 1. **Occlusion**: a pedestrian crosses between the laser and a standing person, who is
#    hidden for one scan; its track ends and a new one starts.
# 2. **Simultaneous appear/disappear at the edge of the view**: people stand on a half circle
#    (0.85 m apart) around the wheelchair, which turns by one spacing per scan; one leaves the
#    view on the right as one enters on the left.  With the local-search radius (0.97 m at
#    3 Hz) above the spacing, the maximum flow shifts every assignment by one; with a radius
#    of 0.5 m it does not.  (The sequential greedy search, starting from the vacated edge,
#    shifts as well.)
# 3. **Merged objects**: two people join and walk on with touching outlines; extraction gives
#    one object and one of the two tracks is lost.  Section 6 suggests that "this situation
#    may be recognized by looking at the minimum cost flow in the graph, if there is a
#    significant flow into one node from two predecessors".  With unit capacities that cannot
#    happen, so we also solve the size-capacity variant (`weighted_flow`: capacities = number
#    of scan points, networkx) and flag new objects fed by two predecessors with at least a
#    quarter of their size each (`merge_hints`).

# %%
fail = KR.failure_runs(CFG)  # the four scripted scenes
fig = KP.plot_failures(fail["occlusion"], fail["shift"], fail["merge"])
savefig(fig, "T-C3_failures")
tc3 = registry.compute("T-C3")  # KI.t_c3: what happened in each
print(tc3)

# %% tags=["hide-input"]
# scripted scenes, deterministic: exact checks
check("T-C3/occlusion_hidden_cycles", tc3["occlusion_hidden_cycles"])
check("T-C3/occlusion_track_ids", tc3["occlusion_track_ids"])
check("T-C3/shift_wrong_flow", tc3["shift_wrong_flow"])
check("T-C3/shift_wrong_greedy", tc3["shift_wrong_greedy"])
check("T-C3/shift_wrong_flow_tight_gate", tc3["shift_wrong_flow_tight_gate"])
check("T-C3/merge_min_tracks", tc3["merge_min_tracks"])
hint_ok = tc3["merge_hint_cycles"] == [tc3["merge_first_merged_cycle"]]
check("T-C3/merge_hint_at_merge", float(hint_ok))
record("T-C3", tc3)
SUMMARY["T-C3 shift wrong (flow, r=0.97)"] = tc3["shift_wrong_flow"]
SUMMARY["T-C3 shift wrong (flow, r=0.5)"] = tc3["shift_wrong_flow_tight_gate"]

# %% [markdown]
# ## Reproduction table
#
# The rows are rendered from the rules of `data/reference/T.json` (stated at the top of this
# notebook) and the results recorded above, and written into `data/reference/claims.csv`
# (the README's table).

# %% tags=["hide-input"]
write_claims("T")
rows = render_rows("T")
rows[["item", "ours", "verdict"]]

# %%
for _, r in rows.iterrows():
    print(f"{r['item']} [{r['verdict']}]: {r['criterion']}\n    {r['explanation']}\n")

# %% [markdown]
# ## Summary

# %% tags=["hide-input"]
# NBVAL_CHECK_OUTPUT
summary = pd.Series(SUMMARY).astype(float).round(2)
print(summary.to_string())

# %%
print(f"notebook ran in {time.perf_counter() - T0:.0f} s")
