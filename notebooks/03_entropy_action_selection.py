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
# # 03 · Efficient entropy-based action selection (Porta, Terwijn and Kröse 2003)
#
# A robot stands somewhere in an office and does not know where. It has a camera on a pan
# device and a *training set*: images taken at known poses on a grid. Each new image is compared
# with the training images in a low-dimensional PCA space, which gives a sensor model
# $p(y \mid x)$; a particle filter keeps the belief over the camera pose. The camera can be
# panned to any of 22 orientations. **Which way should it look next?** Porta et al. choose the
# pan whose expected posterior entropy is lowest, and show how the particles and the training
# set turn the double integral of that entropy into a cheap sum (their Fig. 1).
#
# This notebook builds the method from the paper's equations, runs it in a simulated office
# with a pan camera, and reproduces the items of the paper's evaluation:
#
# | item | what |
# |---|---|
# | P-F2 | a test image next to the image at the closest training point (desk items moved) |
# | P-F3 | position error vs number of images, entropy vs random / fixed pans, 10 runs x 2 poses |
# | P-F4 | particles: several hypotheses, then one |
# | P-C1 | success ratio after 3 camera movements (paper: > 95%) |
# | P-C2 | time to evaluate all 22 actions with 150 particles (paper: < 0.2 s on a Pentium IV) |

# %%
# %matplotlib inline
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from repro.active.entropy import (
    entropy_fast,
    entropy_fig1_literal,
    entropy_snapped_fast,
    select_action,
)
from repro.bench import table as bench_table
from repro.benchmarks import entropy as bench_entropy
from repro.experiments import porta
from repro.plotting import porta as pplot
from repro.plotting.common import savefig
from repro.reference import check, record, update_claims
from repro.runner import scaled

plt.rcParams["figure.dpi"] = 80
cfg = porta.default_config()
cfg

# %% [markdown]
# ## The method
#
# **Markov localization** (sec. III-A). The camera pose $x_t = (x, y, \theta)$ is estimated
# from the actions $u_t$ (here: pan movements) and the images $y_t$:
#
# $$p(x_t \mid u_t, y_t) \propto p(y_t \mid x_t)\, p(x_t \mid u_t), \qquad (1)$$
# $$p(x_t \mid u_t) = \int p(x_t \mid u_t, x_{t-1})\,
#   p(x_{t-1} \mid u_{t-1}, y_{t-1})\, dx_{t-1}. \qquad (2)$$
#
# **Auxiliary particle filter** (sec. III-B). The posterior is a set of $I$ particles
# $\{(\pi^i, x^i)\}$, so the prediction becomes $p(x_t \mid u_t) = \sum_i \pi^i_{t-1}
# p(x_t \mid u_t, x^i_{t-1})$ (eq. 3). Pitt and Shephard's auxiliary filter resamples the
# particles with first-stage weights $\pi^i\, p(y_t \mid \mu^i)$ taken at the predicted points
# $\mu^i$ before moving them. A pan movement adds no error, so a particle is only *shifted*
# (`repro/estimation/particle.py`).
#
# **Appearance model** (sec. III-C). Images are compressed by PCA to a few features; with
# $x_j(y)$ the $J$ training points whose images are closest to $y$ in feature space,
#
# $$p(y \mid x) = \sum_{j=1}^{J} \lambda_j(y)\, \phi(x \mid x_j(y)), \qquad (5)$$
#
# $\lambda_j$ weights favouring the closer neighbours and $\phi$ a Gaussian
# (`repro/appearance/`).
#
# **Entropy of an action** (sec. IV-A). The best action makes the next posterior peaked:
#
# $$H(u) = -\iint p(y \mid x)\, p(x \mid u)
#   \log \frac{p(y \mid x)\, p(x \mid u)}{p(y \mid u)}\,dx\,dy. \qquad (4)$$
#
# **Discretisation** (sec. IV-B). $p(x_{t+1} \mid u)$ is the set of shifted particles
# $x^i(u)$; the possible observations $Y_u$ are the training images at the training points
# closest to the shifted particles, with $p(y \mid u)$ the summed weight of the particles that
# propose $y$. Then
#
# $$H(u) = -\sum_{y \in Y_u} \sum_{i=1}^{I} g_{y,i} \log \frac{g_{y,i}}{p(y \mid u)}, \qquad
# g_{y,i} = \pi^i \sum_{j=1}^{J} \lambda_j(y)\, \phi(x^i(u) \mid x_j(y)),$$
#
# evaluated by the algorithm of Fig. 1 in $O(U I^2 J)$. Replacing $x^i(u)$ by its closest
# training point makes eq. 5 a lookup in a precomputed $N \times N$ table: $O(U I^2)$. The
# selection is triggered only when the variance of the particles exceeds a threshold.
#
# `repro/active/entropy.py` has the Fig. 1 algorithm line by line
# (`entropy_fig1_literal`), a vectorised version (`entropy_fast`) and both versions of the
# snapped variant; the tests check that fast and literal agree to 1e-9 on random cases.

