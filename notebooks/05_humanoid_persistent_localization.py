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

# %% tags=["hide-input"]
# %matplotlib inline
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
from repro.humanoid.directions import promising_directions, walking_plane
from repro.humanoid.evaluate import SIDES
from repro.humanoid.localization import LOST_MIN_POINTS, PIXEL_SIGMA, observe
from repro.plotting import humanoid as HP
from repro.plotting.common import savefig
from repro.reference import check, check_spread, record
from repro.runner import scaled
from repro.sensors import Camera

plt.rcParams["figure.dpi"] = 80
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
pts1, pts2 = H.scenario_points(world, 1), H.scenario_points(world, 2)
image = Camera(width=cam.width, height=cam.height, fov_deg=cam.hfov_deg).render(
    world, pose0, eye_height=cam.eye_height)
idx0, uv0 = observe(world, pts1, pose0, cam, None, sigma_px=0.0)
fig = HP.plot_setting(world, pose0, pts2[len(pts1):], image, uv0, 1.0)
savefig(fig, "H-world_setting", dpi=80)
plt.show()
print(f"scenario 1: {len(pts1)} map points, scenario 2: {len(pts2)}; visible from the start: "
      f"{len(idx0)}")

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
savefig(fig, "H-M1_pnp_errors", dpi=80)
plt.show()

# %% tags=["hide-input"]
check("H-M1/pos_err_noisefree_m", m1["pos_err_noisefree_m"])
check_spread("H-M1/median_pos_err_1px_m", pnp.loc[pnp.sigma_px == 1, "pos_err_m"])
check_spread("H-M1/median_pos_err_4px_m", pnp.loc[pnp.sigma_px == 4, "pos_err_m"])
check("H-M1/n_visible_start", m1["n_visible_start"])
record("H-M1", m1)

# %% [markdown]
# With the 58 points visible 4 m away, 1 px of noise moves the estimate by less than a
# centimetre (median), mostly sideways together with a small heading error: through a
# 61° field of view a small turn and a sideways shift look alike. The five noise levels
# share one noise draw scaled by sigma, so the error grows linearly with it; the RANSAC
# threshold (4 sigma, at least 4 px) keeps every correct match, and nothing is lost at these
# noise levels. The tests (`tests/humanoid/test_localization.py`) add random poses, gross
# outliers and the lost cases.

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
# of the march and the robot after having approximately walked 1 m", in scenario 1 (the map)
# and scenario 2 (100 random points added to the right), with the three directions dashed.
# The paper: in scenario 1 "the three promising directions lead to walking orientations
# towards the most concentrated number of 3-D points"; in scenario 2 "the richness in 3-D
# information determines new orientations". Our second situation is 1 m straight ahead of
# the start.
#
# The rule (stated before the run, `data/reference/H.json`): reproduced if in scenario 1
# $\theta_l$ points into the left cluster and $\theta_r$ into the right one (its angle within
# the angular extent of the cluster's points) in both situations, and in scenario 2
# $\theta_m$ and $\theta_r$ both turn to the right (smaller angle) in both situations; partly
# if one of the two holds.

# %%
f2 = registry.compute("H-F2", cfg)
dirs = H.directions_in_scenarios(cfg)
print(dirs.round(1).to_string(index=False))
panels = []
for sit, pose in H.situations(cfg, world).items():
    for sc, pts in ((1, pts1), (2, pts2)):
        X, _ = walking_plane(pts, pose, cam.eye_height)
        panels.append((f"scenario {sc}, {'start' if sit == 'start' else 'after 1 m'}", X,
                       promising_directions(X)))
fig = HP.plot_directions(panels)
savefig(fig, "H-F2_directions", dpi=80)
plt.show()

# %% tags=["hide-input"]
print(f2)
for key in ("s1_start_l", "s1_start_m", "s1_start_r", "s2_start_m", "s2_start_r"):
    check(f"H-F2/{key}", f2[key])
check("H-F2/clusters_hit", f2["clusters_hit"])
check("H-F2/right_shift", f2["right_shift"])
record("H-F2", f2)

