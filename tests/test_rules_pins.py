"""The rule language pinned construct by construct: ``evaluate`` (every node kind, both ways
of every branch, short-circuits), ``render`` (braces, quotes, format specs, errors), the
validation of rule files (every refusal), ``rule_hash`` (which fields it covers, literally)
and ``cause_of`` (the order of its two tests)."""

from __future__ import annotations

import hashlib
import json

import pytest

from repro import expressions as EX
from repro import rules as RL
from repro.rules import ClaimRuleError, cause_of, evaluate, load_rules, render, rule_hash

N = {"a": 7, "b": 2, "f": 2.5, "z": 0, "t": True, "s": "word", "xs": [3, 1, 2],
     "d": {"k": 5, "a:b": 1.25, "}": "brace"}, "none": None, "e": [], "nan": float("nan")}


# --------------------------------------------------------------------------- evaluate

@pytest.mark.parametrize("expr, want", [
    ("a + b", 9), ("a - b", 5), ("a * b", 14), ("a / b", 3.5), ("a // b", 3), ("a % b", 1),
    ("a ** b", 49), ("-a", -7), ("+a", 7), ("- -a", 7), ("not z", True), ("not a", False),
    ("b - a", -5), ("b / a", 2 / 7), ("b // a", 0), ("b % a", 2), ("b ** a", 128),
    ("-a // b", -4), ("-a % b", 1), ("f * 2", 5.0), ("(a + b) * 2", 18), ("a + b * 2", 11),
    ("2 ** -1", 0.5), ("s + 'y'", "wordy"), ("3", 3), ("'lit'", "lit"), ("None", None),
    ("True", True), ("False", False), ("1.5e3", 1500.0),
])
def test_arithmetic_and_unary(expr, want):
    got = evaluate(expr, N)
    assert got == want and type(got) is type(want)


@pytest.mark.parametrize("expr, want", [
    ("a == 7", True), ("a == 8", False), ("a != 7", False), ("a != 8", True),
    ("b < a", True), ("a < b", False), ("a < 7", False), ("b <= 2", True), ("b <= 1", False),
    ("a > b", True), ("b > a", False), ("a > 7", False), ("a >= 7", True), ("a >= 8", False),
    ("3 in xs", True), ("4 in xs", False), ("4 not in xs", True), ("3 not in xs", False),
    ("'k' in d", True), ("'w' in s", True),
    ("1 < b < a", True), ("1 < a < b", False), ("a > b > 1", True), ("a > b > 3", False),
    ("1 <= 1 <= 1", True), ("b == 2 < a", True), ("b == 2 > a", False),
])
def test_comparisons_and_chains(expr, want):
    assert evaluate(expr, N) is want


def test_a_failed_link_of_a_chain_stops_before_the_next_operand():
    assert evaluate("2 < 1 < missing", N) is False
    with pytest.raises(ClaimRuleError, match="missing"):
        evaluate("1 < 2 < missing", N)


@pytest.mark.parametrize("expr, want", [
    ("a and b", 2), ("z and a", 0), ("a and z", 0), ("a and b and z", 0), ("a and b and f", 2.5),
    ("a or b", 7), ("z or b", 2), ("z or e", []), ("e or z or a", 7), ("z or e or none", None),
    ("t and not z", True), ("z or not a", False),
])
def test_boolean_operators_return_the_deciding_operand(expr, want):
    got = evaluate(expr, N)
    assert got == want and type(got) is type(want)


def test_boolean_operators_short_circuit():
    assert evaluate("z and missing", N) == 0
    assert evaluate("a or missing", N) == 7
    assert evaluate("e and missing", N) == []
    for expr in ("a and missing", "z or missing"):
        with pytest.raises(ClaimRuleError, match="'missing'"):
            evaluate(expr, N)


def test_conditional_expression_evaluates_only_the_chosen_branch():
    assert evaluate("'big' if a > 5 else 'small'", N) == "big"
    assert evaluate("'big' if a > 9 else 'small'", N) == "small"
    assert evaluate("a if t else missing", N) == 7
    assert evaluate("missing if z else b", N) == 2


@pytest.mark.parametrize("expr, want", [
    ("xs[0]", 3), ("xs[-1]", 2), ("d['k']", 5), ("d['a:b']", 1.25), ("[a, b][1]", 2),
    ("(a, b)", [7, 2]), ("[a, [b, 1]]", [7, [2, 1]]), ("[]", []), ("s[1]", "o"),
])
def test_subscripts_lists_and_tuples(expr, want):
    assert evaluate(expr, N) == want


