"""The reproduction table's engine pinned branch by branch: ``render_row`` (verdicts, the n/a
kinds, explanations and rule_changed notes, error wrapping), the control and cause columns
over every pair of verdicts, the results it reads, ``verify_table`` (every kind of problem,
exactly), the stored table, ``summary_line`` and the Markdown table.

A hypothesis test computes the verdict, control and cause columns literally from their
definitions (CONTRIBUTING.md, "Items, the registry, controls and causes") for random values,
so that inverting a branch or weakening a comparison of :mod:`repro.claims` fails a test.
"""

from __future__ import annotations

import json

import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro import claims as C
from repro.claims import (
    CLAIM_COLUMNS,
    ClaimRuleError,
    claims_markdown,
    load_claims,
    read_control,
    read_results,
    recorded_rule_hash,
    render_row,
    render_rows,
    result_verdict,
    summary_line,
    update_claims,
    verify_table,
    write_claims,
)
from repro.reference import ReferenceFileError, record, record_control
from repro.rules import load_rules, rule_hash

RULE = {"claim": "a rate", "paper": "80%", "kind": "result", "criterion": "within {tol}",
        "reproduced": "abs(acc - 0.8) <= tol", "partly": "abs(acc - 0.8) <= 2 * tol",
        "ours": "{acc:.0%}", "explanation": "{'high' if acc > 0.8 else 'low'}"}


def _setup(tmp_path, rules, results=None, controls=None, stamp=True):
    """A reference directory with ``rules`` (paper X) and a results directory."""
    ref, res = tmp_path / "ref", tmp_path / "res"
    ref.mkdir(parents=True, exist_ok=True)
    (ref / "X.json").write_text(json.dumps({"_claims": rules}))
    for item, values in (results or {}).items():
        record(item, values, directory=res, reference_dir=ref, stamp=stamp)
    for item, values in (controls or {}).items():
        record_control(item, values, directory=res)
    return ref, res


def _row(tmp_path, rule, values, control=None, item="X-1"):
    ref, res = _setup(tmp_path, {item: rule}, {item: values},
                      {item: control} if control is not None else None)
    return render_row(item, load_rules("X", ref)[item], [res])


# --------------------------------------------------------------------------- verdicts

@pytest.mark.parametrize("acc, verdict", [
    (0.8, "reproduced"), (0.9, "reproduced"), (0.7, "reproduced"), (0.9001, "partly"),
    (1.0, "partly"), (0.6, "partly"), (1.0001, "not reproduced"), (0.0, "not reproduced"),
])
def test_result_verdict_boundaries(acc, verdict):
    names = {"acc": acc, "tol": 0.1}
    got = result_verdict(RULE, names)
    want = ("reproduced" if abs(acc - 0.8) <= 0.1 else
            "partly" if abs(acc - 0.8) <= 0.2 else "not reproduced")
    assert got == want  # the definition, with float arithmetic as the rule does it
    if abs(abs(acc - 0.8) - 0.1) > 1e-9 and abs(abs(acc - 0.8) - 0.2) > 1e-9:
        assert got == verdict


def test_partly_is_only_tried_when_reproduced_fails():
    rule = {**RULE, "reproduced": "True", "partly": "missing"}
    assert result_verdict(rule, {}) == "reproduced"
    with pytest.raises(ClaimRuleError, match="missing"):
        result_verdict({**rule, "reproduced": "False"}, {})
    assert result_verdict({**RULE, "reproduced": "0", "partly": "[]"}, {}) == "not reproduced"
    assert result_verdict({**RULE, "reproduced": "[0]", "partly": "0"}, {}) == "reproduced"


def test_a_result_row_in_full(tmp_path):
    row = _row(tmp_path, RULE, {"acc": 0.85, "tol": 0.1})
    assert row == {"item": "X-1", "claim": "a rate", "paper": "80%", "ours": "85%",
                   "criterion": "within 0.1", "verdict": "reproduced",
                   "control": "none stated", "cause": "", "explanation": "high"}
    assert list(row) == CLAIM_COLUMNS


@pytest.mark.parametrize("kind, label", [("by construction", "By construction"),
                                         ("method check", "Method check"),
                                         ("sanity", "Configuration sanity check")])
def test_na_rows_are_labelled_with_and_without_an_explanation(tmp_path, kind, label):
    rule = {"claim": "c", "paper": "4", "kind": kind, "criterion": "k", "ours": "{n}"}
    row = _row(tmp_path / "a", rule, {"n": 4})
    assert row["verdict"] == "n/a" and row["explanation"] == f"{label}."
    assert row["control"] == "" and row["cause"] == ""
    row = _row(tmp_path / "b", {**rule, "explanation": "n is {n}"}, {"n": 4})
    assert row["explanation"] == f"{label}: n is 4"
    row = _row(tmp_path / "c", {**rule, "holds": "n == 4"}, {"n": 4})
    assert row["verdict"] == "n/a"