# %% [markdown]
# In scenario 1 the middle direction points between the clusters, at the blank wall, and
# the two side directions at the clusters themselves: the principal direction alone is not
# the place to go, which is the paper's reason for evaluating three candidates (sec. 4,
# "the principal direction cannot simply be considered the most suitable"). Scenario 2's
# points pull the middle and right directions to the right. The cluster test is partly by
# construction (we built a two-cluster room); the rotation to the right is the method's
# response to the added points.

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
# available. `data/worlds/humanoid_object.json` has an object on the floor, 0.5 m wide,
# 0.3 m deep and 0.6 m tall, with 230 points on the faces a robot walking towards it sees
# (front and sides). The camera is the robot's (eye height 0.50 m, horizontal axis: "the
# robot's virtual camera", Fig. 3 caption) and walks straight at the cloud's centroid; the
# distance is measured on the floor. 180 poses from 2.00 m to 0.21 m (2 m to 0.2 m in 1 cm
# steps would be 181). "Normalised" is eq 7's normalisation: each criterion's column over
# the 180 views scaled to unit length; (c) multiplies by the weights.
#
# The rule: reproduced if $e$ peaks at a larger distance than $d$, $p$ at the $d$ peak is at
# least 90% of its maximum, and $p$ at the last pose is at most 80% of $p$ at the $d$ peak;
# partly if the first or the other two hold.

# %%
f3 = registry.compute("H-F3", cfg)
app, cloud, app_views = H.approach(cfg)
obj_poses = np.column_stack([np.full(len(app), cloud[:, 0].mean()),
                             cloud[:, 1].mean() - app["distance_m"], np.full(len(app), 0)])
fig = HP.plot_weights(app, f3, cloud, app_views, obj_poses, cam.image_size, cam.eye_height)
savefig(fig, "H-F3_weights", dpi=80)
plt.show()
print({k: round(v, 3) for k, v in f3.items()})

# %% tags=["hide-input"]
check("H-F3/dist_e_peak", f3["dist_e_peak"])
check("H-F3/dist_d_peak", f3["dist_d_peak"])
check("H-F3/dist_crossing", f3["dist_crossing"])
check("H-F3/p_at_d_peak_frac", f3["p_at_d_peak_frac"])
check("H-F3/p_last_over_d_peak", f3["p_last_over_d_peak"])
record("H-F3", f3)

# %% [markdown]
# As the camera approaches, the object grows in the image and sinks below its centre (the
# cloud's centroid is about 0.2 m below the eye): eccentricity and dispersion both rise.
# From about 1.1 m the bottom of the object leaves the image; eccentricity peaks soon after
# and then falls, because the visible part is the upper, more central one, while dispersion
# goes on growing with the object's width until the object fills the image, at under
# half a metre. So eccentricity peaks first, as in the
# paper, but our population does not wait for the dispersion peak: it falls as soon as the
# object's bottom edge is cut, long before dispersion peaks. With the camera at the robot's
# eye height and the object on the floor, the lower image border cuts the cloud first; a
# cloud centred on the optical axis would be cut on all sides at once, later, nearer the
# dispersion peak. We do not know the paper's geometry and did not tune ours to match it.
# The three views still show the paper's argument: the view of maximum dispersion has lost
# almost half of its points, population alone would prefer the far views, and eccentricity
# and dispersion together favour a middle distance, hence the weights 0.5, 0.4, 0.1.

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

# %% [markdown]
# Number by number (printed vs recomputed from the printed $e$, $d$, $p$):
#
# * scenario 1: left 0.51 vs 0.507, middle 0.76 vs 0.763, right 0.38 vs 0.385: all three
#   follow;
# * scenario 2: right 0.62 vs 0.620 follows; **left 0.69 vs 0.661** and **middle 0.39 vs
#   0.405** do not, not even with every input moved within its printing precision (left can
#   reach at most 0.663, middle no less than 0.403);
# * the winners do not change: middle in scenario 1, left in scenario 2 (0.661 against
#   0.620 for the right);
# * no single printed input of scenario 2, changed alone, makes all three of its printed
#   goodness values follow, so the discrepancy is not one misprinted criterion.
#
# The cells above print these numbers from the computation; the sentences here repeat them
# for reading and the reproduction-table row is rendered from the recorded values.

