"""``--set key=value`` parsed by the config field's type, and the fields listed with their docs.

A value is read by the type of the dataclass field it sets (:func:`typing.get_type_hints`),
before any trial runs; every error is one line naming the field, its type and the value:

* ``bool``: only ``true`` / ``false`` (any case);
* ``int``: a whole number in the int64 range; a field whose default is >= 0 (a count, a size,
  an index) takes no negative value; field metadata ``min`` / ``max`` narrow the range;
* ``float``: a finite number (an int is taken as a float; ``nan``, ``inf`` and values that
  overflow are refused);
* ``str``: the text as given (a quoted Python string literal is unquoted); ``pathlib`` paths
  likewise; an ``Enum`` by member name or value; ``Literal[...]`` one of its values;
* ``tuple`` / ``list``: a Python literal; ``tuple[X, ...]`` and ``tuple[X, Y]`` check each
  element by its type; a bare ``tuple`` checks each element by the type of the default's
  element at the same place (all elements alike: any length; mixed: the default's length);
* ``X | None``: ``none`` for None, else ``X``;
* a nested dataclass: set its fields with a dotted key, ``--set vo.v_max=1.2``.

:func:`describe_fields` gives each field's type, default and a one-line description from the
field's metadata (``doc`` or ``help``) or the class docstring's ``Attributes`` section
(numpy style, ``name : type`` then an indented description, or ``a, b : description``),
falling back to the type.
"""

from __future__ import annotations

import ast
import dataclasses
import enum
import math
import re
import types
import typing
from pathlib import PurePath
from typing import Any

INT_RANGE = (-(2 ** 63), 2 ** 63 - 1)
_NONE_TEXT = {"none", "null"}


class SettingError(ValueError):
    """A ``--set`` that names no field or gives a value the field's type does not take."""


def _hints(cls: type) -> dict[str, Any]:
    try:
        return typing.get_type_hints(cls)
    except Exception:  # noqa: BLE001 - an annotation that does not resolve: use the defaults
        return {f.name: f.type for f in dataclasses.fields(cls)}


def _default(f: dataclasses.Field) -> Any:
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
        try:
            return f.default_factory()  # type: ignore[misc]
        except Exception:  # noqa: BLE001
            return None
    return None


def _plain(v: Any) -> Any:
    """numpy scalars as Python scalars (a default like ``np.float64(0.1)``)."""
    return v.item() if hasattr(v, "item") and hasattr(v, "dtype") and getattr(
        v, "ndim", 1) == 0 else v


def type_text(hint: Any, default: Any = None) -> str:
    """A short name of a field's type, e.g. ``int``, ``float | None``, ``tuple[float, ...]``."""
    if hint is type(None):
        return "None"
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        return " | ".join(type_text(a) for a in typing.get_args(hint))
    if origin is typing.Literal:
        return "one of " + ", ".join(repr(a) for a in typing.get_args(hint))
    if hint is tuple and isinstance(default, tuple) and default:
        kinds = [type(_plain(x)).__name__ for x in default]
        return f"tuple[{kinds[0]}, ...]" if len(set(kinds)) == 1 else f"tuple[{', '.join(kinds)}]"
    if origin in (tuple, list):
        args = typing.get_args(hint)
        inner = ", ".join("..." if a is Ellipsis else type_text(a) for a in args)
        return f"{origin.__name__}[{inner}]" if args else origin.__name__
    if isinstance(hint, type) and issubclass(hint, enum.Enum):
        return f"{hint.__name__} (one of {', '.join(m.name for m in hint)})"
    if isinstance(hint, type):
        return hint.__name__
    return str(hint).replace("typing.", "")


def _is_count(f: dataclasses.Field, default: Any) -> bool:
    d = _plain(default)
    return type(d) is int and d >= 0


def _bounds(f: dataclasses.Field, default: Any) -> tuple[int, int]:
    lo, hi = INT_RANGE
    if _is_count(f, default):
        lo = 0
    meta = f.metadata or {}
    lo = meta.get("min", lo)
    hi = meta.get("max", hi)
    return lo, hi


def _literal(text: str) -> Any:
    try:
        return ast.literal_eval(text.strip())
    except (ValueError, SyntaxError, TypeError, MemoryError, RecursionError):
        return text


class _Bad(Exception):
    """A value the type does not take; the message says why (without the field)."""