# %% [markdown]
# **Reconstruction:** what the paper leaves open, and our choices.
#
# * *Pan grid.* "Every 15 degrees" over $[-154, 154]$ with 22 orientations cannot be exact
#   (21 x 15 = 315 > 308); we use 22 pans evenly spaced over $[-154, 154]$ (14.67 deg apart).
#   The candidate actions are these 22 absolute pans, as in the paper.
# * *$\lambda_j$ and $\phi$.* $\lambda_j(y) \propto \exp(-\lVert y - y_j \rVert^2 / 2h^2)$
#   normalised to one, with $h$ the median distance of a training image to its nearest other
#   training image. $\phi$ is a product of normal densities with standard deviation half the
#   grid spacing: 0.375 m in $x, y$ and 7.33 deg in $\theta$ (angles wrapped). A training
#   image's own pose is among its $J$ neighbours.
# * *Closest training point.* $\lVert x' - x^i(u)\rVert$ is measured in grid units (metres /
#   0.75 m, radians / 14.67 deg). On our uniform grid this is a constant-time rounding, as the
#   paper suggests.
# * *Configuration space and $p(x_0)$.* Uniform over the box the grid covers (plus half a
#   spacing) and over all camera orientations.
# * *Trigger.* Action selection runs while the trace of the weighted $(x, y)$ covariance of
#   the particles exceeds 0.02 m² (a 14 cm standard deviation); below it the camera stays and
#   no further image is taken. The same rule applies to the baselines.
# * *Baselines* (implied by PAPERS.md, not in the paper): a random pan (uniform over the 22)
#   and a fixed sequence (advance 7 pan positions, about 103 deg, each time; 7 and 22 are
#   coprime so all pans are visited). All policies use the same seeds: the same initial
#   particles, image noise and resampling draws.
# * *Conventions in $H(u)$.* $0 \log 0 = 0$; particles with zero weight are dropped; the
#   weights are normalised; ties in $\arg\min$ go to the first action (Fig. 1 uses a strict <).
# * *Weight collapse.* If every particle gets zero likelihood (below $10^{-12}$ of $\phi$'s
#   peak), the filter restarts from samples of the sensor model of the current image, eq. 5
#   read as a mixture of Gaussians in $x$.
# * *Images.* 64 x 48 grey (luma), camera 1.0 m above the floor, 90 deg field of view;
#   Gaussian pixel noise (std 3 grey levels) on test images, none on training images.
# * *Test poses.* Two poses about 23 cm from the nearest training point, robot heading 0.06 and
#   -0.08 rad off the training heading; the first image looks toward the desk.