@pytest.mark.parametrize("expr, want", [
    ("abs(-a)", 7), ("min(xs)", 1), ("max(xs)", 3), ("min(a, b)", 2), ("max(a, b, 9)", 9),
    ("round(f)", 2), ("round(2 / 3, 2)", 0.67), ("len(xs)", 3), ("sum(xs)", 6),
    ("int(f)", 2), ("float(a)", 7.0), ("str(a)", "7"), ("all(xs)", True), ("all([1, z])", False),
    ("any([z, 0])", False), ("any([z, 1])", True), ("median(xs)", 2), ("median([1, 2, 3, 4])", 2.5),
    ("mean(xs)", 2.0), ("mean([1, 2])", 1.5), ("isfinite(f)", True), ("isfinite(nan)", False),
])
def test_the_allowed_functions(expr, want):
    got = evaluate(expr, N)
    assert got == want and type(got) is type(want)


def test_median_and_mean_take_any_iterable():
    assert EX._median((5, 1, 3)) == 3 and EX._mean(iter([1, 2, 6])) == 3
    assert EX.FUNCTIONS["median"] is EX._median and EX.FUNCTIONS["mean"] is EX._mean


@pytest.mark.parametrize("expr", [
    "a.real", "xs.count(1)", "__import__('os')", "open('f')", "eval('1')", "[x for x in xs]",
    "{1: 2}", "{1, 2}", "lambda: 1", "a @ b", "a << 1", "a >> 1", "a | b", "a & b", "a ^ b",
    "~a", "a is None", "a is not None", "xs[0:2]", "round(f, ndigits=1)", "f'{a}'",
    "(y := 1)", "*xs", "xs[0](1)", "max(*xs)",
])
def test_constructs_outside_the_subset_are_refused_naming_the_construct(expr):
    with pytest.raises(ClaimRuleError, match="outside the allowed expressions|cannot parse"):
        evaluate(expr, N)


def test_refusal_messages():
    with pytest.raises(ClaimRuleError) as exc:
        evaluate("a.real", N)
    assert str(exc.value) == "'a.real': 'a.real' is outside the allowed expressions"
    with pytest.raises(ClaimRuleError) as exc:
        evaluate("q + 1", N)
    assert str(exc.value) == "'q + 1': no recorded result named 'q'"
    with pytest.raises(ClaimRuleError) as exc:
        evaluate("a +", N)
    assert str(exc.value).startswith("cannot parse 'a +': ")
    assert exc.value.__suppress_context__
    with pytest.raises(ClaimRuleError, match="cannot parse"):
        evaluate("a = 1", N)


def test_names_shadow_nothing_and_functions_are_not_names():
    assert evaluate("len", {"len": 3}) == 3  # a result named like a function is the result
    with pytest.raises(ClaimRuleError, match="no recorded result named 'abs'"):
        evaluate("abs", {})
    assert evaluate("abs(x)", {"x": -1, "abs": "shadow"}) == 1  # calls use FUNCTIONS


def test_surrounding_whitespace_and_newlines_are_allowed():
    assert evaluate("  a + 1\n", N) == 8
    assert evaluate("(a +\n b)", N) == 9


def test_errors_of_the_operations_become_one_line_naming_the_expression_and_the_error():
    for expr, err in (("a / z", "ZeroDivisionError"), ("d['nope']", "KeyError"),
                      ("e[0]", "IndexError"), ("s + a", "TypeError")):
        with pytest.raises(ClaimRuleError) as exc:
            evaluate(expr, N)
        assert str(exc.value).startswith(f"{expr!r}: {err}: ")
        assert "\n" not in str(exc.value) and exc.value.__suppress_context__


# --------------------------------------------------------------------------- templates

