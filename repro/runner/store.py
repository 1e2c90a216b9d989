"""The results file of a sweep: a CSV that says what it holds and proves it is whole.

Layout (version 1), UTF-8 text::

    #repro-results v1 {"columns": [{"name": "trial_fn", "type": "str"}, ...]}
    trial_fn,config_hash,root_seed,trial,seed,trial_row,trial_rows,x,k,row_crc
    tests.t.noisy,9f2c...,0,0,1234567,0,1,2.0417,1,5d0c2a1e
    ...
    #end {"rows": 6, "sha256": "..."}

* The first line names the format and gives every column a type: ``int``, ``float``,
  ``bool``, ``str``, or ``any`` (mixed types, each cell tagged ``i:``, ``f:``, ``b:``, ``s:``).
* Key columns first: the trial function, the config hash, the root seed, the trial index and
  its seed (see :mod:`repro.runner.keys`), then the row's place in its trial (``trial_row`` of
  ``trial_rows``; a trial that returned no rows leaves one marker row with ``trial_rows`` 0).
* Cells: ints in decimal; floats by ``repr`` (shortest text that reads back to the same
  double), a NaN with other bits than Python's as ``nan:0x<64 bits>``; bools ``true`` /
  ``false``; strings as they are. ``\\N`` is None and ``\\A`` a column the row does not have;
  a string that starts with a backslash gets one more, so ``"NA"``, ``"None"``, ``"nan"``,
  ``""`` and ``"\\N"`` are all read back as the strings they were.
* Columns after the key: the union over all rows, in order of first appearance (rows of
  each sweep by trial). A row's values and types come back exactly, its columns in this order.
* ``row_crc``: CRC-32 of the row's cells. The last line counts the rows and holds the SHA-256
  of every byte before it, so a file cut short, edited or damaged is refused, never misread.
* Limits, checked when a row is stored (so that nothing is written that cannot be read back)
  and again when a file is read, before any number in it is used: a cell holds at most
  :data:`MAX_CELL` characters (a string value at most ``MAX_CELL - 3``, room for its escape
  and type tag) and a column name at most :data:`MAX_NAME`; a file has at most
  :data:`MAX_COLUMNS` columns and :data:`MAX_ROWS` rows and is at most :data:`MAX_BYTES`
  bytes (the reader never reads more than the size the file has when it is opened); a trial
  index is below :data:`repro.runner.keys.MAX_TRIALS`, a seed below 2**32, a root seed
  below 2**64.

The file is always rewritten whole through a temporary file and a rename, under an exclusive
``fcntl`` lock on ``.<name>.lock`` beside it (the lock :func:`repro.reference.update_claims`
uses), so a reader sees the old file or the new one and two sweeps never interleave.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import re
import struct
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from repro.runner.keys import MAX_TRIALS, trial_seed
from repro.runner.outfile import (  # noqa: F401  (the file itself: its lock, atomic writes)
    ResultsFileError,
    ResultsLockedError,
    check_out,
    lock_path,
    locked,
    write_atomic,
    write_csv_atomic,
)

MAGIC = "#repro-results v1 "
END = "#end "
KEY_COLUMNS = ("trial_fn", "config_hash", "root_seed", "trial", "seed")
ROW_COLUMNS = ("trial_row", "trial_rows")
CRC_COLUMN = "row_crc"
RESERVED = frozenset(KEY_COLUMNS + ROW_COLUMNS + (CRC_COLUMN,))
_FIXED_TYPES = {"trial_fn": "str", "config_hash": "str", "root_seed": "int", "trial": "int",
                "seed": "int", "trial_row": "int", "trial_rows": "int"}
TYPES = ("int", "float", "bool", "str", "any")
_TAG = {"int": "i", "float": "f", "bool": "b", "str": "s"}
_UNTAG = {v: k for k, v in _TAG.items()}
NULL, ABSENT = "\\N", "\\A"
_CANON_NAN = struct.pack("<d", float("nan"))
_INT = re.compile(r"-?(0|[1-9][0-9]*)\Z")
_UTF8 = ("utf-8", "surrogatepass")
#: characters of one cell; of a column name (the reader's csv field limit is set to match)
MAX_CELL, MAX_NAME = 100_000, 1_000
#: columns, rows and bytes of one results file
MAX_COLUMNS, MAX_ROWS, MAX_BYTES = 10_000, 50_000_000, 4 * 1024 ** 3
#: digits of an int cell (Python converts at most 4300 by default)
MAX_INT_DIGITS = 4_000
_SHA256 = re.compile(r"[0-9a-f]{64}\Z")


@dataclass(frozen=True)
class SweepKey:
    """What a sweep is: trial function, config hash and root seed (the trial index and seed
    complete the key of each row)."""

    trial_fn: str
    config_hash: str
    root_seed: int


# ------------------------------------------------------------------------------ cell values
def storable(value: Any, column: str) -> Any:
    """``value`` as the Python scalar it is stored as, or TypeError naming ``column``.

    None, bool, int, float and str are kept; numpy bools, integers, floats up to 64 bits and
    strings become the Python type (exactly: every float32 is a float64). Anything else
    (arrays, lists, objects, float128, IntEnum) cannot be written to a results file.
    """
    t = type(value)
    if value is None or t in (bool, float):
        return value
    if t in (int, str):
        return _fits(value, column)
    if isinstance(value, np.bool_ | np.integer | np.str_) or (
            isinstance(value, np.floating) and value.itemsize <= 8):
        return _fits(value.item(), column)
    raise TypeError(f"column {column!r}: a {t.__name__} cannot be stored in a results file "
                    f"(only None, bool, int, float and str; numpy scalars are converted)")


def _fits(v: Any, column: str) -> Any:
    """``v`` (an int or str), or ValueError if its cell would exceed the format's limits."""
    if type(v) is str and len(v) > MAX_CELL - 3:
        raise ValueError(f"column {column!r}: a string of {len(v)} characters is longer than "
                         f"a results file cell holds ({MAX_CELL - 3}); store a summary or a "
                         "file name instead")
    if type(v) is int and v.bit_length() > 3.32 * MAX_INT_DIGITS:
        raise ValueError(f"column {column!r}: an integer of {v.bit_length()} bits is more than "
                         f"a results file cell holds ({MAX_INT_DIGITS} digits)")
    return v


