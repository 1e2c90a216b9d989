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
# *J. M. Porta, B. Terwijn, B. Kröse: "Efficient entropy-based action selection for
# appearance-based robot localization". Proceedings of the IEEE International Conference on
# Robotics and Automation (ICRA), 2003.*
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
# | P-F4 | particles: several hypotheses, then one (how often, and the median run) |
# | P-C1 | success ratio after 3 camera movements (paper: > 95%) |
# | P-C2 | cost of evaluating the actions: $O(UI^2J)$, snapped $O(UI^2)$ (and the paper's 0.2 s) |
#
# Along the way: Fig. 1's $H(u)$ depends on how many *copies* of a particle the set holds, not
# only on the belief; we show the effect, a variant that merges identical particles, and what
# it changes.

# %% tags=["hide-input"]
import os

# BLAS on one thread (unless set otherwise): the products here are small (at most 352 x 352),
# where a second thread only adds synchronisation, and on a shared machine a waiting thread
# burns CPU. Must come before numpy is imported (also by the matplotlib magic below).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
# %matplotlib inline
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from repro.active.entropy import (
    duplication_change,
    entropy_fast,
    entropy_fig1_literal,
    entropy_merged,
    entropy_snapped_fast,
    fast_path,
    merge_identical,
    select_action,
    split_particle,
)
from repro.bench import table as bench_table
from repro.benchmarks import entropy as bench_entropy
from repro.claims import load_rules, write_claims  # rows from rules + results, via update_claims
from repro.experiments import porta
from repro.plotting import porta as pplot
from repro.plotting.common import savefig
from repro.reference import check, check_spread, record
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
# * *Baselines* (our addition: the paper's Fig. 3 shows the entropy policy alone, and what it
#   gains is only visible against other pan policies): a random pan (uniform over the 22)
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
check("P-C1/variance_kept", var5)  # deterministic: the same images give the same PCA
# the default bandwidth is the median distance to the nearest other training image (for the
# even N = 352 the mean of the two middle ones); the root of the median squared distance, used
# before a fix, differs slightly
d2 = ((app.sensor.features[:, None, :] - app.sensor.features[None, :, :]) ** 2).sum(-1)
np.fill_diagonal(d2, np.inf)
d_near = np.sqrt(d2.min(axis=1))
bw = {"bandwidth_h": app.sensor.feature_bandwidth,
      "bandwidth_h_before_fix": float(np.sqrt(np.median(d_near**2)))}
if not np.isclose(bw["bandwidth_h"], np.median(d_near), rtol=1e-12, atol=0):
    raise RuntimeError(f"h = {bw['bandwidth_h']} is not the median nearest distance")
print(f"h = median nearest-neighbour distance {bw['bandwidth_h']:.4f} (root of the median "
      f"squared distance: {bw['bandwidth_h_before_fix']:.4f})")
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
# poster, etc), items on the desk changed from the moment the training set was collected to
# the moment the testing was performed. These differences are not so large for other camera
# orientations and this is why rotating the camera helps." The paper's comparison is the test
# image against the image at the **closest training point**. We make it for each of the 22
# views from test pose 1 (mean absolute grey-level difference; the closest training point to
# each camera pose is found as in Fig. 1) and compare the desk view, the initial pan, with the
# median of the other 21 views. For context we also measure what the moved items alone change:
# the same pose with the desk unchanged vs changed, a comparison the robot never makes.
#
# **Rule (stated before running).** Reproduced if the desk view differs from its closest
# training image by at least 1.2 times the median of the other views; partly if only the moved
# items alone (same pose) give a ratio of at least 1.2; otherwise not reproduced.

# %%
c0 = porta.PortaConfig(test_index=0)
robot0 = tests[0]
f2d = porta.desk_view_differences(c0)
k_desk = f2d["k_desk"]
test0 = porta.test_images(c0)
n_close = int(f2d["closest"][k_desk])
fig = pplot.plot_test_vs_training(
    test0[k_desk], imgs[n_close], diffs={"pans_deg": np.rad2deg(pans), **f2d},
    test_title=f"test pose ({robot0[0]:.2f}, {robot0[1]:.2f}), pan {np.rad2deg(pans[k_desk]):.0f}°",
    train_title=f"closest training point ({poses[n_close, 0]:.3f}, {poses[n_close, 1]:.2f})")
pplot.save(fig, "P-F2_test_vs_training")
plt.show()
f2 = {k: f2d[k] for k in ("to_train_desk", "to_train_other_median", "train_ratio",
                          "change_desk", "change_other_median", "same_pose_ratio",
                          "pans_changed")}
f2["n_views"] = len(pans)
f2["offset_cm"] = float(100 * np.hypot(*(poses[n_close, :2] - robot0[:2])))
print({k: round(v, 2) for k, v in f2.items()})

# %% [markdown]
# The blue bars are what the robot sees: the test pose is about 23 cm from the closest
# training point, and that viewpoint change alters every view (walls, posters and floor tiles
# shift in the image). In our room it alters them by more than the moved desk items alter the
# desk view (orange bars), so the paper's comparison does not single out the desk view, even
# though the moved items change it most.

# %% tags=["hide-input"]
check("P-F2/train_ratio", f2["train_ratio"])
check("P-F2/same_pose_ratio", f2["same_pose_ratio"])
record("P-F2", f2)

