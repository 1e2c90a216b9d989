"""Expected localization error of a Parzen appearance model (Kröse et al. 2002, sec. 5.1).

Sec. 5.1 defines the model's risk as the average loss between the true position of the robot
and its estimate; the text stops before the formula, so the following is our reconstruction
(after Vlassis, Motomura and Kröse, the paper's ref. [9]).  For a sample (x*, y) the expected
loss under the posterior is

    E[L | y] = int L(x*, x) p(x | y) dx,

and the risk is its average over samples.  With the squared Euclidean loss
L(x*, x) = |x - x*|^2 and the closed-form posterior of eqs 6-8 (a Gaussian mixture, see
:mod:`repro.appearance.parzen`) the integral is exact:

    E[|x - x*|^2 | y] = sum_n w_n(y) |x_n - x*|^2 + 2 h^2                     (2-D, width h)

* **Leave-one-out** over the training set: sample n is scored by the model built from the
  other N - 1 samples, w_nm proportional to g_y(y_n - y_m) for m != n, so a training image
  never votes for itself;
* **held-out**: test samples are scored by the model of all N training samples.

:func:`expected_loss_numerical` integrates the posterior of eq 5 numerically on a fine grid
(no mixture algebra), to check the closed form; :func:`loo_risk_literal` is the obviously
correct double loop over sample pairs.

Numeric edges: when h is so small that every kernel of a row underflows, the weights of that
row are computed relative to its nearest other sample (:func:`repro.appearance.parzen.
relative_log_kernel`, an exact rewriting of the same ratio) instead of 0/0; weights with no
finite entry in a row, a numerical posterior that is 0 on the whole integration grid, and
squared distances that overflow are refused naming the argument.
"""

from __future__ import annotations

import math

import numpy as np

from repro.appearance.parzen import ParzenModel, _check_h, lse, relative_log_kernel, sq_dists

__all__ = [
    "loo_log_weights", "expected_losses", "loo_risk", "heldout_risk", "loo_risk_literal",
    "expected_loss_numerical",
]


def _pair(features, positions, what: str) -> tuple[np.ndarray, np.ndarray]:
    y = np.asarray(features, float)
    y = y[:, None] if y.ndim == 1 else y
    x = np.asarray(positions, float)
    if x.ndim != 2 or x.shape[1] != 2:
        raise ValueError(f"{what} positions must have shape (N, 2), got {x.shape}")
    if y.ndim != 2 or y.shape[0] != x.shape[0]:
        raise ValueError(f"{what} features must have shape (N, q) with N = {x.shape[0]}, got "
                         f"{y.shape}")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        raise ValueError(f"{what} features and positions must be finite")
    return y, x


def loo_log_weights(features, h: float) -> np.ndarray:
    """log w_nm of the leave-one-out posteriors, (N, N), with -inf on the diagonal.

    Row n: w_nm = g_y(y_n - y_m) / sum_{k != n} g_y(y_n - y_k) for m != n.
    """
    y = np.asarray(features, float)
    y = y[:, None] if y.ndim == 1 else y
    if y.shape[0] < 2:
        raise ValueError(f"leave-one-out needs at least 2 samples, got {y.shape[0]}")
    h = _check_h(h)
    d2 = sq_dists(y, y, "the features")
    with np.errstate(over="ignore"):  # an exponent beyond the float range: a 0 kernel
        a = -d2 / (2.0 * h * h)
    np.fill_diagonal(a, -np.inf)
    dead = ~np.isfinite(a.max(axis=1))
    if dead.any():  # every other sample's kernel underflowed: relative to the nearest one
        a[dead] = relative_log_kernel(d2[dead], h, np.eye(len(y), dtype=bool)[dead])
    return a - lse(a, axis=1, keepdims=True)


def expected_losses(log_w: np.ndarray, true_positions, train_positions, h: float) -> np.ndarray:
    """E[|x - x*_i|^2 | y_i] = sum_n w_in |x_n - x*_i|^2 + 2 h^2 for every row i of ``log_w``."""
    d2 = sq_dists(np.asarray(true_positions, float), np.asarray(train_positions, float),
                  "the true and the training positions")
    log_w = np.asarray(log_w, float)
    if log_w.ndim != 2 or log_w.shape != d2.shape:
        raise ValueError(f"log_w must have shape {d2.shape} (one row per true position), got "
                         f"{log_w.shape}")
    top = log_w.max(axis=1, keepdims=True)
    if np.isnan(log_w).any() or not np.all(np.isfinite(top)):
        raise ValueError("log_w has a row without a finite weight (or a NaN)")
    w = np.exp(log_w - top)
    w /= w.sum(axis=1, keepdims=True)
    return (w * d2).sum(axis=1) + 2.0 * _check_h(h) ** 2


