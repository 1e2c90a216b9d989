"""Constants, the error type, one-line messages and typed field checks for world specs."""

from __future__ import annotations

import contextlib
import gc
import json
import math
import numbers
import re
from typing import Any, NoReturn

TEXTURES = ("plain", "stripes", "checker", "noise", "bricks")
SHAPES = ("box", "circle")
WALL_KINDS = ("wall",)
POSTER_KINDS = ("poster",)
OBJECT_KINDS = ("object", "box", "pillar", "car", "desk", "table", "chair", "shelf", "cabinet",
                "plant", "kiosk", "bench")
TOP_KEYS = {
    "name", "dt", "ceiling_height", "light_radius", "wall_height", "walls", "polylines", "doors",
    "lights", "posters", "objects", "map_points", "people", "meta", "floor_color",
    "ceiling_color", "seed",
}

COORD_MAX = 1e4
MIN_LENGTH = 1e-6
HEIGHT_MAX = 100.0
RADIUS_MAX = 50.0
SIZE_MAX = 100.0
ANGLE_MAX = 2 * math.pi
SPEED_MAX = 10.0
DT_MAX = 1.0
SEED_MAX = 2**63 - 1
COUNT_MAX = 100_000
MAP_POINTS_MAX = 1_000_000
WALLS_MAX = 1_000_000
ITEMS_MAX = 100_000
PEOPLE_MAX = 10_000
GOALS_MAX = 1_000
NAME_MAX = 100
META_DEPTH_MAX = 64
FILE_BYTES_MAX = 256 * 2**20
DEFAULT_MAP_Z = (0.2, 2.0)


class WorldSpecError(ValueError):
    """A world specification is malformed; the message is one line: ``file: field: problem``."""


@contextlib.contextmanager
def gc_paused():
    """Pause Python's cyclic garbage collector while a large world is read or built.

    Bulk loading allocates hundreds of thousands of objects that all stay alive; every
    collection the allocations trigger walks them again, which was half the time of loading
    a world with 100,000 walls. Only the timing changes, never a result.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


# ------------------------------------------------------------------------------ messages
def one_line(text: str) -> str:
    """``text`` with every non-printable character (newlines, surrogates ...) escaped."""
    if text.isprintable():
        return text
    return "".join(ch if ch.isprintable() else ch.encode("unicode_escape").decode("ascii")
                   for ch in text)


def _jtype(value: Any) -> str:
    if isinstance(value, bool):
        return "boolean"
    if value is None:
        return "null"
    if isinstance(value, str):
        return "string"
    if isinstance(value, numbers.Real):
        return "number"
    if isinstance(value, list | tuple):
        return "list"
    if isinstance(value, dict):
        return "object"
    return type(value).__name__


def show(value: Any, limit: int = 60) -> str:
    """A short, one-line, JSON-like rendering of ``value`` for error messages."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, numbers.Integral) and int(value).bit_length() > 200:
        try:
            return f"an integer of {len(str(abs(int(value))))} digits"
        except ValueError:  # beyond Python's int-string conversion limit
            return f"an integer of about {int(int(value).bit_length() * 0.30103) + 1} digits"
    if isinstance(value, float):
        text = repr(value)
    elif isinstance(value, list | tuple) and len(value) > 8:
        return f"a list of {len(value)} items"
    elif isinstance(value, dict) and len(value) > 8:
        return f"an object with {len(value)} fields"
    else:
        try:
            text = json.dumps(value, default=repr)
        except (ValueError, TypeError, RecursionError):
            text = f"a {type(value).__name__}"
    return text if len(text) <= limit else text[: limit - 3] + "..."


def describe(value: Any) -> str:
    return "null" if value is None else f"{_jtype(value)} {show(value)}"


def key_text(key: Any) -> str:
    if isinstance(key, str) and re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]{0,39}", key):
        return key
    return show(key, 40)


