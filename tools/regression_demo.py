"""Do the notebook checks still catch a changed model constant after `make reproduce`?

    .venv/bin/python tools/regression_demo.py                  # the default mutations below
    .venv/bin/python tools/regression_demo.py --only W-slip    # one of them
    .venv/bin/python tools/regression_demo.py --json out.json

For each mutation (a file, a text to replace, its replacement, the notebook it affects) this
copies the tracked files of the work tree, as they are now, into a scratch directory (never
the work tree itself), applies the replacement there and then does what `make reproduce`
followed by `make nbtest` does to that notebook:

1. executes it in place (jupytext --update, nbconvert --execute --inplace), which rewrites
   its stored outputs, so the exact comparison of the summary cell no longer helps;
2. runs nbval on it (--nbval-lax, outputs to a temporary REPRO_OUTPUT_DIR).

A mutation is *caught* if step 1 stops on a failed check (then `make reproduce` fails; step 2
is skipped unless --always-nbval) or step 2 fails. The first failing check's message is
reported. The scratch copy imports its own `repro` (PYTHONPATH), with the work tree's .venv.
Slow (one or two notebook runs per mutation) and not part of CI.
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

# (name, file, old text, new text, notebook): realistic slips of a model constant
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


def scratch_copy(dest: Path) -> None:
    """The tracked files of the work tree, as they are now, copied to ``dest``."""
    files = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, check=True,
                           capture_output=True).stdout.decode().split("\0")
    for f in filter(None, files):
        src = ROOT / f
        if src.is_file():
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / f)


def run_one(name, file, old, new, notebook, always_nbval=False, keep=False) -> dict:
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
        if rep.returncode == 0 or always_nbval:
            with tempfile.TemporaryDirectory() as tmp:
                nbv = subprocess.run([str(BIN / "pytest"), "-q", "-p", "no:cacheprovider",
                                      "--nbval-lax", "--nbval-current-env", str(nb)],
                                     env={**env, "REPRO_OUTPUT_DIR": tmp}, cwd=scratch,
                                     capture_output=True, text=True)
            out["nbval"] = "passed" if nbv.returncode == 0 else "failed"
            if nbv.returncode != 0:
                out["nbval_failure"] = _first_failure(nbv.stdout + nbv.stderr)
        caught = out["reproduce"] == "failed" or out.get("nbval") == "failed"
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
                    help="JSON list of [name, file, old, new, notebook] to use instead")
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
        where = r.get("reproduce_failure") or r.get("nbval_failure") or ""
        print(f"| {r['mutation']} | {r['result']} | reproduce {r.get('reproduce', '-')}, "
              f"nbval {r.get('nbval', 'skipped')} | {where} |", flush=True)
    if args.json:
        args.json.write_text(json.dumps(results, indent=1) + "\n")
    return 0 if all(r["result"] == "caught" for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
