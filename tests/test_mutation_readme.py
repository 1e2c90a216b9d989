"""The README's mutation-testing table is the one tools/mutation.py renders from
results/mutation.json, and the equivalent-mutant judgements apply to current survivors."""

import importlib.util
import json
from pathlib import Path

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
