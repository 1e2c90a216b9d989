import numpy as np
import pytest


def _same(a, b) -> bool:
    """True when two nested outputs (dicts, lists, arrays, numbers) are equal, NaN == NaN."""
    try:
        np.testing.assert_equal(a, b)
    except AssertionError:
        return False
    return True


@pytest.fixture
def same_output():
    """The comparison of the config-field tests: did a changed field leave the output equal?"""
    return _same