@pytest.mark.parametrize("template, want", [
    ("", ""), ("plain text", "plain text"), ("{a}", "7"), ("{f:.2f}", "2.50"),
    ("{a:>4}", "   7"), ("{1234567:,}", "1,234,567"), ("{f:.0%}", "250%"),
    ("x{a}y{b}z", "x7y2z"), ("{{a}}", "{a}"), ("{{{a}}}", "{7}"), ("}}{{", "}{"),
    ("{d['a:b']:.1f}", "1.2"), ("{d['a:b']}", "1.25"), ("{d['}']}", "brace"),
    ("{'}' if t else '{'}", "}"), ("{'{' if z else '}'}", "}"), ('{"a:b"}', "a:b"),
    ("{a if t else b:03d}", "007"), ("{[a, b][0]}", "7"), ("{(a)}", "7"),
    ("{s:>6}|", "  word|"), ("{none}", "None"), ("{xs}", "[3, 1, 2]"),
    ("{f:}", "2.5"), ("{'x:y:z'}", "x:y:z"), ("{max(a, b):d}", "7"),
])
def test_render_fills_fields(template, want):
    assert render(template, N) == want


@pytest.mark.parametrize("template, match", [
    ("{a", "unclosed '{'"), ("text {a", "unclosed '{'"), ("{'}'", "unclosed '{'"),
    ("a}", "single '}'"), ("{a}}", "single '}'"), ("}", "single '}'"),
    ("{a:q}", "format spec 'q' is not of the form"), ("{s:.2f}", "cannot format 's'"),
    ("{none:d}", "cannot format 'none' = None"), ("{q}", "no recorded result named 'q'"),
    ("{}", "cannot parse"), ("{a.real}", "outside the allowed"),
])
def test_render_refuses(template, match):
    with pytest.raises(ClaimRuleError, match=match):
        render(template, N)


def test_render_messages_name_the_template():
    with pytest.raises(ClaimRuleError) as exc:
        render("x {a:q}", N)
    assert str(exc.value).startswith("template 'x {a:q}': field '{a:q}': format spec 'q' ")
    assert exc.value.__suppress_context__
    with pytest.raises(ClaimRuleError) as exc:
        render("x {a", N)
    assert str(exc.value) == "unclosed '{' in template 'x {a'"
    with pytest.raises(ClaimRuleError) as exc:
        render("x } y", N)
    assert str(exc.value) == "single '}' in template 'x } y'"


@pytest.mark.parametrize("field, want", [
    ("a", ("a", "")), ("a:.2f", ("a", ".2f")), ("a:b:c", ("a:b", "c")),
    ("d['a:b']", ("d['a:b']", "")), ("d['a:b']:>3", ("d['a:b']", ">3")),
    ('d["a:b"]:x', ('d["a:b"]', "x")), ("f(a, [1:2]):s", ("f(a, [1:2])", "s")),
    ("{1: 2}:d", ("{1: 2}", "d")), ("(a):", ("(a)", "")), (":x", ("", "x")),
    ("'it''s:' + s", ("'it''s:' + s", "")), ("'a' \"b:\" c:f", ("'a' \"b:\" c", "f")),
])
def test_split_field_cuts_at_the_last_top_level_colon(field, want):
    assert RL._split_field(field) == want


# --------------------------------------------------------------------------- rule files

RULE = {"claim": "c", "paper": "p", "kind": "result", "criterion": "k", "ours": "{a}",
        "reproduced": "a > 1", "partly": "a > 0"}
NA = {"claim": "c", "paper": "p", "kind": "method check", "criterion": "k", "ours": "{a}"}


def _load(tmp_path, rule, item="X-1", letter="X"):
    (tmp_path / f"{letter}.json").write_text(json.dumps({"_claims": {item: rule}}))
    return load_rules(letter, tmp_path)


@pytest.mark.parametrize("rule", [
    RULE, NA, {**NA, "kind": "by construction", "holds": "a == 1"}, {**NA, "kind": "sanity"},
    {**RULE, "reads": ["X-1", "X-2"]}, {**RULE, "control": "a coin"},
    {**RULE, "cause": {"why": "w"}}, {**RULE, "cause": {"why": "w", "ours": "a", "paper": "b"}},
    {**RULE, "explanation": "", "rule_changed": "it was a > 2"},
])
def test_valid_rules_load_unchanged(tmp_path, rule):
    assert _load(tmp_path, rule) == {"X-1": rule}