def _kind(v: Any) -> str | None:
    return None if v is None else {bool: "bool", int: "int", float: "float", str: "str"}[type(v)]


def _enc_float(x: float) -> str:
    if x != x:
        b = struct.pack("<d", x)
        return "nan" if b == _CANON_NAN else f"nan:0x{struct.unpack('<Q', b)[0]:016x}"
    return repr(x)


def _enc_value(v: Any, kind: str) -> str:
    if kind == "int":
        return str(v)
    if kind == "float":
        return _enc_float(v)
    if kind == "bool":
        return "true" if v else "false"
    return "\\" + v if v.startswith("\\") else v


def encode_cell(v: Any, col_type: str, absent: bool = False) -> str:
    """Text of one cell in a column of type ``col_type``."""
    if absent:
        return ABSENT
    if v is None:
        return NULL
    k = _kind(v)
    if col_type == "any":
        return f"{_TAG[k]}:{_enc_value(v, k)}"
    if k != col_type:
        raise TypeError(f"a {k} in a {col_type} column")
    return _enc_value(v, k)


class _BadCell(ValueError):
    pass


def _dec_value(s: str, kind: str) -> Any:
    if kind == "int":
        if len(s) > MAX_INT_DIGITS + 1 or not _INT.match(s):
            raise _BadCell(f"{s[:40]!r} is not an int of at most {MAX_INT_DIGITS} digits")
        return int(s)
    if kind == "float":
        if s.startswith("nan:0x") and len(s) == 22:
            try:
                x = struct.unpack("<d", struct.pack("<Q", int(s[6:], 16)))[0]
            except ValueError:
                raise _BadCell(f"{s!r} is not a float") from None
            if math.isnan(x):
                return x
            raise _BadCell(f"{s!r} is not a NaN")
        try:
            x = float(s)
        except ValueError:
            raise _BadCell(f"{s!r} is not a float") from None
        if _enc_float(x) != s:
            raise _BadCell(f"{s!r} is not a float as this format writes them")
        return x
    if kind == "bool":
        if s not in ("true", "false"):
            raise _BadCell(f"{s!r} is not true or false")
        return s == "true"
    if s.startswith("\\"):
        if not s.startswith("\\\\"):
            raise _BadCell(f"{s!r}: unknown escape")
        return s[1:]
    return s


_MISSING = object()


