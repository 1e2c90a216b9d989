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
# | K-F3 | effect of the kernel width h, with the best h for each q |
# | K-M1 | method check: closed-form risk against numerical integration, gradient, leave-one-out |
# | K-M2 | the model in use: grid Markov localization along a test run, PCA vs supervised |
# | K-C1 | the paper's claim: the supervised projection localizes better than PCA for the same q |

# %% tags=["hide-input"]
# %matplotlib inline
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from scipy.optimize import check_grad
from threadpoolctl import threadpool_limits

from repro.appearance.parzen import ParzenModel, sq_dists
from repro.appearance.risk import (
    expected_loss_numerical,
    heldout_risk,
    loo_risk,
    loo_risk_literal,
)
from repro.appearance.supervised import loo_risk_and_grad, loo_risk_and_grad_literal
from repro.bench import table as bench_table
from repro.benchmarks import appearance as bench_appearance
from repro.claims import render_rows, write_claims  # rows from rules + results, via update_claims
from repro.experiments.krose import KroseConfig, analysis, scene, study
from repro.plotting import krose as kplot
from repro.plotting.common import savefig
from repro.progress import progress
from repro.reference import check, check_spread, record
from repro.runner import scaled, trial_seeds

plt.rcParams["figure.dpi"] = 80
threadpool_limits(1, user_api="blas")  # one core per notebook: small matrices, shared machine
N_SEEDS = scaled(8)  # test runs (people, odometry, compass and pixel noise differ per seed)
ROOT_SEED = 11
SEEDS = trial_seeds(N_SEEDS, ROOT_SEED)  # as python -m repro run krose --root-seed 11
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
savefig(fig, "K-world_training_grid_test_run")
plt.show()
n_train, d_pix = z_train.shape
print(f"{n_train} training images, d = {d_pix}; test run: {len(run0['positions'])} images; "
      f"people change {run0['people_change'].mean():.1%} and the moved objects "
      f"{run0['moves_change'].mean():.1%} of the pixels on average")

# %% [markdown]
# ## K-F1 · Eigenimages and the variance kept
#
# PCA by SVD of the mean-centred 217 × 2048 image matrix (`repro/appearance/pca.py`, the
# same code as notebook 03). The eigenimages are panoramas: the first ones contrast the
# rooms' wall paints and the bright windows at the south wall.

# %%
pca = study.pca(cfg)
var = {q: pca.variance_kept(q) for q in (1, 5, 10)}
fig = kplot.plot_eigenimages(pca, imgs.shape[1:], q_max=cfg.q_max)
savefig(fig, "K-F1_eigenimages")
plt.show()
print({f"var_q{q}": round(v, 3) for q, v in var.items()},
      f"; 70% of the variance needs q = {int(np.searchsorted(pca.variance_curve(), 0.7)) + 1}")

# %% tags=["hide-input"]
check("K-F1/n_train", n_train)
check("K-F1/d", d_pix)
for q in (1, 5, 10):
    check(f"K-F1/var_q{q}", var[q])
record("K-F1", {"n_train": n_train, "d": d_pix, "spacing": 0.5, "var_q1": var[1],
                "var_q5": var[5], "var_q10": var[10]})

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
savefig(fig, "K-model_posterior")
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
y5 = study.features(cfg, "pca", 5, z_train)
model5 = ParzenModel(train_pos, y5, hs[5])
_, per_loo = loo_risk(y5, train_pos, hs[5], per_sample=True)
yt5 = study.features(cfg, "pca", 5, z_run0)
_, per_test = heldout_risk(y5, train_pos, yt5, run0["positions"], hs[5], per_sample=True)
cases = []
for n in (0, 60, 120, 180):
    cases.append((per_loo[n], expected_loss_numerical(model5, y5[n], train_pos[n], exclude=n,
                                                      cell=hs[5] / 2)))
