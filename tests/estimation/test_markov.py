"""Tests of the topological Markov filter (Martín et al., eq 1-10, Table 1)."""

import numpy as np
import pytest
import scipy.sparse as sp
from hmmlearn.hmm import CategoricalHMM
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.estimation.markov import (
    TABLE1_FORWARD,
    TABLE1_TURN,
    SensorModel,
    TopologicalMarkov,
    build_action_model,
    correct,
    entropy,
    known_belief,
    predict,
    state_index,
    uniform_belief,
)


def chain_neighbors(n):
    """A straight E-W corridor of n nodes."""
    nb = -np.ones((n, 4), dtype=int)
    for k in range(n - 1):
        nb[k, 1] = k + 1
        nb[k + 1, 3] = k
    return nb


def random_neighbors(rng, n):
    nb = -np.ones((n, 4), dtype=int)
    for k in range(n):
        for d in range(4):
            if rng.random() < 0.6:
                nb[k, d] = rng.integers(n)
    return nb


def random_sensor(rng, n_states, sizes=(3, 4, 5)):
    tabs = []
    for m in sizes:
        t = rng.random((m, n_states)) + 1e-3
        tabs.append(t / t.sum(axis=0))
    return SensorModel(tabs)


# ---------------------------------------------------------------- action model (Table 1)


def test_action_model_columns_stochastic_and_sparse():
    rng = np.random.default_rng(0)
    nb = random_neighbors(rng, 12)
    T = build_action_model(nb)
    for a, m in T.items():
        assert sp.issparse(m), a
        np.testing.assert_allclose(np.asarray(m.sum(axis=0)).ravel(), 1.0, atol=1e-14)


def test_forward_outcomes_follow_table1_in_long_corridor():
    T = build_action_model(chain_neighbors(10))["F"].toarray()
    s = state_index(2, 1)  # node 2 facing east
    col = T[:, s]
    for m, p in enumerate(TABLE1_FORWARD):
        assert col[state_index(2 + m, 1)] == pytest.approx(p)
    assert col.sum() == pytest.approx(1.0)
    # facing west from node 2: N stays, F -> 1, FF -> 0, FFF blocked by the wall -> stays at 0
    col = T[:, state_index(2, 3)]
    assert col[state_index(2, 3)] == pytest.approx(0.20)
    assert col[state_index(1, 3)] == pytest.approx(0.60)
    assert col[state_index(0, 3)] == pytest.approx(0.15 + 0.05)