@pytest.mark.parametrize("rule, match", [
    ([], r"X\.json: _claims\.X-1: expected an object"),
    ("rule", "expected an object"),
    ({**RULE, "colour": "red", "size": 1}, r"unknown fields \['colour', 'size'\]"),
    *[({k: v for k, v in RULE.items() if k != f}, rf"X-1\.{f}: required text")
      for f in ("claim", "paper", "kind", "criterion", "ours")],
    *[({**RULE, f: ""}, rf"X-1\.{f}: required text")
      for f in ("claim", "paper", "kind", "criterion", "ours")],
    *[({**RULE, f: 3}, rf"X-1\.{f}: required text")
      for f in ("claim", "paper", "kind", "criterion", "ours")],
    ({**RULE, "kind": "opinion"}, r"X-1\.kind: 'opinion' is not one of"),
    ({**RULE, "kind": "Result"}, r"X-1\.kind: 'Result'"),
    ({k: v for k, v in RULE.items() if k != "partly"}, r"X-1\.partly: a result needs both"),
    ({k: v for k, v in RULE.items() if k != "reproduced"}, r"X-1\.reproduced: a result needs"),
    ({**RULE, "partly": True}, r"X-1\.partly: a result needs both"),
    ({**NA, "reproduced": "a > 1"}, r"X-1: kind 'method check' has verdict n/a"),
    ({**NA, "partly": "a > 1"}, r"X-1: kind 'method check' has verdict n/a"),
    ({**RULE, "reads": "X-1"}, r"X-1\.reads: expected a non-empty list"),
    ({**RULE, "reads": []}, r"X-1\.reads: expected a non-empty list"),
    ({**RULE, "reads": ["X-1", 2]}, r"X-1\.reads: expected a non-empty list"),
    ({**RULE, "reads": None}, r"X-1\.reads"),
    ({**NA, "control": "a coin"}, r"X-1\.control: only a 'result' rule"),
    ({**RULE, "control": ""}, r"X-1\.control: expected text"),
    ({**RULE, "control": ["a"]}, r"X-1\.control: expected text"),
    ({**NA, "cause": {"why": "w"}}, r"X-1\.cause: only a 'result' rule can fail"),
    ({**RULE, "cause": "ours"}, r"X-1\.cause: expected an object with 'why'"),
    ({**RULE, "cause": {"ours": "a"}}, r"X-1\.cause: expected an object with 'why'"),
    ({**RULE, "cause": {"why": ""}}, r"X-1\.cause: expected an object with 'why'"),
    ({**RULE, "cause": {"why": 3}}, r"X-1\.cause: expected an object with 'why'"),
    ({**RULE, "cause": {"why": "w", "oops": 1, "also": 2}},
     r"X-1\.cause: unknown fields \['also', 'oops'\]"),
    ({**RULE, "reproduced": ""}, r"_claims\.X-1\.reproduced: cannot parse ''"),
    ({**RULE, "partly": "a >"}, r"_claims\.X-1\.partly: cannot parse 'a >'"),
    ({**RULE, "holds": "a.real"}, r"_claims\.X-1\.holds: .*outside the allowed"),
    ({**RULE, "ours": "{a"}, r"_claims\.X-1\.ours: .*unclosed"),
    ({**RULE, "cause": {"why": "w", "ours": 1}}, r"X-1\.cause\.ours: expected an expression"),
    ({**RULE, "cause": {"why": "w", "paper": None}}, r"X-1\.cause\.paper: expected an"),
])
def test_malformed_rules_are_refused_naming_the_field(tmp_path, rule, match):
    with pytest.raises(ClaimRuleError, match=match):
        _load(tmp_path, rule)


def test_load_rules_reads_one_paper_or_all_in_file_order(tmp_path):
    (tmp_path / "A.json").write_text(json.dumps({"_claims": {"A-2": RULE, "A-1": NA},
                                                 "A-1/x": {"min": 0}}))
    (tmp_path / "B.json").write_text(json.dumps({"_claims": {"B-1": RULE}}))
    (tmp_path / "C.json").write_text(json.dumps({"C-1/x": {"min": 0}}))  # no rules
    (tmp_path / "D.json").write_text(json.dumps({"_claims": None}))
    (tmp_path / "E.txt").write_text(json.dumps({"_claims": {"E-1": RULE}}))
    assert list(load_rules("A", tmp_path)) == ["A-2", "A-1"]
    assert list(load_rules(None, tmp_path)) == ["A-2", "A-1", "B-1"]
    assert load_rules("C", tmp_path) == {} and load_rules("D", tmp_path) == {}
    assert load_rules("E", tmp_path) == {} and load_rules("Z", tmp_path) == {}


def test_the_shipped_rules_load_with_known_kinds():
    rules = load_rules()
    assert rules and all(r["kind"] in RL.KINDS for r in rules.values())
    assert set(load_rules("H")) <= set(rules)


