"""Mutation testing of the algorithm modules against the unit tests (``make mutation``).

For each module (default: every entry of ``MODULES``) the script builds a scratch copy of the
package, the tests and the data in a temporary directory, configures ``mutmut`` there to
mutate only ``repro/<module>/`` and to run only the module's mirrored tests
(``tests/<module>/``), runs ``mutmut run``, reads the verdict of every mutant from mutmut's
``mutants/**/*.py.meta`` files and records, per module,

* the counts per verdict (killed, survived, timeout, no tests, ...),
* the score ``(killed + timeout) / (every mutant that was run)``,
* every surviving mutant with its diff (``mutmut show``),
* the survivors judged equivalent by hand (``equivalent``: name -> one-line reason, read from
  ``tools/mutation_equivalent.json``, where each entry also keeps the mutant's diff: an entry
  whose diff no longer matches the survivor of that name (the source changed and mutmut
  renumbered) is not applied and is listed under ``equivalent_stale``), and the score with
  them left out (``score_without_equivalent``),

in ``results/mutation.json`` (through :func:`repro.paths.results_dir`). The file is rewritten
atomically (temporary file + rename) and merged with the modules already in it, so modules can
be run one at a time::

    python tools/mutation.py tracking
    python tools/mutation.py estimation active --max-children 2

A full run of a module can take an hour on a loaded machine.  ``--budget SECONDS`` stops it
and records the verdicts so far (the rest "not checked", the entry ``partial``); ``--harvest
DIR`` records those of an interrupted run from its scratch directory.  After tests are added,
``--recheck`` runs only the survivors again, and ``--recheck --only-tests FILES`` runs them
against the added test files only (a survivor passed every other test already); survivors
judged equivalent are not run again (they stay survived, which can only understate the score)::

    python tools/mutation.py active --recheck --only-tests tests/active/test_vectorised.py

``--sample N`` (with ``--seed S``, default 0) runs a uniform random sample of N of the
module's mutants instead of all of them: mutmut runs mutants in source order, so the verdicts
of a budget-stopped full run are those of the first files only, a biased sample.  The names
of all mutants come from mutmut's own generation step alone (:data:`_GENERATE`: the
``copy_src_dir`` / ``copy_also_copy_files`` / ``setup_source_paths`` / ``create_mutants``
block that ``mutmut run`` begins with, called in a subprocess in the scratch directory, which
writes ``mutants/`` and the ``*.py.meta`` files with every verdict unset; reading mutmut
3.8.1's source: ``mutmut results --all`` only reads meta files that a run has written, and
``mutmut run`` with a name that matches nothing first collects the stats of the whole test
suite, a full test run, and only then stops on an assertion).  Of the sorted names N are
drawn with ``numpy.random.default_rng(seed).choice(..., replace=False)``
(:func:`sample_names`) and passed to ``mutmut run NAME...``, which keeps the generated files
(their mtime is newer than the source's) and runs only those.  The entry records ``sample``
(``n``, ``seed``, ``population``: every mutant generated), counts only the sampled mutants
(``mutants`` is N), is partial only if a sampled mutant got no verdict, and has a 95% Wilson
interval (:func:`wilson_interval`) of both scores (``score_interval``,
``score_without_equivalent_interval``; the finite population correction is left out, which
only widens it).  ``--recheck`` of a sampled entry runs its sampled survivors again and keeps
``sample``::

    python tools/mutation.py runner --sample 250 --budget 2400 --max-children 1

After every module the table of scores between the ``<!-- mutation:start -->`` and
``<!-- mutation:end -->`` markers of README.md is rewritten from the JSON
(:func:`readme_table`; ``--readme`` rewrites it without running anything).

Apart from README.md and the JSON, the work tree is never modified: mutmut writes only inside
the scratch directory. Not part of
CI (a full run takes tens of minutes); not imported by the package.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import tomllib
from collections import Counter
from math import sqrt
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from repro.paths import results_dir  # noqa: E402

#: the modules under mutation and the tests run against each (glob patterns, relative to the
#: root, expanded when the run starts: a pattern that matches nothing is an error)
MODULES = {
    "estimation": ["tests/estimation"],
    "active": ["tests/active"],
    "tracking": ["tests/tracking"],
    "appearance": ["tests/appearance"],
    "sensors": ["tests/sensors"],
    "humanoid": ["tests/humanoid"],
    "world": ["tests/world"],
    "runner": ["tests/runner"],
    "robustness": ["tests/test_robustness.py", "tests/robustness"],
    "rules": ["tests/test_rules_*.py", "tests/test_claims.py", "tests/test_claims_pins.py",
              "tests/test_claims_bad_inputs.py"],
    "expressions": ["tests/test_rules_*.py", "tests/test_claims.py", "tests/test_claims_pins.py",
                    "tests/test_claims_bad_inputs.py"],
    "claims": ["tests/test_claims.py", "tests/test_claims_pins.py", "tests/test_rules_*.py",
               "tests/test_claims_bad_inputs.py"],
    "reference": ["tests/test_reference.py", "tests/test_reference_pins.py",
                  "tests/test_claims.py"],
    "registry": ["tests/test_registry_pins.py"],
    "experiments": ["tests/experiments"],
}
#: modules that are one file, not a package directory repro/<module>/
FILES = {"rules": "repro/rules.py", "expressions": "repro/expressions.py",
         "claims": "repro/claims.py",
         "reference": "repro/reference.py", "registry": "repro/registry.py"}
#: mutmut exit codes, as in mutmut.stats.status_by_exit_code (kept here so that a mutmut
#: upgrade that changes them shows up as an "unknown" verdict instead of a wrong score)
STATUS = {1: "killed", 3: "killed", 0: "survived", 5: "no tests", 33: "no tests",
          34: "skipped", 35: "suspicious", 36: "timeout", 37: "caught by type check",
          24: "timeout", -24: "timeout", 152: "timeout", 255: "timeout", -11: "segfault",
          -9: "segfault", None: "not checked", 2: "interrupted"}
#: copied into the scratch directory (results/: the claims tests re-render the shipped table)
COPIED = ("repro", "tests", "data", "results")
#: hand-judged equivalent survivors, per module: {name: {"reason": ..., "diff": ...}}
EQUIVALENT_FILE = ROOT / "tools" / "mutation_equivalent.json"
README = ROOT / "README.md"
README_MARKERS = ("<!-- mutation:start -->", "<!-- mutation:end -->")


def _toml_list(items) -> str:
    return "[" + ", ".join(json.dumps(str(i)) for i in items) + "]"


def display(module: str) -> str:
    """The module's path as the table shows it: ``repro/claims.py``, ``repro/humanoid``."""
    return FILES.get(module, f"repro/{module}")


