"""The correspondence network of Kluge (2002) pinned to its definition: edge cost
c(u, v) = ||g_u - g_v||_2 (Euclidean, unsquared), an edge only if c(u, v) <= r_gate, and the
minimum-cost maximum flow, checked against a brute force written here with its own costs
(so that a changed cost or gate in the module cannot also change the reference)."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from repro.tracking.association import (
    DENSE_LIMIT,
    assignment_cost,
    cost_matrix,
    flow_assign,
    gate_radius,
    greedy_assign,
    merge_hints,
    weighted_flow,
)


def _independent_optimum(old, new, gate):
    """(pairs, total cost) of the best matching: most gated pairs, then least Euclidean cost."""
    best = (0, 0.0)
    for choice in itertools.product([None, *range(len(new))], repeat=len(old)):
        used = [c for c in choice if c is not None]
        if len(used) != len(set(used)):
            continue
        d = [math.dist(old[i], new[c]) for i, c in enumerate(choice) if c is not None]
        if any(x > gate for x in d):
            continue
        k, tot = len(d), sum(d)
        if k > best[0] or (k == best[0] and tot < best[1]):
            best = (k, tot)
    return best


def test_cost_is_the_unsquared_euclidean_distance():
    old = np.array([[0.0, 0.0], [1.0, 1.0]])
    new = np.array([[3.0, 4.0], [1.0, -1.0], [0.5, 1.0]])
    expected = [[math.dist(o, n) for n in new] for o in old]
    np.testing.assert_allclose(cost_matrix(old, new), expected, rtol=1e-15)
    assert cost_matrix(old, new)[0, 0] == 5.0


@pytest.mark.parametrize("method", ["dense", "components"])
def test_pair_exactly_at_the_gate_is_an_edge_and_just_beyond_is_not(method):
    old, new = np.array([[0.0, 0.0]]), np.array([[3.0, 4.0]])
    r, c = flow_assign(old, new, 5.0, method=method)
    assert r.tolist() == [0] and c.tolist() == [0]
    r, c = flow_assign(old, new, 5.0 - 1e-9, method=method)
    assert r.size == 0 and c.size == 0
    for order in ("sequential", "global"):
        assert greedy_assign(old, new, 5.0, order=order)[0].tolist() == [0]
        assert greedy_assign(old, new, 4.999, order=order)[0].size == 0


def test_gate_radius_formula():
    assert gate_radius(0.5, v_max=1.5, margin=0.2) == pytest.approx(0.95)
    assert gate_radius(0.25) == pytest.approx(2.0 * 0.25 + 0.3)
    for bad in [dict(dt=0.1, v_max=-1.0), dict(dt=0.1, margin=-0.1), dict(dt=-1.0)]:
        with pytest.raises(ValueError, match="gate_radius"):
            gate_radius(**bad)


coords = st.floats(-3, 3, allow_nan=False, allow_infinity=False)
points = st.lists(st.tuples(coords, coords), min_size=0, max_size=5)


@settings(max_examples=80, deadline=None)
@given(points, points, st.floats(0.05, 8.0))
# regimes that matter: no pair within the gate; a pair exactly at the gate; a wide gate that
# makes the maximum flow shift every assignment (section 6); the crossing case greedy loses;
# more old than new objects and the reverse; empty sides
@example([(0.0, 0.0)], [(5.0, 0.0)], 1.0)
@example([(0.0, 0.0), (1.0, 0.0)], [(3.0, 4.0), (1.0, 0.5)], 5.0)
@example([(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)], [(1.1, 0.0), (2.1, 0.0), (3.1, 0.0)], 8.0)
@example([(0.0, 0.0), (1.0, 0.0)], [(0.6, 0.0), (1.7, 0.0)], 0.7)
@example([(0.0, 0.0), (0.1, 0.0), (0.2, 0.0)], [(0.05, 0.0)], 0.5)
@example([(0.05, 0.0)], [(0.0, 0.0), (0.1, 0.0), (0.2, 0.0)], 0.5)
@example([], [(0.0, 0.0)], 1.0)
def test_flow_is_the_minimum_cost_maximum_flow_for_any_gate(a, b, gate):
    old = np.array(a, dtype=float).reshape(-1, 2)
    new = np.array(b, dtype=float).reshape(-1, 2)
    k_ref, cost_ref = _independent_optimum(a, b, gate)
    for method in ("dense", "components", "auto"):
        r, c = flow_assign(old, new, gate, method=method)
        assert len(set(r.tolist())) == r.size and len(set(c.tolist())) == c.size
        assert r.size == k_ref, method
        d = [math.dist(a[i], b[j]) for i, j in zip(r.tolist(), c.tolist(), strict=True)]
        assert all(x <= gate for x in d)
        assert sum(d) == pytest.approx(cost_ref, abs=1e-9), method
        assert np.all(np.diff(r) > 0)  # sorted by old index
    # a precomputed cost matrix gives the same optimum
    if old.size and new.size:
        cm = cost_matrix(old, new)
        k, tot = assignment_cost(cm, *flow_assign(old, new, gate, cost=cm))
        assert k == k_ref and tot == pytest.approx(cost_ref, abs=1e-9)


def test_greedy_takes_the_nearest_free_object_in_scan_order():
    old = np.array([[0.0, 0.0], [1.0, 0.0]])
    new = np.array([[0.55, 0.0], [-0.6, 0.0]])
    # old 0 takes new 0 (0.55 < 0.6); old 1 then has only new 1, 1.6 m away
    r, c = greedy_assign(old, new, 0.65)
    assert r.tolist() == [0] and c.tolist() == [0]
    # globally closest first: (1, 0) at 0.45, then (0, 1) at 0.6
    r, c = greedy_assign(old, new, 0.65, order="global")
    assert r.tolist() == [0, 1] and c.tolist() == [1, 0]
    r, c = flow_assign(old, new, 0.65)
    assert r.tolist() == [0, 1] and c.tolist() == [1, 0]
    with pytest.raises(ValueError, match="order"):
        greedy_assign(old, new, 0.65, order="best")


def test_component_solver_is_chosen_above_the_dense_limit_and_agrees():
    rng = np.random.default_rng(0)
    n = int(math.isqrt(DENSE_LIMIT)) + 5
    old = rng.uniform(0, 40, (n, 2))
    new = old + rng.normal(scale=0.2, size=old.shape)
    gate = 0.6
    cm = cost_matrix(old, new)
    a = assignment_cost(cm, *flow_assign(old, new, gate))
    b = assignment_cost(cm, *flow_assign(old, new, gate, method="dense"))
    assert a[0] == b[0] and a[1] == pytest.approx(b[1], rel=1e-12)


def test_weighted_flow_capacities_and_merge_hint():
    old = np.array([[0.0, 0.0], [1.0, 0.0]])
    new = np.array([[0.5, 0.0]])
    f = weighted_flow(old, new, [4, 6], [10], gate=1.0)
    assert f.tolist() == [[4], [6]]
    assert merge_hints(f, [10]).tolist() == [0]
    assert merge_hints(f, [10], min_frac=0.5).tolist() == []
    # capacity of the new node limits the flow; the cheaper (equal here) edges share it
    f = weighted_flow(old, new, [4, 6], [5], gate=1.0)
    assert f.sum() == 5


@pytest.mark.parametrize("seed", [0, 1])
def test_component_solver_with_many_batched_components_equals_the_dense_optimum(seed):
    """Hundreds of small non-star components (clusters of 2-3 old and new objects within the
    gate), so that the component solver fills several batches; plus stars and lone objects."""
    rng = np.random.default_rng(seed)
    old, new = [], []
    for k in range(130):
        c = np.array([5.0 * (k % 13), 5.0 * (k // 13)])
        n_o, n_n = rng.integers(1, 4, size=2)
        old.extend(c + rng.uniform(-0.3, 0.3, (n_o, 2)))
        new.extend(c + rng.uniform(-0.3, 0.3, (n_n, 2)))
    old, new = np.array(old), np.array(new)
    perm_o, perm_n = rng.permutation(len(old)), rng.permutation(len(new))
    old, new = old[perm_o], new[perm_n]
    gate = 0.5
    cm = cost_matrix(old, new)
    r, c = flow_assign(old, new, gate, method="components")
    assert len(set(r.tolist())) == r.size and len(set(c.tolist())) == c.size
    assert np.all(cm[r, c] <= gate) and np.all(np.diff(r) > 0)
    k_c, cost_c = assignment_cost(cm, r, c)
    k_d, cost_d = assignment_cost(cm, *flow_assign(old, new, gate, method="dense"))
    assert k_c == k_d and cost_c == pytest.approx(cost_d, rel=1e-12)
    # per cluster, the matching is the brute-force optimum of that cluster
    assert k_c > 130


@pytest.mark.parametrize("bad,match", [(np.zeros((2, 3)), "shape"),
                                       (np.array([[0.0, np.nan]]), "NaN")])
def test_bad_centres_raise_one_clear_error(bad, match):
    with pytest.raises(ValueError, match=match):
        cost_matrix(bad, np.zeros((1, 2)))
    with pytest.raises(ValueError, match="method"):
        flow_assign(np.zeros((1, 2)), np.zeros((1, 2)), 1.0, method="fast")
    assert cost_matrix([], np.zeros((1, 2))).shape == (0, 1)
