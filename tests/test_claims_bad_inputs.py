"""The claims engine under hostile input: rule expressions and templates with resource limits,
every file it reads through one loader, non-finite results and items ruled twice.

Every bad input must give one line (a ClaimRuleError, ReferenceFileError or ReadmeError naming
the file, the item or the rule field) within a time bound, never a traceback, a hang, a
MemoryError or a verdict."""

import json
import os

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from repro import readme, rules
from repro.claims import ClaimRuleError, load_claims, read_results, render_row, verify_table
from repro.reference import ReferenceFileError, load_references, record
from repro.rules import evaluate, load_rules, render


@pytest.fixture(autouse=True)
def _bounded(no_hang):
    """Every test here fails instead of hanging (a FIFO that blocks, a count without end)."""
    with no_hang(60):  # far beyond any evaluation (milliseconds): only a hang
        yield


def one_line(call, exc=ClaimRuleError, match=None):
    with pytest.raises(exc, match=match) as info:
        call()
    msg = str(info.value)
    assert msg.strip() and "\n" not in msg, f"not one line: {msg!r}"
    assert len(msg) < 1000, f"a message of {len(msg)} characters"
    return msg


NAMES = {"a": 2, "x": 0.5, "n": 10 ** 6, "big": 10 ** 300, "xs": [1.0, 2.0, 3.0], "s": "ab",
         "d": {"k": 5}, "bad_nan": float("nan"), "bad_inf": float("inf"),
         "bad_list": [1.0, float("nan")], "bad_dict": {"v": float("-inf")}}


# ------------------------------------------------------------------ expressions with limits
@pytest.mark.parametrize("expr, match", [
    ("10 ** 10 ** 10", "limits"), ("2 ** 100000", "limits"), ("(-3) ** 99999", "limits"),
    ("9 ** 9 ** 9", "limits"), ("big * big * big * big * big", "limits"),
    ("'a' * 10 ** 9", "repeating"), ("[0] * 10 ** 8", "repeating"), ("s * n", "repeating"),
    ("n * [s]", "repeating"), ("[[0] * 1000] * 1000", "limits"),
    ("sum([[0] * 1000] * 1000, [])", "limits"), ("int('9' * 3000)", "limits"),
    ("round(5, -10 ** 9)", "round"), ("round(x, 10 ** 9)", "round"),
    ("'%999999999d' % 1", "formatting"), ("1e308 * 10", "overflows"),
    ("2.0 ** 10000", "OverflowError"), ("float(10 ** 400)", "OverflowError"),
    ("10 ** 400 / 3", "OverflowError"), ("round(float('inf'))", "OverflowError"),
    ("(-8) ** 0.5", "complex"), ("1j", "constant"), ("b'x'", "constant"), ("...", "constant"),
    ("(" * 300 + "1" + ")" * 300, "parse"), ("-" * 3000 + "1", "parse|nested"),
    ("not " * 1000 + "a", "characters|parse|nested"), ("+".join(["1"] * 600), "nodes|nested"),
    ("a" * 5000, "characters"), ("-(" * 60 + "1" + ")" * 60, "nested"),
    ("1 / 0", "ZeroDivisionError"), ("xs[10]", "IndexError"), ("d['q']", "KeyError"),
    ("median([])", "StatisticsError"), ("mean([])", "ZeroDivisionError"),
    ("min()", "TypeError"), ("int('x')", "ValueError"), ("'a' < 1", "TypeError"),
    ("xs[0:2]", "outside"), ("a.real", "outside"), ("[v for v in xs]", "outside"),
    ("lambda: 1", "outside"), ("f'{a}'", "outside"), ("(y := 1)", "outside"),
    ("{1: 2}", "outside"), ("{1, 2}", "outside"), ("max(*xs)", "outside"),
    ("max(xs, key=abs)", "keyword"), ("open('f')", "outside"), ("__import__('os')", "outside"),
    ("a is None", "outside"), ("nope + 1", "no recorded result named 'nope'"),
    ("bad_nan > 0", "bad_nan is nan"), ("bad_inf > 0", "bad_inf is inf"),
    ("len(bad_list)", r"bad_list\[1\]"), ("bad_dict['v'] < 0", r"bad_dict\['v'\]"),
    ("str(10 ** 1000 * 10 ** 300)", "limits"),
])
def test_bad_expression_is_one_line(expr, match):
    one_line(lambda: evaluate(expr, NAMES), match=match)