def source_pattern(module: str) -> str:
    """mutmut's ``only_mutate`` pattern of ``module``: its file, or every file of its package."""
    return FILES.get(module, f"repro/{module}/*")


def expand_tests(patterns: list[str]) -> list[str]:
    """The test files and directories that ``patterns`` (globs under the root) name."""
    out = []
    for pat in patterns:
        hits = sorted(str(p.relative_to(ROOT)) for p in ROOT.glob(pat))
        if not hits:
            raise SystemExit(f"tests: {pat!r} matches no file or directory under {ROOT}")
        out += [h for h in hits if h not in out]
    return out


def _scratch(module: str, tests: list[str], work: Path, deselect: tuple[str, ...] = (),
             timeout_multiplier: float | None = None) -> Path:
    """A copy of the project in which mutmut mutates ``repro/<module>`` (or its file) only;
    the tests ``deselect`` names (pytest node ids) are left out of every run.
    ``timeout_multiplier``: mutmut's (its default 15): a mutant's run is stopped as a timeout
    after (estimated seconds of its tests + 1) x this much wall time (twice that in CPU)."""
    for name in COPIED:
        shutil.copytree(ROOT / name, work / name,
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc", ".hypothesis"))
    text = (ROOT / "pyproject.toml").read_text()
    if "[tool.mutmut]" in text:
        raise SystemExit("pyproject.toml already has a [tool.mutmut] section; this script "
                         "writes its own per module")
    text += (
        "\n[tool.mutmut]\n"
        'source_paths = ["repro"]\n'
        f"only_mutate = [{json.dumps(source_pattern(module))}]\n"
        f"pytest_add_cli_args_test_selection = {_toml_list(expand_tests(tests))}\n"
        "pytest_add_cli_args = "
        f"{_toml_list(['-p', 'no:cacheprovider', '-q', *_deselect_args(deselect)])}\n"
        'also_copy = ["data", "results"]\n'
        + (f"timeout_multiplier = {float(timeout_multiplier)!r}\n"
           if timeout_multiplier is not None else "")
    )
    (work / "pyproject.toml").write_text(text)
    return work


def _deselect_args(deselect) -> list[str]:
    return [a for node in deselect for a in ("--deselect", node)]


def _verdicts(work: Path) -> dict[str, str]:
    out = {}
    for meta in sorted((work / "mutants").rglob("*.py.meta")):
        data = json.loads(meta.read_text())
        for name, code in data["exit_code_by_key"].items():
            out[name] = STATUS.get(code, f"unknown ({code})")
    return out


_DIFFS = """
import json, sys
from mutmut.mutation.diff_apply import get_diff_for_mutant
names = json.load(open(sys.argv[1]))
out = {}
for name, path in names.items():
    try:
        out[name] = get_diff_for_mutant(name, path=path)
    except Exception as e:  # a diff is a convenience; never lose the verdicts over it
        out[name] = f"(no diff: {e!r})"
json.dump(out, open(sys.argv[2], "w"))
"""


def _diffs(work: Path, names: list[str], env: dict) -> dict[str, str]:
    """The +/- lines of every mutant in ``names`` (mutmut's own diff, one process for all)."""
    if not names:
        return {}
    paths = {}
    for n in names:
        mod = n.rsplit(".", 1)[0].replace(".", "/")  # repro/tracking/x
        pkg = work / mod / "__init__.py"
        paths[n] = f"{mod}/__init__.py" if pkg.exists() else f"{mod}.py"
    (work / "survivors.json").write_text(json.dumps(paths))
    subprocess.run([sys.executable, "-c", _DIFFS, "survivors.json", "diffs.json"], cwd=work,
                   env=env, capture_output=True, text=True, timeout=1800)
    try:
        raw = json.loads((work / "diffs.json").read_text())
    except (OSError, ValueError):
        return {n: "(no diff)" for n in names}
    return {n: "\n".join(ln for ln in raw.get(n, "").splitlines()
                         if ln.startswith(("+", "-")) and not ln.startswith(("+++", "---")))
            for n in names}


_GENERATE = """
import sys
from os import makedirs
from mutmut.__main__ import (copy_also_copy_files, copy_src_dir, create_mutants,
                             set_mutant_under_test, setup_source_paths,
                             store_lines_covered_by_tests)
set_mutant_under_test("mutant_generation")
makedirs("mutants", exist_ok=True)
copy_src_dir()
copy_also_copy_files()
setup_source_paths()
store_lines_covered_by_tests()
create_mutants(int(sys.argv[1]))
"""


def _generate(work: Path, env: dict, max_children: int) -> list[str]:
    """Let mutmut generate the mutants in ``work`` without running any; their sorted names."""
    log = subprocess.run([sys.executable, "-c", _GENERATE, str(max_children)], cwd=work,
                         env=env, capture_output=True, text=True, timeout=1800)
    names = sorted(_verdicts(work))
    if log.returncode != 0 or not names:
        sys.stderr.write(log.stdout[-4000:] + log.stderr[-4000:])
        raise SystemExit(f"mutmut generated no mutants in {work} (exit {log.returncode})")
    return names


def sample_names(names, n: int, seed: int = 0) -> list[str]:
    """``n`` of ``names`` drawn uniformly without replacement (all if there are not more),
    by ``numpy.random.default_rng(seed)`` from the sorted names; returned sorted."""
    import numpy as np

    population = sorted(names)
    if n >= len(population):
        return population
    rng = np.random.default_rng(seed)
    return sorted(str(x) for x in rng.choice(population, size=n, replace=False))


def wilson_interval(successes: int, n: int, z: float = 1.959964) -> list[float] | None:
    """The Wilson score interval of a binomial proportion (95% for the default ``z``)."""
    if n <= 0:
        return None
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z / denom * sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return [round(max(0.0, centre - half), 4), round(min(1.0, centre + half), 4)]


def source_digest(module: str) -> str:
    """sha256 over the module's source files: a re-check is valid only for the same code."""
    h = hashlib.sha256()
    files = ([ROOT / FILES[module]] if module in FILES
             else sorted((ROOT / "repro" / module).rglob("*.py")))
    for path in files:
        h.update(str(path.relative_to(ROOT)).encode() + b"\0" + path.read_bytes())
    return h.hexdigest()


def _sigint_default() -> None:
    # a background job of a non-interactive shell (``cmd &``) starts with SIGINT ignored, and
    # an ignored signal stays ignored across exec: the tests that send themselves SIGINT
    # (tests/runner: Ctrl-C in a sweep) would then fail the clean run and stop mutmut at once
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _run_mutmut(args: list[str], cwd: Path, env: dict, budget: float | None):
    """Run mutmut (with SIGINT at its default, see :func:`_sigint_default`); after ``budget``
    seconds stop it (and its forked children)."""
    proc = subprocess.Popen(args, cwd=cwd, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=_sigint_default)
    try:
        out, err = proc.communicate(timeout=budget)
        return subprocess.CompletedProcess(args, proc.returncode, out, err), False
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGTERM)
        try:
            out, err = proc.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            out, err = proc.communicate()
        return subprocess.CompletedProcess(args, proc.returncode, out, err), True