def test_turns_follow_table1():
    T = build_action_model(chain_neighbors(3))
    tl, tr = T["TL"].toarray(), T["TR"].toarray()
    s = state_index(1, 0)  # node 1 facing north
    assert tl[state_index(1, 0), s] == pytest.approx(TABLE1_TURN[0])
    assert tl[state_index(1, 3), s] == pytest.approx(TABLE1_TURN[1])  # left of N is W
    assert tl[state_index(1, 2), s] == pytest.approx(TABLE1_TURN[2])
    assert tr[state_index(1, 1), s] == pytest.approx(TABLE1_TURN[1])  # right of N is E
    assert tr[state_index(1, 2), s] == pytest.approx(TABLE1_TURN[2])
    # turns never change the node
    assert np.all(tl[:, s][[i for i in range(12) if i // 4 != 1]] == 0)


def test_action_model_bad_input():
    with pytest.raises(ValueError, match="sum to 1"):
        build_action_model(chain_neighbors(3), forward_probs=(0.5, 0.4))
    with pytest.raises(ValueError, match="shape"):
        build_action_model(np.zeros((3, 3), dtype=int))
    with pytest.raises(ValueError, match="node index"):
        build_action_model(np.full((2, 4), 5))


# ---------------------------------------------------------------- beliefs / entropy


def test_initial_beliefs_eq1_eq3():
    b = uniform_belief(8)
    assert np.allclose(b, 1 / 8)
    k = known_belief(40, 7, delta=1e-4)
    assert k.sum() == pytest.approx(1.0)
    assert np.argmax(k) == 7
    assert k[7] > 0.99
    assert np.all(k[np.arange(40) != 7] > 0)
    with pytest.raises(ValueError):
        known_belief(40, 7, delta=0.5)
    with pytest.raises(ValueError):
        known_belief(40, 40)


def test_entropy_extremes_and_scale():
    assert entropy(uniform_belief(17)) == pytest.approx(1.0)
    one = np.zeros(17)
    one[3] = 1.0
    assert entropy(one) == 0.0
    two = np.zeros(16)
    two[[1, 9]] = 0.5
    assert entropy(two) == pytest.approx(np.log(2) / np.log(16))
    assert entropy(two, normalised=False) == pytest.approx(np.log(2))
    with pytest.raises(ValueError):
        entropy(np.array([0.5, np.nan]))


# ---------------------------------------------------------------- observation step


def test_likelihood_is_product_of_sensations():
    rng = np.random.default_rng(1)
    sm = random_sensor(rng, 8)
    lik = sm.likelihood((2, 0, 4))
    np.testing.assert_allclose(lik, sm.tables[0][2] * sm.tables[1][0] * sm.tables[2][4])
    # a missing sensation contributes a factor of one
    np.testing.assert_allclose(sm.likelihood((2, None, 4)), sm.tables[0][2] * sm.tables[2][4])
    with pytest.raises(ValueError, match="outside"):
        sm.likelihood((3, 0, 0))
    with pytest.raises(ValueError, match="sensations"):
        sm.likelihood((1, 1))


def test_all_zero_likelihood_fallback():
    bel = np.array([0.5, 0.5, 0.0, 0.0])
    lik = np.array([0.0, 0.0, 1.0, 1.0])  # possible only where the belief has no mass
    post, deg = correct(bel, lik, "keep")
    assert deg and np.array_equal(post, bel) and not np.any(np.isnan(post))
    post, deg = correct(bel, lik, "uniform")
    assert deg and np.allclose(post, 0.25)
    with pytest.raises(ValueError, match="zero likelihood"):
        correct(bel, lik, "raise")
    post, deg = correct(bel, np.full(4, np.nan), "keep")
    assert deg and np.array_equal(post, bel)
    # through the filter: the counter records it, the belief stays finite
    tabs = [np.array([[1.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 1.0]])]
    f = TopologicalMarkov({"F": sp.identity(4, format="csr")}, SensorModel(tabs))
    out = f.step(bel, "F", (1,))
    assert f.n_degenerate == 1
    assert np.all(np.isfinite(out)) and out.sum() == pytest.approx(1.0)


# ---------------------------------------------------------------- against independent filters


def dense_forward(bel0, dense_T, tables, actions, observations):
    """Obviously-correct dense recursion with explicit loops (eq 4 then eq 9)."""
    n = bel0.size
    bel = bel0.copy()
    out = []
    for a, obs in zip(actions, observations, strict=True):
        if a is not None:
            new = np.zeros(n)
            for s2 in range(n):
                for s in range(n):
                    new[s2] += dense_T[a][s2, s] * bel[s]
            bel = new
        for s in range(n):
            for c, o in enumerate(obs):
                bel[s] *= tables[c][o, s]
        bel = bel / bel.sum()
        out.append(bel.copy())
    return np.array(out)


@pytest.mark.parametrize("seed", range(5))
def test_filter_matches_dense_forward_recursion(seed):
    rng = np.random.default_rng(seed)
    n_nodes = int(rng.integers(2, 7))
    T = build_action_model(random_neighbors(rng, n_nodes))
    sm = random_sensor(rng, 4 * n_nodes)
    f = TopologicalMarkov(T, sm)
    n_steps = 12
    acts = [None] + list(rng.choice(["F", "TL", "TR"], n_steps - 1))
    obs = [tuple(int(rng.integers(t.shape[0])) for t in sm.tables) for _ in range(n_steps)]
    bel0 = rng.random(4 * n_nodes)
    bel0 /= bel0.sum()
    ours = f.run(bel0, acts, obs)
    ref = dense_forward(bel0, {a: m.toarray() for a, m in T.items()}, sm.tables, acts, obs)
    np.testing.assert_allclose(ours, ref, rtol=0, atol=1e-12)


@pytest.mark.parametrize("seed", range(4))
def test_filter_matches_hmmlearn_categorical_forward(seed):
    """hmmlearn's forward pass: filtered belief at t = posterior at the end of o_1..t."""
    rng = np.random.default_rng(100 + seed)
    n_nodes = int(rng.integers(2, 6))
    n_states = 4 * n_nodes
    T = build_action_model(random_neighbors(rng, n_nodes))["F"]
    emis = rng.random((n_states, 5)) + 1e-2
    emis /= emis.sum(axis=1, keepdims=True)
    start = rng.random(n_states)
    start /= start.sum()
    hmm = CategoricalHMM(n_components=n_states, n_features=5, init_params="", params="")
    hmm.startprob_ = start
    hmm.transmat_ = T.toarray().T  # hmmlearn is row-stochastic: A[i, j] = p(j | i)
    hmm.emissionprob_ = emis
    X = rng.integers(0, 5, size=(15, 1))
    f = TopologicalMarkov({"F": T}, SensorModel([emis.T]))
    ours = f.run(start, [None] + ["F"] * (len(X) - 1), [(int(x),) for x in X[:, 0]])
    for t in range(len(X)):
        _, post = hmm.score_samples(X[: t + 1])
        np.testing.assert_allclose(ours[t], post[-1], rtol=0, atol=1e-12)


# ---------------------------------------------------------------- properties


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    n_nodes=st.integers(1, 8),
    n_steps=st.integers(1, 10),
    sparse_lik=st.booleans(),
)
def test_belief_normalised_and_entropy_in_unit_interval(seed, n_nodes, n_steps, sparse_lik):
    rng = np.random.default_rng(seed)
    n = 4 * n_nodes
    T = build_action_model(random_neighbors(rng, n_nodes))
    tabs = []
    for m in (2, 3):
        t = rng.random((m, n))
        if sparse_lik:
            t[rng.random((m, n)) < 0.7] = 0.0  # many zeros: degenerate updates happen
        t[0, t.sum(axis=0) == 0] = 1.0
        tabs.append(t / t.sum(axis=0))
    f = TopologicalMarkov(T, SensorModel(tabs))
    bel = uniform_belief(n) if rng.random() < 0.5 else known_belief(n, int(rng.integers(n)))
    for _ in range(n_steps):
        a = str(rng.choice(["F", "TL", "TR"]))
        bel = predict(bel, T[a])
        assert bel.sum() == pytest.approx(1.0, abs=1e-12)
        bel = f.update(bel, (int(rng.integers(2)), int(rng.integers(3))))
        assert np.all(np.isfinite(bel)) and np.all(bel >= 0)
        assert bel.sum() == pytest.approx(1.0, abs=1e-12)
        h = entropy(bel)
        assert -1e-12 <= h <= 1 + 1e-12


def test_benchmark_literal_step_matches_filter():
    from repro.benchmarks.markov import _lists, literal_step, make_filter

    f, bel, obs = make_filter(3, 4, seed=2)
    fast = f.step(bel, "F", obs)
    slow = literal_step(_lists(f.transitions["F"]), [t.tolist() for t in f.sensor.tables],
                        bel.tolist(), obs)
    np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-14)


# ------------------------------------------------------------------ dense and sparse paths
def _random_filter(n_nodes, seed, path):
    from repro.benchmarks.markov import grid_neighbors

    rng = np.random.default_rng(seed)
    rows_ = max(1, int(np.sqrt(n_nodes)))
    nb = grid_neighbors(rows_, n_nodes // rows_)
    T = build_action_model(nb)
    n = 4 * len(nb)
    tabs = []
    for m in (3, 5):
        t = rng.random((m, n)) + 0.01
        tabs.append(t / t.sum(axis=0))
    return TopologicalMarkov(T, SensorModel(tabs), path=path), n


@pytest.mark.parametrize("n_nodes,seed", [(1, 0), (4, 1), (25, 2), (49, 3), (60, 4)])
def test_dense_and_sparse_movement_steps_give_the_same_bits(n_nodes, seed):
    """Every action over a run of steps: the dense product (column-major copy, rows summed
    in column order) and scipy's sparse product give bit-identical beliefs."""
    fd, n = _random_filter(n_nodes, seed, "dense")
    fs, _ = _random_filter(n_nodes, seed, "sparse")
    assert fd.path == "dense" and set(fd._dense) == set(fd.transitions) and not fs._dense
    rng = np.random.default_rng(seed)
    bd = bs = rng.random(n) ** 4  # uneven mass: many partial sums of different sizes
    for k in range(30):
        a = ("F", "TL", "TR")[k % 3]
        obs = (int(rng.integers(3)), None if k % 4 == 0 else int(rng.integers(5)))
        bd, bs = fd.step(bd, a, obs), fs.step(bs, a, obs)
        np.testing.assert_array_equal(bd, bs)
    for a in fd.transitions:  # the products themselves, also for a CSC copy of the matrix
        np.testing.assert_array_equal(fd.predict(bs, a), fs.predict(bs, a))
        np.testing.assert_array_equal(fd.predict(bs, a), fs.transitions[a].tocsc() @ bs)


def test_path_by_size_and_formats_that_stay_sparse():
    from repro.estimation.markov import DENSE_MAX_STATES

    small, n_small = _random_filter(4, 0, "auto")
    big, n_big = _random_filter(DENSE_MAX_STATES // 2, 0, "auto")
    assert n_small <= DENSE_MAX_STATES < n_big
    assert small.path == "dense" and big.path == "sparse" and not big._dense
    coo = {a: t.tocoo() for a, t in small.transitions.items()}  # COO: summed in its own order
    f = TopologicalMarkov(coo, small.sensor, path="dense")
    assert not f._dense
    b = np.full(n_small, 1.0 / n_small)
    np.testing.assert_allclose(f.predict(b, "F"), small.predict(b, "F"), rtol=1e-15)
    with pytest.raises(ValueError, match="path"):
        TopologicalMarkov(small.transitions, small.sensor, path="fast")
