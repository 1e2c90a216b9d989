"""The spec reader's and checker's messages pinned word for word where mutation testing found
them loose: how show() renders true, false, null, big integers (also beyond the int-string
limit), lists and objects of 8 and 9 items, non-JSON values and strings at the cut; key_text;
an angle beyond 2 pi; the
duplicate key named; a too deeply nested file; a FIFO and a file over the size limit (a
sparse file, never read); the default map heights of a wall exactly as high as their
lower end."""

from __future__ import annotations

import os
import sys

import pytest

from repro.world.spec import WorldSpecError, validate_object
from repro.world.spec.checks import DEFAULT_MAP_Z, FILE_BYTES_MAX, key_text, show
from repro.world.spec.reading import parse_json, read_spec_file
from repro.world.spec.sections import default_map_z


def test_show_renders_json_words_big_integers_and_long_strings():
    assert (show(True), show(False), show(None)) == ("true", "false", "null")
    assert show(2 ** 199) == str(2 ** 199)  # 200 bits: still written out
    assert show(2 ** 200) == "an integer of 61 digits"
    long = show("x" * 100)
    assert len(long) == 60 and long == '"' + "x" * 56 + "..."


def _error(data):
    with pytest.raises(WorldSpecError) as e:
        parse_json(data, "s")
    return str(e.value)


def test_parse_json_messages():
    assert _error(b'{"a": 1, "b": 2, "b": 3}') == 's: <json>: duplicate key "b" in one object'
    assert _error(b"[" * 200000) == "s: <json>: nested too deeply for the JSON parser"
    assert _error(b"[" + b"1" * 5000 + b"]") == \
        "s: <json>: a number literal at line 1 column 2 has too many digits"


def test_read_spec_file_refuses_a_fifo_and_a_file_over_the_limit(tmp_path):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(WorldSpecError) as e:
        read_spec_file(fifo)
    assert str(e.value) == f"{fifo}: <file>: cannot read (not a regular file)"
    big = tmp_path / "big.json"
    big.touch()
    os.truncate(big, FILE_BYTES_MAX + 1)  # sparse: takes no space, and is never read
    with pytest.raises(WorldSpecError) as e:
        read_spec_file(big)
    assert str(e.value) == (f"{big}: <file>: {FILE_BYTES_MAX + 1} bytes, more than the "
                            "256 MB limit")


def test_default_map_heights_of_a_wall_as_high_as_their_lower_end():
    z0, z1 = DEFAULT_MAP_Z
    assert default_map_z(0.0, z0) == [z0, z0]
    assert default_map_z(0.0, 10.0) == [z0, z1]
    assert default_map_z(5.0, 10.0) == [5.0, 10.0]  # above the default range: the wall's own


def test_show_by_size_and_kind():
    assert show(list(range(8))) == "[0, 1, 2, 3, 4, 5, 6, 7]"
    assert show(list(range(9))) == "a list of 9 items"
    assert show({str(i): i for i in range(8)}).startswith('{"0": 0, "1": 1,')
    assert show({str(i): i for i in range(9)}) == "an object with 9 fields"
    assert show({1j}) == '"{1j}"'  # not JSON: its repr, quoted
    loop = []
    loop.append(loop)
    assert show(loop) == "a list"  # not even that: its type
    assert show("x" * 58) == '"' + "x" * 58 + '"'  # 60 characters: not cut


def test_show_an_integer_beyond_the_int_string_limit():
    old = sys.get_int_max_str_digits()
    sys.set_int_max_str_digits(1000)
    try:
        assert show(10 ** 1500) == "an integer of about 1501 digits"  # 4983 bits * 0.30103 + 1
    finally:
        sys.set_int_max_str_digits(old)


def test_key_text():
    assert key_text("Abc_9") == "Abc_9" and key_text("a" * 40) == "a" * 40
    assert key_text("a b" * 20) == '"' + "a b" * 12 + '...'  # cut to 40 characters
    assert len(key_text("a b" * 20)) == 40


@pytest.mark.parametrize("angle, shown", [(7.0, "7.0"), (7, "7"), (-7.0, "-7.0")])
def test_an_angle_beyond_two_pi_is_refused_as_degrees(angle, shown):
    raw = {"name": "x", "shape": "box", "center": [1, 1], "size": [1, 1], "angle": angle}
    with pytest.raises(WorldSpecError) as e:
        validate_object(raw)
    assert str(e.value) == ("<object>: objects[0].angle: an angle in radians with |angle| <= "
                            f"2 pi, got {shown} (degrees?)")
