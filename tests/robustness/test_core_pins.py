"""The robustness machinery pinned: choices and their display, the validation of studies and
parts, effective settings, dotted config fields, the settings of a study against a literal
re-implementation of its draws, the verdicts recomputed with the table's own rules, the
reuse of trials across ignored choices, and the record a study writes.

Studies here run scripted parts (no trials); the real studies are pinned against their stored
records in ``test_studies_pins.py``.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd
import pytest

from repro import robustness as R
from repro.claims import load_rules, read_results, render_row
from repro.robustness import core as RC
from repro.robustness.core import Choice, Part, Studied, Study


@dataclass(frozen=True)
class Inner:
    b: float = 1.0
    c: str = "x"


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


# --------------------------------------------------------------------------- choices

@pytest.mark.parametrize("choice, value, want", [
    (Choice("x", (1,)), 4, "4"), (Choice("x", (1,)), 0.5, "0.5"),
    (Choice("x", (1,)), 1 / 3, "0.333"), (Choice("x", (1,)), "flow", "flow"),
    (Choice("x", (1,)), True, "True"), (Choice("x", (1,)), np.float64(0.25), "0.25"),
    (Choice("x", (1,)), np.int64(7), "7"), (Choice("x", (1,)), (1, 2), "[1, 2]"),
    (Choice("x", (1,), unit="m"), 2, "2 m"), (Choice("x", (1,), unit="deg", scale=180 / np.pi),
                                             np.pi / 4, "45 deg"),
    (Choice("x", (1,), unit="cm", scale=100.0), -0.003, "-0.3 cm"),
    (Choice("x", (1,), scale=10.0), 3, "30"), (Choice("x", (1,), unit="m"), "s", "s m"),
])
def test_choice_show(choice, value, want):
    assert choice.show(value) == want


def test_choice_defaults():
    c = Choice("x", (1, 2))
    assert (c.why, c.unit, c.scale) == ("", "", 1.0)


# --------------------------------------------------------------------------- validation

def test_part_needs_exactly_one_of_trial_and_run():
    with pytest.raises(ValueError, match=r"^part 'p': give exactly one of trial and run$"):
        Part("p", 2)
    with pytest.raises(ValueError, match="exactly one"):
        Part("p", 2, trial=len, run=len)
    p = Part("p", 2, trial=len)
    assert (p.root_seed, p.config, p.ignores, p.workers) == (0, None, (), None)


def test_study_validation():
    with pytest.raises(ValueError, match=r"^study X: give either studied items or parts$"):
        Study("X", ("X-1",), Cfg)
    with pytest.raises(ValueError, match="give either studied items or parts"):
        Study("X", ("X-1",), Cfg, parts=(Part("p", 1, run=len),),
              studied=(Studied("X-1", 1),))
    with pytest.raises(ValueError, match=r"^study X: parts need a summarise function$"):
        Study("X", ("X-1",), Cfg, parts=(Part("p", 1, run=len),))
    with pytest.raises(ValueError, match=r"^study X: items must be the studied items' IDs$"):
        Study("X", ("X-1", "X-2"), Cfg, studied=(Studied("X-2", 1), Studied("X-1", 1)))
    with pytest.raises(ValueError, match=r"^study X: X-1 ignores unknown choices \['zz'\]$"):
        Study("X", ("X-1",), Cfg, studied=(Studied("X-1", 1, ignores=("a", "zz")),),
              choices=(Choice("a", (2,)),))
    with pytest.raises(ValueError, match=r"X-2 ignores unknown choices \['q'\]"):
        _study(ignores={"X-2": ("q",)})
    s = Study("X", ("X-1",), Cfg, studied=(Studied("X-1", 1, ignores=("a",)),),
              choices=(Choice("a", (2,)),))
    assert (s.n_joint, s.serial, s.notes, s.seed) == (2, False, {}, 0)


def test_ignored_and_effective():
    s = _study(ignores={"X-1": ["a", "d"]})
    assert s.ignored() == {"X-1": ("a", "d")}
    assert s.effective("X-1", {}) is True  # ours always counts
    assert s.effective("X-1", {"a": 1}) is False
    assert s.effective("X-1", {"a": 1, "d": 0.25}) is False
    assert s.effective("X-1", {"a": 1, "inner.b": 2.0}) is True
    assert s.effective("X-2", {"a": 1}) is True
    st = Study("X", ("X-1", "X-2"), Cfg,
               studied=(Studied("X-1", 2, ignores=("a",)), Studied("X-2", 3)),
               choices=(Choice("a", (2,)),), ignores={"X-2": ("a",)})
    assert st.ignored() == {"X-1": ("a",), "X-2": ()}  # the studied form reads Studied.ignores
    assert st.effective("X-2", {"a": 1}) and not st.effective("X-1", {"a": 1})


# --------------------------------------------------------------------------- config fields

def test_get_and_with_field():
    c = Cfg()
    assert RC.get_field(c, "a") == 2 and RC.get_field(c, "inner.b") == 1.0
    c2 = RC.with_field(c, "inner.b", 3.0)
    assert c2.inner.b == 3.0 and c2.inner.c == "x" and c2.a == 2 and c.inner.b == 1.0
    assert RC.with_field(c, "a", 5) == replace(c, a=5)
    c3 = RC.with_changes(c, {"a": 1, "inner.c": "y", "d": 0.1})
    assert (c3.a, c3.inner.c, c3.d) == (1, "y", 0.1)
    assert RC.with_changes(c, {}) == c
    with pytest.raises(ValueError, match=r"^choice 'inner\.q': Inner has no field 'q'$"):
        RC.with_field(c, "inner.q", 1)
    with pytest.raises(ValueError, match=r"^choice 'z': Cfg has no field 'z'$"):
        RC.get_field(c, "z")


def test_plain():
    assert RC.plain(np.float64(0.5)) == 0.5 and type(RC.plain(np.float64(0.5))) is float
    assert type(RC.plain(np.int32(3))) is int and type(RC.plain(np.bool_(True))) is bool
    assert RC.plain((1, np.int64(2), (np.float32(0.5),))) == [1, 2, [0.5]]
    assert RC.plain([np.int64(1)]) == [1] and type(RC.plain([np.int64(1)])[0]) is int
    assert RC.plain("s") == "s" and RC.plain(None) is None
    d = {"a": np.int64(1)}
    assert RC.plain(d) is d  # dicts are not unwrapped


# --------------------------------------------------------------------------- settings

def _settings_literal(study, n_joint=None):
    base = study.config()
    ours = {c.name: RC.get_field(base, c.name) for c in study.choices}
    out = [{"kind": "ours", "changes": {}}]
    for c in study.choices:
        for v in c.values:
            if v != ours[c.name]:
                out.append({"kind": "one", "changes": {c.name: v}})
    rng = np.random.default_rng(study.parts[0].root_seed if study.parts else study.seed)
    n = study.n_joint if n_joint is None else n_joint
    seen = [s["changes"] for s in out]
    joints = 0
    for _ in range(20 * n):
        if joints >= n or len(study.choices) < 2:
            break
        draw = {}
        for c in study.choices:
            draw[c.name] = c.values[int(rng.integers(len(c.values)))]
        changes = {k: v for k, v in draw.items() if v != ours[k]}
        if len(changes) >= 2 and changes not in seen:
            seen.append(changes)
            out.append({"kind": "joint", "changes": changes})
            joints += 1
    return out


@pytest.mark.parametrize("kw", [{}, {"n_joint": 0}, {"n_joint": 5},
                                {"parts": (Part("p", 3, 12345, run=len),)},
                                {"choices": (Choice("a", (1, 2, 3)),), "n_joint": 3}])
def test_settings_equal_the_literal_draws(kw):
    s = _study(**kw)
    got = RC.settings(s)
    assert got == _settings_literal(s)
    assert got[0] == {"kind": "ours", "changes": {}}
    ones = [g for g in got if g["kind"] == "one"]
    assert [g["changes"] for g in ones][:2] == [{"a": 1}, {"a": 3}]
    joint = [g["changes"] for g in got if g["kind"] == "joint"]
    assert len(joint) <= s.n_joint and all(len(j) >= 2 for j in joint)
    assert len({json.dumps(j, sort_keys=True) for j in joint}) == len(joint)


def test_settings_counts_and_overrides():
    s = _study()
    got = RC.settings(s)
    assert [g["kind"] for g in got] == ["ours", "one", "one", "one", "one", "joint", "joint"]
    assert RC.settings(s, n_joint=1) == _settings_literal(s, 1)
    assert len(RC.settings(s, n_joint=0)) == 5
    assert len([g for g in RC.settings(s, n_joint=4) if g["kind"] == "joint"]) == 4


def test_settings_of_a_studied_study_use_its_seed():
    mk = lambda seed: Study("X", ("X-1",), Cfg, studied=(Studied("X-1", 1),),  # noqa: E731
                            choices=(Choice("a", (1, 2, 3)), Choice("d", (0.25, 0.5, 1.0))),
                            n_joint=2, seed=seed)
    assert RC.settings(mk(3)) == _settings_literal(mk(3))
    draws = {json.dumps(RC.settings(mk(s))[-2:], sort_keys=True) for s in range(6)}
    assert len(draws) > 1  # the seed matters


def test_settings_need_our_value_among_the_choices():
    s = _study(choices=(Choice("a", (1, 3)),))
    with pytest.raises(ValueError, match=r"^choice 'a': its values \(1, 3\) do not include "
                                         r"ours \(2\)$"):
        RC.settings(s)


def test_settings_give_up_when_the_joint_space_is_exhausted():
    s = _study(choices=(Choice("a", (1, 2)), Choice("d", (0.25, 0.5))), n_joint=5)
    got = RC.settings(s)
    assert [g["changes"] for g in got if g["kind"] == "joint"] == [{"a": 1, "d": 0.25}]


# --------------------------------------------------------------------------- verdicts

def test_verdict_is_the_tables():
    rule = load_rules("H")["H-F1"]
    names = read_results(["H-F1"])
    assert RC.verdict(rule, names) == render_row("H-F1", rule)["verdict"]
    with pytest.raises(ValueError, match=r"^only 'result' rules have a verdict to vary, not "
                                         r"'method check'$"):
        RC.verdict({"kind": "method check"}, {})


@pytest.mark.parametrize("letter", ["M", "K", "P", "T", "H"])
def test_verdicts_of_the_recorded_results_are_the_tables(letter):
    """Recomputing each studied item's verdict from its own recorded results gives the
    table's verdict: the same rules, the same names (a rule's other items from results/)."""
    items = R.STUDIES[letter]().items
    rules = load_rules(letter)
    got = RC.verdicts({it: _own(it) for it in items}, letter)
    assert set(got) == set(items)
    for it in items:
        assert got[it] == {"verdict": render_row(it, rules[it])["verdict"]}, it


def _own(item):
    from repro.paths import REPO_RESULTS
    from repro.reference import result_path

    data = json.loads(result_path(item, REPO_RESULTS).read_text())
    data.pop("_rules", None)
    return data


def test_verdicts_round_like_the_recorded_results(monkeypatch):
    """The names are the results dict as record() stores it: rounded to 6 digits."""
    rule = {"kind": "result", "reproduced": "x > 0.5", "partly": "x > 0.4", "reads": ["X-1"]}
    monkeypatch.setattr("repro.claims.load_rules", lambda letter: {"X-1": rule})
    assert RC.verdicts({"X-1": {"x": 0.5000004}}, "X") == {"X-1": {"verdict": "partly"}}
    assert RC.verdicts({"X-1": {"x": 0.5000006}}, "X") == {"X-1": {"verdict": "reproduced"}}
    assert RC.verdicts({"X-1": {"x": 0.1}}, "X") == {"X-1": {"verdict": "not reproduced"}}


# --------------------------------------------------------------------------- parts

def _count_trial(cfg, seed):
    return {"a": cfg.a, "seed_mod": int(seed % 7)}


def test_part_key_keeps_only_the_choices_it_reads():
    p = Part("p", 1, run=len, ignores=("d",))
    assert RC._part_key(p, {"d": 0.25, "a": np.int64(3), "inner.b": 2.0}) == json.dumps(
        {"a": 3, "inner.b": 2.0})
    assert RC._part_key(p, {"d": 0.25}) == "{}" == RC._part_key(p, {})


def test_run_part_maps_the_config_and_runs_trials_or_run():
    got = []
    p = Part("p", 2, run=lambda c, n: got.append((c, n)) or "data", config=lambda c: c.inner)
    assert RC.run_part(p, Cfg(), 5) == "data" and got == [(Inner(), 5)]
    t = Part("t", 2, 4, trial=_count_trial, workers=1)
    df = RC.run_part(t, Cfg(a=9), 3)
    from repro.runner import run_trials

    want = run_trials(_count_trial, Cfg(a=9), 3, root_seed=4, workers=1, progress=False)
    pd.testing.assert_frame_equal(df, want)
    assert df["a"].tolist() == [9, 9, 9]


# --------------------------------------------------------------------------- run_study

def _scripted(monkeypatch, verdict_of):
    """verdicts() replaced: each item's verdict is ``verdict_of(item, values)``."""
    monkeypatch.setattr(RC, "verdicts", lambda results, letter: {
        i: {"verdict": verdict_of(i, v)} for i, v in results.items()})