# %% [markdown]
# ## One entropy term in numpy
#
# The core of Fig. 1 for one action $u$, written for the reader with whole arrays instead of
# loops: shift the particles (a pan adds no noise), let each propose the training image at its
# closest training point (the set $Y_u$, with $p(y \mid u)$ the summed weight of the particles
# proposing $y$), evaluate eq. 5 at every shifted particle for every proposed $y$, and sum
# $-g_{y,i} \log (g_{y,i} / p(y \mid u))$ with $0 \log 0 = 0$.

# %%
def wrap(a):
    """Angles to [-pi, pi)."""
    return (a + np.pi) % (2 * np.pi) - np.pi


def entropy_of_action(x, pi, shift, sen, scale):
    """H(u) of sec. IV-B for particles x (I, D) with weights pi (I,) and one pan shift (D,)."""
    keep = pi > 0
    x, pi = x[keep], pi[keep] / pi[keep].sum()       # zero-weight particles dropped
    per = sen.periodic                                # which pose dimensions are angles
    x_u = x + shift                                   # x_i(u)
    x_u[:, per] = wrap(x_u[:, per])
    d = x_u[:, None, :] - sen.poses[None]             # to every training point
    d[..., per] = wrap(d[..., per])
    k = np.argmin(((d / scale) ** 2).sum(axis=2), axis=1)   # closest training point of each
    Y, who = np.unique(k, return_inverse=True)        # Y_u, and which y each particle proposes
    p_y = np.bincount(who.ravel(), weights=pi)        # p(y | u)
    dj = x_u[None, :, None, :] - sen.poses[sen.train_neighbours[Y]][:, None]  # (Y, I, J, D)
    dj[..., per] = wrap(dj[..., per])
    phi = np.prod(np.exp(-0.5 * (dj / sen.pose_sigma) ** 2)
                  / (np.sqrt(2 * np.pi) * sen.pose_sigma), axis=3)            # Gaussian phi
    g = pi * (sen.train_lambdas[Y][:, None, :] * phi).sum(axis=2)  # pi_i sum_j lambda_j phi
    g_pos = np.where(g > 0, g, 1.0)                   # 0 log 0 = 0
    return -np.sum(g * np.log(g_pos / p_y[:, None]))


# %% [markdown]
# ## The Fig. 1 algorithm on a real belief
#
# After the first image (uniform prior, pan toward the desk) the particles are spread over
# several hypotheses. Below: $H(u)$ for the 22 candidate pans, the literal Fig. 1 loop and the
# vectorised version side by side.

# %%
ep = porta.run_episode(c0, seed=0, keep_particles=True)
x1, w1 = ep["particles"][0], ep["weights"][0]
shifts = porta.pan_shifts(c0, ep["pan_index"][0])
h_lit = entropy_fig1_literal(app.entropy, x1, w1, shifts)
h_fast = entropy_fast(app.entropy, x1, w1, shifts)
h_snap = entropy_snapped_fast(app.entropy, x1, w1, shifts)
print(f"max |fast - literal| = {np.max(np.abs(h_fast - h_lit)):.2e}")
print(f"chosen pan: exact {np.rad2deg(pans[select_action(h_fast)]):.0f} deg, "
      f"snapped {np.rad2deg(pans[select_action(h_snap)]):.0f} deg")
fig = pplot.plot_entropies(np.rad2deg(pans), h_fast, select_action(h_fast), k_desk)
savefig(fig, "P-model_entropies", dpi=80)
plt.show()

# %% tags=["hide-input"]
# the reader's H(u) against the literal Fig. 1 loop of the package, same particles, all 22 pans
h_hand = np.array([entropy_of_action(x1, w1, s, app.entropy.sensor, app.entropy.snap_scale)
                   for s in shifts])
np.testing.assert_allclose(h_hand, h_lit, rtol=1e-10, atol=1e-12)
print(f"entropy_of_action == entropy_fig1_literal for all {len(shifts)} pans (rtol 1e-10)")

# %% [markdown]
# `entropy_fast` computes $\sum_i \pi_i G \log G$ in one of two ways on a grid: a sparse
# product over the $J$ neighbours of each pair $(u, y \in Y_u)$ when $Y_u$ holds few views (the
# belief above), or batched BLAS products over all pairs when the particles propose most views
# (`fast_path` names the one taken). The equality with the literal loop is checked on both:
# the belief above, and 300 particles spread uniformly over the grid area with the first two
# pans, which takes the dense path.

# %%
pos_g = grid["positions"]
half = 0.5 * np.diff(np.unique(pos_g[:, 0]))[0]  # half a grid spacing around the grid
rng_d = np.random.default_rng(3)
x_d = np.column_stack([rng_d.uniform(pos_g[:, 0].min() - half, pos_g[:, 0].max() + half, 300),
                       rng_d.uniform(pos_g[:, 1].min() - half, pos_g[:, 1].max() + half, 300),
                       rng_d.uniform(-np.pi, np.pi, 300)])
w_d = rng_d.random(300)
eq = {}
for xx, ww, ss, hl in ((x1, w1, shifts, h_lit),
                       (x_d, w_d, shifts[:2], entropy_fig1_literal(app.entropy, x_d, w_d,
                                                                   shifts[:2]))):
    hf = entropy_fast(app.entropy, xx, ww, ss)
    eq[fast_path(app.entropy, xx, ww, ss)] = {
        "particles": len(xx), "actions": len(ss), "max_abs_diff": float(np.max(np.abs(hf - hl))),
        "same_choice": int(select_action(hf) == select_action(hl))}
