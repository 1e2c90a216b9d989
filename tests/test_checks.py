"""repro.checks: the shared argument checks."""

import numpy as np
import pytest

from repro.checks import as_array, as_bool, as_choice, as_int, as_pose, as_real, as_rng, show


def test_numbers_of_the_right_kind_pass_unchanged():
    assert as_real("x", 3) == 3.0 and as_real("x", np.float32(0.5)) == 0.5
    assert as_real("x", np.array(2.0)) == 2.0
    assert as_int("n", np.int64(7)) == 7 and as_int("n", 5, lo=5, hi=5) == 5
    assert as_bool("b", np.bool_(True)) is True
    assert as_choice("c", "a", ("a", "b")) == "a"
    a = np.arange(4.0)
    assert as_array("a", a) is a  # no copy for float64 arrays
    assert as_array("a", [[1, 2]]).dtype == np.float64
    assert as_pose("p", [1, 2, 3]).tolist() == [1.0, 2.0, 3.0]
    g = np.random.default_rng(0)
    assert as_rng("rng", g) is g and as_rng("rng", None, optional=True) is None


@pytest.mark.parametrize("call,exc,match", [
    (lambda: as_real("x", True), TypeError, "x must be a real number"),
    (lambda: as_real("x", float("nan")), ValueError, "x must be a finite number"),
    (lambda: as_real("x", -1, lo=0), ValueError, r"x must be a finite number >= 0"),
    (lambda: as_real("x", 0, lo=0, lo_open=True), ValueError, r"> 0"),
    (lambda: as_real("x", 2, lo=0, hi=1), ValueError, r"in \[0, 1\]"),
    (lambda: as_int("n", 2.0), TypeError, "n must be an integer"),
    (lambda: as_int("n", False), TypeError, "n must be an integer"),
    (lambda: as_int("n", 0, lo=1), ValueError, "n must be an integer >= 1"),
    (lambda: as_bool("b", 1), TypeError, "b must be True or False"),
    (lambda: as_choice("c", "z", ("a", "b")), ValueError, "c must be one of 'a', 'b'"),
    (lambda: as_array("a", [1, None]), TypeError, "a must be an array"),
    (lambda: as_array("a", np.ones((2, 2)), shape=(None, 3)), ValueError, r"shape \(n, 3\)"),
    (lambda: as_array("a", [-1.0], nonneg=True), ValueError, "negative"),
    (lambda: as_array("a", np.arange(3.0), kind="int"), TypeError, "integers"),
    (lambda: as_pose("pose", np.full(3, np.inf)), ValueError, "pose must be three finite"),
    (lambda: as_rng("rng", 42), TypeError, "numpy.random.Generator"),
])
def test_refusals_name_the_argument_on_one_line(refuses, call, exc, match):
    refuses(call, exc, match)


def test_show_keeps_messages_to_one_short_line():
    s = show(np.ones((30, 30)))
    assert "\n" not in s and len(s) <= 80
