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
# # 02 · Omnidirectional appearance-based localization (Kröse, Vlassis, Bunschoten 2002)
#
# *B. J. A. Kröse, N. Vlassis, R. Bunschoten: "Omnidirectional vision for appearance-based
# robot localization". In G. D. Hager, H. I. Christensen, H. Bunke, R. Klein (eds.), Sensor
# Based Intelligent Robots, LNCS 2238, pp. 39-50, Springer, 2002.*
#
# A robot with a **panoramic camera** does not build a geometric map. It keeps a set of
# panoramic images taken at known positions and models the images *as a function of the
# position*: an appearance model. An image has thousands of pixels, so it is first reduced to a
# few linear features, usually by **PCA**. PCA keeps what best *reconstructs* the images,
# which need not be what best tells *where* they were taken. The paper defines the
# **expected localization error** of the appearance model and derives a **supervised linear
# projection** that minimises it, then compares it with PCA on a real navigation problem.
#
# Our copy of the paper stops inside section 5.1, right where the risk is being defined: the
# risk's formula, the supervised projection and the experiments are missing. This notebook
# builds the surviving model (sections 2-4) from its equations, reconstructs the rest in
# marked **Reconstruction** cells, and tests the paper's claim in a simulated lab.
#
# | item | what |
# |---|---|
# | K-F1 | eigenimages of the panoramic training set and the variance kept against q |
# | K-F2 | expected localization error against q, PCA vs supervised, training (LOO) and test |
# | K-F3 | effect of the kernel width h on three kinds of held-out data, the best h for each q |
# | K-M1 | method check: closed-form risk against numerical integration, gradient, leave-one-out |
# | K-M2 | the model in use: grid Markov localization along a test run, PCA vs supervised |
# | K-C1 | the paper's claim: the supervised projection localizes better than PCA for the same q |

# %% tags=["hide-input"]
# %matplotlib inline
from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from threadpoolctl import threadpool_limits

from repro import registry
from repro.appearance.parzen import ParzenModel
from repro.appearance.risk import loo_risk
from repro.bench import table as bench_table
from repro.benchmarks import appearance as bench_appearance
from repro.claims import render_rows, write_claims  # rows from rules + results, via update_claims
from repro.experiments.krose import KroseConfig, analysis, records, scene, study
from repro.plotting import krose as kplot
from repro.plotting.common import save_animation, savefig
from repro.progress import progress
from repro.prose import say
from repro.reference import check, check_spread, record, record_control
from repro.runner import scaled, trial_seeds

plt.rcParams["figure.dpi"] = 80
threadpool_limits(1, user_api="blas")  # one core per notebook: small matrices, shared machine
N_SEEDS = scaled(8)  # test runs (people, odometry, compass and pixel noise differ per seed)
SEEDS = trial_seeds(N_SEEDS, records.ROOT_SEED)  # as python -m repro run krose --root-seed 11
cfg = KroseConfig()
cfg

# %% [markdown]
# ## The method
#
# **Markov localization** (sec. 2). The belief $p(x)$ over the robot position $x$ (2-D) is
# propagated by a motion model $p(x_t \mid u, x_{t-1})$ (eq 1) and corrected by an observation
# model $p(z \mid x; \theta)$ of the omnidirectional image $z$ (eq 2) with Bayes' rule (eq 3).
#
# **Linear features** (sec. 3). The $N$ training images (each a $d$-vector) minus their mean
# form the rows of $Z$; the SVD $Z = U L V^T$ gives the eigenimages as the columns of $V$ and
# the features $Y = Z V$ ($q$ columns). More generally any $d \times q$ matrix $W$ gives
# features $y = W^T (z - \bar z)$.
#
# **Observation model** (sec. 4). Parzen kernels over the training pairs $(x_n, y_n)$:
#
# $$p(x, y) = \frac1N \sum_n g_y(y - y_n)\, g_x(x - x_n), \qquad
#   p(x) = \frac1N \sum_n g_x(x - x_n), \qquad (6, 7)$$
# $$g_y(y) = \frac{e^{-\lVert y\rVert^2 / 2h^2}}{(2\pi)^{q/2} h^q}, \qquad
#   g_x(x) = \frac{e^{-\lVert x\rVert^2 / 2h^2}}{2\pi h^2}, \qquad (8)$$
#
# one width $h$ for both, and $p(y \mid x) = p(x, y) / p(x)$ (eq 5).
#
# **The posterior in closed form.** With the Parzen $p(x)$ of eq 7 as the prior, Bayes' rule
# gives $p(x \mid y) = p(x, y)/p(y)$ with $p(y) = \int p(x,y)\,dx = \frac1N \sum_n
# g_y(y - y_n)$, a Gaussian mixture:
#
# $$p(x \mid y) = \sum_n w_n(y)\, g_x(x - x_n), \qquad
#   w_n(y) = \frac{g_y(y - y_n)}{\sum_m g_y(y - y_m)}.$$
#
# With the belief of a Markov filter as the prior, $p(y \mid x)\, b(x)$ has no closed form;
# it is normalised on the localization grid. (`repro/appearance/parzen.py`, in log space so
# that any $h$ gives finite numbers.)

# %% [markdown]
# **Reconstruction:** the expected localization error (sec. 5.1 stops before its formula).
#
# * *Risk.* The average over samples $(x^*, y)$ of the expected loss under the posterior,
#   $R = \operatorname{mean} \int L(x^*, x)\, p(x \mid y)\, dx$, as the text announces
#   ("the average error between the true and the estimated position", after its ref. [9]).
# * *Loss.* Squared Euclidean, $L = \lVert x - x^* \rVert^2$ (m²). With the mixture above the
#   integral is exact:
#   $$E\big[\lVert x - x^* \rVert^2 \mid y\big] = \sum_n w_n(y)\, \lVert x_n - x^* \rVert^2 +
#     2h^2.$$
# * *Estimate.* **Leave-one-out** over the training set (sample $n$ is scored by the model
#   of the other $N-1$: a training image never votes for itself), and **held-out** on the
#   test runs (all $N$ training samples).
# * *Check.* The closed form is compared with a brute-force numerical integration of eq 5 on
#   a fine grid (K-M1), and the vectorised code with a literal double loop over pairs.

