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
# | P-F3 | position error vs number of images, entropy vs random / fixed pans, two test poses |
# | P-F4 | particles: several hypotheses, then one (how often, and the median run) |
# | P-C1 | success ratio after 3 camera movements (paper: > 95%) |
# | P-C2 | cost of evaluating the actions: $O(UI^2J)$, snapped $O(UI^2)$ (and the paper's 0.2 s) |
#
# Along the way: the particle filter the paper cites, built on the sensor model of its eq. 5,
# against the filter this notebook used before; what is left of the gap to the paper, charged
# to named causes by one experiment each; and Fig. 1's $H(u)$, which depends on how many
# *copies* of a particle the set holds, not only on the belief.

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

from repro import registry
from repro.active.entropy import (
    duplication_change,
    entropy_fast,
    entropy_fig1_literal,
    entropy_merged,
    entropy_snapped_fast,
    merge_identical,
    select_action,
    split_particle,
)
from repro.bench import table as bench_table
from repro.benchmarks import entropy as bench_entropy
from repro.claims import load_rules, write_claims  # rows from rules + results, via update_claims
from repro.experiments import porta
from repro.experiments.porta import guards
from repro.experiments.porta.items import ABLATIONS, MAIN_ROOT, main_runs
from repro.plotting import porta as pplot
from repro.prose import say
from repro.reference import check, check_spread, record, record_control
from repro.runner import scaled

plt.rcParams["figure.dpi"] = 80
n_big = scaled(100)  # runs per test position and policy of the main sweep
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
# p(x_t \mid u_t, x^i_{t-1})$ (eq. 3). Pitt and Shephard's auxiliary filter [11] resamples the
# particles with first-stage weights $\pi^i\, p(y_t \mid x^i_{t-1})$ before moving them, then
# corrects with second-stage weights. Two ways to move them (`repro/estimation/particle.py`):
# from the action model (a pan adds no error, so a particle is only *shifted*, and the
# particles stay copies of the ones drawn from $p(x_0)$), or *fully adapted*, from the sensor
# model itself, which eq. 5 below makes possible (see the reconstruction of the filter).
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
#   read as a mixture of Gaussians in $x$ (both filters).
# * *Runs.* 100 runs at each of the two test positions for every policy and filter (the paper
#   averages ten; the table's numbers are these 100).
# * *Images.* 64 x 48 grey (luma), camera 1.0 m above the floor, 90 deg field of view;
#   Gaussian pixel noise (std 3 grey levels) on test images, none on training images.
# * *Test poses.* Two poses about 23 cm from the nearest training point, robot heading 0.06 and
#   -0.08 rad off the training heading; the first image looks toward the desk.

