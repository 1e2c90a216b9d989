"""The studies' declarations against their stored records, field by field: what each
recomputed item keeps with a verdict, its seed count at our setting, whether its results are
stored, the notes, the root seeds, and the cut-down configurations the deviation notes
describe."""

from __future__ import annotations

import json

import pytest

from repro.paths import REPO_RESULTS
from repro.robustness.studies import STUDIES

LETTERS = list(STUDIES)


def _record(letter):
    return json.loads((REPO_RESULTS / "robustness" / f"{letter}.json").read_text())


@pytest.mark.parametrize("letter", LETTERS)
def test_kept_values_ours_seeds_and_stored_results_follow_the_record(letter):
    s, rec = STUDIES[letter](), _record(letter)
    parts = {p["name"]: p for p in rec["parts"]}
    for u in s.studied:
        for r in rec["settings"]:
            v = r["verdicts"][u.id]
            assert list(v.get("values", {})) == list(u.keep), (u.id, r["changes"])
        assert parts[u.id].get("ours_seeds") == u.ours_seeds, u.id
        assert (u.id in rec.get("results", {})) == u.store, u.id
        assert (u.id in rec.get("controls", {})) == u.store, u.id


@pytest.mark.parametrize("letter", LETTERS)
def test_the_notes_are_the_records_deviation(letter):
    s, rec = STUDIES[letter](), _record(letter)
    assert list(s.notes) == ["deviation"] and s.notes["deviation"] == rec["deviation"]
    assert len(s.notes["deviation"]) > 100


def test_the_declared_seed_counts_and_kept_values():
    got = {L: [(u.id, u.n_seeds, u.keep, u.ours_seeds, u.store) for u in STUDIES[L]().studied]
           for L in LETTERS}
    assert got["M"][0] == ("M-C1", 10, ("accuracy_mean",), None, False)
    assert got["T"][0] == ("T-F3", 2, (), 20, True)
    h = dict((x[0], x) for x in got["H"])
    assert h["H-F7"] == ("H-F7", 20, ("pers_success", "cent_lost"), None, False)
    assert h["H-C1"][:2] == ("H-C1", 20) and h["H-C1"][2][:4] == (
        "pers_reach", "pers_circle", "cent_lost_reach", "cent_lost_circle")


def test_root_seeds():
    assert {L: STUDIES[L]().seed for L in LETTERS if L != "H"} == {
        "M": 101, "K": 11, "P": 1, "T": 1}


def test_the_cut_down_configurations():
    t = STUDIES["T"]().config()
    assert t.tc1_rates == (3.0,) and t.tc1_methods == ("flow", "greedy")
    assert t.a2_blind_too is False
    assert STUDIES["M"]().config().ablations is False
    assert STUDIES["P"]().config().deciding is False
