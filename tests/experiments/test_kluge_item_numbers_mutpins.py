"""The numbers T-A1 and T-A2 report, from fake run tables (the runs are slow; what is pinned
here is how an item turns its runs into numbers): the names the rules read and integer counts
(a count written as 3.0 is another value in the results file)."""

from __future__ import annotations

import pandas as pd

from repro.experiments.kluge import items as KI
from repro.experiments.kluge.config import KlugeConfig


def test_t_a1_counts_the_blocker_runs_that_gave_up(monkeypatch):
    tab = pd.DataFrame({"scenario": ["blocker", "blocker", "blocker", "passers"],
                        "detections": [2, 0, 1, 0], "gave_up": [True, False, True, False],
                        "false_alarms": [0, 0, 1, 2], "people_in_area": [0, 0, 0, 3]})
    monkeypatch.setattr(KI, "obstruction_runs", lambda cfg, n: {"blocker": [1, 2, 3],
                                                                "passers": [4]})
    monkeypatch.setattr(KI, "obstruction_table", lambda runs: tab)
    out = KI.t_a1(KlugeConfig(), 3)
    assert {k: out[k] for k in ("n_runs_blocker", "n_runs_passers", "blocker_runs_detected",
                                "blocker_runs_gave_up", "false_alarms_total",
                                "passers_in_area_total")} == {
        "n_runs_blocker": 3, "n_runs_passers": 1, "blocker_runs_detected": 2,
        "blocker_runs_gave_up": 2, "false_alarms_total": 3, "passers_in_area_total": 3}
    assert out["per_run"]["blocker_gave_up"] == [1.0, 0.0, 1.0]


def test_t_a2_lists_the_contacts_per_run_as_whole_numbers(monkeypatch):
    cols = {k: [1.0, 0.0] for k in KI.A2_PER_RUN}
    cols.update(contact_events=[3.0, 0.0], followed=[True, True], min_clearance_m=[0.1, 0.4],
                n_cycles=[30, 30], rav_empty_cycles=[2, 0])
    monkeypatch.setattr(KI, "following_runs", lambda cfg, n: pd.DataFrame(cols))
    out = KI.t_a2(KlugeConfig(a2_blind_too=False), 2)
    assert out["contacts_per_run"] == [3, 0]
    assert all(type(c) is int for c in out["contacts_per_run"])
    assert out["runs_with_contact"] == 1 and out["contact_events_total"] == 3


def test_person_tracks_counts_tracks_of_at_least_min_len_cycles_and_person_size():
    import types

    import numpy as np

    from repro.experiments.kluge.analysis import person_tracks

    class Track(list):
        def __init__(self, n, extent):
            super().__init__(range(n))
            self.extent = np.full(n, extent)

    tracks = {1: Track(3, 0.5), 2: Track(2, 0.5), 3: Track(5, 2.0), 4: Track(4, 1.2)}
    sc = types.SimpleNamespace(trackers={"flow": types.SimpleNamespace(tracks=tracks)})
    assert person_tracks(sc) == 2  # 1 (exactly min_len) and 4 (exactly max_extent)
    assert person_tracks(sc, min_len=4) == 1


def test_t_f4_setup_reports_where_the_wheelchair_ended_against_the_papers_30_m10(monkeypatch):
    import types

    import numpy as np

    log = [types.SimpleNamespace(pose=np.array([0.0, 0.0, 0.0])),
           types.SimpleNamespace(pose=np.array([27.0, -6.0, 1.0]))]
    monkeypatch.setattr(KI, "station_run", lambda cfg: types.SimpleNamespace(log=log))
    assert KI.t_f4_setup(KlugeConfig(), 1) == {"cycles": 2, "end_x": 27.0, "end_y": -6.0,
                                               "end_dist_to_30_m10": 5.0}
