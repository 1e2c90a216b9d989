"""Topological Markov localization (Martín, Matellán, Cañas, Agüero).

The belief ``Bel`` is a probability vector over the states of a topological map. Node ``k``
of the map gives the four states ``4k .. 4k+3`` (orientations North, East, South, West, in that
order, so that a right turn adds one and a left turn subtracts one modulo four).

Two atomic steps update the belief:

* the movement step (eq 4) ``Bel_t(s') = sum_s p(s'|s,a) Bel_{t-1}(s)`` with the action model
  of Table 1, stored as one sparse column-stochastic matrix ``T_a[s', s] = p(s'|s,a)`` per
  action (eq 7); for maps of up to :data:`DENSE_MAX_STATES` states the filter multiplies by a
  dense copy instead, which is faster there (the crossover is measured in
  ``repro/benchmarks/markov.py``) and gives the same bits (each row summed in the same
  order, see :class:`TopologicalMarkov`);
* the observation step (eq 6, 8, 9) ``Bel(s) = eta * prod_c p(o_c|s) * Bel(s)`` with one
  independent factor per sensation (ceiling lights, doors ahead, nearby landmarks).

The paper writes eq 5/6/9 without the normaliser ``eta``; a belief has to sum to one, so we
normalise after the product (as in Fox et al. 1999, which the paper cites for the method).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from numba import njit

from repro.checks import as_array, as_bool, as_choice, as_int, as_real, show

N_DIRS = 4
DIR_NAMES = ("N", "E", "S", "W")
#: unit vectors of the four orientations in world coordinates (x east, y north)
DIR_VECTORS = np.array([[0.0, 1.0], [1.0, 0.0], [0.0, -1.0], [-1.0, 0.0]])

#: Table 1 of the paper: probability of executing the action 0, 1, 2, 3 times.
#: Turns: N (nothing), T, TT, TTT; go forward: N, F, FF, FFF.
TABLE1_TURN = (0.15, 0.70, 0.15, 0.0)
TABLE1_FORWARD = (0.20, 0.60, 0.15, 0.05)
ACTIONS = ("F", "TL", "TR")
#: fallbacks of :func:`correct` for an observation impossible in every state with mass
ON_ZERO = ("keep", "uniform", "raise")
#: an evidence ``sum_s p(o|s) Bel(s)`` below this is recomputed in log space (subnormal
#: products would lose their relative precision)
TINY = 1e-280
#: maps of up to this many states use the dense movement step. Measured crossover
#: (``python -m repro bench markov``, AMD EPYC family 26 model 2): the dense product costs
#: |S|^2 multiply-adds but none of scipy's per-call overhead, 2.7 us against 5.2 us at 100
#: states, even at about 200, the sparse product ahead from 400 states on
DENSE_MAX_STATES = 200
PATHS = ("auto", "dense", "sparse")


def _indices(name: str, v, lo: int = 0, hi: int | None = None) -> np.ndarray:
    """``v`` (an integer or integer array; bools and floats refused) with entries in [lo, hi)."""
    as_array(name, v, kind="int")
    a = np.asarray(v)
    if a.size and (a.min() < lo or (hi is not None and a.max() >= hi)):
        bound = f"in [{lo}, {hi})" if hi is not None else f">= {lo}"
        raise ValueError(f"{name} must be {bound}, got {show(v)}")
    return a


def state_index(node: int | np.ndarray, direction: int | np.ndarray):
    """State of node ``k`` (>= 0) facing ``direction`` (0 N, 1 E, 2 S, 3 W): ``4k + direction``."""
    return N_DIRS * _indices("node", node) + _indices("direction", direction, 0, N_DIRS)


def state_node(state: int | np.ndarray):
    """Node of a state (``s // 4``, s >= 0)."""
    return _indices("state", state) // N_DIRS


def state_dir(state: int | np.ndarray):
    """Orientation of a state (``s % 4``, s >= 0)."""
    return _indices("state", state) % N_DIRS


def _check_probs(probs: Sequence[float], name: str) -> np.ndarray:
    p = as_array(name, probs, finite=False)
    if p.ndim != 1 or p.size == 0 or not np.all(np.isfinite(p)) or np.any(p < 0):
        raise ValueError(f"{name}: expected non-negative finite outcome probabilities, got {probs}")
    if abs(p.sum() - 1.0) > 1e-9:
        raise ValueError(f"{name}: outcome probabilities must sum to 1, got {p.sum():.6g}")
    return p


def build_action_model(
    neighbors: np.ndarray,
    turn_probs: Sequence[float] = TABLE1_TURN,
    forward_probs: Sequence[float] = TABLE1_FORWARD,
) -> dict[str, sp.csr_matrix]:
    """Action model ``p(s'|s,a)`` (eq 7) from the node graph and Table 1.

    Parameters
    ----------
    neighbors : (K, 4) int array
        ``neighbors[k, d]`` is the node reached from node ``k`` by going forward in direction
        ``d`` (0 N, 1 E, 2 S, 3 W), or -1 if there is no node that way (a wall).
    turn_probs : sequence of float
        Probability that a 90 deg turn is executed 0, 1, 2, 3, ... times (Table 1, TL/TR:
        N 0.15, T 0.70, TT 0.15, TTT 0.0).
    forward_probs : sequence of float
        Probability that "go forward to the next state with the same orientation" advances
        0, 1, 2, 3, ... nodes (Table 1: N 0.20, F 0.60, FF 0.15, FFF 0.05).

    Returns
    -------
    dict
        ``{"F": T_F, "TL": T_TL, "TR": T_TR}``, each a ``scipy.sparse.csr_matrix`` of shape
        ``(4K, 4K)`` with ``T[s', s] = p(s'|s,a)``; every column sums to one.

    Notes
    -----
    **Reconstruction** (the paper is silent): when going forward runs into a wall before the
    sampled number of nodes has been covered, the robot stays at the last node it could reach,
    so the probability of the missing outcomes piles up there (the action cannot leave the
    map). A turn never changes the node; a left turn subtracts one from the orientation.
    """
    nb = np.asarray(neighbors)
    if nb.dtype.kind not in "iu":
        raise TypeError(f"neighbors must be an integer array (node indices or -1), got dtype "
                        f"{nb.dtype}")
    if nb.ndim != 2 or nb.shape[1] != N_DIRS:
        raise ValueError(f"neighbors must have shape (K, 4), got {nb.shape}")
    n_nodes = nb.shape[0]
    if n_nodes == 0:
        raise ValueError("neighbors: the map has no nodes")
    if np.any((nb < -1) | (nb >= n_nodes)):
        raise ValueError("neighbors: entries must be -1 or a node index in [0, K)")
    pt = _check_probs(turn_probs, "turn_probs")
    pf = _check_probs(forward_probs, "forward_probs")
    n_states = N_DIRS * n_nodes
    nodes = np.repeat(np.arange(n_nodes), N_DIRS)
    dirs = np.tile(np.arange(N_DIRS), n_nodes)
    src = np.arange(n_states)
    out: dict[str, sp.csr_matrix] = {}

    # go forward: follow the neighbour chain m times, stopping at walls
    rows, cols, vals = [], [], []
    cur = nodes.copy()
    for m, p in enumerate(pf):
        if m > 0:
            nxt = nb[cur, dirs]
            cur = np.where(nxt >= 0, nxt, cur)
        if p > 0:
            rows.append(state_index(cur, dirs))
            cols.append(src)
            vals.append(np.full(n_states, p))
    out["F"] = _coo_to_csr(rows, cols, vals, n_states)

    for name, sign in (("TL", -1), ("TR", +1)):
        rows, cols, vals = [], [], []
        for m, p in enumerate(pt):
            if p > 0:
                rows.append(state_index(nodes, (dirs + sign * m) % N_DIRS))
                cols.append(src)
                vals.append(np.full(n_states, p))
        out[name] = _coo_to_csr(rows, cols, vals, n_states)
    return out


def _coo_to_csr(rows, cols, vals, n) -> sp.csr_matrix:
    if not rows:
        raise ValueError("action model: every outcome probability is zero")
    m = sp.coo_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    ).tocsr()  # duplicates (outcomes landing on the same state) are summed
    m.sum_duplicates()
    m.sort_indices()
    return m


