"""The tolerance machinery pinned branch by branch: ``check``, ``check_spread``,
``spread_tolerance`` and the reference files, recorded results and their rounding.

Every comparison is tested at its boundary (the value that must still pass and the nearest
one that must fail), so inverting a branch or weakening ``>`` to ``>=`` (or ``and`` to ``or``)
fails a test; the bootstrap and the rounding of tolerances are compared with a literal
re-implementation, over hypothesis-drawn values.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from repro import reference as R
from repro.reference import (
    RULE_KEY,
    SPREAD_K,
    ReferenceCheckError,
    ReferenceFileError,
    check,
    check_spread,
    load_references,
    record,
    record_control,
    result_path,
    spread_tolerance,
)

TOL = {"X-1/a": {"expected": 1.0, "abs_tol": 0.5, "what": "a rate"},
       "X-1/b": {"expected": -2.0, "abs_tol": 0.0},
       "X-1/lo": {"min": 0.25},
       "X-1/hi": {"max": 0.75},
       "X-1/both": {"min": 0.25, "max": 0.75}}


# --------------------------------------------------------------------------- check

@pytest.mark.parametrize("x", [0.5, 0.75, 1.0, 1.25, 1.5])
def test_check_passes_up_to_and_including_the_tolerance(x):
    out = check("X-1/a", x, references=TOL)
    assert out == x and type(out) is float


@pytest.mark.parametrize("x", [0.4999999, 1.5000001, -1.0, 3.0])
def test_check_fails_just_outside_the_tolerance_on_either_side(x):
    with pytest.raises(ReferenceCheckError) as exc:
        check("X-1/a", x, references=TOL)
    msg = str(exc.value)
    assert msg == f"X-1/a (a rate): expected 1 ± 0.5, measured {x:.6g}"


def test_a_zero_tolerance_accepts_the_value_only():
    assert check("X-1/b", -2.0, references=TOL) == -2.0
    assert check("X-1/b", np.float32(-2.0), references=TOL) == -2.0
    for x in (-2.0000001, -1.9999999):
        with pytest.raises(ReferenceCheckError, match=r"^X-1/b: expected -2 ± 0, measured"):
            check("X-1/b", x, references=TOL)


@pytest.mark.parametrize("key, ok, bad", [
    ("X-1/lo", [0.25, 1e300, 0.3], [0.2499999, -1.0]),
    ("X-1/hi", [0.75, -1e300, 0.0], [0.7500001, 2.0]),
    ("X-1/both", [0.25, 0.5, 0.75], [0.2499999, 0.7500001]),
])
def test_a_range_is_inclusive_and_open_where_no_bound_is_given(key, ok, bad):
    for x in ok:
        assert check(key, x, references=TOL) == x
    for x in bad:
        with pytest.raises(ReferenceCheckError, match=r"expected within \["):
            check(key, x, references=TOL)


def test_range_messages_name_both_bounds_with_infinities():
    with pytest.raises(ReferenceCheckError) as exc:
        check("X-1/lo", 0.1, references=TOL)
    assert str(exc.value) == "X-1/lo: expected within [0.25, inf], measured 0.1"
    with pytest.raises(ReferenceCheckError) as exc:
        check("X-1/hi", 0.9, references=TOL)
    assert str(exc.value) == "X-1/hi: expected within [-inf, 0.75], measured 0.9"


@pytest.mark.parametrize("x", [float("nan"), float("inf"), -float("inf"), np.nan])
def test_non_finite_measurements_fail_whatever_the_entry(x):
    for key in TOL:
        with pytest.raises(ReferenceCheckError, match=r"measured value is (nan|inf|-inf)$"):
            check(key, x, references=TOL)


@pytest.mark.parametrize("x", [None, "abc", [1.0], {"a": 1}, object()])
def test_a_measurement_that_is_not_a_number_is_one_check_error(x):
    with pytest.raises(ReferenceCheckError, match=r"^X-1/a \(a rate\): measured value .* is "
                                                  "not a number$") as exc:
        check("X-1/a", x, references=TOL)
    assert exc.value.__suppress_context__


def test_numeric_text_and_numpy_scalars_are_numbers():
    assert check("X-1/a", "1.25", references=TOL) == 1.25
    assert check("X-1/a", np.int64(1), references=TOL) == 1.0
    assert check("X-1/a", True, references=TOL) == 1.0


def test_an_unknown_key_lists_the_known_ones():
    with pytest.raises(KeyError) as exc:
        check("X-9/z", 1.0, references=TOL)
    assert "'X-9/z'" in str(exc.value) and "X-1/a, X-1/b, X-1/both" in str(exc.value)
    with pytest.raises(KeyError, match=r"known: none"):
        check("X-9/z", 1.0, references={})


def test_without_references_the_shipped_files_are_read():
    refs = load_references()
    key, e = next((k, e) for k, e in sorted(refs.items()) if "expected" in e)
    assert check(key, e["expected"]) == e["expected"]
    with pytest.raises(ReferenceCheckError, match=key):
        check(key, e["expected"] + e["abs_tol"] + 1.0)


@settings(max_examples=200, deadline=None)
@given(expected=st.floats(-1e6, 1e6), tol=st.floats(0, 1e3), x=st.floats(-2e6, 2e6))
def test_check_accepts_exactly_the_values_within_the_tolerance(expected, tol, x):
    refs = {"X-1/v": {"expected": expected, "abs_tol": tol}}
    inside = abs(x - expected) <= tol
    if inside:
        assert check("X-1/v", x, references=refs) == x
    else:
        with pytest.raises(ReferenceCheckError):
            check("X-1/v", x, references=refs)


@settings(max_examples=200, deadline=None)
@given(lo=st.floats(-1e3, 1e3) | st.none(), hi=st.floats(-1e3, 1e3) | st.none(),
       x=st.floats(-2e3, 2e3))
def test_check_accepts_exactly_the_values_in_the_range(lo, hi, x):
    e = {k: v for k, v in (("min", lo), ("max", hi)) if v is not None}
    if not e:
        e = {"min": -1e9}
    refs = {"X-1/v": e}
    inside = e.get("min", -math.inf) <= x <= e.get("max", math.inf)
    if inside:
        assert check("X-1/v", x, references=refs) == x
    else:
        with pytest.raises(ReferenceCheckError):
            check("X-1/v", x, references=refs)


# --------------------------------------------------------------------------- reference files

def _write(tmp_path, name, data):
    (tmp_path / name).write_text(json.dumps(data) if not isinstance(data, str) else data)


@pytest.mark.parametrize("entry", [
    {"expected": 1.0, "abs_tol": 0.0}, {"expected": 1, "abs_tol": 2}, {"min": 0},
    {"max": -1.5}, {"min": 0, "max": 1, "what": "w", "paper": "p"},
    {"expected": 1.0, "abs_tol": 0.1,
     "spread": {"statistic": "mean", "n": 8, "se": 0.1, "k": 3.0, "resolution": 0.0}},
])
def test_valid_entries_load(tmp_path, entry):
    _write(tmp_path, "A.json", {"A-1/x": entry, "_claims": {"not": "an entry"}})
    assert load_references(tmp_path) == {"A-1/x": entry}


@pytest.mark.parametrize("entry, match", [
    ([1.0], "expected an object"),
    ("1.0", "expected an object"),
    ({}, "give either"),
    ({"expected": 1.0}, "give either"),
    ({"abs_tol": 1.0}, "give either"),
    ({"expected": 1.0, "abs_tol": 0.1, "min": 0}, "give either"),
    ({"expected": 1.0, "abs_tol": 0.1, "max": 2}, "give either"),
    ({"expected": True, "abs_tol": 0.1}, r"A-1/x\.expected: expected a finite number"),
    ({"expected": 1.0, "abs_tol": "0.1"}, r"A-1/x\.abs_tol: expected a finite number"),
    ({"min": False}, r"A-1/x\.min: expected a finite number"),
    ({"max": None}, r"A-1/x\.max: expected a finite number"),
    ({"expected": 1.0, "abs_tol": -1e-12}, r"A-1/x\.abs_tol: must be >= 0"),
])
def test_malformed_entries_are_refused_naming_the_key(tmp_path, entry, match):
    _write(tmp_path, "A.json", {"A-1/x": entry})
    with pytest.raises(ReferenceFileError, match=match) as exc:
        load_references(tmp_path)
    assert str(tmp_path / "A.json") in str(exc.value) and "A-1/x" in str(exc.value)


def test_reference_files_merge_refuse_duplicates_and_bad_top_levels(tmp_path):
    _write(tmp_path, "A.json", {"A-1/x": {"min": 0}})
    _write(tmp_path, "B.json", {"B-1/y": {"max": 1}})
    _write(tmp_path, "notes.txt", "not json")
    assert sorted(load_references(tmp_path)) == ["A-1/x", "B-1/y"]
    _write(tmp_path, "C.json", {"A-1/x": {"max": 3}})
    with pytest.raises(ReferenceFileError, match=r"C\.json: A-1/x: defined in two"):
        load_references(tmp_path)
    (tmp_path / "C.json").unlink()
    _write(tmp_path, "D.json", [1, 2])
    with pytest.raises(ReferenceFileError, match=r"D\.json: holds a JSON list, not an object; "
                                                    "not a reference file"):
        load_references(tmp_path)
    _write(tmp_path, "D.json", '{\n "A-2/x": {"min": 0},\n oops\n}')
    with pytest.raises(ReferenceFileError, match=r"D\.json: not valid JSON at line 3"):
        load_references(tmp_path)


def test_an_empty_directory_has_no_references(tmp_path):
    assert load_references(tmp_path) == {}


# --------------------------------------------------------------------------- recorded results

def test_round_keeps_types_and_recurses():
    v = {"f": 1 / 3, "i": 7, "b": True, "s": "x", "n": None, "np32": np.float32(0.1),
         "np64": np.float64(2 / 3), "npi": np.int64(5), "l": [1 / 7, (2 / 7, {"z": 3 / 7})]}
    out = R._round(v, 3)
    assert out == {"f": 0.333, "i": 7, "b": True, "s": "x", "n": None, "np32": 0.1,
                   "np64": 0.667, "npi": 5, "l": [0.143, [0.286, {"z": 0.429}]]}
    assert type(out["npi"]) is int and type(out["b"]) is bool and type(out["np32"]) is float
    assert R._round(1 / 3, 0) == 0.0 and R._round(2 / 3, 1) == 0.7


def test_result_path_replaces_slashes(tmp_path):
    assert result_path("M-F5/F6", tmp_path) == tmp_path / "M-F5_F6.json"
    assert result_path("X-1", str(tmp_path)) == tmp_path / "X-1.json"


def test_result_path_defaults_to_the_output_directory(tmp_path, monkeypatch):
    monkeypatch.setenv("REPRO_OUTPUT_DIR", str(tmp_path))
    assert result_path("X-1") == tmp_path / "results" / "X-1.json"


def _rules_dir(tmp_path, rules):
    ref = tmp_path / "ref"
    ref.mkdir(exist_ok=True)
    (ref / "X.json").write_text(json.dumps({"_claims": rules}))
    return ref


RULE = {"claim": "c", "paper": "p", "kind": "result", "criterion": "k", "ours": "{a}",
        "reproduced": "a > 1", "partly": "a > 0"}


def test_record_stamps_the_hashes_of_the_rules_that_read_the_item(tmp_path):
    from repro.rules import rule_hash

    other = {**RULE, "reads": ["X-1", "X-F5/F6"], "reproduced": "a > 2"}
    unrelated = {**RULE, "reads": ["X-9"]}
    ref = _rules_dir(tmp_path, {"X-1": RULE, "X-2": other, "X-3": unrelated})
    out = tmp_path / "res"
    record("X-1", {"a": 2.0}, directory=out, reference_dir=ref)
    got = json.loads((out / "X-1.json").read_text())
    assert got == {"a": 2.0, RULE_KEY: {"X-1": rule_hash(RULE), "X-2": rule_hash(other)}}
    record("X-F5_F6", {"b": 1}, directory=out, reference_dir=ref)  # "/" and "_" alike
    assert json.loads((out / "X-F5_F6.json").read_text())[RULE_KEY] == {"X-2": rule_hash(other)}
    record("X-9", {"c": 1}, directory=out, reference_dir=ref, stamp=False)
    assert json.loads((out / "X-9.json").read_text()) == {"c": 1}
    record("X-7", {"c": 1}, directory=out, reference_dir=ref)  # no rule reads it: no stamp
    assert json.loads((out / "X-7.json").read_text()) == {"c": 1}
    record("Y-1", {"c": 1}, directory=out, reference_dir=ref)  # no reference file for Y
    assert json.loads((out / "Y-1.json").read_text()) == {"c": 1}


def test_record_writes_rounded_sorted_indented_json_atomically(tmp_path):
    values = {"b": 1 / 3, "a": [np.float64(0.123456789)], "c": "t"}
    record("X-1", values, directory=tmp_path / "deep" / "er", digits=4, stamp=False)
    path = tmp_path / "deep" / "er" / "X-1.json"
    assert path.read_text() == '{\n "a": [\n  0.1235\n ],\n "b": 0.3333,\n "c": "t"\n}\n'
    assert values == {"b": 1 / 3, "a": [np.float64(0.123456789)], "c": "t"}  # not modified
    assert [p.name for p in path.parent.iterdir()] == ["X-1.json"]  # no temporary left
    record("X-1", {"b": 1.0}, directory=tmp_path / "deep" / "er", stamp=False)
    assert json.loads(path.read_text()) == {"b": 1.0}  # replaced, not merged


def test_record_refuses_the_reserved_key(tmp_path):
    with pytest.raises(ValueError, match=r"X-1: '_rules' is reserved"):
        record("X-1", {RULE_KEY: {}}, directory=tmp_path)
    assert not (tmp_path / "X-1.json").exists()


def test_record_defaults_to_six_digits(tmp_path):
    record("X-1", {"a": 0.1234567}, directory=tmp_path, stamp=False)
    assert json.loads((tmp_path / "X-1.json").read_text()) == {"a": 0.123457}


def test_record_control_writes_under_control_without_a_stamp(tmp_path):
    ref = _rules_dir(tmp_path, {"X-1": RULE})
    record_control("X-1", {"a": 1 / 3}, directory=tmp_path, digits=2)
    assert json.loads((tmp_path / "control" / "X-1.json").read_text()) == {"a": 0.33}
    assert not (tmp_path / "X-1.json").exists()
    record_control("X-1", {"a": 1 / 3}, directory=tmp_path)
    assert json.loads((tmp_path / "control" / "X-1.json").read_text()) == {"a": 0.333333}
    assert ref.exists()


def test_record_control_defaults_to_the_output_directory(tmp_path, monkeypatch):
    monkeypatch.setenv("REPRO_OUTPUT_DIR", str(tmp_path))
    record_control("X-1", {"a": 1})
    assert json.loads((tmp_path / "results" / "control" / "X-1.json").read_text()) == {"a": 1}


# --------------------------------------------------------------------------- spread tolerances

@pytest.mark.parametrize("x, want", [
    (0.0, 0.0), (-1.0, 0.0), (0.12, 0.12), (0.121, 0.13), (0.1201, 0.13), (0.125, 0.13),
    (1.0, 1.0), (1.01, 1.1), (9.91, 10.0), (99.0, 99.0), (99.1, 100.0), (1234.0, 1300.0),
    (0.001, 0.001), (0.00123, 0.0013), (3e-7, 3e-7), (1 / 8, 0.13), (0.3, 0.3), (0.7, 0.7),
])
def test_ceil2_by_hand(x, want):
    assert R._ceil2(x) == want


@settings(max_examples=300, deadline=None)
@given(x=st.floats(1e-9, 1e9))
def test_ceil2_rounds_up_to_two_significant_digits(x):
    got = R._ceil2(x)
    step = 10.0 ** (math.floor(math.log10(x)) - 1)  # the place of x's second digit
    assert float(f"{got:.2g}") == got  # two significant digits
    assert got >= x - 1e-9 * step  # never below x (up to the 1e-9 that ignores float noise)
    assert got - step < x  # the next smaller two-digit number is below x: the least one


def _se_literal(v, statistic, n_boot=2000, seed=0):
    v = np.asarray(v, float).ravel()
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, v.size, (n_boot, v.size))
    f = {"mean": np.mean, "median": np.median}[statistic]
    boots = np.array([f(v[row]) for row in idx])
    return float(np.std(boots, ddof=1)), float(f(v))


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(2, 30), stat=st.sampled_from(["mean", "median"]),
       resolution=st.sampled_from([0.0, 0.01, 0.5, 10.0]), boot_seed=st.integers(0, 3))
def test_spread_tolerance_equals_a_literal_bootstrap(seed, n, stat, resolution, boot_seed):
    v = np.random.default_rng(seed).normal(3.0, 2.0, n)
    e = spread_tolerance(v, stat, resolution=resolution, n_boot=300, seed=boot_seed)
    se, value = _se_literal(v, stat, 300, boot_seed)
    assert e["spread"] == {"statistic": stat, "n": n, "se": round(se, 6), "k": SPREAD_K,
                           "resolution": resolution}
    assert e["expected"] == round(value, 6)
    assert e["abs_tol"] == R._ceil2(max(SPREAD_K * se, resolution))
    assert set(e) == {"expected", "abs_tol", "spread"}


def test_spread_tolerance_defaults():
    v = np.arange(10.0) ** 1.5
    e = spread_tolerance(v)
    se, _ = _se_literal(v, "mean")
    assert e["spread"]["statistic"] == "mean" and e["spread"]["resolution"] == 0.0
    assert e["spread"]["se"] == round(se, 6)
    assert e["spread"]["se"] != spread_tolerance(v, seed=1)["spread"]["se"]
    assert e["spread"]["se"] != spread_tolerance(v, n_boot=50)["spread"]["se"]
    two_d = spread_tolerance(v.reshape(2, 5))  # units are raveled
    assert two_d == e


def test_spread_tolerance_resolution_is_a_floor_not_a_sum():
    v = np.random.default_rng(0).normal(0.0, 1.0, 20)
    base = spread_tolerance(v)
    assert base["abs_tol"] == R._ceil2(SPREAD_K * base["spread"]["se"])
    small = spread_tolerance(v, resolution=1e-3)
    assert small["abs_tol"] == base["abs_tol"]
    big = spread_tolerance(v, resolution=5.0)
    assert big["abs_tol"] == 5.0


@pytest.mark.parametrize("values, stat, match", [
    ([1.0], "mean", "at least 2 independent values.* got 1"),
    ([], "mean", "got 0"),
    ([1.0, float("nan")], "mean", "must be finite"),
    ([1.0, float("inf")], "median", "must be finite"),
    ([1.0, 2.0], "mode", "statistic must be one of"),
])
def test_spread_tolerance_refuses_bad_values(values, stat, match):
    with pytest.raises(ValueError, match=match):
        spread_tolerance(values, stat)


# --------------------------------------------------------------------------- check_spread

V = np.random.default_rng(7).normal(10.0, 1.0, 24)


def _entry(expected=None, abs_tol=None, se=None):
    """V's spread entry, with its expected value, tolerance or standard error replaced."""
    e = spread_tolerance(V)
    return {"X-1/s": {"expected": e["expected"] if expected is None else expected,
                      "abs_tol": e["abs_tol"] if abs_tol is None else abs_tol,
                      "spread": dict(e["spread"], se=e["spread"]["se"] if se is None else se)}}


