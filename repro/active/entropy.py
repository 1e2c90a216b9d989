"""Entropy-based action selection (Porta, Terwijn and Kröse 2003, sec. IV, Fig. 1).

The expected entropy of the camera pose after an action u (eq. 4),

    H(u) = - int int p(y|x) p(x|u) log [ p(y|x) p(x|u) / p(y|u) ] dx dy,            (4)

is discretised with the particles {(pi_i, x_i)} and the training set T = {(x_n, y_n)}:

* p(x_{t+1}|u) = sum_i pi_i delta(x_{t+1} | x_i(u)), with x_i(u) particle i shifted by the
  (noise-free) pan action u;
* the possible observations Y_u are the training images y' of the training points x' closest to
  the shifted particles, with p(y'|u) = sum of the weights of the particles that advocate y';
* p(y | x_i(u)) = sum_j lambda_j(y) phi(x_i(u) | x_j(y))  (eq. 5), neighbours precomputed.

This gives (sec. IV-B)

    H(u) = - sum_{y in Y_u} sum_i g_{y,i} log(g_{y,i} / p(y|u)),
    g_{y,i} = pi_i sum_j lambda_j(y) phi(x_i(u) | x_j(y)),

and the selected action is the one with the lowest H(u).  Cost O(U I^2 J).  Replacing x_i(u) by
its closest training point x' makes eq. (5) a lookup in a precomputed N x N table, O(U I^2).

Implementations here (all return H for every action, same numbers):

* :func:`entropy_fig1_literal`  -- Fig. 1 line by line, Python loops (the readable reference).
* :func:`entropy_fast`          -- the same quantity, vectorised over particles and actions: on
  a product grid phi factorises (position x orientation) and the pan offsets repeat, so the
  U N columns phi(x_i(u) | x_n) reduce to (P x (U + O - 1)) distinct ones; the terms linear in
  g come from small matrix products, and only sum g log g needs one log per (y, i), either
  after a sparse J-neighbour product (few views) or a batched BLAS product over all (u, y)
  (many spread particles).
* :func:`entropy_snapped_literal` / :func:`entropy_snapped_fast` -- the O(U I^2) variant.  The
  fast one groups the particles by the training point they snap to, which is exact and makes its
  cost O(U (I + N^2)) with BLAS, independent of the particle count beyond one bincount.
* :func:`entropy_merged` -- a variant (not the paper's): identical particles merged, weights
  summed, before any of the above.  Fig. 1 sums over particles, so k copies of one particle
  raise H(u) by log(k) times their summed g (:func:`duplication_change`), which makes H depend
  on the representation of the belief, not only on the belief.

Conventions: 0 log 0 = 0 (a term with g = 0 contributes nothing); particles with zero weight are
dropped before the evaluation (they carry no probability mass, and keeping them would put a
y with p(y|u) = 0 into Y_u, making log(g/p) infinite); the weights are normalised to sum to one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy import sparse
from scipy.special import xlogy

from repro.appearance.sensor_model import NearestNeighbourSensorModel
from repro.geometry import wrap_angle

__all__ = [
    "EntropyModel",
    "entropy_fig1_literal",
    "entropy_fast",
    "fast_path",
    "entropy_snapped_literal",
    "entropy_snapped_fast",
    "entropy_merged",
    "merge_identical",
    "duplication_change",
    "split_particle",
    "select_action",
    "particle_spread",
    "should_trigger",
    "shift_poses",
]


# ---------------------------------------------------------------------------------- helpers
def shift_poses(poses: np.ndarray, shifts: np.ndarray, periodic: np.ndarray) -> np.ndarray:
    """x_i(u) for every action: poses (I, D) + shifts (U, D) -> (U, I, D), angles wrapped.

    A pan action moves only the camera orientation and adds no noise (sec. IV-B), so the
    particles are shifted, not blurred.
    """
    out = np.asarray(poses, dtype=np.float64)[None, :, :] + np.asarray(shifts, np.float64)[:, None]
    if np.any(periodic):
        out[..., periodic] = wrap_angle(out[..., periodic])
    return out


def _clean_weights(particles: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Validate, drop zero-weight particles, normalise.  One clear error for bad input."""
    x = np.asarray(particles, dtype=np.float64)
    w = np.asarray(weights, dtype=np.float64)
    if x.ndim != 2 or w.shape != (x.shape[0],):
        raise ValueError(f"particles (I, D) and weights (I,) expected, got {x.shape}, {w.shape}")
    if x.shape[0] == 0:
        raise ValueError("no particles")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(w))):
        raise ValueError("particles or weights contain NaN or inf")
    if np.any(w < 0):
        raise ValueError("particle weights must be non-negative")
    total = w.sum()
    if not total > 0:
        raise ValueError("all particle weights are zero")
    keep = w > 0
    return x[keep], w[keep] / total


def particle_spread(particles: np.ndarray, weights: np.ndarray, dims=(0, 1)) -> float:
    """Variance of the particle centres: trace of the weighted covariance over ``dims``.

    This is the localisation-error estimate that triggers action selection (end of sec. IV-B).
    Units: m^2 for the (x, y) dimensions.
    """
    x, w = _clean_weights(particles, weights)
    xs = x[:, list(dims)]
    mean = w @ xs
    return float(w @ ((xs - mean) ** 2).sum(axis=1))


