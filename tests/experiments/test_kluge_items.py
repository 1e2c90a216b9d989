"""Notebook 04's items (repro.experiments.kluge.items): ``repro item ID`` writes what the item
function computes, every kluge trial runs from the command line, and the runs are shared."""

import ast
import json
from dataclasses import replace

import pytest

from repro import registry
from repro.cli import main
from repro.experiments import kluge as K
from repro.experiments.kluge import runs as KR
from repro.reference import record
from repro.rules import load_rules

#: config fields that shorten the long items (the comparison uses the same config)
SHORT = {
    "T-F3": ["guide_max_cycles=60"],
    "T-A2": ["station_cycles=30"],
    "T-A1": ["a1_cycles=40"],
    "T-C1": ["tc1_seconds=3.0", "tc1_seconds_15hz=1.0"],
    "T-C2": ["c2_sizes=(10, 20, 50)"],
}
#: items whose second computation starts from empty shared runs (a cheap one): it checks that
#: recomputing in the same process gives the same numbers. The others reuse the command line's
#: shared runs, so the second computation checks the command line's config and seed count (a
#: different config misses the memo, is computed afresh and differs) at half the cost;
#: notebook 04 recomputes every item in a fresh kernel against the recorded values.
FRESH = {"T-A1"}
#: results that are times on this machine (not reproducible run to run)
TIMES = {"T-C2": {"exp_flow", "exp_networkx", "exp_flow_small", "cycle_ms"}}


def _results(path):
    data = json.loads(path.read_text())
    data.pop("_rules", None)
    return data


def _config(sets):
    changes = dict(s.split("=", 1) for s in sets)
    return replace(K.KlugeConfig(), **{k: ast.literal_eval(v) for k, v in changes.items()})


def test_every_item_has_a_function_and_the_notebooks_config():
    ids = {it.id for it in registry.items("T")}
    assert ids == set(load_rules("T"))
    for it in registry.items("T"):
        assert it.compute is not None and it.config is K.KlugeConfig, it.id


@pytest.mark.parametrize("item", ["T-F3", "T-F4", "T-F4/setup", "T-A1", "T-A2", "T-M1",
                                  "T-C1", "T-C2", "T-C3"])
def test_repro_item_writes_what_the_item_function_computes(item, tmp_path, capsys):
    sets = SHORT.get(item, [])
    argv = ["item", item, "--seeds", "2", "--out", str(tmp_path / "cli")]
    for s in sets:
        argv += ["--set", s]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert f"{item}: " in out and "wrote" in out
    name = item.replace("/", "_") + ".json"
    cli = _results(tmp_path / "cli" / name)
    if item in FRESH:
        KR._station_run.cache_clear()  # every shared run: recompute, not the CLI's runs
    record(item, registry.compute(item, _config(sets), 2), directory=tmp_path / "fn")
    fn = _results(tmp_path / "fn" / name)
    for k in TIMES.get(item, ()):
        assert k in cli and k in fn
        cli.pop(k), fn.pop(k)
    assert cli == fn


@pytest.mark.parametrize("trial, sets", [
    ("tc1", ["n_people=2", "n_cycles=4"]),
    ("following", ["n_people=2", "n_cycles=4"]),
    ("guide", ["max_cycles=20"]),
    ("scale", ["n_people=5", "n_cycles=3"]),
])
def test_every_kluge_trial_runs_and_stores_its_rows(trial, sets, tmp_path, capsys):
    out = tmp_path / "sweep.csv"
    argv = ["run", "kluge", "--trial", trial, "--seeds", "1", "--workers", "1",
            "--out", str(out)]
    for s in sets:
        argv += ["--set", s]
    rc = main(argv)
    _, err = capsys.readouterr()
    assert rc == 0, err
    assert out.exists() and out.stat().st_size > 0


def test_guide_trial_is_the_runs_of_the_guide_item():
    """The command line's guide trial is the item's run: same config, same seed, same run."""
    cfg = K.GuideConfig(max_cycles=40)
    row = K.trial_guide(cfg, 3)
    full = K.run_guide(replace(K.SceneConfig(), n_people=6, methods=("flow",)), 3,
                       max_cycles=40)
    assert row == {k: full[k] for k in ("cycles_tracked", "cause", "seconds")}
    assert all(isinstance(v, int | float | str) for v in row.values())


def test_tc1_seed_counts_follow_the_3hz_count():
    assert KR.tc1_counts(20) == {3.0: 20, 1.0: 10, 15.0: 6}
    assert KR.tc1_counts(2) == {3.0: 2, 1.0: 1, 15.0: 1}
    with pytest.raises(ValueError, match="n_seeds"):
        KR.tc1_counts(0)


def test_unknown_tc1_rate_is_one_line(refuses):
    cfg = replace(K.KlugeConfig(), tc1_rates=(2.0,))
    refuses(lambda: KR.tc1_sweeps(cfg, 1), ValueError, "tc1_rates")


def test_the_guide_item_runs_what_the_command_line_runs():
    """T-F3's runs are ``repro run kluge --trial guide --seeds 20 --set max_cycles=10000``:
    the trial's default config with the item's cap, root seed 0."""
    cfg = K.KlugeConfig()
    assert KR.guide_config(cfg) == replace(K.GuideConfig(), max_cycles=cfg.guide_max_cycles)
    assert cfg.f3_root_seed == 0


def test_repro_item_says_when_a_short_run_leaves_the_rule_without_a_verdict(tmp_path, capsys):
    """60 cycles lose no guide in either seed: the loss hazard's mean time is infinite, which
    the rule refuses to judge; the results are still written and the command says why."""
    argv = ["item", "T-F3", "--seeds", "2", "--out", str(tmp_path), "--set",
            "guide_max_cycles=60"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "T-F3: no verdict for these settings" in out and "not finite" in out
    assert (tmp_path / "T-F3.json").exists()