def loo_risk(features, positions, h: float, per_sample: bool = False):
    """Leave-one-out expected localization error (m^2) over a training set (closed form).

    Parameters
    ----------
    features : array_like, shape (N, q)
    positions : array_like, shape (N, 2)
    h : float
        Kernel width of eqs 6-8.
    per_sample : bool
        Also return the N per-sample expected losses.
    """
    y, x = _pair(features, positions, "training")
    losses = expected_losses(loo_log_weights(y, h), x, x, h)
    return (float(losses.mean()), losses) if per_sample else float(losses.mean())


def heldout_risk(train_features, train_positions, test_features, test_positions, h: float,
                 per_sample: bool = False):
    """Expected localization error (m^2) of test samples under the full training model."""
    y, x = _pair(train_features, train_positions, "training")
    yt, xt = _pair(test_features, test_positions, "test")
    if yt.shape[1] != y.shape[1]:
        raise ValueError(f"test features have {yt.shape[1]} dimensions, training {y.shape[1]}")
    model = ParzenModel(x, y, h)
    losses = expected_losses(model.log_posterior_weights(yt), xt, x, h)
    return (float(losses.mean()), losses) if per_sample else float(losses.mean())


def loo_risk_literal(features, positions, h: float) -> float:
    """The leave-one-out risk as a plain double loop over sample pairs (reference version).

    For each n: the kernel g_y(y_n - y_m) of every m != n (its exponent taken relative to the
    nearest other sample's, so that a tiny h neither underflows nor overflows), the weighted
    mean of |x_n - x_m|^2, plus 2 h^2.
    """
    y, x = _pair(features, positions, "training")
    h = _check_h(h)
    n_samples = len(y)
    if n_samples < 2:
        raise ValueError(f"leave-one-out needs at least 2 samples, got {n_samples}")
    total = 0.0
    for n in range(n_samples):
        d2 = [(float(np.sum((y[n] - y[m]) ** 2)), m) for m in range(n_samples) if m != n]
        nearest = min(d for d, _ in d2)
        expo = [(-(d - nearest) / (2.0 * h * h), m) for d, m in d2]
        top = max(e for e, _ in expo)
        num = den = 0.0
        for e, m in expo:
            k = math.exp(e - top)
            num += k * float(np.sum((x[n] - x[m]) ** 2))
            den += k
        total += num / den + 2.0 * h * h
    return total / n_samples


def expected_loss_numerical(model: ParzenModel, y, x_true, exclude: int | None = None,
                            cell: float | None = None, pad: float = 8.0,
                            max_cells: int = 4_000_000, chunk: int = 20_000) -> float:
    """Brute-force E[|x - x*|^2 | y]: the posterior of eq 5 integrated on a fine grid.

    p(x | y) = p(y | x) p(x) / int p(y | x) p(x) dx with p(y|x) = p(x, y) / p(x) (eqs 5-7),
    i.e. p(x, y) evaluated cell by cell and normalised by its numerical integral; no use of
    the mixture form.  The grid covers the training positions whose kernel g_y(y - y_n) is
    within e^-40 of the largest (the others carry no mass at double precision), padded by
    ``pad`` h, with square cells of side ``cell`` (default h / 4).

    Raises
    ------
    ValueError
        if the grid would have more than ``max_cells`` cells.
    """
    y = np.asarray(y, float).reshape(1, -1)
    x_true = np.asarray(x_true, float).reshape(2)
    h = model.h
    cell = h / 4.0 if cell is None else float(cell)
    lgy = model.log_gy(y)[0]
    if exclude is not None:
        lgy[int(exclude)] = -np.inf
    keep = lgy >= lgy.max() - 40.0
    lo = model.positions[keep].min(axis=0) - pad * h
    hi = model.positions[keep].max(axis=0) + pad * h
    nx, ny = (np.ceil((hi - lo) / cell).astype(int) + 1)
    if nx * ny > max_cells:
        raise ValueError(f"numerical integration grid of {nx} x {ny} cells exceeds max_cells = "
                         f"{max_cells}; use a larger cell")
    gx = lo[0] + cell * np.arange(nx)
    gy = lo[1] + cell * np.arange(ny)
    cells = np.column_stack([np.repeat(gx, ny), np.tile(gy, nx)])
    logp = np.empty(len(cells))
    ys = np.repeat(y, min(chunk, len(cells)), axis=0)
    for s in range(0, len(cells), chunk):
        c = cells[s:s + chunk]
        logp[s:s + len(c)] = model.log_joint(c, ys[:len(c)], exclude=exclude)
    top = logp.max()
    if not np.isfinite(top):
        raise ValueError(f"p(x, y) is 0 on the whole integration grid at h = {h:g} (the "
                         "observation is too far from every training feature): use the closed "
                         "form, which needs only ratios")
    p = np.exp(logp - top)
    d2 = ((cells - x_true) ** 2).sum(axis=1)
    return float((p * d2).sum() / p.sum())
