"""The Markov filter on bad and degenerate numbers: one clear error line, or a stable answer."""

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.estimation.markov import (
    SensorModel,
    TopologicalMarkov,
    belief_mode,
    build_action_model,
    correct,
    entropy,
    known_belief,
    predict,
    state_dir,
    state_index,
    state_node,
    uniform_belief,
)

NAN, INF = float("nan"), float("inf")
NB = np.array([[-1, 1, -1, -1], [-1, -1, -1, 0]])  # two nodes in a row, 8 states
T = build_action_model(NB)
TABLE = np.vstack([np.full(8, 0.25), np.full(8, 0.75)])
SENSOR = SensorModel([TABLE, np.full((3, 8), 1 / 3)], names=("a", "b"))
F = TopologicalMarkov(T, SENSOR)
BEL = uniform_belief(8)
LIK = np.linspace(0.1, 0.8, 8)


def _bad_matrix(v):
    m = T["F"].toarray()
    m[0, 0] = v
    return m


BAD = [
    # correct(): likelihoods
    (lambda: correct(np.array([0.5, 0.5]), np.array([-1.0, 2.0])), ValueError, "negative"),
    (lambda: correct(np.array([0.5, 0.5]), np.array([INF, 1.0])), ValueError, "not finite"),
    (lambda: correct(np.array([0.5, 0.5]), np.array([NAN, 1.0])), ValueError, "not finite"),
    (lambda: correct(np.array([0.5, 0.5]), np.array([-INF, 1.0])), ValueError, "not finite"),
    (lambda: correct(np.array([0.5, 0.5]), np.ones(3)), ValueError, "shape"),
    (lambda: correct(np.array([0.5, 0.5]), "ab"), TypeError, "likelihood"),
    (lambda: correct(np.array([0.5, 0.5]), [True, False]), TypeError, "likelihood"),
    # correct(): beliefs and on_zero
    (lambda: correct(np.array([-1.0, 2.0]), np.ones(2)), ValueError, "negative"),
    (lambda: correct(np.array([NAN, 1.0]), np.ones(2)), ValueError, "NaN"),
    (lambda: correct(np.array([INF, 1.0]), np.ones(2)), ValueError, "infinite"),
    (lambda: correct(np.zeros(2), np.ones(2)), ValueError, "no mass"),
    (lambda: correct(np.full((1, 2), 0.5), np.ones(2)), ValueError, "1-D"),
    (lambda: correct(np.zeros(0), np.zeros(0)), ValueError, "non-empty"),
    (lambda: correct([True, False], np.ones(2)), TypeError, "belief"),
    (lambda: correct(BEL, LIK, on_zero="bogus"), ValueError, "on_zero"),
    (lambda: correct(BEL, LIK, on_zero=None), ValueError, "on_zero"),
    # predict()
    (lambda: predict(np.full(8, NAN), T["F"]), ValueError, "NaN"),
    (lambda: predict(-BEL, T["F"]), ValueError, "negative"),
    (lambda: predict(BEL[:4], T["F"]), ValueError, "shape"),
    (lambda: predict(BEL, "T"), TypeError, "transition"),
    # TopologicalMarkov construction
    (lambda: TopologicalMarkov(T, SENSOR, on_zero="bogus"), ValueError, "on_zero"),
    (lambda: TopologicalMarkov(T, SENSOR, on_zero=0), ValueError, "on_zero"),
    (lambda: TopologicalMarkov({"F": _bad_matrix(-0.1)}, SENSOR), ValueError, "negative"),
    (lambda: TopologicalMarkov({"F": _bad_matrix(NAN)}, SENSOR), ValueError, "non-finite"),
    (lambda: TopologicalMarkov({"F": _bad_matrix(0.9)}, SENSOR), ValueError, "sum to 1"),
    (lambda: TopologicalMarkov({"F": sp.identity(4, format="csr")}, SENSOR), ValueError,
     "shape"),
    (lambda: TopologicalMarkov({"F": "matrix"}, SENSOR), TypeError, "transition"),
    (lambda: TopologicalMarkov({}, SENSOR), TypeError, "transitions"),
    (lambda: TopologicalMarkov([T["F"]], SENSOR), TypeError, "transitions"),
    (lambda: TopologicalMarkov({1: T["F"]}, SENSOR), TypeError, "action names"),
    (lambda: TopologicalMarkov(T, "sensor"), TypeError, "sensor"),
    # filter methods
    (lambda: F.predict(BEL, "X"), ValueError, "unknown action"),
    (lambda: F.predict(BEL, ["F"]), ValueError, "unknown action"),
    (lambda: F.predict(uniform_belief(4), "F"), ValueError, "states"),
    (lambda: F.predict(np.full(8, NAN), "F"), ValueError, "NaN"),
    (lambda: F.update(BEL, (1.0, 0)), TypeError, "sensation a"),
    (lambda: F.update(BEL, (True, 0)), TypeError, "sensation a"),
    (lambda: F.update(BEL, ("1", 0)), TypeError, "sensation a"),
    (lambda: F.update(BEL, "10"), TypeError, "observation"),
    (lambda: F.update(BEL, 5), TypeError, "observation"),
    (lambda: F.update(BEL, (2, 0)), ValueError, "outside"),
    (lambda: F.update(BEL, (-1, 0)), ValueError, "outside"),
    (lambda: F.update(BEL, (1,)), ValueError, "sensations"),
    (lambda: F.update(np.r_[BEL[:-1], -0.1], (1, 0)), ValueError, "negative"),
    (lambda: F.step(BEL, "F", (1, 2.5)), TypeError, "sensation b"),
    (lambda: F.run(BEL, [None], [(0, 0), (1, 1)]), ValueError, "same length"),
    (lambda: F.run(BEL, (a for a in [None]), [(0, 0)]), TypeError, "sequences"),
    # belief_mode
    (lambda: belief_mode(np.array([NAN, 1.0])), ValueError, "NaN"),
    (lambda: belief_mode(np.full(3, NAN)), ValueError, "NaN"),
    (lambda: belief_mode(np.zeros(0)), ValueError, "non-empty"),
    (lambda: belief_mode(np.array([-1.0, 2.0])), ValueError, "negative"),
    (lambda: belief_mode(np.zeros(3)), ValueError, "no mass"),
    (lambda: belief_mode(np.ones((2, 2))), ValueError, "1-D"),
    # entropy
    (lambda: entropy(np.zeros(4)), ValueError, "sums to zero"),
    (lambda: entropy(np.zeros(0)), ValueError, "non-empty"),
    (lambda: entropy(np.array([NAN])), ValueError, "non-finite"),
    (lambda: entropy(np.array([-1.0, 2.0])), ValueError, "negative"),
    (lambda: entropy(np.array([INF, 1.0])), ValueError, "non-finite"),
    (lambda: entropy(np.full((2, 2), 0.25)), ValueError, "1-D"),
    (lambda: entropy("ab"), TypeError, "belief"),
    (lambda: entropy([True, False]), TypeError, "belief"),
    (lambda: entropy([0.5, 0.5], normalised="yes"), TypeError, "normalised"),
    # initial beliefs, state numbering
    (lambda: uniform_belief(0), ValueError, "n_states"),
    (lambda: uniform_belief(-1), ValueError, "n_states"),
    (lambda: uniform_belief(True), TypeError, "n_states"),
    (lambda: uniform_belief(2.5), TypeError, "n_states"),
    (lambda: uniform_belief("3"), TypeError, "n_states"),
    (lambda: known_belief(10, 10), ValueError, "outside"),
    (lambda: known_belief(10, -1), ValueError, "outside"),
    (lambda: known_belief(10, 2.0), TypeError, "state"),
    (lambda: known_belief(True, 0), TypeError, "n_states"),
    (lambda: known_belief(10, 2, delta=NAN), ValueError, "delta"),
    (lambda: known_belief(10, 2, delta=-0.1), ValueError, "delta"),
    (lambda: known_belief(10, 2, delta=0.5), ValueError, "delta"),
    (lambda: known_belief(10, 2, delta="0"), TypeError, "delta"),
    (lambda: state_index(1.5, 0), TypeError, "node"),
    (lambda: state_index(-1, 0), ValueError, "node"),
    (lambda: state_index(0, 4), ValueError, "direction"),
    (lambda: state_index(True, 0), TypeError, "node"),
    (lambda: state_node(-1), ValueError, "state"),
    (lambda: state_dir(2.5), TypeError, "state"),
    # action model and sensor model
    (lambda: build_action_model(NB.astype(float)), TypeError, "neighbors"),
    (lambda: build_action_model(NB.astype(bool)), TypeError, "neighbors"),
    (lambda: build_action_model(NB, forward_probs=(0.5, NAN)), ValueError, "forward_probs"),
    (lambda: build_action_model(NB, turn_probs=(True, False)), TypeError, "turn_probs"),
    (lambda: build_action_model(NB, turn_probs=(1.2, -0.2)), ValueError, "turn_probs"),
    (lambda: SensorModel([]), ValueError, "at least one"),
    (lambda: SensorModel("abc"), TypeError, "tables"),
    (lambda: SensorModel([np.ones(3)]), ValueError, "2-D"),
    (lambda: SensorModel([np.full((2, 3), NAN)]), ValueError, "non-finite"),
    (lambda: SensorModel([-np.ones((2, 3))]), ValueError, "negative"),
    (lambda: SensorModel([np.ones((2, 3), bool)]), TypeError, "table"),
    (lambda: SensorModel([np.ones((2, 3)), np.ones((2, 4))]), ValueError, "states"),
    (lambda: SensorModel([np.ones((2, 3))] * 2, names=("a",)), ValueError, "names"),
    (lambda: SensorModel([np.ones((2, 3))], names=(1,)), TypeError, "names"),
]