def decode_cell(s: str, col_type: str) -> Any:
    """Value of one cell (``_MISSING`` for an absent column); ValueError if malformed."""
    if s == ABSENT:
        return _MISSING
    if s == NULL:
        return None
    if col_type == "any":
        tag, sep, rest = s.partition(":")
        if not sep or tag not in _UNTAG:
            raise _BadCell(f"{s!r} has no type tag")
        return _dec_value(rest, _UNTAG[tag])
    return _dec_value(s, col_type)


def _crc(cells: list[str]) -> str:
    return f"{zlib.crc32(json.dumps(cells).encode(*_UTF8)):08x}"


# ------------------------------------------------------------------------------ the store
@dataclass
class _Entry:
    """One finished trial: its seed, its rows, and what they need of the schema."""

    seed: int
    rows: list[dict]
    columns: tuple[str, ...] = ()
    kinds: dict[str, set] = field(default_factory=dict)
    lines: tuple | None = None  # (schema, encoded lines) cache

    def __post_init__(self):
        cols: dict[str, None] = {}
        for r in self.rows:
            for c, v in r.items():
                cols.setdefault(c)
                k = _kind(v)
                if k is not None:
                    self.kinds.setdefault(c, set()).add(k)
        self.columns = tuple(cols)


class ResultsStore:
    """Rows of every key in a results file, by ``(key, trial index)``, in memory."""

    def __init__(self) -> None:
        self._entries: dict[tuple[SweepKey, int], _Entry] = {}

    def __len__(self) -> int:
        return len(self._entries)

    def put(self, key: SweepKey, index: int, seed: int, rows: list[dict]) -> None:
        """Record the result rows of trial ``index`` (dicts of storable scalars whose column
        names are strings other than the key columns)."""
        for r in rows:
            bad = [c for c in r if not isinstance(c, str) or c in RESERVED]
            if bad:
                raise ValueError(f"trial {index}: column name {bad[0]!r} is not a string or is "
                                 f"reserved for the key")
            long = [c for c in r if len(c) > MAX_NAME]
            if long:
                raise ValueError(f"trial {index}: a column name of {len(long[0])} characters "
                                 f"is longer than a results file allows ({MAX_NAME})")
        self._entries[(key, index)] = _Entry(seed, [{c: storable(v, c) for c, v in r.items()}
                                                    for r in rows])

    def finished(self, key: SweepKey) -> dict[int, tuple[int, list[dict]]]:
        """``{trial index: (seed, rows)}`` of ``key``."""
        return {i: (e.seed, e.rows) for (k, i), e in self._entries.items() if k == key}

    def keys(self) -> list[SweepKey]:
        return list(dict.fromkeys(k for k, _ in self._entries))

    def _ordered(self) -> list[tuple[SweepKey, int, _Entry]]:
        order = {k: n for n, k in enumerate(self.keys())}
        items = sorted(self._entries.items(), key=lambda kv: (order[kv[0][0]], kv[0][1]))
        return [(k, i, e) for (k, i), e in items]

    def schema(self) -> list[tuple[str, str]]:
        """``[(column, type)]``: key columns, then result columns by first appearance."""
        cols: dict[str, set] = {}
        for _, _, e in self._ordered():
            for c in e.columns:
                cols.setdefault(c, set()).update(e.kinds.get(c, ()))
        res = [(c, next(iter(k)) if len(k) == 1 else "any") for c, k in cols.items()]
        return ([(c, _FIXED_TYPES[c]) for c in KEY_COLUMNS + ROW_COLUMNS] + res
                + [(CRC_COLUMN, "crc32")])

    def to_text(self) -> str:
        schema = self.schema()
        sig = tuple(schema)
        res = schema[len(KEY_COLUMNS) + len(ROW_COLUMNS):-1]
        buf = io.StringIO()
        buf.write(MAGIC + json.dumps({"columns": [{"name": c, "type": t} for c, t in schema]},
                                     ensure_ascii=False) + "\n")
        _writerow(buf, [c for c, _ in schema])
        n = 0
        for key, index, e in self._ordered():
            if e.lines is None or e.lines[0] != sig:
                e.lines = (sig, _encode_entry(key, index, e, res))
            buf.write(e.lines[1])
            n += max(len(e.rows), 1)
        body = buf.getvalue()
        digest = hashlib.sha256(body.encode(*_UTF8)).hexdigest()
        return body + END + json.dumps({"rows": n, "sha256": digest}) + "\n"

    def write(self, path: str | Path) -> None:
        """Write the whole file atomically (temporary file, fsync, rename).

        A file that would exceed :data:`MAX_COLUMNS` or :data:`MAX_ROWS` is refused before
        anything is written; a write that fails (no space left, a file size limit, a
        read-only directory) is one :class:`ResultsFileError` line naming ``path``, the
        temporary file is removed and the old file is left as it was."""
        path = Path(path)
        n_cols = len(self.schema())
        n_rows = sum(max(len(e.rows), 1) for e in self._entries.values())
        if n_cols > MAX_COLUMNS or n_rows > MAX_ROWS:
            raise ResultsFileError(f"{path}: {n_rows} rows of {n_cols} columns is more than a "
                                   f"results file holds ({MAX_ROWS} rows, {MAX_COLUMNS} "
                                   "columns)")
        write_atomic(path, self.to_text().encode(*_UTF8), "results file")

    @classmethod
    def read(cls, path: str | Path) -> ResultsStore:
        """Parse and verify a results file; :class:`ResultsFileError` (one line) if it is not
        a complete, unchanged file of this format."""
        return _parse(Path(path))


