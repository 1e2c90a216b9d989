"""Robustness of the verdicts: would they change had we chosen differently where a paper is silent?

For each paper a :class:`Study` names the claims it recomputes, the trial function and config
the notebook uses, the analysis function that turns the trials into the notebook's results
dict, and the **open choices**: config fields the notebook states as "Reconstruction:" or
"our choice", each with a few values around ours (ours included). :func:`run_study` runs
our setting, each other value one at a time, and a small seeded random joint sample of all
choices, every setting over the same seeds (common random numbers). Each verdict is
recomputed with the reproduction table's own rules: the results dict is written with
:func:`repro.reference.record` into a scratch directory and the row rendered by
:func:`repro.claims.render_row` (other result files a rule reads come from ``results/``).

The outcome goes to ``results/robustness/<LETTER>.json``; :func:`robustness_text` turns it
into the table's robustness column ("holds in 7 of 9 settings; flips to partly when
n_people = 60"). Trials run through :func:`repro.runner.run_trials`, so ``REPRO_SCHEDULER``
sends them to Dask; ``REPRO_SCALE`` multiplies the seed counts.

``python -m repro.robustness [LETTER ...]`` (``make robustness``) runs the studies.
"""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from repro.paths import results_dir, results_search_path

VERDICT_ORDER = ("not reproduced", "partly", "reproduced")


@dataclass(frozen=True)
class Choice:
    """An open choice: config field ``name`` (dotted for nested dataclasses) and the values
    tried; ``ours`` is read from the study's base config."""

    name: str
    values: tuple
    why: str = ""  # where the notebook states it


@dataclass(frozen=True)
class Study:
    """The robustness study of one paper (see the module doc).

    ``summarise(df)`` returns ``{item: results dict}`` computed by the same analysis function
    the notebook records for each item of ``items``.
    """

    letter: str
    items: tuple[str, ...]
    trial: Callable
    config: Callable[[], Any]
    summarise: Callable[[pd.DataFrame], dict[str, dict]]
    n_seeds: int
    root_seed: int
    choices: tuple[Choice, ...]
    n_joint: int = 3
    workers: int | None = None  # 1: in this process (keeps the experiment's model caches)
    run: Callable[[Any, int], pd.DataFrame] | None = None  # (config, n_seeds) -> trials
    notes: dict = field(default_factory=dict)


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


def settings(study: Study, n_joint: int | None = None) -> list[dict]:
    """The settings of a study: ours, each other value of each choice alone, then ``n_joint``
    random joint draws (seeded by the study's root seed; repeats and ours are skipped)."""
    base = study.config()
    ours = {c.name: get_field(base, c.name) for c in study.choices}
    out = [{"kind": "ours", "changes": {}}]
    for c in study.choices:
        if ours[c.name] not in c.values:
            raise ValueError(f"choice {c.name!r}: its values {c.values} do not include ours "
                             f"({ours[c.name]!r})")
        out += [{"kind": "one", "changes": {c.name: v}} for v in c.values if v != ours[c.name]]
    rng = np.random.default_rng(study.root_seed)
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


def _plain(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, tuple):
        return [_plain(x) for x in v]
    return v


# ------------------------------------------------------------------------------ verdicts

def verdict(rule: dict, names: dict) -> str:
    """The table's verdict of a ``"result"`` rule on ``names`` (its two expressions,
    evaluated by :func:`repro.claims.evaluate`, as :func:`repro.claims.render_row` does)."""
    from repro.claims import evaluate

    if rule["kind"] != "result":
        raise ValueError(f"only 'result' rules have a verdict to vary, not {rule['kind']!r}")
    if evaluate(rule["reproduced"], names):
        return "reproduced"
    return "partly" if evaluate(rule["partly"], names) else "not reproduced"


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


