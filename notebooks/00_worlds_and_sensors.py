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
# # 00 · Worlds and sensors
#
# Every experiment in this companion runs in a simulated 2-D world: a [pymunk](https://www.pymunk.org)
# space stepped at a fixed time step, with walls, doors, ceiling lights, posters, desk objects
# and walking people. The sensors the five papers use are built on that world:
#
# * a **laser range finder** (Kluge's wheelchair: 361 beams over 180°) and short **infrared**
#   beams (Martín's legged robot) by ray casting;
# * a **camera** that renders real RGB images by casting one ray per image column, either a
#   pinhole camera (Martín, Porta) or a 360° panorama (Kröse);
# * **3-D map points** on wall surfaces projected with a pinhole model, as the humanoid paper's
#   visual localization needs.
#
# This notebook tours the three shared worlds, takes a scan, renders images, projects map
# points and shows that the same seed gives the same run. Items here are the foundation's own
# (prefix **W**); the papers' items start in notebook 01.

# %% tags=["hide-input"]
# %matplotlib inline
import matplotlib.pyplot as plt
import numpy as np

from repro.plotting.common import draw_pose, draw_rays, draw_world, savefig, world_legend_handles
from repro.reference import ROOT, check, check_spread, record
from repro.sensors import Camera, Laser, project_points
from repro.world import load_world

WORLDS = ROOT / "data" / "worlds"
plt.rcParams["figure.dpi"] = 100  # on screen; files are saved at 150 dpi or more

# %% [markdown]
# ## W-F1 · The three worlds from above
#
# A world is a JSON spec in `data/worlds/` (format at the top of `repro/world/spec.py`). The
# spec is validated on load; a malformed file stops with one line naming the file, the field
# and the problem (try `python -m repro world check FILE`). Three worlds are shared:
#
# * **corridor**: a 20 m office corridor with doors on both sides (closed doors solid, open ones
#   dotted), ceiling lights every 2.5 m, two rooms behind doors and two people walking;
# * **room**: a 6 × 4 m office with a desk carrying movable objects, posters and a plant;
# * **station**: a 30 × 16 m concourse with pillars and twenty pedestrians, some standing.

# %%
corridor = load_world(WORLDS / "corridor.json", seed=0)
room = load_world(WORLDS / "room.json", seed=0)
station = load_world(WORLDS / "station.json", seed=0)

fig = plt.figure(figsize=(8.5, 7.0), layout="constrained")
top, bottom, key = fig.subfigures(3, 1, height_ratios=[1.0, 1.05, 0.26])
ax_c = top.subplots()
ax_r, ax_s = bottom.subplots(1, 2, width_ratios=[1, 1.6])
for ax, w in zip((ax_c, ax_r, ax_s), (corridor, room, station), strict=True):
    draw_world(w, ax, map_points=True)
    ax.set_title(f"{w.name}: {len(w.segments())} surfaces, {len(w.people)} people")
key.legend(handles=world_legend_handles((corridor, room, station), map_points=True),
           loc="center", ncol=4, frameon=False)
savefig(fig, "W-F1_worlds")

# %% [markdown]
# ## W-F2 · A laser scan in the station
#
# The laser casts 361 beams over 180° at 0.5° spacing from 0.4 m above the floor, with 1 cm
# Gaussian range noise from a seeded generator. Beams without a return read the maximum range
# (8 m, drawn faint). People and pillars are cylinders; the robot sees their front arcs.
#
# **Ray casting** (`repro/sensors/raycast.py`). Beam $k$ leaves the sensor at $\mathbf o =
# (x, y)$ in the direction $\mathbf d_k = (\cos(\theta + \alpha_k), \sin(\theta + \alpha_k))$,
# $\alpha_k$ from $-90°$ (right) to $+90°$ (left). It meets the wall segment $\mathbf a \to
# \mathbf b$ ($\mathbf e = \mathbf b - \mathbf a$) where $\mathbf o + t\,\mathbf d_k = \mathbf a +
# u\,\mathbf e$, i.e. with $\mathbf d \times \mathbf e = d_x e_y - d_y e_x$,
#
# $$t = \frac{(\mathbf a - \mathbf o) \times \mathbf e}{\mathbf d_k \times \mathbf e}, \qquad
#   u = \frac{(\mathbf a - \mathbf o) \times \mathbf d_k}{\mathbf d_k \times \mathbf e}, \qquad
#   \text{a hit if } t > 0,\ 0 \le u \le 1,$$
#
# and a person or pillar of centre $\mathbf c$ and radius $r$ where $\lVert \mathbf o +
# t\,\mathbf d_k - \mathbf c \rVert = r$: $t = -b - \sqrt{b^2 - q}$ with $b = (\mathbf o - \mathbf
# c) \cdot \mathbf d_k$, $q = \lVert \mathbf o - \mathbf c \rVert^2 - r^2$. The range is the
# nearest hit, $\rho_k = \min(t_{\min}, \rho_{\max})$, plus $\mathcal N(0, \sigma^2)$ for a
# beam that returned (clipped to $[0, \rho_{\max}]$); its end point is $\mathbf o + \rho_k
# \mathbf d_k$.