# %% tags=["hide-input"]
tr = registry.compute("H-T1", cfg)
for key in ("t1_s1_l", "t1_s1_m", "t1_s1_r", "t1_s2_l", "t1_s2_m", "t1_s2_r"):
    check(f"H-T1/{key}", tr[key])
check("H-T1/n_follow", tr["n_follow"])
check("H-T1/n_recomputed", tr["n_recomputed"])
record("H-T1", tr)

# %% [markdown]
# ### The same table on our scenarios
#
# Now eqs 4-7 on our two scenarios, from the start pose, horizon 1 m. The paper: "Scenario 1
# has little trouble to determine the middle orientation as the best fit", while in
# scenario 2 a side direction wins ("the left orientation is chosen as the best over a
# (nearly as good) right orientation"). Which side wins depends on where the added points
# lie, so the rule is: reproduced if scenario 1 picks the middle and scenario 2 does not;
# partly if one of the two.

# %%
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
savefig(fig, "H-T1_goodness", dpi=80)
plt.show()

# %% tags=["hide-input"]
t1s = registry.compute("H-T1-sim", cfg)
for key in ("s1_f_l", "s1_f_m", "s1_f_r", "s2_f_l", "s2_f_m", "s2_f_r"):
    check(f"H-T1-sim/{key}", t1s[key])
record("H-T1-sim", t1s)

# %% [markdown]
# In scenario 1 the middle view sees the inner edge of the left cluster off to one side: few
# points (33) but a large eccentricity (250 px), and because eq 7 rewards eccentricity the
# middle direction wins, as in the paper, though for a reason one would not wish for. The
# side views look straight at a cluster (small eccentricity, more points, the left one the
# largest dispersion). In scenario 2 the right view has the added points spread over the
# image: the largest dispersion and population, and it wins narrowly over the middle.

# %% [markdown]
# ## H-F4 · The predicted views (Fig. 4)
#
# The views behind the table: rows left, middle, right; columns scenario 1 and 2; the dashed
# red line is the eccentricity (image centre to the mean point), the blue ellipse the
# dispersion (semi-axes the square roots of the eigenvalues of $\mathbf U^T \mathbf U$,
# clipped at the image border). The paper: "the ellipse only appears partially because, for
# the cases shown in the figure, it is bigger than the image size". The rule: reproduced if
# the ellipse's area exceeds the image's ($d > 1$) in all six views; partly in at least half.

# %%
fig = HP.plot_predicted_views({f"scenario {sc}": ev for sc, ev in evals.items()},
                              cam.image_size)
savefig(fig, "H-F4_predicted_views", dpi=80)
plt.show()
f4 = registry.compute("H-F4", cfg)
print(f4)

# %% tags=["hide-input"]
check("H-F4/n_views_d_gt1", f4["n_views_d_gt1"])
check("H-F4/n_views", f4["n_views"])
record("H-F4", f4)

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
# Left: six steps of the QP walking forward at 0.1 m/s and turning at 0.1 rad/s from the
# third second: footprints with their ZMP rectangles, the ZMP (red) and the CoM (black).
# Right: preview control on a sequence of given footsteps (lateral axis). The rule (method
# check): every QP solution keeps the ZMP in its rectangles (slack >= -1e-6 m, DAQP's
# tolerance) and the preview ZMP settles on the reference within 1 mm.

# %%
wcfg = HW.WalkConfig()
wpg_res = registry.compute("H-WPG", wcfg)
demo = HW.wpg_demo(n_samples=48, v=(0.1, 0.0), yaw_rate=0.0)
prev = HW.preview_demo()
fig = HP.plot_wpg(demo, prev)
savefig(fig, "H-WPG_zmp_com", dpi=80)
plt.show()
print({k: (round(v, 5) if isinstance(v, float) else v) for k, v in wpg_res.items()})

