"""The reproduction table is computed: rules, expressions, templates, and the stored table."""

import json

import pytest

from repro.claims import (
    ClaimRuleError,
    claims_markdown,
    evaluate,
    item_order,
    load_claims,
    load_rules,
    render,
    render_row,
    render_rows,
    verify_table,
    write_claims,
)
from repro.paths import REPO_CLAIMS, REPO_RESULTS
from repro.reference import record

RULE = {
    "claim": "accuracy of something", "paper": "82%", "kind": "result",
    "criterion": "|ours - {0.82:.0%}| <= 10 points",
    "reproduced": "abs(acc - 0.82) <= 0.10", "partly": "abs(acc - 0.82) <= 0.20",
    "ours": "{acc:.0%} over {n} seeds",
    "explanation": "{'above' if acc > 0.82 else 'below'} the paper",
}


def _setup(tmp_path, values, rule=RULE, letter="X", item="X-C1", stamp=True):
    ref = tmp_path / "ref"
    res = tmp_path / "results"
    ref.mkdir(parents=True)
    (ref / f"{letter}.json").write_text(json.dumps({"_claims": {item: rule}}))
    record(item, values, directory=res, reference_dir=ref, stamp=stamp)
    return ref, res


@pytest.mark.parametrize("acc, verdict", [(0.85, "reproduced"), (0.91, "reproduced"),
                                          (0.95, "partly"), (0.50, "not reproduced")])
def test_verdict_follows_the_rule(tmp_path, acc, verdict):
    ref, res = _setup(tmp_path, {"acc": acc, "n": 20})
    row = render_row("X-C1", load_rules("X", ref)["X-C1"], [res])
    assert row["verdict"] == verdict
    assert row["ours"] == f"{acc:.0%} over 20 seeds"
    assert row["explanation"] == ("above" if acc > 0.82 else "below") + " the paper"
    assert row["criterion"] == "|ours - 82%| <= 10 points"


def test_na_kinds_label_and_holds(tmp_path):
    rule = {"claim": "4 states per node", "paper": "4", "kind": "by construction",
            "criterion": "n_states = 4 n_nodes", "holds": "n_states == 4 * n_nodes",
            "ours": "{n_states} states"}
    ref, res = _setup(tmp_path, {"n_states": 120, "n_nodes": 30}, rule)
    row = render_row("X-C1", load_rules("X", ref)["X-C1"], [res])
    assert row["verdict"] == "n/a" and row["explanation"] == "By construction."
    record("X-C1", {"n_states": 121, "n_nodes": 30}, directory=res)
    with pytest.raises(ClaimRuleError, match="does not hold"):
        render_row("X-C1", load_rules("X", ref)["X-C1"], [res])


def test_rule_changed_is_said(tmp_path):
    ref, res = _setup(tmp_path, {"acc": 0.85, "n": 3},
                      {**RULE, "rule_changed": "it was <= 5 points."})
    row = render_row("X-C1", load_rules("X", ref)["X-C1"], [res])
    assert row["explanation"].endswith("Rule changed after seeing results: it was <= 5 points.")


@pytest.mark.parametrize("bad, match", [
    ({"kind": "opinion"}, "kind"), ({"reproduced": None}, "both rules"),
    ({"ours": ""}, "ours"), ({"colour": "red"}, "unknown fields"), ({"reads": "X-C1"}, "reads"),
])
def test_malformed_rules_refused(tmp_path, bad, match):
    rule = {k: v for k, v in {**RULE, **bad}.items() if v is not None}
    with pytest.raises(ClaimRuleError, match=match):
        _setup(tmp_path, {"acc": 0.8, "n": 1}, rule)
        load_rules("X", tmp_path / "ref")


def test_na_kind_may_not_carry_a_verdict_rule(tmp_path):
    ref, _ = _setup(tmp_path, {"acc": 1, "n": 1}, {**RULE, "kind": "sanity"}, stamp=False)
    with pytest.raises(ClaimRuleError, match="has verdict n/a"):
        load_rules("X", ref)


