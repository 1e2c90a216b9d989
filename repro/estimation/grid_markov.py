"""Markov localization on a 2-D position grid (Kröse, Vlassis and Bunschoten 2002, sec. 2).

The belief p(x) over the robot position is held on the free cells of a regular grid.

* **Motion** (eq 1): p(x_t | u, x_{t-1}) = N(x_t; x_{t-1} + u, sigma(u)^2 I) with
  sigma(u) = sigma_0 + k |u| (our reconstruction: odometry errors grow with the distance
  driven).  The Gaussian is separable, so the prediction over the whole rectangular grid is
  exact as two small matrix products, K_y B K_x^T; mass that lands on occupied cells is
  dropped and the belief renormalised (the robot cannot be inside furniture).
* **Observation** (eq 3): p(x | z) proportional to p(y | x) p(x), with p(y|x) from any
  observation model given as log-likelihoods per free cell (here the Parzen model, eq 5).

Numeric edges. A motion noise much smaller than the cell (sigma / cell below about 1/40 for a
displacement between cell centres) makes every kernel value exp(-d^2 / 2 sigma^2) underflow to
0; the kernels are then computed in log space, shifted by their largest exponent, which
leaves the normalised prediction exact (the mass goes to the nearest cells, as sigma -> 0
implies) instead of 0/0. A sigma whose (d / sigma)^2 overflows is refused, naming sigma0 and
sigma_per_m. When the prediction leaves no mass on a free cell (all of it moved off the grid
or onto occupied cells) the belief restarts uniform: the robot is lost, and
:attr:`GridMarkov.resets` counts how often that happened. Beliefs, likelihoods, positions and
displacements that are not finite, of the wrong shape or without mass are refused in one line
naming the argument.

Rows of the grid run along y, columns along x: ``belief[iy, ix]`` is the probability of the
cell centred at ``(xs[ix], ys[iy])``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PositionGrid", "GridMarkov"]


@dataclass(frozen=True)
class PositionGrid:
    """A regular grid of cell centres with a mask of the cells the robot can occupy.

    Attributes
    ----------
    xs : numpy.ndarray, shape (nx,)
        Cell centres along x (m), evenly spaced.
    ys : numpy.ndarray, shape (ny,)
        Cell centres along y (m), evenly spaced with the same spacing.
    free : numpy.ndarray of bool, shape (ny, nx)
        True for cells the robot can be in.
    """

    xs: np.ndarray
    ys: np.ndarray
    free: np.ndarray

    def __post_init__(self):
        try:
            xs, ys = np.asarray(self.xs, float), np.asarray(self.ys, float)
            free = np.asarray(self.free, bool)
        except (TypeError, ValueError):
            raise ValueError("xs, ys and free must be arrays (cell centres and a mask)"
                             ) from None
        if xs.ndim != 1 or ys.ndim != 1 or len(xs) < 1 or len(ys) < 1:
            raise ValueError(f"xs and ys must be non-empty 1-D arrays of cell centres, got "
                             f"shapes {xs.shape} and {ys.shape} (a grid with no cells)")
        if not (np.all(np.isfinite(xs)) and np.all(np.isfinite(ys))):
            raise ValueError("xs and ys must be finite cell centres")
        steps = np.concatenate([np.diff(xs), np.diff(ys)])
        if len(steps) and (steps.min() <= 0 or np.ptp(steps) > 1e-6 * steps.max()):
            raise ValueError("xs and ys must be increasing and evenly spaced with one spacing "
                             f"(got steps from {steps.min():g} to {steps.max():g})")
        if free.shape != (len(ys), len(xs)):
            raise ValueError(f"free must have shape (ny, nx) = ({len(ys)}, {len(xs)}), got "
                             f"{free.shape}")
        if not free.any():
            raise ValueError("the grid has no free cell")
        object.__setattr__(self, "xs", xs)
        object.__setattr__(self, "ys", ys)
        object.__setattr__(self, "free", free)

    @property
    def cell(self) -> float:
        """Grid spacing (m) (1.0 for a single cell)."""
        for c in (self.xs, self.ys):
            if len(c) > 1:
                return float(c[1] - c[0])
        return 1.0

    @property
    def cells(self) -> np.ndarray:
        """Centres (G, 2) of the free cells, in ``belief[free]`` order."""
        gx, gy = np.meshgrid(self.xs, self.ys)
        return np.column_stack([gx[self.free], gy[self.free]])

    @property
    def n_free(self) -> int:
        return int(self.free.sum())

    def to_grid(self, values: np.ndarray, fill: float = 0.0) -> np.ndarray:
        """Scatter per-free-cell ``values`` (G,) into a (ny, nx) array."""
        out = np.full(self.free.shape, fill, dtype=float)
        out[self.free] = values
        return out


#: half squared exponents above this underflow exp() (exp(-745) is the smallest subnormal)
_UNDERFLOW = 700.0


def _kernel(centres: np.ndarray, shift: float, sigma: float) -> np.ndarray:
    """K[i, j] = exp(-(c_i - c_j - shift)^2 / 2 sigma^2): 1-D motion kernel from j to i.

    When even the largest entry would underflow (sigma far below the spacing), every exponent
    is shifted by the largest one (log space): K is then exp(m / 2) times the kernel, a
    constant factor that the prediction's normalisation removes."""
    d = centres[:, None] - centres[None, :] - shift
    with np.errstate(over="ignore"):
        e = (d / sigma) ** 2
    m = e.min()
    if not np.isfinite(m):
        raise ValueError(f"motion noise sigma(u) = {sigma:g} is too small for the grid "
                         "(squared distances in sigmas overflow): raise sigma0 or "
                         "sigma_per_m")
    if 0.5 * m > _UNDERFLOW:
        e = e - m
    return np.exp(-0.5 * e)