for t in (5, 30, 55):
    cases.append((per_test[t], expected_loss_numerical(model5, yt5[t], run0["positions"][t],
                                                       cell=hs[5] / 2)))
rel_err = max(abs(a - b) / b for a, b in cases)
lit_diff = abs(loo_risk(y5, train_pos, hs[5]) - loo_risk_literal(y5, train_pos, hs[5]))
yk = pca.transform(z_train)
w0 = np.eye(cfg.n_components)[:, :5]
d2x = sq_dists(train_pos, train_pos)


def _f(v):
    return loo_risk_and_grad(yk, train_pos, v.reshape(w0.shape), hs[5], d2x=d2x)[0]


def _g(v):
    return loo_risk_and_grad(yk, train_pos, v.reshape(w0.shape), hs[5], d2x=d2x)[1].ravel()


v_chk = (w0 + 0.01 * np.random.default_rng(0).normal(size=w0.shape)).ravel()
grad_err = check_grad(_f, _g, v_chk, epsilon=1e-8) / np.linalg.norm(_g(v_chk))
# the literal pair loop gives the same gradient (on the first 60 samples, for time)
r_a, g_a = loo_risk_and_grad(yk[:60] - yk[:60].mean(0), train_pos[:60], w0, hs[5])
r_b, g_b = loo_risk_and_grad_literal(yk[:60] - yk[:60].mean(0), train_pos[:60], w0, hs[5])
lit_grad = float(np.abs(g_a - g_b).max() / np.abs(g_b).max())
# a training image voting for itself: the full model scored on its own training set
risk_self = heldout_risk(y5, train_pos, y5, train_pos, hs[5])
m1 = {"max_rel_err_numerical": rel_err, "literal_abs_diff": max(lit_diff, abs(r_a - r_b)),
      "literal_grad_rel_diff": lit_grad, "grad_rel_err": grad_err,
      "risk_with_self": risk_self, "loo_risk_check": float(per_loo.mean())}
fig = kplot.plot_brute_force(cases)
savefig(fig, "K-M1_closed_form_vs_numerical")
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
record("K-M1", m1, digits=16)

# %% [markdown]
# ## K-F3 · The kernel width h
#
# Sec. 5: "the performance of the localization method depends on the linear projection, the
# number of kernels in the Parzen model, and the kernel widths". We scan $h$ on a log grid
# from 0.001 to 0.4 for PCA features with q = 1..10: leave-one-out on the training set
# (solid) and on the test runs (dashed, median over the runs). Dots: the width used for each
# q (training data only). Note that one $h$ serves two spaces at once: feature units for
# $g_y$ and metres for $g_x$.

# %%
scan = study.h_scan(cfg)
best = study.best_h(cfg, tolerance=0.0)
test_scan = pd.concat([study.test_h_scan(cfg, s).assign(seed=s)
                       for s in progress(SEEDS, desc="K-F3 test runs", leave=False)])
piv = scan.pivot(index="h", columns="q", values="loo_risk")
end_ratio = {q: float(min(piv[q].iloc[0], piv[q].iloc[-1]) / piv[q].min()) for q in piv}
interior = {q: piv[q].idxmin() not in (piv.index[0], piv.index[-1]) for q in piv}
tmed = test_scan.groupby(["q", "h"])["test_risk"].median().unstack("q")
fig = kplot.plot_kernel_width(scan, test_scan, hs, best)
savefig(fig, "K-F3_kernel_width")
plt.show()
print(pd.DataFrame({"h min LOO": best, "h used": hs, "LOO risk at h used": {
    q: piv.loc[hs[q], q] for q in hs}, "end / best": end_ratio}).round(4).to_string())