def test_expressions_are_a_safe_subset():
    names = {"a": 2, "xs": [1, 2, 3], "d": {"k": 5}}
    assert evaluate("a ** 2 + 1 if a > 1 and not a == 3 else 0", names) == 5
    assert evaluate("median(xs) == 2 and max(xs) - min(xs) == 2 and d['k'] == 5", names)
    assert evaluate("1 < a <= 2", names) is True
    for bad in ("__import__('os')", "a.real", "[x for x in xs]", "lambda: 1", "open('f')"):
        with pytest.raises(ClaimRuleError):
            evaluate(bad, names)
    with pytest.raises(ClaimRuleError, match="no recorded result named 'b'"):
        evaluate("b + 1", names)


def test_templates():
    names = {"x": 0.123456, "s": "seven"}
    assert render("{x:.2f} and {{braces}} and {s}", names) == "0.12 and {braces} and seven"
    assert render("{'big' if x > 0.1 else 'small'}: {x * 100:.0f}%", names) == "big: 12%"
    assert render("{d['k']:d}", {"d": {"k": 3}}) == "3"
    for bad in ("{x", "x}", "{x:q}"):
        with pytest.raises(ClaimRuleError):
            render(bad, names)


def test_missing_results_and_clashing_keys(tmp_path):
    ref, res = _setup(tmp_path, {"acc": 0.8, "n": 1}, {**RULE, "reads": ["X-C1", "X-F1"]})
    with pytest.raises(ClaimRuleError, match="X-F1: no recorded results"):
        render_row("X-C1", load_rules("X", ref)["X-C1"], [res])
    record("X-F1", {"acc": 0.1}, directory=res)
    with pytest.raises(ClaimRuleError, match="also in another file"):
        render_row("X-C1", load_rules("X", ref)["X-C1"], [res])


def test_write_then_verify_then_tamper(tmp_path):
    ref, res = _setup(tmp_path, {"acc": 0.85, "n": 20})
    table = tmp_path / "claims.csv"
    from repro.claims import update_claims

    update_claims(render_rows("X", [res], ref).to_dict("records"), "X", table)
    assert verify_table(table, [res], ref) == []
    text = table.read_text()
    table.write_text(text.replace("reproduced", "partly"))
    assert any("verdict" in p for p in verify_table(table, [res], ref))
    table.write_text(text.replace("85%", "95%"))
    assert any("ours" in p for p in verify_table(table, [res], ref))
    table.write_text(text + "X-F9,typed,a,b,c,reproduced,,,d\n")
    assert any("X-F9: row has no rule" in p for p in verify_table(table, [res], ref))
    record("X-C1", {"acc": 0.95, "n": 20}, directory=res, reference_dir=ref)  # stale table
    table.write_text(text)
    assert any("verdict" in p for p in verify_table(table, [res], ref))


def test_write_claims_goes_to_the_output_dir(tmp_path, monkeypatch):
    out = tmp_path / "out"
    monkeypatch.setenv("REPRO_OUTPUT_DIR", str(out))
    ref = tmp_path / "ref"
    ref.mkdir(parents=True)
    (ref / "X.json").write_text(json.dumps({"_claims": {"X-C1": RULE}}))
    record("X-C1", {"acc": 0.85, "n": 20})  # goes to the output dir too
    before = REPO_CLAIMS.read_bytes()
    write_claims("X", directory=ref)
    assert REPO_CLAIMS.read_bytes() == before
    assert (out / "results" / "X-C1.json").exists()
    assert list(load_claims(out / "claims.csv")["item"]) == ["X-C1"]


def test_write_claims_returns_rows_that_display_whole(tmp_path, monkeypatch):
    from repro.claims import ClaimRows

    monkeypatch.setenv("REPRO_OUTPUT_DIR", str(tmp_path / "out"))
    ref = tmp_path / "ref"
    ref.mkdir(parents=True)
    long = "a long explanation of our value " * 6
    (ref / "X.json").write_text(json.dumps({"_claims": {"X-C1": {**RULE, "ours": long}}}))
    record("X-C1", {"acc": 0.85, "n": 20})
    rows = write_claims("X", directory=ref)
    assert isinstance(rows, ClaimRows) and list(rows["item"]) == ["X-C1"]
    assert long.strip() in rows._repr_html_() and long.strip() in repr(rows)
    part = rows[["item", "ours"]]
    assert isinstance(part, ClaimRows) and long.strip() in part._repr_html_()
    import pandas as pd

    assert long.strip() not in pd.DataFrame(rows)._repr_html_()  # pandas itself cuts it


