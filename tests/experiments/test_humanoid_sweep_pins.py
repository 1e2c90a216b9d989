"""sweep_summary's reach-target section pinned on a hand-made record: the H-C1 values of our
setting and of each one-at-a-time change of target_wall_m, under t<10 x metres>_<key>, NaN
for a value not stored; other settings (another choice, a joint draw) left out; and the
count of effective settings."""

from __future__ import annotations

import math

from repro.experiments.humanoid import sweep as HS


def _row(kind, changes, values, effective=True, f7="partly"):
    return {"kind": kind, "changes": changes, "shown": {k: str(v) for k, v in changes.items()},
            "verdicts": {"H-C1": {"verdict": "partly", "effective": effective,
                                  "values": values},
                         "H-F7": {"verdict": f7, "effective": True}}}


def _record():
    return {"parts": [{"name": "H-C1", "n_seeds": 20}],
            "choices": [{"name": "target_wall_m", "ours": 2.0},
                        {"name": "eccentricity", "ours": "reward"}],
            "settings": [_row("ours", {}, {"pers_reach": 0.9, "cent_lost_reach": 3}),
                         _row("one", {"target_wall_m": 3.0}, {"pers_reach": 0.5}),
                         _row("one", {"eccentricity": "penalise"}, {"pers_reach": 0.1},
                              effective=False),
                         _row("joint", {"target_wall_m": 1.0, "eccentricity": "reward"},
                              {"pers_reach": 0.2})]}


def test_the_reach_target_settings_and_their_values():
    s = HS.sweep_summary(_record())
    assert s["t20_pers_reach"] == 0.9 and s["t20_cent_lost_reach"] == 3
    assert s["t30_pers_reach"] == 0.5
    for k in HS.TARGET_KEYS:
        assert f"t20_{k}" in s and f"t30_{k}" in s
    assert math.isnan(s["t30_cent_lost_reach"]) and math.isnan(s["t20_flip_iso_reach"])
    assert not any(k.startswith("t10_") for k in s)  # the joint draw is not a target setting
    target = {k: v for k, v in s.items() if k.startswith("t")}
    assert len(target) == 2 * len(HS.TARGET_KEYS)
    assert s["sweep_n_settings"] == 3  # the ineffective setting is not counted
    assert s["sweep_c1_seeds"] == 20


def test_without_a_target_choice_there_is_no_target_section():
    rec = _record()
    rec["choices"] = [{"name": "eccentricity", "ours": "reward"}]
    s = HS.sweep_summary(rec)
    assert not any(k.startswith(("t20_", "t30_")) for k in s)
    del rec["choices"]
    assert not any(k.startswith(("t20_", "t30_")) for k in HS.sweep_summary(rec))


def test_a_stored_row_without_values_gives_nan():
    rec = _record()
    del rec["settings"][1]["verdicts"]["H-C1"]["values"]
    s = HS.sweep_summary(rec)
    assert all(math.isnan(s[f"t30_{k}"]) for k in HS.TARGET_KEYS)


def test_the_keys_kept_per_target_setting():
    assert HS.TARGET_KEYS == ("pers_reach", "cent_lost_reach", "pers_lost_reach",
                              "loss_winner_reach", "loss_flip_reach", "loss_leaving_reach",
                              "flip_iso_reach", "jump_iso_reach", "iso_step_frac_reach")


def test_open_settings_penalised_setting_and_defaults():
    def row(kind, changes, c1, shown=True, effective=None):
        v = {"verdict": c1}
        if effective is not None:
            v["effective"] = effective
        r = {"kind": kind, "changes": changes, "verdicts": {"H-C1": v, "H-F7": dict(v)}}
        if shown:
            r["shown"] = {k: f"<{v}>" for k, v in changes.items()}
        return r

    rec = {"parts": [{"name": "H-F1", "n_seeds": 4}],
           "settings": [row("ours", {}, "reproduced"),  # no 'effective': counted as effective
                        row("one", {"target_wall_m": 3.0}, "reproduced", shown=False),
                        row("one", {"eccentricity": "penalise"}, "partly"),
                        row("joint", {"eccentricity": "penalise", "a": 1}, "reproduced"),
                        row("joint", {"a": 2, "b": 3}, "reproduced")]}
    s = HS.sweep_summary(rec)
    assert s["sweep_n_settings"] == 5 and s["sweep_c1_seeds"] == 0  # no H-C1 part
    assert s["c1_open_reproduced"] == 3
    assert s["c1_open_list"] == "ours; target_wall_m 3.0; a <2>, b <3>"
    assert s["c1_penalise_verdict"] == "partly"  # the one-at-a-time penalising setting
    rec["settings"] = rec["settings"][:2]
    assert HS.sweep_summary(rec)["c1_penalise_verdict"] == "not run"
    rec["settings"][0]["verdicts"]["H-C1"]["effective"] = False
    assert HS.sweep_summary(rec)["sweep_n_settings"] == 1
    assert HS.sweep_summary(rec)["c1_open_reproduced"] == 1