# %% tags=["hide-input"]
f3 = {"h_best_q1": best[1], "h_best_q10": best[10], "h_used": [hs[q] for q in sorted(hs)],
      "h_best": [best[q] for q in sorted(best)], "n_interior": int(sum(interior.values())),
      "n_q": len(interior), "min_end_ratio": min(end_ratio.values()),
      "test_h_ratio_q5": float(tmed[5].idxmin() / best[5]), "h_min": min(cfg.h_grid),
      "h_max": max(cfg.h_grid), "loo_min_q5": float(piv[5].min())}
check("K-F3/loo_min_q5", f3["loo_min_q5"])
check("K-F3/h_used_q5", hs[5])
check("K-F3/n_interior", f3["n_interior"])
check("K-F3/min_end_ratio", f3["min_end_ratio"])
record("K-F3", f3)

# %% [markdown]
# Narrow kernels approach a nearest-neighbour rule and the leave-one-out risk flattens;
# wide kernels average over positions all over the building and the risk climbs steeply.
# The test-run curves have the same shape, flat toward small widths, with their minimum at or
# below the training one. So the width matters on one side only: too wide is bad, too narrow
# costs little.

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
savefig(fig, "K-F2_supervised_components")
plt.show()

# %% [markdown]
# The fits converge in a few hundred iterations; at q = 6 the optimiser stops early in a
# poorer local minimum (its training risk stays above that of q = 5), a reminder that the
# leave-one-out risk is not convex in W and the result depends on the start.
#
# The supervised columns stay inside the span of the first 30 eigenimages but mix them:
# they are less smooth than the first eigenimages, as they pick the image details that
# separate nearby positions.

# %% [markdown]
# ## K-F2 · Expected localization error against q, PCA vs supervised
#
# Every projection and q on the same test runs (`study.risk_trial`: one row per run, q and
# projection; `python -m repro run krose --seeds 8 --root-seed 11` runs the same trials).

# %%
risk_df = study.over_seeds(study.risk_trial, cfg, SEEDS, desc="K-F2 test runs")
curves = analysis.risk_curves(risk_df)
fig = kplot.plot_risk_vs_q(curves)
savefig(fig, "K-F2_risk_vs_q")
plt.show()
print(curves.pivot(index="q", columns="method", values=["train_loo", "test_median"])
      .round(3).to_string())

# %% tags=["hide-input"]
cv = curves.set_index(["q", "method"])
rel_gain_loo = [1 - cv.loc[(q, "supervised"), "train_loo"] / cv.loc[(q, "pca"), "train_loo"]
                for q in range(1, cfg.q_max + 1)]
f2 = {"loo_pca_q1": cv.loc[(1, "pca"), "train_loo"], "loo_pca_q10": cv.loc[(10, "pca"),
                                                                          "train_loo"],
      "loo_sup_q5": cv.loc[(5, "supervised"), "train_loo"],
      "test_pca_q1": cv.loc[(1, "pca"), "test_median"],
      "test_pca_q10": cv.loc[(10, "pca"), "test_median"],
      "test_sup_q1": cv.loc[(1, "supervised"), "test_median"],
      "test_sup_q10": cv.loc[(10, "supervised"), "test_median"],
      "min_rel_gain_loo": min(rel_gain_loo), "max_rel_gain_loo": max(rel_gain_loo),
      "n_seeds_f2": N_SEEDS}
per_seed = risk_df.pivot_table(index="seed", columns=["method", "q"], values="test_risk")
tol = {k: analysis.seed_tolerance(per_seed[(m, q)])
       for k, (m, q) in {"test_pca_q10": ("pca", 10), "test_sup_q10": ("supervised", 10),
                         "test_pca_q5": ("pca", 5)}.items()}
print("3 standard errors over the runs:", {k: round(v, 4) for k, v in tol.items()})
check("K-F2/loo_pca_q10", f2["loo_pca_q10"])
check("K-F2/loo_sup_q5", f2["loo_sup_q5"])
check("K-F2/loo_pca_q1", f2["loo_pca_q1"])
check("K-F2/min_rel_gain_loo", f2["min_rel_gain_loo"])
check_spread("K-F2/test_pca_q10", per_seed[("pca", 10)])
check_spread("K-F2/test_sup_q10", per_seed[("supervised", 10)])
record("K-F2", f2)