def test_run_study_with_parts_reuses_trials_across_ignored_choices(monkeypatch, tmp_path):
    monkeypatch.setenv("REPRO_OUTPUT_DIR", str(tmp_path))
    calls = []

    def run_a(cfg, n):
        calls.append(("A", cfg.a, cfg.d, n))
        return cfg.a

    def run_b(cfg, n):
        calls.append(("B", cfg.a, cfg.d, n))
        return cfg.d

    s = _study(parts=(Part("A", 4, 1, run=run_a, ignores=("d",)),
                      Part("B", 3, 2, run=run_b, ignores=("a",))),
               summarise=lambda data, cfg: {"X-1": {"v": data["A"]}, "X-2": {"v": data["B"]}},
               choices=(Choice("a", (1, 2)), Choice("d", (0.25, 0.5))), n_joint=0,
               ignores={"X-1": ("d",), "X-2": ("a",)}, notes={"deviation": "small"})
    _scripted(monkeypatch, lambda i, v: "reproduced" if v["v"] in (2, 0.5) else "partly")
    rec = R.run_study(s, progress=False)
    assert calls == [("A", 2, 0.5, 4), ("B", 2, 0.5, 3), ("A", 1, 0.5, 4), ("B", 2, 0.25, 3)]
    rows = rec["settings"]
    assert [r["kind"] for r in rows] == ["ours", "one", "one"]
    assert [r["changes"] for r in rows] == [{}, {"a": 1}, {"d": 0.25}]
    assert rows[1]["verdicts"] == {"X-1": {"verdict": "partly", "effective": True},
                                   "X-2": {"verdict": "reproduced", "effective": False}}
    assert rows[2]["verdicts"] == {"X-1": {"verdict": "reproduced", "effective": False},
                                   "X-2": {"verdict": "partly", "effective": True}}
    assert rows[0]["verdicts"]["X-1"] == {"verdict": "reproduced", "effective": True}
    assert rows[1]["shown"] == {"a": "1"} and all(r["seconds"] >= 0 for r in rows)
    assert [p["name"] for p in rec["parts"]] == ["A", "B"]
    assert [(p["n_seeds"], p["root_seed"], p["ignores"]) for p in rec["parts"]] == [
        (4, 1, ["d"]), (3, 2, ["a"])]
    assert rec["parts"][0]["trial"].endswith("run_a")
    assert rec["letter"] == "X" and rec["items"] == ["X-1", "X-2"]
    assert rec["item_ignores"] == {"X-1": ["d"], "X-2": ["a"]}
    assert rec["choices"] == [
        {"name": "a", "values": [1, 2], "shown": ["1", "2"], "ours": 2, "why": ""},
        {"name": "d", "values": [0.25, 0.5], "shown": ["0.25", "0.5"], "ours": 0.5, "why": ""}]
    assert rec["deviation"] == "small" and rec["seconds"] >= 0
    path = tmp_path / "results" / "robustness" / "X.json"
    assert json.loads(path.read_text()) == rec
    assert not list(path.parent.glob("*.tmp"))


