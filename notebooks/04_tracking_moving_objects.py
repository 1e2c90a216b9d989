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
from repro.prose import say
from repro.reference import check, check_spread, record, record_control
from repro.runner import scaled
from repro.tracking.association import assignment_cost, cost_matrix, flow_assign, greedy_assign

plt.rcParams["figure.dpi"] = 80
T0 = time.perf_counter()
SUMMARY = {}
CFG = K.KlugeConfig()  # every item's settings (the defaults of repro.experiments.kluge.config)
DPI = 150  # every figure is saved at 150 dpi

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
# the last section renders them.  Each rule of a result names a **negative control**, a
# plausible wrong reconstruction or a null method computed by the same item function with
# another config (`repro.experiments.kluge.items`, `Control`): the rule must give it a lower
# verdict than ours, or it cannot tell the claim from its absence.  In words:
#
# * **T-M1** (method check, n/a): the fast flow must equal the brute-force optimum on every
#   small case, as networkx does.  An exact optimiser is optimal on its own objective, so this
#   checks the code, not a claim about the world.
# * **T-C1** ("considerably more robust"): paired per seed on the same scans at the paper's
#   3 Hz, the **correspondence errors between consecutive scans**: for every person visible
#   and unambiguous in both scans, does its object keep its track id?  (CLEAR-MOT's ID
#   switches also count the re-births after an occlusion, which are the same for every rule.)
#   *Reproduced* if the flow makes fewer errors than greedy in ≥ 80 % of the seeds in which
#   the two differ, a two-sided sign test over those seeds gives p < 0.05, and its total is
#   ≥ 20 % below greedy's; *partly* if the sign test alone favours the flow.  Control: greedy
#   as the method under test.
# * **T-C2** (method check, n/a): the fast solver's assignments equal networkx's
#   `max_flow_min_cost` on the literal network at every size.  The ~50 ms of a Pentium II and
#   the growth exponent of our own solver's cost are context: they measure hardware and our
#   code, not the paper's claim.
# * **T-A2**: 10 station runs in which **the pedestrians see the wheelchair** and steer
#   around it; every contact is classified at its onset by who moved into whom.
#   *Reproduced* if in every run the guide's track lies on the true guide in ≥ 90 % of the
#   cycles and the wheelchair ends within 3 m of the guide, and the wheelchair moved into
#   nothing; *partly* if that following holds in ≥ 80 % of the runs and the wheelchair moved
#   into something at most once in all.  Control: the same wheelchair without velocity
#   obstacles.  The same runs with a crowd blind to the wheelchair are the deciding
#   comparison.
# * **T-F4** (stated as a result): ≥ 80 % of the pedestrians seen in ≥ 5 scans keep one
#   track for ≥ 5 consecutive scans, crossing and parallel paths both occur, and the static
#   pillars' tracks drift (median > 5 cm); *partly* if ≥ 50 % are tracked.  Control: the
#   greedy tracker's tracks of the same run.  The control passed it too, so the row is now a
#   method check (its `rule_changed` note says so).  **T-F4/setup** (configuration sanity
#   check, n/a): the 247 cycles and the end point near (30, -10) are our settings.
# * **T-F3**: 20 guide runs, each until the guide's track is lost; losses taken as a
#   memoryless process with a constant hazard per cycle.  *Reproduced* if the paper's 1/1073
#   lies inside the 95 % interval of our hazard and at least half of our losses are
#   occlusions (the paper's one run is then a typical draw of ours); *partly* if our mean time
#   to loss is within a factor 3 of 1073 cycles and some run ends by an occlusion.  Control:
#   a wheelchair whose heading follows its velocity only.
# * **T-A1**: every blocker run detected with the full escalation, no false alarm, and
#   passers-by did enter the area; *partly*: ≥ 80 % of blocker runs detected, ≤ 1 false alarm.
#   Control: a detector without counters (every blocking object is an obstruction at once).
# * **T-C3** (method check, n/a): each failure of section 6 happens in its scripted scene;
#   the scenes are built so that it must, which shows the failure modes, not a result.
#
# A row that is partly or not reproduced names its cause: "ours" when a deciding experiment
# shows that our reconstruction is the reason, "paper" when the claim fails under the paper's
# conditions and every variant we tried, else "undecided", with the deciding number.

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
savefig(fig, "T-M1_assignment", dpi=DPI)

