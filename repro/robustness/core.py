"""The machinery of a robustness study: choices, settings, trials and recomputed verdicts.

A :class:`Study` of one paper names the claims it recomputes, a base config, one or more
:class:`Part` (a kind of trial the notebook runs, with its seed count), the analysis
``summarise(data, config)`` that turns the parts' trials into the notebook's results dict of
each item, and the **open choices** (:class:`Choice`): config fields the notebook states as
"Reconstruction:" or "our choice", each with a few values around ours (ours included).

:func:`run_study` runs our setting, each other value one at a time, and a small seeded random
joint sample of all choices, every setting over the same seeds (common random numbers). A
part whose ``ignores`` lists a choice does not depend on it: its trials of the setting with
that choice at ours are reused, not re-run. Each verdict is recomputed with the reproduction
table's own rules: the results dict is written with :func:`repro.reference.record` into a
scratch directory and the rule of ``data/reference/<L>.json`` evaluated on it as
:func:`repro.claims.render_row` does (other result files a rule reads come from ``results/``).
"""

from __future__ import annotations

import dataclasses
import json
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from repro.paths import results_search_path

VERDICT_ORDER = ("not reproduced", "partly", "reproduced")


@dataclass(frozen=True)
class Choice:
    """An open choice: config field ``name`` (dotted for nested dataclasses) and the values
    tried; ours is read from the study's base config. ``unit`` and ``scale`` say how a value
    is shown (e.g. a yaw in radians shown in degrees: ``unit="deg", scale=180/pi``)."""

    name: str
    values: tuple
    why: str = ""  # where the notebook states it
    unit: str = ""
    scale: float = 1.0

    def show(self, value: Any) -> str:
        """``value`` in the choice's display unit, e.g. ``-1 deg``."""
        v = plain(value)
        if isinstance(v, int | float) and not isinstance(v, bool):
            v = v * self.scale
            text = f"{v:.3g}" if isinstance(v, float) else str(v)
        else:
            text = str(v)
        return f"{text} {self.unit}".strip()


@dataclass(frozen=True)
class Studied:
    """An item a study recomputes through its registry function
    (:func:`repro.registry.compute`) with ``n_seeds`` seeds; ``ignores``: the choices its
    computation does not read (a setting that changes only those is not an effective test of
    the claim: it is counted apart and not re-run)."""

    id: str
    n_seeds: int
    ignores: tuple[str, ...] = ()


@dataclass(frozen=True)
class Part:
    """One kind of trial of a study: ``trial(config, seed)`` run by
    :func:`repro.runner.run_trials` over ``n_seeds`` seeds from ``root_seed`` (the notebook's
    call), or ``run(config, n_seeds)`` returning any data when the notebook does more than one
    sweep. ``config`` maps the study's config to the trial's (default: the same).
    ``ignores``: choices this part does not depend on (its trials are reused across them)."""

    name: str
    n_seeds: int
    root_seed: int = 0
    trial: Callable | None = None
    run: Callable[[Any, int], Any] | None = None
    config: Callable[[Any], Any] | None = None
    ignores: tuple[str, ...] = ()
    workers: int | None = None  # 1: in this process (keeps the experiment's model caches)

    def __post_init__(self):
        if (self.trial is None) == (self.run is None):
            raise ValueError(f"part {self.name!r}: give exactly one of trial and run")


@dataclass(frozen=True)
class Study:
    """The robustness study of one paper (see the module doc).

    Either ``studied`` (each item recomputed by its registry function, the form every study
    moves to) or ``parts`` and ``summarise``: ``summarise(data, config)`` gets ``{part name:
    trials}`` and the setting's config and returns ``{item: results dict}`` as the notebook
    records it for each item of ``items``. ``ignores`` maps an item to the choices it does not
    read (in the ``studied`` form, :attr:`Studied.ignores`). ``serial``: every part runs in
    one process (``main`` gives it a child process). ``seed``: the seed of the random joint
    settings in the ``studied`` form (with parts, the first part's root seed).
    """

    letter: str
    items: tuple[str, ...]
    config: Callable[[], Any]
    parts: tuple[Part, ...] = ()
    summarise: Callable[[dict, Any], dict[str, dict]] | None = None
    choices: tuple[Choice, ...] = ()
    n_joint: int = 2
    serial: bool = False
    notes: dict = field(default_factory=dict)
    studied: tuple[Studied, ...] = ()
    ignores: dict = field(default_factory=dict)
    seed: int = 0  # seeds the joint draws of a study in the studied form (parts: their root)

    def __post_init__(self):
        if bool(self.studied) == bool(self.parts):
            raise ValueError(f"study {self.letter}: give either studied items or parts")
        if self.parts and self.summarise is None:
            raise ValueError(f"study {self.letter}: parts need a summarise function")
        if self.studied and tuple(s.id for s in self.studied) != tuple(self.items):
            raise ValueError(f"study {self.letter}: items must be the studied items' IDs")
        names = {c.name for c in self.choices}
        for item, ign in self.ignored().items():
            unknown = set(ign) - names
            if unknown:
                raise ValueError(f"study {self.letter}: {item} ignores unknown choices "
                                 f"{sorted(unknown)}")

    def ignored(self) -> dict[str, tuple[str, ...]]:
        """Item -> the choices it does not read."""
        if self.studied:
            return {s.id: tuple(s.ignores) for s in self.studied}
        return {k: tuple(v) for k, v in self.ignores.items()}

    def effective(self, item: str, changes: dict) -> bool:
        """Whether a setting with ``changes`` changes what ``item`` computes."""
        ign = self.ignored().get(item, ())
        return not changes or any(k not in ign for k in changes)


