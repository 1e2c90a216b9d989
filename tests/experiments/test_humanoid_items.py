"""Paper H's registry items: ``repro item ID`` writes what ``registry.compute`` returns, and
every trial ``repro run humanoid`` lists runs from the command line.

For the cheapest item (``CHILD``) the command line runs in a child process, so nothing is
shared with the direct computation but the code (a number that depends on the process fails
there). The others run the command line in this process, whose shared runs the direct
computation then reuses: a seed count the command line gets wrong misses the memo, is
computed afresh and differs. Notebook 05 recomputes every item in a fresh kernel against the
recorded values."""

import json
import subprocess
import sys

import pytest

from repro import registry
from repro.cli import main
from repro.experiments import EXPERIMENTS
from repro.reference import record
from repro.rules import load_rules

RULES = load_rules("H")
#: small seed counts that keep each item to a few seconds
SMALL = {"H-F1": 2, "H-F7": 2, "H-C1": 1, "H-M1": 3}  # H-F7 runs 5: both sides by then
CHILD = "H-F4"


def _stored(path):
    data = json.loads(path.read_text())
    data.pop("_rules", None)
    return data


@pytest.mark.parametrize("item_id", [it.id for it in registry.items("H")])
def test_every_item_has_its_function_and_config(item_id):
    it = registry.item(item_id)
    assert it.compute is not None and it.config is not None and it.n_seeds >= 1
    assert it.seconds > 0


@pytest.mark.parametrize("item_id", [i for i, r in RULES.items() if r["kind"] == "result"])
def test_repro_item_writes_what_registry_compute_returns(item_id, tmp_path, capsys):
    n = SMALL.get(item_id, 1)
    cli = tmp_path / "cli"
    argv = ["item", item_id, "--seeds", str(n), "--out", str(cli)]
    if item_id == CHILD:
        proc = subprocess.run([sys.executable, "-m", "repro", *argv], capture_output=True,
                              text=True, timeout=600)
        assert proc.returncode == 0, proc.stderr
    else:
        assert main(argv) == 0
        assert f"{item_id}: " in capsys.readouterr().out
    direct = tmp_path / "direct"
    record(item_id, registry.compute(item_id, None, n), directory=direct)
    name = f"{item_id}.json"
    assert _stored(cli / name) == _stored(direct / name)


@pytest.mark.parametrize("trial", EXPERIMENTS["humanoid"][1])
def test_every_listed_trial_runs_from_the_command_line(trial, capsys):
    small = {"open_loop": ["--set", "distance=0.2"], "closed_loop": ["--set", "distance=0.2"]}
    rc = main(["run", "humanoid", "--trial", trial, "--seeds", "1", "--workers", "1",
               *small.get(trial, [])])
    out, err = capsys.readouterr()
    assert rc == 0, err
    assert out.startswith("1 seed, ") and " rows" in out  # repro run's grouped summary


def test_shared_sweeps_are_reused_by_the_notebook():
    from repro.experiments.humanoid import items_walking as H2

    cfg = registry.item("H-F1").default_config()
    assert H2.f1_walks(cfg, 2) is H2.f1_walks(cfg, 2)