def run_module(module: str, tests: list[str], max_children: int,
               previous: dict | None = None, budget: float | None = None,
               only_tests: list[str] | None = None, skip: frozenset = frozenset(),
               deselect: tuple[str, ...] = (), sample: int | None = None,
               seed: int = 0, timeout_multiplier: float | None = None) -> dict:
    """Run mutmut on one module; returns its entry of results/mutation.json.

    With ``previous`` (the module's entry of an earlier run on the same source), only its
    surviving mutants are run again: tests are only ever added, so a mutant killed then is
    still killed, and its earlier verdict is kept.  With ``only_tests`` as well, the survivors
    are run against those test files only (the tests added since): a survivor already passed
    every other test, so one failing new test kills it, and one that no new test reaches
    ("no tests") stays survived.  Survivors in ``skip`` (judged equivalent) are not run
    again and stay survived, which can only understate the score.  With ``sample`` (and no
    ``previous``), only ``sample`` mutants drawn by :func:`sample_names` are run.
    ``timeout_multiplier`` is passed to mutmut (:func:`_scratch`) and recorded in the entry;
    a re-check uses the earlier run's unless another is given.
    """
    env = dict(os.environ, PYTHONHASHSEED="0", MPLBACKEND="Agg", REPRO_PROGRESS="off")
    env.pop("REPRO_OUTPUT_DIR", None)
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory(prefix=f"repro-mutation-{module}-") as tmp:
        if timeout_multiplier is None and previous:
            timeout_multiplier = previous.get("timeout_multiplier")
        work = _scratch(module, only_tests if (previous and only_tests) else tests, Path(tmp),
                        deselect, timeout_multiplier)
        mutmut = str(Path(sys.executable).parent / "mutmut")
        names = sorted(set(previous["survived"]) - skip) if previous else []
        if previous and not names:
            return dict(previous, seconds=0.0)
        drawn = None
        if sample is not None and not previous:
            population = _generate(work, env, max_children)
            names = sample_names(population, sample, seed)
            drawn = {"n": len(names), "seed": seed, "population": len(population),
                     "names": names}
            (work / "sample.json").write_text(json.dumps(drawn))  # for --harvest
        log, stopped = _run_mutmut([mutmut, "run", "--max-children", str(max_children), *names],
                                   work, env, budget)
        entry = entry_from_work(module, tests, work, env, log, stopped, previous,
                                bool(only_tests), time.monotonic() - t0, skip, drawn)
        if timeout_multiplier is not None:
            entry["timeout_multiplier"] = float(timeout_multiplier)
        return entry


