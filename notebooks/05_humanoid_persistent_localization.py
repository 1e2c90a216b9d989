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
# # 05 · Persistent visual localization of a humanoid robot (Martínez, Castelán, Arechavaleta)
#
# *P. A. Martínez, M. Castelán, G. Arechavaleta: "Vision based persistent localization of a
# humanoid robot for locomotion tasks". International Journal of Applied Mathematics and
# Computer Science 26(3), 2016.*
#
# A small humanoid (NAO) localizes itself with one camera: it matches 3-D map points to image
# features and solves the perspective-n-point (PnP) problem. That only works while enough map
# points stay in view, and a walking robot drifts (foot slippage) until they do not: it
# "gets lost". The paper makes localization *persistent* by choosing where to walk:
#
# 1. from the 3-D map points in front of the camera it computes three **promising
#    directions** (sec. 4): the principal direction of the points on the walking plane, and
#    the principal directions of the points left and right of it;
# 2. for each direction it synthesises the **view** the robot would have after walking a
#    horizon along it (sec. 5, eq 4);
# 3. it scores each view by three **visibility criteria**, eccentricity, dispersion and
#    population (eqs 5-6), combined into a **goodness** f = C w (eq 7), and walks the best
#    direction.
#
# This notebook is part 1: the perception half. It builds the method from the paper's
# equations, checks it against a per-point reference and reproduces the items of the paper's
# sections 4-5:
#
# | item | what |
# |---|---|
# | H-M1 | localization by PnP from noisy projections of the visible map points; the lost rule |
# | H-F2 | promising directions in two scenarios (Fig. 2) |
# | H-F3 | choosing the weights: a camera approaching a point cloud (Fig. 3) |
# | H-T1 | Table 1: goodness recomputed from the paper's printed criteria, then our scenarios |
# | H-F4 | the three predicted views per scenario (Fig. 4) |
#
# Part 2 (walking pattern generator, Algorithm 1, Figs. 1 and 7) follows below the items.
#
# The first code cell imports what the later cells use: `H` (the experiment: scenes, trials),
# `H1` and `H2` (the item functions of parts 1 and 2), `registry` (runs an item as the table
# and `repro item` do), `HP` and `HPW` (the figures of parts 1 and 2), `check`/`check_spread`
# (the guards of `data/reference/H.json`) and `say` (prose rendered from recorded results).

# %%
# %matplotlib inline
from dataclasses import replace

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from repro import registry
from repro.bench import table as bench_table
from repro.benchmarks import humanoid as bench_humanoid
from repro.claims import render_rows, write_claims  # rows from rules + results, via update_claims
from repro.experiments import humanoid as H
from repro.experiments.humanoid import items_perception as H1
from repro.experiments.humanoid import items_walking as H2
from repro.experiments.humanoid.guards import check_recorded
from repro.humanoid.directions import promising_directions, walking_plane
from repro.humanoid.evaluate import SIDES
from repro.humanoid.localization import LOST_MIN_POINTS, PIXEL_SIGMA, observe
from repro.humanoid.walk import NO_SLIP
from repro.plotting import humanoid as HP
from repro.plotting import humanoid_walking as HPW
from repro.plotting.common import savefig
from repro.prose import say
from repro.reference import check_spread, record, record_control
from repro.runner import scaled
from repro.runner.keys import trial_seeds
from repro.sensors import Camera

plt.rcParams["figure.dpi"] = 80
DPI = 150  # saved figures
cfg = H.default_config()
cam = cfg.camera
cfg

# %% [markdown]
# ## The robot's camera
#
# **Reconstruction:** the paper names the robot (NAO) but gives no camera parameters. We use
# the manufacturer's figures for the NAO H25 v4 head (Aldebaran documentation, "Video
# camera"): sensor MT9M114, 60.9° horizontal and 47.6° vertical field of view, streamed at
# 640 x 480, the resolution PTAM works at. Table 1 supports this size: its eccentricities
# reach 245 px, more than the 200 px half-diagonal of a 320 x 240 image. The eye height is
# that of the top camera: 45.19 + 102.9 + 100 + 85 + 126.5 + 63.64 mm = 0.52 m with straight
# legs (Aldebaran "Links" tables: foot, tibia, thigh, hip offset, neck offset, camera offset);
# NAO walks with bent knees, so we take 0.50 m. The head is locked to the body (sec. 3) and
# we neglect the top camera's 1.2° downward tilt: the optical axis is horizontal.

# %%
print(f"image {cam.width} x {cam.height} px, horizontal FOV {cam.hfov_deg} deg, vertical FOV "
      f"{cam.vfov_deg:.1f} deg, eye height {cam.eye_height} m")
print("K =\n", cam.K.round(2))

# %% [markdown]
# ## The world: two clusters of map points (Fig. 6)
#
# Sec. 7: "the setting has been designed to have two main clusters of points in order to test
# the algorithm in the presence of a bias"; the robot is moved "4 m away from the wall,
# approximately in the middle of the two point clusters". `data/worlds/humanoid_room.json`
# is our version: an 8 x 6 m room whose far wall, 4 m ahead of the robot, carries two
# textured posters with a cabinet (left) and a box (right) in front of them. The map points
# (`world.map_points`, generated on those surfaces from the world's seed) stand for the
# features PTAM maps there: 60 on the left cluster, 45 on the right.
#
# **Scenario 1** of Figs. 2 and 4 and Table 1 "presents the same 3D map as that used in Fig. 1"
# (sec. 4), whose directions "discard any orientations related to the right side of the
# y-axis": a map concentrated on the left. **Reconstruction:** the Fig. 1 map is not available;
# ours is the room's left cluster (the poster and the cabinet, blue circles below), the map of
# the open-loop walks of H-F1 too. Until the review of issue 21 scenario 1 was the whole
# two-cluster room; it changed because the paper's scenario 1 is the Fig. 1 map.
#
# **Scenario 2** (Fig. 2b) adds "100 random points synthetically generated towards the right
# side of the map". **Reconstruction:** the paper does not say where; we draw them uniformly
# in the box x in [5, 7.8] m, y in [2.5, 5.5] m, z in [0.05, 1.5] m, to the right of and
# ahead of the robot (`meta.scenario2` of the world file, its own seed).
#
# Left: the room from above. Right: the robot's camera image at the start (rendered by the
# ray-casting camera of `repro.sensors`) with the visible map points reprojected as white
# crosses, as in Fig. 6(c).

# %%
world = H.room(cfg.world)
pose0 = H.start_pose(world)
pts1 = H.scenario_points(world, 1, cfg.scenario_map)
pts2 = H.scenario_points(world, 2, cfg.scenario_map)
image = Camera(width=cam.width, height=cam.height, fov_deg=cam.hfov_deg).render(
    world, pose0, eye_height=cam.eye_height)
idx0, uv0 = observe(world, world.map_points, pose0, cam, None, sigma_px=0.0)
fig = HP.plot_setting(world, pose0, pts2[len(pts1):], image, uv0, 1.0, fig1=pts1)
savefig(fig, "H-world_setting", dpi=DPI)
plt.show()
print(f"room: {len(world.map_points)} map points, {len(idx0)} visible from the start; "
      f"scenario 1 (Fig. 1 map): {len(pts1)}, scenario 2: {len(pts2)}")

# %% [markdown]
# ## H-M1 · Localization by PnP, and when the robot is lost
#
# The paper localizes with PTAM: 3-D map points reprojected into the image are matched to
# FAST corners and the camera pose follows from the 2-D/3-D correspondences (PnP, secs. 2-3).
# In simulation the matches are known, so `repro/humanoid/localization.py` does:
#
# * **visible points**: `repro.sensors.project_points` keeps the map points in front of the
#   camera, inside the image and not hidden by a wall (line-of-sight test against the world);
# * **observations**: their projections plus Gaussian pixel noise;
# * **pose**: `cv2.solvePnPRansac` (EPnP on minimal samples) followed by a
#   Levenberg-Marquardt refinement on the inliers; the camera centre is $-R^T t$.
#
# **Reconstruction:** the noise, $\sigma$ = 1 px, is our choice for FAST corners at full
# resolution; the RANSAC inlier threshold is 4 $\sigma$ (at least 4 px). The robot is
# **lost** when fewer than 20 map points are visible, when PnP finds no solution, or when
# fewer than 20 observations are RANSAC inliers. 20 is PTAM's minimum number of features
# for its coarse tracking stage (`Tracker.CoarseMin`); PTAM's own loss test (a
# found-to-attempted ratio below 0.13) has no analogue when every visible point is matched.
# The rule uses only what the robot observes, never the true pose.
#
# Below: noise-free projections (the pose must come back exactly) and the error at five noise
# levels, 100 noise draws each, from the start pose.

