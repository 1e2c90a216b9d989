"""T-M1: optimality of the flow correspondence against brute force and networkx."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.tracking.association import (
    assignment_cost,
    brute_force_assign,
    cost_matrix,
    flow_assign,
    flow_assign_networkx,
    gate_radius,
    greedy_assign,
)

pts = st.lists(
    st.tuples(st.floats(-3, 3, allow_nan=False), st.floats(-3, 3, allow_nan=False)),
    min_size=0,
    max_size=5,
)


@settings(max_examples=60, deadline=None)
@given(pts, pts, st.floats(0.2, 4.0))
def test_flow_matches_brute_force(a, b, gate):
    old = np.array(a).reshape(-1, 2)
    new = np.array(b).reshape(-1, 2)
    c = cost_matrix(old, new)
    k_f, cost_f = assignment_cost(c, *flow_assign(old, new, gate))
    k_b, cost_b = assignment_cost(c, *brute_force_assign(old, new, gate))
    assert k_f == k_b
    assert cost_f == pytest.approx(cost_b, abs=1e-9)
    r, k = flow_assign(old, new, gate)
    assert len(set(r.tolist())) == len(r) and len(set(k.tolist())) == len(k)
    assert np.all(c[r, k] <= gate)


@settings(max_examples=30, deadline=None)
@given(pts, pts, st.floats(0.2, 4.0))
def test_networkx_reference_same_optimum(a, b, gate):
    old = np.array(a).reshape(-1, 2)
    new = np.array(b).reshape(-1, 2)
    c = cost_matrix(old, new)
    k_f, cost_f = assignment_cost(c, *flow_assign(old, new, gate))
    k_n, cost_n = assignment_cost(c, *flow_assign_networkx(old, new, gate))
    assert k_f == k_n
    assert cost_f == pytest.approx(cost_n, abs=1e-5 * max(1, k_f))


def test_identical_assignments_random_crowd():
    rng = np.random.default_rng(3)
    old = rng.uniform(0, 10, (40, 2))
    new = old + rng.normal(0, 0.2, old.shape)
    new = new[rng.permutation(40)[:35]]
    r1, c1 = flow_assign(old, new, 0.8)
    r2, c2 = flow_assign_networkx(old, new, 0.8)
    assert np.array_equal(r1, r2) and np.array_equal(c1, c2)


def test_greedy_is_suboptimal_on_crossing_case():
    # old object 0 grabs new 0 greedily, leaving old 1 with the far one or none
    old = np.array([[0.0, 0.0], [0.6, 0.0]])
    new = np.array([[0.4, 0.0], [-0.5, 0.0]])
    gate = 0.7
    rg, cg = greedy_assign(old, new, gate)
    rf, cf = flow_assign(old, new, gate)
    assert len(rf) == 2  # maximum flow matches both
    assert len(rg) == 1  # greedy matches old 0 -> new 0 and strands old 1
    c = cost_matrix(old, new)
    assert assignment_cost(c, rf, cf)[0] > assignment_cost(c, rg, cg)[0]


def test_greedy_global_and_sequential_on_simple_case():
    old = np.array([[0.0, 0.0], [1.0, 0.0]])
    new = np.array([[1.05, 0.0], [0.05, 0.0]])
    for order in ("sequential", "global"):
        r, c = greedy_assign(old, new, 0.5, order=order)
        assert r.tolist() == [0, 1] and c.tolist() == [1, 0]
    with pytest.raises(ValueError):
        greedy_assign(old, new, 0.5, order="bogus")


@pytest.mark.parametrize("fn", [flow_assign, flow_assign_networkx, greedy_assign])
def test_empty_and_vanishing(fn):
    e = np.zeros((0, 2))
    one = np.array([[1.0, 2.0]])
    for old, new in [(e, e), (e, one), (one, e)]:
        r, c = fn(old, new, 1.0)
        assert r.size == 0 and c.size == 0
    # all objects vanish beyond the gate
    r, c = fn(one, one + 5.0, 1.0)
    assert r.size == 0
    r, c = fn(one, one + 0.1, 1.0)
    assert r.tolist() == [0] and c.tolist() == [0]


def test_bad_input():
    with pytest.raises(ValueError, match="NaN"):
        flow_assign(np.array([[np.nan, 0.0]]), np.array([[0.0, 0.0]]), 1.0)
    with pytest.raises(ValueError, match=r"\(n, 2\)"):
        cost_matrix(np.zeros((3, 3)), np.zeros((2, 2)))
    with pytest.raises(ValueError):
        gate_radius(0.0)
    assert gate_radius(1 / 3, v_max=2.0, margin=0.3) == pytest.approx(2 / 3 + 0.3)


def test_shift_failure_of_section6():
    """Linear arrangement; the leftmost disappears and a new one appears at the right: a
    maximum flow with a wide gate shifts every assignment; the local gate prevents it."""
    old = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    new = np.array([[1.0, 0.0], [2.0, 0.0], [3.0, 0.0]])
    r, c = flow_assign(old, new, 1.5)  # wide search: max flow forces three pairs
    assert len(r) == 3 and c.tolist() == [0, 1, 2]  # old 0 -> new 0 etc.: shift to the right
    r, c = flow_assign(old, new, 0.5)  # local search: two correct pairs
    assert r.tolist() == [1, 2] and c.tolist() == [0, 1]


@settings(max_examples=40, deadline=None)
@given(pts, pts, st.floats(0.2, 4.0))
def test_component_solver_matches_brute_force(a, b, gate):
    old = np.array(a).reshape(-1, 2)
    new = np.array(b).reshape(-1, 2)
    c = cost_matrix(old, new)
    k_f, cost_f = assignment_cost(c, *flow_assign(old, new, gate, method="components"))
    k_b, cost_b = assignment_cost(c, *brute_force_assign(old, new, gate))
    assert k_f == k_b and cost_f == pytest.approx(cost_b, abs=1e-9)


@pytest.mark.parametrize("seed", range(5))
def test_component_solver_equals_dense_on_crowds(seed):
    rng = np.random.default_rng(seed)
    n = 150
    old = rng.uniform(0, 15, (n, 2))
    new = np.vstack([old[: n - 10] + rng.normal(0, 0.3, (n - 10, 2)), rng.uniform(0, 15, (7, 2))])
    new[0] = old[0]  # a zero-length edge must survive the sparse distance matrix
    new = new[rng.permutation(len(new))]
    d = flow_assign(old, new, 1.0, method="dense")
    s = flow_assign(old, new, 1.0, method="components")
    assert np.array_equal(d[0], s[0]) and np.array_equal(d[1], s[1])
    with pytest.raises(ValueError):
        flow_assign(old, new, 1.0, method="bogus")


def test_weighted_flow_reveals_merge():
    from repro.tracking.association import merge_hints, weighted_flow

    old = np.array([[2.0, 0.3], [2.1, -0.3], [5.0, 3.0]])
    new = np.array([[2.05, 0.0], [5.0, 3.1]])  # the first two merged into one object
    w_old, w_new = [8, 7, 5], [15, 5]
    f = weighted_flow(old, new, w_old, w_new, 1.0)
    assert f.sum() == 20 and f[0, 0] == 8 and f[1, 0] == 7 and f[2, 1] == 5
    assert merge_hints(f, w_new).tolist() == [0]
    # unit capacities: the flow is a matching and cannot show the merge
    fu = weighted_flow(old, new, [1, 1, 1], [1, 1], 1.0)
    assert fu.sum(axis=0).max() == 1 and merge_hints(fu, [1, 1]).size == 0
    assert weighted_flow(np.zeros((0, 2)), new, [], w_new, 1.0).shape == (0, 2)
    with pytest.raises(ValueError):
        weighted_flow(old, new, [1, 2], w_new, 1.0)
