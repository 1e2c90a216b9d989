"""The README's mutation-testing table is the one tools/mutation.py renders from
results/mutation.json, and the equivalent-mutant judgements apply to current survivors."""

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _tool():
    spec = importlib.util.spec_from_file_location("mutation_tool", ROOT / "tools" / "mutation.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_readme_table_matches_results_mutation_json():
    tool = _tool()
    data = json.loads((ROOT / "results" / "mutation.json").read_text())
    text = (ROOT / "README.md").read_text()
    start, end = tool.README_MARKERS
    table = text.split(start, 1)[1].split(end, 1)[0]
    assert table == "\n" + tool.readme_table(data), (
        "README mutation table is stale: run `python tools/mutation.py --readme`")


def test_equivalent_judgements_are_current_and_scores_follow_from_counts():
    tool = _tool()
    data = json.loads((ROOT / "results" / "mutation.json").read_text())
    judged = tool.load_equivalent()
    for m, entry in data["modules"].items():
        assert entry == tool.apply_equivalent(entry, judged.get(m, {})), m
        assert set(entry["equivalent"]) <= set(entry["survived"])
        c = entry["counts"]
        assert sum(c.values()) == entry["mutants"]
        assert c.get("survived", 0) == len(entry["survived"])
        run = entry["mutants"] - c.get("no tests", 0) - c.get("not checked", 0) \
            - c.get("skipped", 0)
        killed = c.get("killed", 0) + c.get("timeout", 0)
        assert entry["score"] == round(killed / run, 4)


def test_readme_table_states_every_module():
    tool = _tool()
    rows = tool.readme_table({"modules": {}}).splitlines()
    assert len(rows) == 2 + len(tool.MODULES)
    assert all("not yet run" in r for r in rows[2:])


def test_sample_names_is_a_seeded_uniform_draw_without_replacement():
    tool = _tool()
    names = [f"repro.m.x_f__mutmut_{i}" for i in range(50)]
    a = tool.sample_names(reversed(names), 10, seed=3)  # the order given does not matter
    assert a == tool.sample_names(names, 10, seed=3)
    assert a == sorted(a) and len(set(a)) == 10 and set(a) <= set(names)
    assert a != tool.sample_names(names, 10, seed=4)
    assert tool.sample_names(names, 80) == sorted(names)  # more than there are: all of them
    # the documented draw: default_rng(seed).choice over the sorted names
    import numpy as np
    want = sorted(np.random.default_rng(3).choice(sorted(names), size=10, replace=False))
    assert a == want


def test_wilson_interval_matches_a_hand_worked_value():
    tool = _tool()
    # 9 of 10, z = 1.96: centre (0.9 + 0.19208) / 1.38416 = 0.78898,
    # half 1.96 * sqrt(0.009 + 0.009604) / 1.38416 = 0.19314
    assert tool.wilson_interval(9, 10, z=1.96) == [0.5958, 0.9821]
    assert tool.wilson_interval(10, 10, z=1.96)[1] == 1.0
    assert tool.wilson_interval(0, 10, z=1.96)[0] == 0.0
    assert tool.wilson_interval(0, 0) is None


def _sampled_entry():
    return {"sample": {"n": 20, "seed": 0, "population": 2229}, "partial": False,
            "module": "repro/runner", "mutants": 20, "rechecked_survivors": 0,
            "counts": {"killed": 15, "timeout": 2, "survived": 2, "no tests": 1},
            "score": 0.8947, "survived": {"a": "-x\n+y", "b": "-u\n+v"}, "seconds": 12.5}


def test_a_sampled_entry_gets_intervals_of_both_scores():
    tool = _tool()
    e = tool.apply_equivalent(_sampled_entry(), {"a": {"reason": "r", "diff": "-x\n+y"}})
    assert e["score_without_equivalent"] == round(17 / 18, 4)
    assert e["score_interval"] == tool.wilson_interval(17, 19)
    assert e["score_without_equivalent_interval"] == tool.wilson_interval(17, 18)
    lo, hi = e["score_interval"]
    assert lo < e["score"] < hi
    census = dict(_sampled_entry())
    del census["sample"]
    assert "score_interval" not in tool.apply_equivalent(census, {})
    # a judgement of a mutant the sample did not draw is not stale; one whose diff changed is
    judged = {"zz": {"reason": "r", "diff": "-p\n+q"}, "b": {"reason": "r", "diff": "-old"}}
    assert tool.apply_equivalent(_sampled_entry(), judged)["equivalent_stale"] == ["b"]
    assert tool.apply_equivalent(census, judged)["equivalent_stale"] == ["b", "zz"]


def test_readme_row_of_a_sampled_entry_names_the_sample_and_the_intervals():
    tool = _tool()
    e = tool.apply_equivalent(_sampled_entry(), {"a": {"reason": "r", "diff": "-x\n+y"}})
    row = [r for r in tool.readme_table({"modules": {"runner": e}}).splitlines()
           if r.startswith("| repro/runner")][0]
    lo, hi = e["score_interval"]
    lo2, hi2 = e["score_without_equivalent_interval"]
    assert row == ("| repro/runner (sample of 20 of 2229, seed 0) | 20 | 15 | 2 | 1 | 2 | 1 | "
                   f"89.5% ({100 * lo:.1f}% to {100 * hi:.1f}%) | "
                   f"94.4% ({100 * lo2:.1f}% to {100 * hi2:.1f}%) | 12.5 |")
    partial = dict(e, partial=True, counts=dict(e["counts"], **{"not checked": 3}))
    row = tool.readme_table({"modules": {"runner": partial}}).splitlines()[2 + 7]
    assert row.startswith("| repro/runner (sample of 20 of 2229, seed 0) (partial: 3 not run) |")


def test_timeout_multiplier_reaches_mutmut_and_the_readme(tmp_path):
    """--timeout-multiplier is written into the scratch copy's [tool.mutmut] (mutmut's own
    key), only when given, and the README row of an entry that records it says so."""
    tool = _tool()
    for given, line in ((None, None), (4, "timeout_multiplier = 4.0")):
        work = tmp_path / f"w{given}"
        work.mkdir()
        text = tool._scratch("claims", ["tests/test_claims.py"], work,
                             timeout_multiplier=given).joinpath("pyproject.toml").read_text()
        section = text.split("[tool.mutmut]", 1)[1]
        assert ("timeout_multiplier" in section) == (line is not None)
        assert line is None or line in section.splitlines()
    e = dict(tool.apply_equivalent(_sampled_entry(), {}), timeout_multiplier=4.0)
    row = [r for r in tool.readme_table({"modules": {"runner": e}}).splitlines()
           if r.startswith("| repro/runner")][0]
    assert row.startswith("| repro/runner (sample of 20 of 2229, seed 0) (timeout at 4 x the "
                          "tests' time) |")
    with pytest.raises(SystemExit):
        tool.main(["runner", "--timeout-multiplier", "0.5"])


def test_a_harvested_entry_records_the_timeout_multiplier_of_its_run(tmp_path, monkeypatch):
    """--harvest reads the multiplier from the scratch copy's [tool.mutmut], where the run
    that was interrupted had it."""
    tool = _tool()
    (tmp_path / "w").mkdir()
    work = tool._scratch("claims", ["tests/test_claims.py"], tmp_path / "w", timeout_multiplier=3)
    seen = {}
    monkeypatch.setattr(tool, "entry_from_work", lambda *a, **k: dict(_sampled_entry()))
    monkeypatch.setattr(tool, "write_atomic", lambda path, data: seen.update(data))
    tool.main(["claims", "--harvest", str(work), "--out", str(tmp_path / "m.json")])
    assert seen["modules"]["claims"]["timeout_multiplier"] == 3.0


def test_a_harvested_entry_is_partial_only_if_a_mutant_has_no_verdict(tmp_path, monkeypatch):
    """An interrupted run resumed to the end (every sampled mutant has a verdict) is not
    partial; with one mutant left unchecked it is."""
    tool = _tool()
    monkeypatch.setattr(tool, "_diffs", lambda work, names, env: {n: "-a\\n+b" for n in names})
    drawn = {"n": 3, "seed": 0, "population": 9, "names": ["m1", "m2", "m3"]}
    for last, partial in (("killed", False), ("not checked", True)):
        monkeypatch.setattr(tool, "_verdicts", lambda work, last=last: {
            "m1": "killed", "m2": "survived", "m3": last, "other": "killed"})
        e = tool.entry_from_work("claims", ["tests/test_claims.py"], tmp_path, {}, None, False,
                                 None, False, 1.0, drawn=drawn)
        assert e["partial"] is partial and e["mutants"] == 3