# %% [markdown]
# **Reconstruction: the particle filter, as cited.** The paper says only "we use a particle
# filter [11] ... In [11] you can find details of how to perform this step in the auxiliary
# particle filter", and that Vlassis et al. [13] compute the sensor model from the $J$ training
# points closest to the image (eq. 5). The text of [13] ("Auxiliary particle filter robot
# localization from high-dimensional sensor observations", ICRA 2002) is not available to us;
# its title says it builds Pitt and Shephard's auxiliary filter on exactly this sensor model.
# What we assume, and why:
#
# * *Eq. 5 is a mixture in the pose.* $\phi$ is a normalised Gaussian density in $x$ and the
#   $\lambda_j$ sum to one, so $p(y \mid x)$ read as a function of $x$ is a Gaussian mixture
#   over the $J$ neighbours' poses (it integrates to one; tested). A filter can therefore
#   *propose* particles from it, which is what a sensor model built from training points
#   invites, and what [13] is about (we recall that its abstract speaks of a fully adapted
#   filter; we could not check this).
# * *Fully adapted auxiliary filter* (Pitt and Shephard 1999, their sec. 3.2): when the sensor
#   model is a Gaussian mixture and the action model Gaussian, $p(y_t \mid x_{t-1}^i)$ and
#   $p(x_t \mid x_{t-1}^i, y_t)$ are known in closed form. First-stage weights
#   $\pi^i \sum_j \lambda_j N(x_j; \mu^i, S + Q)$; each new particle is drawn from one
#   component, $N(m_{ij}, P)$ with $P = (S^{-1} + Q^{-1})^{-1}$ and
#   $m_{ij} = P (S^{-1} x_j + Q^{-1} \mu^i)$; second-stage weights all equal
#   (`AuxiliaryParticleFilter.step_adapted`, tested against exact Bayes on a grid).
# * *The pans stay noise-free* ("pan-and-tilt movements do not add error", sec. IV-B): $Q = 0$,
#   so after the first image a particle keeps its parent's pose, as before. The difference is
#   the first image: the prior $p(x_0)$ is uniform (sec. V), so the fully adapted proposal
#   is the posterior $p(x_1 \mid y_1) \propto p(y_1 \mid x_1)$ itself, the mixture of eq. 5
#   (truncated to the configuration space). The particles start at the hypotheses the first
#   image points to, instead of at 150 uniform draws of which a few survive.
# * *Default.* This filter, `proposal="sensor"`, is the default of every row, chosen from
#   what the cited method does and committed before its first run. The filter used before
#   (issue 22: particles from the action model, i.e. resampled copies of the uniform draws;
#   `proposal="action"`) runs beside it on the same seeds as a deciding experiment, and its
#   numbers are in the rows.
# * *Deciding experiments for what remains* (issue 22), each one change, with the better of
#   the two filters (by P-C1's success ratio), the entropy policy and half the main sweep's
#   runs: as many PCA features as keep 70% of the variance (the paper's; our 5 keep less); the
#   room with its repeated posters, windows and bookshelf made distinct (`room="distinct"`);
#   the test poses moved onto their closest training points (no offset); a noisy pan assumed
#   by the filter (each new particle then moves off its parent; widths: $\phi$'s times
#   Silverman's factor $(4/5)^{1/7} I^{-1/7}$, a regularised filter's kernel for clusters of
#   $\phi$'s size); and our three departures (features, room, offset) undone at once, which
#   decides the cause: ours if that reaches the paper's 95%, the paper's if it stays below
#   75%, undecided between.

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

fig, axes = plt.subplots(1, 2, figsize=(7.5, 2.6))
for ax, w, title in zip(axes, (train_world, test_world), ("training", "testing (desk changed)"),
                        strict=True):
    pplot.draw_world(ax=ax, world=w, people=False)
    ax.scatter(grid["positions"][:, 0], grid["positions"][:, 1], marker="+", color="0.3",
               label="training points")
    for k, t in enumerate(tests):
        ax.plot(*t[:2], "r*", ms=9, label="test poses" if k == 0 else None)
    ax.set_title(title, fontsize=10)
axes[0].legend(fontsize=8, loc="upper right")
fig.tight_layout()
pplot.save(fig, "P-world_room")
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
bw = porta.bandwidths(cfg)
print(f"h = median nearest-neighbour distance {bw['bandwidth_h']:.4f} (root of the median "
      f"squared distance: {bw['bandwidth_h_before_fix']:.4f})")
fig = pplot.plot_variance_and_eigenimages(app.pca, imgs.shape[1:])
pplot.save(fig, "P-model_pca")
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
# The paper does not say how far its test position is from the closest training point. We
# therefore sweep the offset: the test pose slides along the line from its training point (0
# cm) through ours and beyond (30 cm), position and heading together.
#
# **Rule (stated before running; the partly part changed with issue 22, before its run).**
# Reproduced if the desk view differs from its closest training image by at least 1.2 times
# the median of the other views at our test pose; partly if it does at an off-grid offset of
# the sweep (at least 5 cm); otherwise not reproduced. Negative control: the desk left
# unchanged between training and testing, where nothing should make the desk view stand out.