# %% tags=["hide-input"]
check("H-WPG/min_zmp_margin_m", wpg_res["min_zmp_margin_m"])
check("H-WPG/preview_settled_err_m", wpg_res["preview_settled_err_m"])
check("H-WPG/a33", wpg_res["a33"])
check("H-WPG/walk_m", wpg_res["walk_m"])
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
# ours gives about -13 deg of yaw over 1 m (13 steps) with a spread of about 5 deg between
# walks. The camera sits above the CoM at NAO's eye height with the torso's yaw (the head is
# locked, sec. 3). At each landing the robot localizes by PnP from the noisy projections of
# the visible map points (part 1, lost below 20 points).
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

# %% [markdown]
# ## H-F1 · Open-loop straight walks with slippage (Fig. 1)
#
# The robot starts 4 m from the wall facing it (parallel to the y axis) and walks 1 m
# straight ahead open loop; its map is the left cluster of the room (the paper's Fig. 1 map
# has its points on the left). It localizes at every step and we record whether it stays
# localized and, if not, its distance from the start when first lost. Eight walks (the first
# eight seeds), then more walks in groups of eight.
#
# The rule (result): reproduced if at most 2 of the first 8 walks stay localized, at most
# 25% of all walks do, and the mean loss distance of the first 8 is within 0.11 m of the
# paper's 0.77 m; partly if at most 25% of all walks stay localized or the mean loss
# distance of all walks is within 0.11 m of 0.77 m.

# %%
f1_cfg = HW.walk_config()
n_f1 = scaled(24)
f1 = registry.compute("H-F1", f1_cfg)
df_f1 = H2.f1_walks(f1_cfg, n_f1)  # the same walks (memoised), for the figure and the checks
print({k: (round(v, 3) if isinstance(v, float) else v) for k, v in f1.items()})

# %%
seeds_f1 = df_f1["seed"].tolist()[:8]
runs_f1 = [HW.closed_loop_example(f1_cfg, s)[0] for s in seeds_f1]
fig = HP.plot_open_loop(runs_f1, HW.left_cluster_points(H.room()),
                        df_f1["localized"].tolist()[:8])
savefig(fig, "H-F1_open_loop_walks", dpi=80)
plt.show()

# %% tags=["hide-input"]
check("H-F1/n_walks", f1["n_walks"])
check("H-F1/n_visible_start", f1["n_visible_start"])
first8, lost_f1 = df_f1.iloc[:8], df_f1[~df_f1["localized"]]
check_spread("H-F1/localized_first_share", first8["localized"])
check_spread("H-F1/frac_localized", df_f1["localized"])
check_spread("H-F1/lost_mean_first_m", first8[~first8["localized"]]["lost_distance_m"])
check_spread("H-F1/lost_mean_m", lost_f1["lost_distance_m"])
check_spread("H-F1/lateral_end_mean_m", df_f1["lateral_end_m"])
check_spread("H-F1/yaw_end_mean_deg", df_f1["yaw_end_deg"])
# the same walk with the slip at its mean (no spread): a deterministic drift, so a changed
# slippage or walking constant shows even where the spread over 24 walks would hide it
mean_slip = HW.walk_config(slippage=type(f1_cfg.slippage)(
    mu_theta=f1_cfg.slippage.mu_theta, sigma_theta=0.0, mu_side=f1_cfg.slippage.mu_side,
    sigma_side=0.0))
walk_mean_slip = HW.open_loop_trial(mean_slip, 0)
check("H-F1/mean_slip_yaw_end_deg", walk_mean_slip["yaw_end_deg"])
check("H-F1/mean_slip_lateral_end_m", walk_mean_slip["lateral_end_m"])
record("H-F1", f1)