# --------------------------------------------------------------------------- beliefs


def uniform_belief(n_states: int) -> np.ndarray:
    """Unknown initial position, eq 1: ``Bel_0(s_i) = 1/|S|`` (``n_states`` an int >= 1)."""
    n_states = as_int("n_states", n_states, lo=1)
    return np.full(n_states, 1.0 / n_states)


def known_belief(n_states: int, state: int, delta: float = 1e-4) -> np.ndarray:
    """Known initial state ``j``, eq 2-3: ``Bel_0(s_j) = 1 - delta``, others ``0 + delta``.

    As printed, eq 2-3 sum to ``1 + (|S| - 2) delta``; we normalise the vector afterwards
    (with delta = 1e-4 and ~150 states the true state keeps ~0.985 of the mass).
    """
    n_states = as_int("n_states", n_states, lo=1)
    state = as_int("state", state)
    if not 0 <= state < n_states:
        raise ValueError(f"state {state} outside [0, {n_states})")
    delta = as_real("delta", delta)
    if not 0.0 <= delta < 0.01:
        raise ValueError(f"delta must satisfy 0 <= delta << 0.01 (eq 2-3), got {delta}")
    b = np.full(n_states, float(delta))
    b[state] = 1.0 - delta
    return b / b.sum()


def entropy(bel: np.ndarray, normalised: bool = True) -> float:
    """Entropy of the belief, eq 10: ``H(Bel) = -sum_s Bel(s) log Bel(s)`` (natural log).

    With ``normalised=True`` (default) the value is divided by ``log |S|``, the entropy of the
    uniform belief, giving the paper's 0..1 scale (0: one state, 1: uniform). ``0 log 0 = 0``.
    ``bel`` need not sum to one (it is normalised first, scaled by its largest entry when the
    sum would overflow, e.g. ``[1e308, 1e308]`` has entropy log 2); it must be finite,
    non-negative and not all zero.
    """
    normalised = as_bool("normalised", normalised)
    b = as_array("entropy: belief", bel, finite=False)
    if b.ndim != 1 or b.size == 0:
        raise ValueError("entropy: expected a non-empty 1-D belief")
    if not np.all(np.isfinite(b)) or np.any(b < 0):
        raise ValueError("entropy: belief has negative or non-finite entries")
    with np.errstate(over="ignore"):
        s = b.sum()
    if s <= 0:
        raise ValueError("entropy: belief sums to zero")
    if not np.isfinite(s):  # entries near the largest float: scale before summing
        b = b / b.max()
        s = b.sum()
    b = b / s
    nz = b[b > 0]
    h = float(-np.sum(nz * np.log(nz)))
    if normalised:
        return h / np.log(b.size) if b.size > 1 else 0.0
    return h


