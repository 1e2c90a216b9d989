"""Do the notebook checks still catch a changed model constant after `make reproduce`?

    .venv/bin/python tools/regression_demo.py                  # the default mutations below
    .venv/bin/python tools/regression_demo.py --only W-slip    # one of them
    .venv/bin/python tools/regression_demo.py --json out.json

For each mutation (a file, a text to replace, its replacement, the notebook it affects and,
optionally, the unit tests of ``make test`` that mirror the mutated module) this copies the
tracked files of the work tree, as they are now, into a scratch directory (never the work
tree itself), applies the replacement there and then does what `make reproduce` followed by
`make test` does to that notebook and that module:

1. executes the notebook in place (jupytext --update, nbconvert --execute --inplace), which
   rewrites its stored outputs, its results and its table rows, so the exact comparison of
   the summary cell no longer helps;
2. ``repro claims --check`` (the table against its rules, as `make reproduce` ends);
3. runs nbval on the notebook (--nbval-lax, outputs to a temporary REPRO_OUTPUT_DIR);
4. runs the mutation's unit tests (``pytest -q`` on the listed files, as `make unit` would).

A mutation is *caught* if step 1 stops on a failed check (then `make reproduce` fails; steps
3 and 4 still run only with --always-nbval) or any of steps 2-4 fails. The first failing
check's message of each step is reported. The scratch copy imports its own `repro`
(PYTHONPATH), with the work tree's .venv. Slow (one or two notebook runs per mutation) and
not part of CI.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
BIN = ROOT / ".venv" / "bin"

# (name, file, old text, new text, notebook[, unit tests]): realistic slips of a model constant,
# then a slip in the humanoid's walking frames and one in the table's engine (with the unit
# tests of make test that mirror the mutated module)
MUTATIONS = [
    ("W-slip-split", "repro/world/robot.py",
     "heading = theta + th - 0.5 * self.noise.slip * abs(distance)",
     "heading = theta + th - 0.25 * self.noise.slip * abs(distance)",
     "notebooks/00_worlds_and_sensors.py"),
    ("W-crowd-force+10%", "repro/world/crowd.py",
     "PEOPLE_STRENGTH = 1.5", "PEOPLE_STRENGTH = 1.65",
     "notebooks/00_worlds_and_sensors.py"),
    ("M-table1-swap", "repro/estimation/markov.py",
     "TABLE1_FORWARD = (0.20, 0.60, 0.15, 0.05)",
     "TABLE1_FORWARD = (0.60, 0.20, 0.15, 0.05)",
     "notebooks/01_markov_legged.py"),
    ("M-legged-slip", "repro/experiments/martin/trials.py",
     "slip: float = 0.08", "slip: float = 0.12",
     "notebooks/01_markov_legged.py"),
    ("K-parzen-width", "repro/appearance/parzen.py",
     "- d2 / (2.0 * h * h)", "- d2 / (h * h)",
     "notebooks/02_omnidirectional_appearance.py"),
    ("H-camera-fov", "repro/humanoid/camera.py",
     "hfov_deg: float = 60.9", "hfov_deg: float = 62.0",
     "notebooks/05_humanoid_persistent_localization.py"),
    ("H-slip-yaw", "repro/humanoid/walk.py",
     "mu_theta: float = np.radians(-1.0)", "mu_theta: float = np.radians(-1.2)",
     "notebooks/05_humanoid_persistent_localization.py"),
    # the sideways slip applied in the odometry frame (after the slip) instead of the world's
    ("H-slip-frame", "repro/humanoid/walk.py",
     "self.slip = compose([shift[0], shift[1], 0.0], compose(turn, self.slip))",
     "self.slip = compose(compose(turn, self.slip), [shift[0], shift[1], 0.0])",
     "notebooks/05_humanoid_persistent_localization.py", ["tests/humanoid"]),
    # a control that gets the same verdict as ours counted as rejected
    ("claims-control-rank", "repro/claims.py",
     "VERDICT_RANK[cv] < VERDICT_RANK[verdict]", "VERDICT_RANK[cv] <= VERDICT_RANK[verdict]",
     "notebooks/02_omnidirectional_appearance.py",
     ["tests/test_claims.py", "tests/test_claims_pins.py"]),
]

_ANSI = re.compile(r"\x1b\[[0-9;]*m")
_FAIL = re.compile(r"\b(ReferenceCheckError|ReferenceFileError|KeyError|ValueError|"
                   r"AssertionError): (.+)")


def _first_failure(text: str) -> str:
    """The first check message in a notebook's or pytest's output (colour codes removed)."""
    for line in _ANSI.sub("", text).splitlines():
        m = _FAIL.search(line)
        if m and not m.group(2).startswith("Traceback"):
            return f"{m.group(1)}: {m.group(2).strip()[:240]}"
    tail = " ".join(_ANSI.sub("", text).split())[-300:]
    return f"(no check message found) ...{tail}"


def _failed_tests(text: str) -> list[str]:
    """The ``FAILED tests/...::name`` lines of pytest's short summary (test ids only)."""
    out = []
    for line in _ANSI.sub("", text).splitlines():
        if line.startswith("FAILED "):
            out.append(line[len("FAILED "):].split(" - ", 1)[0])
    return out


def scratch_copy(dest: Path) -> None:
    """The tracked files of the work tree, as they are now, copied to ``dest``."""
    files = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, check=True,
                           capture_output=True).stdout.decode().split("\0")
    for f in filter(None, files):
        src = ROOT / f
        if src.is_file():
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / f)


