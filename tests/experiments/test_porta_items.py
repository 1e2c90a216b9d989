"""Paper P's item functions: the command line writes what the registry computes, and the
items read the memoised sweeps the notebook plots.

For ``CHILD`` the command line runs in a child process, so nothing is shared with the direct
computation but the code (a number that depends on the process fails there). The others run
the command line in this process, whose memoised sweeps the direct computation then reuses: a
seed count the command line gets wrong misses the memo, is computed afresh and differs.
Notebook 03 recomputes every item in a fresh kernel against the recorded values."""

import json
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest

from repro import registry
from repro.cli import main
from repro.experiments import porta
from repro.experiments.porta import items as P
from repro.paths import ROOT
from repro.rules import load_rules

#: items of kind result whose results are deterministic for a seed count; P-C2 records this
#: machine's timings (and takes a minute), so only its deterministic part is compared below
DETERMINISTIC = ("P-F2", "P-F3", "P-F4", "P-C1")
CHILD = "P-C1"  # last: its direct computation reuses the sweeps P-F3 ran in this process
N = 2


def _plain(d):
    return json.loads(json.dumps(d))


def test_every_item_has_a_function_and_every_result_row_is_covered():
    rules = load_rules("P")
    ids = [it.id for it in registry.items("P")]
    assert ids == ["P-F2", "P-F3", "P-F4", "P-C1", "P-C2"]
    for it in registry.items("P"):
        assert it.compute is not None and it.config is porta.default_config
        assert it.seconds > 0
    assert {i for i, r in rules.items() if r["kind"] == "result"} <= set(DETERMINISTIC) | {"P-C2"}


@pytest.mark.parametrize("item", DETERMINISTIC)
def test_repro_item_writes_what_the_registry_computes(item, tmp_path, capsys):
    argv = ["item", item, "--seeds", str(N), "--out", str(tmp_path)]
    if item == CHILD:
        r = subprocess.run([sys.executable, "-m", "repro", *argv], cwd=ROOT,
                           capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr
    else:
        assert main(argv) == 0
        assert f"{item}: " in capsys.readouterr().out
    written = json.loads((tmp_path / f"{item}.json").read_text())
    written.pop("_rules", None)
    direct = _plain(registry.compute(item, None, N))
    assert set(written) == set(direct)
    for k, v in direct.items():
        assert written[k] == pytest.approx(v, rel=1e-6, abs=1e-6), k  # recorded to 6 digits


def test_items_read_the_memoised_sweeps_the_notebook_reads():
    import pandas as pd

    cfg = porta.default_config()
    one = replace(cfg, policy="random", test_index=1)
    assert porta.sweep(one, N, P.MAIN_ROOT) is porta.sweep(one, N, P.MAIN_ROOT)  # one entry
    df = P.main_runs(cfg, N)
    pd.testing.assert_frame_equal(df, porta.policy_runs(cfg, N, root_seed=P.MAIN_ROOT))
    f3, c1 = P.p_f3(cfg, N), P.p_c1(cfg, N)
    e4 = df[(df["policy"] == "entropy") & (df["image"] == 4)]["error_cm"]
    assert f3["median_img4_cm"] == pytest.approx(e4.median())
    ok = porta.per_run(df, "entropy", 4, "success")
    assert c1["success_many"] == pytest.approx(ok.mean()) == c1["success_entropy_many"]
    assert f3["n_many"] == c1["n_many"] == N
    d = porta.per_run(df, "entropy", 4, "error_cm") - porta.per_run(df, "random", 4, "error_cm")
    assert f3["minus_random_img4_cm"] == pytest.approx(d.mean())


def test_deciding_experiments_and_their_counts():
    cfg = porta.default_config()
    assert P.n_ablation(100) == 50 and P.n_ablation(1) == 1
    c1 = P.p_c1(cfg, N)
    assert {f"success_ablate_{a}" for a in P.ABLATIONS} <= set(c1)
    configs = P.ablation_configs(cfg, N)
    assert configs["all"].room == "distinct" and configs["all"].test_offset_scale == 0.0
    assert configs["features"].n_features == c1["q70"] > cfg.n_features
    assert configs["pans"].pan_sigma_xy == pytest.approx(P.silverman_factor(150) * 0.375)
    assert configs["pans"].proposal == configs["all"].proposal
    # the robustness study's config computes the verdict's numbers only, and the same ones
    lean = P.p_c1(replace(cfg, deciding=False), N)
    assert set(lean) < set(c1) and all(lean[k] == c1[k] for k in lean)
    for fn in (P.p_f3, P.p_f4):
        full, part = fn(cfg, N), fn(replace(cfg, deciding=False), N)
        assert set(part) < set(full) and all(part[k] == full[k] for k in part)


def test_controls_compute_with_the_items_own_function():
    for item in ("P-F3", "P-C1", "P-F4"):
        ours, control = registry.compute(item, None, N), registry.compute_control(item, None, N)
        assert set(control) == set(ours)
    f3c = registry.compute_control("P-F3", None, N)
    assert f3c["minus_random_img4_cm"] == 0.0 and f3c["minus_random_img4_se"] == 0.0
    f2c = registry.compute_control("P-F2")
    assert f2c["change_desk"] == 0.0 and f2c["sweep_ratio"][0] == 0.0


def test_p_c2_deterministic_part():
    eq = porta.fast_literal_equality(porta.default_config())
    assert set(eq) == {"sparse", "dense"}
    for e in eq.values():
        assert e["max_abs_diff"] <= 1e-9 and e["same_choice"] == 1
    assert eq["dense"]["particles"] == 300 and eq["sparse"]["actions"] == 22
    x, w = porta.dense_belief(porta.default_config())
    low, high = porta.config_space(porta.default_config())
    assert np.all(x[:, :2] >= low[:2] - 1e-12) and np.all(x[:, :2] <= high[:2] + 1e-12)


def test_the_p_f3_rule_is_the_shape_in_python():
    """The rule's expression (data/reference/P.json) against analysis.shape_holds on results
    whose medians do and do not have the shape."""
    from repro.rules import evaluate

    rule = load_rules("P")["P-F3"]
    good = {f"median_img{k}_cm": v for k, v in
            enumerate([60, 30, 25, 20, 21, 21.5, 19, 18], start=1)}
    for names, shape in ((good, True), ({**good, "median_img6_cm": 24.0}, False),
                         ({**good, "median_img4_cm": 31.0}, False)):
        assert porta.shape_holds(names) is shape
        for diff, se in ((-5.0, 1.0), (-1.0, 1.0), (0.0, 0.0)):
            n = {**names, "minus_random_img4_cm": diff, "minus_random_img4_se": se}
            assert evaluate(rule["reproduced"], n) == (shape and diff + 2 * se < 0)
            assert evaluate(rule["partly"], n) == (shape and diff < 0)
