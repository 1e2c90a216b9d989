"""verdicts(), _jsonable and Choice.show pinned on cases the other robustness tests leave
open: a rule that reads another item's results, the temporary directory the results are
recorded in (never the output directory), numpy values made plain, integer scales."""

from __future__ import annotations

import numpy as np

from repro.robustness import core as RC
from repro.robustness.core import Choice


def test_a_rule_reads_the_names_of_every_item_it_lists(monkeypatch):
    rules = {"X-1": {"kind": "result", "reproduced": "a == 1 and b == 2", "partly": "a == 1",
                     "reads": ["X-1", "X-2"]},
             "X-2": {"kind": "result", "reproduced": "b == 2", "partly": "b > 0"}}
    monkeypatch.setattr("repro.claims.load_rules", lambda letter: rules)
    got = RC.verdicts({"X-1": {"a": 1}, "X-2": {"b": 2}}, "X")
    assert got == {"X-1": {"verdict": "reproduced"}, "X-2": {"verdict": "reproduced"}}
    got = RC.verdicts({"X-1": {"a": 1}, "X-2": {"b": 3}}, "X")
    assert got == {"X-1": {"verdict": "partly"}, "X-2": {"verdict": "partly"}}


def test_verdicts_record_into_a_temporary_directory_only(monkeypatch, tmp_path):
    monkeypatch.setenv("REPRO_OUTPUT_DIR", str(tmp_path))
    rule = {"kind": "result", "reproduced": "x > 0.5", "partly": "x > 0.4"}
    monkeypatch.setattr("repro.claims.load_rules", lambda letter: {"X-9": rule})
    assert RC.verdicts({"X-9": {"x": 0.7}}, "X") == {"X-9": {"verdict": "reproduced"}}
    assert list(tmp_path.rglob("*")) == []


def test_jsonable_unwraps_numpy_values():
    got = RC._jsonable({"a": np.int64(3), "b": (1, np.float32(0.5)), "c": np.bool_(True)})
    assert got == {"a": 3, "b": [1, 0.5], "c": True}
    assert type(got["a"]) is int and type(got["c"]) is bool


def test_show_with_an_integer_scale_keeps_integers_whole():
    assert Choice("x", (1,), scale=2).show(1234) == "2468"
    assert Choice("x", (1,), scale=2, unit="px").show(3) == "6 px"
    assert Choice("x", (1,), scale=2).show(0.25) == "0.5"


def test_the_study_table_and_factories_when_called():
    """MODULES and STUDIES are built at import; their builders are pinned when called."""
    from repro.robustness.studies import MODULES, _factory, _modules

    assert _modules() == MODULES == {"M": "martin", "K": "krose", "P": "porta", "T": "kluge",
                                     "H": "humanoid"}
    make = _factory("K")
    assert make.__name__ == make.__qualname__ == "study_K"
    assert make().letter == "K"


def test_robustness_text_reads_the_papers_record(monkeypatch, tmp_path):
    from repro.robustness import report

    asked = []

    def path(letter, directory=None):
        asked.append(letter)
        return tmp_path / "none.json"

    monkeypatch.setattr(report, "robustness_path", path)
    report.robustness_text("H-T1-sim")  # a second '-' is part of the item's name
    assert asked == ["H"]