def test_an_na_check_that_does_not_hold_refuses_the_row(tmp_path):
    rule = {"claim": "c", "paper": "4", "kind": "sanity", "criterion": "k", "ours": "{n}",
            "holds": "n == 4"}
    with pytest.raises(ClaimRuleError) as exc:
        _row(tmp_path, rule, {"n": 5})
    assert str(exc.value) == "X-1: its configuration sanity check 'n == 4' does not hold"
    with pytest.raises(ClaimRuleError, match="its by construction 'n == 4' does not hold"):
        _row(tmp_path / "b", {**rule, "kind": "by construction"}, {"n": 3})


@pytest.mark.parametrize("explanation, note, want", [
    ("", "was 2", "Rule changed after seeing results: was 2"),
    ("low.", "was 2", "low. Rule changed after seeing results: was 2"),
    ("low", "was 2", "low. Rule changed after seeing results: was 2"),
    ("low", "", "low"),
])
def test_rule_changed_notes_are_joined_as_sentences(tmp_path, explanation, note, want):
    rule = {**RULE, "explanation": explanation}
    if note:
        rule["rule_changed"] = note
    else:
        rule["rule_changed"] = ""
    assert _row(tmp_path, rule, {"acc": 0.8, "tol": 0.1})["explanation"] == want


def test_rule_changed_follows_the_na_label(tmp_path):
    rule = {"claim": "c", "paper": "4", "kind": "method check", "criterion": "k", "ours": "{n}",
            "rule_changed": "was a result"}
    row = _row(tmp_path, rule, {"n": 1})
    assert row["explanation"] == "Method check. Rule changed after seeing results: was a result"


def test_a_rule_without_explanation_renders_an_empty_one(tmp_path):
    rule = {k: v for k, v in RULE.items() if k != "explanation"}
    assert _row(tmp_path, rule, {"acc": 0.8, "tol": 0.1})["explanation"] == ""


@pytest.mark.parametrize("rule_over, values, kind", [
    ({"ours": "{acc:d}"}, {"acc": 0.5, "tol": 0.1}, "cannot format"),  # ClaimRuleError
    ({"reproduced": "acc / tol > 1"}, {"acc": 0.5, "tol": 0}, "ZeroDivisionError"),
    ({"reproduced": "acc['x']"}, {"acc": {}, "tol": 0}, "KeyError"),
    ({"reproduced": "acc[3]"}, {"acc": [], "tol": 0}, "IndexError"),
    ({"reproduced": "acc + 'x'"}, {"acc": 1, "tol": 0}, "TypeError"),
    ({"reproduced": "int(acc)"}, {"acc": "x", "tol": 0}, "ValueError"),
])
def test_evaluation_errors_become_one_claim_rule_error_naming_the_item(tmp_path, rule_over,
                                                                        values, kind):
    with pytest.raises(ClaimRuleError) as exc:
        _row(tmp_path, {**RULE, **rule_over}, values)
    msg = str(exc.value)
    assert msg.startswith("X-1: ") and kind in msg and "\n" not in msg
    if kind[0].isupper():
        assert msg.startswith("X-1: rule field 'reproduced': ")
        assert f"{rule_over['reproduced']!r}: {kind}: " in msg
    assert exc.value.__suppress_context__


# --------------------------------------------------------------------------- control column

RANK = {"not reproduced": 0, "partly": 1, "reproduced": 2}
ACC = {"reproduced": 0.8, "partly": 0.95, "not reproduced": 0.3}


def _word(ours, control):
    if RANK[control] < RANK[ours]:
        return "rejected"
    return "fails too" if control == "not reproduced" else "passes too"


@pytest.mark.parametrize("ours", list(ACC))
@pytest.mark.parametrize("control", list(ACC))
def test_control_column_for_every_pair_of_verdicts(tmp_path, ours, control):
    rule = {**RULE, "control": "a coin"}
    row = _row(tmp_path, rule, {"acc": ACC[ours], "tol": 0.1},
               control={"acc": ACC[control], "tol": 0.1})
    assert row["verdict"] == ours
    assert row["control"] == f"{_word(ours, control)}: a coin gives {control}"


@pytest.mark.parametrize("ours, want", [("reproduced", "none stated"), ("partly", "none stated"),
                                        ("not reproduced", "")])
def test_no_control_stated(tmp_path, ours, want):
    assert _row(tmp_path, RULE, {"acc": ACC[ours], "tol": 0.1})["control"] == want


@pytest.mark.parametrize("ours", list(ACC))
def test_a_stated_control_that_was_not_recorded(tmp_path, ours):
    row = _row(tmp_path, {**RULE, "control": "a coin"}, {"acc": ACC[ours], "tol": 0.1})
    assert row["control"] == "not run: a coin"


def test_the_control_reads_the_other_items_of_the_rule_from_the_ordinary_results(tmp_path):
    rule = {**RULE, "reads": ["X-1", "X-2"], "control": "a coin"}
    ref, res = _setup(tmp_path, {"X-1": rule}, {"X-1": {"acc": 0.8}, "X-2": {"tol": 0.1}},
                      {"X-1": {"acc": 0.3}})
    row = render_row("X-1", load_rules("X", ref)["X-1"], [res])
    assert row["control"] == "rejected: a coin gives not reproduced"
    names = read_control("X-1", rule, [res])
    assert names == {"acc": 0.3, "tol": 0.1}
    record_control("X-1", {"acc": 0.3, "tol": 0.5}, directory=res)
    with pytest.raises(ClaimRuleError, match=r"X-1: control keys \['tol'\] also in another"):
        read_control("X-1", rule, [res])


