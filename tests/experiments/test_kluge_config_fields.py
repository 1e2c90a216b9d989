"""Every field of repro.experiments.kluge.SceneConfig reaches the output: changing it (one
at a time, on a small station run) changes the scene log or the CLEAR-MOT rows."""

import dataclasses
import json
from pathlib import Path

import pytest

from repro.experiments import kluge as K
from repro.tracking.velocity_obstacles import VOParams

BASE = K.SceneConfig(n_people=6, n_cycles=8, standing_every=2)


def _output(cfg: K.SceneConfig, seed: int = 0):
    sc = K.run_station(cfg, seed)
    extra = (sc.guide_events, sc.contacts)
    log = [(c.pose, c.cog, c.extent, sorted(c.ids.items()), c.guide_track, c.points, c.vel,
            c.gt_pos, c.gt_visible, c.vo and {k: v for k, v in c.vo.items()})
           for c in sc.log]
    return log, [sc.mot(m) for m in cfg.methods], extra


CHANGES = {
    "world": None,  # a copy of the station with a shorter guide route (fixture below)
    "n_people": 3,
    "standing_every": 1,
    "scan_hz": 5.0,
    "n_cycles": 5,
    "fov_deg": 120.0,
    "n_beams": 181,
    "max_range": 4.0,
    "sigma": 0.05,
    "split_dist": 0.1,
    "v_obj_max": 0.2,
    "gate_margin": 0.02,
    "methods": ("flow",),
    "hyp_max_extent": 0.3,
    "mot_max_dist": 0.05,
    "guide": False,
    "guide_speed": 1.2,
    "guide_offset": (0.6, 1.0),
    "randomize_people": False,
    "record_points": True,
    "vo": VOParams(v_max=0.3),
    "guide_indicate_radius": 0.01,
    "crowd_sees_robot": True,
    "keep_guide_in_view": False,
}
#: fields that act only after the guide's track is lost (re-acquisition) or when someone
#: touches the wheelchair (its radius): a longer run in a dense crowd in which the guide's
#: track is lost (test_fields_of_a_longer_run)
LONG = {"guide_reacquire": False, "reacquire_timeout": 0.0, "robot_radius": 1.5}
#: reacquire_radius acts only when, within reacquire_timeout of the loss, a track is born near
#: the lost guide's predicted position; no small trial found reaches that (in the long run the
#: loss comes at cycle 39 of 45 and no track is born near it), so it has no test here
UNTESTED = {"reacquire_radius"}


@pytest.fixture(scope="module")
def short_world(tmp_path_factory):
    """The station with the guide's route cut to two waypoints 1.6 m apart."""
    spec = json.loads(Path(K.STATION).read_text())
    spec["meta"]["guide_route"] = [[1.5, 0.5], [3.0, 0.0]]
    path = tmp_path_factory.mktemp("kluge") / "short_station.json"
    path.write_text(json.dumps(spec))
    return str(path)


@pytest.fixture(scope="module")
def base_output():
    return _output(BASE)


def test_every_field_is_listed():
    names = {f.name for f in dataclasses.fields(K.SceneConfig)}
    # guide_stops_at_end: see test_guide_stops_at_end below (needs a run to the route's end)
    assert names == set(CHANGES) | set(LONG) | UNTESTED | {"guide_stops_at_end"}


@pytest.mark.parametrize("field", sorted(CHANGES))
def test_changing_a_field_changes_the_output(field, base_output, short_world, same_output):
    value = short_world if field == "world" else CHANGES[field]
    cfg = dataclasses.replace(BASE, **{field: value})
    assert getattr(cfg, field) != getattr(BASE, field)
    assert not same_output(_output(cfg), base_output), field


def test_guide_stops_at_end(short_world, same_output):
    """The flag acts only once the guide reaches its last waypoint: on the short route."""
    fast = dataclasses.replace(BASE, world=short_world, n_people=1, n_cycles=15)
    a = _output(fast)
    b = _output(dataclasses.replace(fast, guide_stops_at_end=False))
    assert not same_output(a, b)


@pytest.fixture(scope="module")
def long_run():
    cfg = dataclasses.replace(K.SceneConfig(), n_people=20, standing_every=3, n_cycles=45)
    sc = K.run_station(cfg, 1)
    assert "lost" in [e["kind"] for e in sc.guide_events]  # the case these fields act in
    return cfg, _output(cfg, 1)


@pytest.mark.parametrize("field", sorted(LONG))
def test_fields_of_a_longer_run(field, long_run, same_output):
    cfg, base = long_run
    assert not same_output(_output(dataclasses.replace(cfg, **{field: LONG[field]}), 1), base), \
        field