# %% tags=["hide-input"]
# seeded cases and deterministic solvers: exact checks
check("T-M1/flow_optimal_frac", tm1["flow_optimal_frac"])
check("T-M1/networkx_optimal_frac", tm1["networkx_optimal_frac"])
check("T-M1/greedy_optimal_frac", tm1["greedy_optimal_frac"])
check("T-M1/n_cases", tm1["n_cases"])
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
# ## T-C1 · Flow vs greedy over 20 seeds, paired
#
# The same scans are tracked by both methods in every trial, so the comparison is **paired**:
# for each seed we take flow minus greedy.  Each trial is 30 s of the station with 40
# pedestrians and the guide (20 s at 15 Hz).  The claim is tested at the paper's 3 Hz over 20
# seeds; 10 seeds at 1 Hz and 6 at 15 Hz show how the difference depends on the displacement
# between scans (the local-search radius scales with it).  `REPRO_SCALE=k` multiplies the
# seed counts.  Besides the paper's baseline (sequential greedy, `greedy`) we also score a
# stronger greedy that takes the globally closest pairs first (`greedy_global`), to see where
# the flow's advantage comes from.
#
# **Reconstruction: what "more robust" is measured by.**  CLEAR-MOT (MOTA, ID switches,
# fragmentations) scores the whole track history.  Without coasting, a person hidden for one
# scan gets a new track whatever the association rule (T-C3), and CLEAR-MOT counts that
# re-birth as an ID switch, so both rules share most of their switches.  What a
# correspondence rule decides is the link between two consecutive scans: for every person
# visible in both whose object is unambiguous in both (the person-sized object nearest to it
# within 0.5 m, whose nearest visible person or pillar is it), the object of the second scan
# should carry the track id of the first.  A different id is a **correspondence error**: a
# *swap* (the id of another object of the first scan) or a *broken link* (a new track).
# This is `repro.experiments.kluge.analysis.correspondence_errors`; the verdict is read from
# it, and CLEAR-MOT is reported beside it.

# %%
N_TC1 = scaled(registry.item("T-C1").n_seeds)  # 20 at 3 Hz; 10 at 1 Hz and 6 at 15 Hz
tc1 = KR.tc1_sweeps(CFG, N_TC1)  # one row per trial and method
tc1.groupby(["scan_hz", "method"])[
    ["corr_due", "corr_errors", "corr_wrong", "mota", "num_switches", "num_fragmentations",
     "objects_per_scan"]
].mean().round(3)

# %% [markdown]
# Per seed at 3 Hz: greedy's counts and the paired differences flow minus greedy.

# %%
diffs = K.paired_differences(tc1)
d3 = diffs[diffs.scan_hz == 3.0]
pd.DataFrame({"corr. errors greedy": d3["corr_errors_b"].to_numpy(),
              "corr. errors flow - greedy": d3["corr_errors"].to_numpy(),
              "ID switches greedy": d3["num_switches_b"].to_numpy(),
              "ID switches flow - greedy": d3["num_switches"].to_numpy(),
              "MOTA flow - greedy": d3["mota"].round(4).to_numpy()})

# %%
tc1_res = registry.compute("T-C1")  # KI.t_c1: summary of the same sweeps (not re-run)
print({k: round(v, 4) if isinstance(v, float) else v for k, v in tc1_res.items()
       if not isinstance(v, list) and "corr" in k and "3hz" in k})
fig = KP.plot_tc1(diffs, metrics=("corr_errors", "num_switches", "mota"))
savefig(fig, "T-C1_clear_mot", dpi=DPI)

# %% [markdown]
# The negative control is the same item function with greedy as the method under test:
# greedy against greedy on the same scans (the runs are shared, nothing is re-run).

# %%
tc1_control = registry.compute_control("T-C1")
record_control("T-C1", tc1_control)
print({k: tc1_control[k] for k in ("seeds_flow_fewer_corr_3hz", "seeds_flow_more_corr_3hz",
                                   "corr_sign_p_3hz")})

# %% tags=["hide-input"]
# tolerances from the spread over the seeds (3 bootstrap standard errors, data/reference)
check_spread("T-C1/median_switch_reduction_3hz", tc1_res["switch_reduction_3hz"])
check_spread("T-C1/frac_seeds_flow_fewer_switches_3hz",
             np.array(tc1_res["d_num_switches_3hz"]) < 0)
check_spread("T-C1/median_d_num_fragmentations_3hz", tc1_res["d_num_fragmentations_3hz"])
check_spread("T-C1/median_d_mota_3hz", tc1_res["d_mota_3hz"])
check_spread("T-C1/median_switch_reduction_1hz", tc1_res["switch_reduction_1hz"])
check_spread("T-C1/median_d_mota_1hz", tc1_res["d_mota_1hz"])
check_spread("T-C1/objects_per_scan_3hz", tc1_res["objects_per_scan_per_seed_3hz"])
for hz in ("3hz", "1hz", "15hz"):
    check(f"T-C1/n_seeds_{hz}", tc1_res[f"n_seeds_{hz}"])
