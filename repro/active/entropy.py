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

This module gathers the public names; each job has its own module:

* :mod:`repro.active.model`      -- :class:`EntropyModel` (closest training point, phi, the
  tables of eq. 5), weight cleaning, the particle spread that triggers the selection;
* :mod:`repro.active.literal`    -- :func:`entropy_fig1_literal`, Fig. 1 line by line, and
  :func:`entropy_snapped_literal` (the readable references);
* :mod:`repro.active.kernel`     -- :func:`entropy_exact`, the same H compiled (identical
  particles share their logarithms; product-grid factorisation), with
  :mod:`repro.active.fastmath` (vectorisable log and exp);
* :mod:`repro.active.vectorised` -- :func:`entropy_vectorised`, the same H with numpy
  (sparse / dense / general paths, :func:`fast_path`);
* :mod:`repro.active.snapped`    -- :func:`entropy_snapped_fast`, the O(U I^2) variant;
* :mod:`repro.active.merged`     -- :func:`entropy_merged` (identical particles merged: a
  variant that changes H), :func:`duplication_change`;
* :mod:`repro.active.choice`     -- :func:`entropy_fast` (the exact H the experiments use: the
  compiled kernel) and :func:`select_action` (the choice rule: lowest index among the
  actions within :data:`SELECT_RTOL` of the minimum, for every evaluation);
* :mod:`repro.active.limit`      -- operation counts and the arithmetic limit (P-C2).

Conventions: 0 log 0 = 0; zero-weight particles are dropped before the evaluation; the weights
are normalised to sum to one.
"""

from __future__ import annotations

from repro.active.choice import SELECT_RTOL, entropy_fast, select_action, tied_actions
from repro.active.kernel import entropy_exact
from repro.active.literal import entropy_fig1_literal, entropy_snapped_literal
from repro.active.merged import duplication_change, entropy_merged, merge_identical, split_particle
from repro.active.model import (
    EntropyModel,
    clean_weights,
    particle_spread,
    shift_poses,
    should_trigger,
)
from repro.active.snapped import entropy_snapped_fast
from repro.active.vectorised import entropy_vectorised, fast_path

__all__ = [
    "EntropyModel",
    "SELECT_RTOL",
    "clean_weights",
    "entropy_fig1_literal",
    "entropy_exact",
    "entropy_fast",
    "entropy_vectorised",
    "fast_path",
    "entropy_snapped_literal",
    "entropy_snapped_fast",
    "entropy_merged",
    "merge_identical",
    "duplication_change",
    "split_particle",
    "select_action",
    "tied_actions",
    "particle_spread",
    "should_trigger",
    "shift_poses",
]