def should_trigger(particles: np.ndarray, weights: np.ndarray, threshold: float) -> bool:
    """True when the particle variance (m^2) exceeds ``threshold``: run action selection."""
    return particle_spread(particles, weights) > float(threshold)


def select_action(h: np.ndarray) -> int:
    """u* = argmin_u H(u); the first minimum wins (Fig. 1 uses a strict ``h < h*``).

    NaN entries are never selected; all-NaN raises ValueError.
    """
    h = np.asarray(h, dtype=np.float64)
    if h.size == 0 or np.all(np.isnan(h)):
        raise ValueError("no finite action entropy to select from")
    return int(np.nanargmin(h))


# ---------------------------------------------------------------------------------- model
@dataclass
class EntropyModel:
    """Training-set geometry and precomputed tables for evaluating H(u).

    Parameters
    ----------
    sensor : NearestNeighbourSensorModel
        Eq. (5), with the neighbours and lambdas of every training image precomputed.
    snap_scale : array_like, shape (D,)
        Scale of each pose dimension in the distance ||x' - x_i(u)|| used to find the closest
        training point (e.g. the grid spacing: metres for x, y; radians for theta), so that
        ||.||^2 = sum_d (wrapped difference_d / snap_scale_d)^2.

    Notes
    -----
    If the training poses form a product grid (every position with the same list of
    orientations, index n = p * O + o) the closest training point is found per factor, which is
    exactly the minimiser of the scaled distance above and costs O(P + O) instead of O(N).
    """

    sensor: NearestNeighbourSensorModel
    snap_scale: np.ndarray
    grid_positions: np.ndarray | None = field(default=None, repr=False)
    grid_orientations: np.ndarray | None = field(default=None, repr=False)
    table: np.ndarray = field(default=None, repr=False)  # M[y, k] = p(y_y | x_k), eq. (5)
    table_xlogx: np.ndarray = field(default=None, repr=False)
    weight_matrix: np.ndarray = field(default=None, repr=False)  # W[y, n] = lambda of n for y
    _uniform: tuple | None = field(default=None, repr=False)
    _plans: dict = field(default_factory=dict, repr=False)  # shifts -> _GridPlan (exact H)
    _dense_lambdas: np.ndarray | None = field(default=None, repr=False)

    @classmethod
    def build(cls, sensor: NearestNeighbourSensorModel, snap_scale) -> EntropyModel:
        n, dim = sensor.poses.shape
        scale = np.broadcast_to(np.asarray(snap_scale, dtype=np.float64), (dim,)).copy()
        if not np.all(scale > 0):
            raise ValueError(f"snap_scale must be > 0, got {scale}")
        model = cls(sensor=sensor, snap_scale=scale)
        model._detect_grid()
        # W[y, n]: lambda_j(y) placed at the column of neighbour x_j(y).
        w = np.zeros((n, n))
        rows = np.repeat(np.arange(n), sensor.n_neighbours)
        np.add.at(w, (rows, sensor.train_neighbours.ravel()), sensor.train_lambdas.ravel())
        model.weight_matrix = w
        # M[y, k] = p(y | x_k) = sum_j lambda_j(y) phi(x_k | x_j(y)): eq. (5) at training poses.
        phi_all = sensor.phi(sensor.poses[:, None, :], sensor.poses[None, :, :])  # (n, k)
        model.table = w @ phi_all
        model.table_xlogx = xlogy(model.table, model.table)
        return model

    def _detect_grid(self) -> None:
        """Detect a product grid (positions x orientations) and uniform axes for O(1) snapping."""
        x = self.sensor.poses
        per = self.sensor.periodic
        if x.shape[1] != 3 or not per[2] or per[0] or per[1]:
            return
        n = x.shape[0]
        o = int(np.argmax(np.any(x[:, :2] != x[0, :2], axis=1))) or n
        ori = x[:o, 2]
        if n % o:
            return
        pos = x[::o, :2]
        expect = np.column_stack([np.repeat(pos, o, axis=0), np.tile(ori, n // o)])
        if not np.array_equal(expect, x):
            return
        self.grid_positions, self.grid_orientations = pos.copy(), ori.copy()
        # Uniform axes: positions = {x_a} x {y_b} with constant steps, orientations evenly
        # spaced and not covering the full circle.  Then rounding finds the minimiser.
        xs, ys = np.unique(pos[:, 0]), np.unique(pos[:, 1])
        axes = []
        for v in (xs, ys, ori):
            if len(v) == 1:
                axes.append((float(v[0]), 1.0, 1))
                continue
            step = np.diff(v)
            if not np.allclose(step, step[0], rtol=1e-9, atol=1e-12) or step[0] <= 0:
                return
            axes.append((float(v[0]), float(step[0]), len(v)))
        if len(xs) * len(ys) != len(pos) or axes[2][1] * axes[2][2] > 2.0 * np.pi + 1e-9:
            return
        ix = np.rint((pos[:, 0] - axes[0][0]) / axes[0][1]).astype(int)
        iy = np.rint((pos[:, 1] - axes[1][0]) / axes[1][1]).astype(int)
        lookup = -np.ones((len(xs), len(ys)), dtype=int)
        lookup[ix, iy] = np.arange(len(pos))
        if np.any(lookup < 0):
            return
        centre = 0.5 * (ori[0] + ori[-1])
        self._uniform = (axes, lookup, centre)

    @property
    def is_grid(self) -> bool:
        """True when the training poses form a product grid (positions x orientations)."""
        return self.grid_positions is not None

    @staticmethod
    def _round_axis(v: np.ndarray, axis: tuple[float, float, int]) -> np.ndarray:
        start, step, n = axis
        return np.clip(np.rint((v - start) / step), 0, n - 1).astype(np.intp)

    # -------------------------------------------------------------- closest training point
    def snap(self, poses: np.ndarray) -> np.ndarray:
        """Index of the training point x' with minimum scaled ||x' - x|| for poses (..., D)."""
        x = np.asarray(poses, dtype=np.float64)
        lead = x.shape[:-1]
        x = x.reshape(-1, x.shape[-1])
        s = self.snap_scale
        if self._uniform is not None:
            axes, lookup, centre = self._uniform
            ia = self._round_axis(x[:, 0], axes[0])
            ib = self._round_axis(x[:, 1], axes[1])
            # orientations span less than the full circle: measure from the centre of their
            # range so that the gap behind lies at +-pi and clipping picks the nearer end
            th = wrap_angle(x[:, 2] - centre) + centre
            io = self._round_axis(th, axes[2])
            idx = lookup[ia, ib] * len(self.grid_orientations) + io
        elif self.is_grid:
            dp = (x[:, None, :2] - self.grid_positions[None]) / s[:2]
            p = np.argmin((dp * dp).sum(-1), axis=1)
            do = wrap_angle(x[:, None, 2] - self.grid_orientations[None]) / s[2]
            o = np.argmin(do * do, axis=1)
            idx = p * len(self.grid_orientations) + o
        else:
            diff = x[:, None, :] - self.sensor.poses[None]
            per = self.sensor.periodic
            diff[..., per] = wrap_angle(diff[..., per])
            idx = np.argmin(((diff / s) ** 2).sum(-1), axis=1)
        return idx.reshape(lead)

    def phi_to_training(self, poses: np.ndarray) -> np.ndarray:
        """phi(x_i | x_n) for every training pose n: poses (..., I, D) -> (..., N, I)."""
        sen = self.sensor
        x = np.asarray(poses, dtype=np.float64)
        if self.is_grid:
            sig = sen.pose_sigma
            xy = x[..., :2]
            lead = x.shape[:-2]
            if x.ndim == 3 and np.all(xy == xy[:1]):
                xy = xy[:1]  # pan-only actions: the position factor is shared by all actions
            dx = (xy[..., None, :, 0] - self.grid_positions[:, None, 0]) / sig[0]
            dy = (xy[..., None, :, 1] - self.grid_positions[:, None, 1]) / sig[1]
            a = np.exp(-0.5 * (dx * dx + dy * dy))  # (.., P, I)
            do = wrap_angle(x[..., None, :, 2] - self.grid_orientations[:, None]) / sig[2]
            b = np.exp(-0.5 * do * do)  # (.., O, I)
            out = (sen.peak_density * a)[..., :, None, :] * b[..., None, :, :]  # (.., P, O, I)
            return out.reshape(*lead, -1, x.shape[-2])
        return sen.phi(x[..., None, :, :], sen.poses[:, None, :])


# ---------------------------------------------------------------------------------- literal
def _closest_training_literal(model: EntropyModel, x: np.ndarray) -> int:
    """(x', y') in T with minimum ||x' - x||: a scan over the training set (Fig. 1, line 4)."""
    diff = x - model.sensor.poses
    per = model.sensor.periodic
    diff[:, per] = (diff[:, per] + np.pi) % (2.0 * np.pi) - np.pi
    return int(np.argmin(((diff / model.snap_scale) ** 2).sum(axis=1)))


def _phi_scalar(xi, centre, sigma, per, norm) -> float:
    """phi(x | c) with one interpreted operation per dimension (for :func:`_fig1`, scalar)."""
    z2 = 0.0
    for d in range(len(xi)):
        diff = xi[d] - centre[d]
        if per[d]:
            diff = (diff + math.pi) % (2.0 * math.pi) - math.pi
        z2 += (diff / sigma[d]) ** 2
    return norm * math.exp(-0.5 * z2)


def _fig1(model: EntropyModel, particles, weights, shifts, snapped: bool,
          scalar: bool = False) -> np.ndarray:
    x, w = _clean_weights(particles, weights)
    sen = model.sensor
    sigma, per = sen.pose_sigma, sen.periodic
    norm = float(np.prod(1.0 / (np.sqrt(2.0 * np.pi) * sigma)))
    nbrs, lams, tposes = sen.train_neighbours, sen.train_lambdas, sen.poses
    shifts = np.atleast_2d(np.asarray(shifts, dtype=np.float64))
    if scalar:  # plain Python numbers: every multiply-add below is one interpreted step
        sig_l, per_l = sigma.tolist(), per.tolist()
        nbrs_l, lams_l, tposes_l = nbrs.tolist(), lams.tolist(), tposes.tolist()
        w = w.tolist()
    hs = []
    for u in range(shifts.shape[0]):  # For each candidate action u
        p_y = {}  # Y_u with p(y'|u); a dict keeps insertion order
        shifted, closest = [], []
        for i in range(x.shape[0]):  # For each particle (pi_i, x_i)
            xi = x[i] + shifts[u]  # x_i(u): a pan shifts, it adds no noise
            xi[per] = (xi[per] + np.pi) % (2.0 * np.pi) - np.pi
            yprime = _closest_training_literal(model, xi)  # (x', y') closest to x_i(u)
            shifted.append(xi.tolist() if scalar else xi)
            closest.append(yprime)
            if yprime in p_y:
                p_y[yprime] += w[i]
            else:
                p_y[yprime] = w[i]
        h = 0.0
        for y, py in p_y.items():  # For each y in Y_u
            for i in range(x.shape[0]):  # For each particle
                if snapped:  # x_i(u) -> x': eq. (5) fully precomputed, M[y, k] = p(y | x_k)
                    g = w[i] * float(model.table[y, closest[i]])
                elif scalar:  # sum_j lambda_j(y) phi(x_i(u) | x_j(y)), one j at a time
                    s = 0.0
                    for j in range(len(nbrs_l[y])):
                        s += lams_l[y][j] * _phi_scalar(shifted[i], tposes_l[nbrs_l[y][j]],
                                                        sig_l, per_l, norm)
                    g = w[i] * s
                else:
                    diff = shifted[i] - tposes[nbrs[y]]  # x_i(u) - x_j(y), j = 1..J
                    diff[:, per] = (diff[:, per] + np.pi) % (2.0 * np.pi) - np.pi
                    phi = norm * np.exp(-0.5 * ((diff / sigma) ** 2).sum(axis=1))  # Gaussian
                    g = w[i] * float(lams[y] @ phi)  # pi_i sum_j lambda_j(y) phi(x_i(u)|x_j(y))
                if g > 0.0:  # 0 log 0 = 0
                    h -= g * math.log(g / py)
        hs.append(h)
    return np.array(hs)


def entropy_fig1_literal(model: EntropyModel, particles, weights, shifts, *,
                         scalar: bool = False) -> np.ndarray:
    """H(u) for every action by the Fig. 1 algorithm, literally (loops; slow, O(U I^2 J)).

    Parameters
    ----------
    model : EntropyModel
    particles : array_like, shape (I, D)
        Particle states x_t^i.
    weights : array_like, shape (I,)
        Weights pi_t^i (normalised here; zero-weight particles dropped).
    shifts : array_like, shape (U, D)
        Noise-free displacement of each candidate action (pan: (0, 0, delta_theta)).
    scalar : bool
        Evaluate the sum over the J neighbours in eq. (5) one term at a time in plain Python
        (same numbers).  Then every one of the U |Y_u| I J terms of Fig. 1 is an interpreted
        step and the run time is proportional to the operation count, which is how the cost's
        growth in I and J is measured (P-C2); by default the J terms are one vector operation
        whose fixed overhead hides J.

    Returns
    -------
    numpy.ndarray, shape (U,)
        H(u) of sec. IV-B; choose with :func:`select_action`.
    """
    return _fig1(model, particles, weights, shifts, snapped=False, scalar=scalar)


def entropy_snapped_literal(model: EntropyModel, particles, weights, shifts) -> np.ndarray:
    """Like :func:`entropy_fig1_literal` with x_i(u) replaced by its closest training point x'.

    Then eq. (5) is "fully pre-computed" (sec. IV-B): g = pi_i M[y, k_i] with
    M[y, k] = p(y | x_k) from :attr:`EntropyModel.table`, and the cost is O(U I^2), free of J.
    """
    return _fig1(model, particles, weights, shifts, snapped=True)


# ---------------------------------------------------------------------------------- merged
def merge_identical(particles, weights) -> tuple[np.ndarray, np.ndarray]:
    """Merge particles with identical states into one, summing their weights.

    The particle set {(pi_i, x_i)} stands for sum_i pi_i delta(x | x_i); k copies of one state
    are the same distribution as one particle with their summed weight.  Fig. 1's H(u) is not
    invariant under this (see :func:`duplication_change`); evaluating it on the merged set is.
    Zero-weight particles are dropped and the weights normalised (as in every H(u) here); the
    first occurrence of each state keeps its place, so a set without duplicates is returned
    unchanged (up to that normalisation).

    Returns
    -------
    x : numpy.ndarray, shape (I', D)
        Distinct states.
    w : numpy.ndarray, shape (I',)
        Their summed, normalised weights.
    """
    x, w = _clean_weights(particles, weights)
    _, first, inverse = np.unique(x, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.ravel()
    if len(first) == len(x):
        return x, w
    order = np.argsort(first, kind="stable")  # distinct states in order of first occurrence
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    merged = np.bincount(rank[inverse], weights=w, minlength=len(first))
    return x[first[order]], merged


def split_particle(particles, weights, i: int, k: int) -> tuple[np.ndarray, np.ndarray]:
    """The same belief with particle ``i`` replaced by ``k`` copies of weight pi_i / k
    (appended copies after the first, which stays at index ``i``)."""
    x = np.asarray(particles, dtype=np.float64)
    w = np.asarray(weights, dtype=np.float64)
    if x.ndim != 2 or w.shape != (x.shape[0],):
        raise ValueError(f"particles (I, D) and weights (I,) expected, got {x.shape}, {w.shape}")
    i, k = int(i), int(k)
    if not 0 <= i < len(x):
        raise ValueError(f"particle index i must be in [0, {len(x)}), got {i}")
    if k < 1:
        raise ValueError(f"k must be >= 1 copies, got {k}")
    xd = np.concatenate([x, np.repeat(x[i:i + 1], k - 1, axis=0)])
    wd = np.concatenate([w, np.full(k - 1, w[i] / k)])
    wd[i] = w[i] / k
    return xd, wd


def entropy_merged(model: EntropyModel, particles, weights, shifts,
                   evaluate=None) -> np.ndarray:
    """H(u) of Fig. 1 on the particle set with identical particles merged (summed weights).

    A variant, not the paper's method: Fig. 1 sums over the particles, so H(u) depends on how
    the belief is represented, not only on the belief itself; after resampling and
    noise-free pans many particles are exact copies.  Merging first makes H(u) a function of
    the distribution sum_i pi_i delta(x_i).

    Parameters
    ----------
    evaluate : callable, optional
        ``evaluate(model, particles, weights, shifts)`` (default :func:`entropy_fast`; any of
        the Fig. 1 evaluations here).
    """
    x, w = merge_identical(particles, weights)
    return (entropy_fast if evaluate is None else evaluate)(model, x, w, shifts)


def duplication_change(model: EntropyModel, particles, weights, shifts, i: int,
                       k: int) -> np.ndarray:
    """Change of Fig. 1's H(u) when particle ``i`` is replaced by ``k`` copies of weight pi_i / k.

    The belief is the same, Y_u and p(y|u) are the same, but each copy contributes
    (g/k) log(g / (k p(y|u))), so

        H_dup(u) - H(u) = log(k) sum_{y in Y_u} g_{y,i},   g_{y,i} = pi_i p(y | x_i(u))  (eq. 5)

    (weights normalised first).  Returns this prediction for every action, shape (U,).
    """
    x = np.asarray(particles, dtype=np.float64)
    w = np.asarray(weights, dtype=np.float64)
    i, k = int(i), int(k)
    if not 0 <= i < len(x):
        raise ValueError(f"particle index i must be in [0, {len(x)}), got {i}")
    if k < 1:
        raise ValueError(f"k must be >= 1 copies, got {k}")
    xc, wc = _clean_weights(x, w)
    if not w[i] > 0:
        raise ValueError(f"particle {i} has zero weight; it takes no part in H(u)")
    pi_i = w[i] / w.sum()
    shifts = np.atleast_2d(np.asarray(shifts, dtype=np.float64))
    xs = shift_poses(xc, shifts, model.sensor.periodic)  # (U, I', D)
    xi = shift_poses(x[i:i + 1], shifts, model.sensor.periodic)[:, 0]  # (U, D)
    out = np.empty(len(shifts))
    for u in range(len(shifts)):
        ys = np.unique(model.snap(xs[u]))  # Y_u
        p = [model.sensor.likelihood_train(int(y), xi[u:u + 1])[0] for y in ys]
        out[u] = math.log(k) * pi_i * float(np.sum(p))
    return out


# ---------------------------------------------------------------------------------- fast
@dataclass(frozen=True)
class _GridPlan:
    """Particle-independent part of the exact H(u) on a product grid, for one set of shifts.

    phi(x_i(u) | x_n) = peak a(x_i + s_u | position of n) b(theta_i + s_u - theta_n), and the
    pairs (u, n) share far fewer distinct factors than there are pairs: the position factor
    depends only on (position shift of u, position of n) and the orientation factor only on
    the offset s_u - theta_n (mod 2 pi), which takes U + O - 1 values for pans on a uniform
    orientation grid instead of U O.  Column c of the compressed table Phi_c[c, i] is one
    distinct (position key, orientation key) pair; ``colmap[u, n]`` is the column of (u, n).
    """

    pos_shift: np.ndarray  # (G, 2) distinct position shifts
    ori_offset: np.ndarray  # (K,) distinct orientation offsets s_u - theta_m, wrapped
    col_pos: np.ndarray  # (C,) row of the position factor: g * P + p
    col_ori: np.ndarray  # (C,) row of the orientation factor
    colmap: np.ndarray  # (U, N) column of the pair (u, n)
    k_of_um: np.ndarray  # (U, O) orientation factor of (action u, grid orientation m)
    row_cols: np.ndarray  # (U N, J) columns of the J neighbours of y, row (u, y) = u N + y


def _grid_plan(model: EntropyModel, shifts: np.ndarray) -> _GridPlan:
    """The :class:`_GridPlan` for ``shifts`` (cached on the model; a few per experiment)."""
    key = shifts.tobytes()
    plan = model._plans.get(key)
    if plan is not None:
        return plan
    n_ori = len(model.grid_orientations)
    n_pos = len(model.grid_positions)
    pos_shift, g_of_u = np.unique(shifts[:, :2], axis=0, return_inverse=True)
    off = wrap_angle(shifts[:, 2, None] - model.grid_orientations[None, :])  # (U, O)
    # Offsets equal up to rounding (|difference| < 1e-12 sigma) share one factor: this
    # changes phi by a relative 1e-12 |z| at most, far below the 1e-9 tolerance.  (A key
    # boundary between two such offsets only costs a duplicate column, never accuracy.)
    q = max(1e-12 * float(model.sensor.pose_sigma[2]), 1e-15)
    _, first, k_of_um = np.unique(np.rint(off / q).astype(np.int64), return_index=True,
                                  return_inverse=True)
    k_of_um = k_of_um.reshape(off.shape)
    n_idx = np.arange(n_pos * n_ori)
    pk = g_of_u.ravel()[:, None] * n_pos + (n_idx // n_ori)[None, :]  # (U, N)
    ok = k_of_um[:, n_idx % n_ori]  # (U, N)
    combo, colmap = np.unique((pk * len(first) + ok).ravel(), return_inverse=True)
    colmap = colmap.reshape(pk.shape).astype(np.int32)
    row_cols = colmap[:, model.sensor.train_neighbours].reshape(-1, model.sensor.n_neighbours)
    plan = _GridPlan(pos_shift=pos_shift, ori_offset=off.ravel()[first],
                     col_pos=combo // len(first), col_ori=combo % len(first),
                     colmap=colmap, k_of_um=k_of_um, row_cols=row_cols)
    if len(model._plans) >= 64:
        model._plans.clear()
    model._plans[key] = plan
    return plan


def _grid_factors(model: EntropyModel, plan: _GridPlan,
                  x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Separable factors of phi on a grid: a[g P + p, i] (times the peak density), b[k, i].

    phi(x_i(u) | x_n) = a[col_pos[c], i] b[col_ori[c], i] for c = colmap[u, n].
    """
    sen = model.sensor
    sig = sen.pose_sigma
    pos = model.grid_positions
    xy = x[None, :, :2] + plan.pos_shift[:, None, :]  # (G, I, 2): x_i(u), position part
    dx = (xy[:, None, :, 0] - pos[None, :, None, 0]) / sig[0]  # (G, P, I)
    dy = (xy[:, None, :, 1] - pos[None, :, None, 1]) / sig[1]
    a = np.exp(-0.5 * (dx * dx + dy * dy)).reshape(-1, x.shape[0])
    a *= sen.peak_density
    do = wrap_angle(x[None, :, 2] + plan.ori_offset[:, None]) / sig[2]  # (K, I)
    return a, np.exp(-0.5 * do * do)


def _grid_phi(plan: _GridPlan, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Phi[c, i] = a[col_pos[c], i] b[col_ori[c], i]: (C, I)."""
    if len(plan.col_pos) == a.shape[0] * b.shape[0]:  # every pair is a column (pans): outer
        return (a[:, None, :] * b[None, :, :]).reshape(-1, a.shape[1])
    return np.multiply(a[plan.col_pos], b[plan.col_ori])


def _xlogx_rows(g: np.ndarray, w: np.ndarray) -> np.ndarray:
    """sum_i w_i g[r, i] log g[r, i] for a block g (R, c), with 0 log 0 = 0."""
    with np.errstate(divide="ignore", invalid="ignore"):
        lg = np.log(g)
        lg *= g
        t = lg @ w
    bad = ~np.isfinite(t)
    if bad.any():  # some G == 0 (underflow): 0 log 0 = 0
        t[bad] = xlogy(g[bad], g[bad]) @ w
    return t


def _rows_matrix(data: np.ndarray, cols: np.ndarray, n_cols: int) -> sparse.csr_matrix:
    """CSR matrix with J entries ``data[r]`` at columns ``cols[r]`` in every row r."""
    n_rows, jn = cols.shape
    return sparse.csr_matrix((data.ravel(), cols.ravel(), np.arange(0, n_rows * jn + 1, jn)),
                             shape=(n_rows, n_cols))


def _glogg_sparse(data: np.ndarray, cols: np.ndarray, phi: np.ndarray, w: np.ndarray,
                  block: int, lin_c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """sum_i w_i G log G for G = S @ Phi, S[r] = J weights ``data[r]`` at columns ``cols[r]``.

    By blocks of rows, so that each block of G stays in cache (a fresh large array also costs
    page faults); the sparse product runs over all particles at once.  Also returns
    S @ lin_c.
    """
    n_rows = cols.shape[0]
    out = np.empty(n_rows)
    lin = np.empty((n_rows, lin_c.shape[1]))
    for r0 in range(0, n_rows, block):
        r1 = min(n_rows, r0 + block)
        s_blk = _rows_matrix(data[r0:r1], cols[r0:r1], phi.shape[0])
        out[r0:r1] = _xlogx_rows(s_blk @ phi, w)
        lin[r0:r1] = s_blk @ lin_c
    return out, lin


def _glogg_dense(model: EntropyModel, plan: _GridPlan, a: np.ndarray, b: np.ndarray,
                 w: np.ndarray, chunk: int, safe: bool = False) -> np.ndarray:
    """sum_i pi_i G log G for every (u, y) (all U N pairs) with BLAS; one position shift.

    G[u, y, i] = sum_m B_i[u, m] V_i[m, y] with B_i[u, m] = b(theta_i + s_u - theta_m) and
    V_i[m, y] = sum_p lambda(y at (p, m)) a[p, i]: V for a block of particles is one matrix
    product with the (P, O N) lambda table and G one batched product (U x O x N per
    particle), about twice the multiply-adds of the sparse product but at BLAS speed.
    Buffers are reused (fresh large arrays cost page faults).  If some G underflows to 0 the
    blocks are redone with ``safe`` (xlogy, 0 log 0 = 0).
    """
    sen = model.sensor
    n_pos, n_ori, n = len(model.grid_positions), len(model.grid_orientations), sen.n_train
    if model._dense_lambdas is None:  # W3[p, m N + y] = lambda of training point (p, m) for y
        model._dense_lambdas = np.ascontiguousarray(
            model.weight_matrix.reshape(n, n_pos, n_ori).transpose(1, 2, 0)
        ).reshape(n_pos, n_ori * n)
    w3 = model._dense_lambdas
    nu, ni = plan.k_of_um.shape[0], len(w)
    at = np.ascontiguousarray(a.T)  # (I, P)
    bt = np.ascontiguousarray(b.T)  # (I, K)
    outer = min(ni, max(chunk, _V_BLOCK // (n_ori * n)))  # particles per V product
    vbuf = np.empty((outer, n_ori * n))
    gbuf = np.empty((chunk, nu, n))
    lbuf = np.empty((chunk, nu * n))
    out = np.zeros(nu * n)
    for lo in range(0, ni, outer):
        hi = min(ni, lo + outer)
        v = np.matmul(at[lo:hi], w3, out=vbuf[:hi - lo]).reshape(hi - lo, n_ori, n)
        bu = bt[lo:hi][:, plan.k_of_um]  # (c, U, O): B_i[u, m]
        for lo2 in range(lo, hi, chunk):
            hi2 = min(hi, lo2 + chunk)
            c = hi2 - lo2
            g = np.matmul(bu[lo2 - lo:hi2 - lo], v[lo2 - lo:hi2 - lo], out=gbuf[:c])
            g = g.reshape(c, nu * n)
            with np.errstate(divide="ignore", invalid="ignore"):
                lg = np.log(g, out=lbuf[:c])
                if safe:
                    lg = xlogy(g, g, out=lg)
                else:
                    lg *= g  # NaN where G == 0 (underflow): redone below with 0 log 0 = 0
                out += w[lo2:hi2] @ lg
    if not safe and not np.all(np.isfinite(out)):
        return _glogg_dense(model, plan, a, b, w, chunk, safe=True)
    return out


# Choose the BLAS path of :func:`entropy_fast` when R J > ratio U N O (multiply-adds of the
# sparse product against those of the batched one); measured crossover on the paper's sizes.
_DENSE_RATIO = 0.22
# Values of G per block (fresh large arrays cost page faults; small ones stay in cache): rows
# x particles for the sparse path, particles x U N for the BLAS one (and its V products).
_BLOCK = 1 << 17
_DENSE_BLOCK = 1 << 16
_V_BLOCK = 1 << 19


def _use_dense(model: EntropyModel, plan: _GridPlan, n_rows: int, nu: int) -> bool:
    """The BLAS path of :func:`entropy_fast` (one position shift, many rows (u, y))."""
    return bool(len(plan.pos_shift) == 1 and n_rows * model.sensor.n_neighbours
                > _DENSE_RATIO * nu * model.sensor.n_train * len(model.grid_orientations))


def fast_path(model: EntropyModel, particles, weights, shifts) -> str:
    """The code path :func:`entropy_fast` takes for these inputs: ``"dense"`` (batched BLAS
    products over all (u, y), :func:`_glogg_dense`), ``"sparse"`` (the J-neighbour product
    over the rows (u, y in Y_u)) on a product grid, or ``"general"`` (phi tabulated per
    (u, n), any training set).  For checks that must reach every path."""
    x, w = _clean_weights(particles, weights)
    shifts = np.atleast_2d(np.asarray(shifts, dtype=np.float64))
    if not (model.is_grid and shifts.shape[1] == 3):
        return "general"
    nu, n = shifts.shape[0], model.sensor.n_train
    k = model.snap(shift_poses(x, shifts, model.sensor.periodic))
    n_rows = len(np.unique((k + n * np.arange(nu)[:, None]).ravel()))
    return "dense" if _use_dense(model, _grid_plan(model, shifts), n_rows, nu) else "sparse"


def entropy_fast(model: EntropyModel, particles, weights, shifts) -> np.ndarray:
    """H(u) of Fig. 1 (exact phi at x_i(u)), vectorised; equal to the literal version.

    (:func:`repro.active.entropy_kernel.evaluate` is the same computation compiled with numba,
    benchmarked against this one; not used by the experiments, see its module docstring.)

    All (action, observation) pairs (u, y), y in Y_u, become the rows r of one sparse matrix
    S[r, c] = lambda of training point n among the neighbours of y, with c the column of
    (u, n), so that G[r, i] = p(y | x_i(u)) = (S @ Phi)[r, i], Phi[c, i] = phi(x_i(u) | x_n).
    On a product grid the columns are the distinct separable factor pairs of
    :class:`_GridPlan` (688 instead of U N = 7744 for the paper's 22 pans), otherwise one
    column per (u, n).  With g = pi_i G,

        sum_i g log(g / p) = sum_i pi_i G log G + sum_i pi_i log(pi_i) G - log p sum_i pi_i G,

    the last two are linear in G and come from S @ (Phi @ [pi, pi log pi]) (on a grid a
    (G P) x K matrix product of the factors), without any R x I array; only the first needs G
    elementwise: one log per (r, i), by particle blocks that stay in cache.  When Y_u holds
    most training images (many spread particles) a BLAS formulation over all (u, y) is faster
    (:func:`_glogg_dense`).  Work O(U I |Y_u| J), as in the paper.
    """
    x, w = _clean_weights(particles, weights)
    shifts = np.atleast_2d(np.asarray(shifts, dtype=np.float64))
    nu, ni, n = shifts.shape[0], x.shape[0], model.sensor.n_train
    sen = model.sensor
    xs = shift_poses(x, shifts, sen.periodic)  # (U, I, D)
    k = model.snap(xs)  # (U, I)
    flat = (k + n * np.arange(nu)[:, None]).ravel()
    p_uy = np.bincount(flat, weights=np.tile(w, nu), minlength=nu * n)  # p(y|u), (U*N,)
    rows = np.flatnonzero(p_uy)  # the pairs (u, y in Y_u), sorted by u
    ru, ry = np.divmod(rows, n)
    wl = np.column_stack([w, w * np.log(w)])  # (I, 2)
    dense = False
    if model.is_grid and shifts.shape[1] == 3:
        plan = _grid_plan(model, shifts)
        a, b = _grid_factors(model, plan, x)  # (G P, I), (K, I)
        cols = plan.row_cols[rows]  # (R, J)
        lin_c = np.stack([((a * wl[:, q]) @ b.T)[plan.col_pos, plan.col_ori] for q in (0, 1)],
                         axis=1)  # (C, 2): sum_i [pi, pi log pi]_i Phi[c, i]

        dense = _use_dense(model, plan, len(rows), nu)
        if not dense:
            phi = _grid_phi(plan, a, b)  # (C, I)
    else:
        phi = model.phi_to_training(xs).reshape(nu * n, ni)  # (U*N, I)
        cols = ru[:, None] * n + sen.train_neighbours[ry]
        lin_c = phi @ wl

    lam = sen.train_lambdas[ry]  # (R, J)
    # lin[r] = (sum_i pi_i G[r, i], sum_i pi_i log(pi_i) G[r, i])
    if dense:
        glogg = _glogg_dense(model, plan, a, b, w, max(4, _DENSE_BLOCK // (nu * n)))[rows]
        lin = _rows_matrix(lam, cols, len(lin_c)) @ lin_c
    else:
        glogg, lin = _glogg_sparse(lam, cols, phi, w, max(16, _BLOCK // ni), lin_c)
    terms = glogg + lin[:, 1] - np.log(p_uy[rows]) * lin[:, 0]
    return -np.bincount(ru, weights=terms, minlength=nu)


def entropy_snapped_fast(model: EntropyModel, particles, weights, shifts) -> np.ndarray:
    """O(U I^2) variant, exact rearrangement grouped by snapped training point.

    With k_i the training point closest to x_i(u), s_k = sum_{i: k_i = k} pi_i (= p(y_k|u)),
    t_k = sum_{i: k_i = k} pi_i log pi_i and M[y, k] = p(y | x_k) (eq. 5, precomputed):

        sum_i g log g = sum_k (M[y,k] t_k + M[y,k] log M[y,k] s_k),
        sum_i g       = sum_k M[y,k] s_k,

    so H(u) = -sum_{y in Y_u} [ (M t)_y + (M log M s)_y - log s_y (M s)_y ].
    """
    x, w = _clean_weights(particles, weights)
    shifts = np.atleast_2d(np.asarray(shifts, dtype=np.float64))
    nu = shifts.shape[0]
    n = model.sensor.n_train
    xs = shift_poses(x, shifts, model.sensor.periodic)
    k = model.snap(xs)  # (U, I)
    flat = (k + n * np.arange(nu)[:, None]).ravel()
    s = np.bincount(flat, weights=np.tile(w, nu), minlength=nu * n).reshape(nu, n)
    t = np.bincount(flat, weights=np.tile(xlogy(w, w), nu), minlength=nu * n).reshape(nu, n)
    m, mlogm = model.table, model.table_xlogx
    q_glogg = t @ m.T + s @ mlogm.T  # (U, N): sum_i g log g for each y
    q_g = s @ m.T  # (U, N): sum_i g for each y
    mask = s > 0
    logs = np.log(np.where(mask, s, 1.0))
    return -np.where(mask, q_glogg - logs * q_g, 0.0).sum(axis=1)
