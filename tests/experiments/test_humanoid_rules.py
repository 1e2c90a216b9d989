"""Paper H's rules against the paper's own numbers, its negative controls, and the pieces of
issue 21: the loss attribution, the open choices of line 9, the maps and the sweep summary."""

from dataclasses import replace

import numpy as np
import pytest

from repro.claims import result_verdict
from repro.experiments import humanoid as H
from repro.experiments.humanoid import items_perception as H1
from repro.experiments.humanoid import sweep as HS
from repro.experiments.humanoid import walking as HW
from repro.humanoid.controller import ControlParams, committed_heading
from repro.humanoid.criteria import WEIGHTS, goodness
from repro.rules import load_rules

RULES = load_rules("H")


def _paper_c(sc):
    return np.array([H.PAPER_TABLE1[sc][s][:3] for s in H.SIDES], float)


def test_the_paper_s_table1_passes_the_h_f4_rule():
    d = {sc: _paper_c(sc)[:, 1] for sc in (1, 2)}
    names = H1.f4_summary(d)
    assert names["n_views_d_gt1"] == 5 and names["d_rank_match"] == 2
    assert result_verdict(RULES["H-F4"], names) == "reproduced"
    # the former rule (d > 1 in all six views) would have failed it
    assert names["n_views_d_gt1"] < names["n_views"]


def test_the_paper_s_table1_passes_the_h_t1_sim_rule():
    names = {}
    for sc in (1, 2):
        C = _paper_c(sc)
        order = H1._ranked(goodness(C, WEIGHTS))
        names[f"s{sc}_best"], names[f"s{sc}_second"] = order[0], order[1]
        names[f"s{sc}_best_no_e"] = H1._ranked(goodness(C, H1.NO_ECCENTRICITY))[0]
    assert (names["s1_best"], names["s2_best"], names["s2_best_no_e"]) == \
        ("middle", "left", "right")
    assert result_verdict(RULES["H-T1-sim"], names) == "reproduced"


def test_random_directions_fail_the_h_f2_rule():
    cfg = H.default_config()
    ours = H1.h_f2(cfg)
    control = H1.h_f2(replace(cfg, directions="random"))
    rank = {"not reproduced": 0, "partly": 1, "reproduced": 2}
    assert rank[result_verdict(RULES["H-F2"], control)] < \
        rank[result_verdict(RULES["H-F2"], ours)]


def _step(heading, taken, ratio=0.5):
    return {"heading": np.radians(heading), "taken": taken, "best": taken, "eig_ratio": ratio}


@pytest.mark.parametrize("steps, outcome, want", [
    ([_step(90, 0), _step(92, 0), _step(91, 0), _step(93, 0)], "lost", "points leaving"),
    ([_step(90, 0), _step(92, 0), _step(150, 2), _step(150, 2)], "lost", "winner change"),
    ([_step(90, 0), _step(92, 0, 0.9), _step(140, 0, 0.9), _step(141, 0)], "lost",
     "angle flip"),
    ([_step(90, 0), _step(150, 2)], "reached", ""),
])
def test_loss_attribution(steps, outcome, want):
    got = HW.loss_attribution(steps, outcome)
    assert got["loss"] == want
    if want == "angle flip":
        assert got["iso_at_jump"] == pytest.approx(0.9)
    assert got["iso_frac"] == pytest.approx(np.mean([s["eig_ratio"] >= HW.ISOTROPIC
                                                     for s in steps]))


class _Ev:
    def __init__(self, headings, f, eig=(1.0, 0.2)):
        self.headings, self.f = np.radians(headings), np.asarray(f, float)
        self.best = int(np.nanargmax(self.f))
        self.directions = type("D", (), {"eigenvalues": np.asarray(eig, float)})()

    @property
    def best_heading(self):
        return float(self.headings[self.best])


