"""Per-point Python versions of the directions, views and criteria (slow, obviously correct).

Each quantity is computed point by point with plain floats, in the words of the paper:
the camera-frame coordinates, the sums of eq 1, the 2 x 2 eigenproblem by its closed form,
the sign test of eq 2, the projection of eq 4 one point at a time, the means and sums of
eqs 5-6, and the column norms of eq 7. The tests compare the vectorised modules with these;
the benchmark times both in the same run.
"""

from __future__ import annotations

import math

from repro.humanoid.criteria import COLLINEAR_RTOL, WEIGHTS
from repro.humanoid.directions import ON_AXIS_RTOL


def _extrinsics(pose, eye_height):
    x, y, phi = (float(v) for v in pose)
    right = (math.sin(phi), -math.cos(phi), 0.0)
    down = (0.0, 0.0, -1.0)
    fwd = (math.cos(phi), math.sin(phi), 0.0)
    R = (right, down, fwd)
    c = (x, y, eye_height)
    t = tuple(-sum(R[i][j] * c[j] for j in range(3)) for i in range(3))
    return R, t


def _to_camera(p, R, t):
    return tuple(sum(R[i][j] * p[j] for j in range(3)) + t[i] for i in range(3))


def _leading(points2):
    """Leading eigenvector (forward) of sum x x^T by the closed form of a 2 x 2 eigenproblem."""
    a = b = c = 0.0
    for x, z in points2:
        a += x * x
        b += x * z
        c += z * z
    lam = (a + c) / 2 + math.sqrt(((a - c) / 2) ** 2 + b * b)
    if abs(b) > 1e-12 * max(a, c, 1e-300):
        v = (lam - c, b)  # (M - lam I) v = 0 from the second row
    else:
        v = (1.0, 0.0) if a >= c else (0.0, 1.0)
    n = math.hypot(*v)
    v = (v[0] / n, v[1] / n)
    if v[1] < 0 or (v[1] == 0 and v[0] < 0):
        v = (-v[0], -v[1])
    return v


def directions_literal(points, pose, eye_height):
    """(theta_l, theta_m, theta_r) point by point (eqs 1-3)."""
    R, t = _extrinsics(pose, eye_height)
    X = []
    for p in points:
        xc, _, zc = _to_camera([float(v) for v in p], R, t)
        if zc > 0:
            X.append((xc, zc))
    lead = _leading(X)
    normal = (-lead[1], lead[0])
    left, right = [], []
    for x, z in X:
        off = normal[0] * x + normal[1] * z  # second rotated coordinate, eq 2
        on_left = off > ON_AXIS_RTOL * math.hypot(x, z)
        (left if on_left else right).append((x, z))
    out = []
    for half in (left, right):
        if half:
            v = _leading(half)
            out.append(math.atan2(v[1], v[0]))
        else:
            out.append(float("nan"))
    return out[0], math.atan2(lead[1], lead[0]), out[1]


def view_literal(points, pose, heading, horizon, K, eye_height, image_size):
    """Pixels inside the synthetic view along ``heading`` (eq 4), one point at a time."""
    x, y = float(pose[0]), float(pose[1])
    R, t = _extrinsics((x + horizon * math.cos(heading), y + horizon * math.sin(heading),
                        heading), eye_height)
    w, h = image_size
    uv = []
    for p in points:
        xc, yc, zc = _to_camera([float(v) for v in p], R, t)
        if zc <= 1e-6:
            continue
        u = (K[0][0] * xc + K[0][1] * yc + K[0][2] * zc) / zc
        v = (K[1][1] * yc + K[1][2] * zc) / zc
        if -0.5 <= u <= w - 0.5 and -0.5 <= v <= h - 0.5:
            uv.append((u, v))
    return uv


def criteria_literal(uv, image_size):
    """(e, d, p) of eqs 5-6 with explicit sums."""
    w, h = image_size
    n = len(uv)
    if n == 0:
        return 0.0, 0.0, 0
    mu = sum(u for u, _ in uv) / n
    mv = sum(v for _, v in uv) / n
    e = math.hypot((w - 1) / 2 - mu, (h - 1) / 2 - mv)
    suu = sum((u - mu) ** 2 for u, _ in uv)
    svv = sum((v - mv) ** 2 for _, v in uv)
    suv = sum((u - mu) * (v - mv) for u, v in uv)
    det = suu * svv - suv * suv
    det = det if det > COLLINEAR_RTOL * suu * svv else 0.0
    d = math.pi * math.sqrt(det) / (4 * (w / 2) * (h / 2)) if n > 1 else 0.0
    return e, d, n


def goodness_literal(C, weights=WEIGHTS):
    """Eq 7 with explicit column norms (rows with NaN are skipped in the norms)."""
    norms = []
    for k in range(3):
        s = sum(row[k] ** 2 for row in C if not any(math.isnan(v) for v in row))
        norms.append(math.sqrt(s) if s > 0 else 1.0)
    return [sum(weights[k] * row[k] / norms[k] for k in range(3)) for row in C]


def evaluate_pose_literal(points, pose, camera, horizon=1.0, weights=WEIGHTS):
    """Thetas (l, m, r), criteria rows and goodness, all point by point."""
    thetas = directions_literal(points, pose, camera.eye_height)
    K = camera.K.tolist()
    C = []
    for th in thetas:
        if math.isnan(th):
            C.append((math.nan, math.nan, math.nan))
            continue
        heading = float(pose[2]) + th - math.pi / 2
        uv = view_literal(points, pose, heading, horizon, K, camera.eye_height,
                          camera.image_size)
        C.append(criteria_literal(uv, camera.image_size))
    return thetas, C, goodness_literal(C, weights)
