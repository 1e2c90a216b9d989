"""Benchmarks: time per call and the ratio against a baseline measured with it.

Each module in :mod:`repro.benchmarks` defines ``rows(quick=False)``, a generator of
:class:`BenchRow` (and ``run(quick=False) -> list[BenchRow]``, the same as a list). ``python -m
repro bench`` imports them all (or the ones named) and prints each row as it finishes.
Targets are printed beside the measurements; nothing here asserts time.

How a row is timed (:func:`measure`, :func:`timed_row`): the call and its baseline alternate,
round by round (call, baseline, call, baseline, ...), so that both see the same state of a
shared machine; each round repeats its function for at least ``min_time`` seconds. A row
reports the **minimum over rounds of the CPU time of the calling thread** per call (other
processes on the machine do not count, and the fastest round has the least interference)
and the **median over rounds of the wall time** per call. The ratio divides the baseline's
CPU time by the call's, for the same problem size (the baseline's name says what it is).
Code that runs on several threads (``threads=True``) is measured in wall time instead (the
minimum over rounds; the CPU time of one thread says nothing about it).

Results as data: :func:`write_json` stores every row with the machine's description
(:func:`machine_info`: CPU model, family, model and vector flags from ``/proc/cpuinfo``, core
count, kernel, numpy / scipy / numba / llvmlite / OpenBLAS versions), atomically.
:func:`compare` sets the ratios of a run against a stored run **from the same CPU model**
(family, model and model name; another CPU is reported, not compared) and marks those that
fell by more than a fraction (30 % by default); the command line measures a row again
before it reports a fall (:func:`confirm_falls`: a fall counts only when it repeats).
"""

from __future__ import annotations

import importlib
import json
import math
import os
import pkgutil
import platform
import statistics
import tempfile
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, replace
from pathlib import Path

__all__ = ["BenchRow", "Timing", "measure", "timed_row", "per_call", "run", "iter_rows",
           "table", "table_header", "table_line", "machine_info", "cpu_key", "write_json",
           "read_json", "rows_to_dicts", "compare", "confirm_falls", "comparison_table"]


@dataclass(frozen=True)
class BenchRow:
    """One measurement: ``seconds`` per call of ``name``, and of its ``baseline`` if any.

    ``seconds`` / ``baseline_seconds`` are the figures the target and the ratio use: the
    minimum CPU time of the calling thread per call (``clock="cpu"``) or, for code on
    several threads, the minimum wall time (``clock="wall"``). ``wall_s`` /
    ``baseline_wall_s`` are the median wall times per call. ``module`` is the benchmark
    module that made the row (set by :func:`run`).
    """

    name: str
    seconds: float
    baseline: str | None = None
    baseline_seconds: float | None = None
    target_s: float | None = None
    note: str = ""
    target_ratio: float | None = None  # a target on the ratio against the baseline
    wall_s: float | None = None
    baseline_wall_s: float | None = None
    clock: str = "cpu"
    module: str | None = None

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


@dataclass(frozen=True)
class Timing:
    """Per-call times of one function over the rounds of :func:`measure`."""

    cpu: float  # minimum over rounds of the calling thread's CPU seconds per call
    wall: float  # median over rounds of wall seconds per call
    wall_min: float  # minimum over rounds of wall seconds per call
    calls: int  # calls per round
    rounds: int


def _calls_for(fn: Callable[[], object], min_time: float, max_calls: int) -> int:
    fn()  # warm-up (compilation, caches)
    t0 = time.perf_counter()
    fn()
    one = max(time.perf_counter() - t0, 1e-7)
    return int(min(max_calls, max(1, math.ceil(min_time / one))))


def _round(fn: Callable[[], object], n: int) -> tuple[float, float]:
    c0, w0 = time.thread_time(), time.perf_counter()
    for _ in range(n):
        fn()
    return (time.thread_time() - c0) / n, (time.perf_counter() - w0) / n


