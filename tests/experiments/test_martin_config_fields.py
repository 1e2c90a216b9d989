"""Every field of repro.experiments.martin.MartinConfig reaches the output: changing it (one
at a time) changes a short localization trial, or the state-change trial for the fields only
that trial reads (sweep_hz, debounce, c1_x_end)."""

import dataclasses

import numpy as np
import pytest

from repro.experiments import martin as M
from repro.experiments.martin.sensor import estimate_sensor_model

SEED = 4


@pytest.fixture(scope="module")
def base():
    model, _ = estimate_sensor_model(M.MartinConfig(), n_per_state=1, seed=3)
    return dataclasses.replace(M.MartinConfig(), sensor_tables=tuple(model.tables), n_steps=3)


def _other_tables(cfg):
    """The same sensor model with its first table flattened to uniform (lights uninformative)."""
    t = [np.asarray(x, float) for x in cfg.sensor_tables]
    t[0] = np.full_like(t[0], 1.0 / t[0].shape[0])
    return tuple(t)


CHANGES = {
    "turn_probs": (0.0, 1.0, 0.0, 0.0),
    "forward_probs": (0.0, 1.0, 0.0, 0.0),
    "sim_turn_probs": (0.0, 0.0, 1.0, 0.0),
    "sim_forward_probs": (0.0, 0.0, 1.0, 0.0),
    "speed": 0.5,
    "sigma_d": 0.3,
    "sigma_theta": 0.3,
    "slip": -0.3,
    "eye_height": 0.6,
    "ahead_cam": (60, 45, 60.0),
    "side_cam": (8, 6, 20.0),
    "side_zone_deg": 40.0,
    "ir_range": 0.6,
    "centring_gain": 0.0,
    "obstacle_dist": 1.4,
    "corridor_width": 1.0,
    "n_people": 12,
    "p_door_open": 0.9,
    "door_close_rate": 2.0,
    "stop_into_node": 0.05,
    "max_lights": 1,
    "max_doors": 0,
    "n_steps": 2,
    "initial": "known",
    "delta": 0.009,
    "use_sensations": (False, True, True),
    "variants": (("alt", "known", (True, False, True)),),
    "sensor_tables": _other_tables,
}
#: read only by the state-change trial (trial_state_changes)
STATE_CHANGE = {"sweep_hz": 0.5, "debounce": 1, "c1_x_end": 11.0, "speed": 0.5,
                "stop_rule": "chance"}
#: on_zero acts only when an observation is impossible in every state with belief mass
#: (the smoothed model of the notebook never is); it is checked with unsmoothed tables below
NOT_HERE = {"on_zero", "world"}
#: settings under which a field acts at all, applied to both runs being compared: delta is
#: the known start's spread (eq 2-3); the first turn and the first side landmark come later
CONTEXT = {"delta": {"initial": "known"}, "turn_probs": {"n_steps": 10},
           "sim_turn_probs": {"n_steps": 10},
           "side_cam": {"n_steps": 10}}


def test_every_field_is_covered():
    names = {f.name for f in dataclasses.fields(M.MartinConfig)}
    assert names == set(CHANGES) | set(STATE_CHANGE) | NOT_HERE


def _loc(cfg):
    return M.trial_localization(cfg, SEED)


@pytest.fixture(scope="module")
def base_rows(base):
    return _loc(base)


@pytest.mark.parametrize("field", sorted(CHANGES))
def test_changing_a_field_changes_the_localization_trial(field, base, base_rows):
    value = CHANGES[field]
    value = value(base) if callable(value) else value
    ctx = CONTEXT.get(field, {})
    ref = _loc(dataclasses.replace(base, **ctx)) if ctx else base_rows
    cfg = dataclasses.replace(base, **ctx, **{field: value})
    assert _loc(cfg) != ref, field


@pytest.fixture(scope="module")
def base_changes():
    cfg = dataclasses.replace(M.MartinConfig(), c1_x_end=9.0)
    return cfg, M.trial_state_changes(cfg, 7)


@pytest.mark.parametrize("field", sorted(STATE_CHANGE))
def test_changing_a_field_changes_the_state_change_trial(field, base_changes):
    cfg, rows = base_changes
    new = dataclasses.replace(cfg, **{field: STATE_CHANGE[field]})
    assert M.trial_state_changes(new, 7) != rows, field


def test_on_zero_changes_the_output_when_the_likelihood_vanishes(base):
    """Tables with exact zeros (an observed value impossible in every state): 'keep' ignores
    the observation, 'uniform' restarts from eq 1."""
    t = [np.asarray(x, float).copy() for x in base.sensor_tables]
    t[0][:] = 0.0
    t[0][0] = 1.0  # only "no light" is possible: any seen light has zero likelihood
    cfg = dataclasses.replace(base, sensor_tables=tuple(t), n_steps=4)
    keep = M.trial_localization(dataclasses.replace(cfg, on_zero="keep"), SEED)
    assert any(r["degenerate"] for r in keep), "the walk must see a light"
    uni = M.trial_localization(dataclasses.replace(cfg, on_zero="uniform"), SEED)
    assert keep != uni


def test_world_is_read_from_the_config(tmp_path, base):
    """A copy of the office with every other ceiling light removed gives other sensations."""
    import json
    from pathlib import Path

    spec = json.loads(Path(base.world).read_text())
    assert len(spec["lights"]) > 2, "the office has lights"
    spec["lights"] = spec["lights"][::2]
    path = tmp_path / "office.json"
    path.write_text(json.dumps(spec))
    other = dataclasses.replace(base, world=str(path))
    try:
        rows = _loc(other)
    except (ValueError, KeyError) as e:  # the map is derived from the world: must still load
        pytest.fail(f"a changed office world does not load: {e}")
    assert rows != _loc(base)