@pytest.mark.parametrize("call,exc,match", BAD, ids=range(len(BAD)))
def test_bad_argument_gives_one_clear_line(refuses, call, exc, match):
    refuses(call, exc, match)


# ---------------------------------------------------------------- documented fallbacks


@pytest.mark.parametrize("lik", [np.zeros(8), np.full(8, NAN)])
def test_all_zero_or_all_nan_likelihood_keeps_its_fallback(lik):
    post, deg = correct(BEL, lik, "keep")
    assert deg and np.array_equal(post, BEL)
    post, deg = correct(BEL, lik, "uniform")
    assert deg and np.allclose(post, 1 / 8)
    with pytest.raises(ValueError, match="zero likelihood"):
        correct(BEL, lik, "raise")


def test_extreme_but_valid_numbers_give_exact_posteriors():
    half = np.array([0.5, 0.5])
    for lik in ([1e-320, 1e-320], [1e308, 1e308], [5e-324, 5e-324]):
        post, deg = correct(half, np.array(lik))
        assert not deg and post.tolist() == [0.5, 0.5]
    post, deg = correct(np.array([1e-300, 1.0]), np.array([1e300, 1e-300]))
    assert not deg and post == pytest.approx([1.0, 1e-300 / 1.0], rel=1e-12)
    assert entropy(np.array([1e308, 1e308])) == 1.0
    assert entropy(np.array([1e308, 1e308]), normalised=False) == pytest.approx(np.log(2))
    assert entropy(np.array([1e308, 1e308, 0.0, 0.0])) == pytest.approx(0.5)
    assert entropy(np.array([5e-324, 5e-324])) == 1.0
    assert belief_mode(np.array([0.0, 1e-320, 0.0])) == 1