# %%
n_pnp = scaled(100)
m1 = registry.compute("H-M1", cfg)
pnp = H1.pnp_sweep(cfg, n_pnp)  # the same draws (memoised), for the table and the figure
summary_pnp = pnp.groupby("sigma_px")[["pos_err_m", "head_err_deg", "height_err_m",
                                       "n_inliers", "lost"]].median()
print(f"lost threshold: {LOST_MIN_POINTS} points; pixel noise in the experiments: "
      f"{PIXEL_SIGMA} px")
print(summary_pnp.round(4).to_string())
fig = HP.plot_pnp_errors(pnp)
savefig(fig, "H-M1_pnp_errors", dpi=DPI)
plt.show()

# %% tags=["hide-input"]
check_recorded("H-M1", m1)
check_spread("H-M1/median_pos_err_1px_m", pnp.loc[pnp.sigma_px == 1, "pos_err_m"])
check_spread("H-M1/median_pos_err_4px_m", pnp.loc[pnp.sigma_px == 4, "pos_err_m"])
check_spread("H-M1/median_head_err_1px_deg", pnp.loc[pnp.sigma_px == 1, "head_err_deg"])
record("H-M1", m1)

# %% tags=["remove-input"]
say("With the {n_visible_start} points visible 4 m away, 1 px of noise moves the estimate by "
    "{median_pos_err_1px_m*100:.1f} cm (median), mostly sideways together with a heading error "
    "of {median_head_err_1px_deg:.2f}°: through a 61° field of view a small turn and a "
    "sideways shift look alike. The five noise levels share one noise draw scaled by sigma, so "
    "the error grows linearly with it ({median_pos_err_4px_m*100:.1f} cm at 4 px); the RANSAC "
    "threshold (4 sigma, at least 4 px) keeps every correct match, and "
    "{lost_fraction_4px:.0%} of the draws are lost at 4 px. The tests "
    "(`tests/humanoid/test_localization.py`) add random poses, gross outliers and the lost "
    "cases.", "H-M1")

# %% [markdown]
# ## The method, part 1: promising directions (sec. 4)
#
# Let $\mathbf X = [\mathbf x_i, \mathbf z_i]$ be the $n \times 2$ matrix of the map points in
# camera coordinates projected on the walking ($xz$) plane, only those in front of the camera
# ($z > 0$). Then
#
# $$\mathbf X^T \mathbf X = \mathbf P \boldsymbol\Lambda \mathbf P^T, \qquad (1)$$
#
# $\theta_m$ is the angle of the leading eigenvector $\mathbf p$, the points are rotated into
# the eigenbasis, $\mathbf X' = \mathbf P^T \mathbf X^T$, and split by the sign of the second
# rotated coordinate,
#
# $$t_i = \begin{cases} 0 & x'_{(i,2)} \le 0 \\ 1 & \text{otherwise,}\end{cases} \qquad (2)$$
#
# $$\mathbf X'_l = \operatorname{diag}(\mathbf t)\, \mathbf X'^T, \qquad
#   \mathbf X'_r = \operatorname{diag}(\neg\mathbf t)\, \mathbf X'^T; \qquad (3)$$
#
# the zero rows are dropped, the halves are rotated back and decomposed like eq 1; their
# leading eigenvectors give $\theta_l$ and $\theta_r$. Angles are measured from the camera's
# $x$ axis (right) towards $z$: 90° is straight ahead, larger angles are to the left
# (sec. 6 turns them into $\theta_d = \pi/2 - \theta$).
#
# **Transcription check.** Eqs 1-3 cite no source; we checked them against the linear algebra
# they describe:
#
# * the text prints $\theta_m = \tan^{-1}(p(2)/p(1))$, which loses the quadrant (a direction
#   to the front-left comes out negative) and depends on the arbitrary sign of an
#   eigenvector. We orient the eigenvector forward ($z > 0$) and use `atan2`;
# * it prints $\mathbf X' = \mathbf P \mathbf X^T$ and the way back
#   $\mathbf X_l = \mathbf P^T (\mathbf X'_l)^T$. With the eigenvectors as the *columns* of
#   $\mathbf P$ (as defined), rotating into the eigenbasis is $\mathbf P^T \mathbf X^T$ and
#   back is $\mathbf P \mathbf X'$; the printed pair is that rotation's inverse unless
#   $\mathbf P$ happens to be symmetric. We use the correct form; the minor eigenvector is
#   the leading one turned by +90°, so $t_i = 1$ means "left of the principal direction";
#   a point on the principal axis up to rounding ($|x'_{(i,2)}| \le 10^{-12} \lVert
#   \mathbf x_i \rVert$) counts as $x'_{(i,2)} = 0$, i.e. right, as eq 2 has it;
# * eq 3 as printed reads $(\mathbf I \mathbf t)\mathbf X'^T$ and
#   $(\mathbf I - \mathbf t)\mathbf X'^T$ while the text explains a logical-not symbol that is
#   missing: the masks are $\operatorname{diag}(\mathbf t)$ and
#   $\operatorname{diag}(\neg\mathbf t)$ ($\mathbf I - \mathbf t$, a matrix minus a vector,
#   is not defined);
# * the abstract speaks of "covariance matrices", but eq 1 decomposes $\mathbf X^T\mathbf X$
#   without centring. We follow eq 1: about the camera, the leading eigenvector points *at*
#   the mass of points, which is what a walking direction needs. The centred covariance
#   gives a direction along the wall (shown below), useless for walking.
#
# `repro/humanoid/directions.py` implements this; `repro/humanoid/literal.py` does the same
# point by point (explicit sums, the closed-form 2 x 2 eigenproblem), and the tests check that
# the two agree, that a mirror-symmetric cloud has its mirror axis as $\theta_m$ and mirrored
# side directions, and (hypothesis) that rotating a cloud rotates all three directions by the
# same angle.

# %% [markdown]
# ### Eqs 1-3 in a few lines of numpy
#
# Before the package does it, the three directions written out for the reader: eq 1 is an
# eigen-decomposition of the $2 \times 2$ matrix $\mathbf X^T \mathbf X$, eq 2 the sign of the
# second rotated coordinate, eq 3 the two halves, each decomposed like eq 1. The angle of a
# leading eigenvector is taken with `atan2` after turning it forward ($z > 0$), as above.

# %%
def directions_by_hand(X):
    """(theta_l, theta_m, theta_r) of eqs 1-3 for walking-plane points X (n, 2), columns (x, z)."""
    def leading(A):
        _, V = np.linalg.eigh(A.T @ A)          # eq 1: A^T A = P Lambda P^T, ascending
        p = V[:, -1]                            # leading eigenvector
        return p if p[1] > 0 else -p            # oriented forward (z > 0)

    p = leading(X)
    P = np.column_stack([p, [-p[1], p[0]]])     # leading, then its left normal
    Xr = X @ P                                  # X' = P^T X^T, one row per point
    t = Xr[:, 1] > 1e-12 * np.linalg.norm(X, axis=1)   # eq 2: 1 = left of the principal axis
    X_l, X_r = Xr[t] @ P.T, Xr[~t] @ P.T        # eq 3, zero rows dropped, rotated back
    thetas = [np.arctan2(*leading(A)[::-1]) for A in (X_l, X, X_r)]
    return np.array(thetas)


# %%
X0, _ = walking_plane(pts1, pose0, cam.eye_height)
d0 = promising_directions(X0)
dc = promising_directions(X0 - X0.mean(axis=0))
print(f"eq 1 (about the camera): theta_l, theta_m, theta_r = "
      f"{np.degrees(d0.thetas).round(1)} deg")
print(f"centred covariance instead: theta_m = {np.degrees(dc.theta_m):.1f} deg "
      "(parallel to the wall)")

# %% tags=["hide-input"]
# the reader's eqs 1-3 against the package, on the same points
np.testing.assert_allclose(directions_by_hand(X0), d0.thetas, rtol=0, atol=1e-12)
np.testing.assert_allclose(directions_by_hand(X0 - X0.mean(axis=0)), dc.thetas, rtol=0, atol=1e-12)
print("directions_by_hand == promising_directions (to 1e-12 rad)")

# %% [markdown]
# ## H-F2 · Promising directions in two scenarios (Fig. 2)
#
# Fig. 2 shows the map in camera coordinates for two situations, "the robot at the beginning
# of the march and the robot after having approximately walked 1 m", in scenario 1 (the
# Fig. 1 map) and scenario 2 (100 random points added to the right), with the three
# directions dashed. The paper: in scenario 1 "the three promising directions lead to walking
# orientations towards the most concentrated number of 3-D points of the world map, i.e.,
# discarding any orientations related to the right side of the y-axis"; in scenario 2 "the
# richness in 3-D information determines new orientations". Our second situation is 1 m
# straight ahead of the start; the robot faces along the y axis, so "right of the y axis" is
# an angle below 90°.
#
# The rule (`data/reference/H.json`, changed for issue 21 before this run, with a
# `rule_changed` note): reproduced if in scenario 1 all three directions point left of the y
# axis in both situations, and in scenario 2 $\theta_m$ and $\theta_r$ turn right and at least
# one direction points right of the y axis, in both situations; partly if one of the two.
# **Negative control:** three random directions in front of the camera per scenario and
# situation (seed 0), scored by the same rule.

