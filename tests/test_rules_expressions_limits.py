"""The expression language's limits pinned at their exact edges (a value at a limit is
allowed, one past it refused), every refusal word for word, and the helpers' edge cases:
integer products and powers, repetition and joining of sequences, built values, sum over
lists, round's digits, format width/precision, rendered length, the messages' abbreviation
(repr cut at 80 characters) and the field splitter's brackets and quotes."""

from __future__ import annotations

import math

import pytest

from repro.expressions import (
    MAX_INT_BITS,
    MAX_LEN,
    ClaimRuleError,
    _short,
    check_spec,
    evaluate,
    render,
    template_fields,
    truth,
)


def _refusal(expr, names=None):
    with pytest.raises(ClaimRuleError) as e:
        evaluate(expr, names or {})
    return str(e.value)


def test_repeating_a_sequence_up_to_the_limit():
    assert evaluate("len('a' * n)", {"n": MAX_LEN}) == MAX_LEN
    assert evaluate("len([0] * n)", {"n": MAX_LEN}) == MAX_LEN
    assert _refusal("'a' * n", {"n": MAX_LEN + 1}) == (
        "\"'a' * n\": over the limits: repeating a sequence of 1 100001 times (limit 100000 "
        "elements)")
    # zero (or fewer) repetitions build nothing, however long the sequence
    assert evaluate("s * 0", {"s": "a" * (MAX_LEN + 1)}) == ""
    assert evaluate("s * -2", {"s": "a" * (MAX_LEN + 1)}) == ""


def test_integer_products_up_to_the_limit():
    # 2049 + 2048 bits: at the limit of the pre-check, and 2**4095 has 4096 bits
    assert evaluate("a * b", {"a": 2 ** 2048, "b": 2 ** 2047}) == 2 ** 4095
    assert _refusal("a * b", {"a": 3, "b": 2 ** 4096}) == (
        "'a * b': over the limits: an integer product of about 4099 bits (limit 4096)")
    assert _refusal("a * b", {"a": 2 ** 2048, "b": 2 ** 2048}) == (
        "'a * b': over the limits: an integer product of about 4098 bits (limit 4096)")


def test_integer_powers_up_to_the_limit():
    assert evaluate("2 ** 4095", {}) == 2 ** 4095  # 4096 bits: allowed
    assert evaluate("(-2) ** 4095", {}) == -(2 ** 4095)
    assert evaluate("1 ** n", {"n": 10 ** 30}) == 1 and evaluate("n ** 0", {"n": 2 ** 5000}) == 1
    # (bits(2) - 1) * 4096 = 4096 passes the pre-check; the result has 4097 bits
    assert _refusal("2 ** 4096") == (
        "'2 ** 4096': over the limits: an integer of 4097 bits (limit 4096)")
    assert _refusal("2 ** b", {"b": 5000}) == (
        "'2 ** b': over the limits: 2 ** 5000: an integer of more than 4096 bits")
    assert _refusal("(-2) ** b", {"b": 5000}) == (
        "'(-2) ** b': over the limits: -2 ** 5000: an integer of more than 4096 bits")
    assert _refusal("a ** 1", {"a": 2 ** 5000}) == (
        "'a ** 1': over the limits: 14124670321394260... ** 1: an integer of more than 4096 "
        "bits")
    assert _refusal("3 ** b", {"b": 10 ** 25}) == (
        "'3 ** b': over the limits: 3 ** 10000000000000000...: an integer of more than 4096 "
        "bits")


