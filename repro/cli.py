"""Command line: ``python -m repro {world, claims, bench, run, figures}``.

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


def _world(args) -> int:
    from repro.world import WorldSpecError, load_world

    try:
        w = load_world(args.file)
    except WorldSpecError as exc:
        raise CLIError(str(exc)) from None
    seg, cir = w.segments(), w.circles()
    print(f"{args.file}: ok: world {w.name!r}, {len(seg)} surfaces, {len(w.doors)} doors, "
          f"{len(w.lights)} lights, {len(w.objects)} objects, {len(w.people)} people, "
          f"{len(w.map_points)} map points, {len(cir)} cylinders, dt = {w.dt} s")
    return 0


def _claims(args) -> int:
    from repro.claims import ClaimRuleError, claims_markdown, verify_table
    from repro.reference import CLAIMS_FILE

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

    try:
        rows = bench.run(args.names or None)
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    print(bench.table(rows))
    return 0


def _run(args) -> int:
    from repro.runner import run_trials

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
    df = run_trials(getattr(mod, trial_name), config, args.seeds, root_seed=args.root_seed,
                    workers=args.workers, scheduler=args.scheduler, out=args.out)
    print(df.describe().T.to_string() if len(df) else "no results")
    return 0


def _figures(args) -> int:
    figs = sorted((ROOT / "figures").glob("*.png"))
    for f in figs:
        print(f.relative_to(ROOT))
    print(f"{len(figs)} figures (regenerate with: make reproduce)")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m repro", description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="command", required=True)
    w = sub.add_parser("world", help="world spec tools")
    wsub = w.add_subparsers(dest="world_command", required=True)
    wc = wsub.add_parser("check", help="validate a world file and summarise it")
    wc.add_argument("file", type=Path)
    wc.set_defaults(func=_world)
    c = sub.add_parser("claims", help="print the reproduction table as Markdown")
    c.add_argument("--readme", action="store_true", help="write it into README.md")
    c.add_argument("--check", action="store_true",
                   help="re-render every row from its rule and the recorded results and list "
                        "the rows that do not follow (exit 1 if any)")
    c.set_defaults(func=_claims)
    b = sub.add_parser("bench", help="run benchmarks (all, or the modules named)")
    b.add_argument("names", nargs="*")
    b.set_defaults(func=_bench)
    r = sub.add_parser("run", help="run an experiment's trials over seeds")
    r.add_argument("experiment")
    r.add_argument("--trial", default="trial")
    r.add_argument("--seeds", type=int, default=10)
    r.add_argument("--root-seed", type=int, default=0)
    r.add_argument("--workers", type=int, default=None)
    r.add_argument("--scheduler", default=None, help="Dask scheduler address (tcp://...)")
    r.add_argument("--out", type=Path, default=None, help="CSV file; resumes if present")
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