per_seed = {(hz, m): g.sort_values("seed") for (hz, m), g in tc1.groupby(["scan_hz", "method"])}
for m in ("flow", "greedy"):
    s3 = per_seed[(3.0, m)]
    check_spread(f"T-C1/num_switches_{m}_3hz", s3.num_switches)
    check_spread(f"T-C1/corr_errors_{m}_15hz", per_seed[(15.0, m)].corr_errors)
    # errors per link due: each seed's errors over the mean number of links due
    check_spread(f"T-C1/corr_error_rate_{m}_3hz", s3.corr_errors / s3.corr_due.mean())
for m in CFG.tc1_methods:
    for hz, rate in (("3hz", 3.0), ("1hz", 1.0)):
        check_spread(f"T-C1/corr_errors_{m}_{hz}", per_seed[(rate, m)].corr_errors)
check_spread("T-C1/corr_due_3hz", per_seed[(3.0, "greedy")].corr_due)
d_corr = np.array(tc1_res["d_corr_errors_3hz"])  # flow - greedy per seed
check_spread("T-C1/seeds_flow_fewer_corr_3hz", d_corr < 0)  # as a share of the seeds
check_spread("T-C1/seeds_flow_more_corr_3hz", d_corr > 0)
for hz, rate in (("3hz", 3.0), ("1hz", 1.0)):
    # the reduction of the total: each seed's saving over greedy's mean errors per seed
    g_mean = per_seed[(rate, "greedy")].corr_errors.mean()
    check_spread(f"T-C1/corr_error_reduction_{hz}",
                 -np.array(tc1_res[f"d_corr_errors_{hz}"]) / g_mean)
    check(f"T-C1/corr_sign_p_{hz}", tc1_res[f"corr_sign_p_{hz}"])  # of the guarded counts
record("T-C1", tc1_res)
SUMMARY["T-C1 3Hz corr. errors flow"] = tc1_res["corr_errors_flow_3hz"]
SUMMARY["T-C1 3Hz corr. errors greedy"] = tc1_res["corr_errors_greedy_3hz"]
SUMMARY["T-C1 3Hz corr. error reduction"] = tc1_res["corr_error_reduction_3hz"]
SUMMARY["T-C1 3Hz sign test p"] = tc1_res["corr_sign_p_3hz"]
SUMMARY["T-C1 1Hz corr. error reduction"] = tc1_res["corr_error_reduction_1hz"]
SUMMARY["T-C1 3Hz median d MOTA"] = tc1_res["median_d_mota_3hz"]

# %% tags=["remove-input"]
say("At 3 Hz a person moves about 0.4 m between scans and the local search reaches "
    "{corr_due_3hz:.0f} links per seed that must carry a track id over; greedy gets "
    "{corr_errors_greedy_3hz:.1f} of them wrong per seed, the flow {corr_errors_flow_3hz:.1f} "
    "({corr_error_reduction_3hz:.0%} fewer in total; the flow is ahead in "
    "{seeds_flow_fewer_corr_3hz} seeds and behind in {seeds_flow_more_corr_3hz}, sign test "
    "p = {corr_sign_p_3hz:.2g}).  CLEAR-MOT hides this: both rules have about "
    "{num_switches_greedy_3hz:.0f} ID switches per seed, most of them occlusion re-births.  At "
    "1 Hz (1.2 m per scan, a 2.3 m search radius) many correspondences compete inside the "
    "radius and the flow makes {corr_error_reduction_1hz:.0%} fewer errors (p = "
    "{corr_sign_p_1hz:.2g}); at 15 Hz both make almost none (flow {corr_errors_flow_15hz:.1f}, "
    "greedy {corr_errors_greedy_15hz:.1f} per seed).  The globally greedy rule makes "
    "{corr_errors_greedy_global_3hz:.1f} errors per seed at 3 Hz: much of the sequential "
    "greedy's weakness is its order (an early object takes a later object's correspondent).",
    "T-C1")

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
# assignments are compared pair for pair; equal assignments are the method check of the row.
# The growth exponent $b$ of the cost, $t \propto n^b$, is a benchmark of our gated,
# component-wise solver, not of the paper's network flows ("relatively high computational
# complexity", section 7): it is reported beside networkx's, measured in the same run, as
# context.  `python -m repro bench tracking` measures the same.

# %%
growth = KR.cost_runs(CFG)["growth"]  # seconds per association, flow and networkx
pd.DataFrame(growth)

# %%
tc2 = registry.compute("T-C2")  # KI.t_c2: exponents, same-run ratios, identical assignments
fits = {"flow": tc2["exp_flow"], "networkx": tc2["exp_networkx"]}
fig = KP.plot_cost_growth(growth, fits)
savefig(fig, "T-C2_cost_growth", dpi=DPI)
print({k: round(v, 3) if isinstance(v, float) else v for k, v in tc2.items()})