# %%
pose = np.array([3.0, 8.0, 0.0])
station.step(40)  # two seconds of walking
laser = Laser(fov_deg=180, n_beams=361, max_range=8.0, sigma=0.01)
ranges, angles = laser.scan(station, pose, np.random.default_rng(1))
points = laser.points(ranges, angles, pose)

fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 8), height_ratios=[1.6, 1], layout="constrained")
draw_world(station, ax1, lights=False)
draw_rays(ax1, pose, ranges, angles, max_range=laser.max_range, every=4)
ax1.scatter(points[:, 0], points[:, 1], s=3, color="k", zorder=4)
draw_pose(ax1, pose)
ax1.set_title("361-beam scan from the robot (red arrow)")
ax2.plot(np.degrees(angles), ranges, ".", ms=3)
ax2.set_xlabel("beam angle (deg, left positive)")
ax2.set_ylabel("range (m)")
ax2.set_title("the same scan as range vs angle")
savefig(fig, "W-F2_laser_scan")

# %% [markdown]
# ## W-F3 · Rendered camera images
#
# The camera casts one ray per column. Each surface the ray crosses covers the rows between its
# bottom and top heights at its depth; a z-buffer over surfaces, ceiling and floor picks what
# each pixel sees. Walls are shaded by distance and orientation and carry textures; doors show
# in their colour; ceiling lights are bright discs on the ceiling plane. The result is a
# `numpy.uint8` RGB image that OpenCV processes like any photograph.
#
# **The pinhole camera** (`repro/sensors/camera.py`), $W \times H$ pixels, horizontal field of
# view $\varphi$: focal length $f = (W/2) / \tan(\varphi / 2)$ pixels, principal point $c_x =
# (W-1)/2$, $c_y = (H-1)/2$. Column $u$ casts the ray at the angle
#
# $$\alpha_u = \arctan\frac{c_x - u}{f}$$
#
# left of the optical axis (a panorama: $\alpha_u = (c_x - u)\,2\pi / W$). A surface hit at
# distance $t$ along that ray lies at depth $D = t \cos\alpha_u$ along the optical axis
# ($D = t$ for the panorama), and a point of it at height $z$ appears in row
#
# $$v = c_y - f_v\,\frac{z - h_{eye}}{D},$$
#
# $f_v = f$ for the pinhole ($(H/2)/\tan(\varphi_v/2)$ for the panorama's vertical field
# of view $\varphi_v$). The surface fills the rows between its top and bottom heights; the
# nearest $D$ wins each pixel (the z-buffer).

# %%
views = [
    ("corridor, pinhole 90°", corridor, (0.6, 1.0, 0.0), Camera(160, 120, fov_deg=90)),
    ("room, pinhole 90°", room, (1.0, 1.2, 0.2), Camera(160, 120, fov_deg=90)),
    ("station, pinhole 90°", station, (3.0, 8.0, 0.0), Camera(160, 120, fov_deg=90)),
]
panos = [
    ("corridor, panorama 360°", corridor, (6.0, 1.0, 0.0)),
    ("room, panorama 360°", room, (3.0, 2.0, 0.0)),
]
fig, axes = plt.subplots(2, 3, figsize=(8.5, 4.8), layout="constrained")
images = {}
for ax, (title, w, p, cam) in zip(axes[0], views, strict=True):
    images[title] = cam.render(w, p, eye_height=0.5)
    ax.imshow(images[title])
    ax.set_title(title, fontsize=9)
    ax.axis("off")
pano_cam = Camera(256, 64, panoramic=True, vfov_deg=70)
for ax, (title, w, p) in zip(axes[1, :2], panos, strict=True):
    images[title] = pano_cam.render(w, p, eye_height=0.5)
    ax.imshow(images[title])
    ax.set_title(title, fontsize=9)
    ax.axis("off")
axes[1, 2].imshow(Camera(160, 120, fov_deg=90).render(room, (1.0, 1.2, 0.2), eye_height=0.5,
                                                       pan=np.radians(-60)))