@pytest.fixture(autouse=True)
def _unscaled(monkeypatch):
    monkeypatch.delenv("REPRO_SCALE", raising=False)


def test_check_spread_returns_the_statistic_of_the_same_values():
    refs = _entry()
    assert check_spread("X-1/s", V, references=refs) == pytest.approx(V.mean())
    assert check_spread("X-1/s", list(V), references=refs) == pytest.approx(V.mean())


def test_check_spread_value_boundary_is_the_stored_tolerance():
    stat = float(np.mean(V))
    for expected in (stat + 0.5, stat - 0.5):
        tol = abs(stat - expected)  # the distance as check computes it, to the last bit
        assert check_spread("X-1/s", V, references=_entry(expected, tol)) == stat
        with pytest.raises(ReferenceCheckError, match=r"^X-1/s: expected .* ± 0\.5, measured"):
            check_spread("X-1/s", V, references=_entry(expected, tol * (1 - 1e-9)))


def test_check_spread_uses_the_stored_statistic():
    e = spread_tolerance(V, "median")
    refs = {"X-1/s": e}
    assert check_spread("X-1/s", V, references=refs) == pytest.approx(np.median(V))
    skew = np.concatenate([V, [1e3]])  # one outlier moves the mean, not the median, much
    e2 = spread_tolerance(skew, "median")
    assert check_spread("X-1/s", skew, references={"X-1/s": e2}) == pytest.approx(
        np.median(skew))