def test_the_vocabulary():
    assert RL.KINDS == ("result", "by construction", "method check", "sanity")
    assert RL.NA_KINDS == ("by construction", "method check", "sanity")
    assert RL.NA_LABEL == {"by construction": "by construction",
                           "method check": "method check",
                           "sanity": "configuration sanity check"}
    assert RL.CAUSES == ("paper", "ours", "undecided")
    assert RL.VERDICT_FIELDS == ("kind", "reads", "reproduced", "partly", "holds", "cause")
    assert RL.RULE_FIELDS == {"claim", "paper", "kind", "reads", "criterion", "reproduced",
                              "partly", "holds", "ours", "explanation", "rule_changed",
                              "control", "cause"}


# --------------------------------------------------------------------------- rule_hash

def _hash_literal(rule):
    logic = {}
    for f in ("kind", "reads", "reproduced", "partly", "holds", "cause"):
        if f in rule:
            logic[f] = rule[f]
    if "cause" in logic:
        logic["cause"] = {k: v for k, v in rule["cause"].items() if k != "why"}
    return hashlib.sha256(json.dumps(logic, sort_keys=True).encode("ascii")).hexdigest()[:12]


FULL = {**RULE, "reads": ["X-1", "X-2"], "holds": "q", "explanation": "e",
        "control": "c", "rule_changed": "r",
        "cause": {"why": "w {a}", "ours": "a > 5", "paper": "a < 0"}}


@pytest.mark.parametrize("rule", [RULE, NA, FULL, {**RULE, "reproduced": "a ≥ 1 · é"},
                                  {"kind": "result"}, {}])
def test_rule_hash_is_the_sha256_of_the_verdict_fields(rule):
    before = json.dumps(rule, sort_keys=True)
    h = rule_hash(rule)
    assert h == _hash_literal(rule) and len(h) == 12 and int(h, 16) >= 0
    assert json.dumps(rule, sort_keys=True) == before  # the rule is not modified


@pytest.mark.parametrize("field, value", [
    ("kind", "sanity"), ("reads", ["X-1"]), ("reproduced", "a > 2"), ("partly", "a > -1"),
    ("holds", "p"), ("cause", {"why": "w {a}", "ours": "a > 6", "paper": "a < 0"}),
    ("cause", {"why": "w {a}", "ours": "a > 5", "paper": "a < 1"}),
    ("cause", {"why": "w {a}", "ours": "a > 5"}),
])
def test_rule_hash_changes_with_every_verdict_field(field, value):
    assert rule_hash({**FULL, field: value}) != rule_hash(FULL)


@pytest.mark.parametrize("field, value", [
    ("claim", "other"), ("paper", "9"), ("criterion", "x"), ("ours", "{b}"),
    ("explanation", "other"), ("control", "another"), ("rule_changed", "other"),
    ("cause", {"why": "other prose", "ours": "a > 5", "paper": "a < 0"}),
])
def test_rule_hash_ignores_the_prose(field, value):
    assert rule_hash({**FULL, field: value}) == rule_hash(FULL)


def test_rule_hash_ignores_key_order():
    assert rule_hash(dict(reversed(list(FULL.items())))) == rule_hash(FULL)


# --------------------------------------------------------------------------- cause_of

@pytest.mark.parametrize("cause, names, want", [
    ({"why": "w", "ours": "x > 0", "paper": "y > 0"}, {"x": 1, "y": 1}, "ours"),
    ({"why": "w", "ours": "x > 0", "paper": "y > 0"}, {"x": 0, "y": 1}, "paper"),
    ({"why": "w", "ours": "x > 0", "paper": "y > 0"}, {"x": 0, "y": 0}, "undecided"),
    ({"why": "w", "ours": "x > 0"}, {"x": 1}, "ours"),
    ({"why": "w", "ours": "x > 0"}, {"x": 0}, "undecided"),
    ({"why": "w", "paper": "y > 0"}, {"y": 1}, "paper"),
    ({"why": "w", "paper": "y > 0"}, {"y": 0}, "undecided"),
    ({"why": "w"}, {}, "undecided"),
    ({"why": "w", "ours": "x > 0", "paper": "missing"}, {"x": 1}, "ours"),  # paper not read
    ({"why": "w", "ours": "x", "paper": "y"}, {"x": [], "y": [1]}, "paper"),  # truthiness
])
def test_cause_of_tries_ours_first_then_paper(cause, names, want):
    assert cause_of({"cause": cause}, names) == want


