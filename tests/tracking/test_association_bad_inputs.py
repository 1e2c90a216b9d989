"""Correspondence functions refuse bad arguments with one clear line."""

import numpy as np
import pytest

from repro.tracking.association import (
    assignment_cost,
    brute_force_assign,
    cost_matrix,
    flow_assign,
    flow_assign_networkx,
    flow_network,
    gate_radius,
    greedy_assign,
    merge_hints,
    weighted_flow,
)

NAN, INF = float("nan"), float("inf")
OLD = np.array([[0.0, 0.0], [1.0, 0.0]])
NEW = np.array([[0.1, 0.0], [1.1, 0.0], [5.0, 5.0]])
C = cost_matrix(OLD, NEW)
FLOW = np.array([[2, 0, 0], [3, 0, 0]])

BAD = [
    # the gate of every correspondence function
    (lambda: flow_assign(OLD, NEW, NAN), ValueError, "gate"),
    (lambda: flow_assign(OLD, NEW, -1.0), ValueError, "gate"),
    (lambda: flow_assign(OLD, NEW, INF), ValueError, "gate"),
    (lambda: flow_assign(OLD, NEW, "1"), TypeError, "gate"),
    (lambda: flow_assign(OLD, NEW, True), TypeError, "gate"),
    (lambda: flow_assign(OLD, NEW, None), TypeError, "gate"),
    (lambda: flow_assign(OLD, NEW, NAN, method="components"), ValueError, "gate"),
    (lambda: flow_assign(OLD, NEW, NAN, cost=C), ValueError, "gate"),
    (lambda: flow_assign(np.zeros((0, 2)), NEW, NAN), ValueError, "gate"),
    (lambda: greedy_assign(OLD, NEW, NAN), ValueError, "gate"),
    (lambda: greedy_assign(OLD, NEW, -0.5), ValueError, "gate"),
    (lambda: greedy_assign(OLD, NEW, NAN, order="global"), ValueError, "gate"),
    (lambda: flow_assign_networkx(OLD, NEW, NAN), ValueError, "gate"),
    (lambda: flow_network(OLD, NEW, -1.0), ValueError, "gate"),
    (lambda: brute_force_assign(OLD, NEW, -1.0), ValueError, "gate"),
    (lambda: weighted_flow(OLD, NEW, [1, 1], [1, 1, 1], NAN), ValueError, "gate"),
    # other arguments
    (lambda: greedy_assign(np.zeros((0, 2)), NEW, 1.0, order="bogus"), ValueError, "order"),
    (lambda: flow_assign(OLD, NEW, 1.0, method="bogus"), ValueError, "method"),
    (lambda: flow_assign(OLD, NEW, 1.0, cost=C * NAN), ValueError, "cost"),
    (lambda: flow_assign(OLD, NEW, 1.0, cost=-C), ValueError, "cost"),
    (lambda: flow_assign(OLD, NEW, 1.0, cost=C.T), ValueError, "cost"),
    (lambda: flow_assign(OLD, NEW, 1.0, cost=C[0]), ValueError, "cost"),
    (lambda: greedy_assign(OLD, NEW, 1.0, cost=C[:, :2]), ValueError, "cost"),
    (lambda: flow_assign(np.array([[NAN, 0.0]]), NEW, 1.0), ValueError, "NaN"),
    (lambda: flow_assign(np.array([[INF, 0.0]]), NEW, 1.0), ValueError, "NaN"),
    (lambda: cost_matrix(np.zeros((3, 3)), NEW), ValueError, r"\(n, 2\)"),
    (lambda: cost_matrix([["a", "b"]], NEW), TypeError, "centres of gravity"),
    (lambda: cost_matrix([[True, False]], NEW), TypeError, "centres of gravity"),
    (lambda: gate_radius(NAN), ValueError, "dt"),
    (lambda: gate_radius(0.0), ValueError, "dt"),
    (lambda: gate_radius(0.1, v_max=NAN), ValueError, "v_max"),
    (lambda: gate_radius(0.1, v_max=INF), ValueError, "v_max"),
    (lambda: gate_radius(0.1, margin=-1.0), ValueError, "margin"),
    (lambda: gate_radius(True), TypeError, "dt"),
    (lambda: weighted_flow(OLD, NEW, [1.5, 2.0], [1, 1, 1], 1.0), TypeError, "w_old"),
    (lambda: weighted_flow(OLD, NEW, [1, -2], [1, 1, 1], 1.0), ValueError, "capacities"),
    (lambda: weighted_flow(OLD, NEW, [1], [1, 1, 1], 1.0), ValueError, "one weight"),
    (lambda: weighted_flow(OLD, NEW, [True, True], [1, 1, 1], 1.0), TypeError, "w_old"),
    (lambda: merge_hints(FLOW, [5, 1, 1], min_frac=0.0), ValueError, "min_frac"),
    (lambda: merge_hints(FLOW, [5, 1, 1], min_frac=NAN), ValueError, "min_frac"),
    (lambda: merge_hints(FLOW, [5, 1, 1], min_frac=2.0), ValueError, "min_frac"),
    (lambda: merge_hints(-FLOW, [5, 1, 1]), ValueError, "flow"),
    (lambda: merge_hints(FLOW, [5, 1]), ValueError, "w_new"),
    (lambda: merge_hints(FLOW, [5, NAN, 1]), ValueError, "w_new"),
    (lambda: assignment_cost(C, [0, 5], [0, 1]), ValueError, "index"),
    (lambda: assignment_cost(C, [0, 1], [0]), ValueError, "same length"),
    (lambda: assignment_cost(C, [0.5], [0]), TypeError, "rows"),
]


@pytest.mark.parametrize("call,exc,match", BAD, ids=range(len(BAD)))
def test_bad_argument_gives_one_clear_line(refuses, call, exc, match):
    refuses(call, exc, match)


def test_zero_gate_matches_only_identical_positions():
    r, c = flow_assign(OLD, np.vstack([OLD[1], OLD[0] + 0.5]), 0.0)
    assert r.tolist() == [1] and c.tolist() == [0]
    r, c = greedy_assign(OLD, OLD[::-1], 0.0)
    assert r.tolist() == [0, 1] and c.tolist() == [1, 0]


def test_infinite_cost_marks_a_pair_that_never_matches():
    c = C.copy()
    c[0, 0] = INF
    r, k = flow_assign(OLD, NEW, 1.0, cost=c)
    assert (0, 0) not in set(zip(r.tolist(), k.tolist(), strict=True))