print(pd.DataFrame(eq).T.to_string())
if set(eq) != {"sparse", "dense"}:
    raise RuntimeError(f"the equality check must reach both paths, got {sorted(eq)}")
fig1_same = all(e["same_choice"] == 1 and e["max_abs_diff"] <= 1e-9 for e in eq.values())

# %% tags=["hide-input"]
for path, e in eq.items():
    check(f"P-C2/max_abs_fast_minus_literal_{path}", e["max_abs_diff"])
    check(f"P-C2/same_choice_fast_literal_{path}", e["same_choice"])

# %% [markdown]
# ## Duplicated particles in Fig. 1
#
# The belief above is 150 particles, but far fewer distinct states: the auxiliary filter
# resamples, and a pan adds no noise, so the resampled copies stay identical. Fig. 1 sums over
# *particles*. Replace particle $i$ by $k$ copies of weight $\pi^i / k$ (the same belief): $Y_u$
# and $p(y \mid u)$ do not change, but each copy contributes
# $\frac{g}{k} \log \frac{g}{k\,p(y \mid u)}$, so
#
# $$H_{\text{dup}}(u) - H(u) = \log k \sum_{y \in Y_u} g_{y,i}, \qquad
#   g_{y,i} = \pi^i\, p(y \mid x^i(u)).$$
#
# The sum depends on the action, so the copies tilt the comparison between actions: $H(u)$
# depends on how the belief is represented, not only on the belief. The variant
# `entropy_merged` merges identical particles (summing their weights) before evaluating; it
# equals Fig. 1 on a set without duplicates and is invariant to duplication (tested in
# `tests/active/test_entropy.py`). Fig. 1 as printed stays the method of every experiment
# here; the variant runs beside it on the same seeds after P-C1.

# %%
xm, wm = merge_identical(x1, w1)
h_merged = entropy_merged(app.entropy, x1, w1, shifts)
# split the heaviest distinct particle into k copies: measured change vs log k sum_y g
k_copies = 5
i_big = int(np.argmax(wm))
xd, wd = split_particle(xm, wm, i_big, k_copies)
dup_change = (entropy_fig1_literal(app.entropy, xd, wd, shifts)
              - entropy_fig1_literal(app.entropy, xm, wm, shifts))
dup_pred = duplication_change(app.entropy, xm, wm, shifts, i_big, k_copies)
dup_error = float(np.max(np.abs(dup_change - dup_pred)))
u_lit, u_mrg = select_action(h_fast), select_action(h_merged)
print(f"{len(x1)} particles, {len(xm)} distinct states (largest: {round(wm.max() * len(x1))} "
      f"copies); chosen pan: Fig. 1 {np.rad2deg(pans[u_lit]):.0f} deg, merged "
      f"{np.rad2deg(pans[u_mrg]):.0f} deg")
print(f"one particle in {k_copies} copies: H(u) rises by {dup_change.min():.3f} .. "
      f"{dup_change.max():.3f} across the actions; |measured - log k sum g| <= {dup_error:.1e}")
fig = pplot.plot_duplicates(np.rad2deg(pans), h_fast, h_merged, dup_change, dup_pred, k_copies)
savefig(fig, "P-model_duplicates", dpi=100)
plt.show()
check("P-F3/duplication_formula_error", dup_error)

# %% [markdown]
# ## P-F3 · Position error vs number of images
#
# Paper, Fig. 3: average and standard deviation of $\lVert c - a \rVert$ (cm) over ten runs at
# each of two test positions, $a$ the weighted mean of the particles. We add the random and
# fixed pan baselines on the same seeds. Each run processes up to 8 images (the first at the
# initial pan toward the desk, then 7 pan moves) unless the trigger stops it earlier. The
# error is skewed (many runs near 0, some a cell or more off), so mean - std would go below
# 0 cm; the bands show the middle half of the runs instead.
#
# **Rule (stated before running).** Reproduced if the mean error after 4 images (entropy
# policy, 100 runs per position) is below half the first-image error and below both
# baselines; partly if it is below the first-image error.

# %%
n_paper = 10
df = porta.run_policies(cfg, n_paper, progress=True)
print(df.groupby(["policy", "image"])["error_cm"].mean().unstack().round(1).to_string())

# %%
fig = pplot.plot_error_curves(df)
pplot.save(fig, "P-F3_error")
plt.show()

# %% [markdown]
# The same runs with more seeds (default 100 per position and policy; `REPRO_SCALE` multiplies
# it) show the spread behind the ten-run averages. It runs in seconds, so it is not gated.

# %%
n_big = scaled(100)
df_big = porta.run_policies(cfg, n_big, root_seed=1, progress=True)
fig = pplot.plot_error_curves(df_big)
fig.suptitle(f"{n_big} runs per test position and policy", fontsize=9, y=1.02)
pplot.save(fig, "P-F3_error_many_seeds")
plt.show()

# %%
def _f3(d):
    e = d.groupby(["policy", "image"])["error_cm"].mean()
    return {"error_img1_cm": float(d[d["image"] == 1]["error_cm"].mean()),
            **{f"error_img4_cm_{p}": float(e[p, 4]) for p in d["policy"].unique()}}