# %% [markdown]
# **Reconstruction:** the supervised projection (the abstract: "a method which extracts linear
# features optimal with respect to a risk measure reflecting the localization performance").
#
# * *Objective.* The leave-one-out risk above, for the features $y = W^T (z - \bar z)$, at a
#   fixed kernel width $h$.
# * *Constraint.* $W^T W = I$ ($q$ orthonormal columns). The width $h$ is shared with the
#   positions (eq 8), so the scale of the features must be fixed; the risk then depends only
#   on the subspace $W$ spans.
# * *Parametrisation.* $W = V_K A$ inside the span of the first $K = 30$ principal components
#   (a few dozen, to keep the problem well posed with a few hundred images). $A$ is the
#   orthonormal polar factor $B (B^T B)^{-1/2}$ of an unconstrained $K \times q$ matrix $B$,
#   so the optimiser needs no constraints. Start: $B = [I; 0]$, i.e. PCA.
# * *Optimiser.* `scipy.optimize.minimize` (L-BFGS-B) with the analytic gradient
#   (`repro/appearance/supervised.py`): with $w_{nm}$ the leave-one-out weights,
#   $r_n = \sum_m w_{nm} D_{nm}$ and $c_{nm} = -w_{nm} (D_{nm} - r_n) / (2h^2 N)$,
#   $\partial R / \partial W = 2 Z^T L Z W$ with $L = \mathrm{diag}(C\mathbf 1 + C^T \mathbf 1) -
#   C - C^T$; through the polar factor $\partial R/\partial B = (I - AA^T)\,
#   (\partial R/\partial A)\, (B^TB)^{-1/2}$. Checked with `scipy.optimize.check_grad`.
#   The result is never worse than the PCA start on the training set (tested).
# * *Kernel width.* For each $q$ one $h$, chosen on the training set alone: the largest
#   width in the scan of K-F3 whose leave-one-out risk of PCA features is within 1% of the
#   minimum (the risk is flat toward small $h$, where the model becomes a nearest-neighbour
#   rule; the wider kernel gives the optimiser a smoother objective). PCA and supervised
#   features are then fitted and scored at the same $h$. Learning $h$ together with $W$ drives
#   $h$ to zero (the nearest-neighbour limit), so we do not.
# * *One run, to convergence.* One L-BFGS-B run from the PCA start with `gtol` $10^{-9}$ and at
#   most 500 iterations; no restarts, no early stopping, no held-out model selection: the
#   literal reading of "a linear projection optimal with respect to the risk" on the training
#   set, and the default at which K-C1 is judged. The risk is not convex in $W$, so the local
#   minimum reached depends on the path: changing only the BLAS kernel (last-bit differences
#   of the arithmetic) moved the fitted leave-one-out risk at q = 5 by a factor of more than
#   two. K-C1 measures that dependence (fits from starts a billionth away from PCA) and
#   tries held-out model selection with early stopping as a deciding experiment.

# %% [markdown]
# ## The posterior of eqs 6-8 in numpy
#
# The whole observation model, written straight from the formulas for the reader (no log
# space, so only for small examples): the two Gaussian kernels of eq 8, the joint density of
# eq 6 at a position $x$ for an observation $y$, its integral over $x$, which leaves
# $p(y) = \frac1N \sum_n g_y(y - y_n)$, and Bayes' rule with the prior $p(x)$ of eq 7, so that
# $p(x \mid y) = p(x, y) / p(y)$. The mixture weights $w_n(y)$ fall out of the same numbers.

# %%
def g_kernel(d2, h, dim):
    """Gaussian kernel of eq 8 for squared distances d2 in `dim` dimensions."""
    return np.exp(-d2 / (2 * h**2)) / ((2 * np.pi) ** (dim / 2) * h**dim)


def parzen_posterior(x, y, x_n, y_n, h):
    """p(x | y) at positions x (G, 2) and the weights w_n(y), for one observation y (q,)."""
    g_y = g_kernel(((y - y_n) ** 2).sum(axis=1), h, y_n.shape[1])            # (N,)
    g_x = g_kernel(((x[:, None, :] - x_n[None]) ** 2).sum(axis=2), h, 2)      # (G, N)
    p_xy = (g_x * g_y).mean(axis=1)     # eq 6: p(x, y) = 1/N sum_n g_y(y - y_n) g_x(x - x_n)
    p_y = g_y.mean()                    # int p(x, y) dx: each g_x integrates to one
    return p_xy / p_y, g_y / g_y.sum()  # p(x | y) = p(y | x) p(x) / p(y), eqs 5 and 7


# %% [markdown]
# ## The core idea in a few lines
#
# Five training positions along a corridor, one feature that grows along it except that the
# two ends look alike. The posterior for an observation that matches both ends is bimodal;
# its expected squared error is the weighted spread of the training positions around the
# true one plus $2h^2$.

# %%
x_toy = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [4.0, 0.0]])
y_toy = np.array([[0.0], [1.0], [2.0], [3.0], [0.2]])  # the far end looks like the start
toy = ParzenModel(x_toy, y_toy, h=0.3)
w_toy = toy.posterior_weights(np.array([0.1]))[0]
print("posterior weights w_n(y=0.1):", np.round(w_toy, 3))
print("E|x - x*|^2 with x* = (0, 0):",
      round(float(w_toy @ ((x_toy - x_toy[0]) ** 2).sum(1) + 2 * 0.3**2), 3), "m²")
print("leave-one-out risk of the five samples:", round(loo_risk(y_toy, x_toy, 0.3), 3), "m²")

