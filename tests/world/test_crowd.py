"""Crowd steering: the array version against the reference loop, bit for bit."""

import numpy as np
import pytest

from repro.benchmarks.crowd import crowd_world
from repro.world import load_world
from repro.world.crowd import crowd_velocities, crowd_velocities_reference


def _run(world, fn, steps):
    """Step ``world`` with steering ``fn``; positions, velocities and goal indices per step."""
    out = []
    segs = world.segments()
    for _ in range(steps):
        vel = fn(world.people, segs, world.rng, world.dt)
        for p, v in zip(world.people, vel, strict=True):
            p.body.velocity = (float(v[0]), float(v[1]))
        world.space.step(world.dt)
        out.append((vel.copy(), np.array([p.body.position for p in world.people]),
                    [p.goal_index for p in world.people]))
    return out


@pytest.mark.parametrize("n, seed, area", [(1, 0, 4.0), (2, 1, 1.0), (30, 2, 4.0),
                                           (120, 3, 1.5), (200, 4, 4.0)])
def test_array_steering_equals_reference_bit_for_bit(n, seed, area):
    # dense crowds (1.5 m^2 per person) put many pairs near the cut-off and in contact
    ref = _run(crowd_world(n, seed=seed, area_per_person=area), crowd_velocities_reference, 40)
    vec = _run(crowd_world(n, seed=seed, area_per_person=area), crowd_velocities, 40)
    for (v0, x0, g0), (v1, x1, g1) in zip(ref, vec, strict=True):
        assert np.array_equal(v0, v1)
        assert np.array_equal(x0, x1)
        assert g0 == g1
    assert any(g != 0 for g in ref[-1][2]) or n < 30  # goals were reached on the way


@pytest.mark.parametrize("name", ["station", "kluge_station", "corridor"])
def test_world_files_unchanged_bit_for_bit(worlds_dir, name):
    # the notebooks' scenes, stepped by World.step (the array version) against the reference
    w = load_world(worlds_dir / f"{name}.json", seed=3)
    ref = load_world(worlds_dir / f"{name}.json", seed=3)
    out = _run(ref, crowd_velocities_reference, 80)
    assert w.people
    w.step(80)
    assert np.array_equal(np.array([p.body.position for p in w.people]).reshape(-1, 2),
                          out[-1][1].reshape(-1, 2))


def test_standing_override_and_pairs_at_the_cutoff():
    w = crowd_world(4, seed=0)
    a, b, c, d = w.people
    a.body.position, b.body.position = (5.0, 5.0), (7.0, 5.0)  # exactly 2 m: no repulsion
    c.standing = True
    d.override = np.array([0.3, -0.1])
    v_ref = crowd_velocities_reference(w.people, w.segments(), np.random.default_rng(1), w.dt)
    v_vec = crowd_velocities(w.people, w.segments(), np.random.default_rng(1), w.dt)
    assert np.array_equal(v_ref, v_vec)
    assert np.array_equal(v_vec[2], [0.0, 0.0]) and np.array_equal(v_vec[3], [0.3, -0.1])


def test_crowd_world_rejects_bad_sizes():
    with pytest.raises(ValueError, match="n_people"):
        crowd_world(0)
    with pytest.raises(ValueError, match="area_per_person"):
        crowd_world(5, area_per_person=0.0)
