"""The robustness machinery on a tiny study: one choice, two values, two seeds."""

import json
from dataclasses import replace

import pytest

from repro import robustness as R
from repro.experiments.humanoid import walking as HW


@pytest.fixture
def out(tmp_path, monkeypatch):
    monkeypatch.setenv("REPRO_OUTPUT_DIR", str(tmp_path))
    return tmp_path


def _tiny():
    s = R.STUDIES["H"]()
    return replace(s, choices=(R.Choice("slippage.mu_side", (-0.003, -0.03)),), n_seeds=2,
                   n_joint=0)


def test_tiny_study_recomputes_the_verdict_with_the_table_rule(out):
    rec = R.run_study(_tiny(), workers=1, progress=False)
    path = out / "results" / "robustness" / "H.json"
    assert json.loads(path.read_text()) == rec
    assert [r["kind"] for r in rec["settings"]] == ["ours", "one"]
    assert rec["settings"][1]["changes"] == {"slippage.mu_side": -0.03}
    # the same verdict as the rule applied by hand to the analysis of the same trials
    from repro.claims import evaluate, load_rules
    from repro.runner import run_trials

    rule = load_rules("H")["H-F1"]
    cfg = R.with_field(HW.walk_config(), "slippage.mu_side", -0.03)
    f1 = HW.summarise_f1(run_trials(HW.open_loop_trial, cfg, 2, root_seed=1, workers=1))
    want = ("reproduced" if evaluate(rule["reproduced"], f1) else
            "partly" if evaluate(rule["partly"], f1) else "not reproduced")
    assert rec["settings"][1]["verdicts"]["H-F1"]["verdict"] == want
    text = R.robustness_text("H-F1")
    v0 = rec["settings"][0]["verdicts"]["H-F1"]["verdict"]
    n_same = sum(r["verdicts"]["H-F1"]["verdict"] == v0 for r in rec["settings"])
    assert text.startswith(f"holds in {n_same} of 2 settings")
    assert ("flips to" in text) == (n_same == 1)
    assert R.robustness_text("H-C1") is None and R.robustness_text("K-C1") is None


def test_settings_one_at_a_time_and_joint_draws_are_distinct():
    s = R.STUDIES["T"]()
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


def test_rule_not_a_result_has_no_verdict():
    with pytest.raises(ValueError, match="only 'result' rules"):
        R.verdict({"kind": "sanity"}, {})


def test_plot(out):
    rec = R.run_study(_tiny(), workers=1, progress=False, write=False)
    from repro.plotting.robustness import plot_robustness

    fig = plot_robustness(rec)
    assert len(fig.axes) == 1


def test_unknown_study_is_one_line(capsys):
    assert R.main(["Z"]) == 2
    assert capsys.readouterr().err.strip() == ("error: no robustness study 'Z'; available: "
                                               "H, T, M, K, P")
