"""Table 1 of Martín et al. pinned entry by entry (the literal numbers of the paper, not the
module's constants), and the action model compared in full with a loop written from eq 7."""

import numpy as np
import pytest

from repro.estimation import markov
from repro.estimation.markov import (
    build_action_model,
    correct,
    entropy,
    known_belief,
    state_dir,
    state_index,
    state_node,
)

#: Table 1 of the paper, typed from the paper: P(executed 0, 1, 2, 3 times)
PAPER_TURN = {0: 0.15, 1: 0.70, 2: 0.15, 3: 0.0}
PAPER_FORWARD = {0: 0.20, 1: 0.60, 2: 0.15, 3: 0.05}


def test_table1_constants_are_the_paper_values():
    assert markov.TABLE1_TURN == tuple(PAPER_TURN[m] for m in range(4))
    assert markov.TABLE1_FORWARD == tuple(PAPER_FORWARD[m] for m in range(4))
    # the defaults of build_action_model are Table 1
    nb = _plus_map()
    default = build_action_model(nb)
    explicit = build_action_model(nb, tuple(PAPER_TURN.values()), tuple(PAPER_FORWARD.values()))
    for a in ("F", "TL", "TR"):
        np.testing.assert_array_equal(default[a].toarray(), explicit[a].toarray())


def _plus_map():
    """A plus-shaped map: centre 0, arms of two nodes N (1, 2), E (3, 4), S (5, 6), W (7, 8)."""
    nb = -np.ones((9, 4), dtype=int)
    for d, (a, b) in enumerate([(1, 2), (3, 4), (5, 6), (7, 8)]):
        back = (d + 2) % 4
        nb[0, d], nb[a, back] = a, 0
        nb[a, d], nb[b, back] = b, a
    return nb


def _reference(nb, turn, fwd):
    """Dense T[s', s] from a plain loop over states and outcomes (eq 7 and the wall rule)."""
    n = 4 * len(nb)
    out = {a: np.zeros((n, n)) for a in ("F", "TL", "TR")}
    for s in range(n):
        k, d = s // 4, s % 4
        for m, p in enumerate(fwd):
            node = k
            for _ in range(m):
                if nb[node, d] >= 0:
                    node = nb[node, d]
            out["F"][4 * node + d, s] += p
        for m, p in enumerate(turn):
            out["TR"][4 * k + (d + m) % 4, s] += p
            out["TL"][4 * k + (d - m) % 4, s] += p
    return out


@pytest.mark.parametrize("turn,fwd", [
    (tuple(PAPER_TURN.values()), tuple(PAPER_FORWARD.values())),
    ((0.1, 0.2, 0.3, 0.4), (0.4, 0.3, 0.2, 0.1)),  # every outcome distinct: catches swaps
    ((0.5, 0.5), (0.25, 0.25, 0.25, 0.125, 0.125)),  # other lengths
])
def test_action_model_equals_the_loop_reference_entry_by_entry(turn, fwd):
    nb = _plus_map()
    got = build_action_model(nb, turn, fwd)
    ref = _reference(nb, turn, fwd)
    for a in ("F", "TL", "TR"):
        np.testing.assert_allclose(got[a].toarray(), ref[a], rtol=0, atol=1e-15, err_msg=a)


def test_each_table1_entry_at_the_centre_of_the_plus():
    T = {a: m.toarray() for a, m in build_action_model(_plus_map()).items()}
    east = state_index(0, 1)
    # go forward facing east from the centre: stay, 3, 4, and 4 again (wall after node 4)
    col = T["F"][:, east]
    assert col[state_index(0, 1)] == 0.20
    assert col[state_index(3, 1)] == 0.60
    assert col[state_index(4, 1)] == pytest.approx(0.15 + 0.05, abs=1e-15)
    assert np.count_nonzero(col) == 3
    # turns from facing north at the centre: 0, 1, 2, 3 quarter turns
    north = state_index(0, 0)
    for m, p in PAPER_TURN.items():
        assert T["TR"][state_index(0, m % 4), north] == p
        assert T["TL"][state_index(0, (-m) % 4), north] == p
    # a right turn from West lands on North (modulo four)
    assert T["TR"][state_index(0, 0), state_index(0, 3)] == 0.70


def test_state_numbering():
    s = state_index(np.array([0, 3, 5]), np.array([2, 0, 3]))
    np.testing.assert_array_equal(s, [2, 12, 23])
    np.testing.assert_array_equal(state_node(s), [0, 3, 5])
    np.testing.assert_array_equal(state_dir(s), [2, 0, 3])


def test_known_belief_eq2_eq3_and_entropy_eq10_values():
    b = known_belief(5, 2, delta=1e-3)
    raw = np.array([1e-3, 1e-3, 1 - 1e-3, 1e-3, 1e-3])
    np.testing.assert_allclose(b, raw / raw.sum(), rtol=1e-14)
    p = np.array([0.5, 0.25, 0.25, 0.0])
    h = 0.5 * np.log(2) + 0.5 * np.log(4)  # nats
    assert entropy(p, normalised=False) == pytest.approx(h, rel=1e-14)
    assert entropy(p) == pytest.approx(h / np.log(4), rel=1e-14)
    assert entropy(np.ones(1)) == 0.0


def test_correct_is_bayes_rule():
    bel = np.array([0.2, 0.3, 0.5])
    lik = np.array([0.9, 0.1, 0.4])
    post, deg = correct(bel, lik)
    np.testing.assert_allclose(post, bel * lik / (bel * lik).sum(), rtol=1e-14)
    assert not deg


def test_bad_probabilities_beliefs_and_entropy_inputs_raise():
    from repro.estimation.markov import uniform_belief

    nb = _plus_map()
    for bad in [(), (0.5, -0.1, 0.6), (np.nan, 1.0), ((0.5, 0.5),), (0.5, 0.5 + 2e-9)]:
        with pytest.raises(ValueError, match="turn_probs"):
            build_action_model(nb, turn_probs=bad)
        with pytest.raises(ValueError, match="forward_probs"):
            build_action_model(nb, forward_probs=bad)
    build_action_model(nb, forward_probs=(0.5, 0.5 + 1e-10))  # within 1e-9
    with pytest.raises(ValueError, match="neighbors"):
        build_action_model(np.full((2, 4), -2))
    with pytest.raises(ValueError, match="neighbors"):
        build_action_model(np.full((2, 4), 2))
    build_action_model(np.full((2, 4), 1))
    with pytest.raises(ValueError, match="no nodes"):
        build_action_model(np.zeros((0, 4), dtype=int))
    with pytest.raises(ValueError, match="n_states"):
        uniform_belief(0)
    assert uniform_belief(1).tolist() == [1.0]
    with pytest.raises(ValueError, match="delta"):
        known_belief(5, 1, delta=0.01)
    known_belief(5, 1, delta=0.0)
    for bad in [np.zeros(0), np.ones((2, 2)), np.array([0.5, -0.1]), np.array([np.inf, 1.0]),
                np.zeros(3)]:
        with pytest.raises(ValueError, match="entropy"):
            entropy(bad)
    assert entropy(np.array([2.0, 2.0])) == pytest.approx(1.0)  # normalised first
    assert entropy(np.array([1.0, 0.0]), normalised=True) == 0.0
    assert entropy(np.array([0.5, 0.5]), normalised=False) == pytest.approx(np.log(2))