def _writerow(buf: io.StringIO, cells: list[str]) -> None:
    # csv quotes a field holding "\n" but not one holding a lone "\r" when lines end in "\n"
    quoting = csv.QUOTE_ALL if any("\r" in c for c in cells) else csv.QUOTE_MINIMAL
    csv.writer(buf, lineterminator="\n", quoting=quoting).writerow(cells)


def _encode_entry(key: SweepKey, index: int, e: _Entry, res: list[tuple[str, str]]) -> str:
    buf = io.StringIO()
    head = [_enc_value(key.trial_fn, "str"), _enc_value(key.config_hash, "str"),
            str(key.root_seed), str(index), str(e.seed)]
    rows = e.rows if e.rows else [None]
    for j, r in enumerate(rows):
        cells = head + ([NULL, "0"] if r is None else [str(j), str(len(rows))])
        for c, t in res:
            cells.append(ABSENT if r is None or c not in r else encode_cell(r[c], t))
        _writerow(buf, cells + [_crc(cells)])
    return buf.getvalue()


# ------------------------------------------------------------------------------ reading
def _count_in(x: Any, top: int) -> bool:
    """``x`` is an int (not a bool) in ``[0, top]``."""
    return type(x) is int and 0 <= x <= top


def _json_line(text: str, bad, what: str) -> dict:
    try:
        v = json.loads(text)
    except (ValueError, RecursionError):
        raise bad(f"malformed {what}") from None
    if not isinstance(v, dict):
        raise bad(f"malformed {what}")
    return v


