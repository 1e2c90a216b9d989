"""Command line: ``repro {world, claims, item, bench, run, figures}`` (or ``python -m repro``).

Errors in user input (a malformed world file, an unknown benchmark, a bad flag) print one
line on stderr and exit with status 2.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from repro.cli import claims as claims_cli
from repro.cli import item as item_cli
from repro.cli import run as run_cli
from repro.cli.bench import _bench
from repro.cli.common import CLIError
from repro.cli.figures import _figures
from repro.cli.run import _with_settings  # noqa: F401  (tests use _with_settings)
from repro.cli.world import _world

__all__ = ["CLIError", "build_parser", "main"]


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="repro", description="Command line of the repro companion (also run as "
        "python -m repro): world files, the reproduction table, benchmarks, experiments "
        "and figures.")
    from repro import __version__

    p.add_argument("--version", action="version", version=f"repro {__version__}")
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
    claims_cli.add_parser(sub)
    item_cli.add_parser(sub)
    b = sub.add_parser("bench", help="run benchmarks (all, or the modules named)")
    b.add_argument("names", nargs="*")
    b.add_argument("--json", type=Path, default=None, metavar="PATH",
                   help="write every row and the machine's description to PATH (atomically)")
    b.add_argument("--compare", type=Path, default=None, metavar="PATH",
                   help="print each ratio's change against the run stored in PATH and flag "
                        "those that fell by more than 30%%")
    b.set_defaults(func=_bench)
    run_cli.add_parser(sub)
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
    except KeyboardInterrupt as exc:  # Ctrl-C: one line (a sweep says what it kept)
        print(str(exc) if str(exc).startswith("interrupted") else "interrupted",
              file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (``repro figures | head``): stop quietly
        import os

        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # Python's own flush at exit would raise again
        return 0


if __name__ == "__main__":
    sys.exit(main())