def test_limits_leave_ordinary_expressions_alone():
    assert evaluate("2 ** 10 + len(s * 3) + sum([[1], [2]], [])[1]", NAMES) == 1024 + 6 + 2
    assert evaluate("round(x * 100, 1) == 50.0 and 10 ** 300 == big", NAMES)
    assert evaluate("(-2) ** 3 + 0.5 ** 2000", NAMES) == -8.0
    assert render("{n:,} {x:>8.3f} {xs}", NAMES) == "1,000,000    0.500 [1.0, 2.0, 3.0]"


# a grammar of expressions: any of them evaluates or fails in one line, within the time bound
_LEAF = st.one_of(st.sampled_from(["a", "x", "n", "big", "xs", "s", "d", "True", "None", "''"]),
                  st.integers(-10 ** 6, 10 ** 6).map(str), st.sampled_from(
                      ["10 ** 300", "1e308", "0.0", "-1", "2", "999999999", "'abc'", "[]"]),
                  st.floats(allow_nan=False, allow_infinity=False).map(repr))
_BIN = st.sampled_from(["+", "-", "*", "/", "//", "%", "**", "<", "==", "in", "and", "or"])


def _expr():
    return st.recursive(_LEAF, lambda e: st.one_of(
        st.tuples(e, _BIN, e).map(lambda t: f"({t[0]} {t[1]} {t[2]})"),
        st.tuples(st.sampled_from(["-", "not "]), e).map(lambda t: f"({t[0]}{t[1]})"),
        st.tuples(st.sampled_from(sorted(rules.FUNCTIONS)), st.lists(e, max_size=3)).map(
            lambda t: f"{t[0]}({', '.join(t[1])})"),
        st.lists(e, max_size=3).map(lambda xs: f"[{', '.join(xs)}]"),
        st.tuples(e, e).map(lambda t: f"{t[0]}[{t[1]}]"),
        st.tuples(e, e, e).map(lambda t: f"({t[0]} if {t[1]} else {t[2]})"),
    ), max_leaves=12)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_expr())
def test_any_expression_in_the_grammar_evaluates_or_fails_in_one_line(expr):
    try:
        v = evaluate(expr, NAMES)
    except ClaimRuleError as exc:
        assert "\n" not in str(exc) and len(str(exc)) < 1000
        return
    if isinstance(v, int) and not isinstance(v, bool):
        assert v.bit_length() <= rules.MAX_INT_BITS
    if isinstance(v, str | list):
        assert len(v) <= rules.MAX_LEN


_SPEC = st.one_of(st.just(""), st.sampled_from([".2f", ".0%", ",", ">10", "d", "x", "c", "e",
                                                "{w}", "!r", ".1000000f", ">1000000000",
                                                "=+#012,.3g", "z.2f", "\n"]),
                  st.text(alphabet="<>^=+- #0123456789.,_%bcdeEfFgGnosxXz", max_size=12))


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.one_of(st.text(alphabet="ab {}:", max_size=6),
                          st.tuples(_expr(), _SPEC).map(
                              lambda t: "{" + t[0] + (":" + t[1] if t[1] else "") + "}")),
                max_size=4))
def test_any_template_renders_or_fails_in_one_line(parts):
    template = "".join(parts)
    try:
        out = render(template, NAMES)
    except ClaimRuleError as exc:
        assert "\n" not in str(exc) and len(str(exc)) < 1000
        return
    assert len(out) <= rules.MAX_LEN