# ------------------------------------------------------------------------------ checker
class Checker:
    """Typed field checks; each failure raises one :class:`WorldSpecError` line."""

    def __init__(self, source: str):
        self.source = source
        self.names: dict[str, str] = {}

    def fail(self, field: str, problem: str) -> NoReturn:
        raise WorldSpecError(one_line(f"{self.source}: {field}: {problem}"))

    def number(self, value: Any, field: str, lo: float | None = None, hi: float | None = None,
               *, lo_open: bool = False) -> float:
        kind = type(value)
        if kind is not float and kind is not int:  # (exact types first: ABC checks are slow)
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                self.fail(field, f"expected a number, got {describe(value)}")
            value = int(value) if isinstance(value, numbers.Integral) else float(value)
        if type(value) is int:
            if abs(value) > 2**53:  # too large for the checks below (and for a float)
                self.fail(field, f"must be in [{lo:g}, {hi:g}], got {show(value)}")
        elif not math.isfinite(value):
            self.fail(field, f"expected a finite number, got {show(value)}")
        if lo is not None and (value <= lo if lo_open else value < lo):
            self.fail(field, f"must be {'>' if lo_open else '>='} {lo:g}, got {show(value)}")
        if hi is not None and value > hi:
            self.fail(field, f"must be <= {hi:g}, got {show(value)}")
        return float(value)

    def whole(self, value: Any, field: str, lo: int, hi: int) -> int:
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or (
                not isinstance(value, numbers.Integral)
                and not (math.isfinite(value) and value == int(value))):
            self.fail(field, f"expected a whole number, got {describe(value)}")
        if not lo <= value <= hi:
            self.fail(field, f"must be a whole number in [{lo}, {hi}], got {show(value)}")
        return int(value)

    def boolean(self, value: Any, field: str) -> bool:
        if not isinstance(value, bool):
            self.fail(field, f"expected true or false, got {describe(value)}")
        return value

    def name(self, value: Any, field: str) -> str:
        if not isinstance(value, str):
            self.fail(field, f"expected a name (a string), got {describe(value)}")
        if not 1 <= len(value) <= NAME_MAX or not value.isprintable():
            self.fail(field, f"a name must be 1 to {NAME_MAX} printable characters, "
                             f"got {show(value)}")
        return value

    def register(self, name: str, field: str, owner: str, given: bool = True,
                 derived: str = "") -> None:
        """Claim ``name`` for ``owner``; names are unique across all kinds of item.

        ``derived`` describes a name the builder makes from the entry's (e.g. "of its face").
        """
        prev = self.names.get(name)
        if prev is not None:
            self.fail(field, f"duplicate name {show(name)}{' ' + derived if derived else ''} "
                             f"(already used by {prev})"
                             + ("" if given else "; this entry has it by default, name it"))
        self.names[name] = owner

    def point(self, value: Any, field: str, dim: int = 2) -> list[float]:
        if (type(value) is not list and not isinstance(value, list | tuple)) or len(value) != dim:
            self.fail(field, f"expected a list of {dim} numbers, got {describe(value)}")
        out = []
        for v in value:  # fast path for plain numbers in range (NaN fails the comparison)
            if (type(v) is float or type(v) is int) and -COORD_MAX <= v <= COORD_MAX:
                out.append(float(v))
            else:
                return [self.number(v, f"{field}[{i}]", -COORD_MAX, COORD_MAX)
                        for i, v in enumerate(value)]
        return out

    def color(self, value: Any, field: str) -> list[int]:
        if not isinstance(value, list | tuple) or len(value) != 3:
            self.fail(field, f"expected [r, g, b] with whole numbers 0..255, got {describe(value)}")
        out = []
        for i, v in enumerate(value):
            if type(v) is int and 0 <= v <= 255:
                out.append(v)
                continue
            if (isinstance(v, bool) or not isinstance(v, numbers.Real)
                    or not (isinstance(v, numbers.Integral) or math.isfinite(v))
                    or not 0 <= v <= 255 or v != int(v)):
                self.fail(f"{field}[{i}]",
                          f"colour channel must be a whole number in 0..255, got {describe(v)}")
            out.append(int(v))
        return out

    def listof(self, value: Any, field: str, max_len: int) -> list:
        if not isinstance(value, list | tuple):
            self.fail(field, f"expected a list, got {describe(value)}")
        if len(value) > max_len:
            self.fail(field, f"at most {max_len} entries, got {len(value)}")
        return value

    def obj(self, value: Any, field: str, allowed: set[str], required: tuple[str, ...] = ()
            ) -> dict:
        if not isinstance(value, dict):
            self.fail(field, f"expected an object, got {describe(value)}")
        for key in value:
            if key not in allowed:
                self.fail(f"{field}.{key_text(key)}",
                          f"unknown field (allowed: {', '.join(sorted(allowed))})")
        for key in required:
            if key not in value:
                self.fail(f"{field}.{key}", "missing required field")
        return value

    def choice(self, value: Any, field: str, options: tuple[str, ...]) -> str:
        if not isinstance(value, str) or value not in options:
            self.fail(field, f"must be one of {', '.join(options)}, got {describe(value)}")
        return value

    def segment(self, a: list[float], b: list[float], field: str) -> None:
        if math.hypot(b[0] - a[0], b[1] - a[1]) < MIN_LENGTH:
            self.fail(field, f"segment has zero length (a == b, or closer than {MIN_LENGTH:g} m)")

    def span(self, bottom: float, height: float, field: str, top: str = "height") -> None:
        if bottom >= height:
            self.fail(f"{field}.bottom", f"bottom {bottom:g} must be below {top} {height:g}")
