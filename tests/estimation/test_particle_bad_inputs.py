"""The auxiliary particle filter on bad and degenerate numbers."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.estimation.particle import AuxiliaryParticleFilter, uniform_poses

NAN, INF = float("nan"), float("inf")
PER = np.array([False, False, True])
LOW, HIGH = np.array([0.0, 0.0, -np.pi]), np.array([4.0, 2.0, np.pi])
X = np.array([[1.0, 1.0, 0.0], [2.0, 1.0, 0.5], [3.0, 0.5, -1.0], [0.5, 1.5, 2.0]])
ONES = lambda p: np.ones(len(p))  # noqa: E731


def pf(**kw):
    return AuxiliaryParticleFilter(X, np.random.default_rng(0), periodic=PER,
                                   bounds=(LOW, HIGH), **kw)


def lik_with(value):
    def f(p):
        out = np.ones(len(p))
        out[1] = value
        return out
    return f


def stages(first, second):
    """A likelihood answering ``first`` on its first call, ``second`` afterwards."""
    calls = []

    def f(p):
        calls.append(1)
        return (first if len(calls) == 1 else second)(p)
    return f


def _set(attr, value):
    f = pf()
    setattr(f, attr, value)


BAD = [
    # construction
    (lambda: AuxiliaryParticleFilter(np.full((2, 3), NAN), np.random.default_rng(0)),
     ValueError, "NaN"),
    (lambda: AuxiliaryParticleFilter(np.zeros((0, 3)), np.random.default_rng(0)), ValueError,
     "particles"),
    (lambda: AuxiliaryParticleFilter(np.zeros(3), np.random.default_rng(0)), ValueError,
     "particles"),
    (lambda: AuxiliaryParticleFilter([["a", "b", "c"]], np.random.default_rng(0)), TypeError,
     "particles"),
    (lambda: AuxiliaryParticleFilter([[True, False, True]], np.random.default_rng(0)),
     TypeError, "particles"),
    (lambda: AuxiliaryParticleFilter(X, None), TypeError, "rng"),
    (lambda: AuxiliaryParticleFilter(X, 0), TypeError, "rng"),
    (lambda: AuxiliaryParticleFilter(X, np.random.default_rng(0), periodic=[True]), ValueError,
     "periodic"),
    (lambda: AuxiliaryParticleFilter(X, np.random.default_rng(0), periodic=[0, 0, 1]),
     ValueError, "periodic"),
    (lambda: pf(collapse_floor=NAN), ValueError, "collapse_floor"),
    (lambda: pf(collapse_floor=-1.0), ValueError, "collapse_floor"),
    (lambda: pf(collapse_floor=INF), ValueError, "collapse_floor"),
    (lambda: pf(collapse_floor="0"), TypeError, "collapse_floor"),
    (lambda: pf(collapse_floor=True), TypeError, "collapse_floor"),
    (lambda: AuxiliaryParticleFilter(X, np.random.default_rng(0), bounds=(LOW, LOW - 1)),
     ValueError, "bounds"),
    (lambda: AuxiliaryParticleFilter(X, np.random.default_rng(0), bounds=(LOW * NAN, HIGH)),
     ValueError, "low"),
    (lambda: AuxiliaryParticleFilter(X, np.random.default_rng(0), bounds=(LOW[:2], HIGH[:2])),
     ValueError, "bounds"),
    (lambda: AuxiliaryParticleFilter(X, np.random.default_rng(0), bounds="ab"), ValueError,
     "bounds"),
    # step: the likelihood
    (lambda: pf().step(lik_with(INF)), ValueError, "particle 1"),
    (lambda: pf().step(lik_with(NAN)), ValueError, "particle 1"),
    (lambda: pf().step(lik_with(-1.0)), ValueError, "negative"),
    (lambda: pf().step(lambda p: -np.ones(len(p))), ValueError, "negative"),
    (lambda: pf().step(lambda p: np.ones(2)), ValueError, "shape"),
    (lambda: pf().step(lambda p: np.array(["a"] * len(p))), TypeError, "likelihood"),
    (lambda: pf().step(lambda p: np.ones(len(p), bool)), TypeError, "likelihood"),
    (lambda: pf().step(lambda p: None), TypeError, "likelihood"),
    (lambda: pf().step("likelihood"), TypeError, "likelihood"),
    (lambda: pf().step(ONES, delta=[NAN, 0, 0]), ValueError, "delta"),
    (lambda: pf().step(ONES, delta=[0, 0]), ValueError, "delta"),
    (lambda: pf().step(ONES, noise_sigma=[-0.1, 0, 0]), ValueError, "noise_sigma"),
    (lambda: pf().step(ONES, noise_sigma=[NAN, 0, 0]), ValueError, "noise_sigma"),
    (lambda: pf().step(ONES, noise_sigma=[0.1, 0.1]), ValueError, "noise_sigma"),
    (lambda: pf().step(ONES, recover="sampler"), TypeError, "recover"),
    (lambda: pf().step(lambda p: np.zeros(len(p)), recover=lambda n, r: np.full((n, 3), NAN)),
     ValueError, "recovery sampler"),
    (lambda: pf().step(lambda p: np.zeros(len(p)), recover=lambda n, r: np.zeros((2, 3))),
     ValueError, "recovery sampler"),
    (lambda: pf().step(stages(ONES, lik_with(INF)), noise_sigma=[0.1, 0.1, 0.1]), ValueError,
     "particle 1"),
    (lambda: pf().step(stages(ONES, lik_with(NAN)), noise_sigma=[0.1, 0.1, 0.1]), ValueError,
     "particle 1"),
    # other methods and attributes
    (lambda: pf().shift([NAN, 0, 0]), ValueError, "delta"),
    (lambda: pf().shift([0, 0]), ValueError, "delta"),
    (lambda: pf().spread(dims=(0, 5)), ValueError, "dims"),
    (lambda: pf().spread(dims=()), ValueError, "dims"),
    (lambda: pf().spread(dims=(0.5,)), TypeError, "dims"),
    (lambda: _set("weights", np.full(4, NAN)), ValueError, "weights"),
    (lambda: _set("weights", np.array([-0.5, 0.5, 0.5, 0.5])), ValueError, "weights"),
    (lambda: _set("weights", np.full(4, 0.5)), ValueError, "sum to 1"),
    (lambda: _set("weights", np.full(3, 1 / 3)), ValueError, "weights"),
    (lambda: _set("particles", np.full((4, 3), NAN)), ValueError, "particles"),
    (lambda: _set("particles", np.zeros((5, 3))), ValueError, "particles"),
    # uniform_poses
    (lambda: uniform_poses(-1, LOW, HIGH, np.random.default_rng(0)), ValueError, "n"),
    (lambda: uniform_poses(2.5, LOW, HIGH, np.random.default_rng(0)), TypeError, "n"),
    (lambda: uniform_poses(True, LOW, HIGH, np.random.default_rng(0)), TypeError, "n"),
    (lambda: uniform_poses(5, HIGH, LOW, np.random.default_rng(0)), ValueError, "bounds"),
    (lambda: uniform_poses(5, LOW * NAN, HIGH, np.random.default_rng(0)), ValueError, "low"),
    (lambda: uniform_poses(5, LOW, HIGH * INF, np.random.default_rng(0)), ValueError, "high"),
    (lambda: uniform_poses(5, LOW, HIGH, None), TypeError, "rng"),
    (lambda: uniform_poses(5, LOW, HIGH, np.random.default_rng(0), periodic=[True]),
     ValueError, "periodic"),
]


@pytest.mark.parametrize("call,exc,match", BAD, ids=range(len(BAD)))
def test_bad_argument_gives_one_clear_line(refuses, call, exc, match):
    refuses(call, exc, match)


# ---------------------------------------------------------------- documented fallbacks


def test_likelihood_nan_everywhere_collapses_as_documented():
    f = pf()
    info = f.step(lambda p: np.full(len(p), NAN))
    assert info.collapsed and np.all(np.isfinite(f.particles))
    np.testing.assert_allclose(f.weights, 0.25)
    f = pf()
    assert f.step(ONES, noise_sigma=[0.1, 0.1, 0.1]).collapsed is False
    f = pf()  # NaN everywhere in the second stage too
    lik = stages(ONES, lambda p: np.full(len(p), NAN))
    assert f.step(lik, noise_sigma=[0.1, 0.1, 0.1]).collapsed


@pytest.mark.parametrize("scale", [1e-320, 1e-300, 1e300, 1e308])
def test_tiny_or_huge_likelihoods_weight_the_particles_instead_of_collapsing(scale):
    f = pf()
    info = f.step(lambda p: np.array([1.0, 0.0, 0.0, 0.0]) * scale)
    assert not info.collapsed
    assert np.all(f.particles == X[0])  # only the particle with mass survives
    assert info.log_evidence == pytest.approx(np.log(0.25 * scale), rel=1e-6)


def test_second_stage_ratio_overflow_keeps_the_best_particle():
    f = pf()

    def second(p):  # first stage: every point barely possible; then 1e300 / 1e-300 overflows
        out = np.full(len(p), 1e-300)
        out[0] = 1e300
        return out

    info = f.step(stages(lambda p: np.full(len(p), 1e-300), second),
                  noise_sigma=[0.01, 0.01, 0.01])
    assert not info.collapsed and np.isfinite(f.weights).all()
    assert f.weights.sum() == pytest.approx(1.0) and f.weights[0] == pytest.approx(1.0)


# ---------------------------------------------------------------- properties


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(-320, 307), min_size=4, max_size=4), st.integers(0, 2**31 - 1),
       st.booleans())
def test_weights_stay_normalised_and_non_negative(log_lik, seed, noise):
    rng = np.random.default_rng(seed)
    lik = 10.0 ** np.array(log_lik)
    lik[rng.random(4) < 0.3] = 0.0
    f = AuxiliaryParticleFilter(X, rng, periodic=PER, bounds=(LOW, HIGH))
    info = f.step(lambda p: lik.copy(), noise_sigma=[0.01, 0.01, 0.01] if noise else None)
    assert np.all(np.isfinite(f.particles))
    assert np.all(f.weights >= 0) and f.weights.sum() == pytest.approx(1.0, abs=1e-12)
    assert info.collapsed == (not np.any(lik > 0))
    if not info.collapsed and not noise:  # copies of predicted points with mass only
        kept = {tuple(r) for r in f.particles}
        assert kept <= {tuple(X[i]) for i in np.flatnonzero(lik > 0)}