# %%
c0 = porta.PortaConfig(test_index=0)
robot0 = tests[0]
f2d = porta.desk_view_differences(c0)
k_desk = f2d["k_desk"]
test0 = porta.test_images(c0)
n_close = int(f2d["closest"][k_desk])
f2 = registry.compute("P-F2")
record("P-F2", f2)  # checked with the others below
record_control("P-F2", registry.compute_control("P-F2"))
fig = pplot.plot_test_vs_training(
    test0[k_desk], imgs[n_close], diffs={"pans_deg": np.rad2deg(pans), **f2d},
    test_title=f"test pose ({robot0[0]:.2f}, {robot0[1]:.2f}), pan {np.rad2deg(pans[k_desk]):.0f}°",
    train_title=f"closest training point ({poses[n_close, 0]:.3f}, {poses[n_close, 1]:.2f})")
pplot.save(fig, "P-F2_test_vs_training")
plt.show()
print({k: (round(v, 2) if isinstance(v, float) else v) for k, v in f2.items()
       if not k.startswith("sweep")})

# %% [markdown]
# The blue bars are what the robot sees. The viewpoint change from the training point alters
# every view (walls, posters and floor tiles shift in the image); the orange bars are what the
# moved desk items alone change. How far may the test pose be from its training point before
# the viewpoint change hides the moved items?

# %%
fig = pplot.plot_offset_sweep(f2["sweep_offsets_cm"], f2["sweep_ratio"], f2["threshold_ratio"],
                              f2["offset_test_cm"], f2["crossing_offset_cm"])
pplot.save(fig, "P-F2_offset_sweep")
plt.show()

# %% tags=["remove-input"]
say("At our test pose, {offset_test_cm:.0f} cm from its training point, the desk view differs "
    "from its closest training image by {to_train_desk:.1f} grey levels against a median of "
    "{to_train_other_median:.1f} for the other views (ratio {train_ratio:.2f}). The moved items "
    "alone make the desk view stand out (ratio {same_pose_ratio:.2f} at the same pose), but "
    "the viewpoint change of the offset hides them: the ratio falls below {threshold_ratio} at "
    "an offset of {crossing_offset_cm:.1f} cm. A random point of a 0.75 m grid lies about 29 "
    "cm from its nearest grid point{', so in our renders the desk view stands out only for test "
    "positions unusually close to a training point; the paper gives no offset, and its real "
    "images may change less with a small viewpoint change than our renders' if "
    "crossing_offset_cm < offset_test_cm else '; our test pose is within that distance'}.",
    "P-F2")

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
# several hypotheses. We take the belief of the action-model filter (copies of the uniform
# draws: a few dozen distinct states, which the duplicate section below needs). Below: $H(u)$
# for the 22 candidate pans, the literal Fig. 1 loop and the vectorised version side by side.

# %%
x1, w1, shifts = porta.first_belief(porta.PortaConfig(proposal="action"), seed=0)
h_lit = entropy_fig1_literal(app.entropy, x1, w1, shifts)
h_fast = entropy_fast(app.entropy, x1, w1, shifts)
h_snap = entropy_snapped_fast(app.entropy, x1, w1, shifts)
print(f"max |fast - literal| = {np.max(np.abs(h_fast - h_lit)):.2e}")
print(f"chosen pan: exact {np.rad2deg(pans[select_action(h_fast)]):.0f} deg, "
      f"snapped {np.rad2deg(pans[select_action(h_snap)]):.0f} deg")
fig = pplot.plot_entropies(np.rad2deg(pans), h_fast, select_action(h_fast), k_desk)
pplot.save(fig, "P-model_entropies")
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
eq = porta.fast_literal_equality(cfg)
print(pd.DataFrame(eq).T.to_string())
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
pplot.save(fig, "P-model_duplicates")
plt.show()
check("P-F3/duplication_formula_error", dup_error)

