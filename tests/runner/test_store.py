"""The results file: typed, exact round trip; anything incomplete or foreign is refused."""

import hashlib
import json
import math
import struct

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from repro.runner import ResultsFileError, ResultsStore, SweepKey, read_results, run_trials
from repro.runner.store import END, storable

FIXTURE = [HealthCheck.function_scoped_fixture]
KEY = SweepKey("m.trial", "0123456789abcdef", 0)
TRICKY = ["NA", "None", "nan", "NaN", "", " ", "\\N", "\\A", "\\", "\\\\N", "a,b", 'q"uote',
          "line\nbreak", "cr\rlf\r\n", "tab\t", "nul\x00", "#end {}", "\n#end {\"rows\": 0}",
          "i:3", "f:1.0", "true", "1e5", "-0", "0x10", "é ü 漢字 🙂", "\ud800"]


def value_trial(config, seed):
    return [{"v": v} for v in config["values"]]


def _bits(x):
    return struct.pack("<d", x)


def _same(a, b):
    if type(a) is not type(b):
        return False
    return _bits(a) == _bits(b) if isinstance(a, float) else a == b


def _roundtrip(tmp_path, rows_by_trial, name="s.csv"):
    from repro.runner.sweep import trial_seeds

    seeds = trial_seeds(len(rows_by_trial))
    st_ = ResultsStore()
    for i, rows in enumerate(rows_by_trial):
        st_.put(KEY, i, seeds[i], rows)
    path = tmp_path / name
    st_.write(path)
    return ResultsStore.read(path).finished(KEY), seeds


def _assert_rows_equal(got, want, ordered=True):
    """Same values of the same types (floats bit for bit); same column order if ``ordered``
    (columns come back in the file's order, which is each row's own unless two rows put the
    same two columns in opposite orders)."""
    assert len(got) == len(want)
    for g, w in zip(got, want, strict=True):
        assert (list(g) == list(w)) if ordered else (sorted(g) == sorted(w))
        assert all(_same(g[c], w[c]) for c in w), (g, w)


# ---------------------------------------------------------------------- round trip
def test_tricky_strings_stay_strings_through_a_resume(tmp_path):
    out = tmp_path / "s.csv"
    first = run_trials(value_trial, {"values": TRICKY}, 2, workers=1, out=out, progress=False)
    again = run_trials(value_trial, {"values": TRICKY}, 2, workers=1, out=out, progress=False)
    pd.testing.assert_frame_equal(first, again)
    assert again["v"].tolist() == TRICKY * 2
    assert read_results(out)["v"].tolist() == TRICKY * 2


def test_special_floats_and_types_round_trip(tmp_path):
    odd_nan = struct.unpack("<d", struct.pack("<Q", 0xFFF0000000000123))[0]
    rows = [{"f": x} for x in (4.998e-08, -0.0, 0.0, math.inf, -math.inf, math.nan, odd_nan,
                               5e-324, 1.7976931348623157e308, 0.1 + 0.2)]
    rows += [{"i": 10**40}, {"i": -(2**63)}, {"b": True}, {"b": False}, {"n": None},
             {"mix": 1}, {"mix": 1.0}, {"mix": "1"}, {"mix": True}, {"mix": None}, {}]
    got, _ = _roundtrip(tmp_path, [rows, []])
    _assert_rows_equal(got[0][1], rows)
    assert got[1][1] == []  # a trial that returned no rows is finished, with no rows


def test_numpy_scalars_are_stored_as_python_values():
    assert type(storable(np.float32(0.1), "x")) is float
    assert storable(np.float32(0.1), "x") == float(np.float32(0.1))
    assert type(storable(np.int64(3), "x")) is int and type(storable(np.bool_(1), "x")) is bool
    for bad in (np.zeros(1), [1], (1,), {"a": 1}, np.longdouble(1), 1j, b"x"):
        with pytest.raises(TypeError, match="column 'x'"):
            storable(bad, "x")


scalars = st.one_of(st.none(), st.booleans(), st.integers(),
                    st.floats(allow_nan=True, allow_infinity=True), st.text())
rows_st = st.lists(st.dictionaries(st.text(min_size=1).filter(lambda c: c not in (
    "trial_fn", "config_hash", "root_seed", "trial", "seed", "trial_row", "trial_rows",
    "row_crc")), scalars, max_size=4), max_size=4)


