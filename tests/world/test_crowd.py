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


@pytest.mark.parametrize("n, seed", [(1, 0), (30, 2), (120, 3)])
def test_discs_the_crowd_sees_array_equals_reference_bit_for_bit(n, seed):
    """Other discs (a robot the pedestrians see): the array version sums their repulsion in
    the reference's order, so both give the same numbers."""
    rng = np.random.default_rng(seed)
    world = crowd_world(n, seed=seed, area_per_person=2.0)
    pos = np.array([p.body.position for p in world.people])
    discs = (pos[rng.integers(0, n, 3)] + rng.normal(0, 0.8, (3, 2)), np.array([0.35, 0.5, 0.2]))

    def with_discs(fn):
        return lambda people, segs, r, dt: fn(people, segs, r, dt, discs=discs)

    ref = _run(crowd_world(n, seed=seed, area_per_person=2.0),
               with_discs(crowd_velocities_reference), 20)
    vec = _run(crowd_world(n, seed=seed, area_per_person=2.0), with_discs(crowd_velocities), 20)
    plain = _run(crowd_world(n, seed=seed, area_per_person=2.0), crowd_velocities, 20)
    for (v0, x0, _), (v1, x1, _) in zip(ref, vec, strict=True):
        assert np.array_equal(v0, v1) and np.array_equal(x0, x1)
    assert not np.array_equal(vec[0][0], plain[0][0])  # the discs act


def test_discs_none_or_empty_change_nothing():
    w = crowd_world(20, seed=5)
    base = crowd_velocities(w.people, w.segments(), np.random.default_rng(1), w.dt)
    for discs in (None, (np.zeros((0, 2)), np.zeros(0))):
        for fn in (crowd_velocities, crowd_velocities_reference):
            got = fn(w.people, w.segments(), np.random.default_rng(1), w.dt, discs=discs)
            assert np.array_equal(got, base)
    with pytest.raises(ValueError, match="discs"):
        crowd_velocities(w.people, w.segments(), np.random.default_rng(1), w.dt,
                         discs=(np.zeros((2, 2)), np.zeros(3)))


@pytest.mark.parametrize("n, seed, area", [(2, 5, 1.0), (12, 6, 1.5), (32, 7, 4.0),
                                           (40, 8, 1.5)])
def test_all_pairs_and_tree_give_the_same_bits(n, seed, area, monkeypatch):
    # small crowds test every ordered pair, large ones ask a k-d tree: both paths must agree
    import repro.world.crowd as crowd

    monkeypatch.setattr(crowd, "ALL_PAIRS_UP_TO", 10**6)
    pairs = _run(crowd_world(n, seed=seed, area_per_person=area), crowd_velocities, 30)
    monkeypatch.setattr(crowd, "ALL_PAIRS_UP_TO", 0)
    tree = _run(crowd_world(n, seed=seed, area_per_person=area), crowd_velocities, 30)
    for (v0, x0, g0), (v1, x1, g1) in zip(pairs, tree, strict=True):
        assert v0.tobytes() == v1.tobytes() and x0.tobytes() == x1.tobytes() and g0 == g1


def test_wall_ends_are_the_walls_and_closed_doors_of_the_set_and_kept_on_it(worlds_dir):
    from repro.world.crowd import _wall_ends

    w = load_world(worlds_dir / "corridor.json", seed=0)
    seg = w.segments()
    a, b = _wall_ends(seg)
    walls = [i for i, k in enumerate(seg.kind) if k in ("wall", "door")]
    assert 0 < len(walls) < len(seg)  # posters and frames are left out
    np.testing.assert_array_equal(a, seg.a[walls])
    np.testing.assert_array_equal(b, seg.b[walls])
    assert _wall_ends(seg)[0] is a  # the second step reuses them