# %%
f2 = registry.compute("H-F2", cfg)
dirs = H.directions_in_scenarios(cfg)
print(dirs.drop(columns=["l_in_left", "r_in_right"]).round(1).to_string(index=False))
panels = []
for sit, pose in H.situations(cfg, world).items():
    for sc, pts in ((1, pts1), (2, pts2)):
        X, _ = walking_plane(pts, pose, cam.eye_height)
        panels.append((f"scenario {sc}, {'start' if sit == 'start' else 'after 1 m'}", X,
                       promising_directions(X)))
fig = HP.plot_directions(panels)
savefig(fig, "H-F2_directions", dpi=DPI)
plt.show()

# %% tags=["hide-input"]
check_recorded("H-F2", f2)
record("H-F2", f2)
record_control("H-F2", registry.compute_control("H-F2", cfg))
{k: f2[k] for k in ("s1_left", "right_shift", "s2_right", "boxes_paper")}

# %% tags=["remove-input"]
say("In scenario 1 all three directions point into the left cluster ({s1_left} of 6 angles "
    "left of the y axis): the map lies there, and eq 1 of the *uncentred* points gives a "
    "direction through them (the centred covariance would point along the wall). Scenario 2's "
    "points turn the middle and right directions right in {right_shift} of the two situations, "
    "and a direction points right of the y axis in {s2_right}. After the walk of 1 m the "
    "robot stands among our added points (they span y from 2.5 to 5.5 m), many are beside it, "
    "and the principal axis of all points in front passes with every point on one side of it: "
    "eq 2 then leaves the left half empty and $\\theta_r = \\theta_m$. The deciding "
    "experiment moves the added points: {boxes}.", "H-F2")

# %% [markdown]
# ## The method, part 2: synthetic views and visibility criteria (sec. 5)
#
# For each direction the camera is moved a horizon $h$ along it and turned to face it ("the
# views the robot would have faced if it had translated 1 m", sec. 5.2; $h$ = 1 m); the map
# points are projected by
#
# $$\mathbf P_{cam} = \mathbf K\,[{}^c\mathbf R_w \mid {}^c\mathbf t_w], \qquad (4)$$
#
# and only points inside the image count. Over those points, with $(\bar u, \bar v)$ their
# mean and $\mathbf U$ the $n \times 2$ matrix of the points centred on it:
#
# $$e = \sqrt{(u_c - \bar u)^2 + (v_c - \bar v)^2}, \qquad (5)$$
#
# $$d = \frac{\pi \sqrt{\det(\mathbf U^T \mathbf U)}}{4 u_c v_c}, \qquad (6)$$
#
# $p$ = the number of points, and the goodness of the three directions is
#
# $$\begin{bmatrix} f_l \\ f_m \\ f_r \end{bmatrix} =
#   \begin{bmatrix} e_l & d_l & p_l \\ e_m & d_m & p_m \\ e_r & d_r & p_r \end{bmatrix}
#   \begin{bmatrix} w_e \\ w_d \\ w_p \end{bmatrix}, \qquad (7)$$
#
# with the columns of $\mathbf C$ normalised to unit length and $\mathbf w = (0.5, 0.4,
# 0.1)$ (sec. 5.1); the direction with the largest $f$ wins.
#
# **Transcription check.** Eq 4 is Hartley and Zisserman's $\mathbf P = \mathbf K[\mathbf R
# \mid \mathbf t]$, $\mathbf x_{cam} = \mathbf R \mathbf X_w + \mathbf t$; the text's
# "expressed from the camera axis to the world axis" describes the same world-to-camera
# matrix. Eqs 5-7 cite no source. Two readings to note, both kept as printed:
#
# * $\mathbf U^T\mathbf U$ in eq 6 is a scatter matrix, not a covariance (no $1/n$), so $d$
#   grows with the number of points and exceeds 1 for a few dozen spread points. The paper's
#   numbers agree: Table 1 has $d$ up to 2.93 and Fig. 4's ellipses are "bigger than the
#   image". The ellipse we draw has semi-axes $\sqrt{\lambda_{1,2}}$ of $\mathbf U^T\mathbf
#   U$, the area in eq 6's numerator;
# * eq 7 *rewards* eccentricity although sec. 5 describes it as the displacement of the
#   points from the image centre. The printed Table 1 follows only with $+w_e$ (H-T1 below),
#   so the paper used it this way, and so do we.
#
# **Reconstruction:** $(u_c, v_c)$ is the image centre; in OpenCV pixel coordinates (pixel
# centres at integers) that is $((W-1)/2, (H-1)/2)$, and $4 u_c v_c$ is the image area $W H$.
# A view without points has $e = d = p = 0$. A determinant below $10^{-10} s_{uu} s_{vv}$
# (collinear points up to rounding) is taken as 0 so that rounding noise is not blown up to
# a unit column by eq 7. No occlusion test in the synthetic views, as in the paper.

# %% [markdown]
# ## H-F3 · Choosing the weights: approaching a point cloud (Fig. 3)
#
# Sec. 5.1: a virtual camera "is located at 2 m apart from the object and is moved in a
# forward direction every 1 cm until the camera is at a distance of 20 cm from the object's
# centroid" (180 poses); the criteria are computed on every view. The paper observes that
# the population "does not appear to vary ... and starts decreasing once the dispersion
# criterion has reached its maximum value", that eccentricity "presents a rather continuous
# descent in comparison with dispersion, while its peak value is also reached sooner", and
# shows the views at maximum dispersion, at maximum eccentricity and where the two curves
# cross.
#
# **Reconstruction:** the paper's object cloud (reconstructed by Martínez et al. 2014) is not
# available. `data/worlds/humanoid_object.json` has an object 0.5 m wide, 0.3 m deep and 0.6 m
# tall, with 230 points on the faces a robot walking towards it sees (front and sides). The
# camera is the robot's (horizontal axis: "the robot's virtual camera", Fig. 3 caption) and
# walks straight at the cloud's centroid; the distance is measured on the floor. 180 poses
# from 2.00 m to 0.21 m (2 m to 0.2 m in 1 cm steps would be 181). "Normalised" is eq 7's
# normalisation: each criterion's column over the 180 views scaled to unit length; (c)
# multiplies by the weights.
#
# **Reconstruction (set-up, changed for issue 21):** the text moves the camera "in a forward
# direction ... until the camera is at a distance of 20 cm from the object's centroid". Only a
# camera whose optical axis passes through the centroid gets that close to it by moving
# forward, so the cloud is lifted until its centroid is at the camera's height
# (`object_height="eye"`). Until the review the object stood on the floor with the camera at
# NAO's eye height, 0.19 m above the centroid; that set-up is kept as a deciding experiment,
# with a sweep of the centroid's offset below the optical axis (0 to 20 cm).
#
# The rule (unchanged): reproduced if $e$ peaks at a larger distance than $d$, $p$ at the $d$
# peak is at least 90% of its maximum, and $p$ at the last pose is at most 80% of $p$ at the
# $d$ peak; partly if the first or the other two hold.

# %%
f3 = registry.compute("H-F3", cfg)
app, cloud, app_views = H.approach(cfg)
obj_poses = np.column_stack([np.full(len(app), cloud[:, 0].mean()),
                             cloud[:, 1].mean() - app["distance_m"], np.full(len(app), 0)])
fig = HP.plot_weights(app, f3, cloud, app_views, obj_poses, cam.image_size, cam.eye_height)
savefig(fig, "H-F3_weights", dpi=DPI)
plt.show()
pd.DataFrame([{"offset below the axis (cm)": round(100 * o),
               "e peaks first": f3[f"off_{round(100 * o)}cm_e_first"],
               "p at the d peak / max": round(f3[f"off_{round(100 * o)}cm_p_frac"], 2)}
              for o in H1.F3_OFFSETS])

# %% tags=["hide-input"]
check_recorded("H-F3", f3)
record("H-F3", f3)