def _displacement(u, name: str = "u", what: str = "a finite displacement (dx, dy)"
                  ) -> np.ndarray:
    try:
        v = np.asarray(u, float)
    except (TypeError, ValueError):
        v = None
    if v is None or v.shape != (2,) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name} must be {what}, got {u!r}")
    return v


@dataclass(frozen=True)
class GridMarkov:
    """Grid Markov localization: Gaussian motion model, any per-cell observation model.

    Parameters
    ----------
    grid : PositionGrid
    sigma0 : float
        Standard deviation (m) of the motion error for a zero displacement.
    sigma_per_m : float
        Additional standard deviation per metre of displacement.
    """

    grid: PositionGrid
    sigma0: float = 0.05
    sigma_per_m: float = 0.15

    def __post_init__(self):
        for name, lo in (("sigma0", "positive"), ("sigma_per_m", ">= 0")):
            v = getattr(self, name)
            try:
                ok = bool(np.isfinite(v)) and (v > 0 if name == "sigma0" else v >= 0)
            except TypeError:
                ok = False
            if not ok:
                raise ValueError(f"{name} must be a finite number {lo}, got {v!r}")
        object.__setattr__(self, "_resets", [0])

    @property
    def resets(self) -> int:
        """How often :meth:`predict` found no mass left on a free cell and restarted uniform."""
        return self._resets[0]

    def uniform(self) -> np.ndarray:
        """The uniform belief over the free cells (unknown start)."""
        b = self.grid.free.astype(float)
        return b / b.sum()

    def sigma(self, u) -> float:
        """Motion noise sigma(u) = sigma0 + sigma_per_m |u|."""
        u = _displacement(u)
        return float(self.sigma0 + self.sigma_per_m * np.hypot(u[0], u[1]))

    def _check(self, belief) -> np.ndarray:
        try:
            b = np.asarray(belief, float)
        except (TypeError, ValueError):
            raise ValueError("belief must be an array of probabilities") from None
        if b.shape != self.grid.free.shape:
            raise ValueError(f"belief must have the grid's shape {self.grid.free.shape}, got "
                             f"{b.shape}")
        if not np.all(np.isfinite(b)) or b.min() < 0:
            raise ValueError("belief must hold finite probabilities >= 0")
        if not b.sum() > 0:
            raise ValueError("belief has no mass (all zero)")
        return b

    def predict(self, belief, u) -> np.ndarray:
        """Motion step: int p(x_t | u, x_{t-1}) p(x_{t-1}) dx_{t-1} on the grid (eq 1).

        Parameters
        ----------
        belief : numpy.ndarray, shape (ny, nx)
        u : array_like, shape (2,)
            Odometry displacement in the world frame (m).
        """
        b = self._check(belief)
        u = _displacement(u)
        s = self.sigma(u)
        ky = _kernel(self.grid.ys, u[1], s)
        kx = _kernel(self.grid.xs, u[0], s)
        out = ky @ b @ kx.T
        out[~self.grid.free] = 0.0
        z = out.sum()
        if not z > 0 or not np.isfinite(z):
            self._resets[0] += 1  # no mass left on a free cell: lost, restart uniform
            return self.uniform()
        return out / z

    def update(self, belief, log_likelihood) -> np.ndarray:
        """Observation step: belief times p(y | x), normalised (eq 3).

        Parameters
        ----------
        belief : numpy.ndarray, shape (ny, nx)
        log_likelihood : numpy.ndarray, shape (G,)
            log p(y | x) at the free cells (``grid.cells`` order).
        """
        b = self._check(belief)
        ll = np.asarray(log_likelihood, float)
        if ll.shape != (self.grid.n_free,):
            raise ValueError(f"log_likelihood must have one value per free cell "
                             f"({self.grid.n_free}), got shape {ll.shape}")
        if np.isnan(ll).any():
            raise ValueError("log_likelihood contains NaN")
        if (ll == np.inf).any():
            raise ValueError("log_likelihood contains +inf (an infinite likelihood)")
        with np.errstate(divide="ignore"):
            lp = np.log(b[self.grid.free]) + ll
        top = lp.max()
        if not np.isfinite(top):
            raise ValueError("log_likelihood is -inf (zero likelihood) wherever the belief is "
                             "non-zero")
        p = np.exp(lp - top)
        return self.grid.to_grid(p / p.sum())

    def mean(self, belief) -> np.ndarray:
        """Posterior mean position (2,)."""
        b = self._check(belief)
        gx, gy = np.meshgrid(self.grid.xs, self.grid.ys)
        return np.array([(b * gx).sum(), (b * gy).sum()])

    def expected_sq_error(self, belief, x_true) -> float:
        """E[|x - x_true|^2] under the belief (m^2)."""
        b = self._check(belief)
        gx, gy = np.meshgrid(self.grid.xs, self.grid.ys)
        x_true = _displacement(x_true, "x_true", "a finite position (x, y)")
        return float((b * ((gx - x_true[0]) ** 2 + (gy - x_true[1]) ** 2)).sum())