axes[1, 2].set_title("room, camera panned 60° right", fontsize=9)
axes[1, 2].axis("off")
savefig(fig, "W-F3_camera_images")

# %% [markdown]
# ## W-F4 · Projecting 3-D map points
#
# Map points live on wall surfaces (2-D position plus a height). `project_points` builds the
# OpenCV extrinsics of the camera (x right, y down, z forward), projects with
# `cv2.projectPoints`, and keeps the points that are in front of the camera, inside the image
# and not hidden behind a surface. Drawn over the rendered image, the visible points sit on the
# walls they belong to.
#
# **Projection** (`repro/sensors/projection.py`, OpenCV's model). For a camera at $(x, y,
# h_{eye})$ looking along $\phi = \theta + \text{pan}$, the camera axes in world coordinates are
# right $= (\sin\phi, -\cos\phi, 0)$, down $= (0, 0, -1)$ and forward $= (\cos\phi,
# \sin\phi, 0)$, the rows of $R$, and $\mathbf t = -R\,(x, y, h_{eye})^T$. A map point $\mathbf
# X$ goes to
#
# $$\mathbf X_c = R\mathbf X + \mathbf t, \qquad
#   \begin{pmatrix} u \\ v \\ 1 \end{pmatrix} = \frac1{Z_c} K \mathbf X_c, \qquad
#   K = \begin{pmatrix} f & 0 & c_x \\ 0 & f & c_y \\ 0 & 0 & 1 \end{pmatrix},$$
#
# and is visible if $Z_c > 0$, $(u, v)$ lies in the image, and no surface crosses the line of
# sight before the point (a ray cast as above, with the line of sight's height compared with
# the surface's bottom and top where it meets it).

# %%
cam = Camera(160, 120, fov_deg=90)
cpose = (1.0, 1.0, 0.0)
img = cam.render(corridor, cpose, eye_height=0.5)
uv, visible = project_points(corridor, corridor.map_points, cpose, cam.K, (160, 120),
                             eye_height=0.5)
fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6.8), height_ratios=[1.2, 1],
                               layout="constrained")
ax1.imshow(img)
ax1.scatter(uv[visible, 0], uv[visible, 1], s=10, facecolor="none", edgecolor="magenta")
ax1.set_title(f"{visible.sum()} of {len(uv)} map points visible")
ax1.axis("off")
draw_world(corridor, ax2, people=False)
ax2.scatter(*corridor.map_points[~visible, :2].T, s=6, color="0.6", label="not visible")
ax2.scatter(*corridor.map_points[visible, :2].T, s=8, color="magenta", label="visible")
draw_pose(ax2, cpose)
ax2.legend(loc="upper right")
savefig(fig, "W-F4_map_point_projection")

# %% [markdown]
# ## W-F5 · Same seed, same run
#
# The crowd and every sensor draw from seeded `numpy` generators and pymunk steps at a fixed
# `dt`, so a run is a function of its seed. Two station runs with seed 7 end bit for bit in the
# same place; seed 8 differs.

# %%
def crowd_run(seed: int, steps: int = 200) -> np.ndarray:
    w = load_world(WORLDS / "station.json", seed=seed)
    track = []
    for _ in range(steps // 10):
        w.step(10)
        track.append([p.position for p in w.people])
    return np.array(track)  # (time, person, xy)


run_a, run_b, run_c = crowd_run(7), crowd_run(7), crowd_run(8)
same_seed_identical = bool(np.array_equal(run_a, run_b))
other_seed_max_diff = float(np.abs(run_a - run_c).max())

fig, ax = plt.subplots(figsize=(8, 4.5))
draw_world(load_world(WORLDS / "station.json"), ax, people=False, lights=False)
for k in range(run_a.shape[1]):
    ax.plot(run_a[:, k, 0], run_a[:, k, 1], "-", color="tab:blue", lw=1.5)
    ax.plot(run_c[:, k, 0], run_c[:, k, 1], "--", color="tab:orange", lw=1)
ax.set_title(f"10 s of walking: seed 7 twice (identical: {same_seed_identical}), "
             "seed 8 dashed")
savefig(fig, "W-F5_determinism")

# %% [markdown]
# ## W-F6 · Robots and their motion noise
#
# Robots are poses moved by commands executed with noise, in the three forms the papers need:
#
# * a **discrete outcome model**: a command ends in one of a few outcomes with fixed
#   probabilities, like Table 1 of Martín et al. (a "go forward" advances 0, 1, 2 or 3 states);
# * **continuous odometry noise** on distance and heading, proportional to the motion;
# * a **systematic slip**, a heading drift per metre walked: the humanoid paper's feet slip
#   to the right.
#
# Below, 200 seeded executions of "walk 1 m in 10 steps", with and without a right-biased slip,
# and the empirical frequencies of a Table-1-style outcome model.

# %%
from repro.world import DiscreteOutcomeModel, OdometryNoise, Robot  # noqa: E402

rng = np.random.default_rng(3)
ends = {}
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(8.5, 3.8), layout="constrained")
for label, noise, color in [("odometry noise", OdometryNoise(0.05, 0.03, 0.0), "tab:blue"),
                            ("noise + slip to the right", OdometryNoise(0.05, 0.03, -0.25),
                             "tab:red")]:
    finals = []
    for _ in range(200):
        robot = Robot((0.0, 0.0, 0.0), noise)
        path = [robot.pose[:2]] + [robot.move(0.1, 0.0, rng)[:2] for _ in range(10)]
        path = np.array(path)
        ax1.plot(path[:, 0], path[:, 1], color=color, alpha=0.08)
        finals.append(path[-1])
    finals = np.array(finals)
    ends[label] = finals
    ax1.scatter(*finals.T, s=4, color=color, label=label)