def test_check_spread_se_bounds_are_inclusive_factors_of_two():
    se = spread_tolerance(V)["spread"]["se"]
    for se0 in (se / 2, se * 2, se):
        check_spread("X-1/s", V, references=_entry(se=se0))
    for se0 in (se / 2 * (1 - 1e-6), se * 2 * (1 + 1e-6), se * 10, se / 10):
        with pytest.raises(ReferenceCheckError, match=r"^X-1/s: spread over seeds changed: "
                                                      r"standard error .*, stored .* \(more "
                                                      r"than a factor of 2\)$"):
            check_spread("X-1/s", V, references=_entry(se=se0))


def test_check_spread_zero_spread_on_either_side():
    const = np.full(10, 2.0)
    e = spread_tolerance(const, resolution=0.1)
    assert e["spread"]["se"] == 0.0
    assert check_spread("X-1/c", const, references={"X-1/c": e}) == 2.0  # both 0: fine
    varied = const + np.linspace(-0.01, 0.01, 10)
    with pytest.raises(ReferenceCheckError, match="spread over seeds changed"):
        check_spread("X-1/c", varied, references={"X-1/c": e})  # stored 0, now > 0
    e_var = spread_tolerance(varied)
    e_var["expected"], e_var["abs_tol"] = 2.0, 1.0
    with pytest.raises(ReferenceCheckError, match="spread over seeds changed"):
        check_spread("X-1/c", const, references={"X-1/c": e_var})  # stored > 0, now 0