# %% [markdown]
# ## P-F3 · Position error vs number of images
#
# Paper, Fig. 3: average and standard deviation of $\lVert c - a \rVert$ (cm) over ten runs at
# each of two test positions, $a$ the weighted mean of the particles, and "the entropy-based
# action selection allows a fast reduction of the localization error as the head is moved and
# new images are processed". We run 100 runs per position, add the random and fixed pan
# baselines on the same seeds, and run both filters. Each run processes up to 8 images (the
# first at the initial pan toward the desk, then 7 pan moves) unless the trigger stops it
# earlier. The error is skewed (many runs near 0, some a cell or more off), so we show the
# median and the middle half of the runs.
#
# **Rule (stated with issue 22, before its run; see the note in the table).** The paper's
# shape: the median error after each image at most 2 cm above the one before (images 1-8),
# and after 4 images at most half the first-image median. Reproduced if the shape holds and
# the entropy policy beats random pans after 4 images (mean paired difference on the same
# seeds below 0 by 2 standard errors); partly if the shape holds and the mean difference is
# negative. Negative control: the random policy in the entropy policy's place.

# %%
f3 = registry.compute("P-F3", cfg, n_big)  # every P-F3 number below; the sweeps are kept
record("P-F3", f3)  # checked with the others below
record_control("P-F3", registry.compute_control("P-F3", cfg, n_big))
df = main_runs(cfg, n_big)  # the default filter (proposing from eq. 5), every policy
df_other = main_runs(cfg, n_big, "action")  # the filter used before
curves = {name: d.groupby(["policy", "image"])["error_cm"].median().unstack()
          for name, d in (("sensor", df), ("action", df_other))}
print(pd.concat(curves, names=["filter"]).round(1).to_string())

# %%
fig = pplot.plot_median_curves({"sensor": df, "action": df_other})
pplot.save(fig, "P-F3_error")
plt.show()

# %% tags=["remove-input"]
say("With the default filter the entropy policy's median error is {median_img1_cm:.0f} cm after "
    "the first image, {median_img2_cm:.0f} after two, {median_img4_cm:.0f} after four and "
    "{median_img8_cm:.0f} after eight; after four images it is {minus_random_img4_cm:+.1f} ± "
    "{minus_random_img4_se:.1f} cm from random pans on the same seeds. The filter used before "
    "(particles from the action model) goes from {median_img1_cm_other:.0f} cm to "
    "{median_img4_cm_other:.0f} after four images and {median_img8_cm_other:.0f} after eight "
    "({minus_random_img4_cm_other:+.1f} ± {minus_random_img4_se_other:.1f} cm from random). "
    "{'The error is lowest after two images and rises again: later views of our aliased "
    "room, seen from 23 cm off the grid, pull some runs to a wrong cell. ' "
    "if median_img3_cm > median_img2_cm + 2 else ''}"
    "With our departures undone (70% of the variance, distinct repeated items, test poses on "
    "their training points) the median error is {median_img1_cm_ablated:.0f}, "
    "{median_img2_cm_ablated:.0f}, {median_img4_cm_ablated:.0f} and {median_img8_cm_ablated:.0f} "
    "cm after 1, 2, 4 and 8 images, {minus_random_img4_cm_ablated:+.1f} ± "
    "{minus_random_img4_se_ablated:.1f} cm from random.", "P-F3")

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
#   the truth (the success criterion of P-C1); **near**: the estimate within 75 cm (one grid
#   spacing) of the truth.
#
# **Rule (stated before running; the partly part changed with issue 22, before its run).**
# Reproduced if at least 50% of the runs collapse onto the correct hypothesis (the paper calls
# its run typical); partly if at least 50% collapse onto a hypothesis near the truth.
# Negative control: a camera that sees the other test position's views, where the particles
# collapse too, but elsewhere. We show the median run by final error and, beside it, the
# median of the runs that do *not* end collapsed on the correct hypothesis.