def test_read_control_drops_the_rule_stamp_and_finds_the_first_directory(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    (b / "control").mkdir(parents=True)
    (b / "control" / "X-1.json").write_text(json.dumps({"acc": 1, "_rules": {"X-1": "h"}}))
    assert read_control("X-1", RULE, [a, b]) == {"acc": 1}
    (a / "control").mkdir(parents=True)
    (a / "control" / "X-1.json").write_text(json.dumps({"acc": 2}))
    assert read_control("X-1", RULE, [a, b]) == {"acc": 2}
    assert read_control("X-2", RULE, [a, b]) is None


def test_read_control_defaults_to_the_output_directory(tmp_path, monkeypatch):
    monkeypatch.setenv("REPRO_OUTPUT_DIR", str(tmp_path))
    record_control("X-77", {"acc": 5})
    assert read_control("X-77", RULE) == {"acc": 5}


# --------------------------------------------------------------------------- cause column

CAUSE = {"ours": "deciding > 0.5", "paper": "deciding < -0.5", "why": "deciding {deciding:+.1f}"}


@pytest.mark.parametrize("ours", list(ACC))
@pytest.mark.parametrize("deciding, who", [(0.9, "ours"), (-0.9, "paper"), (0.0, "undecided")])
def test_cause_column_for_every_verdict(tmp_path, ours, deciding, who):
    row = _row(tmp_path, {**RULE, "cause": CAUSE}, {"acc": ACC[ours], "tol": 0.1,
                                                     "deciding": deciding})
    failing = ours in ("partly", "not reproduced")
    assert row["cause"] == (f"{who}: deciding {deciding:+.1f}" if failing else "")


@pytest.mark.parametrize("ours, want", [("reproduced", ""), ("partly", "not stated"),
                                        ("not reproduced", "not stated")])
def test_no_cause_stated(tmp_path, ours, want):
    assert _row(tmp_path, RULE, {"acc": ACC[ours], "tol": 0.1})["cause"] == want


def test_the_cause_of_an_na_row_is_empty(tmp_path):
    rule = {"claim": "c", "paper": "4", "kind": "sanity", "criterion": "k", "ours": "{n}"}
    assert _row(tmp_path, rule, {"n": 1})["cause"] == ""


# --------------------------------------------------------------------------- the literal table

@settings(max_examples=60, deadline=None)
@given(acc=st.floats(0, 1), cacc=st.floats(0, 1) | st.none(), tol=st.sampled_from([0.05, 0.1]),
       deciding=st.floats(-1, 1), control=st.booleans(), cause=st.booleans())
def test_rows_equal_their_literal_definition(tmp_path_factory, acc, cacc, tol, deciding,
                                             control, cause):
    tmp = tmp_path_factory.mktemp("lit")
    rule = dict(RULE)
    if control:
        rule["control"] = "a coin"
    if cause:
        rule["cause"] = CAUSE
    values = {"acc": acc, "tol": tol, "deciding": deciding}
    ctl = None if cacc is None else {"acc": cacc, "tol": tol, "deciding": deciding}
    row = _row(tmp, rule, values, ctl)
    # the definition, from the rounded values the results file holds
    acc, cacc = round(acc, 6), None if cacc is None else round(cacc, 6)
    deciding = round(deciding, 6)

    def verdict(x):
        return ("reproduced" if abs(x - 0.8) <= tol else
                "partly" if abs(x - 0.8) <= 2 * tol else "not reproduced")

    v = verdict(acc)
    assert row["verdict"] == v
    if not control:
        want_c = "" if v == "not reproduced" else "none stated"
    elif cacc is None:
        want_c = "not run: a coin"
    else:
        want_c = f"{_word(v, verdict(cacc))}: a coin gives {verdict(cacc)}"
    assert row["control"] == want_c
    if v == "reproduced":
        want_cause = ""
    elif not cause:
        want_cause = "not stated"
    else:
        who = "ours" if deciding > 0.5 else "paper" if deciding < -0.5 else "undecided"
        want_cause = f"{who}: deciding {deciding:+.1f}"
    assert row["cause"] == want_cause
    assert row["ours"] == f"{acc:.0%}" and row["explanation"] == ("high" if acc > 0.8 else "low")


# --------------------------------------------------------------------------- reading results

def test_read_results_merges_files_and_drops_the_stamp(tmp_path):
    ref, res = _setup(tmp_path, {"X-1": {**RULE, "reads": ["X-1", "X-2"]}},
                      {"X-1": {"acc": 0.8}, "X-2": {"tol": 0.1}})
    assert json.loads((res / "X-1.json").read_text())["_rules"]
    assert read_results(["X-1", "X-2"], [res]) == {"acc": 0.8, "tol": 0.1}
    assert read_results([], [res]) == {}


def test_read_results_searches_directories_in_order(tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    record("X-1", {"v": 2}, directory=b, stamp=False)
    assert read_results(["X-1"], [a, b]) == {"v": 2}
    record("X-1", {"v": 1}, directory=a, stamp=False)
    assert read_results(["X-1"], [a, b]) == {"v": 1}
    assert read_results(["X-1"], [b, a]) == {"v": 2}


def test_read_results_defaults_to_the_search_path(tmp_path, monkeypatch):
    monkeypatch.setenv("REPRO_OUTPUT_DIR", str(tmp_path))
    record("X-88", {"v": 3}, stamp=False)
    assert read_results(["X-88"]) == {"v": 3}


def test_read_results_errors(tmp_path):
    with pytest.raises(ClaimRuleError) as exc:
        read_results(["X-F5/F6"], [tmp_path / "a", tmp_path / "b"])
    assert str(exc.value) == f"X-F5/F6: no recorded results ({tmp_path / 'a' / 'X-F5_F6.json'})"
    record("X-1", {"v": 1, "w": 2}, directory=tmp_path, stamp=False)
    record("X-2", {"w": 3, "v": 0, "u": 1}, directory=tmp_path, stamp=False)
    with pytest.raises(ClaimRuleError) as exc:
        read_results(["X-1", "X-2"], [tmp_path])
    assert str(exc.value) == "X-2: result keys ['v', 'w'] also in another file this rule reads"
    (tmp_path / "X-3.json").write_text("[1, 2]")
    with pytest.raises(ClaimRuleError, match=r"X-3: its results .*X-3\.json: holds a JSON list, "
                                             "not an object"):
        read_results(["X-3"], [tmp_path])
    (tmp_path / "X-4.json").write_text("{oops")
    with pytest.raises(ClaimRuleError, match=r"X-4: its results .*X-4\.json: not valid JSON at "
                                             "line 1 column 2"):
        read_results(["X-4"], [tmp_path])
    (tmp_path / "X-5.json").write_bytes(b'{"a": "\xff"}')
    with pytest.raises(ClaimRuleError, match=r"X-5: its results .*X-5\.json: not UTF-8 text "
                                             r"\(byte 7\)"):
        read_results(["X-5"], [tmp_path])


def test_recorded_rule_hash_is_read_from_the_first_file_the_rule_reads(tmp_path):
    rule = {**RULE, "reads": ["X-2", "X-1"]}
    ref, res = _setup(tmp_path, {"X-1": rule}, {"X-1": {"acc": 0.8}, "X-2": {"tol": 0.1}})
    assert recorded_rule_hash("X-1", rule, [res]) == rule_hash(rule)
    assert recorded_rule_hash("X-9", rule, [res]) is None  # no stamp for X-9 in X-2's file
    (res / "X-2.json").unlink()
    assert recorded_rule_hash("X-1", rule, [res]) is None  # no file
    record("X-2", {"tol": 0.1}, directory=res, stamp=False)
    assert recorded_rule_hash("X-1", rule, [res]) is None  # no stamp
    (res / "X-2.json").write_text(json.dumps({"tol": 0.1, "_rules": ["X-1"]}))
    assert recorded_rule_hash("X-1", rule, [res]) is None  # a malformed stamp
    (res / "X-2.json").write_text(json.dumps({"tol": 0.1, "_rules": None}))
    assert recorded_rule_hash("X-1", rule, [res]) is None
    (res / "X-2.json").write_text(json.dumps({"tol": 0.1, "_rules": {"X-1": "abc"}}))
    assert recorded_rule_hash("X-1", rule, [res]) == "abc"
    # reads defaults to X-1 itself, whose file carries the stamp recorded with it
    assert recorded_rule_hash("X-1", {**RULE}, [res]) == rule_hash(rule)


def test_recorded_rule_hash_defaults_to_the_search_path(tmp_path, monkeypatch):
    monkeypatch.setenv("REPRO_OUTPUT_DIR", str(tmp_path))
    (tmp_path / "results").mkdir()
    (tmp_path / "results" / "X-66.json").write_text(json.dumps({"_rules": {"X-66": "h"}}))
    assert recorded_rule_hash("X-66", RULE) == "h"


# --------------------------------------------------------------------------- verify_table

def _table(tmp_path, rows):
    path = tmp_path / "claims.csv"
    pd.DataFrame(rows, columns=CLAIM_COLUMNS).to_csv(path, index=False)
    return path


def test_verify_table_passes_a_table_written_from_the_rules(tmp_path):
    ref, res = _setup(tmp_path, {"X-1": RULE, "X-2": {**RULE, "control": "c"}},
                      {"X-1": {"acc": 0.8, "tol": 0.1}, "X-2": {"acc": 0.5, "tol": 0.1}})
    rows = render_rows("X", [res], ref)
    assert list(rows["item"]) == ["X-1", "X-2"]
    path = _table(tmp_path, rows.to_dict("records"))
    assert verify_table(path, [res], ref) == []


def test_verify_table_names_every_problem(tmp_path):
    rules = {"X-1": RULE, "X-2": RULE, "X-3": RULE, "X-4": RULE, "X-5": RULE}
    ref, res = _setup(tmp_path, rules, {i: {"acc": 0.8, "tol": 0.1} for i in rules})
    good = render_rows("X", [res], ref).to_dict("records")
    by = {r["item"]: r for r in good}
    rows = [by["X-1"], by["X-1"],  # two rows
            dict(by["X-2"], verdict="partly", ours="81%"),  # two fields that do not follow
            dict(by["X-1"], item="X-9"),  # a row without a rule
            by["X-4"], by["X-5"]]  # X-3 has no row
    record("X-4", {"acc": 0.8, "tol": 0.1}, directory=res, stamp=False)  # no stamp
    (ref / "X.json").write_text(json.dumps({"_claims": {
        **rules, "X-5": {**RULE, "partly": "False"}}}))  # changed since recorded, no note
    path = _table(tmp_path, rows)
    stamp, now = rule_hash(RULE), rule_hash({**RULE, "partly": "False"})
    assert verify_table(path, [res], ref) == [
        "X-1: two rows",
        "X-2: ours is '81%' but the rule gives '80%'",
        "X-2: verdict is 'partly' but the rule gives 'reproduced'",
        "X-9: row has no rule in data/reference (typed in?)",
        "X-4: its results carry no rule hash (recorded before the rule was stamped; re-run its "
        "notebook)",
        f"X-5: its rule changed since its results were recorded (hash {stamp} -> {now}) and has "
        "no rule_changed note saying what it was",
        "X-3: rule has no row in the table (notebook not run?)",
    ]


def test_verify_table_accepts_a_changed_rule_with_a_note_and_reports_render_errors(tmp_path):
    ref, res = _setup(tmp_path, {"X-1": RULE, "X-2": RULE},
                      {"X-1": {"acc": 0.8, "tol": 0.1}, "X-2": {"acc": 0.8, "tol": 0.1}})
    path = _table(tmp_path, render_rows("X", [res], ref).to_dict("records"))
    noted = {**RULE, "partly": "False", "rule_changed": "was 2 tol"}
    (ref / "X.json").write_text(json.dumps({"_claims": {"X-1": noted, "X-2": RULE}}))
    problems = verify_table(path, [res], ref)
    assert problems == ["X-1: explanation is 'low' but the rule gives 'low. Rule changed "
                        "after seeing results: was 2 tol'"]
    (res / "X-2.json").unlink()
    problems = verify_table(path, [res], ref)
    assert problems[1:] == [f"X-2: no recorded results ({res / 'X-2.json'})"]


def test_verify_table_of_a_missing_table_lists_every_rule(tmp_path):
    ref, res = _setup(tmp_path, {"X-1": RULE}, {"X-1": {"acc": 0.8, "tol": 0.1}})
    assert verify_table(tmp_path / "none.csv", [res], ref) == [
        "X-1: rule has no row in the table (notebook not run?)"]


def test_verify_table_compares_every_column(tmp_path):
    ref, res = _setup(tmp_path, {"X-1": {**RULE, "control": "c", "cause": CAUSE}},
                      {"X-1": {"acc": 0.95, "tol": 0.1, "deciding": 1.0}},
                      {"X-1": {"acc": 0.0, "tol": 0.1, "deciding": 1.0}})
    good = render_rows("X", [res], ref).to_dict("records")[0]
    for c in CLAIM_COLUMNS[1:]:
        new = "n/a" if c == "verdict" else good[c] + "!"  # the table loads known verdicts
        path = _table(tmp_path, [dict(good, **{c: new})])
        assert verify_table(path, [res], ref) == [
            f"X-1: {c} is {new!r} but the rule gives {good[c]!r}"], c


# --------------------------------------------------------------------------- the stored table

def test_load_claims_keeps_text_as_text_and_fills_old_columns(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("explanation,item,claim,paper,ours,criterion,verdict\n"
                    "NA,X-1,c,NaN,,k,n/a\n")
    df = load_claims(path)
    assert list(df.columns) == CLAIM_COLUMNS
    assert df.iloc[0].to_dict() == {"item": "X-1", "claim": "c", "paper": "NaN", "ours": "",
                                    "criterion": "k", "verdict": "n/a", "control": "",
                                    "cause": "", "explanation": "NA"}
    assert load_claims(tmp_path / "none.csv").columns.tolist() == CLAIM_COLUMNS
    assert load_claims(tmp_path / "none.csv").empty


def test_load_claims_refuses_missing_columns_and_unknown_verdicts(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("item,claim,paper,ours,verdict\nX-1,c,p,o,partly\n")
    with pytest.raises(ReferenceFileError, match=r"missing columns \['criterion', "
                                                 r"'explanation'\]"):
        load_claims(path)
    path.write_text(",".join(CLAIM_COLUMNS) + "\nX-1,c,p,o,k,partly,,,e\nX-2,c,p,o,k,Partly,,,e\n")
    with pytest.raises(ReferenceFileError, match=r"item X-2: verdict 'Partly' is not one of"):
        load_claims(path)


def _r(item, verdict="partly"):
    return dict(item=item, claim="c", paper="p", ours="o", criterion="k", verdict=verdict,
                control="", cause="", explanation="e")


def test_update_claims_validates_then_merges(tmp_path):
    path = tmp_path / "sub" / "t.csv"
    update_claims([_r("M-C1"), _r("M-F2")], "M", path)
    update_claims([_r("K-F3", "reproduced")], "K", path)
    update_claims([_r("H-T1")], "H", path)
    assert load_claims(path)["item"].tolist() == ["M-F2", "M-C1", "K-F3", "H-T1"]
    update_claims([_r("M-T1", "n/a")], "M", path)  # M's rows replaced, the others kept
    df = load_claims(path)
    assert df["item"].tolist() == ["M-T1", "K-F3", "H-T1"]
    assert df["verdict"].tolist() == ["n/a", "reproduced", "partly"]
    update_claims([], "K", path)
    assert load_claims(path)["item"].tolist() == ["M-T1", "H-T1"]
    assert sorted(p.name for p in path.parent.iterdir()) == [".t.csv.lock", "t.csv"]
    for rows, match in (([_r("MX-1")], "not an item of paper 'M'"),
                        ([_r("K-1")], "not an item of paper 'M'"),
                        ([_r("M-1", "maybe")], r"M-1: verdict 'maybe' is not one of"),
                        ([{**_r("M-1"), "extra": 1}], "exactly the columns"),
                        ([{k: v for k, v in _r("M-1").items() if k != "cause"}],
                         "exactly the columns")):
        with pytest.raises(ValueError, match=match):
            update_claims(rows, "M", path)
    assert load_claims(path)["item"].tolist() == ["M-T1", "H-T1"]  # refused: unchanged


def test_update_claims_defaults_to_the_output_table(tmp_path, monkeypatch):
    monkeypatch.setenv("REPRO_OUTPUT_DIR", str(tmp_path))
    update_claims([_r("M-C1")], "M")
    assert load_claims(tmp_path / "claims.csv")["item"].tolist() == ["M-C1"]


def test_write_claims_returns_the_short_columns_and_refuses_a_paper_without_rules(tmp_path,
                                                                                   monkeypatch):
    monkeypatch.setenv("REPRO_OUTPUT_DIR", str(tmp_path / "out"))
    ref, _ = _setup(tmp_path, {"X-2": RULE, "X-1": RULE})
    record("X-1", {"acc": 0.8, "tol": 0.1}, reference_dir=ref)
    record("X-2", {"acc": 0.3, "tol": 0.1}, reference_dir=ref)
    df = write_claims("X", directory=ref)
    assert list(df.columns) == ["item", "paper", "ours", "verdict", "control", "cause"]
    assert df["item"].tolist() == ["X-1", "X-2"]
    assert df["verdict"].tolist() == ["reproduced", "not reproduced"]
    table = tmp_path / "out" / "claims.csv"
    assert verify_table(table, [tmp_path / "out" / "results"], ref) == []
    with pytest.raises(ClaimRuleError, match="no claim rules for paper 'Y'"):
        write_claims("Y", directory=ref)


# --------------------------------------------------------------------------- summary and Markdown

def _df(verdicts, causes=None):
    d = {"item": [f"X-{i}" for i in range(len(verdicts))], "verdict": verdicts}
    if causes is not None:
        d["cause"] = causes
    return pd.DataFrame(d)


@pytest.mark.parametrize("verdicts, causes, want", [
    ([], [], "0 rows: "),
    (["reproduced"], [""], "1 rows: 1 reproduced"),
    (["n/a", "reproduced", "n/a"], ["", "", ""], "3 rows: 1 reproduced, 2 n/a"),
    (["partly"], ["ours: x"], "1 rows: 1 partly; causes of the 1 that fail: 1 ours"),
    (["not reproduced", "partly", "partly", "partly", "not reproduced"],
     ["undecided: a", "not stated", "paper: b: c", " ours : d", "ours:e"],
     "5 rows: 3 partly, 2 not reproduced; causes of the 5 that fail: 1 paper, 2 ours, "
     "1 undecided, 1 not stated"),
    (["partly", "reproduced"], ["", "ours: x"], "2 rows: 1 reproduced, 1 partly; causes of "
                                                "the 1 that fail: "),
])
def test_summary_line(verdicts, causes, want):
    assert summary_line(_df(verdicts, causes)) == want


def test_summary_line_without_a_cause_column_counts_verdicts_only():
    assert summary_line(_df(["partly", "not reproduced"])) == ("2 rows: 1 partly, "
                                                               "1 not reproduced")


def test_markdown_table_cells_order_filter_links_and_robustness(tmp_path):
    path = tmp_path / "t.csv"
    rows = [_r("H-T1", "reproduced"), dict(_r("M-C1"), ours="a|b", explanation="x\ny"),
            _r("M-F2", "n/a"), _r("K-F3", "not reproduced")]
    pd.DataFrame(rows, columns=CLAIM_COLUMNS).to_csv(path, index=False)
    md = claims_markdown(path)
    lines = md.splitlines()
    assert lines[0] == "4 rows: 1 reproduced, 1 partly, 1 not reproduced, 1 n/a; causes of " \
                       "the 2 that fail: ."
    head = "| " + " | ".join(CLAIM_COLUMNS) + " |"
    assert head in lines and "|---|---|---|---|---|---|---|---|---|" in lines
    body = lines[lines.index(head) + 2:]
    assert [b.split(" | ")[0] for b in body] == ["| M-F2", "| M-C1", "| K-F3", "| H-T1"]
    assert "| a\\|b |" in body[1] and "x y" in body[1]
    assert "**n/a**: " + C.LEGEND["n/a"] in md and C.COLUMN_LEGEND in md
    assert "robustness" not in md
    md = claims_markdown(path, robustness=lambda i: "holds" if i == "M-C1" else None,
                         link=lambda i: f"u/{i}" if i != "K-F3" else None,
                         items=["M-C1", "K-F3", "M-F2"])
    lines = md.splitlines()
    assert lines[0].startswith("3 rows: 1 partly, 1 not reproduced, 1 n/a")
    assert "| " + " | ".join([*CLAIM_COLUMNS, "robustness"]) + " |" in lines
    assert "**robustness**: how many settings" in md
    body = [ln for ln in lines if ln.startswith("| [") or ln.startswith("| K-")]
    assert body[0].startswith("| [M-F2](u/M-F2) |") and body[0].endswith("| n/a |")
    assert body[1].startswith("| [M-C1](u/M-C1) |") and body[1].endswith("| holds |")
    assert body[2].startswith("| K-F3 |") and body[2].endswith("| not studied |")


def test_markdown_defaults_to_the_shipped_table():
    assert claims_markdown().startswith(f"{len(load_claims())} rows: ")


def test_cell_escapes_pipes_and_newlines():
    assert C._cell("a|b\nc") == "a\\|b c" and C._cell(3) == "3"


def test_the_engine_vocabulary():
    assert C.VERDICTS == ("reproduced", "partly", "not reproduced", "n/a")
    assert C.VERDICT_RANK == {"not reproduced": 0, "partly": 1, "reproduced": 2}
    assert C.CLAIM_COLUMNS == ["item", "claim", "paper", "ours", "criterion", "verdict",
                               "control", "cause", "explanation"]
    assert C.RULE_KEY == "_rules" and C.CONTROL_DIR == "control"


# --------------------------------------------------------------------------- round 3 survivors
# (mutants of repro/claims.py that the tests above let live: field names in error messages,
# the control's and results' error texts, empty tables, paper order, nested output paths)

@pytest.mark.parametrize("over, field", [
    ({"reproduced": "nope > 1"}, "reproduced"),
    ({"reproduced": "acc > 5", "partly": "nope > 1"}, "partly"),
    ({"ours": "{nope}"}, "ours"), ({"criterion": "{nope}"}, "criterion"),
    ({"explanation": "{nope}"}, "explanation"),
    ({"reproduced": "acc > 5", "cause": {"why": "w", "ours": "nope"}}, "cause"),
    ({"reproduced": "acc > 5", "cause": {"why": "{nope}"}}, "cause.why"),
])
def test_errors_name_the_rule_field_they_come_from(tmp_path, over, field):
    with pytest.raises(ClaimRuleError) as exc:
        _row(tmp_path, {**RULE, **over}, {"acc": 0.5, "tol": 0.1})
    assert str(exc.value).startswith(f"X-1: rule field {field!r}: ")
    assert "nope" in str(exc.value)


def test_a_holds_error_names_the_holds_field(tmp_path):
    rule = {"claim": "c", "paper": "4", "kind": "sanity", "criterion": "k", "ours": "{n}",
            "holds": "nope == 4"}
    with pytest.raises(ClaimRuleError) as exc:
        _row(tmp_path, rule, {"n": 4})
    assert str(exc.value).startswith("X-1: rule field 'holds': ")


def test_an_error_on_the_control_says_so(tmp_path):
    rule = {**RULE, "control": "a coin", "reproduced": "acc * k > 0"}
    with pytest.raises(ClaimRuleError) as exc:
        _row(tmp_path, rule, {"acc": 0.8, "tol": 0.1, "k": 1}, control={"acc": 0.5, "tol": 0.1})
    assert str(exc.value).startswith(
        "X-1: on its negative control: rule field 'reproduced': ")
    assert "'k'" in str(exc.value)


def test_a_rule_missing_a_text_field_is_one_line_naming_the_error(tmp_path):
    ref, res = _setup(tmp_path, {"X-1": RULE}, {"X-1": {"acc": 0.8, "tol": 0.1}})
    rule = {k: v for k, v in RULE.items() if k != "claim"}  # not through load_rules
    with pytest.raises(ClaimRuleError) as exc:
        render_row("X-1", rule, [res])
    assert str(exc.value) == ("X-1: cannot evaluate its rule on the recorded results: "
                              "KeyError: 'claim'")


def test_results_file_errors_name_the_kind_of_file(tmp_path):
    (tmp_path / "X-3.json").write_text("[1, 2]")
    with pytest.raises(ClaimRuleError) as exc:
        read_results(["X-3"], [tmp_path])
    assert str(exc.value) == (f"X-3: its results {tmp_path / 'X-3.json'}: holds a JSON list, "
                              "not an object; not a results file")


def test_control_and_hash_file_errors_name_their_item(tmp_path):
    (tmp_path / "control").mkdir()
    (tmp_path / "control" / "X-1.json").write_text("[1]")
    with pytest.raises(ClaimRuleError) as exc:
        read_control("X-1", RULE, [tmp_path])
    assert str(exc.value).startswith(f"X-1: its results {tmp_path / 'control' / 'X-1.json'}: ")
    (tmp_path / "X-2.json").write_text("[1]")
    with pytest.raises(ClaimRuleError) as exc:
        recorded_rule_hash("X-1", {**RULE, "reads": ["X-2", "X-1"]}, [tmp_path])
    assert str(exc.value).startswith(f"X-2: its results {tmp_path / 'X-2.json'}: ")


def test_control_key_clash_message(tmp_path):
    record("X-2", {"acc": 1}, directory=tmp_path, stamp=False)
    record_control("X-1", {"acc": 0.5, "tol": 0.1}, directory=tmp_path)
    with pytest.raises(ClaimRuleError) as exc:
        read_control("X-1", {**RULE, "reads": ["X-1", "X-2"]}, [tmp_path])
    assert str(exc.value) == ("X-1: control keys ['acc'] also in another file this rule "
                              "reads")


def test_render_rows_in_paper_order_and_empty_with_the_columns(tmp_path):
    vals = {"acc": 0.8, "tol": 0.1}
    ref, res = _setup(tmp_path, {"X-F10": RULE, "X-F2": RULE, "X-C1": RULE},
                      {"X-F10": vals, "X-F2": vals, "X-C1": vals})
    df = render_rows("X", [res], ref)
    assert list(df["item"]) == ["X-F2", "X-F10", "X-C1"]
    (ref / "Y.json").write_text(json.dumps({"Y-1/a": {"min": 0}}))
    empty = render_rows("Y", [res], ref)
    assert empty.empty and list(empty.columns) == CLAIM_COLUMNS


def test_load_claims_of_a_header_only_or_empty_file(tmp_path):
    p = tmp_path / "claims.csv"
    p.write_text(",".join(CLAIM_COLUMNS) + "\n")
    df = load_claims(p)
    assert df.empty and list(df.columns) == CLAIM_COLUMNS
    p.write_text("")
    with pytest.raises(ReferenceFileError) as exc:
        load_claims(p)
    assert str(exc.value) == f"{p}: empty, not a reproduction table (no header line)"


def _claim_row(item, verdict="reproduced"):
    return dict(item=item, claim="c", paper="p", ours="o", criterion="k", verdict=verdict,
                control="", cause="", explanation="")


def test_update_claims_makes_missing_directories_and_keeps_the_column_order(tmp_path):
    p = tmp_path / "a" / "b" / "claims.csv"
    row = dict(reversed(list(_claim_row("X-1").items())))  # keys in another order
    update_claims([row], "X", p)
    assert p.read_text().splitlines()[0] == ",".join(CLAIM_COLUMNS)
    assert load_claims(p).iloc[0].to_dict() == _claim_row("X-1")


def test_verify_table_goes_on_after_a_typed_in_row(tmp_path):
    ref, res = _setup(tmp_path, {"X-1": RULE}, {"X-1": {"acc": 0.8, "tol": 0.1}})
    p = tmp_path / "claims.csv"
    good = render_row("X-1", load_rules("X", ref)["X-1"], [res])
    pd.DataFrame([_claim_row("X-9"), {**good, "ours": "typed"}],
                 columns=CLAIM_COLUMNS).to_csv(p, index=False)
    problems = verify_table(p, [res], ref)
    assert problems == ["X-9: row has no rule in data/reference (typed in?)",
                        f"X-1: ours is 'typed' but the rule gives {good['ours']!r}"]


def test_write_claims_writes_where_it_is_told(tmp_path, monkeypatch):
    monkeypatch.setenv("REPRO_OUTPUT_DIR", str(tmp_path / "out"))
    ref, res = _setup(tmp_path, {"X-1": RULE}, {"X-1": {"acc": 0.8, "tol": 0.1}})
    monkeypatch.setattr(C, "results_search_path", lambda: [res])
    target = tmp_path / "here" / "claims.csv"
    write_claims("X", target, ref)
    assert list(load_claims(target)["item"]) == ["X-1"]
    assert not (tmp_path / "out" / "claims.csv").exists()


def test_markdown_legend_and_robustness_sentence_literally(tmp_path):
    p = tmp_path / "claims.csv"
    update_claims([_claim_row("X-1")], "X", p)
    legend = "; ".join(f"**{v}**: {C.LEGEND[v]}" for v in C.VERDICTS)
    plain = claims_markdown(p)
    assert f"\n\n{legend}. {C.COLUMN_LEGEND}.\n\n| item |" in plain
    rob = claims_markdown(p, robustness=lambda i: "3 of 3")
    assert (f"\n\n{legend}. {C.COLUMN_LEGEND}. **robustness**: how many settings of the choices "
            "the paper leaves open give the same verdict (`make robustness`).\n\n| item |") in rob
