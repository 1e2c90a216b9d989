"""The five studies pinned: each stored record ``results/robustness/<L>.json`` follows from its
study as defined now (items, choices with their values and our value, parts with their seed
counts and ignored choices, the settings and their joint draws, the notes), so a study
changed without re-running it fails here. (Every study now recomputes its items through the
registry, so the analyses the older studies carried are tested with their items.)"""

from __future__ import annotations

import json

import pytest

from repro import registry
from repro import robustness as R
from repro.claims import load_rules
from repro.paths import REPO_RESULTS
from repro.robustness.core import Studied, get_field, plain, settings
from repro.robustness.studies import MODULES, STUDIES

LETTERS = list(STUDIES)


def _record(letter):
    return json.loads((REPO_RESULTS / "robustness" / f"{letter}.json").read_text())


def test_the_studies_and_their_order():
    # the registry's tutorial order, W (the worlds, no study) left out
    assert MODULES == {"M": "martin", "K": "krose", "P": "porta", "T": "kluge",
                       "H": "humanoid"}
    assert LETTERS == ["M", "K", "P", "T", "H"]
    assert LETTERS == [L for L, _ in registry.PAPERS if L in MODULES]
    for L in LETTERS:
        assert STUDIES[L].__name__ == f"study_{L}" and STUDIES[L]().letter == L


@pytest.mark.parametrize("letter", LETTERS)
def test_the_stored_record_follows_from_the_study(letter):
    s, rec = STUDIES[letter](), _record(letter)
    base = s.config()
    assert rec["letter"] == letter and rec["items"] == list(s.items)
    assert len(rec["choices"]) == len(s.choices)
    for stored, c in zip(rec["choices"], s.choices, strict=True):
        assert stored["name"] == c.name and stored["values"] == plain(c.values)
        assert stored["ours"] == plain(get_field(base, c.name)) and stored["why"] == c.why
        if "shown" in stored:  # records written before the display field had none
            assert stored["shown"] == [c.show(v) for v in c.values]
    units = s.studied or s.parts
    assert len(rec["parts"]) == len(units)
    for stored, u in zip(rec["parts"], units, strict=True):
        assert stored["name"] == (u.id if isinstance(u, Studied) else u.name)
        assert stored["n_seeds"] == u.n_seeds and stored["ignores"] == list(u.ignores)
        if not isinstance(u, Studied):
            assert stored["root_seed"] == u.root_seed
    assert rec.get("item_ignores", {}) == {i: list(x) for i, x in s.ignored().items() if x}
    want = [{"kind": x["kind"], "changes": {a: plain(b) for a, b in x["changes"].items()}}
            for x in settings(s)]
    assert [{"kind": r["kind"], "changes": r["changes"]} for r in rec["settings"]] == want
    for k, v in s.notes.items():
        assert rec[k] == v
    for r in rec["settings"]:
        assert set(r["verdicts"]) == set(s.items)
        for item, v in r["verdicts"].items():
            assert v["verdict"] in R.VERDICT_ORDER
            assert v.get("effective", True) == s.effective(item, r["changes"])


@pytest.mark.parametrize("letter", LETTERS)
def test_every_study_item_is_a_result_rule_of_its_paper(letter):
    s, rules = STUDIES[letter](), load_rules(letter)
    assert s.items and len(set(s.items)) == len(s.items)
    for item in s.items:
        assert item in rules and rules[item]["kind"] == "result", item
    names = {c.name for c in s.choices}
    for ign in s.ignored().values():
        assert set(ign) <= names
    assert all(c.values and len(set(map(repr, c.values))) == len(c.values) for c in s.choices)


def test_study_flags():
    flags = {L: (STUDIES[L]().serial, STUDIES[L]().n_joint) for L in LETTERS}
    assert flags == {"H": (False, 0), "T": (False, 1), "M": (False, 1), "K": (True, 1),
                     "P": (True, 3)}
    assert STUDIES["K"]().seed == 11 and STUDIES["P"]().seed == 1