def run_study(study: Study, n_seeds: int | None = None, n_joint: int | None = None,
              workers: int | None = None, write: bool = True, progress: bool = True) -> dict:
    """Run every setting of ``study`` and recompute its verdicts; write
    ``results/robustness/<LETTER>.json`` unless ``write`` is false. Returns the record."""
    from repro.runner import run_trials, scaled

    n = scaled(study.n_seeds) if n_seeds is None else n_seeds
    base = study.config()
    rows = []
    t0 = time.perf_counter()
    todo = settings(study, n_joint)
    for k, s in enumerate(todo):
        cfg = base
        for name, v in s["changes"].items():
            cfg = with_field(cfg, name, v)
        t = time.perf_counter()
        if study.run is not None:
            df = study.run(cfg, n)
        else:
            df = run_trials(study.trial, cfg, n, root_seed=study.root_seed,
                            workers=study.workers if workers is None else workers)
        v = verdicts(study.summarise(df), study.letter)
        rows.append({"kind": s["kind"], "changes": {a: _plain(b) for a, b in s["changes"].items()},
                     "verdicts": v, "seconds": round(time.perf_counter() - t, 1)})
        if progress:
            print(f"{study.letter} {k + 1}/{len(todo)} {s['kind']} {s['changes'] or 'ours'}: "
                  + ", ".join(f"{i} {x['verdict']}" for i, x in v.items())
                  + f" ({rows[-1]['seconds']:.0f} s)", file=sys.stderr, flush=True)
    rec = {"letter": study.letter, "items": list(study.items), "n_seeds": n,
           "root_seed": study.root_seed,
           "trial": f"{study.trial.__module__}.{study.trial.__qualname__}",
           "choices": [{"name": c.name, "values": _plain(c.values),
                        "ours": _plain(get_field(base, c.name)), "why": c.why}
                       for c in study.choices],
           "settings": rows, "seconds": round(time.perf_counter() - t0, 1), **study.notes}
    if write:
        path = robustness_path(study.letter)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".json.tmp")
        tmp.write_text(json.dumps(rec, indent=1) + "\n")
        tmp.replace(path)
    return rec


# ------------------------------------------------------------------------------ the column

def robustness_path(letter: str, directory: Path | None = None) -> Path:
    return (results_dir() if directory is None else Path(directory)) / "robustness" / \
        f"{letter}.json"


def _fmt(v: Any) -> str:
    return f"{v:.3g}" if isinstance(v, float) else str(v)


def summarise_item(rec: dict, item: str) -> dict | None:
    """Our verdict of ``item``, the settings where it holds, and where it flips."""
    rows = [r for r in rec["settings"] if item in r["verdicts"]]
    ours = [r for r in rows if r["kind"] == "ours"]
    if not ours:
        return None
    v0 = ours[0]["verdicts"][item]["verdict"]
    flips = [r for r in rows if r["verdicts"][item]["verdict"] != v0]
    return {"verdict": v0, "n": len(rows), "n_same": len(rows) - len(flips), "flips": flips}


def robustness_text(item: str, directory: Path | None = None) -> str | None:
    """The robustness column of ``item``: e.g. "holds in 7 of 9 settings; flips to partly
    when n_people = 60" ("holds": the verdict is the one at our setting, which the table
    shows); None if no robustness study covers it."""
    letter = item.split("-", 1)[0]
    path = robustness_path(letter, directory)
    if not path.exists():
        return None
    s = summarise_item(json.loads(path.read_text()), item)
    if s is None:
        return None
    text = f"holds in {s['n_same']} of {s['n']} settings"
    if not s["flips"]:
        return text
    by_verdict: dict[str, list[str]] = {}
    for r in s["flips"]:
        when = " and ".join(f"{k} = {_fmt(v)}" for k, v in r["changes"].items())
        by_verdict.setdefault(r["verdicts"][item]["verdict"], []).append(when)
    parts = []
    for verdict, whens in by_verdict.items():
        shown = whens if len(whens) <= 3 else [*whens[:2], f"{len(whens) - 2} more settings"]
        parts.append(f"{verdict} when {' or '.join(shown)}")
    return text + "; flips to " + "; to ".join(parts)


# ------------------------------------------------------------------------------ the studies

def _h_study() -> Study:
    from repro.experiments.humanoid import walking as HW

    return Study(
        "H", ("H-F1",), HW.open_loop_trial, HW.walk_config,
        lambda df: {"H-F1": HW.summarise_f1(df)}, n_seeds=24, root_seed=1,
        choices=(
            Choice("slippage.mu_theta", tuple(np.radians(d) for d in (-0.5, -1.0, -1.5)),
                   "nb 05, Reconstruction: slip yaw N(-1.0 deg, 1.5 deg) per step"),
            Choice("slippage.sigma_theta", tuple(np.radians(d) for d in (0.75, 1.5, 3.0)),
                   "nb 05, Reconstruction: slip yaw spread"),
            Choice("slippage.mu_side", (-0.0015, -0.003, -0.006),
                   "nb 05, Reconstruction: sideways slip N(-0.3, 0.5) cm"),
        ), n_joint=2)