# %% tags=["hide-input"]
# the reader's eqs 6-8 against the package (log-space ParzenModel), same training pairs
x_line = np.column_stack([np.linspace(-1, 5, 61), np.zeros(61)])
p_hand, w_hand = parzen_posterior(x_line, np.array([0.1]), x_toy, y_toy, 0.3)
np.testing.assert_allclose(w_hand, w_toy, rtol=1e-12, atol=0)
np.testing.assert_allclose(p_hand, np.exp(toy.log_posterior_density(np.array([0.1]), x_line)),
                           rtol=1e-12, atol=1e-300)
print("parzen_posterior == ParzenModel (weights and density, rtol 1e-12)")

# %% [markdown]
# ## The world, the training set and the test runs
#
# `data/worlds/krose_lab.json` (our own design): a lab (8 × 5.5 m), an office (4 × 5.5 m) and
# a 2 m corridor along both, each with its own paint, windows, posters and furniture.
#
# * *Training set:* the robot stands on a square grid **0.5 m** apart, wherever it keeps 0.35 m
#   from walls and furniture, and takes one panorama at each point, with nobody around.
# * *Camera:* a 360° cylindrical panorama, 128 × 16 pixels (60° vertical field of view,
#   1 m above the floor), grey: **d = 2048**. The robot rotates each panorama to a fixed world
#   direction with its compass; the test panoramas keep the compass error (3°, std).
# * *Test runs:* the robot drives a loop through all three rooms and takes a panorama every
#   0.4 m, so the test positions lie off the grid. Between training and testing two chairs,
#   the plant, the bin and the office chair have been moved (`meta.test_moves`); four people
#   walk between random goals (a new crowd, odometry error, compass error and pixel noise for
#   every seed). The odometry it reports (commanded distance along the compass heading) is
#   what the Markov filter of K-M2 uses.
#
# **Reconstruction:** the paper's robot, building and image resolution are not in our copy;
# all of the above are our choices, made before any result was seen. Images are normalised to
# unit length before PCA (the brightness normalisation of Murase and Nayar's appearance
# models, the paper's ref. [5]); the features are therefore in units of that norm.

# %%
imgs, train_pos = scene.training_set(cfg)
z_train, _ = study.training_data(cfg)
run0 = scene.test_run(cfg, SEEDS[0])
world_test = scene.make_world(cfg, moved=True)
world_train = scene.make_world(cfg)
moves = {n: (world_train.objects[n]["center"], c)
         for n, c in scene.spec(cfg)["meta"]["test_moves"].items()}
t_show = int(np.argmax(run0["people_change"]))
near = int(np.argmin(((train_pos - run0["positions"][t_show]) ** 2).sum(1)))
pan = [(imgs[near], f"training image at ({train_pos[near, 0]:.1f}, {train_pos[near, 1]:.1f})"),
       (run0["images"][t_show], f"test image {t_show} at ({run0['positions'][t_show, 0]:.2f}, "
        f"{run0['positions'][t_show, 1]:.2f}): people change "
        f"{run0['people_change'][t_show]:.0%} of the pixels")]
fig = kplot.plot_scene(world_test, train_pos, run0, moves, pan)
savefig(fig, "K-world_training_grid_test_run", dpi=150)
plt.show()
n_train, d_pix = z_train.shape
print(f"{n_train} training images, d = {d_pix}; test run: {len(run0['positions'])} images; "
      f"people change {run0['people_change'].mean():.1%} and the moved objects "
      f"{run0['moves_change'].mean():.1%} of the pixels on average")

# %% [markdown]
# ## K-F1 · Eigenimages and the variance kept
#
# PCA by SVD of the mean-centred $N \times d$ image matrix (`repro/appearance/pca.py`, the
# same code as notebook 03). The eigenimages are panoramas: the first ones contrast the
# rooms' wall paints and the bright windows at the south wall.

# %%
pca = study.pca(cfg)
f1 = registry.compute("K-F1")
fig = kplot.plot_eigenimages(pca, imgs.shape[1:], q_max=cfg.q_max)
savefig(fig, "K-F1_eigenimages", dpi=150)
plt.show()
print({k: round(v, 3) for k, v in f1.items() if k.startswith("var_")},
      f"; 70% of the variance needs q = {int(np.searchsorted(pca.variance_curve(), 0.7)) + 1}")

# %% tags=["hide-input"]
for k in ("n_train", "d", "spacing", "var_q1", "var_q5", "var_q10"):
    check(f"K-F1/{k}", f1[k])
record("K-F1", f1)

# %% [markdown]
# ## The posterior for one test image
#
# The closed-form $p(x \mid y) = \sum_n w_n(y)\, g_x(x - x_n)$ of the test image above (the
# one with the most people in view), with PCA features (q = 5) and with the supervised
# projection (q = 5, fitted below): the weight $w_n$ of every training position. The width
# $h$ chosen in K-F3 is small, so each $g_x$ is a narrow bump around its training position.

# %%
hs = study.best_h(cfg)
grid = scene.position_grid(cfg)
z_run0 = scene.normalise(run0["images"])
panels = []
for method in study.METHODS:
    model = ParzenModel(train_pos, study.features(cfg, method, 5, z_train), hs[5])
    w_post = model.posterior_weights(study.features(cfg, method, 5, z_run0[t_show]))[0]
    e_loss = float(w_post @ ((train_pos - run0["positions"][t_show]) ** 2).sum(1)
                   + 2 * hs[5] ** 2)
    panels.append((f"{method} features, q = 5, h = {hs[5]:.3f}: E|x - x*|² = {e_loss:.2f} m²",
                   w_post, run0["positions"][t_show]))
fig = kplot.plot_posterior(world_test, panels, train_pos)
savefig(fig, "K-model_posterior", dpi=150)
plt.show()
print("largest weight:", {p[0].split()[0]: f"{p[1].max():.6f}" for p in panels})

# %% [markdown]
# At the width chosen by the training risk the posterior is nearly a point mass on one
# training position: with 5 features the model acts almost as a nearest-neighbour rule, and
# the squared-error risk rewards that (a posterior spread over two places pays for its
# spread). K-F3 shows the whole range of widths.

