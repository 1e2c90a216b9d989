"""More edges of experiment helpers pinned by hand: strict speed and threshold comparisons,
wall intervals that touch a door gap, configuration helpers that pass their arguments on, the
negative controls' settings, a summary's quartile, T-C3's merged cycles, a record without
the item asked for."""

from __future__ import annotations

from dataclasses import replace

import pandas as pd
import pytest

from repro.experiments.humanoid.walking import walk_config
from repro.experiments.kluge import KlugeConfig
from repro.experiments.kluge import analysis as KA
from repro.experiments.kluge import items as KI
from repro.experiments.kluge.trials import scale_config
from repro.experiments.martin import analysis as MA
from repro.experiments.martin import items as MI
from repro.experiments.martin import metrics as MM
from repro.experiments.martin import robustness as MR
from repro.experiments.martin.map import _gapped
from repro.experiments.porta.analysis import success_summary


def test_moved_into_needs_more_than_the_speed():
    s = KA.INTO_SPEED
    assert KA.moved_into(s, 0.0) == "neither" and KA.moved_into(0.0, s) == "neither"
    assert KA.moved_into(s + 0.01, 0.0) == "wheelchair" and KA.moved_into(0.0, s + 0.01) == "object"


def test_wall_intervals_around_door_gaps_that_touch_an_end_or_each_other():
    assert _gapped(0.0, 10.0, [0.0, 5.0], 1.0) == [(1.0, 5.0), (6.0, 10.0)]
    assert _gapped(0.0, 10.0, [3.0, 2.0], 1.0) == [(0.0, 2.0), (4.0, 10.0)]
    assert _gapped(0.0, 10.0, [9.0], 1.0) == [(0.0, 9.0)]


def test_configuration_helpers_pass_their_arguments_on():
    assert walk_config(task="circle").task == "circle"
    assert scale_config().n_cycles == 90 and scale_config().n_people == 500
    assert scale_config(n_people=7, n_cycles=5).n_cycles == 5


@pytest.mark.parametrize("control, name", [(MI._no_motion, "no motion"),
                                           (MI._no_observations, "no observations")])
def test_the_filter_controls_switch_the_ablations_off(control, name):
    c = control(replace(MA.NotebookConfig(), ablations=True))
    assert c.filter == name and c.ablations is False


def test_per_step_summary_quartiles_by_hand():
    df = pd.DataFrame({"step": [0] * 5 + [1] * 5,
                       "error": [1.0, 2.0, 3.0, 4.0, 5.0, 0.0, 0.0, 0.0, 0.0, 8.0]})
    got = MM.per_step_summary(df, cols=("error",))["error"]
    assert list(got.columns) == ["median", "mean", "q25", "q75"]
    assert got.loc[0].tolist() == [3.0, 3.0, 2.0, 4.0]
    assert got.loc[1].tolist() == [0.0, 1.6, 0.0, 0.0]


def test_stable_from_a_value_at_the_threshold_or_missing_is_not_above():
    assert MM.stable_from([2.0, 1.0, 0.5]) == 1
    assert MM.stable_from([2.0, None, 0.5]) == 1


def test_setting_value_refuses_a_setting_without_the_item():
    rec = {"choices": [{"name": "a", "ours": 1}],
           "settings": [{"changes": {}, "verdicts": {"M-F7": {"values": {"x": 1.0}}}}]}
    assert MR.setting_value(rec, "M-F7", "x", {}) == 1.0
    with pytest.raises(ValueError) as e:
        MR.setting_value(rec, "M-C1", "x", {"a": 1})
    assert str(e.value) == "the robustness record keeps no M-C1 x at {'a': 1}"


def test_success_summary_after_the_moves_given():
    df = pd.DataFrame({"policy": ["p", "p", "q", "p", "q"], "image": [2, 2, 2, 4, 4],
                       "success": [1.0, 0.0, 1.0, 1.0, 0.0]})
    assert success_summary(df, moves=1) == {"success_p": 0.5, "success_q": 1.0}
    assert success_summary(df) == {"success_p": 1.0, "success_q": 0.0}


def test_t_c3_counts_merged_tracks_from_cycle_8(monkeypatch):
    rows = [{"cycle": k, "tracks": [0, 1] if k < 8 else ([] if k == 8 else [1]),
             "objects_near": 2 if k < 8 else 1, "merge_hint": k == 8} for k in range(12)]
    runs = {"occlusion": {"hidden_cycles": 1, "n_track_ids": 2},
            "shift": {"gate": 0.9, "spacing": 0.8, "wrong_assignments": {"flow": 3, "greedy": 0}},
            "shift_tight": {"wrong_assignments": {"flow": 0}}, "merge": {"rows": rows}}
    monkeypatch.setattr(KI, "failure_runs", lambda cfg: runs)
    got = KI.t_c3(KlugeConfig(), 1)
    assert got["merge_min_tracks"] == 0
    assert got["merge_first_merged_cycle"] == 8 and got["merge_hint_cycles"] == [8]
