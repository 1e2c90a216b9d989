"""Reference values with tolerances, checks for notebooks, and recorded results.

``data/reference/<L>.json`` (one file per paper letter) maps keys ``"<ITEM>/<name>"`` to
``{"expected": v, "abs_tol": t}`` or ``{"min": a, "max": b}``, plus ``"paper"`` (the paper's
number, if any) and ``"what"``. ``expected`` is *our* accepted value: a regression guard that
makes a notebook fail when a result drifts, not a copy of the paper.

Results are recorded with :func:`record` as ``results/<ITEM>.json`` (and a negative control's
with :func:`record_control` under ``results/control/``); the reproduction table computed from
them is :mod:`repro.claims`.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from repro.paths import REFERENCE_DIR, ROOT, results_dir

RESULTS_DIR = ROOT / "results"


class ReferenceCheckError(AssertionError):
    """A measured value left its accepted tolerance."""


class ReferenceFileError(ValueError):
    """A reference file is malformed."""


def load_references(directory: Path = REFERENCE_DIR) -> dict[str, dict]:
    """All reference entries from ``directory/*.json``, keyed ``"<ITEM>/<name>"``."""
    from repro.datafiles import read_json_object

    refs: dict[str, dict] = {}
    for path in sorted(Path(directory).glob("*.json")):
        # one line per failure kind (a directory, not UTF-8, truncated, not an object, a key
        # twice in one object, NaN or Infinity as a value)
        data = read_json_object(path, "reference file", ReferenceFileError,
                                allow_nonfinite=False)
        for key, entry in data.items():
            if key.startswith("_"):
                continue
            _validate_entry(path, key, entry)
            if key in refs:
                raise ReferenceFileError(f"{path}: {key}: defined in two reference files")
            refs[key] = entry
    return refs


def _finite(v: float) -> bool:
    try:
        return math.isfinite(float(v))
    except OverflowError:  # an integer beyond the float range
        return False


def _validate_entry(path: Path, key: str, e: Any) -> None:
    if not isinstance(e, dict):
        raise ReferenceFileError(f"{path}: {key}: expected an object")
    has_tol = "expected" in e and "abs_tol" in e
    has_range = "min" in e or "max" in e
    if has_tol == has_range:
        raise ReferenceFileError(
            f"{path}: {key}: give either expected + abs_tol or min and/or max")
    for f in ("expected", "abs_tol", "min", "max"):
        if f in e and (isinstance(e[f], bool) or not isinstance(e[f], int | float)
                       or not _finite(e[f])):
            raise ReferenceFileError(f"{path}: {key}.{f}: expected a finite number, got "
                                     f"{e[f]!r}")
    if has_tol and e["abs_tol"] < 0:
        raise ReferenceFileError(f"{path}: {key}.abs_tol: must be >= 0")
    if "spread" in e:
        sp = e["spread"]
        if not isinstance(sp, dict) or sp.get("statistic") not in _STATISTICS:
            raise ReferenceFileError(f"{path}: {key}.spread: expected an object with a "
                                     f"statistic in {sorted(_STATISTICS)} (spread_tolerance)")
        n = sp.get("n")
        if isinstance(n, bool) or not isinstance(n, int) or not 2 <= n <= 10**9:
            raise ReferenceFileError(f"{path}: {key}.spread.n: expected a count >= 2, got "
                                     f"{n!r}")
        for f in ("se", "resolution", "k"):
            v = sp.get(f, 0.0)
            if isinstance(v, bool) or not isinstance(v, int | float) or not _finite(v) or v < 0:
                raise ReferenceFileError(f"{path}: {key}.spread.{f}: expected a finite "
                                         f"number >= 0, got {v!r}")
        if "se" not in sp or not has_tol:
            raise ReferenceFileError(f"{path}: {key}.spread: needs 'se' and an entry with "
                                     "expected + abs_tol")


def check(key: str, measured: float, *, references: dict | None = None) -> float:
    """Check ``measured`` against the accepted value for ``key``; return it unchanged.

    Raises
    ------
    ReferenceCheckError
        naming the item, the expected value and tolerance (or range) and the measured value.
    KeyError
        if no reference entry exists for ``key``.
    """
    refs = load_references() if references is None else references
    if key not in refs:
        raise KeyError(f"no reference value for {key!r} in {REFERENCE_DIR} "
                       f"(known: {', '.join(sorted(refs)) or 'none'})")
    e = refs[key]
    what = f" ({e['what']})" if e.get("what") else ""
    try:
        x = float(measured)
    except (TypeError, ValueError):
        raise ReferenceCheckError(f"{key}{what}: measured value {measured!r} is not a number"
                                  ) from None
    if not math.isfinite(x):
        raise ReferenceCheckError(f"{key}{what}: measured value is {x}")
    if "expected" in e:
        if abs(x - e["expected"]) > e["abs_tol"]:
            raise ReferenceCheckError(
                f"{key}{what}: expected {e['expected']:g} ± {e['abs_tol']:g}, measured {x:.6g}")
    else:
        lo, hi = e.get("min", -math.inf), e.get("max", math.inf)
        if not lo <= x <= hi:
            raise ReferenceCheckError(f"{key}{what}: expected within [{lo:g}, {hi:g}], "
                                      f"measured {x:.6g}")
    return x


def _round(v: Any, digits: int) -> Any:
    if isinstance(v, float):
        return round(v, digits)
    if isinstance(v, dict):
        return {k: _round(x, digits) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_round(x, digits) for x in v]
    if hasattr(v, "item"):  # numpy scalars
        return _round(v.item(), digits)
    return v


def result_path(item: str, directory: Path | None = None) -> Path:
    """Where :func:`record` writes the results of ``item``."""
    directory = results_dir() if directory is None else Path(directory)
    return directory / f"{item.replace('/', '_')}.json"


RULE_KEY = "_rules"  # results key: {rule item: hash} of the rules that read these results


def _stamp(item: str, reference_dir: Path) -> dict[str, str]:
    """The hashes (:func:`repro.rules.rule_hash`) of the claim rules of ``item``'s paper that
    read ``item``'s results, keyed by the rule's item."""
    from repro.rules import load_rules, rule_hash

    letter = item.split("-", 1)[0]
    if not (Path(reference_dir) / f"{letter}.json").is_file():
        return {}
    def file(name: str) -> str:  # "M-F5/F6" and "M-F5_F6" name the same results file
        return name.replace("/", "_")

    return {i: rule_hash(r) for i, r in load_rules(letter, reference_dir).items()
            if file(item) in {file(x) for x in r.get("reads", [i])}}


def record(item: str, values: dict, *, digits: int = 6, directory: Path | None = None,
           reference_dir: Path = REFERENCE_DIR, stamp: bool = True) -> None:
    """Write measured results of ``item`` to ``results/<item>.json`` (atomically).

    The hashes of the verdict fields of the claim rules that read these results are stored
    with them under ``"_rules"``, so that a rule changed after the results it judges is caught
    (:func:`repro.claims.verify_table`). Returns nothing, so that a notebook cell ending in
    ``record(...)`` shows no output.
    """
    values = dict(values)
    if RULE_KEY in values:
        raise ValueError(f"{item}: {RULE_KEY!r} is reserved for the rule hash")
    digests = _stamp(item, reference_dir) if stamp else {}
    if digests:
        values[RULE_KEY] = digests
    path = result_path(item, directory)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    tmp.write_text(json.dumps(_round(values, digits), indent=1, sort_keys=True) + "\n")
    os.replace(tmp, path)


def record_control(item: str, values: dict, *, digits: int = 6,
                   directory: Path | None = None) -> None:
    """Write the results of ``item``'s negative control (the item's function at its
    control's config, :func:`repro.registry.compute_control`) to
    ``results/control/<item>.json``; :mod:`repro.claims` evaluates the item's rule on them."""
    base = results_dir() if directory is None else Path(directory)
    record(item, values, digits=digits, directory=base / "control", stamp=False)


# --- tolerances from the spread over seeds ----------------------------------------------------

SPREAD_K = 3.0  # tolerance = SPREAD_K standard errors: a change of RNG order passes ~99.7%
_STATISTICS = {"mean": np.mean, "median": np.median}


def _statistic(values: Any, statistic: str) -> tuple[np.ndarray, float]:
    v = np.asarray(values, float).ravel()
    if v.size < 2:
        raise ValueError(f"need at least 2 independent values for a spread, got {v.size}")
    if not np.all(np.isfinite(v)):
        raise ValueError("values for a spread tolerance must be finite")
    if statistic not in _STATISTICS:
        raise ValueError(f"statistic must be one of {sorted(_STATISTICS)}, got {statistic!r}")
    return v, float(_STATISTICS[statistic](v))


def _ceil2(x: float) -> float:
    """``x`` rounded *up* to two significant digits, so a tolerance never drops below its floor."""
    if x <= 0:
        return 0.0
    step = 10.0 ** (math.floor(math.log10(x)) - 1)
    return float(f"{math.ceil(round(x / step, 9)) * step:.2g}")


def spread_tolerance(values: Any, statistic: str = "mean", *, resolution: float = 0.0,
                     n_boot: int = 2000, seed: int = 0) -> dict:
    """A reference entry whose tolerance comes from the spread of ``values`` over seeds.

    ``values`` are the independent units a summary statistic is computed from (one per seed,
    episode or run). The standard error of the statistic is the standard deviation of its
    bootstrap distribution (``n_boot`` resamples from a seeded Generator), and

        abs_tol = max(SPREAD_K * se, resolution)

    ``resolution`` is the smallest change the statistic can show, e.g. ``1/n`` for a rate over
    ``n`` runs, so that a statistic that did not vary over the seeds still tolerates one unit.
    The returned dict is the entry to store in ``data/reference/<L>.json``; its ``spread``
    field records how the tolerance was set, and :func:`check_spread` re-derives it.
    """
    v, stat = _statistic(values, statistic)
    rng = np.random.default_rng(seed)
    boots = _STATISTICS[statistic](v[rng.integers(0, v.size, (n_boot, v.size))], axis=1)
    se = float(np.std(boots, ddof=1))
    tol = max(SPREAD_K * se, float(resolution))
    return {"expected": round(stat, 6), "abs_tol": _ceil2(tol),
            "spread": {"statistic": statistic, "n": int(v.size), "se": round(se, 6),
                       "k": SPREAD_K, "resolution": float(resolution)}}


def check_spread(key: str, values: Any, *, references: dict | None = None) -> float:
    """Check the summary statistic of ``values`` against its spread-derived entry; return it.

    The entry for ``key`` must carry a ``spread`` field (written by :func:`spread_tolerance`).
    Besides the value, the number of units must match, and the current standard error must
    lie within a factor of 2 of the stored one: a change that makes the runs much more (or
    less) variable is a change too, and it would make the stored tolerance wrong.

    Under ``REPRO_SCALE`` (``scaled(n)`` values instead of ``n``) the new statistic and the
    stored one are two estimates with their own standard errors, so the tolerance becomes
    ``SPREAD_K * hypot(se_stored, se_now)`` and the spread is compared per value
    (``se_now * sqrt(n_now / n)``).
    """
    refs = load_references() if references is None else references
    if key not in refs:
        raise KeyError(f"no reference value for {key!r} in {REFERENCE_DIR}")
    sp = refs[key].get("spread")
    if not isinstance(sp, dict):
        raise ReferenceFileError(f"{key}: no 'spread' field; derive the entry with "
                                 "repro.reference.spread_tolerance")
    v, stat = _statistic(values, sp["statistic"])
    now = spread_tolerance(v, sp["statistic"], resolution=sp.get("resolution", 0.0))
    se, se0 = now["spread"]["se"], sp["se"]
    if v.size != sp["n"]:
        from repro.runner.sweep import scaled

        if v.size != scaled(sp["n"]):
            raise ReferenceCheckError(f"{key}: expected {sp['n']} values, got {v.size}")
        # REPRO_SCALE runs more seeds: compare two estimates of the same quantity, each with
        # its own standard error (se0 at the stored count, se now), at the same SPREAD_K
        tol = max(SPREAD_K * math.hypot(se0, se), sp.get("resolution", 0.0))
        se_at_n0 = se * math.sqrt(v.size / sp["n"])
        if (se0 > 0 or se > 0) and not (0.5 * se0 <= se_at_n0 <= 2.0 * se0):
            raise ReferenceCheckError(f"{key}: spread over seeds changed: standard error "
                                      f"{se_at_n0:.3g} at {sp['n']} values, stored {se0:.3g}")
        e = refs[key]
        if abs(stat - e["expected"]) > tol:
            raise ReferenceCheckError(
                f"{key}: expected {e['expected']:g} ± {tol:.2g} (at REPRO_SCALE, {v.size} "
                f"values), measured {stat:.6g}")
        return stat
    if (se0 > 0 or se > 0) and not (0.5 * se0 <= se <= 2.0 * se0):
        raise ReferenceCheckError(f"{key}: spread over seeds changed: standard error {se:.3g}, "
                                  f"stored {se0:.3g} (more than a factor of 2)")
    return check(key, stat, references=refs)
