"""Experiments of Kluge 2002: tracking people in a station with a wheelchair's laser.

- :mod:`.worlds`: the station, the parking place and bare scenes;
- :mod:`.scene`: the wheelchair, its laser, trackers, guide following (one control cycle);
- :mod:`.trials`: the runs of T-C1, T-A2, T-F4, T-F3, T-A1 and the station at scale (T-C2);
- :mod:`.failures`: the scripted failure cases of section 6 (T-C3);
- :mod:`.analysis`: scoring of the runs against the ground truth;
- :mod:`.config`: :class:`KlugeConfig`, the one config of every item of notebook 04;
- :mod:`.runs`: the runs behind the items, computed once per process;
- :mod:`.items`: the item functions and the registry entries (``PAPER``, ``ITEMS``).

Everything is importable from this package (``from repro.experiments import kluge as K``).
"""

from repro.experiments.kluge.analysis import (
    config_dict,
    contact_events,
    following_stats,
    guide_on_track,
    paired_differences,
    pedestrian_coverage,
    person_tracks,
    tc1_summary,
)
from repro.experiments.kluge.config import KlugeConfig, scene_config
from repro.experiments.kluge.failures import failure_merge, failure_occlusion, failure_shift
from repro.experiments.kluge.scene import CycleLog, Scene, SceneConfig
from repro.experiments.kluge.trials import (
    COST_PARTS,
    GuideConfig,
    run_guide,
    run_obstruction,
    run_scale,
    run_station,
    scale_config,
    scale_summary,
    trial_following,
    trial_guide,
    trial_scale,
    trial_tc1,
)
from repro.experiments.kluge.worlds import (
    PARKING_ROUTE,
    ROOT,
    STATION,
    bare_spec,
    parking_spec,
    person_entry,
    station_spec,
)

__all__ = [
    "SceneConfig",
    "KlugeConfig",
    "scene_config",
    "GuideConfig",
    "run_guide",
    "Scene",
    "CycleLog",
    "ROOT",
    "STATION",
    "PARKING_ROUTE",
    "station_spec",
    "parking_spec",
    "bare_spec",
    "person_entry",
    "run_station",
    "trial_tc1",
    "trial_following",
    "trial_guide",
    "run_obstruction",
    "COST_PARTS",
    "scale_config",
    "run_scale",
    "scale_summary",
    "trial_scale",
    "failure_occlusion",
    "failure_shift",
    "failure_merge",
    "following_stats",
    "contact_events",
    "guide_on_track",
    "pedestrian_coverage",
    "person_tracks",
    "paired_differences",
    "tc1_summary",
    "config_dict",
    "default_config",
    "TRIALS",
    "TRIAL_CONFIGS",
]


def default_config() -> SceneConfig:
    return SceneConfig()


TRIALS = {"tc1": trial_tc1, "following": trial_following, "guide": trial_guide,  # command line
          "scale": trial_scale}
#: the station at 500 people (T-C2 at scale); the guide on the parking place (T-F3)
TRIAL_CONFIGS = {"scale": scale_config, "guide": GuideConfig}
