"""Benchmarks: time per call and the ratio against a baseline measured in the same run.

Each module in :mod:`repro.benchmarks` defines ``run() -> list[BenchRow]``. ``python -m repro
bench`` imports them all (or the ones named) and prints one table. Targets are printed beside
the measurements; nothing here asserts wall-clock time.

Results as data: :func:`write_json` stores every row with the machine's description
(:func:`machine_info`), atomically; :func:`compare` sets the ratios of a run against a stored
run and flags those that fell by more than a fraction (30 % by default).
"""

from __future__ import annotations

import importlib
import json
import os
import pkgutil
import platform
import statistics
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path


@dataclass(frozen=True)
class BenchRow:
    """One measurement: ``seconds`` per call of ``name``, and of its ``baseline`` if any."""

    name: str
    seconds: float
    baseline: str | None = None
    baseline_seconds: float | None = None
    target_s: float | None = None
    note: str = ""
    target_ratio: float | None = None  # a target on the ratio against the baseline

    @property
    def ratio(self) -> float | None:
        if self.baseline_seconds is None or self.seconds <= 0:
            return None
        return self.baseline_seconds / self.seconds

    @property
    def met(self) -> bool | None:
        """True when every target given (time, ratio) is met; None without targets."""
        checks = []
        if self.target_s is not None:
            checks.append(self.seconds <= self.target_s)
        if self.target_ratio is not None:
            checks.append(self.ratio is not None and self.ratio >= self.target_ratio)
        return all(checks) if checks else None

    def target_text(self) -> str:
        parts = [_fmt(self.target_s)] if self.target_s is not None else []
        if self.target_ratio is not None:
            parts.append(f">= {self.target_ratio:g}x")
        return ", ".join(parts)


def per_call(fn: Callable[[], object], *, min_time: float = 0.2, repeats: int = 5,
             max_calls: int = 100_000, clock: Callable[[], float] = time.perf_counter) -> float:
    """Median over ``repeats`` of the mean time per call, each repeat lasting >= ``min_time``.

    ``clock``: wall time by default; ``time.process_time`` gives the process's CPU time (all
    its threads), which other load on a shared machine inflates much less.
    """
    fn()  # warm-up
    t0 = clock()
    fn()
    one = max(clock() - t0, 1e-7)
    n = int(min(max_calls, max(1, min_time / one)))
    samples = []
    for _ in range(repeats):
        t0 = clock()
        for _ in range(n):
            fn()
        samples.append((clock() - t0) / n)
    return statistics.median(samples)


def _fmt(s: float | None) -> str:
    if s is None:
        return ""
    if s < 1e-3:
        return f"{s * 1e6:.1f} us"
    if s < 1:
        return f"{s * 1e3:.2f} ms"
    return f"{s:.2f} s"


def available() -> list[str]:
    import repro.benchmarks as pkg

    return sorted(m.name for m in pkgutil.iter_modules(pkg.__path__))


def run(names: list[str] | None = None) -> list[BenchRow]:
    rows: list[BenchRow] = []
    known = available()
    for name in names or known:
        if name not in known:
            raise ValueError(f"no benchmark module {name!r}; available: {', '.join(known)}")
        mod = importlib.import_module(f"repro.benchmarks.{name}")
        rows.extend(mod.run())
    return rows


def table(rows: list[BenchRow]) -> str:
    head = ["benchmark", "per call", "target", "met", "baseline", "baseline per call", "ratio"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        met = {None: "", True: "yes", False: "no"}[r.met]
        ratio = "" if r.ratio is None else f"{r.ratio:.1f}x"
        lines.append("| " + " | ".join([r.name, _fmt(r.seconds), r.target_text(), met,
                                        r.baseline or "", _fmt(r.baseline_seconds), ratio])
                     + " |")
    return "\n".join(lines)


# ---------------------------------------------------------------------------------- as data
def machine_info() -> dict:
    """Core count, CPU model (/proc/cpuinfo), Python, numpy and BLAS versions of this machine."""
    import numpy as np

    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    blas = []
    try:
        from threadpoolctl import threadpool_info

        blas = [{k: d.get(k) for k in ("internal_api", "version", "num_threads", "architecture",
                                        "filepath")} for d in threadpool_info()]
    except ImportError:
        pass
    return {"cores": os.cpu_count(), "cpu": cpu, "python": platform.python_version(),
            "numpy": np.__version__, "blas": blas, "platform": platform.platform()}


def rows_to_dicts(rows: list[BenchRow]) -> list[dict]:
    """Every row as a plain dict (name, seconds, baseline, ratio, targets, met, note)."""
    return [{"name": r.name, "seconds": r.seconds, "baseline": r.baseline,
             "baseline_seconds": r.baseline_seconds, "ratio": r.ratio, "target_s": r.target_s,
             "target_ratio": r.target_ratio, "met": r.met, "note": r.note} for r in rows]


def write_json(rows: list[BenchRow], path, machine: dict | None = None) -> Path:
    """Write the rows and the machine's description to ``path`` atomically (temporary file in
    the same directory, then rename), so a reader never sees half a file."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    doc = {"created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
           "machine": machine_info() if machine is None else machine,
           "rows": rows_to_dicts(rows)}
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as fh:
            json.dump(doc, fh, indent=1)
            fh.write("\n")
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def read_json(path) -> dict:
    """A stored run; ValueError naming the file if it is not one."""
    path = Path(path)
    try:
        doc = json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise ValueError(f"{path}: not a benchmark results file ({exc})") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("rows"), list):
        raise ValueError(f"{path}: not a benchmark results file (no 'rows' list)")
    return doc


def _key(row: dict) -> tuple:
    return row.get("name"), row.get("baseline")


def compare(new_rows: list[dict], old_rows: list[dict], drop: float = 0.3) -> list[dict]:
    """For every row with a ratio: the stored ratio, the relative change, and a flag when the
    ratio fell by more than ``drop`` (a fraction of the stored ratio).

    Rows are matched by (name, baseline name).  A row new in this run, or without a ratio in
    the stored one, has ``old`` None and is never flagged.
    """
    if not 0 < drop < 1:
        raise ValueError(f"drop must be a fraction in (0, 1), got {drop}")
    old = {_key(r): r.get("ratio") for r in old_rows}
    out = []
    for r in new_rows:
        if r.get("ratio") is None:
            continue
        before = old.get(_key(r))
        change = None if not before else r["ratio"] / before - 1.0
        out.append({"name": r["name"], "baseline": r.get("baseline"), "ratio": r["ratio"],
                    "old": before, "change": change,
                    "flag": change is not None and change < -drop})
    return out


def comparison_table(changes: list[dict]) -> str:
    """The comparison as Markdown, with ``FELL`` on the flagged rows."""
    lines = ["| benchmark | baseline | ratio | stored ratio | change | |",
             "|---|---|---|---|---|---|"]
    for c in changes:
        old = "" if c["old"] is None else f"{c['old']:.1f}x"
        chg = "new" if c["change"] is None else f"{100 * c['change']:+.0f}%"
        lines.append(f"| {c['name']} | {c['baseline'] or ''} | {c['ratio']:.1f}x | {old} | "
                     f"{chg} | {'FELL' if c['flag'] else ''} |")
    return "\n".join(lines)