f3 = {**{f"{k}_10runs": v for k, v in _f3(df).items()},
      **{f"{k}_many": v for k, v in _f3(df_big).items()}, "n_many": n_big, **bw}
curve = df_big[df_big["policy"] == "entropy"].groupby("image")["error_cm"].mean()
f3.update(error_img2_cm_entropy_many=float(curve[2]), error_img8_cm_entropy_many=float(curve[8]),
          best_error_cm_entropy_many=float(curve.min()),
          best_image_entropy_many=int(curve.idxmin()))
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
# again (compare the error after 2 and after 8 images). Eq. (5) with $J = 10$ neighbours and
# our $\phi$ treats every image as independent evidence, so a view that resembles another place
# (aliasing, moved desk items, the off-grid viewpoint) can outweigh the earlier ones: the
# sensor model is overconfident for our renders.

# %% [markdown]
# ## P-F4 · From several hypotheses to one
#
# Paper, Fig. 4: "a typical evolution of particles from a distribution around different
# hypothesis (top) to the convergence around the correct position (down)". Green: particles
# (arrows: camera orientation); yellow: the camera; red: the robot; circle: one standard
# deviation of the particles in $x, y$. How typical is it here? Defined before running, on
# the entropy runs above (100 per test position):
#
# * **collapsed** onto one hypothesis: the particle spread (trace of the weighted $x, y$
#   covariance) is at most 0.02 m² after the last image, the trigger threshold at which the
#   filter itself stops asking for images;
# * **correct**: the closest training point to the estimate is the closest training point to
#   the truth (the success criterion of P-C1).
#
# **Rule (stated before running).** Reproduced if at least 50% of the runs collapse onto the
# correct hypothesis (the paper calls its run typical); partly if at least 50% collapse onto
# one hypothesis, correct or not. We show the median run by final error (not the first
# success) and, beside it, the median of the runs that do *not* end collapsed on the correct
# hypothesis.

# %%
runs = porta.final_states(df_big[df_big["policy"] == "entropy"], cfg.trigger_var)
fracs = runs[["several_at_start", "collapsed", "correct", "collapsed_correct"]].mean()
print(f"{len(runs)} runs:", {k: round(float(v), 3) for k, v in fracs.items()})
med = porta.median_run(runs)
med_fail = porta.median_run(runs[~runs["collapsed_correct"]])
med_ok = porta.median_run(runs[runs["collapsed_correct"]])
print("no run collapses onto the correct hypothesis" if med_ok is None else
      f"median of the runs that collapse correctly: test {med_ok['test'] + 1}, trial "
      f"{med_ok['trial']}, final error {med_ok['final_error_cm']:.0f} cm")


def _snapshots(run, label):
    """First and last particle sets of one run, re-run with the particles kept."""
    if run is None:
        return [None, None]
    c = porta.PortaConfig(test_index=int(run["test"]))
    e = porta.run_episode(c, int(run["seed"]), keep_particles=True)
    n_img = 1 + sum(e["triggered"][:-1])  # images actually processed
    rob = porta.test_robot_pose(c)
    state = ("collapsed, correct" if run["collapsed_correct"] else "collapsed, wrong cell"
             if run["collapsed"] else "not collapsed")
    return [(e["particles"][0], e["weights"][0], e["camera"][0], rob,
             f"{label} (test {c.test_index + 1}): after 1 image, spread {e['spread'][0]:.2f} m²"),
            (e["particles"][n_img - 1], e["weights"][n_img - 1], e["camera"][n_img - 1], rob,
             f"after {n_img} images: error {e['error_cm'][n_img - 1]:.0f} cm, spread "
             f"{e['spread'][n_img - 1]:.3f} m² ({state})")]


fig = pplot.plot_particles(test_world, _snapshots(med, "median run") + _snapshots(
    med_fail, "median run of the others"), grid["positions"], ncols=2)
pplot.save(fig, "P-F4_particles")
plt.show()
f4 = {"n_runs": len(runs), "collapse_var_m2": cfg.trigger_var,
      **{f"frac_{k}": float(v) for k, v in fracs.items()},
      "median_test": int(med["test"]) + 1, "median_seed": int(med["seed"]),
      "median_final_error_cm": float(med["final_error_cm"]),
      "median_first_spread_m2": float(med["first_spread_m2"]),
      "median_final_spread_m2": float(med["final_spread_m2"]),
      "median_collapsed": int(med["collapsed"]), "median_correct": int(med["correct"]),
      "n_collapsed_correct": int(runs["collapsed_correct"].sum())}
print({k: round(v, 3) for k, v in f4.items()})

# %% tags=["hide-input"]
check("P-F4/frac_collapsed_correct", f4["frac_collapsed_correct"])
record("P-F4", f4)

# %% [markdown]
# ## P-C1 · Success ratio after 3 camera movements
#
# Paper: "If we consider the estimation $a$ to be correct if the closest training point to
# $a$ is the same as the closest training point to the correct position $c$, then the success
# ratio in localization after 3 camera movements is over 95%." Three movements = four images.
#
# **Rule (stated before running).** Reproduced if the entropy policy's success ratio over 100
# runs per position is at least 0.95; partly if it is at least 0.75.