# %% [markdown]
# ## K-M1 · The expected localization error: closed form, numerical integral, leave-one-out
#
# Four checks on our data (q = 5 PCA features at the width used for q = 5):
#
# 1. the closed form against a brute-force integration of eq 5 on a fine grid (cells of
#    h/2 around the training positions that carry weight) for a few training samples
#    (leave-one-out) and test samples;
# 2. the vectorised leave-one-out risk against the literal double loop over pairs;
# 3. the analytic gradient against finite differences (`scipy.optimize.check_grad`);
# 4. what leave-one-out prevents: letting each training image vote for itself.

# %%
cases, _ = records.m1_cases(cfg, scaled(1))
m1 = registry.compute("K-M1")
fig = kplot.plot_brute_force(cases)
savefig(fig, "K-M1_closed_form_vs_numerical", dpi=150)
plt.show()
print({k: f"{v:.2e}" for k, v in m1.items()})

# %% [markdown]
# Scoring the training set with a model that contains each image gives a risk close to
# $2h^2$: every image finds itself. The leave-one-out risk is the honest training estimate;
# on our 0.5 m grid it cannot fall below roughly the squared distance to the nearest other
# grid point (0.25 m²), while a test position between grid points can come closer.

# %% tags=["hide-input"]
check("K-M1/max_rel_err_numerical", m1["max_rel_err_numerical"])
check("K-M1/grad_rel_err", m1["grad_rel_err"])
check("K-M1/literal_abs_diff", m1["literal_abs_diff"])
check("K-M1/loo_risk_check", m1["loo_risk_check"])
check("K-M1/risk_with_self", m1["risk_with_self"])
record("K-M1", m1, digits=registry.item("K-M1").extra["digits"])

# %% [markdown]
# ## K-F3 · The kernel width h
#
# Sec. 5: "the performance of the localization method depends on the linear projection, the
# number of kernels in the Parzen model, and the kernel widths". That is all the surviving
# text says about $h$. Note that one $h$ serves two spaces at once: feature units for $g_y$
# and metres for $g_x$.
#
# **Reconstruction:** what "depends on the kernel width" is tested against. The risk of PCA
# features ($q = 1..10$) over a log scan of $h$ from $10^{-6}$ to $0.4$: the grid from which
# the width is chosen ($10^{-3}$ to $0.4$) continued downwards at the same spacing, so that
# the scan brackets the minimum (below about $10^{-3}$ the Parzen model turns into a
# nearest-neighbour rule and the risk levels off). Three kinds of held-out data:
#
# 1. *leave-one-out* on the noise-free training renders (solid);
# 2. *noisy held-out images*: every training position rendered again with the test's compass
#    error and pixel noise, each scored by the other training images (dotted);
# 3. the *test runs* (dashed, median over the runs).
#
# For one $q$ the sentence holds when the risk's minimum lies inside the scan and the risk at
# both ends is at least 10% above it. The verdict is read on the test runs, the images the
# robot localizes with (partly: half of the $q$, on the test runs or on the noisy held-out
# images). Negative control: features that carry no information (all zero), whose risk
# depends on $h$ only through the $2h^2$ of the closed form, so its minimum is at the narrow
# end. Dots: the width used for each $q$ (training data only, unchanged).
#
# After the first run, in which the narrow end was the minimum on all three kinds of data,
# one deciding experiment was added (stated in the table as a changed rule): the test runs
# scored by the squared error of the posterior mean, a point estimate (dash-dotted), instead
# of the expected loss under the posterior; sec. 5.1 speaks of the error "between the true
# and the estimated position", and our risk's spread term favours narrow posteriors.

# %%
f3 = registry.compute("K-F3")
scans = records.f3_scans(cfg, N_SEEDS)
best = study.best_h(cfg, tolerance=0.0)
argmins = {c: f3[f"h_argmin_{c}"] for c in kplot.CURVES}
fig = kplot.plot_kernel_width(scans, hs, argmins)
savefig(fig, "K-F3_kernel_width", dpi=150)
plt.show()
print(pd.DataFrame({"h used": hs, **{f"best h, {c}": dict(zip(hs, v, strict=True))
                                     for c, v in argmins.items()}}).to_string())
print({f"{k}_{c}": f3[f"{k}_{c}"] for k in ("n_bracket", "low_end_ratio")
       for c in kplot.CURVES})

# %% tags=["hide-input"]
check("K-F3/loo_min_q5", f3["loo_min_q5"])
check("K-F3/h_used_q5", hs[5])
for c in kplot.CURVES:
    for k in ("n_bracket", "n_interior", "min_end_ratio", "low_end_ratio"):
        check(f"K-F3/{k}_{c}", f3[f"{k}_{c}"])
for k in ("h_best_q1", "h_best_q10", "test_h_ratio_q5", "h_best_test_q1", "h_best_test_q10",
          "n_q", "n_h", "h_min", "h_max", "h_grid_min", "n_seeds_f3"):
    check(f"K-F3/{k}", f3[k])
record("K-F3", f3)
record_control("K-F3", registry.compute_control("K-F3"))

# %% tags=["remove-input"]
say("Wide kernels average over positions all over the building and the risk climbs "
    "steeply on every kind of data. Narrow kernels approach a nearest-neighbour rule, and the "
    "risk levels off toward the narrow end: the minimum lies inside the scan with both ends "
    "at least 10% worse for {n_bracket_loo} of {n_q} q leave-one-out, {n_bracket_noisy} on the "
    "noisy held-out images and {n_bracket_test} on the test runs, and for the flattest q the "
    "narrowest width costs {low_end_ratio_loo:.2f}x, {low_end_ratio_noisy:.2f}x and "
    "{low_end_ratio_test:.2f}x the best risk. "
    "{'Noise does not make too narrow a kernel costly here. ' if low_end_ratio_test < 1.1 "
    "else 'Noise makes too narrow a kernel costly on the test runs. '}"
    "Scored by the squared error of the posterior mean instead (a point estimate), the test "
    "risk brackets its minimum for {n_bracket_test_mean} of {n_q} q, with the narrow end at "
    "least {low_end_ratio_test_mean:.2f}x the best"
    "{': so the flat narrow end belongs to the expected loss under the posterior, whose spread' "
    "' term rewards a narrow posterior even where it sits on the wrong neighbour.' "
    "if n_bracket_test_mean >= n_q / 2 else '.'}", "K-F3")