def test_check_spread_count_must_match():
    refs = _entry()
    for vals in (V[:-1], np.concatenate([V, V[:1]]), np.concatenate([V, V])):
        with pytest.raises(ReferenceCheckError) as exc:
            check_spread("X-1/s", vals, references=refs)
        assert str(exc.value) == f"X-1/s: expected 24 values, got {vals.size}"


@pytest.mark.parametrize("entry", [{"expected": 1.0, "abs_tol": 0.1},
                                   {"expected": 1.0, "abs_tol": 0.1, "spread": 0.3},
                                   {"expected": 1.0, "abs_tol": 0.1, "spread": None}])
def test_check_spread_needs_a_spread_field(entry):
    with pytest.raises(ReferenceFileError, match=r"^X-1/s: no 'spread' field"):
        check_spread("X-1/s", V, references={"X-1/s": entry})


def test_check_spread_unknown_key():
    with pytest.raises(KeyError, match="no reference value for 'X-9/s'"):
        check_spread("X-9/s", V, references=_entry())


def test_check_spread_reads_the_shipped_files_by_default():
    refs = load_references()
    key = next(k for k, e in sorted(refs.items()) if isinstance(e.get("spread"), dict))
    with pytest.raises(ReferenceCheckError):  # wrong count (or value): it did read the entry
        check_spread(key, np.arange(refs[key]["spread"]["n"] + 3, dtype=float))


