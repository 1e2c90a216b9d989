"""The Fig. 1 algorithm of Porta, Terwijn and Kröse (2003), line by line (the readable
reference every faster evaluation is tested against).

    h* <- inf
    For each candidate action u
        Y_u <- {}
        For each particle (pi_i, x_i):  (x', y') in T with minimum ||x' - x_i(u)||;
                                         p(y'|u) += pi_i;  Y_u <- Y_u + {y'}
        h <- 0
        For each y in Y_u, for each particle:
            g <- pi_i sum_j lambda_j(y) phi(x_i(u) | x_j(y))                        (eq. 5)
            h <- h - g log(g / p(y|u))
        If h < h* then h* <- h, u* <- u

The functions here return h for every action; the choice of u* is
:func:`repro.active.choice.select_action`, the same rule for every evaluation. Cost
O(U I^2 J); with x_i(u) replaced by its closest training point (the snapped variant, "equation
5 can be fully pre-computed") O(U I^2).
"""

from __future__ import annotations

import math

import numpy as np

from repro.active.model import EntropyModel, clean_weights

__all__ = ["entropy_fig1_literal", "entropy_snapped_literal"]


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
    x, w = clean_weights(particles, weights)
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
        H(u) of sec. IV-B; choose with :func:`repro.active.choice.select_action`.
    """
    return _fig1(model, particles, weights, shifts, snapped=False, scalar=scalar)


def entropy_snapped_literal(model: EntropyModel, particles, weights, shifts) -> np.ndarray:
    """Like :func:`entropy_fig1_literal` with x_i(u) replaced by its closest training point x'.

    Then eq. (5) is "fully pre-computed" (sec. IV-B): g = pi_i M[y, k_i] with
    M[y, k] = p(y | x_k) from :attr:`EntropyModel.table`, and the cost is O(U I^2), free of J.
    """
    return _fig1(model, particles, weights, shifts, snapped=True)