def _t_study() -> Study:
    from repro.experiments import kluge as K

    return Study(
        "T", ("T-C1",), K.trial_tc1,
        lambda: K.SceneConfig(n_people=40, n_cycles=90, scan_hz=3.0,
                              methods=("flow", "greedy")),
        lambda df: {"T-C1": K.tc1_summary(df)}, n_seeds=8, root_seed=1,
        choices=(
            Choice("n_people", (20, 40, 60), "nb 04: crowd density (our choice)"),
            Choice("split_dist", (0.2, 0.3, 0.45), "nb 04, Reconstruction: object extraction"),
            Choice("gate_margin", (0.15, 0.3, 0.5),
                   "nb 04: the local-search radius's margin (our choice)"),
        ), n_joint=2,
        notes={"deviation": "8 seeds instead of the notebook's 20 and flow vs greedy only "
                            "(greedy_global is not in the rule), to fit the time budget"})


def _m_study() -> Study:
    from repro.experiments import martin as M

    return Study(
        "M", ("M-C1",), M.trial_state_changes, M.MartinConfig,
        lambda df: {"M-C1": M.state_change_summary(df)},
        n_seeds=8, root_seed=101,
        choices=(
            Choice("n_people", (0, 4, 8), "nb 01, Reconstruction: people are our choice"),
            Choice("p_door_open", (0.1, 0.2, 0.4), "nb 01, Reconstruction: door rates"),
            Choice("debounce", (1, 2, 3), "nb 01, Reconstruction: two-image confirmation"),
        ), n_joint=2,
        notes={"deviation": "8 seeds instead of the notebook's 20"})


def _k_study() -> Study:
    from repro.experiments.krose import KroseConfig, analysis, study

    return Study(
        "K", ("K-C1",), study.risk_trial, KroseConfig,
        lambda df: {"K-C1": analysis.c1_summary(df)}, n_seeds=4, root_seed=11,
        choices=(
            Choice("n_people", (2, 4, 8), "nb 02, Reconstruction: test runs (our choices)"),
            Choice("heading_sigma_deg", (3.0, 6.0),
                   "nb 02, Reconstruction: compass error (our choice)"),
        ), n_joint=0, workers=1,
        notes={"deviation": "4 test runs instead of the notebook's 8; each setting retrains "
                            "the models (about 2.5 min), so only test-side choices with one "
                            "or two other values"})


def _p_study() -> Study:
    from repro.experiments import porta

    def summarise(df):
        many = lambda d: {f"{k}_many": v for k, v in d.items()}  # noqa: E731
        return {"P-F3": many(porta.error_summary(df)), "P-C1": many(porta.success_summary(df))}

    return Study(
        "P", ("P-F3", "P-C1"), porta.trial, porta.default_config, summarise,
        n_seeds=40, root_seed=1,
        run=lambda cfg, n: porta.run_policies(cfg, n, root_seed=1, progress=False),
        choices=(
            Choice("n_particles", (75, 100, 150), "paper: 'up to 150 particles'"),
            Choice("trigger_var", (0.01, 0.02, 0.04), "nb 03, Reconstruction: trigger"),
            Choice("sigma_xy", (0.25, 0.375, 0.5), "nb 03, Reconstruction: phi's spread"),
            Choice("pixel_noise", (1.5, 3.0, 6.0), "nb 03, Reconstruction: image noise"),
        ), n_joint=2,
        notes={"deviation": "40 runs per test position and policy instead of the "
                            "notebook's 100, to fit the time budget"})


STUDIES: dict[str, Callable[[], Study]] = {"H": _h_study, "T": _t_study, "M": _m_study,
                                           "K": _k_study, "P": _p_study}


def main(argv: list[str] | None = None) -> int:
    from repro.plotting.common import savefig
    from repro.plotting.robustness import plot_robustness

    letters = (argv if argv is not None else sys.argv[1:]) or list(STUDIES)
    for L in letters:
        if L not in STUDIES:
            print(f"error: no robustness study {L!r}; available: {', '.join(STUDIES)}",
                  file=sys.stderr)
            return 2
    # a serial study (workers=1: one process keeps its models cached) runs in a child process
    # beside the others, which use the worker pool: the two cores stay busy
    serial = [L for L in letters if STUDIES[L]().workers == 1] if len(letters) > 1 else []
    child = (subprocess.Popen([sys.executable, "-m", "repro.robustness", *serial])
             if serial else None)
    for L in letters:
        if L in serial:
            continue
        study = STUDIES[L]()
        rec = run_study(study)
        savefig(plot_robustness(rec), f"{L}-robustness")
        for item in study.items:
            print(f"{item}: {robustness_text(item)} ({rec['seconds']:.0f} s)")
    return child.wait() if child else 0


if __name__ == "__main__":
    sys.exit(main())