def test_check_spread_bad_values_are_errors_before_any_comparison():
    with pytest.raises(ValueError, match="finite"):
        check_spread("X-1/s", np.append(V[:-1], np.nan), references=_entry())


# --------------------------------------------------------------------------- under REPRO_SCALE

def _scaled_case(scale, shift=0.0, factor=1.0):
    base = np.random.default_rng(11).normal(5.0, 1.0, 12)
    e = spread_tolerance(base)
    more = np.random.default_rng(12).normal(5.0, 1.0, 12 * scale) * factor + shift
    return {"X-1/s": e}, more


def test_scaled_check_compares_two_estimates_with_the_combined_tolerance(monkeypatch):
    monkeypatch.setenv("REPRO_SCALE", "3")
    refs, more = _scaled_case(3)
    e, sp = refs["X-1/s"], refs["X-1/s"]["spread"]
    se_now = spread_tolerance(more)["spread"]["se"]
    tol = SPREAD_K * math.hypot(sp["se"], se_now)
    assert 0.5 * sp["se"] <= se_now * math.sqrt(36 / 12) <= 2 * sp["se"]
    stat = float(more.mean())
    # move the stored value to just inside / just outside the combined tolerance
    inside = {"X-1/s": {**e, "expected": stat + tol * (1 - 1e-6)}}
    assert check_spread("X-1/s", more, references=inside) == pytest.approx(stat)
    inside = {"X-1/s": {**e, "expected": stat - tol * (1 - 1e-6)}}
    assert check_spread("X-1/s", more, references=inside) == pytest.approx(stat)
    for sign in (1, -1):
        outside = {"X-1/s": {**e, "expected": stat + sign * tol * (1 + 1e-6)}}
        with pytest.raises(ReferenceCheckError) as exc:
            check_spread("X-1/s", more, references=outside)
        assert f"(at REPRO_SCALE, 36 values), measured {stat:.6g}" in str(exc.value)
        assert f"± {tol:.2g}" in str(exc.value)
    # the stored abs_tol plays no part at REPRO_SCALE
    wide = {"X-1/s": {**e, "abs_tol": 1e6, "expected": stat + 2 * tol}}
    with pytest.raises(ReferenceCheckError, match="REPRO_SCALE"):
        check_spread("X-1/s", more, references=wide)


