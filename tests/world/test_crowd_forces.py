"""The compiled repulsion loops (:mod:`repro.world.crowd_forces`): numpy's semantics of the
two elementwise helpers (NaN and signed zeros), and the whole step against the reference
loop on hand-made scenes with the edge cases of the wall term (people on a wall, at its
ends, zero-length walls, exactly at the cut-offs)."""

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from repro.benchmarks.crowd import crowd_world
from repro.world.build import SegmentSet
from repro.world.crowd import WALL_CUTOFF, crowd_velocities, crowd_velocities_reference
from repro.world.crowd_forces import _clip01, _maximum

SPECIAL = [0.0, -0.0, 1.0, -1.0, 0.5, 1e-12, 1e-13, 2.0, np.inf, -np.inf, np.nan, 5e-324]


@settings(max_examples=200, deadline=None)
@given(x=st.one_of(st.sampled_from(SPECIAL), st.floats(allow_nan=True, allow_infinity=True)))
def test_helpers_have_numpys_bits(x):
    for lo in (1e-9, 1e-12):
        assert np.float64(_maximum(x, lo)).tobytes() == np.maximum(x, lo).tobytes()
    assert np.float64(_clip01(x)).tobytes() == np.clip(np.float64(x), 0, 1).tobytes()


def _segments(a, b):
    a, b = np.asarray(a, float).reshape(-1, 2), np.asarray(b, float).reshape(-1, 2)
    n = len(a)
    return SegmentSet(a=a, b=b, color=np.zeros((n, 3), np.uint8), height=np.ones(n),
                      bottom=np.zeros(n), texture=["plain"] * n, kind=["wall"] * n,
                      name=[f"w{i}" for i in range(n)])


@settings(max_examples=150, deadline=None)
@example(seed=24, n=24, where="on_wall")  # a person reaching a goal on the way
@given(seed=st.integers(0, 2**32 - 1), n=st.integers(1, 70),
       where=st.sampled_from(["on_wall", "at_end", "cutoff", "random"]))
def test_edge_cases_of_the_wall_term_match_the_reference(seed, n, where):
    rng = np.random.default_rng(seed)
    w = crowd_world(n, seed=seed % 1000, area_per_person=1.5)
    a = rng.uniform(0, 6, (5, 2))
    b = a + rng.uniform(-2, 2, (5, 2))
    b[0] = a[0]  # a zero-length wall
    b[1] = a[1] + np.array([0.0, -0.0])  # and one with a signed zero
    pos = rng.uniform(0, 6, (n, 2))
    k = rng.integers(0, 5, n)
    lam = rng.choice([0.0, 1.0, 0.5, rng.uniform()], n)
    if where == "on_wall":
        pos = a[k] + lam[:, None] * (b[k] - a[k])
    elif where == "at_end":
        pos = np.where(rng.integers(0, 2, (n, 1)) == 1, a[k], b[k])
    elif where == "cutoff":  # exactly WALL_CUTOFF from a wall start, along an axis
        pos = a[k] + np.array([WALL_CUTOFF, 0.0])
    for p, xy in zip(w.people, pos, strict=True):
        p.body.position = tuple(xy)
    segs = _segments(a, b)
    goals = [p.goal_index for p in w.people]
    ref = crowd_velocities_reference(w.people, segs, np.random.default_rng(1), w.dt)
    for p, g in zip(w.people, goals, strict=True):  # both forms start from the same goals
        p.goal_index = g
    fast = crowd_velocities(w.people, segs, np.random.default_rng(1), w.dt,
                            positions=np.array([p.body.position for p in w.people]))
    assert fast.tobytes() == ref.tobytes()