def test_paper_order():
    items = ["M-F12/F13", "P-C1", "M-C1", "M-F2", "W-F1", "M-T1", "K-F1", "H-T1", "T-M1"]
    assert sorted(items, key=item_order) == ["W-F1", "M-T1", "M-F2", "M-F12/F13", "M-C1",
                                             "K-F1", "P-C1", "T-M1", "H-T1"]


def test_markdown_has_counts_and_legend(tmp_path):
    ref, res = _setup(tmp_path, {"acc": 0.85, "n": 20})
    table = tmp_path / "claims.csv"
    from repro.claims import update_claims

    update_claims(render_rows("X", [res], ref).to_dict("records"), "X", table)
    md = claims_markdown(table)
    assert md.startswith("1 rows: 1 reproduced.") and "**n/a**:" in md


def test_shipped_table_follows_from_rules_and_results():
    """Every row of data/reference/claims.csv is what its rule computes from results/."""
    problems = verify_table(REPO_CLAIMS, [REPO_RESULTS])
    assert not problems, "\n".join(problems)


# --- negative controls, causes and pre-registration --------------------------------------------

def test_control_column_says_whether_the_rule_rejects_the_control(tmp_path):
    from repro.reference import record_control

    rule = {**RULE, "control": "a detector at chance"}
    ref, res = _setup(tmp_path, {"acc": 0.85, "n": 20}, rule)
    row = render_row("X-C1", load_rules("X", ref)["X-C1"], [res])
    assert row["verdict"] == "reproduced" and row["control"] == "not run: a detector at chance"
    record_control("X-C1", {"acc": 0.5, "n": 20}, directory=res)
    row = render_row("X-C1", load_rules("X", ref)["X-C1"], [res])
    assert row["control"] == "rejected: a detector at chance gives not reproduced"
    record_control("X-C1", {"acc": 0.70, "n": 20}, directory=res)  # partly < reproduced
    assert render_row("X-C1", load_rules("X", ref)["X-C1"], [res])["control"].startswith(
        "rejected")
    record_control("X-C1", {"acc": 0.84, "n": 20}, directory=res)
    row = render_row("X-C1", load_rules("X", ref)["X-C1"], [res])
    assert row["control"] == "passes too: a detector at chance gives reproduced"
    ref3, res3 = _setup(tmp_path / "c", {"acc": 0.5, "n": 20}, rule)  # ours fails too
    record_control("X-C1", {"acc": 0.4, "n": 20}, directory=res3)
    row = render_row("X-C1", load_rules("X", ref3)["X-C1"], [res3])
    assert row["control"] == "fails too: a detector at chance gives not reproduced"
    ref2, res2 = _setup(tmp_path / "b", {"acc": 0.85, "n": 20})
    assert render_row("X-C1", load_rules("X", ref2)["X-C1"], [res2])["control"] == "none stated"


def test_control_of_an_item_whose_rule_reads_its_file_by_the_other_spelling(tmp_path):
    """A rule of "X-F5/F6" reading "X-F5_F6" reads the control's file in place of its own."""
    from repro.reference import record_control

    rule = {**RULE, "control": "a detector at chance", "reads": ["X-F5_F6"]}
    ref, res = _setup(tmp_path, {"acc": 0.85, "n": 20}, rule, item="X-F5/F6")
    record_control("X-F5/F6", {"acc": 0.5, "n": 20}, directory=res)
    row = render_row("X-F5/F6", load_rules("X", ref)["X-F5/F6"], [res])
    assert row["control"] == "rejected: a detector at chance gives not reproduced"