def entry_from_work(module: str, tests: list[str], work: Path, env: dict, log, stopped: bool,
                    previous: dict | None, only_new: bool, seconds: float,
                    skip: frozenset = frozenset(), drawn: dict | None = None) -> dict:
    """The module's entry from the verdicts mutmut left in the scratch directory ``work``
    (also of a run that was interrupted: ``--harvest``); with ``drawn`` (the sample: ``n``,
    ``seed``, ``population``, ``names``) only the sampled mutants' verdicts count."""
    names = sorted(set(previous["survived"]) - skip) if previous else []
    verdicts = _verdicts(work)
    if drawn is not None:
        drawn_names = set(drawn["names"])
        verdicts = {n: v for n, v in verdicts.items() if n in drawn_names}
        if set(verdicts) != drawn_names:
            raise SystemExit(f"sample of {display(module)}: sampled names missing from mutants/")
    if previous:
        verdicts = {n: v for n, v in verdicts.items() if n in names}
        if set(verdicts) != set(names):
            raise SystemExit(f"re-check of {display(module)}: the earlier survivors are not "
                             "all mutants of the current code; run it in full")
        if only_new:  # passed every earlier test; not reached by the new ones: still alive
            verdicts = {n: "survived" if v == "no tests" else v for n, v in verdicts.items()}
        # a re-check stopped by --budget before a survivor was run: it is still a survivor
        verdicts = {n: "survived" if v == "not checked" else v for n, v in verdicts.items()}
    if not verdicts:
        if log is not None:
            sys.stderr.write(log.stdout[-4000:] + log.stderr[-4000:])
        raise SystemExit(f"mutmut produced no mutants for {display(module)}")
    counts = Counter(verdicts.values())
    survivors = _diffs(work, sorted(n for n, v in verdicts.items() if v == "survived"), env)
    if previous:  # earlier verdicts of every mutant that was not run again
        counts = Counter(previous["counts"]) - Counter({"survived": len(names)}) + counts
        survivors.update({n: d for n, d in previous["survived"].items() if n in skip})
    stopped = stopped or counts["not checked"] > 0
    run = sum(c for v, c in counts.items() if v not in ("not checked", "skipped", "no tests"))
    killed = counts["killed"] + counts["timeout"]
    sample = ({k: drawn[k] for k in ("n", "seed", "population")} if drawn is not None
              else (previous or {}).get("sample"))
    return {
        **({"sample": sample} if sample else {}),
        "partial": stopped,  # stopped early: "not checked" mutants were never run
        "module": display(module),
        "tests": tests,
        "mutants": sum(counts.values()),
        "source_sha256": source_digest(module),
        "rechecked_survivors": len(names),
        "counts": dict(sorted(counts.items())),
        "score": round(killed / run, 4) if run else None,
        "survived": survivors,
        "no_tests": sorted(set(previous.get("no_tests", []) if previous else [])
                           | {n for n, v in verdicts.items() if v == "no tests"}),
        "seconds": round(seconds, 1),
        # the last run over every mutant (a re-check of survivors keeps the earlier figure)
        "seconds_full": (round(seconds, 1) if not previous
                         else previous.get("seconds_full", None if previous.get(
                             "rechecked_survivors") else previous["seconds"])),
    }