ax1.set_aspect("equal")
ax1.set_xlabel("x (m)")
ax1.set_ylabel("y (m)")
ax1.legend()
ax1.set_title("200 executions of 'walk 1 m'")
outcome_model = DiscreteOutcomeModel({0: 0.20, 1: 0.60, 2: 0.15, 3: 0.05})
draws = np.array([outcome_model.sample(rng) for _ in range(2000)])
freq = np.bincount(draws, minlength=4) / len(draws)
ax2.bar(np.arange(4) - 0.2, outcome_model.probs, 0.4, label="model")
ax2.bar(np.arange(4) + 0.2, freq, 0.4, label="2000 draws")
ax2.set_xticks(range(4), ["N", "F", "FF", "FFF"])
ax2.set_ylabel("probability")
ax2.legend()
ax2.set_title("discrete outcomes of 'go forward'")
savefig(fig, "W-F6_robot_noise")
slip_mean_y = float(ends["noise + slip to the right"][:, 1].mean())
plain_mean_y = float(ends["odometry noise"][:, 1].mean())

# %% [markdown]
# ## W-F7 · Crowd cost growth
#
# The people are steered by a light social-force model (`repro.world.crowd`): each person
# heads for its goal and is pushed away by everyone within 2 m and by walls within 1 m. The
# reference implementation loops over people in Python; the one the worlds use computes the
# same step with arrays, finding the pairs within the cut-off with a k-d tree, and sums each
# person's forces in the reference's order, so both give the same numbers bit for bit (checked
# below over 40 steps of a 200-person hall, and in the unit tests). Below: time per steering
# step in a hall whose area grows with the crowd (4 m² per person), from 10 to 2,000 people.
# Timings depend on the machine and its load and are not part of the checks.

# %%
from repro.benchmarks.crowd import crowd_world, growth_timings  # noqa: E402
from repro.plotting.crowd import plot_crowd_growth  # noqa: E402
from repro.world.crowd import crowd_velocities, crowd_velocities_reference  # noqa: E402


def steered_positions(steer, make_world, steps=40):
    w = make_world()
    segs = w.segments()
    for _ in range(steps):
        for p, v in zip(w.people, steer(w.people, segs, w.rng, w.dt), strict=True):
            p.body.velocity = (float(v[0]), float(v[1]))
        w.space.step(w.dt)
    return np.array([p.body.position for p in w.people]), w


# every branch of the array version: a 200-person hall (pairs, walls, speed cap), one person
# alone (no pairs), and the station over 20 s (standing people, goals reached and renewed)
crowd_cases = {"200-person hall, 40 steps": (lambda: crowd_world(200, seed=5), 40),
               "1-person hall, 40 steps": (lambda: crowd_world(1, seed=5), 40),
               "station, 400 steps": (lambda: load_world(WORLDS / "station.json", seed=7), 400)}
crowd_same = {}
for name, (make, steps) in crowd_cases.items():
    (fast, w_fast), (ref, _) = (steered_positions(f, make, steps)
                                for f in (crowd_velocities, crowd_velocities_reference))
    crowd_same[name] = bool(np.array_equal(fast, ref))
    print(f"{name}: arrays = reference bit for bit: {crowd_same[name]} "
          f"({sum(p.standing for p in w_fast.people)} standing, "
          f"{sum(p.goal_index > 0 for p in w_fast.people)} reached a goal)")