# ------------------------------------------------------------------------------ configs

def get_field(config: Any, name: str) -> Any:
    """``config.a.b`` for ``name = "a.b"``."""
    for part in name.split("."):
        if not hasattr(config, part):
            raise ValueError(f"choice {name!r}: {type(config).__name__} has no field {part!r}")
        config = getattr(config, part)
    return config


def with_field(config: Any, name: str, value: Any) -> Any:
    """A copy of dataclass ``config`` with the (dotted) field ``name`` set to ``value``."""
    head, _, rest = name.partition(".")
    get_field(config, name)  # one clear error for an unknown field
    if rest:
        value = with_field(getattr(config, head), rest, value)
    return dataclasses.replace(config, **{head: value})


def with_changes(config: Any, changes: dict) -> Any:
    for name, v in changes.items():
        config = with_field(config, name, v)
    return config


def settings(study: Study, n_joint: int | None = None) -> list[dict]:
    """The settings of a study: ours, each other value of each choice alone, then ``n_joint``
    random joint draws (seeded by the first part's root seed; repeats and ours are skipped)."""
    base = study.config()
    ours = {c.name: get_field(base, c.name) for c in study.choices}
    out = [{"kind": "ours", "changes": {}}]
    for c in study.choices:
        if ours[c.name] not in c.values:
            raise ValueError(f"choice {c.name!r}: its values {c.values} do not include ours "
                             f"({ours[c.name]!r})")
        out += [{"kind": "one", "changes": {c.name: v}} for v in c.values if v != ours[c.name]]
    rng = np.random.default_rng(study.parts[0].root_seed if study.parts else study.seed)
    seen = [s["changes"] for s in out]
    n = study.n_joint if n_joint is None else n_joint
    for _ in range(20 * n):
        if sum(s["kind"] == "joint" for s in out) >= n or len(study.choices) < 2:
            break
        draw = {c.name: c.values[int(rng.integers(len(c.values)))] for c in study.choices}
        changes = {k: v for k, v in draw.items() if v != ours[k]}
        if len(changes) >= 2 and changes not in seen:
            seen.append(changes)
            out.append({"kind": "joint", "changes": changes})
    return out


def plain(v: Any) -> Any:
    """``v`` as JSON-able Python (numpy scalars and tuples unwrapped)."""
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, tuple | list):
        return [plain(x) for x in v]
    return v


# ------------------------------------------------------------------------------ verdicts

def verdict(rule: dict, names: dict) -> str:
    """The table's verdict of a ``"result"`` rule on ``names`` (its two expressions,
    evaluated by :func:`repro.claims.evaluate`, as :func:`repro.claims.render_row` does)."""
    from repro.claims import result_verdict

    if rule["kind"] != "result":
        raise ValueError(f"only 'result' rules have a verdict to vary, not {rule['kind']!r}")
    return result_verdict(rule, names)


def verdicts(results: dict[str, dict], letter: str) -> dict[str, dict]:
    """Verdict of each item of ``results`` by its rule in ``data/reference/<letter>.json``.

    The names are the item's results dict as :func:`repro.reference.record` would store it
    (rounded, JSON), plus the recorded results of any other item the rule ``reads``.
    """
    from repro.claims import load_rules, read_results
    from repro.reference import record

    rules = load_rules(letter)
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for item, values in results.items():
            record(item, values, directory=Path(tmp))
        for item in results:
            names = read_results(rules[item].get("reads", [item]), [Path(tmp),
                                                                    *results_search_path()])
            out[item] = {"verdict": verdict(rules[item], names)}
    return out


def _part_key(part: Part, changes: dict) -> str:
    kept = {k: v for k, v in changes.items() if k not in part.ignores}
    return json.dumps({k: plain(v) for k, v in sorted(kept.items())})


