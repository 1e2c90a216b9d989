"""``repro run``: an experiment's trials over seeds, summarised by what they compare.

Every argument is checked before any trial runs, and every problem is one line
(``error: ...``, exit status 2): ``--set`` by the config field's type
(:mod:`repro.cli.settings`), ``--seeds`` within ``[1, MAX_SEEDS]``, ``--root-seed``,
``--workers`` and ``--lock-timeout`` within their ranges, ``--out`` a place a results file can
be written (:func:`repro.runner.store.check_out`). ``--show-config`` lists the config's fields
with types, defaults and descriptions instead of running.

An experiment module may declare, per trial name, what its rows compare (``TRIAL_COMPARE``,
see :mod:`repro.cli.summary`) and which of its row columns hold objects that a results file
cannot store (``TRIAL_OBJECTS = {"guide": ("scene",)}``, or an ``object_columns`` attribute
on the trial function): ``--out`` is then refused in one line before the trial runs, and the
summary leaves those columns out. After the summary: ``wrote N rows to PATH (k resumed)``.
Ctrl-C prints ``interrupted: k rows kept in PATH; rerun the same command to resume`` (exit
status 130).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

from repro.cli.common import CLIError, checkout, plural
from repro.cli.settings import SettingError, describe_fields, with_settings

#: the most seeds one ``repro run`` sweep may have
MAX_SEEDS = 10_000
MAX_WORKERS = 256
INTERRUPTED = 130


def _whole(flag: str, text: str, lo: int, hi: int, why: str = "") -> int:
    t = str(text).strip()
    try:
        n = int(t, 10)
    except ValueError:
        raise CLIError(f"{flag} {text!r}: not a whole number") from None
    if not lo <= n <= hi:
        raise CLIError(f"{flag} {n}: must be in [{lo}, {hi}]{why}")
    return n


def parse_seeds(text: str, flag: str = "--seeds") -> int:
    """A seed count from the command line: a whole number in ``[1, MAX_SEEDS]``."""
    return _whole(flag, text, 1, MAX_SEEDS, f" (a sweep has at most {MAX_SEEDS} seeds; for "
                  "more, run several sweeps with --root-seed 1, 2, ... into the same --out)")


def _seconds(flag: str, text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise CLIError(f"{flag} {text!r}: not a number of seconds") from None
    if not (math.isfinite(x) and 0 <= x <= 1e6):
        raise CLIError(f"{flag} {text}: must be a number of seconds in [0, 1000000]")
    return x


def _declared(mod, trial: str, fn, attr: str, table: str):
    v = getattr(fn, attr, None)
    return v if v is not None else (getattr(mod, table, None) or {}).get(trial)


def _show_config(name: str, trial: str, config) -> int:
    import dataclasses

    if not dataclasses.is_dataclass(config):
        print(f"{name} --trial {trial}: its config is a {type(config).__name__}, which has no "
              "fields to set")
        return 0
    rows = describe_fields(config)
    print(f"{name} --trial {trial}: {type(config).__qualname__} "
          f"({type(config).__module__}); set a field with --set FIELD=VALUE")
    heads = ("field", "type", "default", "description")
    widths = [max(len(r[k]) for r in [heads, *rows]) for k in range(3)]
    for r in [heads, *rows]:
        print("  " + "  ".join(c.ljust(w) for c, w in zip(r[:3], widths, strict=True))
              + "  " + r[3])
    return 0


def _run(args) -> int:
    from repro.experiments import EXPERIMENTS, load, trial_and_config
    from repro.runner import (
        ResultsFileError,
        ResultsLockedError,
        SchedulerError,
        SweepError,
        SweepInterrupted,
        TrialResultError,
        run_trials,
    )
    from repro.runner.store import check_out

    checkout("repro run", "data/worlds")
    if args.experiment not in EXPERIMENTS:
        raise CLIError(f"no experiment {args.experiment!r}; available: "
                       f"{', '.join(EXPERIMENTS)}")
    trial = args.trial or EXPERIMENTS[args.experiment][1][0]
    try:
        trial_fn, config = trial_and_config(args.experiment, args.trial)
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    if args.show_config:
        return _show_config(args.experiment, trial, config)
    config = _with_settings(config, args.set or ())
    n_seeds = parse_seeds(args.seeds)
    root = _whole("--root-seed", args.root_seed, 0, 2 ** 64 - 1)
    workers = None if args.workers is None else _whole("--workers", args.workers, 1,
                                                        MAX_WORKERS)
    lock_timeout = _seconds("--lock-timeout", args.lock_timeout)
    mod = load(args.experiment)
    objects = _declared(mod, trial, trial_fn, "object_columns", "TRIAL_OBJECTS")
    out = None
    if args.out is not None:
        if objects:
            raise CLIError(f"--out {args.out}: the rows of {args.experiment} {trial} hold "
                           f"objects ({', '.join(objects)}) that a results file cannot store; "
                           "run it without --out")
        if Path(args.out).suffix != ".csv":
            raise CLIError(f"--out {args.out}: must be a .csv file (a typed results CSV)")
        try:
            check_out(args.out)  # before any trial runs
        except ResultsFileError as exc:
            raise CLIError(f"--out {exc}") from None
        out = Path(args.out)
    compare = _declared(mod, trial, trial_fn, "compare", "TRIAL_COMPARE")
    try:
        df = run_trials(trial_fn, config, n_seeds, root_seed=root, workers=workers,
                        scheduler=args.scheduler, out=out, lock_timeout=lock_timeout)
    except SweepInterrupted as exc:
        print(str(exc), file=sys.stderr)
        return INTERRUPTED
    except (ResultsFileError, ResultsLockedError, SchedulerError, TrialResultError,
            ValueError, TypeError) as exc:
        raise CLIError(" ".join(str(exc).split())) from None
    except SweepError as exc:
        if len(exc.results):
            _summary(exc.results, compare)
        print(f"error: {exc}", file=sys.stderr)
        return 1
    _summary(df, compare)
    rows = plural(len(df), "row")
    if out is None:
        print(f"{rows}, not stored (give --out FILE.csv to keep them and resume)")
    else:
        print(f"wrote {rows} to {out} ({df.attrs.get('resumed_rows', 0)} resumed)")
    return 0


def _summary(df, compare) -> None:
    from repro.cli.summary import summarise

    print(summarise(df, compare))


def _with_settings(config, settings):
    """``config`` with each ``key=value`` of ``settings`` replaced, parsed by the field's type
    (:func:`repro.cli.settings.with_settings`); any problem is one :class:`CLIError` line."""
    try:
        return with_settings(config, settings)
    except SettingError as exc:
        raise CLIError(str(exc)) from None


def add_parser(sub) -> None:
    from repro.experiments import EXPERIMENTS

    listing = "; ".join(f"{name}: {', '.join(trials)}"
                        for name, (_, trials) in EXPERIMENTS.items())
    r = sub.add_parser("run", help="run an experiment's trials over seeds",
                       description="Run one trial function of an experiment over seeds and "
                       "print a summary grouped by what the trial compares. Experiments and "
                       f"their trials: {listing}.")
    r.add_argument("experiment", metavar="EXPERIMENT",
                   help=f"one of: {', '.join(EXPERIMENTS)}")
    r.add_argument("--trial", default=None,
                   help=f"the trial to run (default: the first listed); {listing}")
    r.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a field of the default config, parsed by the field's type "
                        "(bool: true/false; nested: group.field=VALUE; repeatable), e.g. "
                        "--set n_cycles=10; --show-config lists the fields")
    r.add_argument("--show-config", action="store_true",
                   help="list the config's fields with their types, defaults and descriptions "
                        "instead of running")
    r.add_argument("--seeds", default="10", metavar="N",
                   help=f"number of seeds (trials), 1 to {MAX_SEEDS} (default 10)")
    r.add_argument("--root-seed", default="0", metavar="R",
                   help="root of the seed sequence, 0 to 2**64 - 1 (default 0)")
    r.add_argument("--workers", default=None, metavar="K",
                   help=f"local worker processes, 1 to {MAX_WORKERS} (1: in this process; "
                        "default: one per core)")
    r.add_argument("--scheduler", default=None,
                   help="Dask scheduler: tcp://host:port, 'local' (a 2-process LocalCluster) "
                        "or 'processes' (default: $REPRO_SCHEDULER, else local processes)")
    r.add_argument("--out", type=Path, default=None, metavar="FILE.csv",
                   help="results file (typed and checksummed), e.g. build/sweeps/porta.csv; "
                        "other sweeps' rows in it are kept and finished trials of this one are "
                        "not run again")
    r.add_argument("--lock-timeout", default="600", metavar="S",
                   help="seconds to wait for another sweep writing --out (default 600)")
    r.set_defaults(func=_run)