# --------------------------------------------------------------------------- filter


@dataclass
class SensorModel:
    """Independent sensations ``p(o_c|s)`` (eq 9), one table per sensation.

    ``tables[c]`` has shape ``(n_values_c, |S|)``; column ``s`` is the distribution of the
    value of sensation ``c`` in state ``s`` (columns sum to one).
    """

    tables: list[np.ndarray]
    names: tuple[str, ...] = field(default=())

    def __post_init__(self):
        if isinstance(self.tables, (str, bytes, np.ndarray)) or not isinstance(
                self.tables, (list, tuple)):
            raise TypeError(f"SensorModel tables must be a list of 2-D arrays, got "
                            f"{type(self.tables).__name__}")
        if not self.tables:
            raise ValueError("SensorModel needs at least one sensation table")
        fixed = []
        n_states = None
        for c, t in enumerate(self.tables):
            t = np.ascontiguousarray(as_array(f"sensation {c}: table", t, finite=False))
            if t.ndim != 2 or t.size == 0:
                raise ValueError(f"sensation {c}: table must be 2-D (values, states), non-empty")
            if n_states is None:
                n_states = t.shape[1]
            elif t.shape[1] != n_states:
                raise ValueError(f"sensation {c}: {t.shape[1]} states, expected {n_states}")
            if not np.all(np.isfinite(t)) or np.any(t < 0):
                raise ValueError(f"sensation {c}: table has negative or non-finite entries")
            fixed.append(t)
        self.tables = fixed
        self.n_states = int(n_states)
        if isinstance(self.names, str) or not all(isinstance(n, str) for n in self.names):
            raise TypeError(f"SensorModel names must be a tuple of strings, got {show(self.names)}")
        if self.names and len(self.names) < len(fixed):  # (extra names are ignored)
            raise ValueError(f"SensorModel has {len(fixed)} tables but {len(self.names)} names")
        if not self.names:
            self.names = tuple(f"o{c}" for c in range(len(fixed)))

    def likelihood(self, obs: Sequence[int | None]) -> np.ndarray:
        """``prod_c p(o_c|s)`` for all states (eq 9). ``None`` marks a missing sensation.

        ``obs`` holds one integer value (or None) per sensation.
        """
        if isinstance(obs, (str, bytes)) or not hasattr(obs, "__len__"):
            raise TypeError(f"observation must be a sequence of integers or None, got {show(obs)}")
        if len(obs) != len(self.tables):
            raise ValueError(f"observation has {len(obs)} sensations, expected {len(self.tables)}")
        lik = None
        for c, (o, t) in enumerate(zip(obs, self.tables, strict=True)):
            if o is None:
                continue
            o = as_int(f"sensation {self.names[c]}: value", o)
            if not 0 <= o < t.shape[0]:
                raise ValueError(
                    f"sensation {self.names[c]}: value {o} outside [0, {t.shape[0]})"
                )
            lik = t[o].copy() if lik is None else lik * t[o]
        if lik is None:
            return np.ones(self.n_states)
        return lik


