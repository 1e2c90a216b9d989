"""Reading world files: bytes -> parsed JSON, with one-line errors for every failure."""

from __future__ import annotations

import json
import re
import stat
from pathlib import Path
from typing import Any

from repro.world.spec.checks import FILE_BYTES_MAX, WorldSpecError, one_line, show


class _DuplicateKey(Exception):
    pass


def _no_duplicate_keys(pairs: list[tuple[str, Any]]) -> dict:
    out = dict(pairs)
    if len(out) != len(pairs):
        seen = set()
        for key, _ in pairs:
            if key in seen:
                raise _DuplicateKey(key)
            seen.add(key)
    return out


def _line_col(data: bytes | str, offset: int) -> str:
    nl = b"\n" if isinstance(data, bytes) else "\n"
    line = data.count(nl, 0, offset) + 1
    return f"line {line} column {offset - (data.rfind(nl, 0, offset) + 1) + 1}"


def parse_json(data: bytes, source: str) -> Any:
    """Decode UTF-8 JSON ``data``; every failure is one :class:`WorldSpecError` line."""
    src = one_line(str(source))
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise WorldSpecError(f"{src}: <file>: not UTF-8 text (byte 0x{data[exc.start]:02x} at "
                             f"{_line_col(data, exc.start)})") from None
    text = text.removeprefix("\ufeff")
    try:
        return json.loads(text, object_pairs_hook=_no_duplicate_keys,
                          parse_constant=float)
    except json.JSONDecodeError as exc:
        problem = f"not valid JSON at line {exc.lineno} column {exc.colno}: {exc.msg}"
    except _DuplicateKey as exc:
        problem = f"duplicate key {show(exc.args[0])} in one object"
    except RecursionError:
        problem = "nested too deeply for the JSON parser"
    except ValueError:  # Python's int-string conversion limit
        m = re.search(r"\d{1000,}", text)
        where = f" at {_line_col(text, m.start())}" if m else ""
        problem = f"a number literal{where} has too many digits"
    raise WorldSpecError(one_line(f"{src}: <json>: {problem}"))


def read_spec_file(path: str | Path) -> Any:
    """Read and parse a spec file (not yet validated); one-line errors for every failure."""
    path = Path(path)
    src = one_line(str(path))
    problem = None
    try:
        st = path.stat()
        if stat.S_ISDIR(st.st_mode):
            problem = "cannot read (it is a directory)"
        elif not stat.S_ISREG(st.st_mode):
            problem = "cannot read (not a regular file)"
        elif st.st_size > FILE_BYTES_MAX:
            problem = f"{st.st_size} bytes, more than the {FILE_BYTES_MAX // 2**20} MB limit"
        else:
            data = path.read_bytes()
    except OSError as exc:
        problem = f"cannot read ({exc.strerror or type(exc).__name__})"
    except ValueError as exc:  # e.g. a NUL byte in the path
        problem = f"cannot read ({exc})"
    if problem is not None:
        raise WorldSpecError(one_line(f"{src}: <file>: {problem}"))
    return parse_json(data, str(path))
