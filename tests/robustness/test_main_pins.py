"""``python -m repro.robustness`` pinned on what test_report_pins.py leaves open: the figure
and its resolution, the item each text is asked for, every part in the summary line, the
studies after a serial one, the command line taken from sys.argv, and the wall time."""

from __future__ import annotations

import sys

import pytest

from repro import robustness as R


class FakeChild:
    def __init__(self, rc):
        self.rc = rc

    def wait(self):
        return self.rc


@pytest.fixture
def main_calls(monkeypatch):
    from repro.robustness.core import Choice, Part, Study
    from repro.robustness.studies import STUDIES

    calls = {"saved": [], "plotted": [], "texts": [], "ran": [], "children": []}

    def make(letter, serial):
        return lambda: Study(letter, (f"{letter}-1", f"{letter}-2"), dict,
                             parts=(Part("p", 1, run=len),), summarise=lambda d, c: {},
                             choices=(Choice("x", (1,)),)[:0], serial=serial)

    for k in list(STUDIES):
        monkeypatch.delitem(STUDIES, k)
    monkeypatch.setitem(STUDIES, "B", make("B", True))
    monkeypatch.setitem(STUDIES, "A", make("A", False))
    monkeypatch.setitem(STUDIES, "C", make("C", False))

    def run_study(study):
        calls["ran"].append(study.letter)
        return {"letter": study.letter, "seconds": 12.0,
                "parts": [{"name": "p", "n_seeds": 3, "seconds": 4.0},
                          {"name": "q", "n_seeds": 5, "seconds": 6.0}]}

    monkeypatch.setattr("repro.robustness.core.run_study", run_study)
    def plot(rec):
        calls["plotted"].append(rec["letter"])
        return f"fig {rec['letter']}"

    monkeypatch.setattr("repro.plotting.robustness.plot_robustness", plot)
    monkeypatch.setattr("repro.plotting.common.savefig",
                        lambda fig, name, **kw: calls["saved"].append((fig, name, kw)))
    monkeypatch.setattr("repro.robustness.report.robustness_text",
                        lambda item: calls["texts"].append(item) or f"text of {item}")
    monkeypatch.setattr("subprocess.Popen",
                        lambda args: calls["children"].append(args) or FakeChild(0))
    return calls


def test_every_study_after_a_serial_one_runs_with_its_figure_and_texts(main_calls, capsys):
    assert R.main([]) == 0
    assert main_calls["children"] == [[sys.executable, "-m", "repro.robustness", "--here", "B"]]
    assert main_calls["ran"] == ["A", "C"] and main_calls["plotted"] == ["A", "C"]
    assert main_calls["saved"] == [("fig A", "A-robustness", {"dpi": 150}),
                                   ("fig C", "C-robustness", {"dpi": 150})]
    assert main_calls["texts"] == ["A-1", "A-2", "C-1", "C-2"]
    out = capsys.readouterr().out.splitlines()
    assert out[:3] == ["A-1: text of A-1", "A-2: text of A-2",
                       "A: 12 s (p 3 seeds 4 s, q 5 seeds 6 s)"]
    assert out[-1] == "robustness: 0 s wall"


def test_the_command_line_comes_from_sys_argv(main_calls, monkeypatch, capsys):
    monkeypatch.setattr(sys, "argv", ["repro.robustness", "C"])
    assert R.main() == 0
    assert main_calls["ran"] == ["C"] and main_calls["children"] == []
    monkeypatch.setattr(sys, "argv", ["repro.robustness", "Q"])
    assert R.main() == 2