# %% [markdown]
# ## K-M2 · The model in use: grid Markov localization along a test run
#
# The robot starts with no idea where it is (uniform belief over the free cells of a 0.1 m
# grid) and drives the loop. At every image: a motion step with the reported odometry,
# $\sigma = 0.05\,\mathrm{m} + 0.15\,\lVert u \rVert$, then an observation step with
# $p(y \mid x)$ of eq 5 (q = 5, the same width for both projections). PCA and supervised
# features see the same images, odometry and seeds.
#
# **Reconstruction:** the motion model's form and noise are ours (eq 1 is only named in the
# text); the robot's heading comes from the compass, so the filter tracks $(x, y)$ as the
# paper's 2-D $x$ does.

# %%
markov_df = study.over_seeds(study.markov_trial, cfg, SEEDS, desc="K-M2 Markov runs")
m2 = analysis.markov_summary(markov_df)
per_run = markov_df[markov_df["step"] >= markov_df["step"].max() / 2].groupby(
    ["seed", "method"])["error_m"].mean().unstack()
typical = int((per_run["pca"] - per_run["pca"].median()).abs().idxmin())
fig = kplot.plot_markov(world_test, markov_df, typical, train_pos)
savefig(fig, "K-M2_markov_localization")
plt.show()
m2.update({"markov_q": cfg.markov_q, "n_steps": int(markov_df["step"].max() + 1),
           "motion_sigma0": cfg.motion_sigma0, "motion_sigma_per_m": cfg.motion_sigma_per_m,
           "n_moved": len(moves)})
print({k: round(v, 3) if isinstance(v, float) else v for k, v in m2.items()})
print("3 standard errors over the runs:",
      {m: round(analysis.seed_tolerance(per_run[m]), 3) for m in per_run})

# %% tags=["hide-input"]
check_spread("K-M2/markov_err_pca", per_run["pca"])
check_spread("K-M2/markov_err_sup", per_run["supervised"])
record("K-M2", m2)

# %% [markdown]
# ## K-C1 · Does the supervised projection localize better than PCA?
#
# The paper's abstract says so for its real navigation problem (no numbers survive). Our
# verdict is read from the test runs: for every q, the relative change of the test-set risk
# $(R_\text{supervised} - R_\text{PCA}) / R_\text{PCA}$, per run (grey) and for the median
# over runs (red); green: the same on the training set (leave-one-out), where the supervised
# projection was fitted.

# %%
c1 = analysis.c1_summary(risk_df)
fig = kplot.plot_c1(risk_df)
savefig(fig, "K-C1_supervised_vs_pca")
plt.show()
print({k: (round(v, 3) if isinstance(v, float) else v) for k, v in c1.items()
       if not isinstance(v, list)})
print("relative change, test (median over runs):", np.round(c1["rel_change_test_by_q"], 2))
print("relative change, training (LOO):         ", np.round(c1["rel_change_train_by_q"], 2))
rel_seed = (per_seed["supervised"] - per_seed["pca"]) / per_seed["pca"]
print("3 standard errors of the median relative change over the runs:",
      round(analysis.seed_tolerance(rel_seed.median(axis=1)), 3))

# %% tags=["hide-input"]
check("K-C1/median_rel_change_test", c1["median_rel_change_test"])
check("K-C1/n_q_better", c1["n_q_better"])
check("K-C1/n_q_better_train", c1["n_q_better_train"])
check_spread("K-C1/frac_pairs_better", (per_seed["supervised"] < per_seed["pca"]).mean(axis=1))

# %% [markdown]
# ### Where does the training gain go? (diagnostic, beyond the paper)
#
# The same test positions rendered with the changes added one at a time: nothing changed
# (only the off-grid viewpoint and the compass error), then the moved objects, then the
# people, then the pixel noise (the real test images). Median over the runs.