# %%
c1 = {f"success_{p}_10runs": float(v) for p, v in porta.success_after(df, 3).items()}
c1.update({f"success_{p}_many": float(v) for p, v in porta.success_after(df_big, 3).items()})
# a looser view: the estimate within one grid spacing (75 cm) of the truth
near = df_big[df_big["image"] == 4].assign(near=lambda d: d["error_cm"] < 75.0)
c1.update({f"within_75cm_{p}_many": float(v)
           for p, v in near.groupby("policy")["near"].mean().items()})
c1["variance_kept"] = var5
c1.update(bw)
c1["n_many"] = n_big
fig = pplot.plot_success(df_big)
pplot.save(fig, "P-C1_success")
plt.show()
print({k: round(v, 3) for k, v in c1.items()})

# %% [markdown]
# Most failures end in a cell next to the true one: the grid is only 0.75 m apart and the
# two rows differ mainly by the distance to the long walls, which 5 PCA features resolve
# poorly. Where does the gap to 95% come from? Quick diagnostics on the same seeds (entropy
# policy, 50 runs per position): the desk left unchanged; the snapped $O(UI^2)$ variant; and
# ten times the paper's 150 particles (with the snapped variant, which costs the same for any
# particle count, to keep the notebook fast). Finally the easiest case: the camera exactly on
# a training point, desk unchanged and no image noise (20 runs at each of two such poses).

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
c1.update({f"diag_{k.replace(' ', '_').replace(',', '')}": v for k, v in diag.items()})
distinct = df_big[(df_big["policy"] == "entropy") & (df_big["image"] == 1)]["n_distinct"]
c1["distinct_after_img1_median"] = float(distinct.median())

# %% [markdown]
# Reading these numbers: even in the easiest case (on a training point, nothing changed, no
# noise) 150 particles localise only part of the runs, while 1500 particles almost always do.
# The paper's 150 particles cover a 3-D configuration space (9 m² x 360 deg) very thinly, and
# because a pan adds no noise the filter can never create a particle closer to the truth than
# the ones drawn from $p(x_0)$: it resamples among the initial ones (after the first image a
# median of only a few dozen distinct states remain) and converges, often on the best of them
# in a neighbouring cell. Moving the desk items and leaving the grid lower the success
# further. The entropy criterion works on the belief it is given, but it cannot repair an
# impoverished particle set.

# %% [markdown]
# ## Merged particles on the same seeds
#
# Does the duplicate-particle effect matter for the results? (a) At every decision of the 100
# entropy runs per position above, we evaluate $H(u)$ both ways on the same particle set and
# compare the chosen pans. (b) We run the entropy policy with the merged variant on the same
# seeds and compare P-F3's error and P-C1's success ratio. The paper's Fig. 1 remains the
# method of every row of the reproduction table; these numbers appear as context.

# %%
choices = porta.merged_choices(cfg, n_big, root_seed=1, progress=True)
print(choices.groupby("image")[["n_distinct", "same_choice", "offset_range"]].mean()
      .round(2).to_string())
cfg_m = porta.PortaConfig(merge_duplicates=True)
df_m10 = porta.run_policies(cfg_m, n_paper, policies=("entropy",), progress=False)
df_mbig = porta.run_policies(cfg_m, n_big, policies=("entropy",), root_seed=1, progress=False)
cmp = pd.DataFrame({
    name: {**d[d["image"].isin([1, 2, 4, 8])].groupby("image")["error_cm"].mean()
           .rename(lambda i: f"error after {i} images (cm)").to_dict(),
           "success after 3 moves": float(porta.success_after(d, 3).iloc[0])}
    for name, d in (("Fig. 1 (paper)", df_big[df_big["policy"] == "entropy"]),
                    ("merged", df_mbig), ("random", df_big[df_big["policy"] == "random"]),
                    ("fixed", df_big[df_big["policy"] == "fixed"]))})
print(cmp.round(3).to_string())
e_lit, e_mrg = cmp.loc["error after 4 images (cm)", ["Fig. 1 (paper)", "merged"]]
print(f"after 4 images the merged variant is {'better' if e_mrg < e_lit else 'worse'} than "
      f"Fig. 1 by {abs(e_mrg - e_lit):.1f} cm on the same seeds")

# %%
merged = {"merged_same_choice": float(choices["same_choice"].mean()),
          "merged_decisions": len(choices),
          "merged_same_choice_first": float(choices[choices["image"] == 1]["same_choice"].mean())}
f3.update(merged, error_img4_cm_entropy_merged_many=float(
    df_mbig[df_mbig["image"] == 4]["error_cm"].mean()),
    error_img4_cm_entropy_merged_10runs=float(df_m10[df_m10["image"] == 4]["error_cm"].mean()))
c1.update(success_entropy_merged_many=float(porta.success_after(df_mbig, 3).iloc[0]),
          success_entropy_merged_10runs=float(porta.success_after(df_m10, 3).iloc[0]))
print({k: round(v, 3) for k, v in {**merged, **{k: f3[k] for k in f3 if "merged" in k},
                                   **{k: c1[k] for k in c1 if "merged" in k}}.items()})

# %% [markdown]
# Why the two variants disagree so often: with a few dozen distinct states among 150
# particles (and a handful after the second image), the $\log k$ terms of the copies are as
# large as the differences between the actions' entropies (the offset range above, in nats),
# so the copies rather than the distinct hypotheses decide the choice. Whether merging helps
# is read off the table: the merged variant picks the pan most informative about the few
# hypotheses left, which cannot bring back a truth that is not among them.