def test_scaled_check_resolution_floors_the_combined_tolerance(monkeypatch):
    monkeypatch.setenv("REPRO_SCALE", "2")
    refs, more = _scaled_case(2)
    e = refs["X-1/s"]
    stat = float(more.mean())
    floor = {"X-1/s": {**e, "expected": stat + 4.9,
                       "spread": {**e["spread"], "resolution": 5.0}}}
    assert check_spread("X-1/s", more, references=floor) == pytest.approx(stat)
    floor["X-1/s"]["expected"] = stat + 5.1
    with pytest.raises(ReferenceCheckError, match=r"± 5 \("):
        check_spread("X-1/s", more, references=floor)


def test_scaled_spread_is_compared_per_value_at_the_stored_count(monkeypatch):
    monkeypatch.setenv("REPRO_SCALE", "4")
    refs, more = _scaled_case(4)
    e, sp = refs["X-1/s"], refs["X-1/s"]["spread"]
    se_now = spread_tolerance(more)["spread"]["se"]
    at_n0 = se_now * math.sqrt(48 / 12)  # not se_now itself (that is half as large)
    stat = float(more.mean())
    ok = {"X-1/s": {**e, "expected": stat, "spread": {**sp, "se": at_n0 / 2}}}
    check_spread("X-1/s", more, references=ok)
    ok["X-1/s"]["spread"]["se"] = at_n0 * 2
    check_spread("X-1/s", more, references=ok)
    for se0 in (at_n0 / 2 * (1 - 1e-4), at_n0 * 2 * (1 + 1e-4)):
        bad = {"X-1/s": {**e, "expected": stat, "spread": {**sp, "se": se0}}}
        with pytest.raises(ReferenceCheckError) as exc:
            check_spread("X-1/s", more, references=bad)
        assert str(exc.value) == (f"X-1/s: spread over seeds changed: standard error "
                                  f"{at_n0:.3g} at 12 values, stored {se0:.3g}")


