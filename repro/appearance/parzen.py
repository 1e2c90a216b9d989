"""Parzen (kernel density) observation model of Kröse, Vlassis and Bunschoten (2002), sec. 4.

From a training set of positions x_n (2-D) and feature vectors y_n (q-D),

    p(x, y) = 1/N sum_n g_y(y - y_n) g_x(x - x_n)                                   (6)
    p(x)    = 1/N sum_n g_x(x - x_n)                                                (7)
    g_y(y)  = (2 pi)^(-q/2) h^(-q) exp(-|y|^2 / 2h^2),
    g_x(x)  = (2 pi h^2)^(-1) exp(-|x|^2 / 2h^2)                                    (8)

with one width h for both kernels (as in the paper's experiments), and

    p(y | x) = p(x, y) / p(x)                                                       (5)

the observation model used by Markov localization.

The posterior over positions given an observation y, with the Parzen p(x) of eq 7 as the prior,
has a **closed form**: it is the Gaussian mixture

    p(x | y) = p(x, y) / p(y) = sum_n w_n(y) g_x(x - x_n),
    w_n(y) = g_y(y - y_n) / sum_m g_y(y - y_m),

because p(y) = int p(x, y) dx = 1/N sum_n g_y(y - y_n).  With any other prior (a Markov
belief on a grid) the product p(y|x) b(x) has no closed form and is normalised on the grid.

Everything is computed in log space (log-sum-exp), so very small or very large h give finite
numbers instead of 0/0.  ``exclude`` removes one training sample from the model: the
leave-one-out model that sec. 5.1's risk is estimated with.

Numeric edges (documented fallbacks). When h is so small against the distances that
|u|^2 / 2h^2 overflows, every kernel of a row is exp(-inf) = 0, and a ratio of two such sums
(the weights w_n(y), p(y|x) = p(x,y)/p(x)) would be 0/0. Those rows are recomputed with the
squared distances shifted by their row minimum, (|u_n|^2 - min_m |u_m|^2) / 2h^2, an exact
rewriting of the same ratio (the common factor cancels): the weights then go to the nearest
samples, as h -> 0 implies. A quantity that is not a ratio (log p(x), log p(x, y)) keeps
-inf, the log of a density below the float range. When the observation's g_y underflows for
every training sample the likelihood is 0 at every position: :meth:`ParzenModel.log_likelihood`
and :class:`GridLikelihood` raise naming h, and :meth:`ParzenModel.posterior_grid` (normalised
over the cells) shifts log g_y by its maximum, again exact. Squared distances that overflow
(features near 1e154) are refused naming the array.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ParzenModel", "GridLikelihood", "sq_dists", "log_gaussian_kernel", "lse"]


def lse(a: np.ndarray, axis: int = -1, keepdims: bool = False) -> np.ndarray:
    """log sum exp along ``axis`` (a lean ``scipy.special.logsumexp`` for real arrays).

    Rows that are all -inf give -inf (not NaN).
    """
    m = np.max(a, axis=axis, keepdims=True)
    m = np.where(np.isfinite(m), m, 0.0)
    with np.errstate(divide="ignore"):
        out = np.log(np.sum(np.exp(a - m), axis=axis, keepdims=True)) + m
    return out if keepdims else np.squeeze(out, axis=axis)


def sq_dists(a: np.ndarray, b: np.ndarray, what: str = "the points") -> np.ndarray:
    """Squared Euclidean distances (M, N) between the rows of ``a`` (M, k) and ``b`` (N, k).

    Raises ValueError naming ``what`` when they overflow (coordinates near 1e154)."""
    with np.errstate(over="ignore", invalid="ignore"):
        d2 = (a * a).sum(1)[:, None] + (b * b).sum(1)[None, :] - 2.0 * (a @ b.T)
    if not np.all(np.isfinite(d2)):
        raise ValueError(f"squared distances between {what} overflow (values up to "
                         f"{max(np.abs(a).max(initial=0), np.abs(b).max(initial=0)):.3g}): "
                         "scale them")
    return np.maximum(d2, 0.0)


def relative_log_kernel(d2: np.ndarray, h: float, mask: np.ndarray | None = None
                        ) -> np.ndarray:
    """``-(d2 - row minimum) / 2h^2``: a log kernel up to a constant per row (its largest
    entry 0), for ratios of kernel sums where ``-d2 / 2h^2`` would be -inf in a whole row.
    ``mask`` (True: left out) is -inf and not used for the minimum."""
    d = np.where(mask, np.inf, d2) if mask is not None else d2
    lo = d.min(axis=-1, keepdims=True)
    lo = np.where(np.isfinite(lo), lo, 0.0)
    with np.errstate(invalid="ignore", over="ignore"):
        out = -(d - lo) / (2.0 * h * h)
    return np.where(np.isnan(out), -np.inf, out)


def log_gaussian_kernel(d2: np.ndarray, h: float, dim: int) -> np.ndarray:
    """log of an isotropic ``dim``-D Gaussian kernel of width ``h`` at squared distance ``d2``.

    ``log g(u) = -dim/2 log(2 pi) - dim log h - |u|^2 / 2h^2`` (eq 8 for dim = q and dim = 2).
    """
    with np.errstate(over="ignore"):  # |u|^2 / 2h^2 beyond the float range: -inf (a 0 kernel)
        return -0.5 * dim * np.log(2.0 * np.pi) - dim * np.log(h) - d2 / (2.0 * h * h)


def _check_h(h) -> float:
    try:
        h = float(h)
    except (TypeError, ValueError):
        raise ValueError(f"kernel width h must be a number, got {h!r}") from None
    if not np.isfinite(h) or h <= 0.0 or h * h == 0.0 or not np.isfinite(1.0 / (h * h)):
        raise ValueError(f"kernel width h must be positive and finite (h^2 representable), "
                         f"got {h!r}")
    return h


@dataclass(frozen=True)
class ParzenModel:
    """Kernel density model of eqs 6-8 over training pairs (x_n, y_n) with one width h.

    Attributes
    ----------
    positions : numpy.ndarray, shape (N, 2)
        Training positions x_n (m).
    features : numpy.ndarray, shape (N, q)
        Training features y_n (e.g. PCA features, Y = Z V).
    h : float
        Kernel width, the same for g_x and g_y (Kröse et al., sec. 4).
    """

    positions: np.ndarray
    features: np.ndarray
    h: float

    def __post_init__(self):
        x = np.asarray(self.positions, float)
        y = np.asarray(self.features, float)
        if y.ndim == 1:
            y = y[:, None]
        if x.ndim != 2 or x.shape[1] != 2:
            raise ValueError(f"positions must have shape (N, 2), got {x.shape}")
        if y.ndim != 2 or y.shape[0] != x.shape[0]:
            raise ValueError(f"features must have shape (N, q) with N = {x.shape[0]} rows, "
                             f"got {y.shape}")
        if x.shape[0] < 1:
            raise ValueError("a Parzen model needs at least one training sample")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise ValueError("positions and features must be finite")
        object.__setattr__(self, "positions", x)
        object.__setattr__(self, "features", y)
        object.__setattr__(self, "h", _check_h(self.h))

    @property
    def n(self) -> int:
        return int(self.positions.shape[0])

    @property
    def q(self) -> int:
        return int(self.features.shape[1])

    # ----------------------------------------------------------------- kernels
    def _y(self, y) -> np.ndarray:
        y = np.asarray(y, float)
        y = y.reshape(1, -1) if y.ndim == 1 else y
        if y.ndim != 2 or y.shape[1] != self.q:
            raise ValueError(f"observations must have q = {self.q} features, got shape {y.shape}")
        if not np.all(np.isfinite(y)):
            raise ValueError("observations contain NaN or inf")
        return y

    def _x(self, x) -> np.ndarray:
        x = np.asarray(x, float)
        x = x.reshape(1, -1) if x.ndim == 1 else x
        if x.ndim != 2 or x.shape[1] != 2:
            raise ValueError(f"positions must have shape (M, 2), got {x.shape}")
        if not np.all(np.isfinite(x)):
            raise ValueError("positions contain NaN or inf")
        return x

    def log_gy(self, y) -> np.ndarray:
        """log g_y(y_i - y_n), shape (M, N), for observations ``y`` (M, q)."""
        return log_gaussian_kernel(self._d2y(y), self.h, self.q)

    def log_gx(self, x) -> np.ndarray:
        """log g_x(x_i - x_n), shape (M, N), for positions ``x`` (M, 2)."""
        return log_gaussian_kernel(self._d2x(x), self.h, 2)

    def _d2y(self, y) -> np.ndarray:
        return sq_dists(self._y(y), self.features, "the observations y and the features")

    def _d2x(self, x) -> np.ndarray:
        return sq_dists(self._x(x), self.positions, "the positions x and the training "
                        "positions")

    def _excluded(self, exclude) -> np.ndarray | None:
        if exclude is None:
            return None
        m = np.zeros(self.n, bool)
        m[int(exclude)] = True
        return m

    def _mask(self, a: np.ndarray, exclude) -> np.ndarray:
        if exclude is None:
            return a
        idx = int(exclude)
        if not 0 <= idx < self.n:
            raise ValueError(f"exclude must index a training sample in [0, {self.n}), got "
                             f"{exclude!r}")
        if self.n < 2:
            raise ValueError("cannot leave the only training sample out")
        a = a.copy()
        a[..., idx] = -np.inf
        return a

    def _log_norm(self, exclude) -> float:
        return float(np.log(self.n - (exclude is not None)))

    # ----------------------------------------------------------------- densities
    def log_joint(self, x, y, exclude: int | None = None) -> np.ndarray:
        """log p(x_i, y_i) of eq 6 for paired rows of ``x`` (M, 2) and ``y`` (M, q)."""
        x, y = self._x(x), self._y(y)
        if x.shape[0] != y.shape[0]:
            raise ValueError(f"x and y must have the same number of rows, got {x.shape[0]} "
                             f"and {y.shape[0]}")
        a = self._mask(self.log_gx(x) + self.log_gy(y), exclude)
        return lse(a, axis=1) - self._log_norm(exclude)

    def log_marginal_x(self, x, exclude: int | None = None) -> np.ndarray:
        """log p(x) of eq 7 at the rows of ``x`` (M, 2)."""
        return lse(self._mask(self.log_gx(x), exclude), axis=1) - self._log_norm(exclude)

    def log_marginal_y(self, y, exclude: int | None = None) -> np.ndarray:
        """log p(y) = log int p(x, y) dx = log 1/N sum_n g_y(y - y_n), at the rows of ``y``."""
        return lse(self._mask(self.log_gy(y), exclude), axis=1) - self._log_norm(exclude)

    def log_likelihood(self, y, x, exclude: int | None = None,
                       log_gx: np.ndarray | None = None,
                       log_px: np.ndarray | None = None) -> np.ndarray:
        """log p(y | x) = log p(x, y) - log p(x) (eq 5) for one observation ``y`` at many ``x``.

        Parameters
        ----------
        y : array_like, shape (q,)
            One observation.
        x : array_like, shape (G, 2)
            Positions (e.g. the cells of a localization grid).
        log_gx : numpy.ndarray, shape (G, N), optional
            Precomputed :meth:`log_gx` of ``x`` (constant over a run on a fixed grid).
        log_px : numpy.ndarray, shape (G,), optional
            Precomputed :meth:`log_marginal_x` of ``x`` (with the same ``exclude``), likewise.

        Returns
        -------
        numpy.ndarray, shape (G,)
        """
        lgx = self.log_gx(x) if log_gx is None else log_gx
        lgy = self.log_gy(y)[0]
        if not np.isfinite(self._mask(lgy[None, :], exclude).max()):
            raise ValueError(f"p(y | x) = 0 at every position: the observation is so far from "
                             f"every training feature that g_y underflows at h = {self.h:g} "
                             "(a larger h, or posterior_grid, which needs only ratios)")
        num = lse(self._mask(lgx + lgy[None, :], exclude), axis=1)
        with np.errstate(invalid="ignore"):  # -inf - -inf: recomputed below
            if log_px is None:
                out = num - lse(self._mask(lgx, exclude), axis=1)
            else:
                out = num - self._log_norm(exclude) - (np.asarray(log_px, float))
        bad = np.isnan(out)
        if bad.any():  # p(x) underflowed too (x far from every training position): 0/0
            out[bad] = self._relative_log_likelihood(np.asarray(x, float).reshape(-1, 2)[bad],
                                                     lgy, exclude)
        return out

    def _relative_log_likelihood(self, x: np.ndarray, lgy: np.ndarray, exclude) -> np.ndarray:
        """log p(y|x) at positions ``x`` whose g_x underflows for every training position:
        the x-kernel shifted by its row maximum (exact for the ratio p(x, y) / p(x))."""
        rel = relative_log_kernel(self._d2x(x), self.h, self._excluded(exclude))
        return lse(rel + lgy[None, :], axis=1) - lse(rel, axis=1)

    def log_posterior_weights(self, y, exclude: int | None = None) -> np.ndarray:
        """log w_n(y) of the closed-form posterior p(x|y) = sum_n w_n(y) g_x(x - x_n).

        Returns
        -------
        numpy.ndarray, shape (M, N)
            ``logsumexp`` of each row is 0; the excluded sample (leave-one-out) has -inf.
        """
        a = self._weights_exponents(y, exclude)
        return a - lse(a, axis=1, keepdims=True)

    def posterior_weights(self, y, exclude: int | None = None) -> np.ndarray:
        """Mixture weights w_n(y), shape (M, N), rows summing to one."""
        a = self._weights_exponents(y, exclude)
        w = np.exp(a - a.max(axis=1, keepdims=True))
        return w / w.sum(axis=1, keepdims=True)

    def _weights_exponents(self, y, exclude) -> np.ndarray:
        """log g_y(y - y_n) (left-out sample -inf); a row where every entry underflowed to
        -inf is recomputed relative to its nearest sample (same weights, no 0/0)."""
        d2 = self._d2y(y)
        a = self._mask(log_gaussian_kernel(d2, self.h, self.q), exclude)
        dead = ~np.isfinite(a.max(axis=1))
        if dead.any():
            mask = self._excluded(exclude)
            a[dead] = relative_log_kernel(d2[dead], self.h,
                                          None if mask is None else np.broadcast_to(
                                              mask, d2[dead].shape))
        return a

    def log_posterior_density(self, y, x, exclude: int | None = None) -> np.ndarray:
        """log p(x | y) of the closed form (prior p(x) of eq 7) at positions ``x`` (G, 2)."""
        lw = self.log_posterior_weights(y, exclude)[0]
        return lse(self.log_gx(x) + lw[None, :], axis=1)

    def posterior_grid(self, y, cells, log_prior: np.ndarray | None = None,
                       exclude: int | None = None,
                       log_gx: np.ndarray | None = None) -> np.ndarray:
        """Posterior probabilities over grid cells: p(y|x) b(x), normalised to sum to one.

        Parameters
        ----------
        y : array_like, shape (q,)
        cells : array_like, shape (G, 2)
            Cell centres.
        log_prior : numpy.ndarray, shape (G,), optional
            log b(x) of the prior belief (default: uniform over the cells). Cells with prior
            -inf keep probability 0.
        """
        try:
            ll = self.log_likelihood(y, cells, exclude=exclude, log_gx=log_gx)
        except ValueError:
            if not np.isfinite(self._mask(self.log_gy(y), exclude).max()):
                ll = self._relative_y_log_likelihood(y, cells, exclude)
            else:
                raise
        if log_prior is not None:
            log_prior = np.asarray(log_prior, float)
            if log_prior.shape != ll.shape:
                raise ValueError(f"log_prior must have shape {ll.shape}, got {log_prior.shape}")
            ll = ll + log_prior
        top = ll.max()
        if not np.isfinite(top):
            raise ValueError("the prior gives zero probability to every cell" if log_prior
                             is not None else f"p(y | x) underflows to 0 at every cell at h = "
                             f"{self.h:g}: the observation matches only training samples far "
                             "from every cell (a larger h)")
        p = np.exp(ll - top)
        return p / p.sum()

    def _relative_y_log_likelihood(self, y, cells, exclude) -> np.ndarray:
        """log p(y|x) up to a constant over x, with log g_y shifted by its maximum (for a
        posterior normalised over cells when g_y underflows for every training sample)."""
        mask = self._excluded(exclude)
        lgy = relative_log_kernel(self._d2y(y), self.h, None if mask is None else mask[None])[0]
        cells = self._x(cells)
        lgx = self._mask(self.log_gx(cells), exclude)
        with np.errstate(invalid="ignore"):  # -inf - -inf: recomputed below
            out = lse(lgx + lgy[None, :], axis=1) - lse(lgx, axis=1)
        bad = np.isnan(out)
        if bad.any():
            rel = relative_log_kernel(self._d2x(cells[bad]), self.h, mask)
            out[bad] = lse(rel + lgy[None, :], axis=1) - lse(rel, axis=1)
        return out


class GridLikelihood:
    """log p(y | x) of eq 5 at fixed positions (a localization grid) for many observations.

    Equal to :meth:`ParzenModel.log_likelihood` to rounding, but faster when the kernel is
    narrow compared with the spacing of the training positions: for each position x_i only
    the training samples with log g_x(x_i - x_n) within ``span`` nats of the row's largest
    are summed (precomputed once, a sparse row).  For every observation the mass left out
    is bounded by (N - k_i) * max_n g_x * max_n g_y; a row whose bound is not below 1e-16
    of the kept sum is recomputed over all N samples, so the result is exact for any h.

    Parameters
    ----------
    model : ParzenModel
    x : array_like, shape (G, 2)
        The fixed positions.
    span : float
        Width (nats) of the kept band of log g_x per row.
    """

    def __init__(self, model: ParzenModel, x, span: float = 1000.0):
        self.model = model
        self.log_gx = model.log_gx(x)
        dead = ~np.isfinite(self.log_gx.max(axis=1))
        if dead.any():  # g_x underflows at every training position: rows shifted (exact)
            self.log_gx[dead] = relative_log_kernel(
                model._d2x(np.asarray(x, float).reshape(-1, 2)[dead]), model.h)
        top = self.log_gx.max(axis=1)
        keep = self.log_gx >= top[:, None] - float(span)
        self._rows, self._cols = np.nonzero(keep)  # row-major: rows sorted
        self._vals = self.log_gx[self._rows, self._cols]
        counts = keep.sum(axis=1)
        self._start = np.concatenate([[0], np.cumsum(counts)[:-1]])
        # bound on the left-out mass (log), before adding max_n log g_y
        with np.errstate(divide="ignore"):
            self._left = np.log(model.n - counts) + top - float(span)
        self._log_sx = lse(self.log_gx, axis=1)  # log sum_n g_x (eq 7 without 1/N)

    def __call__(self, y, rows: np.ndarray | None = None) -> np.ndarray:
        """log p(y | x_i) for one observation ``y`` (q,), shape (G,).

        ``rows`` (boolean mask of the G positions) restricts the exact recomputation to those
        positions; the others are returned as NaN.
        """
        lgy = self.model.log_gy(y)[0]
        if not np.isfinite(lgy.max()):
            raise ValueError(f"p(y | x) = 0 at every position: the observation is so far from "
                             f"every training feature that g_y underflows at h = "
                             f"{self.model.h:g}")
        v = self._vals + lgy[self._cols]
        vmax = np.maximum.reduceat(v, self._start)
        vmax = np.where(np.isfinite(vmax), vmax, 0.0)  # a kept band that is all -inf: -inf
        ssum = np.add.reduceat(np.exp(v - vmax[self._rows]), self._start)
        with np.errstate(divide="ignore"):
            log_num = np.log(ssum) + vmax
        unsure = self._left + lgy.max() - log_num > -37.0  # e^-37 ~ 1e-16
        if rows is not None:
            unsure &= rows
        if unsure.any():
            log_num[unsure] = lse(self.log_gx[unsure] + lgy[None, :], axis=1)
        out = log_num - self._log_sx
        if rows is not None:
            out[~rows] = np.nan
        return out