# %% tags=["hide-input"]
# times depend on the machine: wide bounds only (they are context); the assignments and the
# sizes are exact
for k in ("exp_flow", "exp_networkx", "networkx_ratio_500", "networkx_ratio_1000", "cycle_ms"):
    check(f"T-C2/{k}", tc2[k])
check("T-C2/identical_all", float(tc2["identical_all"]))
check("T-C2/cycle_objects", tc2["cycle_objects"])
check("T-C2/dense_limit", tc2["dense_limit"])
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
savefig(fig, "T-C2_scale_station", dpi=DPI)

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
# **Reconstruction: a crowd that sees the wheelchair.**  Real pedestrians see a wheelchair
# and step aside; the crowd model of the foundation steers around people and walls only, so
# its pedestrians walked into the wheelchair (the earlier runs).  For T-A2 the pedestrians
# and the guide see the wheelchair and steer around it as around a person of its radius
# (`SceneConfig.crowd_sees_robot`: the same exponential repulsion, `repro.world.crowd`,
# `discs`).  This default is stated here before the runs; the same ten runs with the blind
# crowd are the deciding comparison, recorded beside them (`blind_*`).
#
# **Contacts** are read from the ground truth at every world step (15 Hz): every overlap of
# the wheelchair's disc (0.35 m) with a person, the guide, a pillar or a wall counts; one
# contact event is one object touched over consecutive steps.  **Who moved into whom** is
# read at its onset: the wheelchair's velocity component toward the object and the object's
# toward the wheelchair (from its displacement over that world step, before pymunk's contact
# response); the faster approach, if above 0.1 m/s, moved into the other, else it is a graze
# (`analysis.moved_into`).  Walls and pillars do not move: a contact with them is the
# wheelchair's whenever it moves.
#
# **Negative control:** the same wheelchair without velocity obstacles ($CV$ ignored: the
# reachable velocity closest to $v_g$), in the same crowd.
#
# Ten runs of 247 cycles with 40 pedestrians (independent seeds), and one run (seed 0, the
# seed of T-F4) in detail.

# %%
df_a2 = KR.following_runs(CFG, scaled(registry.item("T-A2").n_seeds))  # the 10 runs
df_a2[["followed", "guide_on_true_frac", "median_guide_dist_m", "end_guide_dist_m",
       "contact_events", "contact_events_by_wheelchair", "contact_events_by_object",
       "contact_events_by_neither", "contact_events_toward_rav_empty",
       "contact_events_toward_out_of_view", "guide_losses", "reacquisitions",
       "reacquisitions_wrong", "guide_given_up", "rav_empty_cycles"]].round(3)

# %% [markdown]
# The contacts of the detailed run: who, when, for how many world steps, how deep (negative
# clearance, m), the largest component of the wheelchair's velocity toward the object during
# the contact (m/s), each one's approach speed at the onset and who moved into whom.

# %%
sc_a2 = KR.following_detail(CFG)  # seed 0, the crowd that sees the wheelchair
pd.DataFrame(K.contact_events(sc_a2.contacts, sc_a2.world.dt)).round(3)

# %%
# one cycle of the controller in detail: the cycle in which closest to half of the reachable
# velocities collide, while the guide was tracked
k_vo = min((k for k, c in enumerate(sc_a2.log) if c.vo is not None and c.guide_track >= 0),
           key=lambda k: (abs(sc_a2.log[k].vo["cv"].mean() - 0.5), k))
c = sc_a2.log[k_vo]
info = c.vo
fig = KP.plot_vo(info, info["v_goal"], info["v"], c.pose[:2], info["obst_pts"],
                 guide_pos=c.gt_pos[c.gt_names.index("guide")])
savefig(fig, "T-A2_velocity_obstacles", dpi=DPI)
print(f"cycle {k_vo}: {info['cv'].mean():.0%} of RV collide")

# %%
ta2 = registry.compute("T-A2")  # KI.t_a2: the 10 runs, and the same seeds with a blind crowd
a2_control = registry.compute_control("T-A2")  # no velocity obstacles, same crowd and seeds
record_control("T-A2", a2_control)
fig = KP.plot_contacts({"crowd sees it": ta2, "blind crowd": {
    k[len("blind_"):]: v for k, v in ta2.items() if k.startswith("blind_")},
    "no velocity obstacles\n(control)": a2_control})
savefig(fig, "T-A2_contacts", dpi=DPI)
print({k: v for k, v in ta2.items() if k.endswith("_total") or k == "runs_followed"})