# %% [markdown]
# ## H-F7 · Target reaching and circle tracking (Fig. 7)
#
# The whole two-cluster map; the robot starts 4 m from the wall between the clusters,
# initialised facing the left or the right cluster. Tasks: reach the target at (4, 4.5)
# (2.5 m ahead, 1.5 m before the wall), and follow the circle of radius 1 m centred at
# (4, 3) through the start, counter-clockwise, with the target 3 deg ahead of the robot
# (one lap, at most 300 s: the robot walks partly sideways, facing the map points rather
# than the tangent, and NAO's sideways steps are short). **Reconstruction:** the paper
# gives neither the target nor the circle; ours
# keep the robot inside the room and bring it close enough to the wall that the view of
# the gap between the clusters has too few points. Trajectories of the first seed with
# orientation arrows every 20 positions (WPG samples), as in Fig. 7; the centroid is the
# star.
#
# The rule (result): reproduced if all four persistent runs (two tasks x two
# initialisations) succeed and all four centroid runs are lost; partly if at least two of
# each.

# %%
f7 = registry.compute("H-F7", wcfg)
runs_f7, pts_all = H2.f7_runs(wcfg), H.room().map_points
fig = HP.plot_fig7(runs_f7, pts_all, {"reach": HW.REACH_TARGET,
                                       "circle": (HW.CIRCLE["centre"], HW.CIRCLE["radius"])},
                   pts_all[:, :2].mean(axis=0))
savefig(fig, "H-F7_trajectories", dpi=80)
plt.show()

# %%
f7

# %% tags=["hide-input"]
check("H-F7/pers_success", f7["pers_success"])
check("H-F7/cent_lost", f7["cent_lost"])
record("H-F7", f7)

# %% [markdown]
# ## H-C1 · Counts over seeds
#
# Each task and controller over `scaled(20)` seeds (slippage and pixel noise from the
# seed), the initialisation alternating left/right with the seed's parity. Success = the
# target reached (reach) or the lap completed (circle) without being lost.
#
# The rule (result): reproduced if persistent succeeds in >= 90% of the runs of each task
# and centroid is lost in >= 90% of each; partly if in at least one task persistent's
# success rate exceeds centroid's by at least 30 points.

# %%
n_c1 = scaled(20)
c1 = registry.compute("H-C1", wcfg)
df_c1 = H2.c1_runs(wcfg, n_c1)  # the same runs (memoised), for the checks
df_c1.groupby(["task", "controller"])[["success", "lost"]].mean()

# %% tags=["hide-input"]
check("H-C1/n_seeds", c1["n_seeds"])
for (task, ctl), d in df_c1.groupby(["task", "controller"]):
    pre = "pers" if ctl == "persistent" else "cent"
    check_spread(f"H-C1/{pre}_success_{task}", d["success"])
    check_spread(f"H-C1/{pre}_lost_{task}", d["lost"])
check_spread("H-C1/cent_lost_dist_m",
             df_c1[(df_c1["controller"] == "centroid") & df_c1["lost"]]["net_m"])
record("H-C1", c1)
c1

