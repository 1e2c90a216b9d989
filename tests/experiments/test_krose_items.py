"""Kröse et al. (2002) items: ``python -m repro item ID`` writes what ``registry.compute`` gives.

A small config (5 optimiser iterations per supervised fit, 2 test runs) keeps each item to
seconds. For the cheapest item (``CHILD``) the command line runs in a child process, so nothing
is shared with the in-process computation but the code (a number that depends on the process,
e.g. on hash order, fails there). The others run the command line in this process, whose
shared runs the direct computation then reuses: a config or seed count that the command line
gets wrong misses the memo, is computed afresh and differs. Notebook 02 recomputes every item
in a fresh kernel against the recorded values.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from repro import registry
from repro.cli import main
from repro.experiments.krose import KroseConfig
from repro.paths import ROOT
from repro.reference import record
from repro.rules import load_rules

SMALL = ("maxiter=5",)
N = 2


def _small() -> KroseConfig:
    return KroseConfig(maxiter=5)


def _cli(*argv, out: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "REPRO_OUTPUT_DIR": str(out / "scratch")}
    return subprocess.run([sys.executable, "-m", "repro", *argv], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=600)


def _load(path: Path) -> dict:
    data = json.loads(path.read_text())
    data.pop("_rules", None)
    return data


RESULT_ITEMS = [i for i, r in load_rules("K").items() if r["kind"] == "result"]
CHILD = "K-C1"


def test_every_item_of_the_paper_has_its_function():
    items = registry.items("K")
    assert {it.id for it in items} >= set(load_rules("K"))
    for it in items:
        assert it.compute is not None and it.config is KroseConfig, it.id


@pytest.mark.parametrize("item", RESULT_ITEMS)
def test_command_line_writes_what_the_registry_computes(item, tmp_path, monkeypatch, capsys):
    args = ["item", item, "--seeds", str(N), "--out", str(tmp_path / "cli")]
    for s in SMALL:
        args += ["--set", s]
    if item == CHILD:
        proc = _cli(*args, out=tmp_path)
        assert proc.returncode == 0, proc.stderr[-2000:]
        assert f"{item}:" in proc.stdout
    else:
        monkeypatch.setenv("REPRO_OUTPUT_DIR", str(tmp_path / "scratch"))
        assert main(args) == 0
        assert f"{item}:" in capsys.readouterr().out
    got = _load(tmp_path / "cli" / f"{item.replace('/', '_')}.json")
    it = registry.item(item)
    record(item, registry.compute(item, _small(), N), directory=tmp_path / "here",
           digits=int(it.extra.get("digits", 6)))
    assert got == _load(tmp_path / "here" / f"{item.replace('/', '_')}.json")


@pytest.mark.parametrize("trial", ["risk", "markov", "change"])
def test_every_trial_runs_from_the_command_line(trial, tmp_path, monkeypatch, capsys):
    # in this process: `python -m repro` itself is run by the CHILD item above
    monkeypatch.setenv("REPRO_OUTPUT_DIR", str(tmp_path / "scratch"))
    assert main(["run", "krose", "--trial", trial, "--seeds", "1", "--workers", "1",
                 "--set", "maxiter=2", "--set", "q_max=3", "--set", "markov_q=2"]) == 0
    assert "seed" in capsys.readouterr().out
