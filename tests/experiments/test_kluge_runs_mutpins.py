"""Kluge's guide and obstruction runs: the guide run's cycle count from a stand-in scene (a
real run is slow) and its default cap, and T-A1's detections, one per event on the blocker."""

from __future__ import annotations

from repro.experiments.kluge import trials as KT
from repro.experiments.kluge.scene import SceneConfig


class _Scene:
    """The guide's track is 3 from cycle ``start`` until ``lost`` (then 9), never if None."""

    start, lost = None, None

    def __init__(self, cfg, spec, seed, pose, guide_route=None):
        self.cycle, self.guide_track = 0, -1

    def step_cycle(self):
        k = self.cycle
        self.cycle += 1
        if self.start is not None and k >= self.start:
            self.guide_track = 9 if self.lost is not None and k >= self.lost else 3


def _fake(monkeypatch, start, lost):
    monkeypatch.setattr(KT, "parking_spec", lambda seed, n_people: {})
    monkeypatch.setattr(KT, "_guide_loss_cause", lambda sc, k: "swap")
    monkeypatch.setattr(KT, "Scene", type("S", (_Scene,), {"start": start, "lost": lost}))


def test_run_guide_counts_the_cycles_from_the_first_tracked_one_to_the_loss(monkeypatch):
    _fake(monkeypatch, 2, 5)
    r = KT.run_guide(SceneConfig(), 0, max_cycles=50)
    assert r["cause"] == "swap"
    assert r["cycles_tracked"] == 3  # tracked in cycles 2, 3 and 4; lost in cycle 5
    assert r["seconds"] == 3 / SceneConfig().scan_hz


def test_run_guide_stops_at_the_guide_configs_1500_cycles_by_default(monkeypatch):
    _fake(monkeypatch, None, None)
    r = KT.run_guide(SceneConfig(), 0)
    assert KT.GuideConfig().max_cycles == 1500
    assert (r["cause"], r["cycles_tracked"]) == ("not lost", 1500)


def test_t_a1_blocker_run_counts_one_detection_per_event_on_the_blocker():
    r = KT.run_obstruction("blocker", seed=0, n_cycles=60)
    on_blocker = [e for e in r["events"] if e["person"] == "blocker"]
    assert len(on_blocker) >= 2
    assert r["detections"] == len(on_blocker)
    assert r["false_alarms"] == len(r["events"]) - len(on_blocker)