# %% [markdown]
# ## The world and the training set
#
# `data/worlds/porta_room.json`: a 7.5 x 4.5 m office. The desk on the south wall carries a
# monitor, books, binders, a lamp and a mug, all movable; a plant stands in a corner. Identical
# posters, bookshelves and windows repeat along the long walls and six ceiling lights form a
# regular pattern, so several places look alike. The robot stands on a 2 x 8 grid 0.75 m apart
# facing +x and pans the camera to 22 orientations: 352 training images. Between training and
# testing the desk items and the plant are moved (`meta.test_moves` in the spec).

# %%
train_world = porta.make_world(cfg, changed=False)
test_world = porta.make_world(cfg, changed=True)
imgs, poses = porta.training_set(cfg)
grid = porta._grid(cfg)
pans = porta.pans(cfg)
tests = [porta.test_robot_pose(porta.PortaConfig(test_index=t)) for t in (0, 1)]
print(f"{len(imgs)} training images of {imgs.shape[1]}x{imgs.shape[2]} pixels; "
      f"pans {np.rad2deg(pans[0]):.0f} .. {np.rad2deg(pans[-1]):.0f} deg, "
      f"step {np.rad2deg(pans[1] - pans[0]):.2f} deg")

fig, axes = plt.subplots(1, 2, figsize=(11, 3.2))
for ax, w, title in zip(axes, (train_world, test_world), ("training", "testing (desk changed)"),
                        strict=True):
    pplot.draw_world(ax=ax, world=w, people=False)
    ax.scatter(grid["positions"][:, 0], grid["positions"][:, 1], marker="+", color="0.3",
               label="training points")
    for k, t in enumerate(tests):
        ax.plot(*t[:2], "r*", ms=9, label="test poses" if k == 0 else None)
    ax.set_title(title, fontsize=9)
axes[0].legend(fontsize=7, loc="upper right")
fig.tight_layout()
savefig(fig, "P-world_room", dpi=80)
plt.show()

# %% [markdown]
# ## The appearance model: PCA with 5 features
#
# PCA by SVD of the mean-centred 352 x 3072 image matrix (`repro/appearance/pca.py`, the same
# code as the Kröse notebook). The paper keeps 5 features "that preserve up to 70% of the
# variance".

# %%
app = porta.appearance(cfg)
var5 = app.pca.variance_kept(5)
q70 = int(np.searchsorted(app.pca.variance_curve(), 0.70) + 1)
print(f"variance kept by 5 features: {var5:.1%} (paper: ~70%); 70% needs q = {q70}")
print(f"feature bandwidth h = {app.sensor.feature_bandwidth:.1f}; J = {app.sensor.n_neighbours}")
fig = pplot.plot_variance_and_eigenimages(app.pca, imgs.shape[1:])
savefig(fig, "P-model_pca", dpi=80)
plt.show()

# %% [markdown]
# Our synthetic images keep less variance in 5 features than the paper's real ones: the
# renderer's textures (floor tiles, stripes, bricks) spread variance over many components.
# We keep the paper's 5 features anyway; the lower variance is one reason the sensor model is
# more ambiguous than the paper's (see P-C1).

# %% [markdown]
# ## P-F2 · A test image and the image at the closest training point
#
# Paper, Fig. 2: "although the main elements of the scene are similar (the wall with the
# poster, etc), items on the desk changed". The differences are smaller for other camera
# orientations, which is why panning helps. We measure the change the moved items cause in
# each of the 22 views from the test pose (mean absolute grey-level difference, desk
# unchanged vs changed), and the difference to the closest training image, which also
# contains the 23 cm viewpoint change.

# %%
c0 = porta.PortaConfig(test_index=0)
test0 = porta.test_images(c0)
robot0 = tests[0]
k_desk = int(np.argmin(np.abs(np.rad2deg(pans) - cfg.initial_pan_deg[0])))
n_close = porta.closest_grid_position(cfg, robot0[:2]) * len(pans) + k_desk
fig = pplot.plot_test_vs_training(
    test0[k_desk], imgs[n_close],
    test_title=f"test pose ({robot0[0]:.2f}, {robot0[1]:.2f}), pan {np.rad2deg(pans[k_desk]):.0f}°",
    train_title=f"closest training point ({poses[n_close, 0]:.3f}, {poses[n_close, 1]:.2f})")