def measure(fn: Callable[[], object], baseline: Callable[[], object] | None = None, *,
            rounds: int = 7, min_time: float = 0.05, baseline_rounds: int | None = None,
            baseline_min_time: float | None = None,
            max_calls: int = 100_000) -> tuple[Timing, Timing | None]:
    """Time ``fn`` and ``baseline`` in alternating rounds (see module doc).

    Each round of a function calls it ``n`` times, ``n`` chosen once so that a round lasts at
    least ``min_time`` (``baseline_min_time`` for the baseline; a slow baseline, seconds per
    call, then runs once per round). The baseline runs in the first ``baseline_rounds``
    rounds (all by default), each right after a round of ``fn``.
    """
    if rounds < 1:
        raise ValueError(f"rounds must be >= 1, got {rounds}")
    nb_rounds = rounds if baseline_rounds is None else max(1, min(rounds, baseline_rounds))
    n_fn = _calls_for(fn, min_time, max_calls)
    n_base = (_calls_for(baseline, min_time if baseline_min_time is None else baseline_min_time,
                         max_calls) if baseline is not None else 0)
    got: dict[str, list[tuple[float, float]]] = {"fn": [], "base": []}
    for r in range(rounds):
        got["fn"].append(_round(fn, n_fn))
        if baseline is not None and r < nb_rounds:
            got["base"].append(_round(baseline, n_base))

    def timing(samples, n) -> Timing:
        cpu = [c for c, _ in samples]
        wall = [w for _, w in samples]
        return Timing(min(cpu), statistics.median(wall), min(wall), n, len(samples))

    return timing(got["fn"], n_fn), (timing(got["base"], n_base) if baseline is not None
                                     else None)


def timed_row(name: str, fn: Callable[[], object], baseline: str | None = None,
              baseline_fn: Callable[[], object] | None = None, *, target_s: float | None = None,
              target_ratio: float | None = None, note: str = "", threads: bool = False,
              **measure_kw) -> BenchRow:
    """A :class:`BenchRow` for ``fn`` (and ``baseline_fn``, named ``baseline``) timed by
    :func:`measure`; ``threads``: the code runs on several threads (wall-time figures)."""
    t, b = measure(fn, baseline_fn, **measure_kw)
    pick = (lambda x: x.wall_min) if threads else (lambda x: x.cpu)
    return BenchRow(name, pick(t), baseline if b is not None else None,
                    pick(b) if b is not None else None, target_s=target_s, note=note,
                    target_ratio=target_ratio, wall_s=t.wall,
                    baseline_wall_s=b.wall if b is not None else None,
                    clock="wall" if threads else "cpu")