# %% tags=["hide-input"]
# per run, over the 10 runs of each crowd: tolerances from their spread (data/reference); a
# total is checked as the mean per run (the run count is checked with it)
for pre in ("", "blind_"):
    per = ta2[f"{pre}per_run"]
    check(f"T-A2/{pre}n_seeds", ta2[f"{pre}n_seeds"])
    check_spread(f"T-A2/{pre}runs_followed", per["followed"])
    check_spread(f"T-A2/{pre}median_guide_dist_m", per["median_guide_dist_m"])
    check_spread(f"T-A2/{pre}median_guide_on_true_frac", per["guide_on_true_frac"])
    check_spread(f"T-A2/{pre}runs_with_contact", np.array(per["contact_events"]) > 0)
    for k in KI.A2_TOTALS:
        check_spread(f"T-A2/{pre}{k}_total", per[k])
check("T-A2/n_cycles_run", ta2["n_cycles_run"])
check("T-A2/n_cycles_total", ta2["n_cycles_total"])
check("T-A2/max_end_guide_dist_m", ta2["max_end_guide_dist_m"])  # of the seeded runs: exact
check("T-A2/max_rav_empty_cycles_run", ta2["max_rav_empty_cycles_run"])
record("T-A2", ta2)
SUMMARY["T-A2 runs followed"] = ta2["runs_followed"]
SUMMARY["T-A2 contacts (all)"] = ta2["contact_events_total"]
SUMMARY["T-A2 contacts, wheelchair moved into"] = ta2["contact_events_by_wheelchair_total"]
SUMMARY["T-A2 contacts, blind crowd"] = ta2["blind_contact_events_total"]
SUMMARY["T-A2 re-acquisitions wrong"] = ta2["reacquisitions_wrong_total"]

# %% [markdown]
# The velocity chosen from RAV never collides with the tracked obstacles in the brute-force
# check of `tests/tracking/test_velocity_obstacles.py` (fine time sampling of every
# candidate).  A contact the wheelchair moves into is split by its situation in the cycle
# before (`contact_events_toward_*`): an object outside the laser's 180° (the paper's
# wheelchair had a sonar ring for that), or RAV already empty, when someone is closer than
# the safety radius and every reachable velocity collides; the controller then brakes as
# hard as it can (the fallback of `choose_velocity`), which takes a cycle or two.

# %% tags=["remove-input"]
say("With the crowd that sees the wheelchair the guide was followed in {runs_followed} of "
    "{n_seeds} runs and there were {contact_events_total} contacts: the wheelchair moved into "
    "{contact_events_by_wheelchair_total}, the other into the wheelchair in "
    "{contact_events_by_object_total}, {contact_events_by_neither_total} were grazes.  With the "
    "blind crowd (the same seeds) there were {blind_contact_events_total} contacts, "
    "{blind_contact_events_by_object_total} of them a pedestrian walking into the wheelchair "
    "and {blind_contact_events_by_wheelchair_total} the wheelchair moving into someone.", "T-A2")

# %% tags=["remove-input"]
say("Without velocity obstacles (the control) the wheelchair moved into something "
    "{contact_events_by_wheelchair_total} times in the same runs ({contact_events_total} "
    "contacts in all).", a2_control)

# %% [markdown]
# ## T-F4 · The station scene, 247 cycles (82 s)
#
# Trajectories of all person-sized tracks of one station run (seed 0; its pedestrians do not
# see the wheelchair, as in the earlier runs) while the wheelchair follows the guide from
# (0, 0) toward (30, -10); the guide stops at the end of its route.
# Tracks are short: without coasting every occlusion in the crowd ends a track (T-C3), so one
# pedestrian leaves several track pieces.  Pillars appear as short tracks that drift as their
# visible part changes with the viewpoint, as the paper's static obstacles do.  For each
# pedestrian in view for ≥ 5 scans: did one track stay on it for ≥ 5 consecutive scans, and
# does that tracked path run parallel to the wheelchair's travel (< 30°), across it (> 60°)
# or in between?  The cycle count and the end point are our settings (T-F4/setup).

# %%
sc_f4 = KR.station_run(CFG)  # seed 0, the flow and the greedy tracker on the same scans
fig = KP.plot_tracks(sc_f4, title=f"station, {len(sc_f4.log)} cycles "
                     f"({len(sc_f4.log) / sc_f4.cfg.scan_hz:.0f} s)")
savefig(fig, "T-F4_station_tracks", dpi=DPI)
gif = figures_dir() / "T-F4_station.gif"
KP.station_gif(sc_f4, gif)
tf4 = registry.compute("T-F4")  # KI.t_f4: coverage of the pedestrians in this run
tf4_setup = registry.compute("T-F4/setup")  # its cycles and end point (our settings)
print({k: round(v, 3) if isinstance(v, float) else v for k, v in tf4.items()
       if not isinstance(v, list)})  # greedy_*: greedy's tracks of the same run