def test_line_9_options_keep_or_hold_the_previous_heading():
    ev = _Ev([120, 90, 60], [0.50, 0.30, 0.55])  # right wins by 10% over left
    prev = np.radians(118)
    assert committed_heading(ev, prev, ControlParams()) == (ev.headings[2], 2)  # as printed
    assert committed_heading(ev, prev, ControlParams(commitment=0.2)) == (ev.headings[0], 0)
    assert committed_heading(ev, prev, ControlParams(commitment=0.05)) == (ev.headings[2], 2)
    iso = _Ev([120, 90, 60], [0.50, 0.30, 0.55], eig=(1.0, 0.85))
    assert committed_heading(iso, prev, ControlParams(iso_hold=0.8)) == (prev, -1)
    assert committed_heading(iso, prev, ControlParams())[1] == 2
    assert committed_heading(ev, None, ControlParams(commitment=0.2))[1] == 2
    with pytest.raises(ValueError, match="commitment"):
        ControlParams(commitment=-0.1)
    with pytest.raises(ValueError, match="iso_hold"):
        ControlParams(iso_hold=0.0)


def test_closed_loop_map_options():
    w = H.room()
    cfg = HW.WalkConfig()
    base = HW.closed_loop_points(cfg, w)
    np.testing.assert_array_equal(base, w.map_points)
    src = H.point_sources(w)
    left = np.isin(src, w.spec["meta"]["clusters"]["left"])
    moved = HW.closed_loop_points(replace(cfg, cluster_shift=0.5), w)
    np.testing.assert_allclose(moved[left, 0], base[left, 0] - 0.5)
    np.testing.assert_allclose(moved[~left, 0], base[~left, 0] + 0.5)
    gap = HW.closed_loop_points(replace(cfg, gap_points=10), w)[len(base):]
    assert len(gap) == 10 and np.all(gap[:, 1] == HW.far_wall_y(w))
    assert base[left, 0].max() <= gap[:, 0].min() and gap[:, 0].max() <= base[~left, 0].min()
    assert HW.target_of(cfg, w) == (4.0, 4.0)


def test_ptam_map_is_what_both_initial_views_see():
    w = H.room()
    pts = HW.ptam_map_points(w)
    assert 0 < len(pts) <= len(w.map_points)
    assert len(pts) > len(HW.left_cluster_points(w)) // 2
    x = pts[:, 0]
    assert x.min() < 3.0 < 5.0 < x.max()  # parts of both clusters


def test_run_config_shares_runs_that_cannot_differ():
    from repro.experiments.humanoid.items_walking import run_config

    c = HW.WalkConfig(task="circle", controller="centroid", target_wall_m=1.0,
                      eccentricity="penalise",
                      control=ControlParams(commitment=0.2, lam_theta=1.0))
    r = run_config(c)
    assert r.target_wall_m == HW.WalkConfig().target_wall_m and r.eccentricity == "reward"
    assert r.control.commitment == 0.0 and r.control.lam_theta == 1.0
    p = run_config(replace(c, task="reach", controller="persistent"))
    assert p.target_wall_m == 1.0 and p.control.commitment == 0.2


def _setting(kind, changes, c1, f7):
    shown = {k: str(v) for k, v in changes.items()}
    return {"kind": kind, "changes": changes, "shown": shown,
            "verdicts": {"H-C1": {"verdict": c1, "effective": True},
                         "H-F7": {"verdict": f7, "effective": True}}}


def test_sweep_summary_counts_settings_consistent_with_the_paper():
    rec = {"seconds": 1.0, "parts": [{"name": "H-C1", "n_seeds": 20}],
           "settings": [_setting("ours", {}, "partly", "partly"),
                        _setting("one", {"target_wall_m": 3.0}, "reproduced", "partly"),
                        _setting("one", {"eccentricity": "penalise"}, "reproduced",
                                 "reproduced")]}
    s = HS.sweep_summary(rec)
    assert s["c1_open_reproduced"] == 1 and s["c1_open_list"] == "target_wall_m 3.0"
    assert s["f7_open_reproduced"] == 0 and s["f7_open_list"] == "none"
    assert s["c1_penalise_verdict"] == "reproduced" and s["sweep_c1_seeds"] == 20
    assert s["sweep_n_settings"] == 3
