"""The key of a sweep: which trial function, which config, which root seed (and the seeds).

Every row of a results file carries ``(trial_fn, config_hash, root_seed, trial, seed)``; the
first three are computed here. ``config_hash`` is a SHA-256 over a canonical text of the
config that does not depend on dict insertion order, on process, on ``PYTHONHASHSEED`` or on
numpy's print options (arrays are hashed by dtype, shape and bytes, not by their abbreviated
repr), so the same config hashes the same in every run and a different one differently.

Nor does it depend on where the repository is checked out: a path (a ``str`` or a
``pathlib`` path) inside the repository is spelled relative to it (``<repo>/data/worlds/
x.json``), so a results file copied into another checkout is resumed there.
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import hashlib
import math
import operator
import os
import types
from pathlib import Path, PurePath
from typing import Any

import numpy as np

#: hex digits kept of the SHA-256 of a config (64 bits).
HASH_DIGITS = 16
#: the most trials one sweep may have (its seeds are spawned up front)
MAX_TRIALS = 1_000_000
#: the repository whose paths are spelled relative to it (its real path, and as given)
_REPO = tuple(dict.fromkeys(str(p) for p in (Path(__file__).resolve().parents[2],
                                             Path(__file__).parents[2].absolute())))
REPO_TAG = "<repo>"


def _count(value: Any, name: str, minimum: int) -> int:
    if isinstance(value, bool):
        raise TypeError(f"{name} must be an integer, got {value!r}")
    try:
        n = operator.index(value)
    except TypeError:
        raise TypeError(f"{name} must be an integer, got {type(value).__name__}") from None
    if n < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {n}")
    return n


def trial_seeds(n_seeds: int, root_seed: int = 0) -> list[int]:
    """Independent integer seeds for ``n_seeds`` trials (at most :data:`MAX_TRIALS`) from
    one root seed (an int in ``[0, 2**64)``)."""
    n_seeds = _count(n_seeds, "n_seeds", 0)
    if n_seeds > MAX_TRIALS:
        raise ValueError(f"n_seeds must be at most {MAX_TRIALS} per sweep, got {n_seeds} (run "
                         "several sweeps with other root seeds for more)")
    children = np.random.SeedSequence(_root(root_seed)).spawn(n_seeds)
    return [int(c.generate_state(1)[0]) for c in children]


def trial_seed(root_seed: int, index: int) -> int:
    """The seed of trial ``index`` of root seed ``root_seed``: ``trial_seeds(n, root_seed)
    [index]`` for any ``n > index``, computed alone (``SeedSequence(root, spawn_key=(i,))``)."""
    index = _count(index, "trial index", 0)
    return int(np.random.SeedSequence(_root(root_seed), spawn_key=(index,)).generate_state(1)[0])


def _root(root_seed: int) -> int:
    r = _count(root_seed, "root_seed", 0)
    if r >= 2 ** 64:
        raise ValueError(f"root_seed must be below 2**64, got {r}")
    return r


def trial_name(trial: Any) -> str:
    """``module.qualname`` of a trial function (``functools.partial`` spelled out)."""
    if isinstance(trial, functools.partial):
        return (f"partial({trial_name(trial.func)}, "
                f"{_canon(trial.args, set())}, {_canon(trial.keywords, set())})")
    mod = getattr(trial, "__module__", None) or "?"
    qual = getattr(trial, "__qualname__", None) or type(trial).__qualname__
    return f"{mod}.{qual}"


def canonical(value: Any) -> str:
    """Canonical text of ``value``: equal for equal configs, stable across processes.

    Dataclasses are spelled as their class and fields, dicts and sets sorted, floats by repr
    (exact), numpy arrays by dtype, shape and a SHA-256 of their bytes, functions and classes
    by qualified name. A value whose only description is a repr with a memory address in it
    raises TypeError: it cannot be told apart from another one run to run.
    """
    return _canon(value, set())


def config_hash(config: Any) -> str:
    """First :data:`HASH_DIGITS` hex digits of the SHA-256 of :func:`canonical` ``(config)``."""
    return hashlib.sha256(canonical(config).encode("utf-8", "surrogatepass")
                          ).hexdigest()[:HASH_DIGITS]


def _in_repo(text: str) -> str:
    """``text`` with a leading absolute path of the repository spelled ``<repo>``."""
    for root in _REPO:
        if text == root or text.startswith(root + os.sep):
            return REPO_TAG + text[len(root):].replace(os.sep, "/")
    return text


def _qual(t: type) -> str:
    return f"{t.__module__}.{t.__qualname__}"


def _canon(v: Any, active: set[int]) -> str:
    if isinstance(v, str) and type(v) is str:
        return repr(_in_repo(v))
    if v is None or isinstance(v, bool | str | bytes):
        return repr(v)
    if isinstance(v, int) and type(v) is int:
        return repr(v) if v.bit_length() < 4096 else f"int(0x{v:x})"  # no decimal limit
    if isinstance(v, float) and type(v) is float:
        return repr(v) if not math.isnan(v) else "nan"
    if isinstance(v, np.generic) and not isinstance(v, np.void):
        return _canon(v.item(), active) if v.dtype.kind in "biufc" and v.itemsize <= 8 \
            else f"{type(v).__name__}({v!r})"
    if isinstance(v, enum.Enum):
        return f"{_qual(type(v))}.{v.name}"
    if isinstance(v, PurePath):
        return f"{type(v).__name__}({_in_repo(str(v))!r})"
    if isinstance(v, types.FunctionType | types.BuiltinFunctionType | type | functools.partial):
        return f"<{trial_name(v)}>"
    if id(v) in active:
        raise TypeError(f"config contains itself (a cycle through {type(v).__name__})")
    active.add(id(v))
    try:
        if isinstance(v, np.ndarray):
            a = np.ascontiguousarray(v)
            if a.dtype.hasobject:
                return f"ndarray({a.dtype.str}, {a.shape}, {_canon(a.tolist(), active)})"
            digest = hashlib.sha256(a.tobytes()).hexdigest()
            return f"ndarray({a.dtype.str}, {a.shape}, {digest})"
        if dataclasses.is_dataclass(v) and not isinstance(v, type):
            body = ", ".join(f"{f.name}={_canon(getattr(v, f.name), active)}"
                             for f in dataclasses.fields(v))
            return f"{_qual(type(v))}({body})"
        if isinstance(v, dict):
            items = sorted(f"{_canon(k, active)}: {_canon(x, active)}" for k, x in v.items())
            return f"{type(v).__name__}{{{', '.join(items)}}}"
        if isinstance(v, set | frozenset):
            return f"{type(v).__name__}{{{', '.join(sorted(_canon(x, active) for x in v))}}}"
        if isinstance(v, list | tuple):
            return f"{type(v).__name__}[{', '.join(_canon(x, active) for x in v)}]"
        if isinstance(v, int | float | complex):
            return f"{_qual(type(v))}({v!r})"
        if hasattr(v, "__dict__") and type(v).__repr__ is object.__repr__:
            return f"{_qual(type(v))}({_canon(vars(v), active)})"
        text = repr(v)
        if " at 0x" in text:
            raise TypeError(f"config: a {_qual(type(v))} cannot be hashed stably (its repr "
                            f"holds a memory address); use a dataclass or dict, or give it a "
                            f"__repr__ that depends on its content")
        return f"{_qual(type(v))}:{text}"
    finally:
        active.discard(id(v))
