"""Paper M's items: ``repro item ID`` writes what the registry function computes, every item of
the table has one, and the controls run the item's own function (``repro run martin`` for
every listed trial is in tests/test_cli_experiments.py)."""

import json
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from repro import registry
from repro.cli import main
from repro.experiments import martin as M
from repro.experiments.martin import analysis as MA
from repro.reference import record
from repro.rules import load_rules

#: item -> (seed count, config changes) small enough for a test
SMALL = {"M-F5/F6": (1, {}), "M-C1": (2, {}), "M-F7": (2, {}),
         "M-F9/F10": (2, {"n_per_state": 1}),
         "M-F12/F13": (2, {"n_per_state": 1})}
#: items whose second computation starts from empty shared runs (the cheapest one): it checks
#: that recomputing in the same process gives the same numbers. The others reuse the command
#: line's shared runs, so the second computation checks the command line's config and seed
#: count (a different config misses the memo, is computed afresh and differs) at half the
#: cost; notebook 01 recomputes every item in a fresh kernel against the recorded values.
FRESH = {"M-F5/F6"}


def _recorded(path):
    data = json.loads(path.read_text())
    data.pop("_rules", None)
    return data


def test_every_rule_has_an_item_function_and_every_result_row_a_small_run():
    rules = load_rules("M")
    ids = {it.id for it in registry.items("M")}
    assert set(rules) == ids
    assert all(registry.item(i).compute is not None for i in ids)
    assert {i for i, r in rules.items() if r["kind"] == "result"} == set(SMALL)


@pytest.mark.parametrize("item", sorted(SMALL))
def test_cli_item_writes_what_the_registry_computes(item, tmp_path, capsys):
    n, changes = SMALL[item]
    argv = ["item", item, "--seeds", str(n), "--out", str(tmp_path / "cli")]
    for k, v in changes.items():
        argv += ["--set", f"{k}={v!r}"]
    assert main(argv) == 0
    assert f"{item}: " in capsys.readouterr().out
    if item in FRESH:
        registry.shared(lambda: None).cache_clear()  # the second run computes everything again
    values = registry.compute(item, replace(MA.NotebookConfig(), **changes), n)
    record(item, values, directory=tmp_path / "registry")
    name = f"{item.replace('/', '_')}.json"
    assert _recorded(tmp_path / "cli" / name) == _recorded(tmp_path / "registry" / name)


def test_na_items_compute_the_notebook_numbers():
    t1 = registry.compute("M-T1")
    assert [t1[f"forward_{m}"] for m in range(4)] == pytest.approx([0.20, 0.60, 0.15, 0.05],
                                                                   abs=1e-12)
    assert [t1[f"turn_{m}"] for m in range(4)] == pytest.approx([0.15, 0.70, 0.15, 0.0],
                                                                abs=1e-12)
    assert t1["wall_stay"] + t1["wall_pileup"] == pytest.approx(1.0, abs=1e-12)
    f2 = registry.compute("M-F2")
    assert f2["n_states"] == 4 * f2["n_nodes"] and f2["n_agree"] == f2["n_probes"]


def test_controls_are_the_item_functions_at_another_config():
    c = MA.NotebookConfig()
    for item in ("M-C1", "M-F7"):
        assert registry.item(item).control.config(c).martin.stop_rule == "chance"
    assert registry.item("M-F9/F10").control.config(c).filter == "no motion"
    assert registry.item("M-F12/F13").control.config(c).filter == "no observations"
    assert registry.item("M-F5/F6").control.config(c).counts == "shuffled"
    with pytest.raises(ValueError, match="filter must be one of"):
        MA.NotebookConfig(filter="none")
    with pytest.raises(ValueError, match="stop_rule must be one of"):
        M.MartinConfig(stop_rule="random")


def test_chance_detector_stops_about_once_per_boundary():
    cfg = M.MartinConfig(stop_rule="chance", n_people=0)
    rows = [M.trial_state_changes(cfg, s) for s in range(4)]
    stops = sum(r["n_stops"] for r in rows)
    bounds = sum(r["n_boundaries"] for r in rows)
    assert 0.5 * bounds <= stops <= 1.5 * bounds  # Poisson around the boundary count


def test_shuffled_counts_keep_the_marginals():
    c = MA.NotebookConfig()
    data = MA.labelled(c.martin, 1, 5)
    a = MA.band_units(c, data)
    b = MA.band_units(replace(c, counts="shuffled"), data)
    for kind in ("light", "door"):
        assert sorted(a[kind]["det"]) == sorted(b[kind]["det"])
        assert np.array_equal(a[kind]["hi"], b[kind]["hi"])


def test_control_filters_run_on_the_same_walk():
    c = replace(MA.NotebookConfig(), n_per_state=1)
    rows = pd.DataFrame(M.trial_localization(replace(MA.localization_config(c), n_steps=4), 3))
    by = {v: d.reset_index(drop=True) for v, d in rows.groupby("variant")}
    assert set(by) == {v[0] for v in MA.VARIANTS}
    for v in by.values():  # one walk: the same truth and observations for every filter
        assert v[["true_state", "obs_lights", "obs_doors", "obs_landmarks"]].equals(
            by["unknown"][["true_state", "obs_lights", "obs_doors", "obs_landmarks"]])
    assert by["unknown, no observations"]["entropy"][0] == pytest.approx(1.0)  # eq 1, unseen
    assert by["unknown, no motion"]["entropy"][0] == by["unknown"]["entropy"][0]
    moved = by["unknown"]["action"] != ""
    assert (by["unknown, no motion"]["p_true"][moved] != by["unknown"]["p_true"][moved]).any()
    # without eq 9 nothing narrows the known start: the first action spreads it (eq 4)
    blind = by["known, no observations"]["entropy"]
    assert blind[1] > blind[0] and by["known"]["entropy"][0] < blind[0]  # the first look
    assert MA.filters(replace(c, filter="no motion")) == ("unknown, no motion",
                                                          "known, no motion")


def test_range_and_setting_values_from_a_robustness_record():
    from repro.experiments.martin import robustness as MR

    def row(kind, changes, acc, effective=True):
        return {"kind": kind, "changes": changes, "shown": {k: str(v) for k, v in changes.items()},
                "verdicts": {"M-C1": {"verdict": "partly", "effective": effective,
                                      "values": {"accuracy_mean": acc}}}}

    rec = {"choices": [{"name": "martin.debounce", "ours": 2}, {"name": "alpha", "ours": 0.5}],
           "parts": [{"name": "M-C1", "n_seeds": 10}],
           "settings": [row("ours", {}, 0.8), row("one", {"martin.debounce": 1}, 0.6),
                        row("one", {"alpha": 0.1}, 0.1, effective=False)]}
    r = MR.c1_range(rec)
    assert (r["acc_min"], r["acc_max"], r["n_settings"], r["study_seeds"]) == (0.6, 0.8, 2, 10)
    assert r["acc_min_at"] == "debounce 1" and r["acc_max_at"] == "our setting"
    assert MR.setting_value(rec, "M-C1", "accuracy_mean", {"martin.debounce": 2}) == 0.8
    assert MR.setting_value(rec, "M-C1", "accuracy_mean", {"martin.debounce": 1}) == 0.6
    with pytest.raises(ValueError, match="keeps no M-C1"):
        MR.setting_value(rec, "M-C1", "accuracy_mean", {"martin.debounce": 3})
    rec["settings"][1]["verdicts"]["M-C1"].pop("values")
    with pytest.raises(ValueError, match="run make robustness"):
        MR.c1_range(rec)