# %% [markdown]
# ## The supervised projection, q = 1..10
#
# One fit per q (L-BFGS-B from the PCA start, at the width above), on the training set only.

# %%
fits = {}
for q in progress(range(1, cfg.q_max + 1), desc="supervised fits", leave=False):
    fits[q] = study.supervised(cfg, q)
fit_tab = pd.DataFrame({q: {"h": f.h, "LOO PCA start": f.risk_start, "LOO supervised": f.risk,
                            "iterations": f.n_iter, "converged": f.converged}
                        for q, f in fits.items()}).T
print(fit_tab.to_string(float_format=lambda v: f"{v:.4g}"))
fit_seconds = {q: f.seconds for q, f in fits.items()}
print(f"fitting time: {sum(fit_seconds.values()):.1f} s in all, at most "
      f"{max(fit_seconds.values()):.1f} s for one q (this machine, one BLAS thread)")
fig = kplot.plot_components(pca, fits[5], imgs.shape[1:])
savefig(fig, "K-F2_supervised_components", dpi=150)
plt.show()

# %% [markdown]
# The supervised columns stay inside the span of the first 30 eigenimages but mix them:
# they are less smooth than the first eigenimages, as they pick the image details that
# separate nearby positions.

# %% [markdown]
# ## K-F2 · Expected localization error against q, PCA vs supervised
#
# Every projection and q on the same test runs (`study.risk_trial`: one row per run, q and
# projection; `python -m repro run krose --seeds 8 --root-seed 11` runs the same trials).
# The figure shows both curves of both projections. Its training curve of the supervised
# projection cannot lie above PCA's: the projection is fitted to that very risk from the PCA
# start, so the row K-F2 is a *method check* (the optimiser works and the PCA risk falls with
# $q$); whether the supervised projection localizes better is judged on the test curves, in
# K-C1.

# %%
f2 = registry.compute("K-F2")
risk_df = records.risk_sweep(cfg, N_SEEDS)
curves = analysis.risk_curves(risk_df)
fig = kplot.plot_risk_vs_q(curves)
savefig(fig, "K-F2_risk_vs_q", dpi=150)
plt.show()
print(curves.pivot(index="q", columns="method", values=["train_loo", "test_median"])
      .round(3).to_string())

# %% tags=["hide-input"]
per_seed = analysis.per_seed(risk_df)
check("K-F2/loo_pca_q10", f2["loo_pca_q10"])
check("K-F2/loo_sup_q5", f2["loo_sup_q5"])
check("K-F2/loo_pca_q1", f2["loo_pca_q1"])
check("K-F2/min_rel_gain_loo", f2["min_rel_gain_loo"])
check_spread("K-F2/test_pca_q10", per_seed[("pca", 10)])
check_spread("K-F2/test_sup_q10", per_seed[("supervised", 10)])
check_spread("K-F2/test_pca_q1", per_seed[("pca", 1)])
check_spread("K-F2/test_sup_q1", per_seed[("supervised", 1)])
check("K-F2/max_rel_gain_loo", f2["max_rel_gain_loo"])
check("K-F2/n_seeds_f2", f2["n_seeds_f2"])
record("K-F2", f2)

# %% tags=["remove-input"]
say("The fits take {min(n_iter_by_q)} to {max(n_iter_by_q)} iterations "
    "({sum(converged_by_q)} of {len(converged_by_q)} report convergence). "
    "{'The training risk of the supervised projection falls with every feature added.' "
    "if n_sup_rises == 0 else 'The training risk of the supervised projection rises from one '"
    "'q to the next ' + str(n_sup_rises) + ' time(s): such a fit ends in a poorer local '"
    "'minimum than the fit with one feature fewer, a reminder that the leave-one-out risk is '"
    "'not convex in W and the result depends on the path.'}", "K-F2")

# %% [markdown]
# ## K-M2 · The model in use: grid Markov localization along a test run
#
# The robot starts with no idea where it is (uniform belief over the free cells of a 0.1 m
# grid) and drives the loop. At every image: a motion step with the reported odometry,
# $\sigma = 0.05\,\mathrm{m} + 0.15\,\lVert u \rVert$, then an observation step with
# $p(y \mid x)$ of eq 5 (q = 5, the same width for both projections). PCA and supervised
# features see the same images, odometry and seeds. A third filter runs on the same odometry
# with no observations at all (every feature zero, so $p(y \mid x)$ is flat): the free cells
# of the map and the odometry alone. That is also the rule's negative control, and it turned
# out to localize the robot by the second half of the loop on its own; so the rule asks, in
# addition, that the images halve the error over the whole run against it (changed after the
# first run, see the table).
#
# **Reconstruction:** the motion model's form and noise are ours (eq 1 is only named in the
# text); the robot's heading comes from the compass, so the filter tracks $(x, y)$ as the
# paper's 2-D $x$ does.

# %%
m2 = registry.compute("K-M2")
markov_df = records.markov_sweep(cfg, N_SEEDS)
per_run = analysis.markov_per_run(markov_df)
typical = int((per_run["pca"] - per_run["pca"].median()).abs().idxmin())
fig = kplot.plot_markov(world_test, markov_df, typical, train_pos)
savefig(fig, "K-M2_markov_localization", dpi=150)
plt.show()
print({k: round(v, 3) if isinstance(v, float) else v for k, v in m2.items()})