# %% tags=["remove-input"]
say("With the optical axis through the centroid the cloud stays centred: the eccentricity "
    "is small all the way and its largest value comes at the last pose ({dist_e_peak:.2f} m), "
    "not before the dispersion peak ({dist_d_peak:.2f} m), so the first half of the rule "
    "fails. The population behaves as the paper says: it starts to fall at "
    "{dist_p_falls:.2f} m, when the object fills the image, and at the dispersion peak it "
    "still holds {p_at_d_peak_frac:.0%} of its points, just under the rule's 90%; at the last "
    "pose {p_last_over_d_peak:.0%} of that remain. With the object on the floor it is the "
    "other way round: the lower image border cuts the object early, so eccentricity peaks "
    "first ({other_dist_e_peak:.2f} m, before the dispersion peak at {other_dist_d_peak:.2f} m) "
    "but the population falls from {other_dist_p_falls:.2f} m and keeps only "
    "{other_p_at_d_peak_frac:.0%} at the dispersion peak. No offset in between gives both "
    "({n_offsets_paper} of {n_offsets}: {offsets_paper}): with our object an early "
    "eccentricity peak needs the cloud off the axis, and off the axis the image border cuts "
    "it before the dispersion peak. The three views still show the paper's argument: the "
    "view of maximum dispersion is the one where points start to leave the image, population "
    "alone would prefer the far views, and eccentricity and dispersion together favour a "
    "middle distance, hence the weights 0.5, 0.4, 0.1.", "H-F3")

# %% [markdown]
# ## H-T1 · Table 1, recomputed from its own numbers
#
# Table 1 prints, for the three predicted views of each scenario, $e$, $d$, $p$ and the
# goodness $f$. Since $f$ follows from $e$, $d$, $p$ by eq 7 within each scenario, we first
# recompute it from the *printed* criteria with the paper's rule: unit-length columns per
# scenario, $\mathbf w = (0.5, 0.4, 0.1)$. These printed inputs are the paper's data, used
# only as the input of this recomputation.
#
# A printed value "follows" when it equals the recomputed one rounded to two decimals, or,
# more leniently, when some inputs within their printing precision give it ($e$ ± 0.5 px,
# $d$ ± 0.005, $p$ exact; $f$ ± 0.005). $f_i$ increases with its own row's criteria and
# decreases with the other rows' (they enlarge the column norms), so its range over the
# rounding box is reached at two corners, computed exactly. This is a **method check** of
# the paper's arithmetic, not a result about the world: its row in the reproduction table
# has verdict n/a and reports the numbers.

# %%
t1 = H.recompute_table1(cfg.weights)
show = t1[["scenario", "direction", "e", "d", "p", "f_printed", "f_recomputed", "f_min",
           "f_max", "follows_rounded", "follows_within_rounding"]]
print(show.round(4).to_string(index=False))
for sc in (1, 2):
    r = t1[t1.scenario == sc].iloc[0]
    print(f"scenario {sc}: winner printed {r.winner_printed}, recomputed {r.winner_recomputed}")
print("single printed inputs that, changed alone, would make scenario 2 follow:",
      H.single_entry_fixes(2, cfg.weights) or "none")

# %% tags=["hide-input"]
tr = registry.compute("H-T1", cfg)
check_recorded("H-T1", tr)
record("H-T1", tr)

# %% tags=["remove-input"]
say("Number by number (printed vs recomputed from the printed $e$, $d$, $p$): scenario 1 "
    "left 0.51 vs {t1_s1_l:.3f}, middle 0.76 vs {t1_s1_m:.3f}, right 0.38 vs {t1_s1_r:.3f}; "
    "scenario 2 left 0.69 vs {t1_s2_l:.3f}, middle 0.39 vs {t1_s2_m:.3f}, right 0.62 vs "
    "{t1_s2_r:.3f}. {n_follow} of the 6 printed values follow within rounding; "
    "{'none fails' if n_follow == 6 else 'not following: ' + not_following}. The winners "
    "{'do not change' if winners_same else 'change'}: {t1_s1_winner} in scenario 1, "
    "{t1_s2_winner} in scenario 2. {n_single_entry_fixes_s2} single printed inputs of "
    "scenario 2, changed alone, make all three of its printed goodness values follow"
    "{', so the discrepancy is not one misprinted criterion' if n_single_entry_fixes_s2 == 0 "
    "else ''}.", "H-T1")

# %% [markdown]
# ### The same table on our scenarios
#
# Now eqs 4-7 on our two scenarios (the Fig. 1 map, then with the 100 points), from the start
# pose, horizon 1 m. The paper: "Scenario 1 has little trouble to determine the middle
# orientation as the best fit", while in scenario 2 "the complexity ... shows the importance
# of eccentricity in the goodness of fit, since the left orientation is chosen as the best
# over a (nearly as good) right orientation" (Table 1: left e 233 px against the right's 175,
# while the right has the larger dispersion and population).
#
# The rule (changed for issue 21 before this run, with a `rule_changed` note): reproduced if
# scenario 1 picks the middle, scenario 2 the left, and scenario 2 would pick the right
# without the eccentricity term, $\mathbf w = (0, 0.4, 0.1)$ (the paper's reason); partly if
# scenario 1 picks the middle or scenario 2 the left. The deciding experiment varies what the
# paper leaves open: the map of scenario 1 (the Fig. 1 map or the whole room), where the
# 100 points lie (nearer the robot, ours, nearer the wall) and the horizon (0.5, 1, 2 m).

# %%
t1s = registry.compute("H-T1-sim", cfg)
evals = H.evaluate_scenarios(cfg, "start")
ours_rows = []
for sc, ev in evals.items():
    for k, side in enumerate(SIDES):
        ours_rows.append({"scenario": sc, "direction": side, "e": ev.C[k, 0], "d": ev.C[k, 1],
                          "p": ev.C[k, 2], "goodness": ev.f[k],
                          "best": "*" if ev.best == k else ""})
ours = pd.DataFrame(ours_rows)
print(ours.round(2).to_string(index=False))
fig = HP.plot_table1(t1, {sc: ev.f for sc, ev in evals.items()})
savefig(fig, "H-T1_goodness", dpi=DPI)
plt.show()

# %% tags=["hide-input"]
check_recorded("H-T1-sim", t1s)
record("H-T1-sim", t1s)
{k: t1s[k] for k in ("s1_best", "s2_best", "s2_second", "s2_best_no_e", "n_variants_paper",
                     "n_variants_s1_middle", "n_variants_s2_left")}

# %% tags=["remove-input"]
say("With the Fig. 1 map every view of scenario 1 holds the whole cluster ({s1_p_l:.0f}, "
    "{s1_p_m:.0f} and {s1_p_r:.0f} points): the three directions differ by a few degrees "
    "(H-F2) and so do the views, their dispersions are alike ({s1_d_l:.2f}, {s1_d_m:.2f}, "
    "{s1_d_r:.2f}), and the eccentricity decides: eq 7 *rewards* it, so the view whose points "
    "sit furthest from the image centre wins, here the {s1_best} ({s1_e_l:.0f}, {s1_e_m:.0f}, "
    "{s1_e_r:.0f} px). In scenario 2 the middle view looks past the cluster into the gap and "
    "sees only {s2_p_m:.0f} points near the image border (e {s2_e_m:.0f} px), which wins "
    "({s2_best}) over the right view full of the added points (d {s2_d_r:.2f}, "
    "{s2_p_r:.0f} points); without eccentricity the {s2_best_no_e} would win. Over the "
    "{n_variants} variants of the deciding experiment scenario 1 picks the middle in "
    "{n_variants_s1_middle} ({n_variants_s1_middle_fig1} with the Fig. 1 map: the paper's "
    "scenario-1 views see 34 to 49 points, a map wider than our cluster), scenario 2 the left "
    "in {n_variants_s2_left}, and both as the paper does, for its reason, in "
    "{n_variants_paper}.", "H-T1-sim")

# %% [markdown]
# ## H-F4 · The predicted views (Fig. 4)
#
# The views behind the table: rows left, middle, right; columns scenario 1 and 2; the dashed
# red line is the eccentricity (image centre to the mean point), the blue ellipse the
# dispersion (semi-axes the square roots of the eigenvalues of $\mathbf U^T \mathbf U$; the
# grey frame is the image). The paper: "the ellipse only appears partially because, for the
# cases shown in the figure, it is bigger than the image size".
#
# The rule (changed for issue 21 before this run, with a `rule_changed` note: the former "d > 1
# in all six views" fails the paper's own Table 1, where the S1 right view has d = 0.84):
# reproduced if $d > 1$ in most of the six views and the ranking of $d$ over the three views
# is Table 1's in both scenarios (S1 middle > left > right, S2 right > left > middle);
# partly if one of the two (in one scenario for the ranking). The paper's own values pass
# (`tests/experiments/test_humanoid_rules.py`). **Negative control:** eq 6 with the
# covariance $\mathbf U^T\mathbf U / n$ instead of the scatter matrix, a plausible misreading.

# %%
f4 = registry.compute("H-F4", cfg)
fig = HP.plot_predicted_views({f"scenario {sc}": ev for sc, ev in evals.items()},
                              cam.image_size)
savefig(fig, "H-F4_predicted_views", dpi=DPI)
plt.show()
f4

# %% tags=["hide-input"]
check_recorded("H-F4", f4)
record("H-F4", f4)
record_control("H-F4", registry.compute_control("H-F4", cfg))