def predict(bel: np.ndarray, transition) -> np.ndarray:
    """Movement step, eq 4: ``Bel_t(s') = sum_s p(s'|s,a) Bel_{t-1}(s)``.

    ``transition`` is the (sparse or dense) column-stochastic matrix ``T[s', s]`` of shape
    ``(|S|, |S|)`` (its entries are checked once by :class:`TopologicalMarkov`, not here);
    ``bel`` a finite, non-negative belief with some mass.
    """
    bel, _ = _belief(bel)
    if not (sp.issparse(transition) or isinstance(transition, np.ndarray)):
        raise TypeError(f"transition must be a numpy array or a scipy.sparse matrix, got "
                        f"{type(transition).__name__}")
    if transition.shape != (bel.size, bel.size):
        raise ValueError(f"transition has shape {transition.shape}, expected "
                         f"({bel.size}, {bel.size}) for a belief over {bel.size} states")
    return transition @ bel


def _belief(bel, name: str = "belief", n: int | None = None) -> tuple[np.ndarray, float]:
    """A finite, non-negative 1-D belief with some mass (not necessarily summing to one),
    and its largest entry."""
    b = as_array(name, bel, finite=False)
    if b.ndim != 1 or b.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D array, got shape {b.shape}")
    if n is not None and b.size != n:
        raise ValueError(f"{name} has {b.size} states, the filter {n}")
    top = b.max()
    if b.min() >= 0 and 0 < top < np.inf:  # the common case (NaN fails), two reductions
        return b, float(top)
    if not np.all(np.isfinite(b)):
        raise ValueError(f"{name} contains NaN or infinite values (state "
                         f"{int(np.flatnonzero(~np.isfinite(b))[0])})")
    if np.any(b < 0):
        raise ValueError(f"{name} contains negative values (state "
                         f"{int(np.flatnonzero(b < 0)[0])}: {float(b[b < 0][0])!r})")
    raise ValueError(f"{name} has no mass (every entry is zero)")


def _likelihood(lik, n: int) -> tuple[np.ndarray | None, float]:
    """A finite, non-negative likelihood over n states and its largest entry; (None, nan)
    if every entry is NaN."""
    lk = as_array("likelihood", lik, finite=False)
    if lk.shape != (n,):
        raise ValueError(f"likelihood must have shape ({n},) like the belief, got {lk.shape}")
    top = lk.max()
    if lk.min() >= 0 and top < np.inf:  # the common case (NaN fails), two reductions
        return lk, float(top)
    nan = np.isnan(lk)
    if nan.all():
        return None, np.nan
    if nan.any() or np.any(np.isinf(lk)):
        i = int(np.flatnonzero(~np.isfinite(lk))[0])
        raise ValueError(f"likelihood is not finite in state {i} ({float(lk[i])!r}); only an "
                         "all-NaN likelihood (no sensation could be evaluated) counts as "
                         "impossible")
    if np.any(lk < 0):
        i = int(np.flatnonzero(lk < 0)[0])
        raise ValueError(f"likelihood is negative in state {i} ({float(lk[i])!r})")
    return lk, float(lk.max())