# %% tags=["hide-input"]
check_spread("K-M2/markov_err_pca", per_run["pca"])
check_spread("K-M2/markov_err_sup", per_run["supervised"])
check_spread("K-M2/markov_frac_sup_better", (per_run["supervised"] < per_run["pca"]))
check_spread("K-M2/markov_err_none", per_run["none"])
whole_run = analysis.markov_per_run(markov_df, half=False)
for m, tag in (("pca", "pca"), ("supervised", "sup"), ("none", "none")):
    check_spread(f"K-M2/markov_all_{tag}", whole_run[m])
for k in ("markov_q", "n_steps", "motion_sigma0", "motion_sigma_per_m", "n_moved",
          "n_seeds_markov"):
    check(f"K-M2/{k}", m2[k])
record("K-M2", m2)
m2_control = registry.compute_control("K-M2")
record_control("K-M2", m2_control)
print("control, no information in the features: mean error over the second half "
      f"{m2_control['markov_err_pca']:.2f} m (PCA), {m2_control['markov_err_sup']:.2f} m "
      "(supervised)")

# %% [markdown]
# The belief at work: the posterior over the localization grid along the typical run with
# PCA features, every third image. It starts uniform, splits over the places that look alike,
# and collapses on the robot once the images and the odometry agree.

# %%
beliefs = study.markov_trial(cfg, typical, keep_beliefs=True)
fig, update, frames = kplot.animate_posterior(world_test, grid, beliefs, train_pos, every=3)
anim_path = save_animation(fig, update, frames, "K-M2_posterior", fps=4, dpi=80)
print(f"{len(frames)} frames, {anim_path.stat().st_size / 1024:.0f} kB")

# %% [markdown]
# ![The Markov belief over the grid along a test run](../figures/K-M2_posterior.gif)

# %% [markdown]
# ## K-C1 · Does the supervised projection localize better than PCA?
#
# The paper's abstract says so for its real navigation problem (no numbers survive). Our
# verdict is read from the test runs: for every q, the relative change of the test-set risk
# $(R_\text{supervised} - R_\text{PCA}) / R_\text{PCA}$, per run (grey) and for the median
# over runs (red); green: the same on the training set (leave-one-out), where the supervised
# projection was fitted. The negative control puts a random orthonormal projection of the
# same $q$ (in the same span of $K$ principal components, without the fit) in place of the
# supervised one.

# %%
c1 = registry.compute("K-C1")
c1_random = registry.compute_control("K-C1")
print({k: (round(v, 3) if isinstance(v, float) else v) for k, v in c1.items()
       if not isinstance(v, list)})
print("relative change, test (median over runs):", np.round(c1["rel_change_test_by_q"], 2))
print("relative change, training (LOO):         ", np.round(c1["rel_change_train_by_q"], 2))
print("control (random projection), test:       ",
      np.round(c1_random["rel_change_test_by_q"], 2))

# %% tags=["hide-input"]
check("K-C1/median_rel_change_test", c1["median_rel_change_test"])
check("K-C1/median_rel_change_train", c1["median_rel_change_train"])
check("K-C1/n_q_better", c1["n_q_better"])
check("K-C1/n_q_better_train", c1["n_q_better_train"])
check("K-C1/n_seeds", c1["n_seeds"])
check("K-C1/n_q", c1["n_q"])
check_spread("K-C1/frac_pairs_better", (per_seed["supervised"] < per_seed["pca"]).mean(axis=1))
check_spread("K-C1/risk_sup_q5", per_seed[("supervised", 5)])
check_spread("K-C1/risk_pca_q5", per_seed[("pca", 5)])
for q in (5, 10):
    check(f"K-C1/ratio_unchanged_q{q}", c1[f"ratio_unchanged_q{q}"])
record("K-C1", c1)
record_control("K-C1", c1_random)

# %% [markdown]
# ### Where does the training gain go? (diagnostic, beyond the paper)
#
# The same test positions rendered with the changes added one at a time: nothing changed
# (only the off-grid viewpoint and the compass error), then the moved objects, then the
# people, then the pixel noise (the real test images). Median over the runs.

# %%
print(analysis.change_table(records.change_sweep(cfg, N_SEEDS)).round(3).to_string())

# %% tags=["remove-input"]
say("On the training set the supervised projection cuts the leave-one-out risk at every q "
    "(median change {median_rel_change_train:+.0%}): the optimiser does what it is asked. On "
    "the test runs the median change is {median_rel_change_test:+.0%}, and the supervised "
    "projection is better for {n_q_better} of {n_q} q. With nothing changed, at the same "
    "off-grid positions, the supervised risk is {chg_sup_q3[0] / chg_pca_q3[0]:.2f}x PCA's at "
    "q = 3, {ratio_unchanged_q5:.2f}x at q = 5 and {ratio_unchanged_q10:.2f}x at q = 10: "
    "part of the gap is there before anything in the scene changes. Adding the changes one "
    "at a time, at q = 3 the moved objects add {chg_sup_q3[1] - chg_sup_q3[0]:.2f} m² to the "
    "supervised risk and the people {chg_sup_q3[2] - chg_sup_q3[1]:.2f} m² more (PCA: "
    "{chg_pca_q3[1] - chg_pca_q3[0]:.2f} and {chg_pca_q3[2] - chg_pca_q3[1]:.2f}); at q = 5 "
    "the moved objects add {chg_sup_q5[1] - chg_sup_q5[0]:.2f} and the people "
    "{chg_sup_q5[2] - chg_sup_q5[1]:.2f} (PCA {chg_pca_q5[1] - chg_pca_q5[0]:.2f} and "
    "{chg_pca_q5[2] - chg_pca_q5[1]:.2f}); the pixel noise changes either by at most "
    "{max(abs(chg_sup_q5[3] - chg_sup_q5[2]), abs(chg_pca_q5[3] - chg_pca_q5[2])):.1e} m². The "
    "supervised columns pick the image details that separate neighbouring grid points of the "
    "training set, and such details are what an off-grid viewpoint and a changed scene "
    "disturb; the leading principal components describe the large-scale appearance of the "
    "rooms. The control, a random orthonormal projection in the same span, is better than PCA "
    "for {ctrl_n_q_better} of {n_q} q.", "K-C1",
    {"ctrl_n_q_better": c1_random["n_q_better"]})