# %% tags=["remove-input"]
say("Our $d$ runs from {d_min:.2f} to {d_max:.2f} (the paper's from 0.84 to 2.93), above 1 in "
    "{n_views_d_gt1} of the {n_views} views: eq 6's scatter matrix grows with the number of "
    "points, and our views hold more of them. The ranking over the views is "
    "{d_rank_s1} in scenario 1 (the paper's mlr) and {d_rank_s2} in scenario 2 (rlm): it "
    "follows which views see the added points, i.e. where our points lie.", "H-F4")

# %% [markdown]
# ## Performance: directions and three views with 10,000 map points
#
# Algorithm 1 runs lines 5-8 (directions, three synthetic views, goodness) at every step.
# `repro/benchmarks/humanoid.py` times `evaluate_pose` (vectorised numpy: one matrix product
# projects the points into all three views) against the per-point Python version of
# `repro/humanoid/literal.py`, which the tests show equal to it, in the same run; target
# 2 ms for 10,000 points (also `python -m repro bench humanoid`). Timings depend on the
# machine and its load: printed here, not part of the checked output.

# %%
bench_rows = bench_humanoid.run(quick=True)
print(bench_table(bench_rows))

# %% [markdown]
# ## Part 2 · Walking pattern generator and Algorithm 1 (H-WPG, H-F1, H-F7, H-C1)
#
# The second half of the paper closes the loop: the robot walks with a walking pattern
# generator (WPG) and, at every step, turns towards the best promising direction while a
# proportional law drives its centre of mass (CoM) to the target (Algorithm 1).
#
# | item | what |
# |---|---|
# | H-WPG | the cart-table model (eq 8), Kajita's preview control and Herdt's QP (eq 10) at work |
# | H-F1 | eight open-loop 1 m straight walks with slippage biased right (Fig. 1) |
# | H-F7 | target reaching and circle tracking, Algorithm 1 vs the centroid controller (Fig. 7) |
# | H-C1 | counts over seeds: persistent localization stays localized, the centroid one gets lost |
#
# ### The cart-table model (eq 8) and a transcription error
#
# With the CoM state $\mathbf x = [x\ \dot x\ \ddot x]^T$, the jerk as input and the ZMP
# $p = \mathbf c \mathbf x$, $\mathbf c = [1\ 0\ -h/g]$, the paper prints
# $\mathbf A = [[1, T, T^2/2], [0, 1, T], [0, 0, T]]$. The last entry is wrong: a constant
# jerk over one period adds $T u$ to the acceleration and keeps the acceleration itself, so
# it is **1**, as in Kajita et al. (2003). $\mathbf B = [T^3/6, T^2/2, T]^T$ and $\mathbf c$
# are printed correctly. `repro.humanoid.cart_table` uses the correct matrices (the tests
# compare one step with the exact integration of a constant jerk).

# %%
from repro.experiments.humanoid import walking as HW
from repro.humanoid.cart_table import PRINTED_A33, CartTable

wpg = HW.WalkConfig().wpg
ct = CartTable(wpg.T, wpg.h)
print("A =\n", ct.A.round(4), "\nB =", ct.B.round(6), " c =", ct.c.round(4))
print(f"printed A[2,2]: {PRINTED_A33}; used: {ct.A[2, 2]:g}")

# %% [markdown]
# ### Two walking pattern generators (sec. 6.1)
#
# * **Kajita's preview control** tracks a ZMP reference built from *given* footsteps: an LQR
#   on the cart-table model augmented with the integral of the ZMP error, whose gains come
#   from the discrete algebraic Riccati equation (`scipy.linalg.solve_discrete_are`), plus
#   preview gains on the next 1.6 s of the reference (Kajita's $Q_e = 1$, $R = 10^{-6}$;
#   T = 10 ms here).
# * **Herdt's velocity-reference QP** (eq 10) instead chooses the CoM jerks *and* the next
#   footsteps over a horizon of N = 16 samples of T = 0.1 s (Herdt's values): it tracks a
#   reference CoM velocity $\dot{\mathbf x}_r$, keeps the ZMP in the rectangle under the
#   foot it stands on (4 linear inequalities per sample, with the selection matrices $S_c$,
#   $S$ of eq 10 deciding which foot each sample stands on) and places each new foot in a
#   box relative to the previous one. The orientation of every foot is fixed inside one QP
#   (the constraints would be nonlinear in it, as the paper says); between QPs the controller
#   sets the orientations of the next feet from the chosen direction. Solved with
#   `qpsolvers` and the dense active-set solver DAQP; the tests check the unconstrained QP
#   against its least-squares solution (1e-9), the constrained one against the KKT
#   conditions and the Clarabel solver, and the ZMP of random instances (hypothesis).
#
# **Reconstruction:** the paper gives no WPG parameters. Ours, for a NAO-sized robot: CoM
# height 0.26 m; steps of 0.8 s (8 samples, single support only, as in Herdt et al.); ZMP
# rectangle 8 x 5 cm (the NAO sole, 16 x 9 cm, with a margin); a new foot 4 cm back to 8 cm
# forward and 8-16 cm to the side of the previous one, turned at most 0.3 rad; weights
# $\alpha = 10^{-6}$ (jerk), $\beta = 1$ (velocity), $\gamma = 10^{-3}$ (ZMP). The first
# step starts in double support (the rectangle spans both feet).

# %% [markdown]
# ## H-WPG · The walking pattern generator at work
#
# Top: six steps of the QP walking forward at 0.1 m/s: footprints with their ZMP
# rectangles, the ZMP (red) and the CoM (black). Bottom: preview control on a sequence of
# given footsteps (lateral axis). The rule (method
# check): every QP solution keeps the ZMP in its rectangles (slack >= -1e-6 m, DAQP's
# tolerance) and the preview ZMP settles on the reference within 1 mm.

# %%
wcfg = HW.WalkConfig()
wpg_res = registry.compute("H-WPG", wcfg)
demo = HW.wpg_demo(n_samples=48, v=(0.1, 0.0), yaw_rate=0.0)
prev = HW.preview_demo()
fig = HPW.plot_wpg(demo, prev)
savefig(fig, "H-WPG_zmp_com", dpi=DPI)
plt.show()
print({k: (round(v, 5) if isinstance(v, float) else v) for k, v in wpg_res.items()})

# %% tags=["hide-input"]
check_recorded("H-WPG", wpg_res)
record("H-WPG", wpg_res)

# %% [markdown]
# ## The simulation and Algorithm 1 (sec. 6.2)
#
# The WPG plans in the robot's odometry frame. The true pose is that plan composed with a
# rigid transform that changes every time a foot lands, because the foot **slips**
# (`repro.humanoid.walk`): the robot turns about the landing foot by
# $\delta\theta \sim N(-1.0°, 1.5°)$ and shifts sideways by $\delta s \sim N(-0.3, 0.5)$ cm,
# independently at each step, negative meaning to the right. **Reconstruction:** the paper
# shows the drift (Fig. 1: "strong departure towards the right side") but no distribution;
# over the 13 steps of 1 m the mean slip turns the robot by $13 \times (-1°)$, with a spread
# of $\sqrt{13} \times 1.5°$ between walks (H-F1 records the drift). The camera sits above
# the CoM at NAO's eye height with the torso's yaw (the head is locked, sec. 3). At each
# landing the robot localizes by PnP from the noisy projections of the visible map points
# (part 1, lost below 20 points).
#
# Algorithm 1 (`repro.humanoid.controller`) at each step, from the *estimated* pose: line 3
# $\dot{\mathbf x}_r = -\lambda(\mathbf x_{CoM} - \mathbf x_t)$ clipped to the top speed;
# line 4 the horizon $h = \|\int \dot{\mathbf x}_r dt\|$ over a fixed 10 s (1 m at full
# speed, the horizon of part 1); lines 5-8 the promising directions and their goodness;
# line 9 the WPG with $\dot{\mathbf x}_r$ (turned into the odometry frame) and the winner:
# $\theta_d = \pi/2 - \theta$, $\omega = -\lambda_\theta \theta_d$ from
# $\dot e = -\lambda_\theta e$. The loop stops when the target is reached (5 cm) or the
# robot is lost. The **centroid** controller replaces the direction by the bearing of the
# centroid of the map points on the floor.
#
# **Reconstruction:** $\lambda = 2$ 1/s (so the circle's target 3 deg ahead, 5 cm, asks for
# the top speed), $\lambda_\theta = 0.5$ 1/s, top speed 0.1 m/s (8 cm per 0.8 s step, NAO's
# range), top yaw rate 0.3 rad/s; time limit 150 s (300 s for the circle).
#
# **Reconstruction (what line 9 leaves open):** Algorithm 1 applies the WPG with
# $\max(f_l, f_m, f_r)$ at every step: no commitment to the current direction, which is our
# default (`commitment = 0`); eq 7 *rewards* eccentricity, and Table 1 follows only so
# (H-T1), so that is our default too (`eccentricity = "reward"`). Eq 1's angle
# $\theta_m = \tan^{-1}(p_2/p_1)$ is ambiguous twice: the quadrant of $\tan^{-1}$ and the sign
# of an eigenvector, which we resolve by orienting the eigenvector forward and using `atan2`
# (part 1); and when $\lambda_2/\lambda_1 \to 1$ the leading eigenvector itself is ill-defined.
# The printed rule takes it as it comes, and so does our default (`iso_hold = 1`: the previous
# heading is never held). The sweep below tries a commitment of 10% and 20%, penalising
# eccentricity, and holding the previous heading while $\lambda_2/\lambda_1 \ge 0.8$.
#
# **Reconstruction (the reach target, changed for issue 21):** sec. 7 moves the robot "4 m
# away from the wall, approximately in the middle of the two point clusters" and marks the
# targets with a cross in Fig. 7; the text gives no coordinates and we do not have the
# figure. We put the target straight ahead of the start, halfway to the wall: 2 m before it,
# between the clusters. Until issue 21 it was 1.5 m before the wall, our choice, which a
# review found decisive: there the view of the gap between the clusters has too few points,
# so any turn into the gap is fatal. The new default was fixed from the text and committed
# before its runs, but after that review's few runs (persistent 20 of 20 at 2-2.5 m), so it
# is not blind to them; the sweep below varies it from 1.0 to 3.0 m. The circle (centre 1 m
# ahead of the start, radius 1 m) is ours as before.
#
# The part-2 rules (H-F1, H-F7, H-C1) were written after a one-seed smoke run of each walk,
# which already showed the early H-F1 losses, and before any count over seeds; H-F1's was
# strengthened after this round's first run (its `rule_changed` note says how), the others
# are unchanged. Two settings were changed after that smoke run, both because the circle
# could not be completed, not to change a verdict: $\lambda$ from 1 to 2 1/s and the
# circle's time limit from 150 to 300 s.