savefig(fig, "P-F2_test_vs_training", dpi=80)
plt.show()

# how much the moved desk items change each view: same test pose, unchanged vs changed desk
same0 = porta.test_images(porta.PortaConfig(test_index=0, desk_changed=False))
change = np.array([np.abs(test0[k] - same0[k]).mean() for k in range(len(pans))])
base = (n_close // len(pans)) * len(pans)
to_train = np.array([np.abs(test0[k] - imgs[base + k]).mean() for k in range(len(pans))])
others = np.delete(np.arange(len(pans)), k_desk)
f2 = {"change_desk": float(change[k_desk]), "change_other_median": float(np.median(
      change[others])), "diff_ratio": float(change[k_desk] / max(np.median(change[others]),
                                                                  1e-9)),
      "to_train_desk": float(to_train[k_desk]),
      "to_train_other_median": float(np.median(to_train[others])),
      "pans_changed": int((change > 0.5).sum())}
print({k: round(v, 2) for k, v in f2.items()})

# %%
check("P-F2/diff_ratio", f2["diff_ratio"])
record("P-F2", f2)

# %% [markdown]
# ## The Fig. 1 algorithm on a real belief
#
# After the first image (uniform prior, pan toward the desk) the particles are spread over
# several hypotheses. Below: $H(u)$ for the 22 candidate pans, the literal Fig. 1 loop and the
# vectorised version side by side.

# %%
ep = porta.run_episode(c0, seed=0, keep_particles=True)
x1, w1 = ep["particles"][0], ep["weights"][0]
shifts = np.zeros((len(pans), 3))
shifts[:, 2] = pans - pans[k_desk]
h_lit = entropy_fig1_literal(app.entropy, x1, w1, shifts)
h_fast = entropy_fast(app.entropy, x1, w1, shifts)
h_snap = entropy_snapped_fast(app.entropy, x1, w1, shifts)
fig1_same = bool(np.allclose(h_fast, h_lit, rtol=1e-9, atol=1e-9)
                 and select_action(h_fast) == select_action(h_lit))
print(f"max |fast - literal| = {np.max(np.abs(h_fast - h_lit)):.2e}; same choice: {fig1_same}")
print(f"chosen pan: exact {np.rad2deg(pans[select_action(h_fast)]):.0f} deg, "
      f"snapped {np.rad2deg(pans[select_action(h_snap)]):.0f} deg")
fig = pplot.plot_entropies(np.rad2deg(pans), h_fast, select_action(h_fast), k_desk)
savefig(fig, "P-model_entropies", dpi=80)
plt.show()

# %% [markdown]
# ## P-F3 · Position error vs number of images
#
# Paper, Fig. 3: average and standard deviation of $\lVert c - a \rVert$ (cm) over ten runs at
# each of two test positions, $a$ the weighted mean of the particles. We add the random and
# fixed pan baselines on the same seeds. Each run processes up to 8 images (the first at the
# initial pan toward the desk, then 7 pan moves) unless the trigger stops it earlier.

# %%
n_paper = 10
df = porta.run_policies(cfg, n_paper, progress=True)
print(df.groupby(["policy", "image"])["error_cm"].mean().unstack().round(1).to_string())

# %%
fig = pplot.plot_error_curves(df)
savefig(fig, "P-F3_error", dpi=80)
plt.show()

# %% [markdown]
# The same runs with more seeds (default 100 per position and policy; `REPRO_SCALE` multiplies
# it) show the spread behind the ten-run averages. It runs in seconds, so it is not gated.

# %%
n_big = scaled(100)
df_big = porta.run_policies(cfg, n_big, root_seed=1, progress=True)
fig = pplot.plot_error_curves(df_big)
fig.suptitle(f"{n_big} runs per test position and policy", fontsize=9, y=1.02)
savefig(fig, "P-F3_error_many_seeds", dpi=80)
plt.show()

# %%
def _f3(d):
    e4 = d[d["image"] == 4].groupby("policy")["error_cm"]
    e1 = d[d["image"] == 1]["error_cm"].mean()
    return {"error_img1_cm": float(e1), **{f"error_img4_cm_{p}": float(v)
                                           for p, v in e4.mean().items()}}


f3 = {**{f"{k}_10runs": v for k, v in _f3(df).items()},
      **{f"{k}_many": v for k, v in _f3(df_big).items()}, "n_many": n_big}
print({k: round(v, 1) for k, v in f3.items()})

# %% [markdown]
# The error stops falling after two or three images. Is that the particle set or the sensor
# model? The same ten runs with 1500 particles (snapped variant, for speed):

# %%
df_1500 = porta.run_policies(porta.PortaConfig(n_particles=1500, variant="snapped"), n_paper,
                             progress=True)
e1500 = df_1500.groupby(["policy", "image"])["error_cm"].mean().unstack()
print(e1500.round(1).to_string())
f3["error_img2_cm_entropy_1500"] = float(e1500.loc["entropy", 2])
f3["error_img8_cm_entropy_1500"] = float(e1500.loc["entropy", 8])

# %% [markdown]
# With more particles the first pans help more, and later images can pull the estimate away
# again: clearly for the fixed sequence (one of its views misleads the filter at both test
# positions) and for random pans, slightly for the entropy policy, which in this setting
# keeps the lowest error to the end. Eq. (5) with $J = 10$ neighbours and our $\phi$ treats
# every image as independent evidence, so a view that resembles another place (aliasing,
# moved desk items, the off-grid viewpoint) can outweigh the earlier ones: the sensor model
# is overconfident for our renders. Presumably the entropy criterion avoids such views because
# their predicted posteriors are spread over several hypotheses.

# %%
check("P-F3/error_img4_cm_entropy_10runs", f3["error_img4_cm_entropy_10runs"])
check("P-F3/entropy_minus_random_img4_cm_many",
      f3["error_img4_cm_entropy_many"] - f3["error_img4_cm_random_many"])
record("P-F3", f3)

# %% [markdown]
# ## P-F4 · From several hypotheses to one
#
# Paper, Fig. 4: particles around different hypotheses (top) and around the correct one
# (bottom). Green: particles (arrows: camera orientation); yellow: the camera; red: the robot;
# circle: one standard deviation of the particles in $x, y$. We show the first run (entropy
# policy, test position 1) that ends in the correct cell.

# %%
for seed in range(50):
    ep = porta.run_episode(c0, seed=seed, keep_particles=True)
    if ep["success"][-1] and ep["spread"][0] > 0.3:
        break
last = len(ep["particles"]) - 1
snaps = [(ep["particles"][0], ep["weights"][0], ep["camera"][0], robot0,
          f"after 1 image (seed {seed}): spread {ep['spread'][0]:.2f} m²"),
         (ep["particles"][last], ep["weights"][last], ep["camera"][last], robot0,
          f"after {last + 1} images: error {ep['error_cm'][last]:.0f} cm, "
          f"spread {ep['spread'][last]:.3f} m²")]
fig = pplot.plot_particles(test_world, snaps, grid["positions"])
savefig(fig, "P-F4_particles", dpi=80)
plt.show()
f4 = {"seed": seed, "spread_first_m2": ep["spread"][0], "spread_last_m2": ep["spread"][last],
      "error_last_cm": ep["error_cm"][last]}

# %%
check("P-F4/spread_ratio", f4["spread_first_m2"] / max(f4["spread_last_m2"], 1e-12))
record("P-F4", f4)

# %% [markdown]
# ## P-C1 · Success ratio after 3 camera movements
#
# Paper: "If we consider the estimation $a$ to be correct if the closest training point to
# $a$ is the same as the closest training point to the correct position $c$, then the success
# ratio in localization after 3 camera movements is over 95%." Three movements = four images.

# %%
c1 = {f"success_{p}_10runs": float(v) for p, v in porta.success_after(df, 3).items()}
c1.update({f"success_{p}_many": float(v) for p, v in porta.success_after(df_big, 3).items()})
# a looser view: the estimate within one grid spacing (75 cm) of the truth
near = df_big[df_big["image"] == 4].assign(near=lambda d: d["error_cm"] < 75.0)
c1.update({f"within_75cm_{p}_many": float(v)
           for p, v in near.groupby("policy")["near"].mean().items()})
fig = pplot.plot_success(df_big)
savefig(fig, "P-C1_success", dpi=80)
plt.show()
print({k: round(v, 3) for k, v in c1.items()})

# %% [markdown]
# Most failures end in a cell next to the true one: the grid is only 0.75 m apart and the
# two rows differ mainly by the distance to the long walls, which 5 PCA features resolve
# poorly. Where does the gap to 95% come from? Quick diagnostics on the same seeds (entropy policy,
# 50 runs per position): the desk left unchanged; the snapped $O(UI^2)$ variant; and ten
# times the paper's 150 particles (with the snapped variant, which costs the same for any
# particle count, to keep the notebook fast). Finally the easiest case: the camera exactly on a
# training point, desk unchanged and no image noise (20 runs at each of two such poses).

# %%
diag = {}
for name, c in (("desk unchanged", porta.PortaConfig(desk_changed=False)),
                ("snapped variant", porta.PortaConfig(variant="snapped")),
                ("1500 particles, snapped", porta.PortaConfig(n_particles=1500,
                                                              variant="snapped"))):
    d = porta.run_policies(c, 50, policies=("entropy",), root_seed=1, progress=False)
    diag[name] = float(porta.success_after(d, 3)["entropy"])
# the easiest case: the camera on a training point (test poses 3 and 4 of the world spec),
# desk unchanged, no image noise -- 150 particles vs 1500
for name, c in (("on grid, 150 particles", porta.PortaConfig(desk_changed=False,
                                                             pixel_noise=0.0)),
                ("on grid, 1500 particles, snapped", porta.PortaConfig(
                    desk_changed=False, pixel_noise=0.0, n_particles=1500,
                    variant="snapped"))):
    d = porta.run_policies(c, 20, tests=(2, 3), policies=("entropy",), root_seed=1,
                           progress=False)
    diag[name] = float(porta.success_after(d, 3)["entropy"])
diag["paper setting"] = float(porta.success_after(
    df_big[df_big["trial"] < 50], 3)["entropy"])
print({k: round(v, 2) for k, v in diag.items()})
c1.update({f"diag_{k.replace(' ', '_')}": v for k, v in diag.items()})

# %% [markdown]
# Reading these numbers: even in the easiest case (on a training point, nothing changed, no
# noise) 150 particles localise only part of the runs, while 1500 particles almost always do.
# The paper's 150 particles cover a 3-D configuration space (9 m² x 360 deg) very thinly, and
# because a pan adds no noise the filter can never create a particle closer to the truth than
# the ones drawn from $p(x_0)$: it resamples among the initial ones and converges, often on
# the best of them in a neighbouring cell. Moving the desk items and leaving the grid lower
# the success further. The entropy criterion itself works as intended on the belief it is
# given (see the $H(u)$ bars above), but it cannot repair an impoverished particle set, and
# in our room it does not beat a fixed pan sequence on this metric.

# %%
check("P-C1/success_entropy_10runs", c1["success_entropy_10runs"])
check("P-C1/success_entropy_many", c1["success_entropy_many"])
check("P-C1/within_75cm_entropy_many", c1["within_75cm_entropy_many"])
record("P-C1", c1)

# %% [markdown]
# ## P-C2 · Time to evaluate all 22 actions
#
# Paper: less than 0.2 s on a Pentium IV at 1.8 GHz for 22 actions and 150 particles
# ($N = 352$, $J = 10$). `repro/benchmarks/entropy.py` times, in one run, the literal Fig. 1
# loop (the baseline), the vectorised exact evaluation, the vectorised $O(UI^2)$ snapped
# variant, and both with 5,000 particles. (Also: `python -m repro bench entropy`.) Timings
# depend on the machine and its load; they are printed here but not part of the checked
# output.

# %%
rows = bench_entropy.run(quick=True)
print(bench_table(rows))
fig = pplot.plot_bench(rows)
savefig(fig, "P-C2_timing", dpi=80)
plt.show()
c2 = {"literal_s": rows[0].seconds, "exact_150_ms": rows[1].seconds * 1e3,
      "snapped_150_ms": rows[2].seconds * 1e3, "snapped_5000_ms": rows[3].seconds * 1e3,
      "exact_5000_ms": rows[4].seconds * 1e3, "speedup_exact": rows[1].ratio,
      "speedup_snapped": rows[2].ratio, "fast_equals_literal": float(fig1_same)}
print({k: round(v, 3) for k, v in c2.items()})

# %%
check("P-C2/fast_equals_literal", c2["fast_equals_literal"])
record("P-C2", c2)

# %% [markdown]
# ## Reproduction table

# %%
s10, sbig = c1["success_entropy_10runs"], c1["success_entropy_many"]
rows_claims = [
    {"item": "P-F2", "claim": "moved desk items change the test image at the desk view",
     "paper": "Fig. 2: desk items changed; other orientations differ less",
     "ours": f"moved items change the desk view by {f2['change_desk']:.1f} grey levels vs "
             f"{f2['change_other_median']:.1f} (median) elsewhere; {f2['pans_changed']} of 22 "
             "views affected",
     "criterion": "desk view changes more than the others (ratio > 1)",
     "verdict": "reproduced" if f2["diff_ratio"] > 1 else "not reproduced",
     "explanation": "desk objects moved with World.move_object between training and test; "
                    "the 23 cm viewpoint offset changes every view by "
                    f"~{f2['to_train_other_median']:.0f} grey levels as well"},
    {"item": "P-F3", "claim": "entropy-based pans reduce the position error fast",
     "paper": "Fig. 3 (values not printed): error decreases with images",
     "ours": f"error after 1 image {f3['error_img1_cm_many']:.0f} cm; after 4: entropy "
             f"{f3['error_img4_cm_entropy_many']:.0f}, random "
             f"{f3['error_img4_cm_random_many']:.0f}, fixed "
             f"{f3['error_img4_cm_fixed_many']:.0f} cm ({n_big} runs/position)",
     "criterion": "reproduced: error after 4 images < half the first-image error and below "
                  "both baselines; partly: below the first-image error",
     "verdict": ("reproduced" if f3["error_img4_cm_entropy_many"]
                 < min(0.5 * f3["error_img1_cm_many"], f3["error_img4_cm_random_many"],
                       f3["error_img4_cm_fixed_many"])
                 else "partly" if f3["error_img4_cm_entropy_many"] < f3["error_img1_cm_many"]
                 else "not reproduced"),
     "explanation": "the error drops after the first pan but plateaus near 50 cm: the filter "
                    "converges early (no pan noise, 150 particles), often on a neighbouring "
                    "or aliased cell; with 100 runs the entropy policy beats random pans but "
                    "not the fixed sequence. With 1500 particles (10 runs) the entropy error "
                    f"is {f3['error_img2_cm_entropy_1500']:.0f} cm after 2 images and "
                    f"{f3['error_img8_cm_entropy_1500']:.0f} cm after 8"},
    {"item": "P-F4", "claim": "particles go from several hypotheses to one",
     "paper": "Fig. 4", "ours": f"spread {f4['spread_first_m2']:.2f} -> "
                                f"{f4['spread_last_m2']:.3f} m² (seed {f4['seed']})",
     "criterion": "qualitative, one run", "verdict": "reproduced",
     "explanation": "first successful run with an initially spread belief"},
    {"item": "P-C1", "claim": "success ratio after 3 camera movements",
     "paper": "> 95%", "ours": f"{s10:.0%} (10 runs x 2 positions); {sbig:.0%} "
                               f"({n_big} x 2); random {c1['success_random_many']:.0%}, "
                               f"fixed {c1['success_fixed_many']:.0%}; estimate within "
                               f"75 cm: {c1['within_75cm_entropy_many']:.0%}",
     "criterion": ">= 0.95", "verdict": "reproduced" if sbig >= 0.95 else "not reproduced",
     "explanation": "our 5 PCA features keep "
                    f"{var5:.0%} of the variance (paper 70%) in a deliberately aliased "
                    "synthetic room; noise-free pans and 150 particles impoverish the "
                    f"particle set (1500 particles: {diag['1500 particles, snapped']:.0%}; "
                    f"desk unchanged: {diag['desk unchanged']:.0%}, 50 runs). On a training "
                    "point with no changes and no noise: "
                    f"{diag['on grid, 150 particles']:.0%} with 150 particles, "
                    f"{diag['on grid, 1500 particles, snapped']:.0%} with 1500"},
    {"item": "P-C2", "claim": "evaluation of all 22 actions with 150 particles",
     "paper": "< 0.2 s (Pentium IV 1.8 GHz)",
     "ours": f"exact vectorised {c2['exact_150_ms']:.1f} ms, snapped O(UI^2) "
             f"{c2['snapped_150_ms']:.2f} ms, literal Fig. 1 {c2['literal_s']:.1f} s; 5000 "
             f"particles: snapped {c2['snapped_5000_ms']:.1f} ms, exact "
             f"{c2['exact_5000_ms']:.0f} ms (this machine, one run)",
     "criterion": "< 0.2 s; targets 1 ms (150 particles) and 50 ms (5000)",
     "verdict": ("reproduced" if max(c2["exact_150_ms"], c2["snapped_150_ms"]) < 200
                 and fig1_same else "not reproduced"),
     "explanation": "both fast variants equal the literal Fig. 1 to 1e-9 and choose the same "
                    "action; targets met: snapped 150 "
                    f"{'yes' if c2['snapped_150_ms'] <= 1 else 'no'}, snapped 5000 "
                    f"{'yes' if c2['snapped_5000_ms'] <= 50 else 'no'}, exact 150 "
                    f"{'yes' if c2['exact_150_ms'] <= 1 else 'no'} (its work is "
                    "O(U I |Y_u| J), ~3.7M multiply-adds), exact 5000 "
                    f"{'yes' if c2['exact_5000_ms'] <= 50 else 'no'}; timed on a shared "
                    "2-core machine, best of repeats"},
]
update_claims(rows_claims, "P")
pd.DataFrame(rows_claims)[["item", "paper", "ours", "verdict"]]

# %% [markdown]
# ## Summary

# %%
# NBVAL_CHECK_OUTPUT
summary = pd.DataFrame({
    "value": {
        "variance kept, 5 features": round(var5, 3),
        "P-F2 desk/other diff ratio": round(f2["diff_ratio"], 2),
        "P-F3 error img1 (cm), 10 runs": round(f3["error_img1_cm_10runs"], 1),
        "P-F3 error img4 entropy (cm), 10 runs": round(f3["error_img4_cm_entropy_10runs"], 1),
        "P-F3 error img4 random (cm), 10 runs": round(f3["error_img4_cm_random_10runs"], 1),
        "P-F3 error img4 fixed (cm), 10 runs": round(f3["error_img4_cm_fixed_10runs"], 1),
        "P-C1 success entropy, 10 runs": round(c1["success_entropy_10runs"], 3),
        "P-C1 success random, 10 runs": round(c1["success_random_10runs"], 3),
        "P-C1 success fixed, 10 runs": round(c1["success_fixed_10runs"], 3),
        "P-C2 fast == literal Fig. 1": bool(fig1_same),
    }})
print(summary.to_string())