def test_cause_is_computed_for_failing_rows_only(tmp_path):
    rule = {**RULE, "cause": {"ours": "deciding > 0.9", "paper": "deciding < 0.1",
                              "why": "with the cited filter: {deciding:.0%}"}}
    for deciding, want in ((0.95, "ours"), (0.05, "paper"), (0.5, "undecided")):
        d = tmp_path / str(deciding)
        ref, res = _setup(d, {"acc": 0.5, "n": 20, "deciding": deciding}, rule)
        row = render_row("X-C1", load_rules("X", ref)["X-C1"], [res])
        assert row["verdict"] == "not reproduced"
        assert row["cause"] == f"{want}: with the cited filter: {deciding:.0%}"
    ref, res = _setup(tmp_path / "ok", {"acc": 0.85, "n": 20, "deciding": 0.5}, rule)
    assert render_row("X-C1", load_rules("X", ref)["X-C1"], [res])["cause"] == ""
    ref, res = _setup(tmp_path / "none", {"acc": 0.5, "n": 20})
    assert render_row("X-C1", load_rules("X", ref)["X-C1"], [res])["cause"] == "not stated"


@pytest.mark.parametrize("bad", [{"control": ""}, {"control": 3}, {"cause": "ours"},
                                 {"cause": {"ours": "x"}}, {"cause": {"why": "w", "oops": 1}},
                                 {"cause": {"why": "w", "paper": 1}}])
def test_malformed_control_or_cause_is_one_error(tmp_path, bad):
    ref, _ = _setup(tmp_path, {"acc": 1, "n": 1}, {**RULE, **bad}, stamp=False)
    with pytest.raises(ClaimRuleError, match=r"X-C1\.(control|cause)"):
        load_rules("X", ref)


def test_a_rule_changed_after_its_results_needs_a_note(tmp_path):
    ref, res = _setup(tmp_path, {"acc": 0.85, "n": 20})
    table = tmp_path / "claims.csv"
    from repro.claims import update_claims

    update_claims(render_rows("X", [res], ref).to_dict("records"), "X", table)
    assert verify_table(table, [res], ref) == []
    changed = {**RULE, "partly": "abs(acc - 0.82) <= 0.30"}  # same verdict, other rule
    (ref / "X.json").write_text(json.dumps({"_claims": {"X-C1": changed}}))
    problems = verify_table(table, [res], ref)
    assert len(problems) == 1 and "rule changed since its results were recorded" in problems[0]
    (ref / "X.json").write_text(json.dumps({"_claims": {"X-C1": {**changed,
                                                                   "rule_changed": "was 0.2"}}}))
    update_claims(render_rows("X", [res], ref).to_dict("records"), "X", table)
    assert verify_table(table, [res], ref) == []
    prose = {**changed, "rule_changed": "was 0.2", "criterion": "other words"}
    (ref / "X.json").write_text(json.dumps({"_claims": {"X-C1": prose}}))
    assert all("rule changed" not in p for p in verify_table(table, [res], ref))


def test_summary_line_counts_the_causes_of_failing_rows():
    import pandas as pd

    from repro.claims import summary_line

    df = pd.DataFrame({"verdict": ["reproduced", "partly", "not reproduced", "partly", "n/a"],
                       "cause": ["", "ours: x", "paper: y", "ours: z", ""]})
    assert summary_line(df) == ("5 rows: 1 reproduced, 2 partly, 1 not reproduced, 1 n/a; "
                                "causes of the 3 that fail: 1 paper, 2 ours")


def test_every_passing_row_rejects_its_control_and_every_failing_row_names_a_cause():
    """Issue 27's standard for the shipped table: a reproduced or partly row shows that its
    rule rejects a negative control (else a wrong reconstruction would pass it too), and a
    partly or not-reproduced row says whose failure it is (paper, ours or undecided)."""
    df = load_claims(REPO_CLAIMS)
    passing = df[df["verdict"].isin(["reproduced", "partly"])]
    failing = df[df["verdict"].isin(["partly", "not reproduced"])]
    assert [i for i, c in zip(passing["item"], passing["control"], strict=True)
            if not str(c).startswith("rejected")] == []
    assert [i for i, c in zip(failing["item"], failing["cause"], strict=True)
            if str(c).split(":")[0] not in ("paper", "ours", "undecided")] == []