# %% [markdown]
# **Checks.** Every number of the summary below and every value a rule of the reproduction
# table reads is checked against `data/reference/P.json`. Values averaged over runs are
# checked with `check_spread`: the per-run values (one per run and test position; for the
# merged choices, one per decision) give the statistic, its bootstrap standard error, and the
# tolerance of 3 standard errors (for a rate at least one run), derived once from these runs
# and stored with the entry; the check also fails if the spread itself changes by more than a
# factor of 2. Deterministic quantities (the PCA, P-F2's ratios, the equality of the fast and
# literal $H(u)$) are checked exactly.

# %% tags=["hide-input"]
def _at(d, policy, image, column):
    """One value per run (test position, trial) of ``policy`` after ``image`` images."""
    sel = d[(d["policy"] == policy) & (d["image"] == image)].sort_values(["test", "trial"])
    return sel[column].to_numpy(float)


per_run = {"P-F3/merged_same_choice": choices["same_choice"].to_numpy(float),
           "P-F4/frac_collapsed_correct": runs["collapsed_correct"].to_numpy(float),
           "P-F4/frac_collapsed": runs["collapsed"].to_numpy(float),
           "P-C1/within_75cm_entropy_many": (_at(df_big, "entropy", 4, "error_cm") < 75.0)
           .astype(float),
           "P-F3/entropy_minus_random_img4_cm_many": _at(df_big, "entropy", 4, "error_cm")
           - _at(df_big, "random", 4, "error_cm")}
for tag, d in (("10runs", df), ("many", df_big)):
    # the first image is the same for every policy on a seed: one value per run
    per_run[f"P-F3/error_img1_cm_{tag}"] = _at(d, "entropy", 1, "error_cm")
    for pol in ("entropy", "random", "fixed"):
        per_run[f"P-F3/error_img4_cm_{pol}_{tag}"] = _at(d, pol, 4, "error_cm")
        per_run[f"P-C1/success_{pol}_{tag}"] = _at(d, pol, 4, "success")
recorded = {"P-F3": f3, "P-F4": f4, "P-C1": c1}
for key, values in per_run.items():
    stat = check_spread(key, values)
    item, name = key.split("/")
    if name in recorded[item] and not np.isclose(stat, recorded[item][name], rtol=0, atol=1e-9):
        raise RuntimeError(f"{key}: per-run values give {stat}, recorded {recorded[item][name]}")
print(f"{len(per_run)} values checked against their spread over the runs")
record("P-F3", f3)
record("P-C1", c1)

# %% [markdown]
# ## P-C2 · The cost of evaluating all actions
#
# Paper: "The cost of this algorithm is $O(U I^2 J)$ with $U$ the number of actions
# considered, $I$ the number of particles, and $J$ the number of nearest neighbors ... we can
# replace the point $x_t^i(u)$ by its closest point in the training set ($x'$). In this way,
# equation 5 can be fully pre-computed and the cost reduces to $O(UI^2)$", and "the entropy
# evaluation for all actions takes less than 0.2 seconds in a Pentium IV at 1.8GHz" (22
# actions, 150 particles). The time bound compares 2003 hardware and the paper's code with
# ours; we report it as context only. The algorithmic claim carries over, and we measure it:
# in one run, the cost of the literal Fig. 1 at three particle counts and four neighbour
# counts, and the log-log slope of each sweep. The literal algorithm is timed with the $J$ terms
# of eq. (5) evaluated one by one (`entropy_fig1_literal(..., scalar=True)`), so that its run
# time counts its steps; the problem is the worst case of the bound, every shifted particle
# proposing its own view ($|Y_u| = I$); the clock is the thread's own CPU time, robust to
# other load on the machine. The snapped variant looks eq. (5) up in the precomputed table.
#
# **Rule (stated before running).** Reproduced if the literal algorithm's growth exponents are
# within 0.25 of 2 (in $I$) and of 1 (in $J$), the snapped variant's exponent in $J$ is within
# 0.25 of 0, and the fast evaluations equal the literal one (to 1e-9, the same chosen
# action); partly if the three exponents are within 0.5. Timings depend on the machine: they
# are recorded, not checked; the checks use the exponents.

# %%
growth = bench_entropy.growth()
rows = bench_entropy.cost_rows()
print(bench_table(rows + bench_entropy.growth_rows(growth)))
fig = pplot.plot_bench(rows, growth)
pplot.save(fig, "P-C2_timing")
plt.show()
c2 = {"literal_s": rows[0].seconds, "exact_150_ms": rows[1].seconds * 1e3,
      "snapped_150_ms": rows[2].seconds * 1e3, "snapped_5000_ms": rows[3].seconds * 1e3,
      "exact_5000_ms": rows[4].seconds * 1e3, "fast_equals_literal": float(fig1_same),
      **{k: v for k, v in growth.items() if k.startswith(("exponent", "sizes", "J_", "I_"))}}
print({k: (round(v, 3) if isinstance(v, float) else v) for k, v in c2.items()})