def load_equivalent(path: Path = EQUIVALENT_FILE) -> dict[str, dict]:
    """The hand-written list of equivalent mutants per module (empty if there is none)."""
    if not path.exists():
        return {}
    data = json.loads(path.read_text())
    for module, entries in data.items():
        for name, e in entries.items():
            if not (isinstance(e, dict) and e.get("reason") and "diff" in e):
                raise SystemExit(f"{path.name}: {module} {name}: needs a reason and a diff")
    return data


def apply_equivalent(entry: dict, judged: dict[str, dict]) -> dict:
    """Add ``equivalent``, ``equivalent_stale`` and ``score_without_equivalent`` to ``entry``.

    A judgement applies only to a current survivor with the same diff; the score without the
    equivalent mutants leaves them out of the mutants that were run.  A sampled entry also gets
    the 95% Wilson interval of both scores.
    """
    survived = entry["survived"]
    eq = {n: e["reason"] for n, e in sorted(judged.items())
          if n in survived and survived[n] == e["diff"]}
    # of a sample, a judged mutant that is not among the survivors was most likely not drawn:
    # stale only if it survived with another diff
    stale = (set(judged) - set(eq) if not entry.get("sample")
             else {n for n in judged if n in survived and n not in eq})
    entry = dict(entry, equivalent=eq, equivalent_stale=sorted(stale))
    counts = Counter(entry["counts"])
    run = sum(c for v, c in counts.items() if v not in ("not checked", "skipped", "no tests"))
    killed = counts["killed"] + counts["timeout"]
    entry["score_without_equivalent"] = (round(killed / (run - len(eq)), 4)
                                         if run > len(eq) else None)
    if entry.get("sample"):  # a sample's score is an estimate: its 95% interval
        entry["score_interval"] = wilson_interval(killed, run)
        entry["score_without_equivalent_interval"] = wilson_interval(killed, run - len(eq))
    return entry