def test_scaled_zero_spread_on_both_sides_passes_and_on_one_side_fails(monkeypatch):
    monkeypatch.setenv("REPRO_SCALE", "2")
    const = np.full(6, 1.0)
    e = spread_tolerance(const, resolution=0.5)
    assert check_spread("X-1/c", np.full(12, 1.0), references={"X-1/c": e}) == 1.0
    with pytest.raises(ReferenceCheckError, match="spread over seeds changed"):
        check_spread("X-1/c", 1.0 + np.linspace(-0.1, 0.1, 12), references={"X-1/c": e})
    e_var = spread_tolerance(1.0 + np.linspace(-0.1, 0.1, 6))
    with pytest.raises(ReferenceCheckError, match="spread over seeds changed"):
        check_spread("X-1/c", np.full(12, 1.0), references={"X-1/c": e_var})


def test_scaled_count_must_be_the_scaled_count(monkeypatch):
    monkeypatch.setenv("REPRO_SCALE", "3")
    refs, more = _scaled_case(3)
    with pytest.raises(ReferenceCheckError, match=r"^X-1/s: expected 12 values, got 24$"):
        check_spread("X-1/s", more[:24], references=refs)
    # the unscaled count still takes the ordinary branch (stored tolerance, no hypot)
    base = np.random.default_rng(11).normal(5.0, 1.0, 12)
    assert check_spread("X-1/s", base, references=refs) == pytest.approx(base.mean())


# ------------------------------------------------------------------ survivors of the first run

def test_ceil2_snaps_float_noise_below_one_part_in_1e9_of_the_step():
    assert R._ceil2(0.12 + 4e-12) == 0.12  # 12.0000000004 steps: noise, not a 13th step
    assert R._ceil2(0.12 + 4e-11) == 0.13  # 12.000000004 steps: a 13th step


def test_stamp_covers_the_rules_of_the_items_own_paper_only(tmp_path):
    ref = _rules_dir(tmp_path, {"X-1": RULE})
    (ref / "Y.json").write_text(json.dumps({"_claims": {"Y-1": {**RULE, "reads": ["X-1"]}}}))
    record("X-1", {"a": 2.0}, directory=tmp_path / "res", reference_dir=ref)
    got = json.loads((tmp_path / "res" / "X-1.json").read_text())[RULE_KEY]
    assert set(got) == {"X-1"}