# %% [markdown]
# ## H-F1 · Open-loop straight walks with slippage (Fig. 1)
#
# The robot starts 4 m from the wall facing it (parallel to the y axis) and walks 1 m
# straight ahead open loop; its map is the Fig. 1 map of part 1, the room's left cluster. It
# localizes at every step and we record whether it stays localized and, if not, its distance
# from the start when first lost. Eight walks (the first eight seeds), then more walks in
# groups of eight.
#
# Sec. 3 builds the map differently: "an initial map of the world was first computed from two
# camera views, approximately displaced 10 cm along the x-axis", i.e. PTAM's first map holds
# what both views see. **Deciding experiments** (same seeds): the walks with PTAM's first map
# of our room (every point seen from the start pose and from 10 cm to its side, both clusters
# in part), the walks without slip, and the loss distance for mean yaw slips from 0 to
# -4 deg per step with both maps (the first eight walks each): which slip, if any, gives the
# paper's 0.77 m. And sec. 3's remark that "the most successful attempt is the one oriented
# towards the left side": is our most persistent walk the leftmost?
#
# The rule (result; strengthened after this round's first run, see its `rule_changed`
# note): reproduced if at most 2 of the first 8 walks stay localized, at most 25% of all
# walks do, at least 75% of the same walks without slip do (the slip is what loses them),
# and the mean loss distance of the first 8 is within 0.11 m of 0.77 m; partly if at most
# 25% stay localized while at least 75% do without slip, or the mean loss distance of all
# walks is within 0.11 m of 0.77 m.

# %%
n_f1 = scaled(24)
f1 = registry.compute("H-F1", wcfg)
df_f1 = H2.f1_walks(wcfg, n_f1)  # the same walks (memoised), for the figure and the checks
sweep_f1 = H2.f1_slip_sweep(wcfg, min(8, n_f1))
runs_f1 = [HW.closed_loop_example(wcfg, s)[0] for s in df_f1["seed"].tolist()[:8]]
fig = HPW.plot_open_loop(runs_f1, HW.f1_points(wcfg, world), df_f1["localized"].tolist()[:8],
                         sweep_f1)
savefig(fig, "H-F1_open_loop_walks", dpi=DPI)
plt.show()
sweep_f1.round(3)

# %% tags=["hide-input"]
check_recorded("H-F1", f1)
first8, lost_f1 = df_f1.iloc[:8], df_f1[~df_f1["localized"]]
check_spread("H-F1/localized_first", first8["localized"])  # the share; x 8 = the count
check_spread("H-F1/frac_localized", df_f1["localized"])
check_spread("H-F1/lost_mean_first_m", first8[~first8["localized"]]["lost_distance_m"])
check_spread("H-F1/lost_mean_m", lost_f1["lost_distance_m"])
check_spread("H-F1/lateral_end_mean_m", df_f1["lateral_end_m"])
check_spread("H-F1/yaw_end_mean_deg", df_f1["yaw_end_deg"])
check_spread("H-F1/frac_right", df_f1["lateral_end_m"] < 0)
walks_ptam = H2.f1_walks(replace(wcfg, f1_map="ptam"), n_f1)
walks_still = H2.f1_walks(replace(wcfg, slippage=NO_SLIP), n_f1)
check_spread("H-F1/ptam_frac_localized", walks_ptam["localized"])
check_spread("H-F1/noslip_frac_localized", walks_still["localized"])
check_spread("H-F1/noslip_lost_mean_m",
             walks_still.loc[~walks_still["localized"], "lost_distance_m"])
record("H-F1", f1)

# %% tags=["remove-input"]
say("{'None' if localized_first == 0 else localized_first} of our first {n_first} walks "
    "{'stays' if localized_first <= 1 else 'stay'} localized; the others are lost "
    "after {lost_mean_first_m:.2f} ± {lost_std_first_m:.2f} m, against the paper's 0.77 ± "
    "0.11 m, with {n_visible_start} map points in view at the start (lost below 20). The "
    "deciding experiments say why: without any slip {noslip_frac_localized:.0%} of the same "
    "walks stay localized (lost after {noslip_lost_mean_m:.2f} m), because walking straight "
    "at the wall takes the left cluster out of the image whatever the drift, so the slip only "
    "brings the loss forward; with PTAM's first map ({ptam_n_visible_start} points, both "
    "clusters in part) {ptam_frac_localized:.0%} stay localized, because drifting right brings "
    "the right cluster into view. "
    "{'No mean slip between 0 and -4 deg per step gives the 0.77 m of the paper with either "
    "map' if not isfinite(slip_077_left_deg) and not isfinite(slip_077_ptam_deg) else 'The "
    "0.77 m of the paper needs a mean slip of ' + str(round(slip_077_left_deg, 2)) + ' deg per "
    "step with our map and ' + str(round(slip_077_ptam_deg, 2)) + ' with the PTAM map (nan: "
    "none)'}: the loss distance is set by where the map lies relative to "
    "the walk, which the paper's Fig. 1 map would fix and we do not have. On the left: the most "
    "persistent of our first 8 walks {'is' if longest_is_leftmost else 'is not'} the "
    "leftmost, but over all {n_walks} walks persistence grows with the lateral end towards "
    "the left (rank correlation {rank_corr_left:.2f}), as sec. 3 says.", "H-F1")

# %% [markdown]
# ## H-F7 · Target reaching and circle tracking (Fig. 7)
#
# The whole two-cluster map; the robot starts 4 m from the wall between the clusters,
# initialised facing the left or the right cluster. Tasks: reach the target 2 m ahead,
# halfway to the wall (the Reconstruction above), and follow the circle of radius 1 m
# centred 1 m ahead through the start, counter-clockwise, with the target 3 deg ahead of the
# robot (one lap, at most 300 s: the robot walks partly sideways, facing the map points
# rather than the tangent, and NAO's sideways steps are short). The panels are runs of H-C1
# below: for each side, its first seed that starts facing that cluster. Trajectories with
# orientation arrows every 20 positions (WPG samples), as in Fig. 7; the centroid is the
# star.
#
# The rule (result): reproduced if all four persistent runs (two tasks x two
# initialisations) succeed and all four centroid runs are lost; partly if at least two of
# each. **Negative control:** a controller that ignores the map points and turns to the
# target (Algorithm 1 without lines 5-8), in place of the persistent one.

# %%
n_c1 = scaled(20)  # H-C1's seeds; Fig. 7's panels are its runs at the first seed of each side
f7 = registry.compute("H-F7", wcfg)
runs_f7, pts_all = H2.f7_runs(wcfg, n_c1), HW.closed_loop_points(wcfg, world)
target = HW.target_of(wcfg, world)
fig = HPW.plot_fig7(runs_f7, pts_all, {"reach": target,
                                        "circle": (HW.CIRCLE["centre"], HW.CIRCLE["radius"])},
                    pts_all[:, :2].mean(axis=0))
savefig(fig, "H-F7_trajectories", dpi=DPI)
plt.show()
{k: f7[k] for k in ("pers_outcomes", "cent_outcomes")}