@pytest.mark.parametrize("template, match", [
    ("{x:>1000000000}", "width"), ("{x:.1000000f}", "precision"), ("{x:{a}}", "format spec"),
    ("{x!r}", "parse"), ("{'a' * 10 ** 6}", "repeating"), ("{bad_nan:.2%}", "bad_nan is nan"),
    ("{x / 0.0 if False else 1e308 * 10:.0f}", "overflows"), ("{10 ** 1000:c}", "format"),
    ("{x" * 3, "unclosed"), ("x}", "single"), ("{}", "parse"), ("a" * 30000, "characters"),
    ("{a}" * 300, "fields"), ("{float('nan'):.1f}", "not finite"),
    ("{s * 40000}{s * 40000}", "more than"),
])
def test_bad_template_is_one_line(template, match):
    one_line(lambda: render(template, NAMES), match=match)


# ------------------------------------------------------------------ rules naming item and field
RULE = {"claim": "c", "paper": "82%", "kind": "result", "criterion": "crit",
        "reproduced": "acc > 0.8", "partly": "acc > 0.5", "ours": "{acc:.0%}"}
RULE_JSON = json.dumps(RULE)


def _files(tmp_path, values, rule=RULE, item="X-C1", raw=None):
    ref, res = tmp_path / "ref", tmp_path / "results"
    ref.mkdir(exist_ok=True)
    (ref / "X.json").write_text(json.dumps({"_claims": {item: rule}}))
    if raw is not None:
        res.mkdir(exist_ok=True)
        (res / f"{item}.json").write_text(raw)
    else:
        record(item, values, directory=res, reference_dir=ref)
    return ref, res


@pytest.mark.parametrize("field, value, match", [
    ("reproduced", "(acc * 10) ** 10 ** 10 > 1", "rule field 'reproduced'.*OverflowError"),
    ("reproduced", "len('x' * 10 ** 10) > 0", "rule field 'reproduced'.*repeating"),
    ("ours", "{acc * 1e308 * 10:.0f}", "rule field 'ours'.*overflows"),
    ("ours", "{acc:>99999999}", "X.json: _claims.X-C1.ours"),
    ("reproduced", "-(" * 50 + "acc" + ")" * 50, "X.json: _claims.X-C1.reproduced"),
    ("criterion", "{acc:.0%", "X.json: _claims.X-C1.criterion"),
    ("reproduced", "acc.real", "X.json: _claims.X-C1.reproduced"),
])
def test_rule_failures_name_the_item_and_the_field(tmp_path, field, value, match):
    rule = {**RULE, field: value}
    ref = tmp_path / "ref"
    ref.mkdir()
    (ref / "X.json").write_text(json.dumps({"_claims": {"X-C1": rule}}))
    res = tmp_path / "results"
    res.mkdir()
    (res / "X-C1.json").write_text(json.dumps({"acc": 0.9}))

    def go():
        render_row("X-C1", load_rules("X", ref)["X-C1"], [res])

    msg = one_line(go, match=match)
    assert "X-C1" in msg


def test_a_nan_result_is_an_error_naming_the_key_never_a_verdict(tmp_path):
    ref, res = _files(tmp_path, None, raw='{"acc": NaN, "unread": Infinity}')
    msg = one_line(lambda: render_row("X-C1", load_rules("X", ref)["X-C1"], [res]),
                   match="the recorded result acc is nan")
    assert msg.startswith("X-C1: rule field 'reproduced'")
    # a NaN in a key that no expression reads does not block the row (only what is read)
    (res / "X-C1.json").write_text('{"acc": 0.9, "unread": NaN}')
    assert render_row("X-C1", load_rules("X", ref)["X-C1"], [res])["verdict"] == "reproduced"


def test_an_infinite_value_inside_a_list_names_its_place(tmp_path):
    rule = {**RULE, "reproduced": "median(errs) < 1", "partly": "True", "ours": "{len(errs)}"}
    ref, res = _files(tmp_path, None, rule, raw='{"errs": [0.1, 0.2, 1e999]}')
    one_line(lambda: render_row("X-C1", load_rules("X", ref)["X-C1"], [res]),
             match=r"errs\[2\] is nan or infinite")