def test_stamp_reads_the_letter_before_the_first_dash(tmp_path):
    from repro.rules import rule_hash

    rule = {**RULE, "reads": ["X-T1-sim"]}
    ref = _rules_dir(tmp_path, {"X-T1": rule})
    record("X-T1-sim", {"a": 1.0}, directory=tmp_path / "res", reference_dir=ref)
    got = json.loads((tmp_path / "res" / "X-T1-sim.json").read_text())
    assert got[RULE_KEY] == {"X-T1": rule_hash(rule)}


def test_statistic_messages_exactly():
    with pytest.raises(ValueError) as exc:
        spread_tolerance([1.0, float("nan")])
    assert str(exc.value) == "values for a spread tolerance must be finite"
    with pytest.raises(ValueError) as exc:
        spread_tolerance([1.0])
    assert str(exc.value) == "need at least 2 independent values for a spread, got 1"
    with pytest.raises(ValueError) as exc:
        spread_tolerance([1.0, 2.0], "mode")
    assert str(exc.value) == "statistic must be one of ['mean', 'median'], got 'mode'"
    with pytest.raises(ReferenceFileError) as exc:
        check_spread("X-1/s", V, references={"X-1/s": {"expected": 1.0, "abs_tol": 0.1}})
    assert str(exc.value) == ("X-1/s: no 'spread' field; derive the entry with "
                              "repro.reference.spread_tolerance")


def test_spread_values_may_be_any_real_numbers():
    from fractions import Fraction

    frac = [Fraction(1, 3), Fraction(2, 3), Fraction(5, 3), Fraction(7, 3)]
    assert spread_tolerance(frac) == spread_tolerance([float(f) for f in frac])
    assert spread_tolerance([1, 2, 4]) == spread_tolerance([1.0, 2.0, 4.0])


def test_an_entry_without_resolution_or_k_takes_the_defaults(monkeypatch):
    """A spread entry written by hand may leave out ``resolution`` (0 then)."""
    e = spread_tolerance(V)
    del e["spread"]["resolution"], e["spread"]["k"]
    assert check_spread("X-1/s", V, references={"X-1/s": e}) == pytest.approx(V.mean())
    monkeypatch.setenv("REPRO_SCALE", "2")
    more = np.concatenate([V, V[::-1] + 1e-3])
    se_now = spread_tolerance(more)["spread"]["se"]
    tol = SPREAD_K * math.hypot(e["spread"]["se"], se_now)
    assert tol < 0.9
    stat = float(more.mean())
    near = {"X-1/s": {**e, "expected": stat + 0.9 * tol}}
    assert check_spread("X-1/s", more, references=near) == pytest.approx(stat)
    far = {"X-1/s": {**e, "expected": stat + (tol + 1.0) / 2}}  # beyond 3 SE, below 1
    with pytest.raises(ReferenceCheckError, match="REPRO_SCALE"):
        check_spread("X-1/s", more, references=far)


def test_scaled_tolerance_boundary_is_inclusive(monkeypatch):
    """mean exactly 3.5, tolerance exactly the resolution 0.5: 4.0 is just inside."""
    base = np.array([3.25, 3.75] * 6)
    e = spread_tolerance(base, resolution=0.5)
    monkeypatch.setenv("REPRO_SCALE", "2")
    more = np.array([3.25, 3.75] * 12)
    assert float(more.mean()) == 3.5
    se = spread_tolerance(more)["spread"]["se"]
    assert SPREAD_K * math.hypot(e["spread"]["se"], se) < 0.5
    assert check_spread("X-1/s", more, references={"X-1/s": {**e, "expected": 4.0}}) == 3.5
    with pytest.raises(ReferenceCheckError):
        check_spread("X-1/s", more, references={"X-1/s": {**e, "expected": 4.0000001}})


def test_entries_after_an_underscore_section_still_load(tmp_path):
    (tmp_path / "A.json").write_text(json.dumps({"_claims": {}, "_notes": "x",
                                                 "A-1/x": {"min": 0}}))
    assert load_references(tmp_path) == {"A-1/x": {"min": 0}}


def test_a_control_of_a_real_item_is_not_stamped(tmp_path):
    item = next(iter(__import__("repro.rules", fromlist=["load_rules"]).load_rules("H")))
    record_control(item, {"a": 1}, directory=tmp_path)
    assert json.loads(result_path(item, tmp_path / "control").read_text()) == {"a": 1}
    record(item, {"a": 1}, directory=tmp_path)  # the ordinary results are
    assert RULE_KEY in json.loads(result_path(item, tmp_path).read_text())
