"""The robustness column pinned: the summary of an item's settings (ours, effective settings,
flips, settings that changed only choices the item does not read), every form of its text,
and the command that runs the studies (scripted: no trials)."""

from __future__ import annotations

import json

import pytest

from repro import robustness as R
from repro.claims import load_rules, render_row
from repro.robustness import report as RP


def _row(kind, changes, verdict, effective=True, shown=None, item="H-F1"):
    r = {"kind": kind, "changes": changes,
         "verdicts": {item: {"verdict": verdict, "effective": effective}}}
    if shown is not None:
        r["shown"] = shown
    return r


def test_robustness_path(tmp_path, monkeypatch):
    assert RP.robustness_path("H", tmp_path) == tmp_path / "robustness" / "H.json"
    monkeypatch.setenv("REPRO_OUTPUT_DIR", str(tmp_path))
    assert RP.robustness_path("K") == tmp_path / "results" / "robustness" / "K.json"


def test_fmt():
    assert RP._fmt(0.123456) == "0.123" and RP._fmt(3) == "3" and RP._fmt("a") == "a"
    assert RP._fmt(1e-5) == "1e-05"


def test_summarise_item_counts():
    rec = {"settings": [
        _row("ours", {}, "partly"),
        _row("one", {"a": 1}, "partly"),
        _row("one", {"a": 3}, "reproduced"),
        _row("one", {"b": 1}, "not reproduced", effective=False),  # not read by the item
        _row("joint", {"a": 1, "b": 1}, "partly"),
        {"kind": "one", "changes": {"c": 1}, "verdicts": {"X-9": {"verdict": "partly"}}},
        {"kind": "one", "changes": {"c": 2}, "verdicts": {"H-F1": {"verdict": "reproduced"}}},
    ]}
    s = RP.summarise_item(rec, "H-F1")
    assert (s["verdict"], s["n"], s["n_same"], s["n_unused"]) == ("partly", 5, 3, 1)
    assert [f["changes"] for f in s["flips"]] == [{"a": 3}, {"c": 2}]  # effective by default
    assert RP.summarise_item(rec, "X-7") is None
    assert RP.summarise_item({"settings": [_row("one", {"a": 1}, "partly")]}, "H-F1") is None


def _write(tmp_path, rows, letter="H"):
    (tmp_path / "robustness").mkdir(parents=True, exist_ok=True)
    (tmp_path / "robustness" / f"{letter}.json").write_text(json.dumps({"settings": rows}))


TABLE = render_row("H-F1", load_rules("H")["H-F1"])["verdict"]
OTHER = next(v for v in R.VERDICT_ORDER if v != TABLE)
THIRD = next(v for v in R.VERDICT_ORDER if v not in (TABLE, OTHER))


def test_text_when_every_setting_holds(tmp_path):
    _write(tmp_path, [_row("ours", {}, TABLE), _row("one", {"a": 1}, TABLE)])
    assert R.robustness_text("H-F1", tmp_path) == "holds in 2 of 2 effective settings"


def test_text_counts_the_settings_the_claim_does_not_use(tmp_path):
    _write(tmp_path, [_row("ours", {}, TABLE), _row("one", {"a": 1}, OTHER, effective=False),
                      _row("one", {"a": 2}, OTHER, effective=False)])
    assert R.robustness_text("H-F1", tmp_path) == ("holds in 1 of 1 effective settings (2 not "
                                                   "used by this claim)")


def test_text_names_the_flips_grouped_by_verdict(tmp_path):
    _write(tmp_path, [
        _row("ours", {}, TABLE),
        _row("one", {"a": 0.123456}, OTHER),
        _row("one", {"b": 2}, THIRD, shown={"b": "2 cm"}),
        _row("joint", {"a": 1, "b": 3}, OTHER, shown={"a": "1 deg"}),
    ])
    assert R.robustness_text("H-F1", tmp_path) == (
        f"holds in 1 of 4 effective settings; flips to {OTHER} when a = 0.123 or a = 1 deg and "
        f"b = 3; to {THIRD} when b = 2 cm")


def test_text_shortens_more_than_three_flips(tmp_path):
    _write(tmp_path, [_row("ours", {}, TABLE)]
           + [_row("one", {"a": k}, OTHER) for k in range(4)])
    assert R.robustness_text("H-F1", tmp_path).endswith(
        f"flips to {OTHER} when a = 0 or a = 1 or 2 more settings")
    _write(tmp_path, [_row("ours", {}, TABLE)]
           + [_row("one", {"a": k}, OTHER) for k in range(3)])
    assert R.robustness_text("H-F1", tmp_path).endswith(
        f"flips to {OTHER} when a = 0 or a = 1 or a = 2")


