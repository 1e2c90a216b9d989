"""A variant of Fig. 1 (not the paper's): identical particles merged, weights summed, before
evaluating H(u); and the exact effect of duplicating a particle on Fig. 1's H(u).

Fig. 1 sums over particles, so k copies of one particle raise H(u) by log(k) times their summed
g (:func:`duplication_change`): H depends on how the belief is represented, not only on the
belief. Merging first makes it a function of the distribution sum_i pi_i delta(x_i). (The
compiled exact evaluation, :mod:`repro.active.kernel`, also groups identical particles, but
keeps Fig. 1's H: it only shares their logarithms.)
"""

from __future__ import annotations

import math

import numpy as np

from repro.active.model import EntropyModel, clean_weights, shift_poses

__all__ = ["merge_identical", "split_particle", "entropy_merged", "duplication_change"]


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
    x, w = clean_weights(particles, weights)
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
        ``evaluate(model, particles, weights, shifts)`` (default
        :func:`repro.active.choice.entropy_fast`; any of the Fig. 1 evaluations).
    """
    x, w = merge_identical(particles, weights)
    if evaluate is None:
        from repro.active.choice import entropy_fast as evaluate
    return evaluate(model, x, w, shifts)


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
    xc, wc = clean_weights(x, w)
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