# %% [markdown]
# The greedy tracker's tracks of the same scans (the paper's predecessor, `greedy_*` above)
# meet the same criterion: the figure cannot tell the flow from it, so the row is a method
# check (the tracker shows the figure's phenomena), not a result; T-C1 is where the two are
# told apart.

# %% [markdown]
# The animation (every second cycle), `figures/T-F4_station.gif`:
#
# ![station animation](../figures/T-F4_station.gif)

# %% tags=["hide-input"]
# one seeded run: over the pedestrians seen (and the pillar tracks) as units where the
# number is a fraction (median) of them, exact where it is one count or position of the run
classes = np.array(tf4["pedestrian_classes"])
check_spread("T-F4/frac_pedestrians_tracked", classes != "untracked")
check_spread("T-F4/pedestrians_tracked", classes != "untracked")  # the count, as a share
for kind in ("crossing", "parallel", "oblique", "standing"):
    check_spread(f"T-F4/tracked_{kind}", classes == kind)
check_spread("T-F4/pillar_drift_median_m", tf4["pillar_drift_m"])
check("T-F4/person_tracks", tf4["person_tracks"])
check("T-F4/pedestrians_seen", tf4["pedestrians_seen"])
check("T-F4/pillar_tracks", tf4["pillar_tracks"])
g_classes = np.array(tf4["greedy_pedestrian_classes"])  # greedy's tracks of the same run
check("T-F4/greedy_pedestrians_seen", tf4["greedy_pedestrians_seen"])
for name in ("frac_pedestrians_tracked", "pedestrians_tracked"):
    check_spread(f"T-F4/greedy_{name}", g_classes != "untracked")
for kind in ("crossing", "parallel"):
    check_spread(f"T-F4/greedy_tracked_{kind}", g_classes == kind)
check_spread("T-F4/greedy_pillar_drift_median_m", tf4["greedy_pillar_drift_m"])
check("T-F4/cycles", tf4_setup["cycles"])
check("T-F4/end_dist_to_30_m10", tf4_setup["end_dist_to_30_m10"])
check("T-F4/setup/end_x", tf4_setup["end_x"])
check("T-F4/setup/end_y", tf4_setup["end_y"])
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
# track has no correspondent.  The cause is read from the ground truth of that scan.
#
# **Reconstruction: one paper run against a loss process.**  The paper reports one run: 1073
# cycles, ended by an occlusion.  A run ends when a passer-by happens to cross the line of
# sight, so run lengths spread widely and one run is one draw.  We run 20 guide runs, each
# until the guide's track is lost (a safety cap of 10 000 cycles, ten times the paper's run,
# stops a run that never loses it; such a run counts its cycles as exposure), and take the
# losses as memoryless: a constant hazard $h$ per cycle, estimated by losses / tracked cycles,
# with its exact 95 % interval (`items.loss_hazard`).  The paper's run is a typical draw of
# ours if $1/1073$ lies inside that interval.
#
# **Budget.**  The 20 runs take longer than this notebook may (about 20 000 cycles), so the
# robustness study computes them at our setting, with their negative control, and stores
# them in `results/robustness/T.json` (`make robustness`; `Studied(..., ours_seeds=20,
# keep=True)` in `repro/robustness/studies/kluge.py`).  This section records them from there,
# replays the run of median length to draw it and checks that the replay lasts as long as
# the stored run.  `python -m repro item T-F3` or `python -m repro run kluge --trial guide
# --seeds 20 --set max_cycles=10000` runs the same 20 runs.
#
# **Negative control:** the wheelchair's heading follows its velocity only, without the turn
# that keeps the guide within 60° of the heading (our reconstruction: the laser looks
# forward, so a guide walking around the wheelchair, the paper's small loop, must be kept in
# view by turning).

# %%
study_t = KR.study_record("T")  # results/robustness/T.json (make robustness)
tf3 = study_t["results"]["T-F3"]  # KI.t_f3 at CFG with 20 seeds
f3_control = study_t["controls"]["T-F3"]
pd.DataFrame({"seed": tf3["seeds"], "cycles tracked": tf3["cycles_tracked"],
              "cause": tf3["causes"]})

# %%
k_med = KR.median_run(tf3["cycles_tracked"])
med = KR.guide_replay(CFG, tf3["seeds"][k_med])  # the median run again, with its scene
fig = KP.plot_tracks(med["scene"], title=f"parking place, median run: guide tracked "
                     f"{med['cycles_tracked']} cycles ({med['cause']})")
savefig(fig, "T-F3_guide_trajectory", dpi=DPI)
fig = KP.plot_loss_times(tf3, f3_control, paper_cycles=KI.PAPER_CYCLES,
                         control_name="control (no turn to the guide)")