# ------------------------------------------------------------------ files: one loader
def _fifo(path):
    os.mkfifo(path)
    return path


@pytest.mark.parametrize("kind, make, match", [
    ("truncated", lambda p: p.write_text('{"acc": 0.9, "n": '), "truncated"),
    ("list", lambda p: p.write_text("[0.9]"), "JSON list, not an object"),
    ("number", lambda p: p.write_text("0.9"), "JSON float, not an object"),
    ("string", lambda p: p.write_text('"acc"'), "JSON str, not an object"),
    ("directory", lambda p: p.mkdir(), "is a directory"),
    ("not utf-8", lambda p: p.write_bytes(b'{"acc": "\xff\xfe"}'), r"not UTF-8 text \(byte 9\)"),
    ("empty", lambda p: p.write_text(""), "empty"),
    ("garbage", lambda p: p.write_text('{"acc": 0.9,, }'), "not valid JSON at line 1"),
    ("twice", lambda p: p.write_text('{"acc": 0.1, "acc": 0.9}'), "'acc' given twice"),
    ("huge int", lambda p: p.write_text('{"acc": ' + "9" * 5000 + "}"), "results file"),
    ("deep", lambda p: p.write_text("[" * 100000 + "]" * 100000), "results file"),
    ("fifo", _fifo, "not a regular file"),
    ("device", lambda p: p.symlink_to("/dev/zero"), "not a regular file"),
    ("dangling", lambda p: p.symlink_to(p.parent / "nowhere.json"), "no recorded results"),
])
def test_a_broken_results_file_is_one_line_naming_it(tmp_path, kind, make, match):
    ref, res = _files(tmp_path, {"acc": 0.9})
    target = res / "X-C1.json"
    target.unlink()
    make(target)
    msg = one_line(lambda: read_results(["X-C1"], [res]), match=match)
    assert str(target) in msg and msg.startswith("X-C1: ")
    problems = verify_table(tmp_path / "none.csv", [res], ref)  # the check lists it, no raise
    assert problems and all("\n" not in p for p in problems)


@pytest.mark.parametrize("kind, text, match", [
    ("truncated", '{"_claims": {"X-C1": {"claim": ', "truncated"),
    ("not an object", '[{"_claims": {}}]', "not an object"),
    ("not utf-8", b'{"_about": "\xc3\x28"}', "not UTF-8"),
    ("ruled twice in a file", f'{{"_claims": {{"X-C1": {RULE_JSON}, "X-C1": {RULE_JSON}}}}}',
     "'X-C1' given twice"),
    ("another paper's item", f'{{"_claims": {{"Y-C1": {RULE_JSON}}}}}', "paper 'X'"),
    ("claims not an object", '{"_claims": [1]}', "_claims: expected an object"),
    ("nan entry", '{"X-C1/acc": {"expected": NaN, "abs_tol": 0.1}}', "NaN"),
    ("infinite entry", '{"X-C1/acc": {"expected": 1e999, "abs_tol": 0.1}}', "finite"),
    ("huge entry", '{"X-C1/acc": {"min": ' + "9" * 400 + "}}", "finite"),
    ("bad spread", '{"X-C1/acc": {"expected": 1, "abs_tol": 0.1, "spread": {"n": "x"}}}',
     "spread"),
])
def test_a_broken_reference_file_is_one_line_naming_it(tmp_path, kind, text, match):
    ref = tmp_path / "ref"
    ref.mkdir()
    path = ref / "X.json"
    (path.write_bytes if isinstance(text, bytes) else path.write_text)(text)

    def both():
        load_references(ref)
        load_rules(None, ref)

    msg = one_line(both, (ReferenceFileError, ClaimRuleError), match=match)
    assert "X.json" in msg


