"""run_study and run_part pinned on what the scripted tests in test_core_pins.py leave
open: the timings (on a fake clock, so every figure is exact), the arguments handed on
(letter, config, workers, progress, joint draws), the values kept for a setting that is not
re-run, the stored results and controls, and the record file's format."""

from __future__ import annotations

import json
import types
from dataclasses import dataclass, field

import pytest

from repro import robustness as R
from repro.robustness import core as RC
from repro.robustness.core import Choice, Part, Studied, Study


@dataclass(frozen=True)
class Inner:
    b: float = 1.0


@dataclass(frozen=True)
class Cfg:
    a: int = 2
    inner: Inner = field(default_factory=Inner)
    d: float = 0.5


def _study(**kw):
    base = dict(letter="X", items=("X-1", "X-2"), config=Cfg,
                parts=(Part("p", 3, 7, run=lambda c, n: None),),
                summarise=lambda data, cfg: {},
                choices=(Choice("a", (1, 2, 3)), Choice("inner.b", (1.0, 2.0)),
                         Choice("d", (0.25, 0.5))), n_joint=2)
    base.update(kw)
    return Study(**base)


@pytest.fixture
def clock(monkeypatch):
    """core's time.perf_counter: 0.25 s later at every call."""
    calls = []

    def perf_counter():
        calls.append(None)
        return 0.25 * len(calls)

    monkeypatch.setattr(RC, "time", types.SimpleNamespace(perf_counter=perf_counter))
    return calls


@pytest.fixture
def letters(monkeypatch):
    """verdicts() replaced: 'reproduced' for every item; the letters it was called with."""
    seen = []

    def verdicts(results, letter):
        seen.append(letter)
        return {i: {"verdict": "reproduced"} for i in results}

    monkeypatch.setattr(RC, "verdicts", verdicts)
    return seen


def test_studied_timings_on_a_fake_clock(monkeypatch, clock, letters):
    monkeypatch.setattr("repro.registry.compute", lambda i, cfg, n: {"v": cfg.a})
    s = Study("X", ("X-1",), Cfg, studied=(Studied("X-1", 2),),
              choices=(Choice("a", (1, 2, 3)),), n_joint=0)
    rec = R.run_study(s, progress=False, write=False)
    # per setting: t, tp, (compute), tp end, row end -> 0.75 s per row, 0.25 s computing;
    # the study: t0, 3 x 4 calls, the end: 3.25 s
    assert [r["seconds"] for r in rec["settings"]] == [0.8] * 3  # round(0.75, 1)
    assert rec["parts"][0]["seconds"] == 0.8  # round(3 x 0.25, 1), summed over the settings
    assert rec["seconds"] == 3.2  # round(3.25, 1)
    assert letters == ["X", "X", "X"]


def test_parts_timings_on_a_fake_clock(clock, letters):
    seen_cfg = []
    s = _study(parts=(Part("A", 2, 1, run=lambda c, n: c.a),),
               summarise=lambda data, cfg: seen_cfg.append(cfg) or {"X-1": {"v": data["A"]}},
               choices=(Choice("a", (1, 2, 3)),), n_joint=0)
    rec = R.run_study(s, progress=False, write=False)
    assert [r["seconds"] for r in rec["settings"]] == [0.8] * 3
    assert rec["parts"][0]["seconds"] == 0.8
    assert rec["seconds"] == 3.2
    assert letters == ["X"] * 3 and seen_cfg == [Cfg(), Cfg(a=1), Cfg(a=3)]


def test_progress_lists_every_item(monkeypatch, capsys, letters):
    s = _study(parts=(Part("A", 1, run=lambda c, n: 0),),
               summarise=lambda d, c: {"X-1": {}, "X-2": {}}, choices=(), n_joint=0)
    R.run_study(s, write=False)
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("X 1/1 ours ours: X-1 reproduced, X-2 reproduced (")


