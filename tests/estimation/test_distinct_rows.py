"""distinct_rows: the count of np.unique(x, axis=0), with its notion of equal rows."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from repro.estimation.particle import distinct_rows

# few values, so that rows repeat; signed zeros and NaN among them
VALUES = st.sampled_from([0.0, -0.0, 1.0, -1.5, 1e-300, np.pi, np.nan, np.inf])


@settings(max_examples=300, deadline=None)
@given(x=st.integers(0, 40).flatmap(lambda r: st.integers(1, 4).flatmap(
    lambda d: arrays(np.float64, (r, d), elements=VALUES))))
def test_equals_the_length_of_numpy_unique_rows(x):
    assert distinct_rows(x) == len(np.unique(x, axis=0))


def test_signed_zeros_are_equal_and_nan_rows_are_not():
    x = np.array([[0.0, 2.0], [-0.0, 2.0], [np.nan, 1.0], [np.nan, 1.0], [1.0, 1.0]])
    assert distinct_rows(x) == 4
    assert distinct_rows(np.zeros((0, 3))) == 0
    assert distinct_rows(np.ones((7, 3))) == 1


def test_resampled_particles():
    rng = np.random.default_rng(0)
    base = rng.normal(size=(20, 3))
    x = base[rng.integers(0, 20, 150)]
    assert distinct_rows(x) == len(np.unique(x, axis=0)) == len({tuple(r) for r in x})
