"""Reading world files: every way a file can fail to parse is one line ``file: field: problem``."""

import json
import os

import pytest

import repro.world.spec.reading as reading_module
from repro.world import WorldSpecError
from repro.world.spec import load_spec, parse_json

# (file bytes, field, words of the problem)
BAD_FILES = {
    "invalid JSON": (b'{"walls": [\n  {"a": [0, 0], "b": [1, 0]},\n]}', "<json>",
                     "not valid JSON at line 3"),
    "empty file": (b"", "<json>", "not valid JSON at line 1 column 1"),
    "only whitespace": (b"  \n\n ", "<json>", "not valid JSON"),
    "trailing garbage": (b"{} {}", "<json>", "Extra data"),
    "single quotes": (b"{'dt': 1}", "<json>", "not valid JSON"),
    "comment": (b'{"dt": 0.1 // fast\n}', "<json>", "not valid JSON"),
    "control char in string": (b'{"name": "a\x01b"}', "<json>", "Invalid control character"),
    "truncated": (b'{"walls": [{"a": [0, 0], "b": [1', "<json>", "not valid JSON"),
    "latin-1 byte": (b'{"name": "caf\xe9"}', "<file>", "not UTF-8 text (byte 0xe9 at line 1"),
    "binary": (bytes(range(256)), "<file>", "not UTF-8"),
    "UTF-16": ('{"dt": 0.1}'.encode("utf-16"), "<file>", "not UTF-8"),
    "lone surrogate bytes": (b'{"name": "\xed\xa0\x80"}', "<file>", "not UTF-8"),
    "deep arrays": (b"[" * 100_000 + b"]" * 100_000, "<json>", "nested too deeply"),
    "deep objects": (b'{"a": ' * 100_000 + b"1" + b"}" * 100_000, "<json>",
                     "nested too deeply"),
    "deep but parseable meta": (b'{"meta": ' + b'{"a": ' * 200 + b"1" + b"}" * 201, "meta",
                                "nested more than 64 levels"),
    "5000-digit integer": (b'{"dt": ' + b"9" * 5000 + b"}", "<json>",
                           "a number literal at line 1 column 8 has too many digits"),
    "400-digit integer": (b'{"dt": ' + b"9" * 400 + b"}", "dt", "integer of 400 digits"),
    "400-digit coordinate": (b'{"lights": [[1, -' + b"9" * 400 + b"]]}", "lights[0][1]",
                             "must be in"),
    "5000-digit float": (b'{"dt": ' + b"9" * 5000 + b".5}", "dt", "finite"),
    "1e999 float": (b'{"dt": 1e999}', "dt", "expected a finite number, got inf"),
    "NaN literal": (b'{"dt": NaN}', "dt", "expected a finite number, got nan"),
    "Infinity literal": (b'{"walls": [{"a": [Infinity, 0], "b": [0, 0]}]}', "walls[0].a[0]",
                         "finite"),
    "-Infinity literal": (b'{"people": [{"start": [0, 0], "speed": -Infinity}]}',
                          "people[0].speed", "finite"),
    "NaN in meta": (b'{"meta": {"x": [NaN]}}', "meta.x[0]", "finite"),
    "NaN as a name": (b'{"walls": [{"a": [0, 0], "b": [1, 0], "name": NaN}]}',
                      "walls[0].name", "expected a name (a string), got number nan"),
    "duplicate key": (b'{"dt": 0.1, "dt": 0.2}', "<json>", 'duplicate key "dt"'),
    "duplicate nested key": (b'{"walls": [{"a": [0, 0], "a": [1, 1], "b": [2, 0]}]}', "<json>",
                             'duplicate key "a"'),
    "top-level list": (b"[]", "<top>", "expected a JSON object, got list"),
    "top-level string": (b'"world"', "<top>", "expected a JSON object, got string"),
    "top-level number": (b"3", "<top>", "expected a JSON object, got number"),
    "top-level null": (b"null", "<top>", "expected a JSON object, got null"),
    "top-level true": (b"true", "<top>", "expected a JSON object, got boolean"),
    "newline in a key": (b'{"wa\\nlls": []}', '"wa\\nlls"', "unknown top-level field"),
    "surrogate in a key": (b'{"\\ud800": []}', '"\\ud800"', "unknown top-level field"),
    "surrogate in a name": (b'{"walls": [{"a": [0, 0], "b": [1, 0], "name": "\\udfff"}]}',
                            "walls[0].name", "printable"),
}


@pytest.mark.parametrize("data,field,problem", BAD_FILES.values(), ids=BAD_FILES.keys())
def test_bad_file_is_one_line(tmp_path, data, field, problem):
    path = tmp_path / "w.json"
    path.write_bytes(data)
    with pytest.raises(WorldSpecError) as exc:
        load_spec(path)
    msg = str(exc.value)
    assert msg.startswith(f"{path}: {field}: "), msg
    assert problem in msg, msg
    assert msg.isprintable() and len(msg) < 400, msg


def test_utf8_bom_is_accepted(tmp_path):
    path = tmp_path / "bom.json"
    path.write_bytes(b"\xef\xbb\xbf" + json.dumps({"dt": 0.1}).encode())
    assert load_spec(path)["dt"] == 0.1


def test_unicode_names_are_fine(tmp_path):
    path = tmp_path / "u.json"
    path.write_text(json.dumps({"walls": [{"a": [0, 0], "b": [1, 0], "name": "Wand Süd ✓"}]}),
                    encoding="utf-8")
    assert load_spec(path)["walls"][0]["name"] == "Wand Süd ✓"


def test_missing_file(tmp_path):
    with pytest.raises(WorldSpecError,
                       match=r"nope.json: <file>: cannot read \(No such file or directory\)$"):
        load_spec(tmp_path / "nope.json")


def test_directory(tmp_path):
    with pytest.raises(WorldSpecError, match=r": <file>: cannot read \(it is a directory\)$"):
        load_spec(tmp_path)


def test_fifo_is_refused_without_blocking(tmp_path):
    fifo = tmp_path / "pipe.json"
    os.mkfifo(fifo)
    with pytest.raises(WorldSpecError, match="not a regular file"):
        load_spec(fifo)


def test_unreadable_file(tmp_path):
    path = tmp_path / "secret.json"
    path.write_text("{}")
    path.chmod(0)
    try:
        if os.access(path, os.R_OK):  # root reads anything
            pytest.skip("running as root")
        with pytest.raises(WorldSpecError, match=r"cannot read \(Permission denied\)$"):
            load_spec(path)
    finally:
        path.chmod(0o600)


def test_null_byte_in_path():
    with pytest.raises(WorldSpecError, match="<file>: cannot read"):
        load_spec("bad\0name.json")


def test_file_size_limit(tmp_path, monkeypatch):
    monkeypatch.setattr(reading_module, "FILE_BYTES_MAX", 2**20)
    path = tmp_path / "huge.json"
    path.write_bytes(b" " * (2**20 + 1) + b"{}")
    with pytest.raises(WorldSpecError, match=r"huge.json: <file>: 1048579 bytes, more than"):
        load_spec(path)


def test_file_name_with_newline_stays_one_line(tmp_path):
    path = tmp_path / "a\nb.json"
    path.write_bytes(b"[")
    with pytest.raises(WorldSpecError) as exc:
        load_spec(path)
    assert "\n" not in str(exc.value) and "a\\nb.json: <json>:" in str(exc.value)


def test_parse_json_accepts_bytes_only_once_decoded():
    assert parse_json(b'{"a": [1, 2.5, null, true]}', "x") == {"a": [1, 2.5, None, True]}