def per_call(fn: Callable[[], object], *, min_time: float = 0.2, repeats: int = 5,
             max_calls: int = 100_000, clock: Callable[[], float] = time.perf_counter) -> float:
    """Median over ``repeats`` of the mean time per call, each repeat lasting >= ``min_time``
    (one function alone; benchmark rows time a call with its baseline by :func:`measure`).

    ``clock``: wall time by default; ``time.thread_time`` gives the calling thread's CPU time.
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


def _module(name: str):
    known = available()
    if name not in known:
        raise ValueError(f"no benchmark module {name!r}; available: {', '.join(known)}")
    return importlib.import_module(f"repro.benchmarks.{name}")


def iter_rows(names: Iterable[str] | None = None) -> Iterator[BenchRow]:
    """The rows of the named benchmark modules (all by default), each as soon as it is
    measured, with its ``module`` set."""
    names = list(names or available())
    mods = [(n, _module(n)) for n in names]  # every name checked before anything runs
    for name, mod in mods:
        gen = mod.rows() if hasattr(mod, "rows") else mod.run()
        for r in gen:
            yield replace(r, module=name)


def run(names: list[str] | None = None) -> list[BenchRow]:
    """Every row of the named benchmark modules (all by default)."""
    return list(iter_rows(names))


_HEAD = ["benchmark", "per call", "wall (median)", "target", "met", "baseline",
         "baseline per call", "ratio"]


def table_header() -> str:
    return "| " + " | ".join(_HEAD) + " |\n|" + "---|" * len(_HEAD)


def table_line(r: BenchRow) -> str:
    """One row of :func:`table`. "per call" is the minimum CPU time of the calling thread
    (marked "wall" for code on several threads: the minimum wall time)."""
    met = {None: "", True: "yes", False: "no"}[r.met]
    ratio = "" if r.ratio is None else f"{r.ratio:.1f}x"
    mark = " (wall)" if r.clock == "wall" else ""
    per = _fmt(r.seconds) + mark if r.seconds is not None else ""
    base = _fmt(r.baseline_seconds) + (mark if r.baseline_seconds is not None else "")
    return "| " + " | ".join([r.name, per, _fmt(r.wall_s), r.target_text(), met,
                              r.baseline or "", base, ratio]) + " |"


def table(rows: list[BenchRow]) -> str:
    return "\n".join([table_header()] + [table_line(r) for r in rows])


# ---------------------------------------------------------------------------------- as data
_FLAGS = ("avx512f", "avx512dq", "avx512vl", "avx2", "fma", "avx")


def _cpuinfo() -> dict:
    """Model name, family, model, stepping and vector flags of the first CPU in
    /proc/cpuinfo (empty where the file does not exist)."""
    out: dict = {}
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return out
    for line in text.split("\n\n")[0].splitlines():
        key, _, val = line.partition(":")
        key, val = key.strip(), val.strip()
        if key == "model name":
            out["model_name"] = val
        elif key in ("cpu family", "model", "stepping"):
            out[key.replace("cpu ", "")] = val
        elif key == "flags":
            have = set(val.split())
            out["flags"] = [f for f in _FLAGS if f in have]
    return out


def _version(name: str) -> str | None:
    try:
        from importlib.metadata import version

        return version(name)
    except Exception:  # not installed
        return None


def machine_info() -> dict:
    """CPU (model name, family, model, stepping, vector flags), core count, kernel, Python,
    numpy, scipy, numba, llvmlite and BLAS (OpenBLAS) versions of this machine."""
    import numpy as np

    info = _cpuinfo()
    cpu = info.get("model_name") or platform.processor() or platform.machine()
    blas = []
    try:
        from threadpoolctl import threadpool_info

        blas = [{k: d.get(k) for k in ("internal_api", "version", "num_threads", "architecture",
                                        "filepath")} for d in threadpool_info()]
    except ImportError:
        pass
    return {"cores": os.cpu_count(), "cpu": cpu, "cpu_family": info.get("family"),
            "cpu_model": info.get("model"), "cpu_stepping": info.get("stepping"),
            "cpu_flags": info.get("flags", []), "kernel": platform.release(),
            "python": platform.python_version(), "numpy": np.__version__,
            "scipy": _version("scipy"), "numba": _version("numba"),
            "llvmlite": _version("llvmlite"), "blas": blas,
            "openblas_coretype": os.environ.get("OPENBLAS_CORETYPE"),
            "platform": platform.platform()}


def cpu_key(machine: dict) -> tuple | None:
    """(model name, family, model) of a stored machine description; None when the run did
    not record family and model (then it cannot be matched to a CPU)."""
    if not machine or machine.get("cpu_family") is None or machine.get("cpu_model") is None:
        return None
    return (machine.get("cpu"), str(machine["cpu_family"]), str(machine["cpu_model"]))


def rows_to_dicts(rows: list[BenchRow]) -> list[dict]:
    """Every row as a plain dict (name, seconds, wall, baseline, ratio, targets, met, note)."""
    return [{"name": r.name, "module": r.module, "seconds": r.seconds, "wall_s": r.wall_s,
             "clock": r.clock, "baseline": r.baseline, "baseline_seconds": r.baseline_seconds,
             "baseline_wall_s": r.baseline_wall_s, "ratio": r.ratio, "target_s": r.target_s,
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
    the stored one, has ``old`` None and is never flagged. The caller makes sure both runs
    come from the same CPU (:func:`cpu_key`) and confirms a flag by measuring again
    (:func:`confirm_falls`).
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
        out.append({"name": r["name"], "baseline": r.get("baseline"),
                    "module": r.get("module"), "ratio": r["ratio"], "old": before,
                    "change": change, "flag": change is not None and change < -drop})
    return out


def confirm_falls(changes: list[dict], old_rows: list[dict], remeasure, drop: float = 0.3
                  ) -> list[dict]:
    """Measure the modules of the flagged rows again (``remeasure(module names) -> rows``)
    and keep a flag only where the ratio fell in the second measurement too; a first fall
    that did not repeat is marked ``"once"``. Returns the changes with ``flag`` (bool) and
    ``second`` (the ratio of the second measurement, or None)."""
    flagged = [c for c in changes if c["flag"]]
    if not flagged:
        return [dict(c, second=None, once=False) for c in changes]
    modules = sorted({c["module"] for c in flagged if c.get("module")})
    again = {(_key(r)): r for r in rows_to_dicts(remeasure(modules))} if modules else {}
    second = {_key(c): c for c in compare(list(again.values()), old_rows, drop)}
    out = []
    for c in changes:
        s = second.get(_key(c)) if c["flag"] else None
        repeat = bool(c["flag"] and s is not None and s["flag"])
        out.append(dict(c, flag=repeat, second=None if s is None else s["ratio"],
                        once=bool(c["flag"] and not repeat)))
    return out


def comparison_table(changes: list[dict]) -> str:
    """The comparison as Markdown, with ``FELL`` on the rows whose fall repeated."""
    lines = ["| benchmark | baseline | ratio | stored ratio | change | |",
             "|---|---|---|---|---|---|"]
    for c in changes:
        old = "" if c["old"] is None else f"{c['old']:.1f}x"
        chg = "new" if c["change"] is None else f"{100 * c['change']:+.0f}%"
        mark = "FELL" if c["flag"] else ""
        if c.get("once"):
            mark = f"fell once (again: {c['second']:.1f}x)" if c.get("second") else "fell once"
        lines.append(f"| {c['name']} | {c['baseline'] or ''} | {c['ratio']:.1f}x | {old} | "
                     f"{chg} | {mark} |")
    return "\n".join(lines)
