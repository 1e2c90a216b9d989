"""single_entry_fixes pinned exactly: the paper's scenario 1, its grids' ends and steps, the
weights it is given, integer tables, and a printed f exactly half a digit off.

A planted table C (three directions of (e, d, p)) with f printed from goodness(C, w): with
weights that ignore a criterion every value of that criterion's grid works, so its fix spans
the whole grid (e 0..500, d 0..10, p 0..300); a printed f exactly F_ROUNDING above the true f
still follows (the 1e-12 of slack), and then only the true entries do.
"""

from __future__ import annotations

import numpy as np
import pytest

import repro.experiments.humanoid as H
from repro.humanoid.criteria import WEIGHTS, goodness
from repro.humanoid.evaluate import SIDES

C = {"left": (100, 1.0, 30), "middle": (200, 2.0, 40), "right": (150, 1.5, 35)}


def _table(w, off=0.0, digits=2, entries=C):
    f = goodness(np.array([entries[s] for s in SIDES], float), w)
    return {1: {s: (*entries[s], (round(float(v), digits) if digits else float(v)) + off)
                for s, v in zip(SIDES, f, strict=True)}}


def _ranges(fixes):
    return {(x["direction"], x["criterion"]): (float(x["works_from"]), float(x["works_to"]))
            for x in fixes}


def test_scenario_1_of_the_paper_fixes_as_recorded():
    # the ranges as computed when pinned (their ends are grid points: e by 0.5, d by 0.005)
    got = _ranges(H.single_entry_fixes(1))
    want = {
        ("left", "e"): (161.5, 169.0), ("left", "d"): (1.695, 1.8), ("left", "p"): (39.0, 48.0),
        ("middle", "e"): (244.5, 248.0), ("middle", "d"): (2.66, 2.705),
        ("middle", "p"): (49.0, 52.0),
        ("right", "e"): (152.0, 156.0), ("right", "d"): (0.76, 0.84),
        ("right", "p"): (29.0, 34.0)}
    assert set(got) == set(want)
    for key, (lo, hi) in want.items():
        assert got[key] == (pytest.approx(lo, abs=1e-9), pytest.approx(hi, abs=1e-9)), key
    assert H.single_entry_fixes(2) == []


@pytest.mark.parametrize("w, crit, top", [((0.0, 0.5, 0.5), "e", 500.0),
                                          ((1.0, 0.0, 0.0), "d", 10.0),
                                          ((1.0, 0.0, 0.0), "p", 300.0)])
def test_a_criterion_without_weight_is_fixed_over_its_whole_grid(w, crit, top):
    got = _ranges(H.single_entry_fixes(1, weights=w, table=_table(w)))
    for s in SIDES:
        assert got[(s, crit)] == (0.0, pytest.approx(top, abs=1e-9))


def test_the_weights_given_are_the_ones_used():
    w = (0.0, 0.5, 0.5)
    got = _ranges(H.single_entry_fixes(1, weights=w, table=_table(w)))
    assert got[("left", "d")] == (pytest.approx(0.96, abs=1e-9), pytest.approx(1.005, abs=1e-9))
    assert got[("middle", "p")] == (40.0, 40.0) and got[("right", "p")] == (35.0, 36.0)


def test_an_integer_table_gives_the_fixes_of_the_same_table_in_floats():
    ints = {s: tuple(int(v) for v in C[s]) for s in SIDES}  # d of 1, 2, 1 (not 1.5)
    floats = {s: tuple(float(v) for v in ints[s]) for s in SIDES}
    w = (0.2, 0.6, 0.2)
    table = _table(w, entries=ints)
    table_f = {1: {s: (*floats[s], table[1][s][3]) for s in SIDES}}
    got = H.single_entry_fixes(1, weights=w, table=table)
    assert got and _ranges(got) == _ranges(H.single_entry_fixes(1, weights=w, table=table_f))
    d = _ranges(got)[("left", "d")]
    assert d[0] != round(d[0])  # a d grid of 0.005 steps, not whole numbers


def test_a_printed_f_exactly_half_a_digit_off_still_follows():
    table = _table(WEIGHTS, off=0.005, digits=None)
    got = _ranges(H.single_entry_fixes(1, table=table))
    assert got == {(s, c): (float(C[s][k]), float(C[s][k]))
                   for s in SIDES for k, c in enumerate("edp")}