crowd_arrays_identical = all(crowd_same.values())
growth = growth_timings(min_time=0.05, reference_max=200)
for n, tv, tr in zip(growth["n"], growth["vectorised"], growth["reference"], strict=True):
    print(f"{n:5d} people: arrays {tv * 1e3:7.2f} ms" + ("" if np.isnan(tr) else
                                                         f", reference {tr * 1e3:7.2f} ms"))
savefig(plot_crowd_growth(growth), "W-F7_crowd_cost_growth")

# %% [markdown]
# ## Checks
#
# The values below are regression guards from `data/reference/W.json`: they fail the notebook
# (and `make test`) if the worlds or sensors change behaviour.

# %% tags=["hide-input"]
summary = {
    "station_scan_returns": int(np.sum(ranges < laser.max_range)),
    "station_scan_mean_range_m": float(ranges.mean()),
    "corridor_render_mean_intensity": float(images["corridor, pinhole 90°"].mean()),
    "corridor_visible_map_points": int(visible.sum()),
    "same_seed_identical": same_seed_identical,
    "other_seed_max_diff_m": other_seed_max_diff,
    "slip_mean_lateral_m": slip_mean_y,
    "no_slip_mean_lateral_m": plain_mean_y,
    "crowd_arrays_identical": crowd_arrays_identical,
}
check("W-F2/scan_returns", summary["station_scan_returns"])
check("W-F2/scan_mean_range_m", summary["station_scan_mean_range_m"])
check("W-F3/corridor_mean_intensity", summary["corridor_render_mean_intensity"])
check("W-F4/visible_map_points", summary["corridor_visible_map_points"])
check("W-F5/same_seed_identical", float(summary["same_seed_identical"]))
check("W-F5/other_seed_max_diff_m", summary["other_seed_max_diff_m"])
# the seed-7 run is deterministic (bit-identical above), so any change to the crowd model,
# its constants or the walls moves the mean distance walked per person
check("W-F5/seed7_walked_m", float(np.linalg.norm(np.diff(run_a, axis=0), axis=2).sum(axis=0)
                                   .mean()))
check_spread("W-F6/slip_mean_lateral_m", ends["noise + slip to the right"][:, 1])
check_spread("W-F6/no_slip_mean_lateral_m", ends["odometry noise"][:, 1])
check_spread("W-F6/slip_mean_forward_m", ends["noise + slip to the right"][:, 0])
check_spread("W-F6/outcome_mean_nodes", draws)
check("W-F7/crowd_arrays_identical", float(crowd_arrays_identical))
record("W", summary)

# %% tags=["hide-input"]
# NBVAL_CHECK_OUTPUT
for key, value in summary.items():
    print(f"{key:34s} {value:.2f}" if isinstance(value, float) else f"{key:34s} {value}")

# %% [markdown]
# ## Exercises
#
# Each one changes one number in a cell above; predict the result, then run it.
#
# 1. **A noisier laser.** In W-F2, build the laser with `sigma=0.05` instead of `0.01`. What
#    happens to the arcs of the range-against-angle plot, and to the beams that read 8 m?
#
#    <details><summary>Answer</summary>
#
#    The arcs thicken to about ±5 cm (the standard deviation of the returned ranges around the
#    noise-free scan is 0.046 m with this seed, 0.009 m at `sigma=0.01`). The beams without a
#    return stay at exactly 8 m: noise is added only to beams that hit something, and ranges
#    are clipped to $[0, \rho_{\max}]$.
#    </details>
#
# 2. **Twice the slip.** In W-F6, make the slip `-0.5` rad per metre instead of `-0.25`.
#    Where do the end points of "walk 1 m" go?
#
#    <details><summary>Answer</summary>
#
#    About twice as far to the right: the mean lateral end point moves from −0.12 m to
#    −0.25 m. A heading drift of $\kappa$ per metre turns the path into an arc, whose
#    sideways offset after a distance $d$ is about $\kappa d^2 / 2$, linear in $\kappa$.
#    </details>
#
# 3. **Same seed, other step count.** In W-F5, compare `crowd_run(7, steps=400)` with itself,
#    and `crowd_run(7, steps=200)` with the first half of `crowd_run(7, steps=400)`.
#
#    <details><summary>Answer</summary>
#
#    Both pairs are equal bit for bit: the crowd draws from its seeded generator step by step
#    and pymunk steps at a fixed `dt`, so the first 200 steps do not depend on how many follow.
#    </details>