@settings(max_examples=150, deadline=None, suppress_health_check=FIXTURE)
@given(st.lists(rows_st, min_size=1, max_size=3))
def test_any_rows_round_trip_exactly(tmp_path, trials):
    got, seeds = _roundtrip(tmp_path, trials)
    assert sorted(got) == list(range(len(trials)))
    for i, rows in enumerate(trials):
        assert got[i][0] == seeds[i]
        _assert_rows_equal(got[i][1], rows, ordered=False)


@settings(max_examples=60, deadline=None, suppress_health_check=FIXTURE)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=1, max_size=5))
def test_floats_round_trip_bit_exactly_through_run_trials(tmp_path, xs):
    out = tmp_path / "f.csv"
    if out.exists():
        out.unlink()
    run_trials(value_trial, {"values": xs}, 1, workers=1, out=out, progress=False)
    back = ResultsStore.read(out).finished(next(iter(ResultsStore.read(out).keys())))[0][1]
    assert [_bits(r["v"]) for r in back] == [_bits(x) for x in xs]
    resumed = run_trials(value_trial, {"values": xs}, 1, workers=1, out=out, progress=False)
    assert [_bits(x) for x in resumed["v"]] == [_bits(x) for x in xs]


# ---------------------------------------------------------------------- refused files
@pytest.fixture
def good(tmp_path):
    out = tmp_path / "good.csv"
    run_trials(value_trial, {"values": [4.998e-08, 2.5]}, 3, workers=1, out=out, progress=False)
    return out


def _refused(path, match):
    before = path.read_bytes() if path.is_file() else None
    with pytest.raises(ResultsFileError, match=match) as info:
        run_trials(value_trial, {"values": [1.0]}, 2, workers=1, out=path, progress=False)
    msg = str(info.value)
    assert msg.startswith(str(path)) and "\n" not in msg
    if before is not None:
        assert path.read_bytes() == before  # never overwritten
    return msg


def test_truncated_file_is_refused_at_every_cut(good):
    data = good.read_bytes()
    cut = data.index(b"4.998e-08") + 3  # the old reader took this for 4.0
    for n in sorted({cut, len(data) - 1, len(data) - 5, data.rindex(b"\n#end") + 1,
                     data.index(b"\n", data.index(b"\n") + 1) + 1, *range(1, len(data), 37)}):
        good.write_bytes(data[:n])
        _refused(good, "truncated|not a repro results file")


def test_edited_value_is_refused(good):
    good.write_bytes(good.read_bytes().replace(b"4.998e-08", b"4.0e-08", 1))
    _refused(good, "checksum mismatch")


def _reseal(path, body):
    digest = hashlib.sha256(body.encode()).hexdigest()
    n = len(body.splitlines()) - 2
    path.write_text(body + END + json.dumps({"rows": n, "sha256": digest}) + "\n")


def test_ragged_or_tampered_rows_are_refused_even_with_a_fresh_seal(good):
    text = good.read_text()
    body = text[:text.rindex(END)]
    lines = body.splitlines(keepends=True)
    ragged = lines[:3] + [lines[3].replace(",", ",extra,", 1)] + lines[4:]
    _reseal(good, "".join(ragged))
    _refused(good, "data row 2 has 10 fields, the header 9 .ragged.")
    swapped = lines[:2] + [lines[2].replace("4.998e-08", "4.0", 1)] + lines[3:]
    _reseal(good, "".join(swapped))
    _refused(good, "data row 1 fails its checksum")
    _reseal(good, "".join(lines[:3] + lines[4:]))  # one of trial 0's two rows dropped
    _refused(good, "trial 0 of .*rows incomplete")


@pytest.mark.parametrize(("content", "match"), [
    (b"", "empty file"),
    (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + bytes(range(256)), "binary data"),
    (b"trial,seed,x\n0,1,4.998e-08\n1,2\n", "not a repro results file"),  # old-style, ragged
    (b"trial,seed,v\n0,5,NA\n", "not a repro results file"),
    (b"#repro-results v1 {\"columns\": []}\nx\n", "truncated"),
    (b"#repro-results v1 \xff\xfe\n", "not UTF-8"),
])
def test_empty_binary_and_foreign_files_are_refused(tmp_path, content, match):
    path = tmp_path / "x.csv"
    path.write_bytes(content)
    _refused(path, match)


def test_a_directory_is_refused(tmp_path):
    (tmp_path / "d.csv").mkdir()
    _refused(tmp_path / "d.csv", "is a directory")