# %%
f4 = registry.compute("P-F4", cfg, n_big)
record("P-F4", f4)
record_control("P-F4", registry.compute_control("P-F4", cfg, n_big))
runs = porta.final_states(df[df["policy"] == "entropy"], cfg.trigger_var)
med = porta.median_run(runs)
med_fail = porta.median_run(runs[~runs["collapsed_correct"]])
fig = pplot.plot_particles(test_world, porta.run_snapshots(cfg, med, "median run")
                          + porta.run_snapshots(cfg, med_fail, "median of the others"),
                          grid["positions"], ncols=2)
pplot.save(fig, "P-F4_particles")
plt.show()
print({k: round(v, 3) for k, v in f4.items()})

# %% tags=["remove-input"]
say("With the default filter {frac_collapsed_correct:.0%} of the {n_runs} entropy runs end "
    "collapsed onto the correct cell and {frac_collapsed_near:.0%} onto a hypothesis within "
    "75 cm of the truth ({frac_collapsed:.0%} onto some hypothesis); with the filter used before "
    "{frac_collapsed_correct_other:.0%} and {frac_collapsed_near_other:.0%}. The default filter "
    "draws its particles around the training points with phi's width (0.375 m) and a pan never "
    "moves them, so its particle cloud rarely shrinks to the 0.02 m² spread that counts as "
    "collapsed, even where it ends on the right cell: with our departures undone "
    "{frac_correct_ablated:.0%} of the runs end on the correct cell, {frac_collapsed_ablated:.0%} "
    "collapsed.", "P-F4")

# %% [markdown]
# ### The particles as the camera pans
#
# The median run of the default filter, image by image: after the first image the particles
# sit at the poses of the training images that look like it; each new view re-weights them
# and the resampling keeps the ones that agree with every view so far.

# %%
ep_med = porta.run_episode(porta.PortaConfig(test_index=int(med["test"])), int(med["seed"]),
                           keep_particles=True)
gif = pplot.animate_particles(test_world, ep_med, tests[int(med["test"])], grid["positions"],
                              "P-F4_particles_pan", title="median run, ")
print(f"wrote {gif.name} ({gif.stat().st_size / 1e3:.0f} kB)")

# %% [markdown]
# ![particles of the median run as the camera pans](../figures/P-F4_particles_pan.gif)

# %% [markdown]
# ## P-C1 · Success ratio after 3 camera movements
#
# Paper: "If we consider the estimation $a$ to be correct if the closest training point to
# $a$ is the same as the closest training point to the correct position $c$, then the success
# ratio in localization after 3 camera movements is over 95%." Three movements = four images.
#
# **Rule (stated before running).** Reproduced if the entropy policy's success ratio over 100
# runs per position is at least 0.95; partly if it is at least 0.75. Negative control: a
# static camera (the first view again for every image), which needs no action selection.
# The deciding experiments of the reconstruction of the filter (one change each) give the
# cause if it fails.

# %%
c1 = registry.compute("P-C1", cfg, n_big)
record("P-C1", c1)
c1_static = registry.compute_control("P-C1", cfg, n_big)  # the negative control
record_control("P-C1", c1_static)
bars = {f"{pol}, {'default filter' if name == 'sensor' else 'filter before'}":
        c1[f"success_{pol}_{'many' if name == 'sensor' else 'other'}"]
        for name in ("sensor", "action") for pol in ("entropy", "random", "fixed")}
labels = {"features": "70% variance (more PCA features)", "room": "repeated items distinct",
          "offset": "test poses on training points", "pans": "noisy pans assumed",
          "all": "our three departures undone"}
bars.update({f"ablation: {labels[a]}": c1[f"success_ablate_{a}"] for a in ABLATIONS})
fig = pplot.plot_success_bars(bars)
pplot.save(fig, "P-C1_success")
plt.show()
print({k: round(v, 3) for k, v in c1.items()})

