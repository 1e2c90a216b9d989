"""``repro bench``: benchmarks as ratios against a baseline timed with them, row by row."""

from __future__ import annotations

from repro.cli.common import CLIError, checkout


def _bench(args) -> int:
    checkout("repro bench", "data/worlds")
    from repro import bench

    stored = None
    if args.compare is not None and args.compare.exists():
        try:  # read before the run: --compare and --json may name the same file
            stored = bench.read_json(args.compare)
        except ValueError as exc:
            raise CLIError(str(exc)) from None
    try:
        gen = bench.iter_rows(args.names or None)
        rows = []
        print(bench.table_header(), flush=True)
        for r in gen:  # each row as soon as it is measured
            rows.append(r)
            print(bench.table_line(r), flush=True)
    except ValueError as exc:
        raise CLIError(str(exc)) from None
    if args.json is not None:
        print(f"wrote {bench.write_json(rows, args.json)}")
    if args.compare is not None:
        _compare(bench, rows, stored, args.compare)
    return 0


def _compare(bench, rows, stored, path) -> None:
    if stored is None:
        print(f"no stored run at {path}: nothing to compare")
        return
    here, there = bench.cpu_key(bench.machine_info()), bench.cpu_key(stored.get("machine", {}))
    if there is None or here != there:
        what = "does not record its CPU family and model" if there is None else (
            f"comes from another CPU ({there[0]}, family {there[1]}, model {there[2]}; "
            f"this one: {here[0]}, family {here[1]}, model {here[2]})")
        print(f"the stored run at {path} {what}: ratios not compared")
        return
    changes = bench.compare(bench.rows_to_dicts(rows), stored["rows"])
    n_first = sum(c["flag"] for c in changes)
    if n_first:
        print(f"\n{n_first} ratio(s) fell by more than 30%: measuring their modules again")
    changes = bench.confirm_falls(changes, stored["rows"], bench.run)
    print(f"\nratios against the stored run of {stored.get('created', '?')} (same CPU):")
    print(bench.comparison_table(changes))
    fell = [c["name"] for c in changes if c["flag"]]
    print(f"{len(fell)} ratio(s) fell by more than 30% in two measurements"
          + (": " + "; ".join(fell) if fell else ""))
