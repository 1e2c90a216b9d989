"""The five studies pinned: each stored record ``results/robustness/<L>.json`` follows from its
study as defined now (items, choices with their values and our value, parts with their seed
counts and ignored choices, the settings and their joint draws, the notes), so a study
changed without re-running it fails here; and the analyses the studies add to the notebooks'
(inline notebook cells moved into the study modules) on hand-made inputs."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from repro import robustness as R
from repro.claims import load_rules
from repro.paths import REPO_RESULTS
from repro.robustness.core import Studied, get_field, plain, settings
from repro.robustness.studies import MODULES, STUDIES
from repro.robustness.studies import humanoid as SH
from repro.robustness.studies import kluge as ST
from repro.robustness.studies import martin as SM

LETTERS = list(STUDIES)


def _record(letter):
    return json.loads((REPO_RESULTS / "robustness" / f"{letter}.json").read_text())


def test_the_studies_and_their_order():
    assert MODULES == {"H": "humanoid", "T": "kluge", "M": "martin", "K": "krose",
                       "P": "porta"}
    assert LETTERS == ["H", "T", "M", "K", "P"]
    for L in LETTERS:
        assert STUDIES[L].__name__ == f"study_{L}" and STUDIES[L]().letter == L


@pytest.mark.parametrize("letter", LETTERS)
def test_the_stored_record_follows_from_the_study(letter):
    s, rec = STUDIES[letter](), _record(letter)
    base = s.config()
    assert rec["letter"] == letter and rec["items"] == list(s.items)
    assert len(rec["choices"]) == len(s.choices)
    for stored, c in zip(rec["choices"], s.choices, strict=True):
        assert stored["name"] == c.name and stored["values"] == plain(c.values)
        assert stored["ours"] == plain(get_field(base, c.name)) and stored["why"] == c.why
        if "shown" in stored:  # records written before the display field had none
            assert stored["shown"] == [c.show(v) for v in c.values]
    units = s.studied or s.parts
    assert len(rec["parts"]) == len(units)
    for stored, u in zip(rec["parts"], units, strict=True):
        assert stored["name"] == (u.id if isinstance(u, Studied) else u.name)
        assert stored["n_seeds"] == u.n_seeds and stored["ignores"] == list(u.ignores)
        if not isinstance(u, Studied):
            assert stored["root_seed"] == u.root_seed
    assert rec.get("item_ignores", {}) == {i: list(x) for i, x in s.ignored().items() if x}
    want = [{"kind": x["kind"], "changes": {a: plain(b) for a, b in x["changes"].items()}}
            for x in settings(s)]
    assert [{"kind": r["kind"], "changes": r["changes"]} for r in rec["settings"]] == want
    for k, v in s.notes.items():
        assert rec[k] == v
    for r in rec["settings"]:
        assert set(r["verdicts"]) == set(s.items)
        for item, v in r["verdicts"].items():
            assert v["verdict"] in R.VERDICT_ORDER
            assert v.get("effective", True) == s.effective(item, r["changes"])


@pytest.mark.parametrize("letter", LETTERS)
def test_every_study_item_is_a_result_rule_of_its_paper(letter):
    s, rules = STUDIES[letter](), load_rules(letter)
    assert s.items and len(set(s.items)) == len(s.items)
    for item in s.items:
        assert item in rules and rules[item]["kind"] == "result", item
    names = {c.name for c in s.choices}
    for ign in s.ignored().values():
        assert set(ign) <= names
    assert all(c.values and len(set(map(repr, c.values))) == len(c.values) for c in s.choices)


def test_study_flags():
    flags = {L: (STUDIES[L]().serial, STUDIES[L]().n_joint) for L in LETTERS}
    assert flags == {"H": (False, 1), "T": (False, 1), "M": (False, 1), "K": (True, 1),
                     "P": (True, 3)}
    assert STUDIES["K"]().seed == 11 and STUDIES["P"]().seed == 1


# --------------------------------------------------------------------------- H

def test_h_c1_rates_per_task_and_controller():
    rows = []
    for task in ("reach", "circle"):
        for ctl in ("persistent", "centroid"):
            for k in range(4):
                ok = (task, ctl) == ("reach", "persistent") and k < 3 or \
                     (task, ctl) == ("circle", "persistent") and k < 1
                lost = ctl == "centroid" and (k < 2 if task == "reach" else k < 4) or \
                    (ctl == "persistent" and task == "circle" and k == 3)
                rows.append({"task": task, "controller": ctl, "success": ok, "lost": lost})
    got = SH.h_c1(pd.DataFrame(rows))
    assert got == {"n_seeds": 4, "pers_reach": 0.75, "pers_circle": 0.25,
                   "pers_lost_reach": 0.0, "pers_lost_circle": 0.25,
                   "cent_lost_reach": 0.5, "cent_lost_circle": 1.0}
    assert SH.H_TASKS == ("reach", "circle") and SH.H_CONTROLLERS == ("persistent", "centroid")


def test_h_f7_counts_persistent_successes_and_centroid_losses():
    outcomes = {("reach", "persistent", "left"): "reached",
                ("circle", "persistent", "left"): "completed",
                ("reach", "persistent", "right"): "lost",
                ("circle", "persistent", "right"): "timeout",
                ("reach", "centroid", "left"): "lost", ("circle", "centroid", "left"): "lost",
                ("reach", "centroid", "right"): "reached",
                ("circle", "centroid", "right"): "completed"}
    assert SH.h_f7(outcomes) == {"pers_success": 2, "cent_lost": 2}


# --------------------------------------------------------------------------- T

def test_t_a2_follows_only_runs_on_the_guide_and_near_it():
    df = pd.DataFrame({"guide_on_true_frac": [0.9, 0.89, 1.0, 0.95],
                       "end_guide_dist_m": [3.0, 1.0, 3.01, 0.5],
                       "contact_events": [1, 0, 2, 0], "median_guide_dist_m": [1, 2, 3, 4]})
    assert ST.t_a2(df) == {"n_seeds": 4, "runs_followed": 2, "contact_events_total": 3,
                           "median_guide_dist_m": 2.5}


def test_t_f3_median_and_causes():
    runs = [{"cycles_tracked": 100, "cause": "occluded"}, {"cycles_tracked": 300,
                                                          "cause": "not lost"},
            {"cycles_tracked": 50, "cause": "merged"}, {"cycles_tracked": 70,
                                                       "cause": "occluded"}]
    assert ST.t_f3(runs) == {"n_runs": 4, "median_cycles_tracked": 85.0, "n_occluded": 2,
                             "n_lost_other": 1}
    assert ST.T_MAX_CYCLES == 1100


# --------------------------------------------------------------------------- M

def test_m_f7_takes_the_walk_closest_to_the_median():
    c1 = pd.DataFrame({"trial": [0, 1, 2, 3, 4], "accuracy": [0.5, 0.9, 0.8, 0.2, 1.0],
                       "n_correct": [2, 9, 8, 1, 5], "n_stops": [4, 10, 10, 5, 5]})
    assert SM.m_f7(c1) == {"typ_trial": 2, "typ_correct": 8, "typ_wrong": 2,
                           "typ_accuracy": 0.8, "median_accuracy": 0.8}


def test_m_f5_f6_bands_over_corridor_and_crossing_renders():
    nodes = [SimpleNamespace(kind="corridor"), SimpleNamespace(kind="room"),
             SimpleNamespace(kind="crossing")]
    labelled = {"topomap": SimpleNamespace(nodes=nodes),
                "state": np.array([0, 3, 4, 8, 11]),  # nodes 0, 0, 1 (room), 2, 2
                "det": np.array([[1, 0], [3, 2], [9, 9], [0, 1], [2, 0]]),
                "lights_resolved": np.array([1, 1, 0, 1, 1]),
                "lights_in_view": np.array([2, 2, 0, 1, 1]),
                "doors_resolved": np.array([0, 0, 0, 0, 1]),
                "doors_in_view": np.array([0, 1, 0, 1, 2])}
    got = SM.m_f5_f6(labelled)
    # lights: 1 in [1, 2] yes, 3 no (in band+1), 0 no (in band+1), 2 no (in band+1)
    # doors: 0 in [0, 0] yes, 2 no (band+1 [-1, 2] yes), 1 in [0, 1] yes, 0 no (band+1 yes)
    assert got == {"n_renders": 4, "light_in_band": 0.25, "light_in_band1": 1.0,
                   "door_in_band": 0.5, "door_in_band1": 1.0}
    assert SM.M_K_RECOVER == 5 and SM.M_MIN_LOST == 2
    assert SM.M_VARIANTS == (("unknown", "uniform", (True, True, True)),
                             ("known", "known", (True, True, True)))


def test_m_study_config_defaults():
    c = SM.MStudyConfig()
    assert (c.alpha, c.n_per_state) == (0.5, 10)
    from repro.experiments.martin import MartinConfig

    assert c.martin == MartinConfig()