# %% tags=["remove-input"]
say("After 3 camera movements the entropy policy localises {success_many:.0%} of the runs "
    "(random pans {success_random_many:.0%}, fixed {success_fixed_many:.0%}); the filter used "
    "before localises {success_other:.0%}. The ablations, each one change with the better "
    "filter: {q70} PCA features keeping 70% of the variance {success_ablate_features:.0%}, the "
    "repeated items made distinct {success_ablate_room:.0%}, the test poses on their training "
    "points {success_ablate_offset:.0%}, a noisy pan {success_ablate_pans:.0%}, and our three "
    "departures undone at once {success_ablate_all:.0%}.", "P-C1")

# %% tags=["remove-input"]
say("The negative control, a static camera that takes the first view (toward the desk) four "
    "times, localises {static:.0%} of the runs, {'more' if static > success_many else 'fewer'} "
    "than the entropy policy's {success_many:.0%}: {'in our room the views after the first "
    "mislead the filter more often than they help; undoing the offset alone lifts the success "
    "to ' if static > success_many else 'the pans add information; undoing the offset alone "
    "lifts the success to '}{success_ablate_offset:.0%}, and our three departures undone at "
    "once to {success_ablate_all:.0%}. The gap to the paper's 95% is therefore ours: a "
    "training set whose test poses sit near its points (or a sensor model that tolerates the "
    "viewpoint change) and a room less repetitive than ours.", "P-C1",
    {"static": c1_static["success_many"]})

# %% [markdown]
# ## Merged particles on the same seeds
#
# Does the duplicate-particle effect matter for the results? (a) At every decision of the 100
# entropy runs per position above, we evaluate $H(u)$ both ways on the same particle set and
# compare the chosen pans. (b) We run the entropy policy with the merged variant on the same
# seeds. The paper's Fig. 1 remains the method of every row of the reproduction table; these
# numbers appear as context.

# %%
choices = porta.merged_decisions(cfg, n_big, root_seed=MAIN_ROOT)
print(choices.groupby("image")[["n_distinct", "same_choice", "offset_range"]].mean()
      .round(2).to_string())

# %% tags=["remove-input"]
say("With identical particles merged, {merged_same_choice:.0%} of the entropy policy's "
    "choices stay the same; the median error after 4 images is {median_img4_cm_merged:.0f} cm "
    "(Fig. 1: {median_img4_cm:.0f} cm).", "P-F3")

# %% [markdown]
# Why the variants can disagree: after the second image the resampled particles are copies
# again, and the $\log k$ terms of the copies are as large as the differences between the
# actions' entropies (the offset range above, in nats), so the copies rather than the
# distinct hypotheses decide the choice.

# %% [markdown]
# **Checks.** Every number of the summary below and every value a rule of the reproduction
# table reads is checked against `data/reference/P.json` (`repro.experiments.porta.guards`
# lists them). Values over runs are checked with `check_spread`: the per-run values (one per
# run and test position; for the merged choices, one per decision) give the statistic, its
# bootstrap standard error, and the tolerance of 3 standard errors (for a rate at least one
# run), derived once from these runs and stored with the entry; the check also fails if the
# spread itself changes by more than a factor of 2. Deterministic quantities (the PCA, P-F2's
# noise-free ratios, counts, the seeded median run) are checked exactly.

# %% tags=["hide-input"]
recorded = {"P-F2": f2, "P-F3": f3, "P-F4": f4, "P-C1": c1}
spread = guards.spread_values(cfg, n_big)
for key, values in spread.items():
    stat = check_spread(key, values)
    item, name = key.split("/")
    if not np.isclose(stat, recorded[item][name], rtol=0, atol=1e-9):
        raise RuntimeError(f"{key}: per-run values give {stat}, recorded {recorded[item][name]}")
for key, value in {**guards.exact_values(recorded), **guards.standard_errors(recorded)}.items():
    check(key, value)
