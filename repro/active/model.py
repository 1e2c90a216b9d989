"""Training-set geometry for the expected entropy H(u) of Porta, Terwijn and Kröse (2003,
sec. IV-B): the closest training point of a shifted particle (Fig. 1, line 4), phi at the
training poses, the tables of eq. (5), and the particle-set helpers every evaluation shares.

Conventions (every H(u) in :mod:`repro.active`): 0 log 0 = 0 (a term with g = 0 contributes
nothing); particles with zero weight are dropped before the evaluation (they carry no
probability mass, and keeping them would put a y with p(y|u) = 0 into Y_u, making log(g/p)
infinite); the weights are normalised to sum to one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.special import xlogy

from repro.appearance.sensor_model import NearestNeighbourSensorModel
from repro.geometry import wrap_angle

__all__ = ["EntropyModel", "clean_weights", "particle_spread", "should_trigger", "shift_poses"]


def shift_poses(poses: np.ndarray, shifts: np.ndarray, periodic: np.ndarray) -> np.ndarray:
    """x_i(u) for every action: poses (I, D) + shifts (U, D) -> (U, I, D), angles wrapped.

    A pan action moves only the camera orientation and adds no noise (sec. IV-B), so the
    particles are shifted, not blurred.
    """
    out = np.asarray(poses, dtype=np.float64)[None, :, :] + np.asarray(shifts, np.float64)[:, None]
    if np.any(periodic):
        out[..., periodic] = wrap_angle(out[..., periodic])
    return out


def clean_weights(particles: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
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
    x, w = clean_weights(particles, weights)
    xs = x[:, list(dims)]
    mean = w @ xs
    return float(w @ ((xs - mean) ** 2).sum(axis=1))


def should_trigger(particles: np.ndarray, weights: np.ndarray, threshold: float) -> bool:
    """True when the particle variance (m^2) exceeds ``threshold``: run action selection."""
    return particle_spread(particles, weights) > float(threshold)



_clean_weights = clean_weights  # the name the older modules used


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
    _plans: dict = field(default_factory=dict, repr=False)  # shifts -> _GridPlan (vectorised)
    _dense_lambdas: np.ndarray | None = field(default=None, repr=False)
    _kernel_tables: tuple | None = field(default=None, repr=False)  # compiled kernel
    _kernel_plans: dict = field(default_factory=dict, repr=False)  # shifts -> kernel keys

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