# %% [markdown]
# Besides the $U |Y_u| I J$ terms the literal algorithm does $O(U I)$ work to find the
# closest training points and a fixed amount per $(y, i)$ pair; these lower-order terms still
# count at such small sizes and pull the measured exponents a little below 2 and 1. The
# snapped variant's inner step is a table lookup, so its growth in $I$ is flatter than $I^2$
# at these sizes (the closest-point search dominates), and $J$ does not enter it at all.

# %% [markdown]
# ## P-C2 · The exact H(u) against its arithmetic limit
#
# Our targets for the exact $H(u)$ of all 22 pans (not the paper's) are 1 ms with 150 particles
# and 50 ms with 5000. The experiments evaluate it with a compiled kernel
# (`repro/active/kernel.py`, called through `entropy_fast`; equal to the literal Fig. 1 to
# 1e-9 with the same chosen action in the property tests, and in the cells above). It does the
# terms of Fig. 1 exactly, rearranged in two ways that change no number beyond rounding:
#
# * **identical particles share their logarithms.** Particles with the same state have the
#   same $G_{u,y,i} = \sum_j \lambda_j(y)\,\phi(x^i(u) \mid x_j(y))$ for every $(u, y)$, so with
#   $W_q$ the summed weight of the copies of state $q$ and $T_q = \sum \pi^i \log \pi^i$ over
#   them, $\sum_{i \in q} g \log(g/p) = G (W_q \log G + T_q) - \log p\, W_q G$: one logarithm per
#   distinct state, and the same $H$ as Fig. 1 (merging the copies into one particle, as
#   `entropy_merged` does, would change it);
# * **the product grid factorises $\phi$**: $G_{u,y,q} = \sum_{m \in M_y}
#   b(\theta_q + s_u - \theta_m)\,V_{y,m,q}$ with $M_y$ the distinct orientations among the
#   $J$ neighbours of $y$ and $V$ their position factors weighted by $\lambda$.
#
# With $R = \sum_u |Y_u|$ pairs $(u, y)$ and $Q$ distinct states, one evaluation needs $R Q$
# logarithms (each with the two sums over the states it enters), $\sum_{(u,y)} |M_y|\, Q$
# multiply-adds for $G$ and $J Q$ per view for $V$, and $(P + K) Q$ exponentials for the
# factor tables. `operation_counts` counts them exactly (its unit test checks the count against
# the logarithms the literal loop takes and a brute-force count of the rest). `throughput`
# measures, in this process and just before the kernel, the seconds per operation with
# compiled microkernels that do nothing else: the kernel's own vectorised logarithm (no
# division, no table; error below $10^{-15} \max(1, |\log x|)$) with its two sums, its
# exponential, and a multiply-add with the operands in registers (the peak rate) or with its
# two loads from the first-level cache (the rate of the passes over $G$). The counts times
# these rates are the **arithmetic limit**: the time of the same arithmetic at the best vector
# throughput this machine gives it. (This virtual machine exposes no hardware counters, so
# `perf stat` cannot count instructions here; the microkernels are thread CPU time, which
# other processes do not inflate, but a core shared with another virtual machine still does.)
# The particles are uniform over the configuration space, every one a distinct state (the
# worst case). Times depend on the machine: printed and plotted, not checked; the counts are
# deterministic and checked exactly.

# %%
lim = bench_entropy.limit_curve()
tab = pd.DataFrame([{k: o[k] for k in ("states", "rows", "logs", "fma", "exps")}
                    for o in lim["ops"]], index=pd.Index(lim["sizes"], name="particles"))
tab["limit ms"] = np.array(lim["limit_s"]) * 1e3
tab["limit with loads ms"] = np.array(lim["limit_loads_s"]) * 1e3
tab["kernel ms"] = np.array(lim["kernel_s"]) * 1e3
tab["kernel / limit"] = tab["kernel ms"] / tab["limit ms"]
tab["2 threads ms (wall)"] = np.array(lim["kernel_threads_s"]) * 1e3
print("seconds per operation (ns): " + ", ".join(f"{k} {v * 1e9:.3f}"
                                                 for k, v in lim["per_op"].items()))
print(tab.round(2).to_string())
fig, ax = plt.subplots(figsize=(6, 3.4))
ax.loglog(tab.index, tab["kernel ms"], "o-", label="compiled kernel, one thread (CPU)")
ax.loglog(tab.index, tab["2 threads ms (wall)"], "^-", label="compiled kernel, two threads (wall)")
ax.loglog(tab.index, tab["limit ms"], "s--", label="arithmetic limit, one core")
ax.loglog(tab.index, tab["limit with loads ms"], "s:", label="limit with the loads of G")
for n, t in bench_entropy.TARGETS.items():
    ax.plot(n, t * 1e3, "r*", ms=10, label="target" if n == min(bench_entropy.TARGETS) else None)
ax.set_xlabel("particles I (22 pans, 352 training images, J = 10)")
ax.set_ylabel("ms per evaluation")
ax.legend(fontsize=7)
pplot.save(fig, "P-C2_arithmetic_limit")
plt.show()
for n, t in bench_entropy.TARGETS.items():
    r = tab.loc[n]
    best = min(r["kernel ms"], r["2 threads ms (wall)"])
    print(f"{n} particles: limit {r['limit ms']:.2f} ms on one core ({r['limit with loads ms']:.2f}"
          f" ms with the loads of G); kernel {r['kernel ms']:.2f} ms on one thread "
          f"({r['kernel / limit']:.1f} x the limit), {r['2 threads ms (wall)']:.2f} ms on two: "
          f"the {t * 1e3:.0f} ms target is {'met' if best <= t * 1e3 else 'not met'}")
