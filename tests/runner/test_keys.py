"""Sweep keys that move between checkouts, and seeds computed one at a time."""

import dataclasses
import os
import subprocess
import sys
from pathlib import Path

import pytest

from repro.paths import ROOT
from repro.runner import config_hash, keys, read_results, run_trials, trial_seeds
from repro.runner.keys import canonical, trial_seed


@dataclasses.dataclass(frozen=True)
class Cfg:
    world: str
    path: Path
    n: int = 1


def test_paths_in_the_repository_are_spelled_relative_to_it(monkeypatch):
    here = Cfg(str(ROOT / "data/worlds/krose_lab.json"), ROOT / "data" / "worlds")
    text = canonical(here)
    assert str(ROOT) not in text and "'<repo>/data/worlds/krose_lab.json'" in text
    # the same config in another checkout hashes the same: its results file is resumed there
    other = Path("/elsewhere/checkout")
    moved = Cfg(str(other / "data/worlds/krose_lab.json"), other / "data" / "worlds")
    want = config_hash(here)
    monkeypatch.setattr(keys, "_REPO", (str(other),))
    assert config_hash(moved) == want
    # a path outside the repository, and a string that only starts like it, are unchanged
    assert "'/elsewhere/checkoutX/a'" in canonical("/elsewhere/checkoutX/a")
    assert canonical("/tmp/x.json") == "'/tmp/x.json'"


def cfg_trial(config, seed):
    return {"n": config.n, "seed_mod": seed % 11}


def test_a_results_file_copied_to_another_checkout_is_resumed(tmp_path):
    """Run a sweep, then ask a second interpreter that imports the package from a copy of
    the checkout elsewhere whether it would resume it: it runs nothing."""
    out = tmp_path / "s.csv"
    cfg = Cfg(str(ROOT / "data/worlds/krose_lab.json"), ROOT / "data")
    run_trials(cfg_trial, cfg, 3, workers=1, out=out, progress=False)
    copy = tmp_path / "checkout"
    (copy / "data" / "worlds").mkdir(parents=True)
    os.symlink(ROOT / "repro", copy / "repro")  # the same code, found under another root
    code = f"""
import sys; sys.path.insert(0, {str(copy)!r})
from repro.runner import config_hash
import dataclasses
from pathlib import Path
@dataclasses.dataclass(frozen=True)
class Cfg:
    world: str
    path: Path
    n: int = 1
Cfg.__module__, Cfg.__qualname__ = {Cfg.__module__!r}, {Cfg.__qualname__!r}
c = Cfg({str(copy / "data/worlds/krose_lab.json")!r}, Path({str(copy / "data")!r}))
print(config_hash(c))
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       cwd=tmp_path, timeout=120)
    assert r.returncode == 0, r.stderr
    assert set(read_results(out)["config_hash"]) == {r.stdout.strip()}


@pytest.mark.parametrize("root", [0, 7, 2 ** 63 + 5])
def test_one_trial_seed_alone_equals_the_spawned_one(root):
    seeds = trial_seeds(50, root)
    assert [trial_seed(root, i) for i in (0, 1, 17, 49)] == [seeds[i] for i in (0, 1, 17, 49)]