savefig(fig, "T-F3_loss_times", dpi=DPI)
print({k: v for k, v in tf3.items() if not isinstance(v, list)})

# %% tags=["hide-input"]
# the stored runs are this code's: the replayed median run lasts as long as the stored one;
# over the 20 runs, tolerances from their spread (data/reference)
check("T-F3/replay_cycles_match", float(med["cycles_tracked"] == tf3["cycles_tracked"][k_med]))
causes = np.array(tf3["causes"])
lost = causes != "not lost"
cycles = np.array(tf3["cycles_tracked"], dtype=float)
check_spread("T-F3/median_cycles_tracked", cycles)
check_spread("T-F3/cycles_tracked", cycles)  # the runs, by their median
check_spread("T-F3/exposure_cycles", cycles)  # the total, as the mean per run
check_spread("T-F3/frac_losses_occluded", causes[lost] == "occluded")
check_spread("T-F3/frac_lost_other", ~np.isin(causes, ["occluded", "not lost"]))
check_spread("T-F3/n_losses", lost)  # counts over the runs, as shares of the runs
check_spread("T-F3/n_occluded", causes == "occluded")
check_spread("T-F3/n_censored", ~lost)
for c in KI.LOSS_CAUSES[1:]:
    check_spread(f"T-F3/n_{c.split()[0]}", causes == c)
check_spread("T-F3/hazard", lost / cycles.mean())  # losses per tracked cycle
for k in ("n_runs", "max_cycles", "max_cycles_tracked", "hazard_ci_low", "hazard_ci_high",
          "mean_cycles_to_loss", "mean_ci_low", "mean_ci_high", "paper_run_survival"):
    check(f"T-F3/{k}", tf3[k])  # the settings, and functions of the guarded runs
record("T-F3", tf3)
record_control("T-F3", f3_control)
SUMMARY["T-F3 losses"] = tf3["n_losses"]
SUMMARY["T-F3 mean cycles to loss"] = tf3["mean_cycles_to_loss"]
SUMMARY["T-F3 hazard x 1073"] = tf3["hazard"] * KI.PAPER_CYCLES

# %% tags=["remove-input"]
say("The guide's track was lost {n_losses} times in {exposure_cycles} tracked cycles: "
    "{n_occluded} occlusions, {n_left} times the guide left the field of view, {n_merged} "
    "merges and {n_association} association errors.  That is a mean time to loss of "
    "{mean_cycles_to_loss:.0f} cycles (95 % interval {mean_ci_low:.0f} to {mean_ci_high:.0f}); "
    "the paper's 1073 cycles lie {'inside' if mean_ci_low <= 1073 <= mean_ci_high else "
    "'outside'} it, and a run of 1073 cycles or more has probability {paper_run_survival:.0%} "
    "under our hazard.  The runs lasted from {min(cycles_tracked)} to {max_cycles_tracked} "
    "cycles (median {median_cycles_tracked:.0f}).", "T-F3")

# %% tags=["remove-input"]
say("Without the turn toward the guide (the control) the guide was lost {n_losses} times in "
    "{exposure_cycles} cycles (mean time to loss {mean_cycles_to_loss:.0f} cycles; "
    "{n_occluded} occlusions, {n_left} times out of the field of view).", f3_control)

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
savefig(fig, "T-A1_obstruction", dpi=DPI)
ta1 = registry.compute("T-A1")  # KI.t_a1: the same runs, summarised
print({k: v for k, v in ta1.items() if k != "per_run"})
KI.obstruction_table(obs_runs)

# %% [markdown]
# **Negative control:** a detector without counters, for which every blocking object is an
# obstruction at once (all three thresholds 0), on the same scenarios.

# %%
a1_control = registry.compute_control("T-A1")
record_control("T-A1", a1_control)
print({k: v for k, v in a1_control.items() if k != "per_run"})

# %% tags=["hide-input"]
# over the runs (5 per scenario): tolerances from their spread (data/reference), and the
# previous one-sided guards on the counts, tighter than the spread's value range
per = ta1["per_run"]
check_spread("T-A1/frac_blocker_runs_detected", per["blocker_detected"])
check_spread("T-A1/blocker_runs_gave_up", per["blocker_gave_up"])  # as a share of the runs
check_spread("T-A1/false_alarms_per_run", per["false_alarms"])
check_spread("T-A1/passers_in_area_total", per["passers_in_area"])  # as the mean per run
check("T-A1/blocker_runs_detected", ta1["blocker_runs_detected"])
check("T-A1/false_alarms_total", ta1["false_alarms_total"])
check("T-A1/n_runs_blocker", ta1["n_runs_blocker"])
check("T-A1/n_runs_passers", ta1["n_runs_passers"])
record("T-A1", ta1)
SUMMARY["T-A1 blocker runs detected (of 5)"] = ta1["blocker_runs_detected"]
SUMMARY["T-A1 false alarms (10 runs)"] = ta1["false_alarms_total"]