def _pct(x) -> str:
    return "n/a" if x is None else f"{100 * x:.1f}%"


def _secs(e: dict) -> str:
    full = e.get("seconds_full")
    budget = f" (budget {e['budget']:g})" if e.get("budget") else ""
    if not e.get("rechecked_survivors"):
        return f"{e['seconds']}{budget}"
    return f"{'not recorded' if full is None else full}{budget} / {e['seconds']}"


def _pct_ci(score, interval) -> str:
    if interval is None:
        return _pct(score)
    return f"{_pct(score)} ({_pct(interval[0])} to {_pct(interval[1])})"


def readme_table(data: dict) -> str:
    """Markdown table of the scores per module in ``data`` (results/mutation.json)."""
    rows = ["| module | mutants | killed | survived | no tests | timeout | equivalent | score "
            "| score without equivalent | seconds (full run / last re-check) |",
            "|---" * 10 + "|"]
    for m in MODULES:
        e = data.get("modules", {}).get(m)
        if e is None:
            rows.append(f"| {display(m)} | not yet run |  |  |  |  |  |  |  |  |")
            continue
        c = e["counts"]
        s = e.get("sample")
        name = e["module"] + (f" (sample of {s['n']} of {s['population']}, seed {s['seed']})"
                              if s else "") + (f" (partial: {c.get('not checked', 0)} not run)"
                                               if e.get("partial") else "") + (
            f" (timeout at {e['timeout_multiplier']:g} x the tests' time)"
            if e.get("timeout_multiplier") else "")
        eq_ci = e.get("score_without_equivalent_interval")
        rows.append(f"| {name} | {e['mutants']} | {c.get('killed', 0)} | "
                    f"{c.get('survived', 0)} | {c.get('no tests', 0)} | {c.get('timeout', 0)} | "
                    f"{len(e.get('equivalent', {}))} | "
                    f"{_pct_ci(e['score'], e.get('score_interval'))} | "
                    f"{_pct_ci(e.get('score_without_equivalent', e['score']), eq_ci)} | "
                    f"{_secs(e)} |")
    return "\n".join(rows) + "\n"


def write_readme(data: dict, readme: Path = README) -> None:
    """Rewrite the table between :data:`README_MARKERS` in README.md."""
    text = readme.read_text()
    start, end = README_MARKERS
    if start not in text or end not in text:
        raise SystemExit(f"{readme}: no {start} ... {end} markers to write the table between")
    head, rest = text.split(start, 1)
    _, tail = rest.split(end, 1)
    tmp = readme.with_suffix(".md.tmp")
    tmp.write_text(head + start + "\n" + readme_table(data) + end + tail)
    tmp.replace(readme)