def test_a_setting_not_re_run_keeps_our_verdict_and_values(monkeypatch, letters):
    monkeypatch.setattr("repro.registry.compute", lambda i, cfg, n: {"v": cfg.a, "w": 7})
    s = Study("X", ("X-1",), Cfg, studied=(Studied("X-1", 2, ignores=("d",), keep=("v",)),),
              choices=(Choice("d", (0.25, 0.5)),), n_joint=0)
    rows = R.run_study(s, progress=False, write=False)["settings"]
    assert rows[0]["verdicts"]["X-1"] == {"verdict": "reproduced", "effective": True,
                                          "values": {"v": 2}}
    assert rows[1]["verdicts"]["X-1"] == {"verdict": "reproduced", "values": {"v": 2},
                                          "effective": False}


def test_stored_results_and_controls_at_our_setting(monkeypatch, letters):
    controls = []
    monkeypatch.setattr("repro.registry.compute", lambda i, cfg, n: {"v": cfg.a, "n": n})
    monkeypatch.setattr("repro.registry.compute_control",
                        lambda i, cfg: controls.append((i, cfg)) or {"c": 1})
    monkeypatch.setattr("repro.registry.item",
                        lambda i: types.SimpleNamespace(control="ctl" if i == "X-1" else None))
    s = Study("X", ("X-1", "X-2"), Cfg,
              studied=(Studied("X-1", 2, ours_seeds=5, store=True), Studied("X-2", 3, store=True)),
              choices=(Choice("a", (1, 2)),), n_joint=0)
    rec = R.run_study(s, progress=False, write=False)
    assert rec["results"] == {"X-1": {"v": 2, "n": 5}, "X-2": {"v": 2, "n": 3}}
    assert rec["controls"] == {"X-1": {"c": 1}} and controls == [("X-1", Cfg())]
    assert rec["parts"][0]["ours_seeds"] == 5 and "ours_seeds" not in rec["parts"][1]


def test_an_explicit_joint_count_overrides_the_studys(letters):
    s = _study(parts=(Part("A", 1, run=lambda c, n: 0),), summarise=lambda d, c: {"X-1": {}},
               n_joint=0)
    kinds = [r["kind"] for r in R.run_study(s, progress=False, write=False, n_joint=2)["settings"]]
    assert kinds.count("joint") == 2
    assert [r["kind"] for r in R.run_study(s, progress=False, write=False)["settings"]].count(
        "joint") == 0


def test_workers_reach_the_trials(monkeypatch, letters):
    got = []
    monkeypatch.setattr(RC, "run_part", lambda p, cfg, n, workers=None: got.append(workers))
    s = _study(parts=(Part("A", 1, run=lambda c, n: 0),), summarise=lambda d, c: {"X-1": {}},
               choices=(), n_joint=0)
    R.run_study(s, progress=False, write=False, workers=3)
    assert got == [3]


def test_run_part_hands_run_trials_the_workers_and_no_progress(monkeypatch):
    got = []
    monkeypatch.setattr("repro.runner.run_trials",
                        lambda *a, **kw: got.append(kw) or "df")
    p = Part("t", 2, 4, trial=len, workers=2)
    assert RC.run_part(p, Cfg(), 3) == "df"
    assert RC.run_part(p, Cfg(), 3, workers=5) == "df"
    assert got == [{"root_seed": 4, "progress": False, "workers": 2},
                   {"root_seed": 4, "progress": False, "workers": 5}]
    for kw in got:
        assert kw["progress"] is False


def test_the_record_file_is_indented_json_and_can_be_rewritten(monkeypatch, tmp_path, letters):
    monkeypatch.setenv("REPRO_OUTPUT_DIR", str(tmp_path))
    s = _study(parts=(Part("A", 1, run=lambda c, n: 0),), summarise=lambda d, c: {"X-1": {}},
               choices=(), n_joint=0)
    rec = R.run_study(s, progress=False)
    rec2 = R.run_study(s, progress=False)  # the directory exists now
    path = tmp_path / "results" / "robustness" / "X.json"
    assert path.read_text() == json.dumps(rec2, indent=1) + "\n"
    assert rec["items"] == rec2["items"]
    assert sorted(p.name for p in path.parent.iterdir()) == ["X.json"]