c2.update({f"{k}_{n}_ms": float(tab.loc[n, col]) for n in bench_entropy.TARGETS
           for k, col in (("kernel", "kernel ms"), ("limit", "limit ms"),
                          ("kernel_threads", "2 threads ms (wall)"))})

# %% [markdown]
# What the kernel needs beyond the limit is work the count leaves out: at 150 particles the
# per-row and per-view set-up (the lists of $(u, y)$, building $V$, the sums of each row) and
# the glue around the arithmetic (grouping, snapping, $p(y \mid u)$); at 5000 the passes over
# $G$, whose two loads per multiply-add make them run at the rate "with loads", not at the
# register rate. Both cores are used when there is more than one block of 512 states; the
# partial sums are added in a fixed order, so the result does not depend on the number of
# threads. On the beliefs the filter actually holds, most particles are copies (the auxiliary
# filter resamples and a pan adds no noise), so the kernel evaluates far fewer distinct states
# than particles:

# %%
n_states = len(np.unique(x1, axis=0))
t_np = bench_entropy.measure(
    lambda: bench_entropy.entropy_vectorised(app.entropy, x1, w1, shifts),
    lambda: entropy_fast(app.entropy, x1, w1, shifts), rounds=3)
print(f"the belief after the first image: {len(x1)} particles, {n_states} distinct states; "
      f"numpy {t_np[0].cpu * 1e3:.2f} ms, compiled kernel {t_np[1].cpu * 1e3:.3f} ms per "
      f"evaluation of the 22 pans (CPU time)")

# %% tags=["hide-input"]
for n, ops in zip(lim["sizes"], lim["ops"], strict=True):
    if n in bench_entropy.TARGETS:
        check(f"P-C2/logs_{n}", ops["logs"])
        check(f"P-C2/fma_{n}", ops["fma"])
check("P-C2/fast_equals_literal", c2["fast_equals_literal"])
check("P-C2/exponent_I_literal", c2["exponent_I_literal"])
check("P-C2/exponent_J_literal", c2["exponent_J_literal"])
check("P-C2/exponent_J_snapped", c2["exponent_J_snapped"])
record("P-C2", c2)
# %% [markdown]
# ## Reproduction table
#
# The rules, as stated in each section above and stored once in `data/reference/P.json`
# (`"_claims"`), before the results:
#
# * **P-F2**: the paper's comparison, test vs closest training image: reproduced if the desk
#   view's difference is >= 1.2 x the median of the other views; partly if only the moved items
#   alone (same pose) reach 1.2.
# * **P-F3**: reproduced if the mean error after 4 images (entropy, 100 runs per position) is
#   below half the first-image error and below both baselines; partly if below the
#   first-image error.
# * **P-F4**: reproduced if >= 50% of the runs collapse (spread <= 0.02 m²) onto the correct
#   hypothesis; partly if >= 50% collapse onto one hypothesis.
# * **P-C1**: reproduced if the success ratio after 3 moves is >= 0.95; partly if >= 0.75.
# * **P-C2**: reproduced if the literal Fig. 1 grows with exponents within 0.25 of 2 in $I$
#   and 1 in $J$, the snapped variant within 0.25 of 0 in $J$, and the fast evaluations equal
#   the literal one; partly if the exponents are within 0.5. The 0.2 s bound is context.
#
# The rows are rendered from these rules and the results recorded above
# (`repro.claims.write_claims`), never typed.

# %%
rules = load_rules("P")
pd.DataFrame({i: {"reproduced": r["reproduced"], "partly": r["partly"]}
              for i, r in rules.items()}).T

# %% tags=["hide-input"]
write_claims("P")

# %% [markdown]
# ## Summary

# %% tags=["hide-input"]
# NBVAL_CHECK_OUTPUT
summary = pd.DataFrame({
    "value": {
        "variance kept, 5 features": round(var5, 3),
        "P-F2 desk/other ratio, test vs training": round(f2["train_ratio"], 2),
        "P-F2 desk/other ratio, moved items alone": round(f2["same_pose_ratio"], 2),
        "P-F3 error img1 (cm), 10 runs": round(f3["error_img1_cm_10runs"], 1),
        "P-F3 error img4 entropy (cm), 10 runs": round(f3["error_img4_cm_entropy_10runs"], 1),
        "P-F3 error img4 random (cm), 10 runs": round(f3["error_img4_cm_random_10runs"], 1),
        "P-F3 error img4 fixed (cm), 10 runs": round(f3["error_img4_cm_fixed_10runs"], 1),
        "P-F4 runs collapsed on the correct cell": round(f4["frac_collapsed_correct"], 3),
        "P-C1 success entropy, 10 runs": round(c1["success_entropy_10runs"], 3),
        "P-C1 success random, 10 runs": round(c1["success_random_10runs"], 3),
        "P-C1 success fixed, 10 runs": round(c1["success_fixed_10runs"], 3),
        "merged H(u): same choice as Fig. 1": round(f3["merged_same_choice"], 3),
        "P-C2 fast == literal Fig. 1": bool(fig1_same),
    }})
print(summary.to_string())
