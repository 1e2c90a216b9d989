"""The robustness machinery on a tiny study (one choice, two values, two seeds), and the
robustness column: an entry for every claim, "n/a: ..." for the verdicts that are n/a."""

import json
from dataclasses import replace

import pandas as pd
import pytest

from repro import registry
from repro import robustness as R
from repro.claims import NA_LABEL, load_rules
from repro.experiments.humanoid import walking as HW


@pytest.fixture
def out(tmp_path, monkeypatch):
    monkeypatch.setenv("REPRO_OUTPUT_DIR", str(tmp_path))
    return tmp_path


def _tiny():
    """A study of H's open-loop walks (H-F1, its registry function) only, two seeds, one
    choice with two values."""
    return R.Study("H", ("H-F1",), HW.walk_config, studied=(R.core.Studied("H-F1", 2),),
                   choices=(R.Choice("slippage.mu_side", (-0.003, -0.03)),), n_joint=0)


def test_tiny_study_recomputes_the_verdict_with_the_table_rule(out):
    rec = R.run_study(_tiny(), workers=1, progress=False)
    path = out / "results" / "robustness" / "H.json"
    assert json.loads(path.read_text()) == rec
    assert rec["parts"][0]["n_seeds"] == 2
    assert [r["kind"] for r in rec["settings"]] == ["ours", "one"]
    assert rec["settings"][1]["changes"] == {"slippage.mu_side": -0.03}
    # the same verdict as the rule applied by hand to the analysis of the same trials
    from repro import registry
    from repro.claims import evaluate

    rule = load_rules("H")["H-F1"]
    cfg = R.with_field(HW.walk_config(), "slippage.mu_side", -0.03)
    f1 = registry.compute("H-F1", cfg, 2)
    want = ("reproduced" if evaluate(rule["reproduced"], f1) else
            "partly" if evaluate(rule["partly"], f1) else "not reproduced")
    assert rec["settings"][1]["verdicts"]["H-F1"]["verdict"] == want
    text = R.robustness_text("H-F1")
    v0 = rec["settings"][0]["verdicts"]["H-F1"]["verdict"]
    n_same = sum(r["verdicts"]["H-F1"]["verdict"] == v0 for r in rec["settings"])
    assert text.startswith(f"holds in {n_same} of 2 effective settings")
    assert ("flips to" in text) == (n_same == 1)
    assert R.robustness_text("H-F2") == f"not studied: {R.NOT_STUDIED['H-F2']}"


def test_a_part_is_not_rerun_for_a_choice_it_ignores(out, monkeypatch):
    calls = []

    def run(cfg, n):
        calls.append(cfg.slippage.mu_side)
        return pd.DataFrame({"x": [cfg.slippage.mu_side]})

    s = replace(_tiny(), studied=(), items=("H-F1",),
                parts=(R.Part("p", 2, 1, run=run, ignores=("slippage.mu_side",)),),
                summarise=lambda data, cfg: {})
    monkeypatch.setattr(R.core, "verdicts", lambda results, letter: {})
    rec = R.run_study(s, progress=False, write=False)
    assert len(rec["settings"]) == 2 and calls == [-0.003]
    s2 = replace(s, parts=(R.Part("p", 2, 1, run=run),))
    R.run_study(s2, progress=False, write=False)
    assert calls == [-0.003, -0.003, -0.03]


def test_settings_one_at_a_time_and_joint_draws_are_distinct():
    s = replace(R.STUDIES["T"](), n_joint=2)
    got = R.settings(s)
    assert got[0] == {"kind": "ours", "changes": {}}
    ones = [g["changes"] for g in got if g["kind"] == "one"]
    assert len(ones) == sum(len(c.values) - 1 for c in s.choices)
    assert all(len(c) == 1 for c in ones)
    joint = [g["changes"] for g in got if g["kind"] == "joint"]
    assert len(joint) == s.n_joint and all(len(j) >= 2 for j in joint)
    assert len({json.dumps(j, sort_keys=True) for j in joint}) == len(joint)
    assert R.settings(s) == got  # seeded


def test_with_field_nested_and_errors():
    cfg = R.with_field(HW.walk_config(), "slippage.mu_side", 0.01)
    assert cfg.slippage.mu_side == 0.01 and cfg.distance == HW.walk_config().distance
    with pytest.raises(ValueError, match="no field 'nope'"):
        R.with_field(HW.walk_config(), "slippage.nope", 1)
    bad = replace(_tiny(), choices=(R.Choice("slippage.mu_side", (0.1, 0.2)),))
    with pytest.raises(ValueError, match="do not include ours"):
        R.settings(bad)
    with pytest.raises(ValueError, match="exactly one of trial and run"):
        R.Part("p", 2)


def test_rule_not_a_result_has_no_verdict():
    with pytest.raises(ValueError, match="only 'result' rules"):
        R.verdict({"kind": "sanity"}, {})