def _coerce(value: Any, text: str | None, hint: Any, default: Any,
            f: dataclasses.Field | None, where: str) -> Any:
    """``value`` (already a Python value; ``text`` the raw text, when there is one) as ``hint``.
    """
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (typing.Union, types.UnionType):
        if (value is None or (isinstance(text, str) and text.strip().lower() in _NONE_TEXT)) \
                and type(None) in args:
            return None
        errors = []
        for a in args:
            if a is type(None):
                continue
            try:
                return _coerce(value, text, a, default if default is not None else None, f,
                               where)
            except _Bad as exc:
                errors.append(str(exc))
        raise _Bad("; ".join(errors) or "not None")
    if origin is typing.Literal:
        for a in args:
            if value == a and type(value) is type(a):
                return a
            if isinstance(a, str) and text is not None and text.strip() == a:
                return a
        raise _Bad(f"not one of {', '.join(repr(a) for a in args)}")
    if hint is bool:
        if isinstance(value, bool):
            return value
        if isinstance(value, str) and value.strip().lower() in ("true", "false"):
            return value.strip().lower() == "true"
        raise _Bad("only true or false")
    if hint is int:
        if type(value) is not int:
            what = "not a whole number" if isinstance(value, float | str) else "not an int"
            raise _Bad(what)
        lo, hi = _bounds(f, default) if f is not None else INT_RANGE
        if not lo <= value <= hi:
            why = ("a count, so not negative" if lo == 0 and value < 0 else
                   f"outside [{lo}, {hi}]")
            raise _Bad(why)
        return value
    if hint is float:
        if isinstance(value, str) and value.strip().lower().lstrip("+-") in (
                "nan", "inf", "infinity"):
            raise _Bad("not a finite number")
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise _Bad("not a number")
        try:
            x = float(value)
        except OverflowError:
            raise _Bad("too large for a float") from None
        if not math.isfinite(x):
            raise _Bad("not a finite number")
        meta = (f.metadata or {}) if f is not None else {}
        if ("min" in meta and x < meta["min"]) or ("max" in meta and x > meta["max"]):
            raise _Bad(f"outside [{meta.get('min', '-inf')}, {meta.get('max', 'inf')}]")
        return x
    if hint is str:
        return value if isinstance(value, str) else (text if text is not None else str(value))
    if isinstance(hint, type) and issubclass(hint, PurePath):
        return hint(value if isinstance(value, str) else text)
    if isinstance(hint, type) and issubclass(hint, enum.Enum):
        for m in hint:
            if (isinstance(value, str) and value in (m.name, m.value)) or value == m.value:
                return m
        raise _Bad(f"not one of {', '.join(m.name for m in hint)}")
    if hint in (tuple, list) or origin in (tuple, list):
        return _sequence(value, hint, default, where)
    if dataclasses.is_dataclass(hint):
        raise _Bad("a group of fields; set one of them with a dotted key")
    return value if text is None else _literal(text)


def _sequence(value: Any, hint: Any, default: Any, where: str) -> Any:
    kind = typing.get_origin(hint) or hint
    if not isinstance(value, tuple | list):
        raise _Bad(f"not a {kind.__name__} (write it as a Python literal, e.g. (1.0, 2.0))")
    args = typing.get_args(hint)
    if args and args[-1] is Ellipsis:
        elems = [args[0]] * len(value)
    elif args:
        if len(args) != len(value):
            raise _Bad(f"needs {len(args)} elements, got {len(value)}")
        elems = list(args)
    elif isinstance(default, tuple | list) and default:
        kinds = [type(_plain(x)) for x in default]
        if len(set(kinds)) == 1:
            elems = [kinds[0]] * len(value)
        elif len(value) != len(default):
            raise _Bad(f"needs {len(default)} elements, got {len(value)}")
        else:
            elems = kinds
    else:
        return kind(value)
    if not value:
        return kind(value)
    out = []
    for k, (v, h) in enumerate(zip(value, elems, strict=True)):
        try:
            out.append(_coerce(v, None, h, None, None, where))
        except _Bad as exc:
            raise _Bad(f"element {k} ({v!r}): {exc}") from None
    return kind(out)


def _field_of(cls: type, name: str) -> dataclasses.Field | None:
    return next((f for f in dataclasses.fields(cls) if f.name == name), None)


def parse_setting(config: Any, key: str, text: str) -> Any:
    """The value ``text`` gives field ``key`` (dotted for a nested dataclass) of ``config``."""
    obj = config
    parts = key.split(".")
    for p in parts[:-1]:
        f = _field_of(type(obj), p) if dataclasses.is_dataclass(obj) else None
        if f is None or not dataclasses.is_dataclass(getattr(obj, p)):
            raise SettingError(f"--set {key}: {type(obj).__name__} has no group of fields "
                               f"{p!r}")
        obj = getattr(obj, p)
    cls = type(obj)
    name = parts[-1]
    f = _field_of(cls, name)
    if f is None:
        names = ", ".join(sorted(x.name for x in dataclasses.fields(cls)))
        raise SettingError(f"--set {key}: {cls.__name__} has no field {name!r}; fields: {names}")
    hint = _hints(cls).get(name, f.type)
    default = _plain(getattr(obj, name))
    if hint in (typing.Any, object):
        hint = type(default) if default is not None else typing.Any
    tt = type_text(hint, default)
    if dataclasses.is_dataclass(default):
        subs = ", ".join(f"{key}.{x.name}" for x in dataclasses.fields(default))
        raise SettingError(f"--set {key}: {cls.__name__}.{name} is a group of fields "
                           f"({type(default).__name__}); set one of them: {subs}")
    value = _literal(text)
    try:
        return _coerce(value, text, hint, default, f, key)
    except _Bad as exc:
        extra = (" >= 0" if hint is int and _is_count(f, default)
                 and "min" not in (f.metadata or {}) else "")
        raise SettingError(f"--set {key}={_short(text)}: {cls.__name__}.{name} is "
                           f"{_article(tt)}{extra}; {exc}") from None