def test_text_says_when_the_studys_seeds_change_our_verdict(tmp_path):
    _write(tmp_path, [_row("ours", {}, OTHER), _row("one", {"a": 1}, OTHER)])
    assert R.robustness_text("H-F1", tmp_path) == (
        f"our setting gives {OTHER} with the study's seeds (table: {TABLE}); holds in 2 of 2 "
        "effective settings")


def test_text_without_a_study_record_or_without_ours(tmp_path):
    assert R.robustness_text("H-F1", tmp_path) == "not studied"  # studied, but no record here
    assert R.robustness_text("H-F2", tmp_path) == f"not studied: {R.NOT_STUDIED['H-F2']}"
    _write(tmp_path, [_row("one", {"a": 1}, TABLE)])
    assert R.robustness_text("H-F1", tmp_path) == "not studied"


def test_text_of_rows_without_a_result_rule(tmp_path):
    rules = load_rules("H")
    na = next(i for i, r in rules.items() if r["kind"] != "result")
    from repro.claims import NA_LABEL

    assert R.robustness_text(na, tmp_path) == (f"n/a: {NA_LABEL[rules[na]['kind']]}, no verdict "
                                               "to vary")
    assert R.robustness_text("H-Z9", tmp_path) is None  # no rule
    assert R.robustness_text("9-X", tmp_path) is None  # not a paper letter


def test_table_verdict_is_none_when_the_results_are_missing(monkeypatch, tmp_path):
    rule = load_rules("H")["H-F1"]
    assert RP._table_verdict("H-F1", rule) == TABLE
    assert RP._table_verdict("H-F1", {**rule, "reads": ["H-Z9"]}) is None


def test_text_reads_the_output_directory_by_default(tmp_path, monkeypatch):
    monkeypatch.setenv("REPRO_OUTPUT_DIR", str(tmp_path))
    _write(tmp_path / "results", [_row("ours", {}, TABLE)])
    assert R.robustness_text("H-F1") == "holds in 1 of 1 effective settings"


# ------------------------------------------------------------------ python -m repro.robustness

class FakeChild:
    def __init__(self, args, rc=0):
        self.args, self.rc = args, rc

    def wait(self):
        return self.rc


@pytest.fixture
def scripted_main(monkeypatch, tmp_path):
    """main() with two scripted studies (A parallel, B serial), no plots, no child process."""
    from repro.robustness.core import Choice, Part, Study
    from repro.robustness.studies import STUDIES

    ran, children, saved = [], [], []

    def make(letter, serial):
        return lambda: Study(letter, (f"{letter}-1",), dict, parts=(Part("p", 1, run=len),),
                             summarise=lambda d, c: {}, choices=(Choice("x", (1,)),)[:0],
                             serial=serial)

    for k in list(STUDIES):
        monkeypatch.delitem(STUDIES, k)
    monkeypatch.setitem(STUDIES, "A", make("A", False))
    monkeypatch.setitem(STUDIES, "B", make("B", True))

    def run_study(study):
        ran.append(study.letter)
        return {"seconds": 1.0, "parts": [{"name": "p", "n_seeds": 1, "seconds": 0.4}]}

    monkeypatch.setattr("repro.robustness.core.run_study", run_study)
    monkeypatch.setattr("repro.plotting.robustness.plot_robustness", lambda rec: "fig")
    monkeypatch.setattr("repro.plotting.common.savefig", lambda fig, name, **kw: saved.append(name))
    monkeypatch.setattr("repro.robustness.report.robustness_text", lambda item: "txt")

    def popen(args):
        children.append(args)
        return FakeChild(args, rc=3)

    monkeypatch.setattr("subprocess.Popen", popen)
    return ran, children, saved


def test_main_runs_serial_studies_in_a_child_beside_the_others(scripted_main, capsys):
    import sys

    ran, children, saved = scripted_main
    assert R.main([]) == 3  # the child's exit code
    assert ran == ["A"] and saved == ["A-robustness"]
    assert children == [[sys.executable, "-m", "repro.robustness", "--here", "B"]]
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "A-1: txt" and out[1] == "A: 1 s (p 1 seeds 0 s)"
    assert out[2].startswith("robustness: ") and out[2].endswith(" s wall")


def test_main_here_runs_everything_in_this_process(scripted_main, capsys):
    ran, children, _ = scripted_main
    assert R.main(["--here", "B", "A"]) == 0
    assert ran == ["B", "A"] and children == []


def test_main_with_only_serial_studies_runs_them_here(scripted_main, capsys):
    ran, children, _ = scripted_main
    assert R.main(["B"]) == 0
    assert ran == ["B"] and children == []
    assert "wall" not in capsys.readouterr().out  # one study: no total


def test_main_refuses_an_unknown_study_before_running_any(scripted_main, capsys):
    ran, children, _ = scripted_main
    assert R.main(["A", "Q"]) == 2
    assert ran == [] and children == []
    assert capsys.readouterr().err.strip() == "error: no robustness study 'Q'; available: A, B"