def test_cause_of_evaluates_paper_only_when_ours_fails():
    with pytest.raises(ClaimRuleError, match="missing"):
        cause_of({"cause": {"why": "w", "ours": "x > 0", "paper": "missing"}}, {"x": 0})


# --------------------------------------------------------------------------- round 3 survivors
# (mutants of repro/rules.py the tests above let live: whole messages, the cause's and the
# templates' load-time checks, a file without rules before one with rules)

W = "X.json: _claims.X-1"


@pytest.mark.parametrize("rule, message", [
    ({k: v for k, v in RULE.items() if k != "partly"},
     f"{W}.partly: a result needs both rules (reproduced and partly)"),
    ({**NA, "holds": "a", "reproduced": "a > 1"},
     f"{W}: kind 'method check' has verdict n/a; use 'holds' for its check, not "
     "'reproduced'/'partly'"),
    ({**NA, "control": "a coin"},
     f"{W}.control: only a 'result' rule has a verdict for a negative control to fail"),
    ({**RULE, "cause": {"ours": "a"}},
     f"{W}.cause: expected an object with 'why' (a template naming the deciding experiment "
     "and its number) and optional 'ours' and 'paper' expressions"),
    ({**RULE, "cause": {"why": "w", "ours": 1}}, f"{W}.cause.ours: expected an expression"),
    ({**RULE, "cause": {"why": "w", "paper": 2}}, f"{W}.cause.paper: expected an expression"),
    ({**RULE, "holds": 3}, f"{W}.holds: expected an expression"),
    ({**RULE, "explanation": 3}, f"{W}.explanation: expected text"),
    ({**RULE, "rule_changed": ["was"]}, f"{W}.rule_changed: expected text"),
])
def test_refusals_word_for_word(tmp_path, rule, message):
    with pytest.raises(ClaimRuleError) as exc:
        _load(tmp_path, rule)
    assert str(exc.value) == message


@pytest.mark.parametrize("rule, field", [
    ({**RULE, "cause": {"why": "w", "ours": "a >"}}, "cause.ours"),
    ({**RULE, "cause": {"why": "w", "paper": "a >"}}, "cause.paper"),
    ({**RULE, "cause": {"why": "{a"}}, "cause.why"),
    ({**RULE, "explanation": "{a"}, "explanation"),
    ({**RULE, "criterion": "{a"}, "criterion"),
])
def test_every_expression_and_template_of_a_rule_is_checked_at_load(tmp_path, rule, field):
    with pytest.raises(ClaimRuleError) as exc:
        _load(tmp_path, rule)
    assert str(exc.value).startswith(f"{W}.{field}: ")


def test_the_fields_checked_at_load_literally():
    full = {**RULE, "holds": "h", "explanation": "e", "criterion": "k",
            "cause": {"why": "w", "ours": "o", "paper": "p"}}
    assert RL._rule_expressions(full) == [("reproduced", "a > 1"), ("partly", "a > 0"),
                                          ("holds", "h"), ("cause.ours", "o"),
                                          ("cause.paper", "p")]
    assert RL._rule_templates(full) == [("ours", "{a}"), ("criterion", "k"),
                                        ("explanation", "e"), ("cause.why", "w")]
    assert RL._rule_expressions(RULE) == [("reproduced", "a > 1"), ("partly", "a > 0")]
    assert RL._rule_templates(NA) == [("ours", "{a}"), ("criterion", "k")]


def test_load_rules_messages_of_bad_files(tmp_path):
    (tmp_path / "X.json").write_text("[1]")
    with pytest.raises(ClaimRuleError) as exc:
        load_rules("X", tmp_path)
    assert str(exc.value) == (f"{tmp_path / 'X.json'}: holds a JSON list, not an object; "
                              "not a reference file")
    (tmp_path / "X.json").write_text(json.dumps({"_claims": [1]}))
    with pytest.raises(ClaimRuleError) as exc:
        load_rules("X", tmp_path)
    assert str(exc.value) == (f"{tmp_path / 'X.json'}: _claims: expected an object of rules "
                              "by item, got a list")


def test_a_file_with_null_rules_does_not_stop_the_files_after_it(tmp_path):
    (tmp_path / "A.json").write_text(json.dumps({"_claims": None}))
    (tmp_path / "B.json").write_text(json.dumps({"_claims": {"B-1": RULE}}))
    assert list(load_rules(None, tmp_path)) == ["B-1"]