# %% [markdown]
# ### Deciding experiments: a training set like the test, and held-out model selection
#
# **Reconstruction:** the settings tried for K-C1 besides the default, stated (with the rule
# that reads them) before they were run. The verdict stays at the default above: clean
# training renders, $h$ from the leave-one-out PCA curve, $K = 30$, one L-BFGS-B run to
# convergence. Each of these changes one part of it; all are scored on the same test runs.
#
# * *Training panoramas with the test's disturbances* (`train_disturbance="test"`): the robot
#   tours the training grid row by row in the test's world, with the same objects moved, the
#   test's number of walkers (an independently seeded crowd that walks on while the robot
#   drives from point to point), and the test's pixel noise and compass error on every
#   panorama. PCA, the width, the supervised fit and the Parzen model all use these images.
#   This is a training set that matches the test, as a real robot's recordings would.
# * *Model selection on a held-out part of the grid* (`model_selection="holdout"`): a seeded
#   random quarter of the training positions is held out and the models are fitted on the
#   rest. The width for each $q$: the default rule (largest within 1% of the minimum) on the
#   held-out PCA risk. The free directions: one fit for each $K$ in
#   `selection_components = (10, 20, 30)` ($q(K - q)$ free parameters). Early stopping: the
#   held-out risk after every iteration of each fit; the $(K, 	ext{iteration})$ with the
#   lowest held-out risk wins, where iteration 0 is PCA itself. The supervised projection is
#   then refitted on the whole grid with that $K$ and that many iterations.
# * *Both* together.
# * *The fit's dependence on its start*: four fits at $q = 5$ from the PCA start plus a
#   Gaussian perturbation of $B$ with standard deviation $10^{-9}$, a stand-in for the
#   last-bit differences between BLAS builds.
#
# The row's cause reads them: "ours" if one of them makes the supervised projection better
# than PCA for at least 8 of the 10 $q$ (the reproduced criterion), "paper" if none reaches 5.

# %%
c1d = registry.compute("K-C1/deciding")
fig = kplot.plot_c1(risk_df, c1d, c1_random)
savefig(fig, "K-C1_supervised_vs_pca", dpi=150)
plt.show()
print(pd.DataFrame({tag: {"q better (of 10)": c1d[f"{tag}_n_q_better"],
                          "risk sup q=5": c1d[f"{tag}_risk_sup_q5"],
                          "risk PCA q=5": c1d[f"{tag}_risk_pca_q5"],
                          "median rel. change": c1d[f"{tag}_median_rel_change_test"]}
                    for tag in records.DECIDING}).round(3).to_string())
print("held-out selection, per q: K", c1d["sel_k"], "iterations", c1d["sel_n_iter"])
print("from perturbed starts, q = 5: LOO", np.round(c1d["frag_loo"], 3), "test",
      np.round(c1d["frag_test"], 3), "(PCA", round(c1d["frag_test_pca"], 3), ")")

# %% tags=["hide-input"]
for tag, changes in records.DECIDING.items():
    ps = analysis.per_seed(records.risk_sweep(replace(cfg, **changes), N_SEEDS))
    check_spread(f"K-C1/{tag}_risk_sup_q5", ps[("supervised", 5)])
    check_spread(f"K-C1/{tag}_risk_pca_q5", ps[("pca", 5)])
    check(f"K-C1/{tag}_n_q_better", c1d[f"{tag}_n_q_better"])
check("K-C1/sel_n_pca_chosen", c1d["sel_n_pca_chosen"])
for k in ("frag_n_starts", "frag_loo_min", "frag_loo_max", "frag_test_min", "frag_test_max",
          "frag_test_pca"):
    check(f"K-C1/{k}", c1d[k])
record("K-C1/deciding", c1d)

# %% tags=["remove-input"]
say("Against the default's {n_q_better} of {n_q} q: with training panoramas that carry the "
    "test's disturbances the supervised projection is better than PCA for {dist_n_q_better} "
    "of {n_q} q (q = 5: {dist_risk_sup_q5:.2f} vs {dist_risk_pca_q5:.2f} m²); with held-out "
    "model selection for {sel_n_q_better} (q = 5: {sel_risk_sup_q5:.2f} vs "
    "{sel_risk_pca_q5:.2f} m²; the selection keeps PCA itself for {sel_n_pca_chosen} q); with "
    "both for {both_n_q_better} (q = 5: {both_risk_sup_q5:.2f} vs {both_risk_pca_q5:.2f} m²). "
    "From {frag_n_starts} starts a billionth away from PCA the q = 5 fit ends at a training "
    "risk of {frag_loo_min:.2f} to {frag_loo_max:.2f} m² and a test risk of "
    "{frag_test_min:.2f} to {frag_test_max:.2f} m² (PCA {frag_test_pca:.2f} m²).",
    "K-C1", "K-C1/deciding")

# %% [markdown]
# ## Performance
#
# `python -m repro bench appearance`: the leave-one-out risk with its gradient for N = 400,
# d = 2048, q = 5 (target 10 ms) against a literal double loop over sample pairs, and the
# time to fit one supervised projection to convergence (target 30 s on one core). Quick mode
# here (the literal loop at N = 100). Timings depend on the machine and its load; they are
# printed, not checked.

# %%
bench_rows = bench_appearance.run(quick=True)
print(bench_table(bench_rows))
for r in bench_rows:
    if r.note:
        print(f"{r.name}: {r.note}")