# %% [markdown]
# ### What the counts show
#
# Read with the rows of the reproduction table below. The centroid controller faces the gap
# between the two clusters, so as it approaches the wall the view empties and it is lost,
# as in the paper's Fig. 7c and f. Algorithm 1 keeps a cluster in view while it walks
# towards it, but it has no memory: when the goodness of the *other* cluster's direction
# becomes the largest, the robot turns towards it at its top yaw rate and the view sweeps
# the empty gap between the clusters for a few steps. The H-C1 row gives the share of the
# persistent losses that follow such a jump of the chosen direction. In the paper's room
# the clusters may be closer in angle, or PTAM's map may grow into the gap while the robot
# walks (our map is fixed); neither can be checked from the text. The paper gives no gains
# for the turn ($\lambda_\theta$, $\omega$ limit); ours were set before the runs and not
# changed. Two settings were changed after a first smoke run of one seed, both because the
# circle could not be completed, not to change a verdict: $\lambda$ from 1 to 2 1/s (so
# the target 3 deg ahead asks for the top speed) and the circle's time limit from 150 to
# 300 s.
# The part 2 rules in `data/reference/H.json` were written after that smoke run (one seed
# of each walk, which already showed the early H-F1 losses) and before any count over
# seeds; they were not changed afterwards.
#
# For H-F1, our open-loop walks are lost much sooner than the paper's 0.77 m: the left
# cluster seen from the start gives only a few more points than the lost threshold of 20
# (the H-F1 row states how many), so a few degrees of drift to the right are enough.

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
# ## Reproduction table
#
# Each row below is rendered from a rule written in `data/reference/H.json` before the runs
# and the results recorded above (`results/H-*.json`); no verdict is typed. The rules:
#
# * **H-M1** (method check, n/a): noise-free PnP returns the pose to 1e-6 m and 1 px noise
#   gives a median position error below 5 cm; otherwise the row refuses to render.
# * **H-F2** (result): reproduced if both side directions point into their clusters in
#   scenario 1 in both situations and scenario 2 turns $\theta_m$ and $\theta_r$ right in
#   both; partly if one of the two.
# * **H-F3** (result): reproduced if eccentricity peaks farther than dispersion, the
#   population at the dispersion peak is >= 90% of its maximum and the population at the
#   last pose <= 80% of that; partly if the first or the other two.
# * **H-T1** (method check, n/a): the paper's goodness recomputed from its printed criteria;
#   the row states how many printed values follow, which do not and whether the winner
#   changes.
# * **H-T1-sim** (result): reproduced if scenario 1 picks the middle and scenario 2 does
#   not; partly if one of the two.
# * **H-F4** (result): reproduced if $d > 1$ in all six predicted views; partly in at least
#   half.
# * **H-WPG** (method check, n/a): every QP solution keeps the ZMP in its support rectangles
#   (slack >= -1e-6 m), preview control settles within 1 mm, and the model uses A[2,2] = 1.
# * **H-F1** (result): reproduced if <= 2 of the first 8 open-loop walks stay localized,
#   <= 25% of all walks do, and the mean loss distance of the first 8 is within 0.11 m of
#   0.77 m; partly if <= 25% of all walks stay localized or the mean loss distance of all
#   walks is within 0.11 m of 0.77 m.
# * **H-F7** (result): reproduced if all 4 persistent runs of the first seed succeed and all
#   4 centroid runs are lost; partly if >= 2 of each.
# * **H-C1** (result): reproduced if persistent succeeds in >= 90% and centroid is lost in
#   >= 90% of the runs of each task; partly if persistent's success rate exceeds centroid's
#   by >= 30 points in at least one task.

# %% tags=["hide-input"]
write_claims("H")
rows_h = render_rows("H")
rows_h[["item", "paper", "ours", "verdict"]]

# %%
rows_h[["item", "criterion", "explanation"]]

# %% tags=["hide-input"]
# NBVAL_CHECK_OUTPUT
summary = {
    "H-M1 noise-free position error < 1e-6 m": m1["pos_err_noisefree_m"] < 1e-6,
    "H-M1 median position error, 1 px (cm)": round(100 * m1["median_pos_err_1px_m"], 1),
    "H-F2 scenario 1 start l/m/r (deg)": [round(f2[f"s1_start_{k}"]) for k in "lmr"],
    "H-F2 scenario 2 start l/m/r (deg)": [round(f2[f"s2_start_{k}"]) for k in "lmr"],
    "H-F3 e peak / d peak / crossing (m)": [round(f3[k], 2) for k in
                                            ("dist_e_peak", "dist_d_peak", "dist_crossing")],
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
    "H-F7 persistent ok / centroid lost (of 4)": (f7["pers_success"], f7["cent_lost"]),
    "H-C1 persistent reach / circle (%)": (round(100 * c1["pers_reach"]),
                                           round(100 * c1["pers_circle"])),
    "H-C1 centroid lost reach / circle (%)": (round(100 * c1["cent_lost_reach"]),
                                              round(100 * c1["cent_lost_circle"])),
    "verdicts": dict(zip(rows_h["item"], rows_h["verdict"], strict=True)),
}
for key, value in summary.items():
    print(f"{key:42s} {value}")