# %% [markdown]
# ## T-C3 · The failure cases of section 6, shown happening
#
# A method check: each scene is built so that the failure must happen with our
# reconstruction (no coasting, a search radius above the spacing, touching outlines), so it
# shows the failure modes of section 6 at work; it is not evidence about the paper's tracker.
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
savefig(fig, "T-C3_failures", dpi=DPI)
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
check("T-C3/merge_hint_cycles", len(tc3["merge_hint_cycles"]))  # with the above: the list
check("T-C3/merge_first_merged_cycle", tc3["merge_first_merged_cycle"])
check("T-C3/shift_gate", tc3["shift_gate"])
check("T-C3/shift_spacing", tc3["shift_spacing"])
record("T-C3", tc3)
SUMMARY["T-C3 shift wrong (flow, r=0.97)"] = tc3["shift_wrong_flow"]
SUMMARY["T-C3 shift wrong (flow, r=0.5)"] = tc3["shift_wrong_flow_tight_gate"]

# %% [markdown]
# ## Exercises
#
# Each one changes one setting of `K.KlugeConfig` and asks what happens to a number of this
# chapter; run the item with `registry.compute(ID, config)` (`from dataclasses import
# replace`), or `python -m repro item ID --set field=value`, to see.
#
# 1. **Scan rate.**  Before you look at the 1 Hz numbers of T-C1 above: when the laser
#    scans three times more slowly, do greedy's correspondence errors per seed grow or
#    shrink, and does the flow's saving grow in absolute terms, and as a share of greedy's
#    errors?  Try more seeds with `registry.compute("T-C1", replace(CFG, tc1_rates=(1.0,)),
#    40)` (the 1 Hz count is half the 3 Hz one).

# %% tags=["remove-input"]
say("<details><summary>Answer</summary>\n\nBoth grow.  At 1 Hz a pedestrian moves about 1.2 m "
    "between scans and the local search radius grows to 2.3 m, so several old objects compete "
    "for each new one: greedy makes {corr_errors_greedy_1hz:.1f} errors per seed at 1 Hz "
    "against {corr_errors_greedy_3hz:.1f} at 3 Hz, and the flow saves "
    "{corr_errors_greedy_1hz - corr_errors_flow_1hz:.1f} per seed instead of "
    "{corr_errors_greedy_3hz - corr_errors_flow_3hz:.1f}.  As a share of greedy's errors the "
    "saving stays about the same ({corr_error_reduction_1hz:.0%} at 1 Hz, "
    "{corr_error_reduction_3hz:.0%} at 3 Hz).  At 3 Hz the globally greedy rule is as good as "
    "the flow ({corr_errors_greedy_global_3hz:.1f} errors per seed); at 1 Hz it is not "
    "({corr_errors_greedy_global_1hz:.1f}): when candidates crowd the search radius, taking "
    "the closest pairs first is no longer enough, and the flow's global optimum pays.\n\n"
    "</details>", "T-C1")

# %% [markdown]
# 2. **Passers-by.**  Put twelve passers-by on the parking place instead of six:
#    `registry.compute("T-F3", replace(CFG, parking_people=12))` (20 runs, a few minutes).
#    What happens to the median run, to the mean time to loss, and to the causes?
#
# <details><summary>Answer</summary>
#
# The median run becomes much shorter and occlusion stays the cause of the losses, but the
# mean time to loss falls far less than the doubling of the passers-by suggests: a few runs,
# in which the passers-by happen to walk away from the guide's tour, last very long (one of
# them reaches the safety cap), and they carry most of the tracked cycles.  The losses are
# not quite memoryless: the constant hazard is a summary of a process whose rate depends on
# where the passers-by are, which our invented parking place sets.  A single paper run says
# nothing about that, which is why the row judges only whether it is a typical draw of ours.
#
# </details>
#
# 3. **Obstruction thresholds.**  Halve the current-blocking threshold of T-A1:
#    `registry.compute("T-A1", replace(CFG, obstruction=replace(CFG.obstruction,
#    max_current=2.0)))`.  Does the blocker get detected sooner, and do passers-by now raise
#    false alarms?
#
# <details><summary>Answer</summary>
#
# Sooner: the counter of the current blocking now fires before the counter of entrances in
# most runs, and the robot gives up about a quarter earlier.  The passers-by still raise no
# false alarm: they cross the supervised area in well under two seconds, and the one person
# standing in the robot's way is avoided, not blocking.  The negative control above, with
# every threshold at zero, is the limit of this change: there every blocking passer-by is
# an obstruction.
#
# </details>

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