# %% tags=["hide-input"]
check_recorded("H-F7", f7)
record("H-F7", f7)
record_control("H-F7", registry.compute_control("H-F7", wcfg))

# %% [markdown]
# ## H-C1 · Counts over seeds
#
# Each task and controller over `scaled(20)` seeds (slippage and pixel noise from the
# seed), the initialisation alternating left/right with the seed's parity. Success = the
# target reached (reach) or the lap completed (circle) without being lost.
#
# The rule (result): reproduced if persistent succeeds in >= 90% of the runs of each task
# and centroid is lost in >= 90% of each; partly if in at least one task persistent's
# success rate exceeds centroid's by at least 30 points. **Negative control:** the controller
# that ignores the points, as for H-F7 (the centroid runs are shared).
#
# **What decides a loss** is recorded for every lost run of the tested controller
# (`repro.experiments.humanoid.walking.loss_attribution`): a *winner change* when the
# commanded heading jumped by more than 30° in the last 3 steps and the direction taken (left,
# middle, right) changed at the jump; an *angle flip* when it jumped while the same direction
# stayed taken (the direction itself turned, e.g. when eq 1 is nearly isotropic); *points
# leaving* when no such jump came before the loss.

# %%
c1 = registry.compute("H-C1", wcfg)
df_c1 = H2.c1_runs(wcfg, n_c1)  # the same runs (memoised), for the checks
df_c1.groupby(["task", "controller"])[["success", "lost"]].mean()

# %% tags=["hide-input"]
check_recorded("H-C1", c1)
for (task, ctl), d in df_c1.groupby(["task", "controller"]):
    if ctl == "persistent":
        check_spread(f"H-C1/pers_{task}", d["success"])
        check_spread(f"H-C1/pers_lost_{task}", d["lost"])
    else:
        check_spread(f"H-C1/cent_lost_{task}", d["lost"])
check_spread("H-C1/cent_lost_dist_m",
             df_c1[(df_c1["controller"] == "centroid") & df_c1["lost"]]["net_m"])
pers_c1 = df_c1[df_c1["controller"] == "persistent"]
check_spread("H-C1/n_pers_lost", pers_c1["lost"])  # shares of the persistent runs; x n = counts
for name, short in H2.LOSSES.items():
    check_spread(f"H-C1/loss_{short}", pers_c1["loss"] == name)
check_spread("H-C1/flip_iso", (pers_c1["loss"] == "angle flip")
             & (pers_c1["iso_at_jump"] >= HW.ISOTROPIC))
check_spread("H-C1/jump_iso", pers_c1["iso_at_jump"] >= HW.ISOTROPIC)
check_spread("H-C1/iso_step_frac", pers_c1["iso_frac"])
record("H-C1", c1)
record_control("H-C1", registry.compute_control("H-C1", wcfg))
c1

# %% tags=["remove-input"]
say("At the default the persistent controller reaches the target in {pers_reach:.0%} of the "
    "runs (from the left {pers_reach_left:.0%} of {n_reach_left}, from the right "
    "{pers_reach_right:.0%} of {n_reach_right}) and the centroid controller is lost in "
    "{cent_lost_reach:.0%}; the centroid one faces the gap between the clusters and loses the "
    "points at a median {cent_lost_dist_m:.2f} m from the start, as in Fig. 7c and f. On the "
    "circle the persistent controller completes {pers_circle:.0%} of the laps. Of its "
    "{n_pers_lost} losses {loss_winner} follow a change of the direction taken "
    "({loss_winner_circle} on the circle), {loss_flip} an angle flip and {loss_leaving} the "
    "points leaving without a turn: Algorithm 1 has no memory, so when the goodness of the "
    "*other* cluster's direction becomes the largest the robot turns towards it at its top yaw "
    "rate and the view sweeps the empty gap. Eq 1 is nearly isotropic "
    "($\\lambda_2/\\lambda_1 \\ge$ {isotropic}) in {iso_step_frac:.0%} of the persistent "
    "steps.", "H-C1")

# %% [markdown]
# ## The open choices: H-C1 and H-F7 setting by setting
#
# Algorithm 1 is kept exactly as printed; what the paper leaves open is swept one choice at a
# time (our value shaded) by the robustness study (`repro/robustness/studies/humanoid.py`,
# `make robustness`; results in `results/robustness/H.json`, too long to run here): the
# reach target's distance to the wall, the gap between the clusters (each moved 0.5 m
# towards or away from the middle), map points on the wall between them (as PTAM's map
# grows, Fig. 7's caption speaks of "the final map generated during the experiment"), the
# commitment between steps, the isotropy hold, the orientation of the eccentricity term, the
# lost threshold, the turning gains and our slip model. Each setting runs H-C1 over the same
# seeds as the notebook (20 per task and controller) and H-F7's one seed per panel; H-F7's
# panels over seeds are H-C1's runs split by initialisation (the table below the figure).
# Letters: H-C1's verdict at that setting (R reproduced, P partly, N not reproduced).

# %%
from repro.experiments.humanoid import sweep as HS

rob = HS.load_study("H")
sw = HS.sweep_summary(rob)
table_c1 = HS.setting_rows(rob, "H-C1")
fig = HPW.plot_sweep(table_c1, rob["choices"], sw["sweep_c1_seeds"])
savefig(fig, "H-C1_open_choices", dpi=DPI)
plt.show()

# %% tags=["hide-output"]
per_init = table_c1[["kind", "choice", "value", "verdict"] + [c for c in table_c1.columns
                                                              if c.endswith(("_left", "_right"))]]
per_init.assign(f7=HS.setting_rows(rob, "H-F7")["verdict"]).round(2)

# %% tags=["hide-input"]
check_recorded("H-sweep", sw)
record("H-sweep", sw)
{k: sw[k] for k in ("c1_open_reproduced", "c1_open_list", "f7_open_reproduced",
                    "c1_penalise_verdict")}

# %% tags=["remove-input"]
say("Of the {sweep_n_settings} settings, H-C1 is reproduced in {c1_open_reproduced} that read "
    "the paper as printed ({c1_open_list}) and H-F7 in {f7_open_reproduced} ({f7_open_list}); "
    "penalising eccentricity, which Table 1 rules out, gives H-C1 {c1_penalise_verdict}. The "
    "reach task holds for the persistent controller over most settings once the target is at "
    "least 2 m from the wall; the circle is what fails: the persistent robot turns from one "
    "cluster to the other on the way round and is lost in the gap, unless the clusters are "
    "closer together or the direction is kept for longer. These are the rows' causes.",
    "H-sweep")

# %% [markdown]
# ## When eq 1 is nearly isotropic
#
# Near the wall the points in front of the camera surround it on three sides and $\mathbf X^T
# \mathbf X$ is almost isotropic: its leading eigenvector, and with it $\theta_m$ and the split
# of eq 2, can turn by tens of degrees between two steps although the points hardly moved. The
# review of issue 21 found such losses with the target 1.5 m before the wall. Below: the first
# of H-C1's reach seeds with that target (the old default; the sweep above holds the counts of
# all 20) that is lost after a heading jump, step by step.

# %%
iso_cfg = replace(wcfg, task="reach", controller="persistent", init="alternate",
                  target_wall_m=1.5)
iso_run = None
for seed in trial_seeds(n_c1, H2.C1_ROOT_SEED):  # H-C1's seeds, in order: the first such run
    r, _ = HW.closed_loop_example(iso_cfg, seed)
    att = HW.loss_attribution(r.steps, r.outcome)
    if att["loss"] in ("winner change", "angle flip"):
        iso_run = r
        break
if iso_run is not None:
    fig = HPW.plot_isotropy(iso_run, HW.JUMP_DEG, HW.ISOTROPIC)
    savefig(fig, "H-C1_isotropy", dpi=DPI)
    plt.show()
    print(f"seed {seed}: {att['loss']}, lambda_2/lambda_1 at the jump {att['iso_at_jump']:.2f}")

# %% tags=["remove-input"]
say("The study's counts for the reach task (20 seeds each): with the target 1.5 m before the "
    "wall the persistent controller reaches it in {t15_pers_reach:.0%} of the runs; of those "
    "lost ({t15_pers_lost_reach:.0%}), {t15_loss_flip_reach} follow an angle flip "
    "({t15_flip_iso_reach} with eq 1 nearly isotropic at the flip), {t15_loss_winner_reach} a "
    "change of the direction taken and {t15_loss_leaving_reach} the points leaving, and at "
    "{t15_jump_iso_reach} of these jumps eq 1 was nearly isotropic: near the wall the jump "
    "that loses the robot comes when the leading eigenvector is ill-defined, whichever "
    "direction then wins. Eq 1 is nearly isotropic in {t15_iso_step_frac_reach:.0%} of the "
    "steps. At 1 m: "
    "{t10_pers_reach:.0%} reached, {t10_loss_flip_reach} flips; at our 2 m: "
    "{t20_pers_reach:.0%} reached, {t20_loss_flip_reach} flips, isotropic in "
    "{t20_iso_step_frac_reach:.0%} of the steps. Our reconstruction resolves the sign and "
    "quadrant of $\\tan^{{-1}}(p_2/p_1)$ (forward, `atan2`) but not the isotropy itself; "
    "holding the previous heading while $\\lambda_2/\\lambda_1 \\ge 0.8$ is one of the "
    "choices swept above.", "H-sweep")

