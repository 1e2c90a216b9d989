"""Topological Markov localization (Martín, Matellán, Cañas, Agüero).

The belief ``Bel`` is a probability vector over the states of a topological map. Node ``k``
of the map gives the four states ``4k .. 4k+3`` (orientations North, East, South, West, in that
order, so that a right turn adds one and a left turn subtracts one modulo four).

Two atomic steps update the belief:

* the movement step (eq 4) ``Bel_t(s') = sum_s p(s'|s,a) Bel_{t-1}(s)`` with the action model
  of Table 1, stored as one sparse column-stochastic matrix ``T_a[s', s] = p(s'|s,a)`` per
  action (eq 7);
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

N_DIRS = 4
DIR_NAMES = ("N", "E", "S", "W")
#: unit vectors of the four orientations in world coordinates (x east, y north)
DIR_VECTORS = np.array([[0.0, 1.0], [1.0, 0.0], [0.0, -1.0], [-1.0, 0.0]])

#: Table 1 of the paper: probability of executing the action 0, 1, 2, 3 times.
#: Turns: N (nothing), T, TT, TTT; go forward: N, F, FF, FFF.
TABLE1_TURN = (0.15, 0.70, 0.15, 0.0)
TABLE1_FORWARD = (0.20, 0.60, 0.15, 0.05)
ACTIONS = ("F", "TL", "TR")


def state_index(node: int | np.ndarray, direction: int | np.ndarray):
    """State of node ``k`` facing ``direction`` (0 N, 1 E, 2 S, 3 W): ``4k + direction``."""
    return N_DIRS * np.asarray(node) + np.asarray(direction)


def state_node(state: int | np.ndarray):
    """Node of a state (``s // 4``)."""
    return np.asarray(state) // N_DIRS


def state_dir(state: int | np.ndarray):
    """Orientation of a state (``s % 4``)."""
    return np.asarray(state) % N_DIRS


def _check_probs(probs: Sequence[float], name: str) -> np.ndarray:
    p = np.asarray(probs, dtype=float)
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
    """Unknown initial position, eq 1: ``Bel_0(s_i) = 1/|S|``."""
    if n_states <= 0:
        raise ValueError(f"n_states must be positive, got {n_states}")
    return np.full(n_states, 1.0 / n_states)


def known_belief(n_states: int, state: int, delta: float = 1e-4) -> np.ndarray:
    """Known initial state ``j``, eq 2-3: ``Bel_0(s_j) = 1 - delta``, others ``0 + delta``.

    As printed, eq 2-3 sum to ``1 + (|S| - 2) delta``; we normalise the vector afterwards
    (with delta = 1e-4 and ~150 states the true state keeps ~0.985 of the mass).
    """
    if not 0 <= state < n_states:
        raise ValueError(f"state {state} outside [0, {n_states})")
    if not 0.0 <= delta < 0.01:
        raise ValueError(f"delta must satisfy 0 <= delta << 0.01 (eq 2-3), got {delta}")
    b = np.full(n_states, float(delta))
    b[state] = 1.0 - delta
    return b / b.sum()


def entropy(bel: np.ndarray, normalised: bool = True) -> float:
    """Entropy of the belief, eq 10: ``H(Bel) = -sum_s Bel(s) log Bel(s)`` (natural log).

    With ``normalised=True`` (default) the value is divided by ``log |S|``, the entropy of the
    uniform belief, giving the paper's 0..1 scale (0: one state, 1: uniform). ``0 log 0 = 0``.
    """
    b = np.asarray(bel, dtype=float)
    if b.ndim != 1 or b.size == 0:
        raise ValueError("entropy: expected a non-empty 1-D belief")
    if not np.all(np.isfinite(b)) or np.any(b < 0):
        raise ValueError("entropy: belief has negative or non-finite entries")
    s = b.sum()
    if s <= 0:
        raise ValueError("entropy: belief sums to zero")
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
        if not self.tables:
            raise ValueError("SensorModel needs at least one sensation table")
        fixed = []
        n_states = None
        for c, t in enumerate(self.tables):
            t = np.ascontiguousarray(t, dtype=float)
            if t.ndim != 2:
                raise ValueError(f"sensation {c}: table must be 2-D (values, states)")
            if n_states is None:
                n_states = t.shape[1]
            elif t.shape[1] != n_states:
                raise ValueError(f"sensation {c}: {t.shape[1]} states, expected {n_states}")
            if not np.all(np.isfinite(t)) or np.any(t < 0):
                raise ValueError(f"sensation {c}: table has negative or non-finite entries")
            fixed.append(t)
        self.tables = fixed
        self.n_states = int(n_states)
        if not self.names:
            self.names = tuple(f"o{c}" for c in range(len(fixed)))

    def likelihood(self, obs: Sequence[int | None]) -> np.ndarray:
        """``prod_c p(o_c|s)`` for all states (eq 9). ``None`` marks a missing sensation."""
        if len(obs) != len(self.tables):
            raise ValueError(f"observation has {len(obs)} sensations, expected {len(self.tables)}")
        lik = None
        for c, (o, t) in enumerate(zip(obs, self.tables, strict=True)):
            if o is None:
                continue
            o = int(o)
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

    ``transition`` is the (sparse or dense) column-stochastic matrix ``T[s', s]``.
    """
    return transition @ bel


def correct(
    bel: np.ndarray, lik: np.ndarray, on_zero: str = "keep"
) -> tuple[np.ndarray, bool]:
    """Observation step, eq 6/8: ``Bel(s) = eta p(o|s) Bel(s)``.

    Returns ``(belief, degenerate)``. If ``sum_s p(o|s) Bel(s)`` is zero or not finite (an
    observation every state with mass finds impossible), the update is undefined; then
    ``degenerate`` is True and the fallback is ``on_zero``:

    * ``"keep"`` (default): ignore the observation, return the predicted belief unchanged;
    * ``"uniform"``: the robot declares itself lost and restarts from eq 1;
    * ``"raise"``: raise ``ValueError``.
    """
    post = lik * bel
    z = post.sum()
    if z > 0 and np.isfinite(z):
        return post / z, False
    if on_zero == "keep":
        return bel.copy(), True
    if on_zero == "uniform":
        return uniform_belief(bel.size), True
    if on_zero == "raise":
        raise ValueError("observation has zero likelihood in every state with belief mass")
    raise ValueError(f"on_zero must be 'keep', 'uniform' or 'raise', got {on_zero!r}")


class TopologicalMarkov:
    """The paper's localizer: action model (Table 1, eq 7) + independent sensations (eq 9).

    Parameters
    ----------
    transitions : dict
        action name -> column-stochastic ``(|S|, |S|)`` matrix (see :func:`build_action_model`).
    sensor : SensorModel
        the sensations ``p(o_c|s)``.
    on_zero : str
        fallback of :func:`correct` for an all-zero likelihood.
    """

    def __init__(self, transitions: dict, sensor: SensorModel, on_zero: str = "keep"):
        self.transitions = dict(transitions)
        self.sensor = sensor
        self.on_zero = on_zero
        for a, t in self.transitions.items():
            if t.shape != (sensor.n_states, sensor.n_states):
                raise ValueError(f"action {a}: shape {t.shape} does not match the sensor model")
        self.n_states = sensor.n_states
        self.n_degenerate = 0

    def predict(self, bel: np.ndarray, action: str) -> np.ndarray:
        """Movement step (eq 4)."""
        try:
            t = self.transitions[action]
        except KeyError:
            raise ValueError(
                f"unknown action {action!r}; expected one of {sorted(self.transitions)}"
            ) from None
        return predict(bel, t)

    def update(self, bel: np.ndarray, obs: Sequence[int | None]) -> np.ndarray:
        """Observation step (eq 9), normalised; all-zero likelihoods use ``on_zero``."""
        post, degenerate = correct(bel, self.sensor.likelihood(obs), self.on_zero)
        self.n_degenerate += int(degenerate)
        return post

    def step(self, bel: np.ndarray, action: str | None, obs: Sequence[int | None]) -> np.ndarray:
        """One iteration: movement step (skipped if ``action`` is None), then observation."""
        if action is not None:
            bel = self.predict(bel, action)
        return self.update(bel, obs)

    def run(self, bel0: np.ndarray, actions, observations) -> np.ndarray:
        """Filter a whole sequence; returns the beliefs after each step, shape (T, |S|)."""
        out = np.empty((len(observations), self.n_states))
        bel = np.asarray(bel0, dtype=float)
        for t, (a, o) in enumerate(zip(actions, observations, strict=True)):
            bel = self.step(bel, a, o)
            out[t] = bel
        return out


def belief_mode(bel: np.ndarray) -> int:
    """Most probable state (the mode of Bel; ties go to the lowest index)."""
    return int(np.argmax(bel))