def test_joining_sequences_up_to_the_limit():
    half = {"a": "a" * (MAX_LEN // 2), "b": "b" * (MAX_LEN // 2)}
    assert evaluate("len(a + b)", half) == MAX_LEN
    assert _refusal("a + b", {"a": "a" * 60000, "b": "b" * 60000}) == (
        "'a + b': over the limits: joining sequences of 120000 elements (limit 100000)")


def test_string_formatting_with_percent_is_refused():
    assert _refusal("'%d' % 3") == (
        "\"'%d' % 3\": TypeError: '%' formatting of a string is not an expression; use a "
        "template field {x:format}")
    assert evaluate("7 % 3", {}) == 1


def test_float_overflow_of_finite_operands_only():
    assert evaluate("float('inf') + 1", {}) == math.inf  # not an overflow: inf was an operand
    assert _refusal("a * 1e300", {"a": 10 ** 40}) == (
        "'a * 1e300': OverflowError: 100000000000000000000000000... * 1e+300 overflows to inf")
    assert _refusal("1e300 * a", {"a": 10 ** 40}) == (
        "'1e300 * a': OverflowError: 1e+300 * 100000000000000000000000000... overflows to inf")


def test_built_values():
    assert _refusal("[s, s]", {"s": "a" * 60000}) == (
        "'[s, s]': over the limits: a value of more than 100000 elements or characters")
    assert _refusal("[d]", {"d": {"k": "a" * 200000}}) == (
        "'[d]': over the limits: a value of more than 100000 elements or characters")
    assert _refusal("max(xs)", {"xs": [{1}, {1}]}) == (
        "'max(xs)': over the limits: a set, which no expression may build")
    assert _refusal("(-8) ** 0.5") == (
        "'(-8) ** 0.5': over the limits: a complex number (a negative number to a fractional "
        "power?)")
    assert evaluate("max([None])", {}) is None and evaluate("max([True])", {}) is True
    assert evaluate("len(s + '')", {"s": "a" * MAX_LEN}) == MAX_LEN


def test_reading_a_non_finite_result_is_refused_naming_it():
    assert _refusal("x + 1", {"x": math.nan}) == (
        "'x + 1': the recorded result x is nan (a value that is not finite is never a verdict)")
    assert _refusal("x[0]", {"x": [1.0, math.inf]}) == (
        "'x[0]': the recorded result x[1] is nan or infinite (a value that is not finite is "
        "never a verdict)")


def test_errors_are_one_line_with_the_exceptions_words():
    assert _refusal("1 / 0") == "'1 / 0': ZeroDivisionError: division by zero"


def test_round_digits():
    assert evaluate("round(x, 100)", {"x": 1.25}) == 1.25
    assert evaluate("round(x, -100)", {"x": 1.25}) == 0.0
    assert _refusal("round(x, 101)", {"x": 1.25}) == (
        "'round(x, 101)': over the limits: round(x, n) needs a whole n with |n| <= 100, got "
        "101")
    assert _refusal("round(x, 1.5)", {"x": 1.25}) == (
        "'round(x, 1.5)': over the limits: round(x, n) needs a whole n with |n| <= 100, got "
        "1.5")


def test_sum_of_numbers_and_of_lists():
    assert evaluate("sum([1, 2], 10)", {}) == 13
    assert evaluate("sum([[1], [2]])", {}) == [1, 2]
    assert evaluate("sum([[1]], [0])", {}) == [0, 1]
    assert evaluate("sum([], [5])", {}) == [5]
    assert _refusal("sum([[1]], 5)") == (
        "'sum([[1]], 5)': TypeError: sum of lists needs a list start")
    assert _refusal("sum([[1], 2], [])") == (
        "'sum([[1], 2], [])': TypeError: sum(lists, []) over something that is not a list")
    half = [0] * (MAX_LEN // 2)
    assert evaluate("len(sum(xs, []))", {"xs": [half, half]}) == MAX_LEN
    assert _refusal("sum(xs, [])", {"xs": [[0] * 60000, [0] * 60000]}) == (
        "'sum(xs, [])': over the limits: sum would build a list of 120000 elements (limit "
        "100000)")


def test_format_width_and_precision_up_to_the_limit():
    assert len(render("{x:200}", {"x": 1})) == 200
    assert render("{x:.50f}", {"x": 0.5}) == "0." + "5" + "0" * 49
    with pytest.raises(ClaimRuleError) as e:
        check_spec("{")
    assert str(e.value) == ("format spec '{' is not of the form "
                            "[[fill]align][sign][#][0][width][,][.precision][type]")


def test_a_computed_non_finite_field_is_not_rendered():
    with pytest.raises(ClaimRuleError) as e:
        render("{float('nan')}", {})
    assert str(e.value) == ("template \"{float('nan')}\": \"float('nan')\" is nan: a value that "
                            "is not finite is not rendered")
    with pytest.raises(ClaimRuleError) as e:
        render("{[1.0, float('inf')]}", {})
    assert str(e.value) == ("template \"{[1.0, float('inf')]}\": \"[1.0, float('inf')]\" is not "
                            "finite at [1]: a value that is not finite is not rendered")


def test_render_messages_abbreviate_a_long_template_at_60_characters():
    long = "x" * 70 + " {x:d}"
    with pytest.raises(ClaimRuleError) as e:
        render(long, {"x": 1.5})
    assert str(e.value) == (f"template {repr(long)[:57]}...: cannot format 'x' = 1.5 with "
                            "'d': Unknown format code 'd' for object of type 'float'")
    with pytest.raises(ClaimRuleError) as e:
        render("y" * 70 + "{s}{s}", {"s": "a" * 60000})
    assert str(e.value) == f"template '{'y' * 56}...: renders more than 100000 characters"
    with pytest.raises(ClaimRuleError) as e:
        render("z" * 70 + "{float('nan')}", {})
    assert str(e.value) == (f"template \"{'z' * 56}...: \"float('nan')\" is nan: a value that "
                            "is not finite is not rendered")


def test_rendered_text_up_to_the_limit():
    assert len(render("{s}", {"s": "a" * MAX_LEN})) == MAX_LEN
    assert len(render("{s}" + "", {"s": "a" * (MAX_LEN - 1)})) == MAX_LEN - 1


def test_template_fields_refuses_what_is_not_text():
    with pytest.raises(ClaimRuleError) as e:
        template_fields(5)
    assert str(e.value) == "expected a template (text), got 5"


def test_truth_of_a_computed_nan_is_refused():
    with pytest.raises(ClaimRuleError) as e:
        truth("float('nan')", {})
    assert str(e.value) == "\"float('nan')\": is nan, not true or false"
    assert truth("x > 1", {"x": 2.0}) is True


def test_messages_cut_the_expression_at_80_characters():
    fits = "x + " + "1 + " * 18 + "11"  # 78 characters: a repr of 80, kept whole
    assert len(repr(fits)) == 80
    assert _refusal(fits) == f"{fits!r}: no recorded result named 'x'"
    over = fits + "1"  # a repr of 81: cut to 77 and '...'
    assert _refusal(over) == f"{repr(over)[:77]}...: no recorded result named 'x'"


def test_short():
    class Bad:
        def __repr__(self):
            raise RuntimeError("no repr")

    Bad.__name__ = "int"  # reprlib's repr_int calls repr() without catching its error
    assert _short(Bad()) == "<int>"
    assert _short("a" * 100, 10) == "'aaaaaa..."
    assert _short("a" * 8, 10) == "'aaaaaaaa'"
    assert _short("a" * 9, 10) == "'aaaaaa..."
    assert _short(list(range(3))) == "[0, 1, 2]"


def test_fields_split_at_the_colon_outside_brackets_and_quotes_also_after_an_x():
    assert render("{X:.1f}", {"X": 1.25}) == "1.2"
    assert render("{XX[0]:.1f}", {"XX": [0.25]}) == "0.2"
    assert MAX_INT_BITS == 4096


def test_split_field_and_check_spec_uncached():
    """template_fields caches its parse, so its helpers are also pinned directly."""
    from repro.expressions import _split_field

    assert _split_field("X:.1f") == ("X", ".1f")
    assert _split_field("XX[0]:>8") == ("XX[0]", ">8")
    assert _split_field("f(X, 'a:b'):d") == ("f(X, 'a:b')", "d")
    assert _split_field("d['X'] if X else Y:.2f") == ("d['X'] if X else Y", ".2f")
    assert _split_field("X") == ("X", "")
    check_spec("200")
    check_spec(".50f")
    for spec, message in (("201", "format spec '201': width 201 is over the limit 200"),
                          (".51f", "format spec '.51f': precision 51 is over the limit 50")):
        with pytest.raises(ClaimRuleError) as e:
            check_spec(spec)
        assert str(e.value) == message


def test_compile_expression_refuses_what_is_not_text():
    from repro.expressions import compile_expression

    with pytest.raises(ClaimRuleError) as e:
        compile_expression(5)
    assert str(e.value) == "expected an expression (text), got 5"