def test_an_item_ruled_in_two_reference_files_is_an_error(tmp_path):
    ref = tmp_path / "ref"
    ref.mkdir()
    (ref / "X.json").write_text(json.dumps({"_claims": {"X-C1": RULE}}))
    (ref / "Y.json").write_text(json.dumps({"_claims": {"X-C1": {**RULE, "paper": "90%"}}}))
    msg = one_line(lambda: load_rules(None, ref), match="X-C1")
    assert "Y.json" in msg


def test_a_reference_directory_named_like_a_file_is_one_line(tmp_path):
    ref = tmp_path / "ref"
    (ref / "X.json").mkdir(parents=True)
    one_line(lambda: load_rules(None, ref), match="is a directory")
    one_line(lambda: load_references(ref), ReferenceFileError, match="is a directory")


@pytest.mark.parametrize("kind, text, match", [
    ("unterminated quote", 'item,claim\n"X-C1,a\n', "malformed CSV|fields"),
    ("ragged", None, "row 2 has 3 fields"),
    ("missing columns", "item,claim\nX-C1,a\n", "missing columns"),
    ("not utf-8", b"item,claim\n\xff\n", "not UTF-8"),
    ("binary", b"\x00\x01\x02" * 10, "malformed CSV|missing columns"),
    ("bad verdict", None, "verdict 'maybe'"),
    ("empty", "", "empty"),
])
def test_a_broken_claims_table_is_one_line_naming_it(tmp_path, kind, text, match):
    from repro.claims import CLAIM_COLUMNS

    path = tmp_path / "claims.csv"
    head = ",".join(CLAIM_COLUMNS) + "\n"
    if kind == "ragged":
        text = head + "X-C1,a,b\n"
    elif kind == "bad verdict":
        text = head + "X-C1,a,b,c,d,maybe,,,e\n"
    (path.write_bytes if isinstance(text, bytes) else path.write_text)(text)
    msg = one_line(lambda: load_claims(path), ReferenceFileError, match=match)
    assert str(path) in msg
    one_line(lambda: verify_table(path, [tmp_path], tmp_path), ReferenceFileError)


def test_a_claims_table_that_is_a_directory_or_a_fifo_is_one_line(tmp_path):
    (tmp_path / "d.csv").mkdir()
    one_line(lambda: load_claims(tmp_path / "d.csv"), ReferenceFileError, "is a directory")
    _fifo(tmp_path / "f.csv")
    one_line(lambda: load_claims(tmp_path / "f.csv"), ReferenceFileError, "not a regular")


# ------------------------------------------------------------------ README markers
S = {n: readme.markers(n) for n in readme.SECTIONS}


def _readme(order):
    return "\n".join(["# title", *order, "tail"]) + "\n"


@pytest.mark.parametrize("kind, order, match", [
    ("swapped", [S["notebooks"][1], S["notebooks"][0], *S["gallery"], *S["claims"]],
     "swapped"),
    ("overlapping", [S["notebooks"][0], S["gallery"][0], S["notebooks"][1], S["gallery"][1],
                     *S["claims"]], "starts inside"),
    ("nested", [S["notebooks"][0], *S["gallery"], S["notebooks"][1], *S["claims"]],
     "starts inside"),
    ("missing", [*S["notebooks"], *S["gallery"]], "claims"),
    ("doubled", [*S["notebooks"], *S["gallery"], *S["claims"], *S["claims"]], "found 2"),
])
def test_broken_readme_markers_are_one_line(kind, order, match):
    one_line(lambda: readme.render_readme(_readme(order)), readme.ReadmeError, match=match)


def test_a_readme_that_is_not_text_is_one_line(tmp_path):
    p = tmp_path / "README.md"
    p.write_bytes(b"# \xff\xfe\n")
    one_line(lambda: readme.write_readme(p), readme.ReadmeError, match="not UTF-8")
    p.unlink()
    p.mkdir()
    one_line(lambda: readme.write_readme(p), readme.ReadmeError, match="is a directory")