def write_atomic(path: Path, data: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(data, f, indent=1, sort_keys=True)
            f.write("\n")
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("modules", nargs="*", default=list(MODULES),
                    help=f"modules under repro/ (default: {' '.join(MODULES)})")
    ap.add_argument("--max-children", type=int, default=os.cpu_count() or 2)
    ap.add_argument("--budget", type=float, default=None,
                    help="stop mutmut after this many seconds per module and record the "
                         "verdicts so far (the rest 'not checked', the entry marked partial)")
    ap.add_argument("--harvest", type=Path, default=None,
                    help="record the verdicts left in the scratch directory of an interrupted "
                         "run of one module (partial if a mutant has none), instead of running "
                         "mutmut")
    ap.add_argument("--only-tests", nargs="+", default=None,
                    help="with --recheck: run the survivors against these test files only "
                         "(the tests added since the last run)")
    ap.add_argument("--deselect", nargs="+", default=(), metavar="NODEID",
                    help="leave these tests (pytest node ids) out of the run, e.g. one that "
                         "fails on the unmutated code because a shipped output is stale; "
                         "recorded in the entry")
    ap.add_argument("--sample", type=int, default=None, metavar="N",
                    help="run only N mutants drawn uniformly at random from all the module's "
                         "mutants (recorded with a 95%% interval of the score)")
    ap.add_argument("--seed", type=int, default=0, help="seed of --sample (default 0)")
    ap.add_argument("--timeout-multiplier", type=float, default=None, metavar="X",
                    help="stop a mutant's run as a timeout (counted as killed) after "
                         "(estimated seconds of its tests + 1) x X of wall time; mutmut's "
                         "default is 15 (recorded in the entry)")
    ap.add_argument("--recheck", action="store_true",
                    help="run only the survivors of the last run (same source code required)")
    ap.add_argument("--out", type=Path, default=None,
                    help="output file (default: results/mutation.json)")
    ap.add_argument("--readme", action="store_true",
                    help="only re-apply tools/mutation_equivalent.json to the JSON and rewrite "
                         "the README table from it (runs no mutants)")
    args = ap.parse_args(argv)
    bad = [m for m in args.modules if m not in MODULES]
    if bad:
        ap.error(f"modules: unknown {bad}; choose from {sorted(MODULES)}")
    if args.timeout_multiplier is not None and not args.timeout_multiplier >= 1:
        ap.error(f"--timeout-multiplier: X >= 1 expected, got {args.timeout_multiplier}")
    if args.sample is not None and (args.sample < 1 or args.recheck or args.harvest):
        ap.error("--sample: N >= 1, and not with --recheck (which keeps the sample) or "
                 "--harvest (which reads it from the scratch directory)")
    out = args.out or results_dir() / "mutation.json"
    judged = load_equivalent()
    if args.readme:
        data = json.loads(out.read_text())
        for m, entry in data.get("modules", {}).items():
            data["modules"][m] = apply_equivalent(entry, judged.get(m, {}))
        write_atomic(out, data)
        if args.out is None:
            write_readme(data)
        return 0
    for m in args.modules:
        print(f"== mutation testing {display(m)} against {' '.join(MODULES[m])}", flush=True)
        previous = None
        if args.recheck:
            old = json.loads(out.read_text()).get("modules", {}) if out.exists() else {}
            previous = old.get(m)
            if previous is None or previous.get("source_sha256") not in (None, source_digest(m)):
                raise SystemExit(f"--recheck: no earlier run of {display(m)} on this source")
        if args.harvest is not None:
            env = dict(os.environ, PYTHONHASHSEED="0", MPLBACKEND="Agg")
            started = (args.harvest / "pyproject.toml").stat().st_mtime  # written at the start
            drawn_file = args.harvest / "sample.json"
            drawn = json.loads(drawn_file.read_text()) if drawn_file.exists() else None
            # partial only if a mutant (of the sample) got no verdict before the interruption
            entry = entry_from_work(m, MODULES[m], args.harvest, env, None, False, None, False,
                                    time.time() - started, drawn=drawn)
            used = tomllib.loads((args.harvest / "pyproject.toml").read_text())
            multiplier = used.get("tool", {}).get("mutmut", {}).get("timeout_multiplier")
            if multiplier is not None:  # the one the interrupted run used
                entry["timeout_multiplier"] = float(multiplier)
        else:
            skip = frozenset(n for n, e in judged.get(m, {}).items()
                             if previous and previous["survived"].get(n) == e["diff"])
            entry = run_module(m, MODULES[m], args.max_children, previous, args.budget,
                               args.only_tests, skip, tuple(args.deselect), args.sample,
                               args.seed, args.timeout_multiplier)
            entry["deselected"] = sorted(set(args.deselect)
                                         | set((previous or {}).get("deselected", [])))
        if args.harvest is None and not args.recheck:
            entry["budget"] = args.budget  # seconds allowed for this full run (None: no limit)
        elif previous is not None and "budget" in previous:
            entry["budget"] = previous["budget"]
        entry = apply_equivalent(entry, judged.get(m, {}))
        # re-read just before writing: other modules may have been written meanwhile
        data = json.loads(out.read_text()) if out.exists() else {}
        data.setdefault("modules", {})[m] = entry
        data["tool"] = "mutmut " + _mutmut_version()
        write_atomic(out, data)  # after every module, so an interrupted run keeps its results
        if args.out is None:
            write_readme(data)
        print(f"   {entry['mutants']} mutants, score {entry['score']} "
              f"({entry['score_without_equivalent']} without {len(entry['equivalent'])} "
              f"equivalent), {len(entry['survived'])} survived ({entry['seconds']} s)",
              flush=True)
    return 0


def _mutmut_version() -> str:
    from importlib.metadata import version

    return version("mutmut")


if __name__ == "__main__":
    raise SystemExit(main())