# %%
chg = study.over_seeds(study.change_trial, cfg, SEEDS, desc="changes one at a time")
chg_tab = chg.pivot_table(index=["q", "change"], columns="method", values="test_risk",
                          aggfunc="median", sort=False)
chg_tab["supervised / PCA"] = chg_tab["supervised"] / chg_tab["pca"]
print(chg_tab.round(3).to_string())
unch = chg_tab.xs("unchanged", level="change")
c1["ratio_unchanged_q5"] = float(unch.loc[5, "supervised / PCA"])
c1["ratio_unchanged_q10"] = float(unch.loc[10, "supervised / PCA"])
record("K-C1", c1)

# %% [markdown]
# What the curves say. On the training set the supervised projection cuts the leave-one-out
# risk at every q, often several-fold: the optimiser does what it is asked. On the test runs
# most of that gain is gone or reversed. The diagnostic shows where it goes. With nothing
# changed, at the same off-grid positions, the two projections are within a factor of about
# 1.4 of each other (the supervised one better at q = 3, worse at q = 5, equal at q = 10).
# The moved objects and the people then hurt the supervised features more than PCA's
# (at q = 5 the moved objects alone do not), and the people hurt both the most. The
# supervised columns pick the image details that separate neighbouring grid points of the
# training set ($q(K - q)$ free directions, 125 for q = 5, fitted to 217 images), and such
# details are what a changed scene disturbs; the leading principal components describe the
# large-scale appearance of the rooms.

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
# ## Reproduction table
#
# The rules were written into `data/reference/K.json` (`"_claims"`) before the runs:
#
# * **K-F1** (sanity): a few hundred training images, d in the low thousands.
# * **K-F2** (result): reproduced if the leave-one-out PCA risk at q = 10 is below half of
#   q = 1 and the supervised projection is at least 5% below PCA (leave-one-out) for every q;
#   partly if only the PCA risk falls with q.
# * **K-F3** (result): reproduced if for every q the leave-one-out risk has its minimum inside
#   the scanned widths with both ends at least 10% worse; partly for at least half of the q.
# * **K-M1** (method check): closed form = numerical integration (1e-3), = literal loop
#   (1e-9), gradient = finite differences (1e-4), and self-voting would lower the risk.
# * **K-M2** (result): reproduced if the median over runs of the mean error over the second
#   half of the path is below 0.5 m for both projections; partly for one.
# * **K-C1** (result): reproduced if the supervised test risk (median over runs) is below
#   PCA's for at least 8 of the 10 q and in at least 80% of the (q, run) pairs; partly for at
#   least 5 of the 10 q.
#
# Accepted values in `data/reference/K.json` are this run's; the tolerance of a value that
# varies with the test runs is three standard errors over the runs (printed above with each
# item, `analysis.seed_tolerance`), rounded up; values of the training set alone have no seed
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
    "K-F1 variance kept, q = 5": round(var[5], 3),
    "K-F3 h used, q = 5": hs[5],
    "K-F2 LOO risk PCA q=10 (m²)": round(f2["loo_pca_q10"], 3),
    "K-F2 LOO risk supervised q=5 (m²)": round(f2["loo_sup_q5"], 2),
    "K-F2 test risk PCA q=10 (m²)": round(f2["test_pca_q10"], 2),
    "K-F2 test risk supervised q=10 (m²)": round(f2["test_sup_q10"], 1),
    "K-C1 q with supervised better (test)": c1["n_q_better"],
    "K-C1 q with supervised better (train)": c1["n_q_better_train"],
    "K-M2 Markov error PCA (m)": round(m2["markov_err_pca"], 1),
    "K-M2 Markov error supervised (m)": round(m2["markov_err_sup"], 1),
}})
print(summary.to_string())