def correct(
    bel: np.ndarray, lik: np.ndarray, on_zero: str = "keep"
) -> tuple[np.ndarray, bool]:
    """Observation step, eq 6/8: ``Bel(s) = eta p(o|s) Bel(s)``.

    Returns ``(belief, degenerate)``. If ``p(o|s) Bel(s)`` is zero in every state (an
    observation every state with mass finds impossible), or the likelihood is NaN in every
    state (no sensation could be evaluated), the update is undefined; then ``degenerate`` is
    True and the fallback is ``on_zero``:

    * ``"keep"`` (default): ignore the observation, return the predicted belief unchanged;
    * ``"uniform"``: the robot declares itself lost and restarts from eq 1;
    * ``"raise"``: raise ``ValueError``.

    ``bel`` must be finite, non-negative and have some mass; ``lik`` finite and non-negative
    (a negative, infinite or partly NaN likelihood raises ``ValueError``). A product that
    under- or overflows (evidence below ``TINY`` = 1e-280 or above 1e308) is normalised in
    log space.
    """
    on_zero = as_choice("on_zero", on_zero, ON_ZERO)
    return _correct(*_belief(bel), lik, on_zero)


def _correct(bel: np.ndarray, top: float, lik, on_zero: str) -> tuple[np.ndarray, bool]:
    """:func:`correct` for a checked belief whose entries are at most ``top``."""
    lik, lik_top = _likelihood(lik, bel.size)
    if lik is not None:
        if lik_top * top * bel.size < 1e300:
            post = lik * bel
            z = post.sum()
        else:
            with np.errstate(over="ignore"):  # an overflowing product is handled below
                post = lik * bel
                z = post.sum()
        if TINY < z < np.inf:
            return post / z, False
        both = (lik > 0) & (bel > 0)
        if both.any():  # the product under- or overflowed: normalise in log space
            logp = np.full(bel.size, -np.inf)
            logp[both] = np.log(lik[both]) + np.log(bel[both])
            post = np.exp(logp - logp.max())
            return post / post.sum(), False
    if on_zero == "keep":
        return bel.copy(), True
    if on_zero == "uniform":
        return uniform_belief(bel.size), True
    raise ValueError("observation has zero likelihood in every state with belief mass")