# %% [markdown]
# ## Exercises
#
# 1. **A wider kernel.** Multiply the width used with five PCA features by ten and predict
#    the leave-one-out risk before you compute it:
#    `loo_risk(study.features(cfg, "pca", 5, z_train), train_pos, 10 * hs[5])`.
#
#    <details><summary>Answer</summary>
#
#    It rises several-fold. Each image's posterior then spreads over training positions whose
#    features are merely similar, all over the building, so the expected squared error grows
#    with the distances between them; the $2h^2$ term of the closed form is a negligible part
#    of that. K-F3's curves show the whole climb toward wide kernels.
#    </details>
#
# 2. **No fit at all.** Put a random orthonormal projection in place of the supervised one,
#    `registry.compute("K-C1", KroseConfig(projection="random"), 2)`, and predict whether it
#    localizes better or worse than PCA, on the training set and on the test runs.
#
#    <details><summary>Answer</summary>
#
#    Worse on both for most $q$: inside the span of the first $K$ eigenimages a random
#    direction mixes the strong, position-dependent leading components with weaker ones, while
#    PCA keeps the strongest. That is the rule's negative control; the control column of the
#    table below gives its verdict. The supervised fit has to beat PCA, not a random
#    projection, to support the paper's claim.
#    </details>
#
# 3. **A filter without eyes.** Run K-M2 with `KroseConfig(observation="none")` (every
#    feature zero) and predict the position error over the first few images and at the end of
#    the loop.
#
#    <details><summary>Answer</summary>
#
#    At first it is lost: from the uniform start the belief covers every room. But it does not
#    stay lost. The belief survives only where the odometry's path fits between the walls, so
#    every turn and every doorway prunes it, and by the second half of the loop the map and
#    the odometry alone hold the robot. The images make the difference early in the run; that
#    is why K-M2's rule compares the error over the whole run with this filter.
#    </details>
#
# 4. **Train as you test.** With `KroseConfig(train_disturbance="test")` the training
#    panoramas carry the test's walkers, moved objects, pixel noise and compass error. Predict
#    whether the supervised projection then beats PCA on the test runs for more $q$ than with
#    clean training renders.

# %% tags=["remove-input"]
say("<details><summary>Answer</summary>\n\n"
    "{'For more, but not for most' if dist_n_q_better > n_q_better and dist_n_q_better < 8 "
    "else ('For most' if dist_n_q_better >= 8 else 'Not for more')}: {dist_n_q_better} of "
    "{n_q} q instead of {n_q_better} (K-C1's deciding experiments). A training set that "
    "matches the test takes away the mismatch between clean training renders and disturbed "
    "test images, but what the fit learns from neighbouring grid points need not carry over "
    "to a new viewpoint, and which local minimum it reaches depends on the last bits of the "
    "arithmetic (the fits from perturbed starts).\n</details>", "K-C1", "K-C1/deciding")

# %% [markdown]
# ## Reproduction table
#
# The rules are stated in `data/reference/K.json` (`"_claims"`), each committed before the run
# that judges it (changed rules carry a note in the table):
#
# * **K-F1** (sanity): a few hundred training images, d in the low thousands.
# * **K-F2** (method check): the leave-one-out PCA risk falls to below half from $q = 1$ to
#   $q = 10$, and the supervised projection ends at least 5% below PCA on the training risk it
#   is fitted to.
# * **K-F3** (result): reproduced if on the test runs, for every $q$, the risk's minimum over
#   the scanned widths lies inside the scan with both ends at least 10% worse; partly for half
#   of the $q$ there or on the noisy held-out images. Control: uninformative features.
# * **K-M1** (method check): closed form = numerical integration, = literal loop, gradient =
#   finite differences, and self-voting would lower the risk.
# * **K-M2** (result): reproduced if the median over runs of the mean error over the second
#   half of the path is below one grid spacing for both projections; partly for one.
#   Control: an uninformative observation model.
# * **K-C1** (result): reproduced if the supervised test risk (median over runs) is below
#   PCA's for at least $8$ of the $10$ $q$ and in at least 80% of the (q, run) pairs; partly for
#   at least $5$. Control: a random orthonormal projection; cause: the deciding experiments.
#
# Accepted values in `data/reference/K.json` are this run's; the tolerance of a value that
# varies with the test runs is three bootstrap standard errors over the runs (`check_spread`
# entries, derived by `tools/derive_spread.py`); values of the training set alone have no seed
# and get 1% (closed form) or 5% (fitted projection: the optimiser's path may differ between
# BLAS builds).

# %% tags=["hide-input"]
write_claims("K")
render_rows("K")

# %% [markdown]
# ## Summary

# %% tags=["hide-input"]
# NBVAL_CHECK_OUTPUT
summary = pd.DataFrame({"value": {
    "training images / d": f"{n_train} / {d_pix}",
    "K-F1 variance kept, q = 5": round(f1["var_q5"], 3),
    "K-F3 h used, q = 5": hs[5],
    "K-F3 q with the test risk bracketed": f"{f3['n_bracket_test']} of {f3['n_q']}",
    "K-F2 LOO risk PCA q=10 (m²)": round(f2["loo_pca_q10"], 3),
    "K-F2 LOO risk supervised q=5 (m²)": round(f2["loo_sup_q5"], 2),
    "K-F2 test risk PCA q=10 (m²)": round(f2["test_pca_q10"], 2),
    "K-F2 test risk supervised q=10 (m²)": round(f2["test_sup_q10"], 1),
    "K-C1 q with supervised better (test)": c1["n_q_better"],
    "K-C1 q with supervised better (train)": c1["n_q_better_train"],
    "K-C1 ... training with the test's disturbances": c1d["dist_n_q_better"],
    "K-C1 ... held-out model selection": c1d["sel_n_q_better"],
    "K-C1 ... both": c1d["both_n_q_better"],
    "K-C1 ... control, random projection": c1_random["n_q_better"],
    "K-M2 Markov error PCA (m)": round(m2["markov_err_pca"], 1),
    "K-M2 Markov error supervised (m)": round(m2["markov_err_sup"], 1),
}})
print(summary.to_string())