# ---------------------------------------------------------------- properties

EXP = st.floats(-320, 307)


@settings(max_examples=80, deadline=None)
@given(st.lists(EXP, min_size=2, max_size=12), st.lists(EXP, min_size=2, max_size=12),
       st.integers(0, 2**31 - 1))
def test_posterior_is_normalised_non_negative_and_equal_to_log_space(log_lik, log_bel, seed):
    n = min(len(log_lik), len(log_bel))
    rng = np.random.default_rng(seed)
    lik, bel = 10.0 ** np.array(log_lik[:n]), 10.0 ** np.array(log_bel[:n])
    lik[rng.random(n) < 0.2] = 0.0
    if not np.any(bel > 0):
        bel[0] = 1.0
    post, deg = correct(bel, lik, "keep")
    assert np.all(np.isfinite(post)) and np.all(post >= 0)
    assert post.sum() == pytest.approx(1.0, abs=1e-12) or deg
    both = (lik > 0) & (bel > 0)
    assert deg == (not both.any())
    if not deg:  # obviously-correct reference: the product in log space
        logp = np.where(both, np.log(np.where(both, lik, 1)) + np.log(np.where(both, bel, 1)),
                        -np.inf)
        ref = np.exp(logp - logp.max())
        # atol: a product rounded to a subnormal float (5e-324 steps) over an evidence of at
        # least 1e-280 (below it the update works in log space)
        np.testing.assert_allclose(post, ref / ref.sum(), rtol=1e-9, atol=1e-40)


@settings(max_examples=80, deadline=None)
@given(st.lists(st.floats(0, 1), min_size=1, max_size=20).filter(lambda v: sum(v) > 0),
       st.floats(-300, 300))
def test_entropy_does_not_depend_on_the_scale_of_the_belief(b, log_scale):
    b = np.array(b)
    scaled = b * 10.0**log_scale
    if not np.any(scaled > 0):
        return  # the scale underflowed every entry to zero: nothing left to compare
    h = entropy(scaled)
    assert 0.0 <= h <= 1.0 + 1e-12
    if np.all((b == 0) | (scaled > 1e-290)):  # no entry lost to underflow
        assert h == pytest.approx(entropy(b), abs=1e-9)
