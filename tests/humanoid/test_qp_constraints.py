"""The compiled constraint rows of the walking QP (:mod:`repro.humanoid.qp_constraints`, via
:func:`repro.humanoid.qp.build_qp`) against the array form
:func:`repro.humanoid.qp.constraints_numpy`, bit for bit (signed zeros included), over the
phases of a step, horizons, the support's side and rectangle, orientations and CoM states."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.humanoid.qp import Support, WPGParams, build_qp, constraints_numpy, selection

angles = st.floats(-7.0, 7.0, allow_nan=False)
coords = st.floats(-5.0, 5.0, allow_nan=False)


def _same_bits(a, b):
    assert a.shape == b.shape and a.dtype == b.dtype
    assert a.tobytes() == b.tobytes(), np.max(np.abs(a - b))


@settings(max_examples=150, deadline=None)
@given(data=st.data(), N=st.integers(2, 24), step_samples=st.integers(1, 9),
       side=st.sampled_from([1, -1]), theta=angles, foot=st.tuples(coords, coords),
       centre=st.tuples(coords, coords), seed=st.integers(0, 2**32 - 1),
       double_support=st.booleans(), zero_angles=st.booleans())
def test_constraint_rows_equal_the_array_form(data, N, step_samples, side, theta, foot, centre,
                                               seed, double_support, zero_angles):
    params = WPGParams(N=N, step_samples=step_samples)
    remaining = data.draw(st.integers(1, step_samples))
    rng = np.random.default_rng(seed)
    Sc, S = selection(remaining, step_samples, N)
    m = S.shape[1]
    thetas = (np.zeros(m + 2) if zero_angles else theta + rng.uniform(-0.3, 0.3, m + 2))
    half = (np.array([0.04, 0.15]) if double_support else np.asarray(params.foot_half, float))
    support = Support(foot=np.array(foot), theta=0.0 if zero_angles else theta, side=side,
                      remaining=remaining, centre=np.array(centre), half=half)
    com = rng.normal(0, 1, (3, 2))
    qp = build_qp(params, com, support, rng.normal(0, 0.2, 2), thetas)
    G, h = constraints_numpy(params, com, support, thetas[:m], Sc, S)
    _same_bits(qp.G, G)
    _same_bits(qp.h, h)


def test_signed_zeros_follow_the_array_form():
    """Zero entries of the lower rows are -0.0 (the array form negates whole rows) and a
    subtraction from a zero entry of a zero orientation term is +0.0 - x."""
    params = WPGParams()
    support = Support(foot=np.zeros(2), theta=0.0, side=1, remaining=3, centre=np.zeros(2),
                      half=np.asarray(params.foot_half, float))
    com = np.zeros((3, 2))
    qp = build_qp(params, com, support, np.zeros(2), np.zeros(3))
    Sc, S = selection(3, params.step_samples, params.N)
    G, h = constraints_numpy(params, com, support, np.zeros(S.shape[1]), Sc, S)
    _same_bits(qp.G, G)
    _same_bits(qp.h, h)
    assert np.signbit(qp.G[params.N, -1]) and not np.signbit(qp.G[0, -1])


def test_the_phase_arrays_are_shared_and_read_only():
    Sc, S = selection(4, 8, 16)
    assert selection(4, 8, 16)[0] is Sc
    with pytest.raises(ValueError, match="read-only"):
        Sc[0] = 0.0
    qp = build_qp(WPGParams(), np.zeros((3, 2)), Support(
        foot=np.zeros(2), theta=0.0, side=1, remaining=4, centre=np.zeros(2),
        half=np.array([0.04, 0.025])), np.zeros(2), np.zeros(3))
    with pytest.raises(ValueError, match="read-only"):
        qp.sample_step[0] = 1