def run_one(name, file, old, new, notebook, tests=(), always_nbval=False, keep=False) -> dict:
    scratch = Path(tempfile.mkdtemp(prefix=f"regression-{name}-"))
    try:
        scratch_copy(scratch)
        path = scratch / file
        text = path.read_text()
        if text.count(old) != 1:
            return {"mutation": name, "result": f"not applied: {old!r} occurs "
                    f"{text.count(old)} times in {file}"}
        path.write_text(text.replace(old, new))
        env = {**os.environ, "PYTHONPATH": str(scratch), "MPLBACKEND": "Agg",
               "PYTHONHASHSEED": "0", "REPRO_PROGRESS": "plain",
               "PYDEVD_DISABLE_FILE_VALIDATION": "1"}
        env.pop("REPRO_OUTPUT_DIR", None)
        probe = subprocess.run([str(BIN / "python"), "-c", "import repro; print(repro.__file__)"],
                               env=env, cwd=scratch, capture_output=True, text=True)
        if not probe.stdout.startswith(str(scratch)):
            return {"mutation": name, "result": f"scratch copy not imported: {probe.stdout}"}
        nb_py = scratch / notebook
        nb = nb_py.with_suffix(".ipynb")
        subprocess.run([str(BIN / "jupytext"), "--quiet", "--to", "ipynb", "--update",
                        str(nb_py)], env=env, cwd=scratch, check=True)
        rep = subprocess.run([str(BIN / "jupyter"), "nbconvert", "--log-level=WARN", "--to",
                              "notebook", "--execute", "--inplace",
                              "--ExecutePreprocessor.timeout=1200",
                              "--ExecutePreprocessor.record_timing=False", str(nb)],
                             env=env, cwd=scratch, capture_output=True, text=True)
        out = {"mutation": name, "file": file, "old": old, "new": new, "notebook": notebook,
               "reproduce": "ok" if rep.returncode == 0 else "failed"}
        if rep.returncode != 0:
            out["reproduce_failure"] = _first_failure(rep.stdout + rep.stderr)
        if rep.returncode == 0:
            chk = subprocess.run([str(BIN / "python"), "-m", "repro", "claims", "--check"],
                                 env=env, cwd=scratch, capture_output=True, text=True)
            out["claims_check"] = "passed" if chk.returncode == 0 else "failed"
            if chk.returncode != 0:
                out["claims_check_failure"] = " ".join((chk.stdout + chk.stderr).split())[:300]
        if rep.returncode == 0 or always_nbval:
            with tempfile.TemporaryDirectory() as tmp:
                nbv = subprocess.run([str(BIN / "pytest"), "-q", "-p", "no:cacheprovider",
                                      "--nbval-lax", "--nbval-current-env", str(nb)],
                                     env={**env, "REPRO_OUTPUT_DIR": tmp}, cwd=scratch,
                                     capture_output=True, text=True)
            out["nbval"] = "passed" if nbv.returncode == 0 else "failed"
            if nbv.returncode != 0:
                out["nbval_failure"] = _first_failure(nbv.stdout + nbv.stderr)
            if tests:
                unit = subprocess.run([str(BIN / "pytest"), "-q", "-p", "no:cacheprovider",
                                       *tests], env=env, cwd=scratch, capture_output=True,
                                      text=True)
                out["unit_tests"] = list(tests)
                out["unit"] = "passed" if unit.returncode == 0 else "failed"
                if unit.returncode != 0:
                    out["unit_failures"] = _failed_tests(unit.stdout)
        caught = "failed" in (out["reproduce"], out.get("claims_check"), out.get("nbval"),
                              out.get("unit"))
        out["result"] = "caught" if caught else "NOT caught"
        return out
    finally:
        if keep:
            print(f"{name}: scratch copy kept in {scratch}", file=sys.stderr)
        else:
            shutil.rmtree(scratch, ignore_errors=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", action="append", help="run only the named mutation(s)")
    ap.add_argument("--mutations", type=Path,
                    help="JSON list of [name, file, old, new, notebook(, unit tests)] to use "
                         "instead")
    ap.add_argument("--always-nbval", action="store_true",
                    help="run nbval even when the notebook already failed to execute")
    ap.add_argument("--keep", action="store_true", help="keep the scratch copies")
    ap.add_argument("--json", type=Path, help="write the results here")
    args = ap.parse_args(argv)
    muts = json.loads(args.mutations.read_text()) if args.mutations else MUTATIONS
    if args.only:
        muts = [m for m in muts if m[0] in args.only]
        if not muts:
            print(f"regression_demo: no mutation named {args.only}", file=sys.stderr)
            return 2
    results = []
    for m in muts:
        r = run_one(*m, always_nbval=args.always_nbval, keep=args.keep)
        results.append(r)
        where = (r.get("reproduce_failure") or r.get("claims_check_failure")
                 or r.get("nbval_failure") or "")
        if r.get("unit_failures"):
            n = len(r["unit_failures"])
            where = (where + "; " if where else "") + f"{n} unit tests fail, e.g. " \
                f"{r['unit_failures'][0]}"
        print(f"| {r['mutation']} | {r['result']} | reproduce {r.get('reproduce', '-')}, "
              f"claims --check {r.get('claims_check', 'skipped')}, "
              f"nbval {r.get('nbval', 'skipped')}, unit {r.get('unit', 'not listed')} | "
              f"{where} |", flush=True)
    if args.json:
        args.json.write_text(json.dumps(results, indent=1) + "\n")
    return 0 if all(r["result"] == "caught" for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