print(f"{len(spread)} values checked against their spread over the runs")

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
# Each of 9 rounds times every size once; the exponent is the median over the rounds of each
# round's slope. A slow phase of a shared machine that lasts longer than a round (under a
# second) scales all sizes of that round alike and leaves its slope alone; the slope through
# each size's fastest time instead mixes rounds taken at different speeds, and on this host
# moved between 1.59 and 2.13 in $I$ from one run to the next (see the row's note).
#
# **Rule (stated before running).** Reproduced if the literal algorithm's growth exponents are
# within 0.25 of 2 (in $I$) and of 1 (in $J$), the snapped variant's exponent in $J$ is within
# 0.25 of 0, and the fast evaluations equal the literal one (to 1e-9, the same chosen
# action); partly if the three exponents are within 0.5. Timings depend on the machine: they
# are recorded, not checked; the checks use the exponents.

# %%
m = porta.cost_measurements(cfg)  # one run of every measurement of P-C2
rows, growth = m["rows"], m["growth"]
print(bench_table(rows + bench_entropy.growth_rows(growth)))
fig = pplot.plot_bench(rows, growth)
pplot.save(fig, "P-C2_timing")
plt.show()
c2 = registry.compute("P-C2")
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
lim = m["limit"]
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

# %% [markdown]
# What the kernel needs beyond the limit is work the count leaves out: at 150 particles the
# per-row and per-view set-up (the lists of $(u, y)$, building $V$, the sums of each row) and
# the glue around the arithmetic (grouping, snapping, $p(y \mid u)$); at 5000 the passes over
# $G$, whose two loads per multiply-add make them run at the rate "with loads", not at the
# register rate. Both cores are used when there is more than one block of 512 states, and
# within one block when it is worth a hand-over (rows times states above
# `kernel.SPLIT_WORK`, as at 150 distinct states): its training images are then cut in two
# with about the same number of rows each. Every row is summed by one task in the same order,
# and the partial sums are added in a fixed order, so the result does not depend on the
# number of threads. On the beliefs the filter actually holds, most particles are copies
# (the auxiliary filter resamples and a pan adds no noise), so the kernel evaluates far fewer
# distinct states than particles:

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
# the timings the row quotes are context: wide bounds that catch a unit or wiring error only
for name in ("exponent_I_snapped", "literal_s", "exact_150_ms", "snapped_150_ms",
             "kernel_150_ms", "kernel_5000_ms", "limit_150_ms", "limit_5000_ms",
             "I_min", "I_max", "J_min", "J_max"):
    check(f"P-C2/{name}", c2[name])
record("P-C2", c2)
# the negative control: the snapped evaluation timed in the literal Fig. 1's place (the same
# measurement: only which evaluation the rule reads as Fig. 1 changes)
record_control("P-C2", registry.compute_control("P-C2"))
# %% [markdown]
# ## Reproduction table
#
# The rules, as stated in each section above and stored once in `data/reference/P.json`
# (`"_claims"`), before the results:
#
# * **P-F2**: the paper's comparison, test vs closest training image: reproduced if the desk
#   view's difference is >= 1.2 x the median of the other views at our test pose; partly if it
#   is at an off-grid offset of the sweep (>= 5 cm). Control: the desk unchanged.
# * **P-F3**: the paper's shape (the median error after each image at most 2 cm above the one
#   before, after 4 images at most half the first) and the entropy policy better than random
#   pans after 4 images (reproduced: by 2 standard errors; partly: on average). Control: the
#   random policy in the entropy policy's place.
# * **P-F4**: reproduced if >= 50% of the runs collapse (spread <= 0.02 m²) onto the correct
#   hypothesis; partly if >= 50% collapse onto one within 75 cm of the truth. Control: a camera
#   that sees the other test position's views.
# * **P-C1**: reproduced if the success ratio after 3 moves is >= 0.95; partly if >= 0.75.
#   Control: a static camera.
# * **P-C2**: reproduced if the literal Fig. 1 grows with exponents within 0.25 of 2 in $I$
#   and 1 in $J$, the snapped variant within 0.25 of 0 in $J$, and the fast evaluations equal
#   the literal one; partly if the exponents are within 0.5. The 0.2 s bound is context.
#
# A row that is partly or not reproduced names its cause, from the deciding experiments:
# *ours* when undoing our departures from the paper (features, room, offset) reaches the
# paper's claim, *paper* when the claim fails even then, *undecided* otherwise. The rows are
# rendered from these rules and the results recorded above (`repro.claims.write_claims`),
# never typed.

