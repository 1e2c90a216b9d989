"""``_ray_segments`` with one origin against the same rays given one origin per ray, bit for
bit: the fast form forms a - o once per segment when the rays share one origin ((1, N, 2),
broadcast over the rays), the other once per (ray, segment) pair. Both must give the same
bits, so that every sensor reading, and every number downstream, is unchanged."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.sensors.raycast import _ray_segments


def _case(seed, n_rays, n_segments, placement):
    rng = np.random.default_rng(seed)
    o_rows = rng.uniform(-5, 5, (1, 2))
    a = rng.uniform(-np.pi, np.pi, n_rays)
    d = np.column_stack([np.cos(a), np.sin(a)])
    p = rng.uniform(-6, 6, (n_segments, 2))
    q = rng.uniform(-6, 6, (n_segments, 2))
    if n_segments and placement == "on":  # the origin on the first segment
        q[0] = o_rows[0] + (o_rows[0] - p[0]) * 0.5
    elif n_segments and placement == "end":  # the origin at the first segment's end
        p[0] = o_rows[0]
    elif n_segments and placement == "aimed":  # the first ray aimed at the first segment's end
        q[0] = o_rows[0] + 3.0 * d[0]
    return d, p, q, o_rows


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_rays=st.integers(1, 40), n_segments=st.integers(0, 8),
       placement=st.sampled_from(["random", "on", "end", "aimed"]))
def test_one_origin_gives_the_bits_of_one_origin_per_ray(seed, n_rays, n_segments, placement):
    d, a, b, o_rows = _case(seed, n_rays, n_segments, placement)
    o = np.broadcast_to(o_rows, d.shape)
    fast = _ray_segments(o, d, a, b, o_rows)
    each = _ray_segments(o, d, a, b, np.ascontiguousarray(o))
    for x, y in zip(fast, each, strict=True):
        assert x.shape == y.shape == (n_rays, n_segments)
        assert x.tobytes() == y.tobytes()


def test_the_per_ray_form_sees_each_rays_own_origin():
    # two rays from two origins towards one wall x = 1: distances 1 and 3 (the rays' own)
    o = np.array([[0.0, 0.0], [-2.0, 0.0]])
    d = np.array([[1.0, 0.0], [1.0, 0.0]])
    t, s, _, _ = _ray_segments(o, d, np.array([[1.0, -1.0]]), np.array([[1.0, 1.0]]), o)
    np.testing.assert_array_equal(t[:, 0], [1.0, 3.0])
    np.testing.assert_array_equal(s[:, 0], [1.0, 1.0])
