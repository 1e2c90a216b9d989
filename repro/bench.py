"""Benchmarks: time per call and the ratio against a baseline measured in the same run.

Each module in :mod:`repro.benchmarks` defines ``run() -> list[BenchRow]``. ``python -m repro
bench`` imports them all (or the ones named) and prints one table. Targets are printed beside
the measurements; nothing here asserts wall-clock time.
"""

from __future__ import annotations

import importlib
import pkgutil
import statistics
import time
from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class BenchRow:
    """One measurement: ``seconds`` per call of ``name``, and of its ``baseline`` if any."""

    name: str
    seconds: float
    baseline: str | None = None
    baseline_seconds: float | None = None
    target_s: float | None = None
    note: str = ""

    @property
    def ratio(self) -> float | None:
        if self.baseline_seconds is None or self.seconds <= 0:
            return None
        return self.baseline_seconds / self.seconds


def per_call(fn: Callable[[], object], *, min_time: float = 0.2, repeats: int = 5,
             max_calls: int = 100_000) -> float:
    """Median over ``repeats`` of the mean time per call, each repeat lasting >= ``min_time``."""
    fn()  # warm-up
    t0 = time.perf_counter()
    fn()
    one = max(time.perf_counter() - t0, 1e-7)
    n = int(min(max_calls, max(1, min_time / one)))
    samples = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        samples.append((time.perf_counter() - t0) / n)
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
        met = "" if r.target_s is None else ("yes" if r.seconds <= r.target_s else "no")
        ratio = "" if r.ratio is None else f"{r.ratio:.1f}x"
        lines.append("| " + " | ".join([r.name, _fmt(r.seconds), _fmt(r.target_s), met,
                                        r.baseline or "", _fmt(r.baseline_seconds), ratio])
                     + " |")
    return "\n".join(lines)