# %% [markdown]
# ## Algorithm 1 at work (animation)
#
# One persistent reach run of H-F7 (the left initialisation): at every other step the three
# promising directions (the one taken bold, with its goodness) and the three predicted views
# they are scored on, recomputed from the run's estimated poses.
#
# ![Algorithm 1 walking to the target with its three predicted views](../figures/H-F7_walk.gif)

# %%
from repro.humanoid.evaluate import evaluate_pose
from repro.plotting.common import save_animation

anim_run = runs_f7[("reach", "persistent", "left")]
cp_anim = HW.control_of(replace(wcfg, task="reach"))
anim_evals = [evaluate_pose(pts_all, (s["est_x"], s["est_y"], s["est_theta"]), cam, s["horizon"],
                            cp_anim.weights) for s in anim_run.steps if "heading" in s]
fig, update, frames = HPW.animate_walk(anim_run, pts_all, target, cam.image_size, anim_evals)
save_animation(fig, update, frames, "H-F7_walk", fps=4, dpi=85)

# %% [markdown]
# ## Performance: one QP and one control cycle
#
# `repro/benchmarks/humanoid.py` times one WPG QP (N = 16: assembling eq 10 and solving it
# with DAQP; target 1 ms) and one full control cycle of Algorithm 1 (PnP localization,
# directions, three views, QP; target 5 ms with 305 map points). Baselines in the same run:
# the same QP solved by scipy's generic SLSQP (one call here, it takes seconds), and the
# same cycle with the per-point Python evaluation of part 1. Timings depend on the machine
# and its load: printed, not checked.

# %%
print(bench_table(bench_humanoid.run_wpg(quick=True)))

# %% [markdown]
# ## Exercises
#
# Each exercise changes one thing; predict the answer before you open it. The item functions
# take the change as a config field, e.g.
# `registry.compute("H-C1", replace(wcfg, target_wall_m=1.0))` (the answers quote this run's
# recorded numbers; the sweep above holds the closed-loop ones).
#
# 1. **Walk straight at the wall with no slip at all** (`slippage=NO_SLIP` for H-F1). The
#    paper blames foot slippage for the losses of Fig. 1. Does our robot stay localized for
#    the whole metre?
# 2. **Give H-F1 PTAM's first map** (`f1_map="ptam"`): every point seen from both initial
#    views, parts of both clusters. The robot drifts to the right. Sooner or later lost?
# 3. **Move the reach target to 1 m before the wall** (`target_wall_m=1.0`). Which controller
#    suffers, and why would a closer target hurt the one that looks for points?
# 4. **Penalise eccentricity instead of rewarding it** (`eccentricity="penalise"`), against
#    Table 1's arithmetic. What happens to the circle?

# %% tags=["remove-input"]
say("<details><summary>Answers 1 and 2</summary>\n\n"
    "1. {'No' if noslip_frac_localized < 0.5 else 'Mostly'}: {noslip_frac_localized:.0%} of "
    "the {n_walks} walks stay localized without slip; "
    "they are lost after {noslip_lost_mean_m:.2f} m on average, because the left cluster "
    "leaves the image as the robot walks towards the wall. With our map the slip only brings "
    "the loss forward (to {lost_mean_m:.2f} m), which is why H-F1's rule asks for the no-slip "
    "walks to stay localized.\n\n"
    "2. Later, or not at all: {ptam_frac_localized:.0%} of the walks stay localized with "
    "PTAM's first map ({ptam_n_visible_start} points at the start), because the drift to the "
    "right brings the right cluster into the middle of the image.\n\n</details>", "H-F1")

# %% tags=["remove-input"]
rows_by = {(r.choice, r.value): r for r in table_c1.itertuples()}
ex3 = rows_by[("target_wall_m", "1 m")]
ex4 = rows_by[("eccentricity", "penalise")]
say("<details><summary>Answers 3 and 4</summary>\n\n"
    "3. At 1 m from the wall the persistent controller reaches the target in "
    "{r3:.0%} of the runs (centroid lost in {c3:.0%}), against {pers_reach:.0%} at our 2 m: "
    "close to the wall the view of the gap between the clusters holds too few points, so a "
    "turn towards the target's side is fatal, and eq 1 becomes nearly isotropic.\n\n"
    "4. The circle is completed in {r4:.0%} of the runs (ours {pers_circle:.0%}): penalising "
    "eccentricity prefers the view whose points sit in the middle of the image, so the robot "
    "keeps facing a cluster instead of swinging to the other one. Table 1's printed goodness "
    "follows only with the reward, so this is not the paper's method.\n\n</details>",
    {"r3": ex3.pers_reach, "c3": ex3.cent_lost_reach, "r4": ex4.pers_circle}, "H-C1")

# %% [markdown]
# ## Reproduction table
#
# Each row below is rendered from its rule in `data/reference/H.json` (the criterion column
# states it) and the results recorded above (`results/H-*.json`); no verdict is typed. The
# control column gives the verdict the same rule gives the negative control's results
# (`results/control/H-*.json`); the cause column, for a partly or not reproduced row, names
# the deciding experiment and its number. Rules changed after seeing results say what they
# were in the explanation ("Rule changed after seeing results").

# %% tags=["hide-input"]
write_claims("H")
rows_h = render_rows("H")
rows_h[["item", "paper", "ours", "verdict", "control"]]

# %%
rows_h[["item", "criterion", "cause", "explanation"]]

# %% tags=["hide-input"]
# NBVAL_CHECK_OUTPUT
summary = {
    "H-M1 noise-free position error < 1e-6 m": m1["pos_err_noisefree_m"] < 1e-6,
    "H-M1 median position error, 1 px (cm)": round(100 * m1["median_pos_err_1px_m"], 1),
    "H-F2 scenario 1 start l/m/r (deg)": [round(f2[f"s1_start_{k}"]) for k in "lmr"],
    "H-F2 scenario 2 start l/m/r (deg)": [round(f2[f"s2_start_{k}"]) for k in "lmr"],
    "H-F3 e peak / d peak / crossing (m)": [round(f3[k], 2) for k in
                                            ("dist_e_peak", "dist_d_peak", "dist_crossing")],
    "H-F3 offsets with the paper's behaviour": f3["n_offsets_paper"],
    "H-T1 recomputed S1 l/m/r": [round(tr[f"t1_s1_{k}"], 3) for k in "lmr"],
    "H-T1 recomputed S2 l/m/r": [round(tr[f"t1_s2_{k}"], 3) for k in "lmr"],
    "H-T1 printed values that follow (of 6)": tr["n_follow"],
    "H-T1-sim ours S1 f l/m/r": [round(t1s[f"s1_f_{k}"], 2) for k in "lmr"],
    "H-T1-sim ours S2 f l/m/r": [round(t1s[f"s2_f_{k}"], 2) for k in "lmr"],
    "H-F4 views with d > 1": f"{f4['n_views_d_gt1']}/{f4['n_views']}",
    "H-WPG ZMP inside every QP solution": wpg_res["min_zmp_margin_m"] >= -1e-6,
    "H-F1 localized of first 8 / all (%)": (f1["localized_first"],
                                             round(100 * f1["frac_localized"])),
    "H-F1 lost after, first 8 (m)": round(f1["lost_mean_first_m"], 2),
    "H-F1 localized without slip / PTAM map (%)": (round(100 * f1["noslip_frac_localized"]),
                                                    round(100 * f1["ptam_frac_localized"])),
    "H-F7 persistent ok / centroid lost (of 4)": (f7["pers_success"], f7["cent_lost"]),
    "H-C1 persistent reach / circle (%)": (round(100 * c1["pers_reach"]),
                                           round(100 * c1["pers_circle"])),
    "H-C1 centroid lost reach / circle (%)": (round(100 * c1["cent_lost_reach"]),
                                              round(100 * c1["cent_lost_circle"])),
    "H-C1 losses: winner change / flip / leaving": (c1["loss_winner"], c1["loss_flip"],
                                                     c1["loss_leaving"]),
    "sweep: settings reproducing H-C1 / H-F7": (sw["c1_open_reproduced"],
                                                 sw["f7_open_reproduced"]),
    "verdicts": dict(zip(rows_h["item"], rows_h["verdict"], strict=True)),
}
for key, value in summary.items():
    print(f"{key:42s} {value}")
