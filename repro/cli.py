"""Command line: ``repro {world, claims, bench, run, figures}`` (or ``python -m repro``).

Errors in user input (a malformed world file, an unknown benchmark, a bad flag) print one
line on stderr and exit with status 2.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

from repro.reference import ROOT, ReferenceFileError


class CLIError(Exception):
    pass


def _plural(n: int, one: str, many: str | None = None) -> str:
    return f"{n} {one if n == 1 else (many or one + 's')}"


MAX_WARNINGS = 20  # per file; the rest are counted


def _world_summary(w) -> str:
    parts = [_plural(len(w.segments()), "surface"), _plural(len(w.doors), "door"),
             _plural(len(w.lights), "light"), _plural(len(w.objects), "object"),
             _plural(len(w.people), "person", "people"),
             _plural(len(w.map_points), "map point"), _plural(len(w.circles()), "cylinder")]
    return f"world {w.name!r}: {', '.join(parts)}, dt = {w.dt:.4g} s"


def _world_check_one(path: Path) -> bool:
    """Check one file: print ``path: ok: ...`` (stdout) or its one error line (stderr)."""
    from repro.world import World, WorldSpecError
    from repro.world.lint import suspicious
    from repro.world.spec import load_spec, one_line

    src = one_line(str(path))
    try:
        spec = load_spec(path)
        world = World(spec)
        warnings = suspicious(spec)
    except WorldSpecError as exc:
        print(exc, file=sys.stderr)
        return False
    except (Exception, RecursionError, MemoryError) as exc:  # a bug, but still one line
        print(one_line(f"{src}: <internal>: unexpected {type(exc).__name__} while checking "
                       f"(please report): {exc}")[:500], file=sys.stderr)
        return False
    print(f"{src}: ok: {_world_summary(world)}"
          + (f" ({_plural(len(warnings), 'warning')})" if warnings else ""))
    for field, problem in warnings[:MAX_WARNINGS]:
        print(one_line(f"{src}: {field}: warning: {problem}"), file=sys.stderr)
    if len(warnings) > MAX_WARNINGS:
        print(f"{src}: ...: warning: {_plural(len(warnings) - MAX_WARNINGS, 'more warning')} "
              "not shown", file=sys.stderr)
    return True


def _world(args) -> int:
    for stream in (sys.stdout, sys.stderr):  # names may hold any printable character
        if hasattr(stream, "reconfigure"):
            stream.reconfigure(errors="backslashreplace")
    ok = [_world_check_one(path) for path in args.files]
    return 0 if all(ok) else 2


def _claims(args) -> int:
    from repro.claims import ClaimRuleError, claims_markdown, verify_table
    from repro.reference import CLAIMS_FILE

    for letter in args.write or ():
        try:
            from repro.claims import write_claims

            write_claims(letter)
        except (ReferenceFileError, ClaimRuleError) as exc:
            raise CLIError(str(exc)) from None
        print(f"rendered the {letter} rows from their rules and results/")
    if args.check:
        try:
            problems = verify_table(CLAIMS_FILE)
        except (ReferenceFileError, ClaimRuleError) as exc:
            raise CLIError(str(exc)) from None
        for p in problems:
            print(p)
        print(f"{CLAIMS_FILE.name}: {len(problems)} rows that do not follow from the rules "
              "and results" if problems else f"{CLAIMS_FILE.name}: every row follows from "
              "its rule and the recorded results")
        return 1 if problems else 0

    try:
        md = claims_markdown()
    except ReferenceFileError as exc:
        raise CLIError(str(exc)) from None
    if args.readme:
        readme = ROOT / "README.md"
        text = readme.read_text()
        start, end = "<!-- claims:start -->", "<!-- claims:end -->"
        if start not in text or end not in text:
            raise CLIError(f"{readme}: no {start} ... {end} markers to write the table between")
        head, rest = text.split(start, 1)
        _, tail = rest.split(end, 1)
        tmp = readme.with_suffix(".md.tmp")
        tmp.write_text(head + start + "\n" + md + end + tail)
        tmp.replace(readme)
        print(f"wrote the reproduction table into {readme.name}")
    else:
        print(md, end="")
    return 0


def _bench(args) -> int:
    from repro import bench

    stored = None
    if args.compare is not None and args.compare.exists():
        try:  # read before the run: --compare and --json may name the same file
            stored = bench.read_json(args.compare)
        except ValueError as exc:
            raise CLIError(str(exc)) from None
    try:
        rows = bench.run(args.names or None)
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    print(bench.table(rows))
    if args.json is not None:
        print(f"wrote {bench.write_json(rows, args.json)}")
    if args.compare is not None:
        if stored is None:
            print(f"no stored run at {args.compare}: nothing to compare")
        else:
            changes = bench.compare(bench.rows_to_dicts(rows), stored["rows"])
            print(f"\nratios against the stored run of {stored.get('created', '?')}:")
            print(bench.comparison_table(changes))
            fell = [c["name"] for c in changes if c["flag"]]
            print(f"{len(fell)} ratio(s) fell by more than 30%" + (": " + "; ".join(fell)
                                                                   if fell else ""))
    return 0


def _run(args) -> int:
    from repro.runner import (
        ResultsFileError,
        ResultsLockedError,
        SchedulerError,
        SweepError,
        run_trials,
    )

    try:
        mod = importlib.import_module(f"repro.experiments.{args.experiment}")
    except ModuleNotFoundError:
        names = sorted(p.stem for p in (ROOT / "repro" / "experiments").glob("[a-z]*.py"))
        raise CLIError(f"no experiment {args.experiment!r}; available: {', '.join(names)}"
                       ) from None
    trial_name = args.trial
    if not hasattr(mod, trial_name):
        raise CLIError(f"experiment {args.experiment!r} has no function {trial_name!r}")
    config_factory = getattr(mod, "default_config", None)
    config = config_factory() if config_factory else None
    try:
        df = run_trials(getattr(mod, trial_name), config, args.seeds, root_seed=args.root_seed,
                        workers=args.workers, scheduler=args.scheduler, out=args.out,
                        lock_timeout=args.lock_timeout)
    except (ResultsFileError, ResultsLockedError, SchedulerError, ValueError, TypeError) as exc:
        raise CLIError(str(exc)) from None
    except SweepError as exc:
        if len(exc.results):
            print(exc.results.describe().T.to_string())
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(df.describe().T.to_string() if len(df) else "no results")
    return 0


def _figures(args) -> int:
    figs = sorted((ROOT / "figures").glob("*.png"))
    for f in figs:
        print(f.relative_to(ROOT))
    print(f"{len(figs)} figures (regenerate with: make reproduce)")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="repro", description="Command line of the repro companion (also run as "
        "python -m repro): world files, the reproduction table, benchmarks, experiments "
        "and figures.")
    sub = p.add_subparsers(dest="command", required=True)
    w = sub.add_parser("world", help="world spec tools",
                       description="Tools for world spec files (data/worlds/*.json).")
    wsub = w.add_subparsers(dest="world_command", required=True)
    wc = wsub.add_parser(
        "check", help="validate world files and summarise them",
        description="Validate each world file and print one line per file: 'FILE: ok: "
        "summary' on stdout, or its error 'FILE: FIELD: PROBLEM' on stderr. Valid but "
        "suspicious worlds (no walls, a robot start or a person outside every room, a goal "
        "a person cannot walk to, a poster off the walls) get warning lines on stderr and "
        "still pass. Exit status 2 if any file failed, else 0.")
    wc.add_argument("files", type=Path, nargs="+", metavar="FILE", help="a world spec (JSON)")
    wc.set_defaults(func=_world)
    c = sub.add_parser("claims", help="print the reproduction table as Markdown")
    c.add_argument("--readme", action="store_true", help="write it into README.md")
    c.add_argument("--write", action="append", metavar="LETTER",
                   help="re-render paper LETTER's rows from its rules and results/ into the "
                        "table (repeatable)")
    c.add_argument("--check", action="store_true",
                   help="re-render every row from its rule and the recorded results and list "
                        "the rows that do not follow (exit 1 if any)")
    c.set_defaults(func=_claims)
    b = sub.add_parser("bench", help="run benchmarks (all, or the modules named)")
    b.add_argument("names", nargs="*")
    b.add_argument("--json", type=Path, default=None, metavar="PATH",
                   help="write every row and the machine's description to PATH (atomically)")
    b.add_argument("--compare", type=Path, default=None, metavar="PATH",
                   help="print each ratio's change against the run stored in PATH and flag "
                        "those that fell by more than 30%%")
    b.set_defaults(func=_bench)
    r = sub.add_parser("run", help="run an experiment's trials over seeds")
    r.add_argument("experiment")
    r.add_argument("--trial", default="trial")
    r.add_argument("--seeds", type=int, default=10)
    r.add_argument("--root-seed", type=int, default=0)
    r.add_argument("--workers", type=int, default=None)
    r.add_argument("--scheduler", default=None,
                   help="Dask scheduler: tcp://host:port, 'local' (a 2-process LocalCluster) "
                        "or 'processes' (default: $REPRO_SCHEDULER, else local processes)")
    r.add_argument("--out", type=Path, default=None,
                   help="results file (.csv, typed and checksummed); other sweeps' rows in it "
                        "are kept and finished trials of this one are not run again")
    r.add_argument("--lock-timeout", type=float, default=600.0,
                   help="seconds to wait for another sweep writing --out (default 600)")
    r.set_defaults(func=_run)
    f = sub.add_parser("figures", help="list the figures")
    f.set_defaults(func=_figures)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except CLIError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
