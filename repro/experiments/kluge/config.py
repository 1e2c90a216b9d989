"""The configuration of notebook 04's items (Kluge 2002): one config for every item.

:class:`KlugeConfig` holds the scene parameters shared by the station and parking-place runs
(``scene``, a :class:`~repro.experiments.kluge.scene.SceneConfig`) and, flat, the settings of
each item (run lengths, root seeds, the parking place's crowd, the obstruction parameters).
Every item function of :mod:`repro.experiments.kluge.items` takes it, so the robustness study
can vary one choice (``scene.split_dist``) for all items at once and ``repro item ID --set
guide_max_cycles=60`` reaches the item's own fields.  The defaults are the notebook's.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from repro.experiments.kluge.scene import SceneConfig
from repro.tracking.obstruction import ObstructionParams

__all__ = ["KlugeConfig", "scene_config", "TC1_METHODS"]

#: the trackers scored by T-C1 on the same scans: the flow, the paper's sequential greedy
#: predecessor and a globally greedy rule (where the flow's advantage comes from)
TC1_METHODS = ("flow", "greedy", "greedy_global")


@dataclass(frozen=True)
class KlugeConfig:
    """Settings of every item of notebook 04 (paper values where the paper gives them)."""

    #: the scene shared by the runs: sensor, extraction, local search, crowd (40 pedestrians
    #: in the station, our choice), controller
    scene: SceneConfig = field(default_factory=lambda: SceneConfig(n_people=40))
    # T-M1: random small cases against brute force
    m1_case_seed: int = 4
    m1_gate: float = 1.0  # m
    m1_max_objects: int = 5  # objects per scan in a case: 1..5
    # T-C1: the same scans tracked by each method
    tc1_methods: tuple = TC1_METHODS
    tc1_rates: tuple = (1.0, 3.0, 15.0)  # scan rates (Hz) swept; the claim is judged at 3 Hz
    tc1_seconds: float = 30.0  # one trial at 3 Hz and at 1 Hz
    tc1_seconds_15hz: float = 20.0
    tc1_root_seed_3hz: int = 1
    tc1_root_seed_1hz: int = 3
    tc1_root_seed_15hz: int = 2
    tc1_method_under_test: str = "flow"  # scored against greedy ("greedy": the control)
    # T-C2: growth of the association's cost and the station at scale
    c2_sizes: tuple = (10, 20, 50, 100, 200, 500, 1000)
    c2_scan_objects: int = 20  # objects of the synthetic scan timed as one cycle
    scale_people: tuple = (40, 500)
    scale_cycles: int = 90
    scale_seed: int = 0
    # T-F4 and T-A2: the station scene of Fig. 4
    station_cycles: int = 247
    f4_seed: int = 0
    f4_method: str = "flow"  # the tracker whose tracks are scored ("greedy": the control)
    a2_root_seed: int = 5
    a2_crowd_sees_robot: bool = True  # T-A2's pedestrians see the wheelchair (False: blind)
    a2_blind_too: bool = True  # T-A2 also records the same runs with a blind crowd (blind_*)
    # T-F3: the guide on the parking place, each run until the guide's track is lost
    parking_people: int = 6
    guide_max_cycles: int = 10000  # a safety cap, ten times the paper's run (censored runs
    #                                count their cycles as exposure)
    f3_root_seed: int = 0
    # T-A1: obstruction scenarios
    a1_cycles: int = 150
    obstruction: ObstructionParams = field(default_factory=ObstructionParams)


def scene_config(cfg: KlugeConfig, **changes) -> SceneConfig:
    """``cfg.scene`` with ``changes`` (the run's own fields: cycles, methods, crowd)."""
    return replace(cfg.scene, **changes)