def _parse(path: Path) -> ResultsStore:
    def bad(msg: str) -> ResultsFileError:
        return ResultsFileError(f"{path}: {msg}")

    from repro.datafiles import read_bytes

    data = read_bytes(path, "results file", ResultsFileError, MAX_BYTES)
    if not data:
        raise bad("empty file, not a repro results file (delete it to start the sweep anew)")
    if not data.startswith(MAGIC.encode()):
        what = "binary data" if b"\0" in data[:4096] else "no '#repro-results v1' first line"
        raise bad(f"not a repro results file ({what}); it is left as it is: move it away or "
                  f"choose another out")
    try:
        text = data.decode(*_UTF8)
    except UnicodeDecodeError as exc:
        raise bad(f"not UTF-8 text at byte {exc.start}: damaged") from None
    cut = text.rfind("\n" + END)
    if cut < 0 or not text.endswith("\n"):
        raise bad("truncated: no complete '#end' line (the file was cut short)")
    body, end = text[:cut + 1], text[cut + 1 + len(END):-1]
    footer = _json_line(end, bad, "'#end' line")
    n_rows, digest = footer.get("rows"), footer.get("sha256")
    if set(footer) != {"rows", "sha256"} or not _count_in(n_rows, MAX_ROWS) \
            or not isinstance(digest, str) or not _SHA256.match(digest):
        raise bad("malformed '#end' line (expected a row count in [0, "
                  f"{MAX_ROWS}] and a SHA-256)")
    if hashlib.sha256(body.encode(*_UTF8)).hexdigest() != digest:
        raise bad("checksum mismatch: the file was changed or damaged after it was written")
    first, _, rest = body.partition("\n")
    head = _json_line(first[len(MAGIC):], bad, "header line")
    cols = head.get("columns")
    if set(head) != {"columns"} or not isinstance(cols, list) \
            or not 0 < len(cols) <= MAX_COLUMNS + 8 or not all(
                isinstance(c, dict) and set(c) == {"name", "type"} and isinstance(c["name"], str)
                and isinstance(c["type"], str) and len(c["name"]) <= MAX_NAME for c in cols):
        raise bad("malformed header line")
    schema = [(c["name"], c["type"]) for c in cols]
    names = [c for c, _ in schema]
    fixed = list(KEY_COLUMNS + ROW_COLUMNS)
    if (names[:len(fixed)] != fixed or names[-1:] != [CRC_COLUMN] or len(set(names)) != len(names)
            or any(t != _FIXED_TYPES[c] for c, t in schema[:len(fixed)])
            or any(t not in TYPES for _, t in schema[len(fixed):-1])):
        raise bad("header does not describe a results table of this format")
    limit = csv.field_size_limit()
    try:
        csv.field_size_limit(max(limit, MAX_CELL + 16))  # the limit the writer keeps to
        table = list(csv.reader(io.StringIO(rest), strict=True))
    except csv.Error as exc:
        raise bad(f"malformed CSV ({' '.join(str(exc).split())})") from None
    finally:
        csv.field_size_limit(limit)
    if not table or table[0] != names:
        raise bad("column names do not match the header")
    if len(table) - 1 != n_rows:
        raise bad(f"holds {len(table) - 1} rows, its end line says {n_rows}")
    groups: dict[tuple[SweepKey, int], list] = {}
    types = [t for _, t in schema]
    for n, cells in enumerate(table[1:], start=1):
        if len(cells) != len(names):
            raise bad(f"data row {n} has {len(cells)} fields, the header {len(names)} (ragged)")
        if _crc(cells[:-1]) != cells[-1]:
            raise bad(f"data row {n} fails its checksum")
        try:
            vals = [decode_cell(s, t) for s, t in zip(cells[:-1], types[:-1], strict=True)]
        except _BadCell as exc:
            raise bad(f"data row {n}: {exc}") from None
        fn, ch, root, index, seed, j, k = vals[:len(fixed)]
        if not (isinstance(fn, str) and isinstance(ch, str)
                and _count_in(root, 2 ** 64 - 1) and _count_in(index, MAX_TRIALS - 1)
                and _count_in(seed, 2 ** 32 - 1) and _count_in(k, n_rows)
                and (j is None if k == 0 else _count_in(j, k - 1))):
            raise bad(f"data row {n}: malformed key (a root seed, trial index, seed or row "
                      "number out of range)")
        row = {c: v for c, v in zip(names[len(fixed):-1], vals[len(fixed):], strict=True)
               if v is not _MISSING}
        groups.setdefault((SweepKey(fn, ch, root), index), []).append((seed, j, k, row))
    store = ResultsStore()
    for (key, index), rows in groups.items():
        k = rows[0][2]
        if len(rows) != max(k, 1):  # before a list of k rows is built
            raise bad(f"trial {index} of {key.trial_fn} (config {key.config_hash}, root seed "
                      f"{key.root_seed}): rows incomplete, repeated or out of order "
                      f"({len(rows)} rows, its rows say {k})")
        expect = [(None, 0)] if k == 0 else [(j, k) for j in range(k)]
        if [(j, kk) for _, j, kk, _ in rows] != expect or len({s for s, *_ in rows}) != 1:
            raise bad(f"trial {index} of {key.trial_fn} (config {key.config_hash}, root seed "
                      f"{key.root_seed}): rows incomplete, repeated or out of order")
        if rows[0][0] != trial_seed(key.root_seed, index):
            raise bad(f"trial {index} of {key.trial_fn}: seed {rows[0][0]} is not the one root "
                      f"seed {key.root_seed} gives")
        store.put(key, index, rows[0][0], [] if k == 0 else [r for *_, r in rows])
    return store


def read_results(path: str | Path) -> pd.DataFrame:
    """Every row of a results file with its key columns (all sweeps in it), as a DataFrame."""
    store = ResultsStore.read(path)
    rows = [{"trial_fn": k.trial_fn, "config_hash": k.config_hash, "root_seed": k.root_seed,
             "trial": i, "seed": e.seed, **r}
            for k, i, e in store._ordered() for r in e.rows]
    return pd.DataFrame(rows)