# %%
rules = load_rules("P")
pd.DataFrame({i: {"reproduced": r["reproduced"], "partly": r["partly"]}
              for i, r in rules.items()}).T

# %% tags=["hide-input"]
write_claims("P")

# %% [markdown]
# ## Exercises
#
# 1. **Give the pans noise.** Set `pan_sigma_xy=0.18, pan_sigma_deg=3.5` (the filter then
#    assumes each pan adds a little error, and draws every new particle from the sensor
#    mixture around its parent) and predict what happens to the number of distinct particle
#    states after the second image, and to P-C1's success ratio.
#
# <details><summary>Answer</summary>
#
# With $Q > 0$ every step of the fully adapted filter draws new poses (the product of the
# action noise around the parent and a component of eq. 5), so the particles stay distinct
# (`n_distinct` stays near 150 instead of collapsing to a few dozen copies). Whether the
# success ratio rises is the "noisy pans" ablation of P-C1: the table gives it. New particles
# can move toward the training points the later images point to, but the filter also forgets a
# little of the earlier images at every step.
#
# </details>
#
# 2. **Fewer particles.** Run `python -m repro item P-C1 --set n_particles=40 --seeds 20` and
#    predict which filter localises more runs (`success_many` against `success_other`).
#
# <details><summary>Answer</summary>
#
# Still the default filter: it draws its first particles from the mixture of the first image,
# so even 40 particles start at the hypotheses that image points to, whenever its neighbours
# include the truth's cell. The filter proposing from the action model keeps copies of its 40
# uniform draws, which rarely contain a pose near the truth in all three dimensions, and a
# pan never creates one; with 150 it was already little better, for the same reason.
#
# </details>
#
# 3. **The desk view.** In P-F2, change `test_offset_scale` to 0.5 (the test pose half-way to
#    its training point) and predict the ratio `train_ratio`.
#
# <details><summary>Answer</summary>
#
# Read it off the offset sweep of P-F2 at half our offset: the viewpoint change is smaller, but
# already enough to change every view about as much as the moved items change the desk view,
# so the ratio stays near 1. Only within a few centimetres of the training point does the desk
# view stand out as in the paper's Fig. 2.
#
# </details>

# %% tags=["hide-input"]
write_claims("P")

# %% [markdown]
# ## Summary
#
# The numbers below are the reproduction table's (100 runs per test position and policy, the
# default filter); the paper's Fig. 3 averages ten runs per position.

# %% tags=["hide-input"]
# NBVAL_CHECK_OUTPUT
summary = pd.DataFrame({
    "value": {
        "variance kept, 5 features": round(var5, 3),
        "P-F2 desk/other ratio at our test pose": round(f2["train_ratio"], 2),
        "P-F2 offset where the ratio falls below 1.2 (cm)": round(f2["crossing_offset_cm"], 1),
        "P-F3 median error after 1 image (cm)": round(f3["median_img1_cm"], 1),
        "P-F3 median error after 4 images (cm)": round(f3["median_img4_cm"], 1),
        "P-F3 entropy minus random after 4 images (cm)": round(f3["minus_random_img4_cm"], 1),
        "P-F4 runs collapsed on the correct cell": round(f4["frac_collapsed_correct"], 3),
        "P-C1 success, entropy": round(c1["success_many"], 3),
        "P-C1 success, random": round(c1["success_random_many"], 3),
        "P-C1 success, entropy, filter before": round(c1["success_other"], 3),
        "P-C1 success, our departures undone": round(c1["success_ablate_all"], 3),
        "P-C2 fast == literal Fig. 1": bool(fig1_same),
    }})
print(summary.to_string())