def run_part(part: Part, cfg: Any, n_seeds: int, workers: int | None = None) -> Any:
    """The trials of ``part`` at study config ``cfg``."""
    from repro.runner import run_trials

    c = part.config(cfg) if part.config else cfg
    if part.run is not None:
        return part.run(c, n_seeds)
    return run_trials(part.trial, c, n_seeds, root_seed=part.root_seed, progress=False,
                      workers=part.workers if workers is None else workers)


def run_study(study: Study, scale: float | None = None, n_joint: int | None = None,
              workers: int | None = None, write: bool = True, progress: bool = True) -> dict:
    """Run every setting of ``study`` and recompute its verdicts; write
    ``results/robustness/<LETTER>.json`` unless ``write`` is false. Returns the record.

    Each part's seed count is ``scaled(part.n_seeds)`` (``REPRO_SCALE``), or
    ``max(1, round(scale * n_seeds))`` for an explicit ``scale``.
    """
    from repro.runner import scaled

    def count(n: int) -> int:
        return scaled(n) if scale is None else max(1, round(scale * n))

    units = study.studied or study.parts
    n_of = {u.id if isinstance(u, Studied) else u.name: count(u.n_seeds) for u in units}
    base = study.config()
    rows, cache = [], {}
    part_seconds = dict.fromkeys(n_of, 0.0)
    t0 = time.perf_counter()
    todo = settings(study, n_joint)
    ours_v: dict[str, dict] = {}
    for k, s in enumerate(todo):
        cfg = with_changes(base, s["changes"])
        t = time.perf_counter()
        if study.studied:
            v = {}
            for it in study.studied:
                if not study.effective(it.id, s["changes"]) and it.id in ours_v:
                    v[it.id] = {**ours_v[it.id], "effective": False}
                    continue
                tp = time.perf_counter()
                from repro.registry import compute

                res = compute(it.id, cfg, n_of[it.id])
                part_seconds[it.id] += time.perf_counter() - tp
                v.update(verdicts({it.id: res}, study.letter))
                v[it.id]["effective"] = True
        else:
            data = {}
            for p in study.parts:
                key = (p.name, _part_key(p, s["changes"]))
                if key not in cache:
                    tp = time.perf_counter()
                    cache[key] = run_part(p, cfg, n_of[p.name], workers)
                    part_seconds[p.name] += time.perf_counter() - tp
                data[p.name] = cache[key]
            v = verdicts(study.summarise(data, cfg), study.letter)
            for item in v:
                v[item]["effective"] = study.effective(item, s["changes"])
        if s["kind"] == "ours":
            ours_v = {i: {"verdict": x["verdict"]} for i, x in v.items()}
        rows.append({"kind": s["kind"], "changes": {a: plain(b) for a, b in s["changes"].items()},
                     "shown": {a: _choice(study, a).show(b) for a, b in s["changes"].items()},
                     "verdicts": v, "seconds": round(time.perf_counter() - t, 1)})
        if progress:
            print(f"{study.letter} {k + 1}/{len(todo)} {s['kind']} {s['changes'] or 'ours'}: "
                  + ", ".join(f"{i} {x['verdict']}" for i, x in v.items())
                  + f" ({rows[-1]['seconds']:.0f} s)", file=sys.stderr, flush=True)
    if study.studied:
        parts = [{"name": it.id, "n_seeds": n_of[it.id], "trial": f"registry item {it.id}",
                  "ignores": list(it.ignores), "seconds": round(part_seconds[it.id], 1)}
                 for it in study.studied]
    else:
        parts = [{"name": p.name, "n_seeds": n_of[p.name], "root_seed": p.root_seed,
                  "trial": _qualname(p.trial or p.run), "ignores": list(p.ignores),
                  "seconds": round(part_seconds[p.name], 1)} for p in study.parts]
    rec = {"letter": study.letter, "items": list(study.items), "parts": parts,
           "item_ignores": {i: list(x) for i, x in study.ignored().items() if x},
           "choices": [{"name": c.name, "values": plain(c.values),
                        "shown": [c.show(x) for x in c.values],
                        "ours": plain(get_field(base, c.name)), "why": c.why}
                       for c in study.choices],
           "settings": rows, "seconds": round(time.perf_counter() - t0, 1), **study.notes}
    if write:
        from repro.robustness.report import robustness_path

        path = robustness_path(study.letter)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(rec, indent=1) + "\n")
        tmp.replace(path)
    return rec


def _choice(study: Study, name: str) -> Choice:
    for c in study.choices:
        if c.name == name:
            return c
    raise ValueError(f"study {study.letter}: no choice {name!r}")


def _qualname(fn: Callable) -> str:
    return f"{fn.__module__}.{fn.__qualname__}"