def test_run_study_seed_counts_scale(monkeypatch, tmp_path):
    seen = []
    s = _study(parts=(Part("A", 10, 1, run=lambda c, n: seen.append(n)),),
               summarise=lambda d, c: {}, choices=(), n_joint=0)
    _scripted(monkeypatch, lambda i, v: "partly")
    R.run_study(s, progress=False, write=False, scale=0.25)
    R.run_study(s, progress=False, write=False, scale=0.01)
    monkeypatch.setenv("REPRO_SCALE", "3")
    R.run_study(s, progress=False, write=False)
    assert seen == [2, 1, 30]  # round(2.5) = 2; at least 1; 10 x 3
    assert not (tmp_path / "results").exists()


def test_run_study_in_the_studied_form(monkeypatch, tmp_path):
    calls = []

    def compute(item_id, cfg, n):
        calls.append((item_id, cfg.a, cfg.d, n))
        return {"v": cfg.a + cfg.d}

    monkeypatch.setattr("repro.registry.compute", compute)
    _scripted(monkeypatch, lambda i, v: "reproduced" if v["v"] == 2.5 else "not reproduced")
    s = Study("X", ("X-1", "X-2"), Cfg,
              studied=(Studied("X-1", 4, ignores=("d",)), Studied("X-2", 2)),
              choices=(Choice("a", (1, 2)), Choice("d", (0.25, 0.5))), n_joint=0, seed=3)
    rec = R.run_study(s, progress=False, write=False)
    assert calls == [("X-1", 2, 0.5, 4), ("X-2", 2, 0.5, 2), ("X-1", 1, 0.5, 4),
                     ("X-2", 1, 0.5, 2), ("X-2", 2, 0.25, 2)]  # X-1 not re-run for d
    rows = rec["settings"]
    assert rows[2]["verdicts"] == {"X-1": {"verdict": "reproduced", "effective": False},
                                   "X-2": {"verdict": "not reproduced", "effective": True}}
    assert rows[1]["verdicts"]["X-1"] == {"verdict": "not reproduced", "effective": True}
    assert rec["parts"] == [
        {"name": "X-1", "n_seeds": 4, "trial": "registry item X-1", "ignores": ["d"],
         "seconds": rec["parts"][0]["seconds"]},
        {"name": "X-2", "n_seeds": 2, "trial": "registry item X-2", "ignores": [],
         "seconds": rec["parts"][1]["seconds"]}]
    assert rec["item_ignores"] == {"X-1": ["d"]}


def test_run_study_prints_progress(monkeypatch, capsys):
    s = _study(parts=(Part("A", 1, run=lambda c, n: 0),), summarise=lambda d, c: {"X-1": {}},
               choices=(Choice("a", (1, 2)),), n_joint=0)
    _scripted(monkeypatch, lambda i, v: "partly")
    R.run_study(s, write=False)
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("X 1/2 ours ours: X-1 partly (")
    assert err[1].startswith("X 2/2 one {'a': 1}: X-1 partly (")
    R.run_study(s, write=False, progress=False)
    assert capsys.readouterr().err == ""


def test_choice_lookup_and_qualname():
    s = _study()
    assert RC._choice(s, "d").values == (0.25, 0.5)
    with pytest.raises(ValueError, match=r"^study X: no choice 'zz'$"):
        RC._choice(s, "zz")
    assert RC._qualname(_count_trial) == f"{__name__}._count_trial"