class TopologicalMarkov:
    """The paper's localizer: action model (Table 1, eq 7) + independent sensations (eq 9).

    Parameters
    ----------
    transitions : dict
        action name -> column-stochastic ``(|S|, |S|)`` matrix (see :func:`build_action_model`).
    sensor : SensorModel
        the sensations ``p(o_c|s)``.
    on_zero : str
        fallback of :func:`correct` for an all-zero likelihood ("keep", "uniform", "raise").
    path : str
        movement step by a dense copy of each sparse matrix (``"dense"``), by the sparse
        matrix (``"sparse"``), or by size (``"auto"``: dense up to
        :data:`DENSE_MAX_STATES` states). Both give the same numbers: scipy's CSR (canonical)
        and CSC products add the terms of each row one at a time in increasing column order,
        and so does the dense product here (adding the exact zeros of the missing entries
        changes no bit); a matrix in another format stays sparse.

    Every transition matrix must be finite, non-negative and column-stochastic (columns sum
    to one within 1e-9), checked here once.
    """

    def __init__(self, transitions: dict, sensor: SensorModel, on_zero: str = "keep",
                 path: str = "auto"):
        if not isinstance(transitions, dict) or not transitions:
            raise TypeError(f"transitions must be a non-empty dict action -> matrix, got "
                            f"{type(transitions).__name__}")
        if not isinstance(sensor, SensorModel):
            raise TypeError(f"sensor must be a SensorModel, got {type(sensor).__name__}")
        self.transitions = dict(transitions)
        self.sensor = sensor
        self.on_zero = as_choice("on_zero", on_zero, ON_ZERO)
        for a, t in self.transitions.items():
            if not isinstance(a, str):
                raise TypeError(f"action names must be strings, got {a!r}")
            if not (sp.issparse(t) or isinstance(t, np.ndarray)):
                raise TypeError(f"action {a}: transition must be a numpy array or a "
                                f"scipy.sparse matrix, got {type(t).__name__}")
            if t.shape != (sensor.n_states, sensor.n_states):
                raise ValueError(f"action {a}: shape {t.shape} does not match the sensor model")
            _check_stochastic(a, t)
        self.n_states = sensor.n_states
        self.n_degenerate = 0
        path = as_choice("path", path, PATHS)
        if path == "auto":
            path = "dense" if self.n_states <= DENSE_MAX_STATES else "sparse"
        self.path = path
        # dense copies (column-major) of the sparse matrices whose product they reproduce
        # bit for bit: CSR with sorted column indices and CSC, both summing each row in
        # increasing column order without fused multiply-adds, as _dense_matvec does
        self._dense = {}
        if path == "dense":
            for a, t in self.transitions.items():
                if sp.issparse(t) and t.format in ("csr", "csc") and t.has_canonical_format:
                    self._dense[a] = np.asfortranarray(t.toarray(), dtype=np.float64)

    def predict(self, bel: np.ndarray, action: str) -> np.ndarray:
        """Movement step (eq 4)."""
        return self._predict(bel, action)[0]

    def _predict(self, bel, action) -> tuple[np.ndarray, float]:
        """Predicted belief and a bound on its entries (a column-stochastic T keeps the sum)."""
        try:
            t = self.transitions[action]
        except (KeyError, TypeError):
            raise ValueError(
                f"unknown action {show(action)}; expected one of {sorted(self.transitions)}"
            ) from None
        b, top = _belief(bel, n=self.n_states)
        dense = self._dense.get(action)
        if dense is not None:
            return _dense_matvec(dense, b), top * b.size
        return t @ b, top * b.size

    def update(self, bel: np.ndarray, obs: Sequence[int | None]) -> np.ndarray:
        """Observation step (eq 9), normalised; all-zero likelihoods use ``on_zero``."""
        return self._update(*_belief(bel, n=self.n_states), obs)

    def _update(self, bel: np.ndarray, top: float, obs) -> np.ndarray:
        post, degenerate = _correct(bel, top, self.sensor.likelihood(obs), self.on_zero)
        self.n_degenerate += int(degenerate)
        return post

    def step(self, bel: np.ndarray, action: str | None, obs: Sequence[int | None]) -> np.ndarray:
        """One iteration: movement step (skipped if ``action`` is None), then observation."""
        if action is None:
            return self.update(bel, obs)
        return self._update(*self._predict(bel, action), obs)

    def run(self, bel0: np.ndarray, actions, observations) -> np.ndarray:
        """Filter a whole sequence; returns the beliefs after each step, shape (T, |S|).

        ``actions`` and ``observations`` have one entry per step (the first action may be
        None: no movement before the first observation).
        """
        if not (hasattr(actions, "__len__") and hasattr(observations, "__len__")):
            raise TypeError("actions and observations must be sequences (lists or tuples)")
        if len(actions) != len(observations):
            raise ValueError(f"actions and observations must have the same length, got "
                             f"{len(actions)} and {len(observations)}")
        out = np.empty((len(observations), self.n_states))
        bel = np.asarray(bel0, dtype=float)
        for t, (a, o) in enumerate(zip(actions, observations, strict=True)):
            bel = self.step(bel, a, o)
            out[t] = bel
        return out


@njit(cache=True)
def _dense_matvec(t, b):
    """t @ b for a column-major t, each row summed in increasing column order (no fused
    multiply-adds, no reordering): the bits of scipy's CSR / CSC product."""
    n, m = t.shape
    out = np.zeros(n)
    for j in range(m):
        bj = b[j]
        col = t[:, j]
        for i in range(n):
            out[i] += col[i] * bj
    return out


def _check_stochastic(action: str, t) -> None:
    data = t.data if sp.issparse(t) else np.asarray(t)
    if data.dtype.kind not in "iuf":
        raise TypeError(f"action {action}: transition entries must be real numbers, got "
                        f"dtype {data.dtype}")
    if not np.all(np.isfinite(data)) or np.any(data < 0):
        raise ValueError(f"action {action}: transition has negative or non-finite entries")
    cols = np.asarray(t.sum(axis=0)).ravel()
    if cols.size and np.max(np.abs(cols - 1.0)) > 1e-9:
        j = int(np.argmax(np.abs(cols - 1.0)))
        raise ValueError(f"action {action}: transition columns must sum to 1 (p(s'|s,a)), "
                         f"column {j} sums to {cols[j]:.6g}")


def belief_mode(bel: np.ndarray) -> int:
    """Most probable state (the mode of Bel; ties go to the lowest index).

    ``bel`` must be finite, non-negative and have some mass (a NaN belief has no mode).
    """
    return int(np.argmax(_belief(bel)[0]))