@pytest.mark.parametrize("letter", [p.letter for p in registry.papers() if p.is_paper])
def test_every_claim_has_a_robustness_entry(letter, tmp_path):
    """Each result is recomputed by its paper's study or says why not; each n/a row says so.
    (Read against an empty results directory: the entries do not depend on a run.)"""
    rules = load_rules(letter)
    studied = set(R.STUDIES[letter]().items) if letter in R.STUDIES else set()
    assert studied <= set(rules) and not studied & set(R.NOT_STUDIED)
    for item, rule in rules.items():
        text = R.robustness_text(item, directory=tmp_path)
        if rule["kind"] == "result":
            assert item in studied or item in R.NOT_STUDIED, item
            if item not in studied:
                assert text == f"not studied: {R.NOT_STUDIED[item]}"
        else:
            assert item not in studied and item not in R.NOT_STUDIED
            assert text == f"n/a: {NA_LABEL[rule['kind']]}, no verdict to vary"


def test_plot(out):
    rec = R.run_study(_tiny(), workers=1, progress=False, write=False)
    from repro.plotting.robustness import plot_robustness

    fig = plot_robustness(rec)
    assert len(fig.axes) == 1


def test_unknown_study_is_one_line(capsys):
    assert R.main(["Z"]) == 2
    assert capsys.readouterr().err.strip() == ("error: no robustness study 'Z'; available: "
                                               + ", ".join(R.STUDIES))
    assert list(R.STUDIES) == [p.letter for p in registry.papers() if p.letter in R.STUDIES]


def test_entry_says_when_the_study_seeds_change_the_table_verdict(tmp_path):
    from repro.claims import render_row

    table = render_row("M-C1", load_rules("M")["M-C1"])["verdict"]
    other = next(v for v in R.VERDICT_ORDER if v != table)
    rec = {"settings": [
        {"kind": "ours", "changes": {}, "verdicts": {"M-C1": {"verdict": other}}},
        {"kind": "one", "changes": {"martin.debounce": 1},
         "verdicts": {"M-C1": {"verdict": table}}},
    ]}
    (tmp_path / "robustness").mkdir()
    (tmp_path / "robustness" / "M.json").write_text(json.dumps(rec))
    assert R.robustness_text("M-C1", directory=tmp_path) == (
        f"our setting gives {other} with the study's seeds (table: {table}); holds in 1 of 2 "
        f"effective settings; flips to {table} when martin.debounce = 1")


def test_studied_form_keeps_named_values_and_seeds_its_joint_draws(monkeypatch):
    from repro import registry
    from repro.robustness.core import Studied

    monkeypatch.setattr(registry, "compute",
                        lambda item, cfg, n: {"x": cfg.slippage.mu_side, "y": n})
    monkeypatch.setattr(R.core, "verdicts",
                        lambda results, letter: {i: {"verdict": "partly"} for i in results})
    choices = (R.Choice("slippage.mu_side", (-0.003, -0.03)), R.Choice("distance", (0.6, 1.0)))
    s = R.Study("H", ("H-F1",), HW.walk_config, studied=(Studied("H-F1", 2, keep=("x",)),),
                choices=choices[:1], n_joint=0)
    rec = R.run_study(s, progress=False, write=False)
    assert [r["verdicts"]["H-F1"]["values"] for r in rec["settings"]] == [{"x": -0.003},
                                                                           {"x": -0.03}]
    joint = replace(s, choices=choices, n_joint=1, seed=3)  # no parts: the study's seed seeds
    draws = [g for g in R.settings(joint) if g["kind"] == "joint"]
    assert len(draws) == 1 and draws == [g for g in R.settings(joint) if g["kind"] == "joint"]


def test_studied_items_keep_results_at_our_setting_with_their_own_seed_count(monkeypatch):
    """The studied form: each setting recomputes through the registry; ``ours_seeds`` is the
    count at our setting only, ``store`` stores its results and its control's in the record."""
    from types import SimpleNamespace

    from repro import registry

    calls = []

    def compute(item_id, cfg, n):
        calls.append((item_id, cfg["x"], n))
        return {"x": cfg["x"], "n": n, "v": 0.5}

    monkeypatch.setattr(registry, "compute", compute)
    monkeypatch.setattr(registry, "compute_control", lambda i, cfg: {"control_of": cfg["x"]})
    monkeypatch.setattr(registry, "item", lambda i: SimpleNamespace(control=i == "Z-A1"))
    monkeypatch.setattr(R.core, "verdicts", lambda res, letter: {k: {"verdict": "partly"}
                                                                 for k in res})
    monkeypatch.setattr(R.core, "with_changes", lambda base, ch: {**base, **ch})
    monkeypatch.setattr(R.core, "get_field", lambda cfg, name: cfg[name])
    s = R.Study("Z", ("Z-A1", "Z-B1"), lambda: {"x": 1},
                studied=(R.core.Studied("Z-A1", 2, ours_seeds=5, store=True),
                         R.core.Studied("Z-B1", 3)),
                choices=(R.Choice("x", (1, 2)),), n_joint=0)
    rec = R.run_study(s, progress=False, write=False)
    assert calls == [("Z-A1", 1, 5), ("Z-B1", 1, 3), ("Z-A1", 2, 2), ("Z-B1", 2, 3)]
    assert rec["results"] == {"Z-A1": {"x": 1, "n": 5, "v": 0.5}}
    assert rec["controls"] == {"Z-A1": {"control_of": 1}}
    assert [p.get("ours_seeds") for p in rec["parts"]] == [5, None]
