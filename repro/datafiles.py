"""One loader for every file the claims engine reads: one line per failure, naming the file.

The rule and reference files (``data/reference/<L>.json``), the recorded results
(``results/<ITEM>.json``), the stored table (``data/reference/claims.csv``) and the README
whose generated sections :mod:`repro.readme` rewrites are all read through
:func:`read_text`, and the JSON ones through :func:`read_json_object`. Each failure kind is
one line that names the file and the kind:

* missing; a directory; not a regular file (a FIFO or a device: refused before it is opened
  for reading, so a FIFO never blocks); unreadable (permissions); larger than
  :data:`MAX_BYTES`; not UTF-8 (with the byte offset);
* JSON cut short (``truncated``), malformed (line and column), not an object, a key given
  twice in one object (``json`` would silently keep the later one), ``NaN`` / ``Infinity``
  where the caller does not allow them;
* CSV with an unterminated quote, a row with another number of fields than the header, or a
  header that lacks the columns the caller needs.

Callers pass their own exception class (``ClaimRuleError``, ``ReferenceFileError``, ...), so
that existing ``except`` clauses keep working.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import stat
from collections.abc import Sequence
from pathlib import Path
from typing import Any

#: the largest file the claims engine reads (a results or reference file is a few kB)
MAX_BYTES = 64 * 1024 * 1024


class DataFileError(ValueError):
    """A file the claims engine reads is missing or malformed (one line, naming it)."""


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def read_bytes(path: str | Path, what: str = "file", error: type[Exception] = DataFileError,
               max_bytes: int = MAX_BYTES) -> bytes:
    """The bytes of the regular file at ``path``, never more than its size said at open time.

    Raises ``error`` (one line naming ``path`` and ``what`` it should be) when the file is
    missing, a directory, not a regular file, unreadable or larger than ``max_bytes``.
    """
    path = Path(path)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise error(f"{path}: no such {what}") from None
    except OSError as exc:
        raise error(f"{path}: cannot read this {what} ({_one_line(exc.strerror or exc)})"
                    ) from None
    if stat.S_ISDIR(st.st_mode):
        raise error(f"{path}: is a directory, not a {what}") from None
    if not stat.S_ISREG(st.st_mode):
        raise error(f"{path}: not a regular file (a FIFO, socket or device), not a {what}")
    if st.st_size > max_bytes:
        raise error(f"{path}: {st.st_size} bytes, larger than the {max_bytes} a {what} may "
                    "have")
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise error(f"{path}: cannot read this {what} ({_one_line(exc.strerror or exc)})"
                    ) from None
    try:
        st = os.fstat(fd)  # the file that was opened (it may have been swapped since stat)
        if not stat.S_ISREG(st.st_mode) or st.st_size > max_bytes:
            raise error(f"{path}: not a regular file of at most {max_bytes} bytes, not a "
                        f"{what}")
        chunks, left = [], st.st_size
        while left > 0:
            b = os.read(fd, min(left, 1 << 20))
            if not b:
                break
            chunks.append(b)
            left -= len(b)
        return b"".join(chunks)
    except OSError as exc:
        raise error(f"{path}: cannot read this {what} ({_one_line(exc.strerror or exc)})"
                    ) from None
    finally:
        os.close(fd)


def read_text(path: str | Path, what: str = "file", error: type[Exception] = DataFileError,
              max_bytes: int = MAX_BYTES) -> str:
    """The UTF-8 text of ``path`` (:func:`read_bytes`; a byte that is not UTF-8 is one line
    naming its offset)."""
    data = read_bytes(path, what, error, max_bytes)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not UTF-8 text (byte {exc.start}), not a {what}") from None


def _pairs_no_duplicates(path: Path, what: str, error: type[Exception]):
    def hook(pairs: list[tuple[str, Any]]) -> dict:
        out: dict[str, Any] = {}
        for k, v in pairs:
            if k in out:
                raise error(f"{path}: key {k!r} given twice in one object of this {what} "
                            "(the later would silently win)")
            out[k] = v
        return out

    return hook


def parse_json(text: str, path: str | Path, what: str = "JSON file",
               error: type[Exception] = DataFileError, allow_nonfinite: bool = True) -> Any:
    """``json.loads(text)`` with one-line errors naming ``path``: truncated, malformed, a key
    twice in one object, and (unless ``allow_nonfinite``) ``NaN`` / ``Infinity``."""
    path = Path(path)

    def constant(name: str) -> float:
        if not allow_nonfinite:
            raise error(f"{path}: {name} is not a number this {what} may hold")
        return float(name.replace("Infinity", "inf"))

    try:
        return json.loads(text, object_pairs_hook=_pairs_no_duplicates(path, what, error),
                          parse_constant=constant)
    except json.JSONDecodeError as exc:
        if not text.strip():
            raise error(f"{path}: empty, not a {what}") from None
        if exc.pos >= len(text.rstrip()):
            raise error(f"{path}: truncated (the JSON ends at line {exc.lineno} before it is "
                        f"complete), not a complete {what}") from None
        raise error(f"{path}: not valid JSON at line {exc.lineno} column {exc.colno}: "
                    f"{exc.msg}") from None
    except RecursionError:
        raise error(f"{path}: JSON nested too deeply, not a {what}") from None
    except error:
        raise
    except ValueError as exc:  # e.g. an integer of more digits than Python converts
        raise error(f"{path}: not a {what}: {_one_line(exc)}") from None


def read_json_object(path: str | Path, what: str = "JSON file",
                     error: type[Exception] = DataFileError,
                     allow_nonfinite: bool = True) -> dict:
    """The JSON object in ``path`` (:func:`read_text`, :func:`parse_json`); anything else at
    the top level (a list, a number) is one line."""
    data = parse_json(read_text(path, what, error), path, what, error, allow_nonfinite)
    if not isinstance(data, dict):
        raise error(f"{path}: holds a JSON {type(data).__name__}, not an object; not a {what}")
    return data


def read_csv_rows(path: str | Path, columns: Sequence[str], what: str = "CSV file",
                  error: type[Exception] = DataFileError,
                  optional: Sequence[str] = ()) -> list[dict[str, str]]:
    """The rows of a CSV file with a header, as dicts of strings.

    ``columns`` must all be in the header (``optional`` ones may be missing and read as
    ``""``); a row with a different number of fields than the header, an unterminated quote
    or a NUL byte is one line naming the file and the line.
    """
    path = Path(path)
    text = read_text(path, what, error)
    reader = csv.reader(io.StringIO(text, newline=""), strict=True)
    try:
        rows = list(reader)
    except csv.Error as exc:
        raise error(f"{path}: malformed CSV at line {reader.line_num}: {_one_line(exc)}"
                    ) from None
    if not rows:
        raise error(f"{path}: empty, not a {what} (no header line)")
    head = rows[0]
    if len(set(head)) != len(head):
        raise error(f"{path}: header names a column twice")
    missing = [c for c in columns if c not in head and c not in optional]
    if missing:
        raise error(f"{path}: missing columns {missing}")
    out = []
    for n, r in enumerate(rows[1:], start=2):
        if len(r) != len(head):
            raise error(f"{path}: row {n} has {len(r)} fields, the header {len(head)}")
        d = dict(zip(head, r, strict=True))
        out.append({c: d.get(c, "") for c in columns})
    return out


def non_finite(value: Any, where: str = "", depth: int = 0) -> str | None:
    """The path (``key``, ``key[3]``, ``key['a']``) of the first NaN or infinite float in
    ``value`` (nested lists and dicts), or None."""
    if isinstance(value, float):
        return where if not math.isfinite(value) else None
    if depth > 50:
        return None
    if isinstance(value, list | tuple):
        for i, v in enumerate(value):
            hit = non_finite(v, f"{where}[{i}]", depth + 1)
            if hit is not None:
                return hit
    elif isinstance(value, dict):
        for k, v in value.items():
            hit = non_finite(v, f"{where}[{k!r}]", depth + 1)
            if hit is not None:
                return hit
    elif hasattr(value, "dtype") and hasattr(value, "tolist"):  # numpy scalars and arrays
        return non_finite(value.tolist(), where, depth + 1)
    return None
