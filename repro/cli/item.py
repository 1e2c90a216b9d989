"""``repro item ID``: reproduce one row of the reproduction table from the command line.

Runs the item's registry function (:func:`repro.registry.compute`) with the notebook's config
and seed count, or the ones given, writes its results JSON into a scratch directory (``--out``
to choose it), and prints the row that the table's own rule computes from them.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from repro.cli.common import CLIError, checkout

DEFAULT_OUT = Path("build") / "item"


def _list() -> int:
    from repro import registry
    from repro.rules import load_rules

    rules = load_rules()
    print(f"{'item':<11} {'kind':<15} {'seeds':>5} {'est.':>7}  claim")
    for it in registry.items():
        rule = rules.get(it.id)
        if rule is None and it.compute is None:
            continue
        kind = rule["kind"] if rule else "figure"
        if it.compute is None:
            seeds, est = "-", "notebook"
        else:
            seeds, est = str(it.n_seeds), (f"{it.seconds:.0f} s" if it.seconds else "?")
        claim = (rule or {}).get("claim", it.caption or "")
        print(f"{it.id:<11} {kind:<15} {seeds:>5} {est:>7}  {claim[:70]}")
    print("est.: measured time at the notebook's seed count on one core; 'notebook': recorded "
          "by its notebook only (no item function)")
    return 0


def _item(args) -> int:
    root = checkout("repro item", "data/reference", "data/worlds")
    from repro import registry
    from repro.claims import ClaimRuleError, render_row
    from repro.cli.run import _with_settings
    from repro.paths import results_search_path
    from repro.reference import record, record_control
    from repro.rules import load_rules

    if args.list:
        return _list()
    if not args.id:
        raise CLIError("give an item ID (repro item --list shows them)")
    try:
        it = registry.item(args.id)
    except registry.RegistryError as exc:
        raise CLIError(str(exc)) from None
    if it.compute is None:
        raise CLIError(f"{it.id}: has no item function yet; its notebook "
                       f"notebooks/{registry.paper(it.letter).notebook}.py records it")
    if args.seeds is not None:
        from repro.cli.run import MAX_SEEDS, _whole

        args.seeds = _whole("--seeds", args.seeds, 1, MAX_SEEDS, "")  # one error line
    try:
        cfg = _with_settings(it.default_config(), args.set or ())
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    from repro.runner import scaled

    n = scaled(it.n_seeds) if args.seeds is None else args.seeds
    out = Path(args.out) if args.out is not None else root / DEFAULT_OUT
    t0 = time.perf_counter()
    how = "the notebook's config" if not args.set else "config " + ", ".join(args.set)
    print(f"{it.id}: running with {n} seeds ({how})", file=sys.stderr, flush=True)
    values = it.compute(cfg, n)
    digits = int(it.extra.get("digits", 6))  # as the notebook records it
    record(it.id, values, directory=out, digits=digits)
    wrote = [out / f"{it.id.replace('/', '_')}.json"]
    if args.control:
        if it.control is None:
            raise CLIError(f"{it.id}: declares no negative control")
        record_control(it.id, it.compute(it.control.config(cfg), n), directory=out,
                       digits=digits)
        wrote.append(out / "control" / f"{it.id.replace('/', '_')}.json")
    seconds = time.perf_counter() - t0
    rule = load_rules(it.letter).get(it.id)
    if rule is not None:
        try:
            row = render_row(it.id, rule, [out, *results_search_path()])
        except ClaimRuleError as exc:
            # a short run (few seeds, a low cap) may leave a name the rule reads undefined,
            # e.g. no loss at all: the results are written, the rule just cannot judge them
            row = None
            print(f"{it.id}: no verdict for these settings ({exc})")
        if row is not None:
            print(f"{row['item']}: {row['verdict']} - {row['claim']}")
            for c in ("paper", "ours", "criterion", "control", "cause"):
                if row[c]:
                    print(f"  {c}: {row[c]}")
    print(f"{it.id}: {seconds:.1f} s; wrote {', '.join(str(p) for p in wrote)}")
    return 0


def add_parser(sub) -> None:
    p = sub.add_parser(
        "item", help="reproduce one row of the table (repro item P-C1; --list)",
        description="Run one item's function with the notebook's config and seed count (or "
        "the given ones), write its results JSON into a scratch directory (default "
        f"{DEFAULT_OUT}/ in the checkout; --out to choose) and print its row of the "
        "reproduction table, computed by the table's own rule.")
    p.add_argument("id", nargs="?", metavar="ID", help="an item ID, e.g. P-C1")
    p.add_argument("--list", action="store_true",
                   help="list the items with their seed counts and estimated times")
    p.add_argument("--seeds", default=None, metavar="N",
                   help="seed count (default: the notebook's, times REPRO_SCALE)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a field of the item's config (repeatable)")
    p.add_argument("--out", default=None, metavar="DIR",
                   help="where to write the results JSON (default: build/item/)")
    p.add_argument("--control", action="store_true",
                   help="also run the rule's negative control and show the control column")
    p.set_defaults(func=_item)