def _article(tt: str) -> str:
    if tt.startswith(("one of", "tuple", "list")):
        return tt
    return f"an {tt}" if tt[0] in "aeiou" else f"a {tt}"


def _short(text: str, n: int = 60) -> str:
    text = " ".join(text.split())
    return text if len(text) <= n else text[:n - 3] + "..."


def with_settings(config: Any, settings) -> Any:
    """``config`` with each ``key=value`` of ``settings`` replaced, parsed by the field's type
    (:func:`parse_setting`); the config's own checks (``__post_init__``) then run. Any problem
    is one :class:`SettingError` line."""
    changes: dict[str, Any] = {}
    for item in settings:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise SettingError(f"--set {item!r}: expected key=value")
        if not dataclasses.is_dataclass(config):
            raise SettingError(f"--set: the config of this trial ({type(config).__name__}) has "
                               "no fields to set")
        changes[key] = parse_setting(config, key, text)
    if not changes:
        return config
    try:
        return _replace(config, changes)
    except (TypeError, ValueError) as exc:
        raise SettingError(f"--set: {' '.join(str(exc).split())}") from None


def _replace(config: Any, changes: dict[str, Any]) -> Any:
    top: dict[str, Any] = {}
    nested: dict[str, dict[str, Any]] = {}
    for key, v in changes.items():
        head, dot, rest = key.partition(".")
        if dot:
            nested.setdefault(head, {})[rest] = v
        else:
            top[head] = v
    for head, sub in nested.items():
        top[head] = _replace(getattr(config, head), sub)
    return dataclasses.replace(config, **top)


# ------------------------------------------------------------------------------ --show-config
_ATTR = re.compile(r"^(?P<names>[A-Za-z_][\w]*(?:\s*,\s*[A-Za-z_][\w]*)*)\s*:\s*(?P<rest>.*)$")


def docstring_attributes(cls: type) -> dict[str, str]:
    """``{field: one-line description}`` from the numpy-style ``Attributes`` (or
    ``Parameters``) section of ``cls``'s docstring: the first sentence of the indented text
    under ``name : type`` (or the text after the colon when nothing is indented under it)."""
    lines = (cls.__doc__ or "").expandtabs().splitlines()
    entries: list[tuple[list[str], str, list[str]]] = []  # (names, after the colon, body)
    in_section, base = False, None
    for i, line in enumerate(lines):
        s = line.strip()
        underline = i + 1 < len(lines) and len(lines[i + 1].strip()) >= 3 and set(
            lines[i + 1].strip()) == {"-"}
        if underline:
            in_section, base = s in ("Attributes", "Parameters"), None
            continue
        if not in_section or not s or set(s) == {"-"}:
            continue
        indent = len(line) - len(line.lstrip())
        m = _ATTR.match(s)
        if m and (base is None or indent <= base):
            base = indent if base is None else base
            entries.append(([n.strip() for n in m["names"].split(",")], m["rest"].strip(), []))
        elif entries and base is not None and indent > base:
            entries[-1][2].append(s)
    out: dict[str, str] = {}
    for names, rest, body in entries:
        text = " ".join(body) if body else rest
        first = re.split(r"(?<=[a-z)]\.)\s+(?=[A-Z])", text, maxsplit=1)[0]
        for n in names:
            out[n] = _short(first, 110)
    return {k: v for k, v in out.items() if v}


def describe_fields(config: Any, prefix: str = "") -> list[tuple[str, str, str, str]]:
    """``(field, type, default, description)`` of every field of ``config`` (nested dataclass
    fields with dotted names)."""
    cls = type(config)
    hints = _hints(cls)
    docs = docstring_attributes(cls)
    rows = []
    for f in dataclasses.fields(cls):
        default = getattr(config, f.name)
        if dataclasses.is_dataclass(default) and not isinstance(default, type):
            rows += describe_fields(default, f"{prefix}{f.name}.")
            continue
        hint = hints.get(f.name, f.type)
        tt = type_text(hint, _plain(default))
        meta = f.metadata or {}
        desc = meta.get("doc") or meta.get("help") or docs.get(f.name) or f"({tt})"
        desc = " ".join(str(desc).split())
        if hint is int and _is_count(f, default):
            tt += " >= 0"
        rows.append((prefix + f.name, tt, _shown(_plain(default)), desc))
    return rows


def _shown(v: Any) -> str:
    from repro.runner.keys import REPO_TAG, _in_repo

    if isinstance(v, str):
        v = _in_repo(v).replace(REPO_TAG + "/", "")
    text = repr(v) if not isinstance(v, tuple) else repr(tuple(_plain(x) for x in v))
    return _short(text, 40)
