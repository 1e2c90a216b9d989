"""Table 1's recomputation and its single-entry fixes pinned column by column: the printed
inputs and goodness, the recomputed goodness at the weights given, the rounding range, both
winners, and the fixes' search grids (e by 0.5 px, d by 0.005, p whole counts)."""

from __future__ import annotations

import numpy as np

from repro.experiments.humanoid import perception as H
from repro.experiments.humanoid.perception import SIDES


def test_every_column_of_the_recomputed_table():
    t = H.recompute_table1()
    assert list(t.columns) == ["scenario", "direction", "e", "d", "p", "f_printed",
                               "f_recomputed", "f_min", "f_max", "follows_rounded",
                               "follows_within_rounding", "winner_printed", "winner_recomputed"]
    for sc, entries in H.PAPER_TABLE1.items():
        rows = t[t["scenario"] == sc]
        assert rows["direction"].tolist() == list(SIDES)
        C = np.array([entries[s][:3] for s in SIDES], float)
        printed = np.array([entries[s][3] for s in SIDES], float)
        np.testing.assert_array_equal(rows[["e", "d", "p"]].to_numpy(), C)
        np.testing.assert_array_equal(rows["f_printed"].to_numpy(), printed)
        f = rows["f_recomputed"].to_numpy()
        np.testing.assert_allclose(f, H.goodness(C, H.WEIGHTS), rtol=0, atol=1e-15)
        assert set(rows["winner_printed"]) == {SIDES[int(np.argmax(printed))]}
        assert set(rows["winner_recomputed"]) == {SIDES[int(np.argmax(f))]}
        lo, hi = rows["f_min"].to_numpy(), rows["f_max"].to_numpy()
        within = [bool(a <= p + H.F_ROUNDING) and bool(b >= p - H.F_ROUNDING)
                  for a, b, p in zip(lo, hi, printed, strict=True)]
        assert rows["follows_within_rounding"].tolist() == within


def test_the_weights_given_are_used():
    w = np.array([0.2, 0.3, 0.5])
    t = H.recompute_table1(weights=w)
    C = np.array([H.PAPER_TABLE1[1][s][:3] for s in SIDES], float)
    np.testing.assert_allclose(t[t["scenario"] == 1]["f_recomputed"], H.goodness(C, w),
                               rtol=0, atol=1e-15)
    assert not np.allclose(H.goodness(C, w), H.goodness(C, H.WEIGHTS))


def test_a_table_that_follows_only_within_rounding_and_one_that_does_not():
    t = H.recompute_table1()
    s1 = t[t["scenario"] == 1]
    lo, hi = s1["f_min"].to_numpy(), s1["f_max"].to_numpy()
    # printed exactly at the upper edge of the range (within rounding), then well above it
    edge = {1: {s: (*H.PAPER_TABLE1[1][s][:3], float(h) + H.F_ROUNDING / 2)
                for s, h in zip(SIDES, hi, strict=True)}}
    assert H.recompute_table1(table=edge)["follows_within_rounding"].all()
    far = {1: {s: (*H.PAPER_TABLE1[1][s][:3], float(h) + 0.1) for s, h in zip(SIDES, hi,
                                                                          strict=True)}}
    assert not H.recompute_table1(table=far)["follows_within_rounding"].any()
    below = {1: {s: (*H.PAPER_TABLE1[1][s][:3], float(a) - 0.1) for s, a in zip(SIDES, lo,
                                                                            strict=True)}}
    assert not H.recompute_table1(table=below)["follows_within_rounding"].any()


def test_single_entry_fixes_of_the_printed_table_and_their_grids():
    fixes = H.single_entry_fixes(1)  # the paper's own table by default
    assert fixes == H.single_entry_fixes(1, table=H.PAPER_TABLE1)
    steps = {"e": 0.5, "d": 0.005, "p": 1.0}
    tops = {"e": 500.0, "d": 10.0, "p": 300.0}
    for x in fixes:
        assert set(x) == {"direction", "criterion", "printed", "works_from", "works_to"}
        assert x["printed"] == H.PAPER_TABLE1[1][x["direction"]]["edp".index(x["criterion"])]
        for v in (x["works_from"], x["works_to"]):
            k = v / steps[x["criterion"]]
            assert abs(k - round(k)) < 1e-6 and 0.0 <= v <= tops[x["criterion"]] + 1e-9


def test_a_planted_misprint_is_fixed_over_a_range_of_the_grid():
    C = {"left": (100, 1.0, 30), "middle": (200, 2.0, 40), "right": (150, 1.5, 35)}
    f = H.goodness(np.array([C[s] for s in SIDES], float), H.WEIGHTS)
    table = {1: {s: (*C[s], round(float(v), 2)) for s, v in zip(SIDES, f, strict=True)}}
    for crit, k, wrong in (("e", 0, 260), ("d", 1, 3.0), ("p", 2, 60)):
        t = {1: dict(table[1])}
        row = list(t[1]["middle"])
        row[k] = wrong
        t[1]["middle"] = tuple(row)
        hit = [x for x in H.single_entry_fixes(1, table=t)
               if x["direction"] == "middle" and x["criterion"] == crit]
        assert hit and hit[0]["printed"] == wrong
        assert hit[0]["works_from"] <= C["middle"][k] <= hit[0]["works_to"], crit
        assert hit[0]["works_from"] < hit[0]["works_to"]
