"""``_ray_circles`` against the broadcast form it replaced, bit for bit.

The reference below forms o - c for every (ray, circle) pair and the arc position for every
pair, as the first version did; the fast form forms o - c once per circle when the rays share
one origin and the arc position for the hits only (none with ``need_s=False``). Both must give
the same bits, so that every sensor reading, and every number downstream, is unchanged.
"""

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

from repro.sensors.raycast import EPS, _ray_circles


def _reference(o, d, c, r, o_rows):
    with np.errstate(invalid="ignore", over="ignore"):
        oc = o[:, None, :] - c[None, :, :]
        bq = np.einsum("rkj,rj->rk", oc, d)
        cq = np.einsum("rkj,rkj->rk", oc, oc) - r[None, :] ** 2
        disc = bq * bq - cq
        sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
    t0, t1 = -bq - sq, -bq + sq
    t = np.where(t0 > 0, t0, np.where(t1 > 0, t1, np.nan))
    t = np.where(np.isfinite(t), t, np.inf)
    hit = o[:, None, :] + np.where(np.isfinite(t), t, 0.0)[..., None] * d[:, None, :]
    ang = np.arctan2(hit[..., 1] - c[None, :, 1], hit[..., 0] - c[None, :, 0])
    s = np.where(np.isfinite(t), (ang + np.pi) * r[None, :], 0.0)
    oc_rows = o_rows[:, None, :] - c[None, :, :]
    on = np.abs(np.hypot(oc_rows[..., 0], oc_rows[..., 1]) - r[None, :]) <= EPS
    if on.any():
        ang_o = np.arctan2(oc_rows[..., 1], oc_rows[..., 0])
        t = np.where(on, 0.0, t)
        s = np.where(on, (ang_o + np.pi) * r[None, :], s)
    return t, s


def _case(seed, n_rays, n_circles, one_origin, placement):
    rng = np.random.default_rng(seed)
    if one_origin:
        o = np.broadcast_to(rng.uniform(-5, 5, 2), (n_rays, 2))
        o_rows = o[:1]
    else:
        o = rng.uniform(-5, 5, (n_rays, 2))
        o_rows = o
    a = rng.uniform(-np.pi, np.pi, n_rays)
    d = np.column_stack([np.cos(a), np.sin(a)])
    c = rng.uniform(-6, 6, (n_circles, 2))
    r = rng.uniform(0.05, 3.0, n_circles)
    if n_circles and placement == "on":  # the (first) origin on the first circle
        c[0] = o_rows[0] + r[0] * np.array([np.cos(0.7), np.sin(0.7)])
    elif n_circles and placement == "inside":
        c[0] = o_rows[0] + 0.1 * r[0]
    elif n_circles and placement == "tangent":  # the first ray grazes the first circle
        c[0] = o[0] + 2.0 * d[0] + r[0] * np.array([-d[0, 1], d[0, 0]])
    return o, d, c, r, o_rows


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), n_rays=st.integers(1, 40), n_circles=st.integers(0, 6),
       one_origin=st.booleans(), placement=st.sampled_from(["free", "on", "inside", "tangent"]))
@example(seed=0, n_rays=361, n_circles=45, one_origin=True, placement="free")  # a laser scan
@example(seed=1, n_rays=1, n_circles=3, one_origin=False, placement="on")
def test_fast_form_gives_the_reference_bits(seed, n_rays, n_circles, one_origin, placement):
    o, d, c, r, o_rows = _case(seed, n_rays, n_circles, one_origin, placement)
    t_ref, s_ref = _reference(o, d, c, r, o_rows)
    t, s = _ray_circles(o, d, c, r, o_rows)
    t_only, s_zero = _ray_circles(o, d, c, r, o_rows, need_s=False)
    assert t.shape == t_ref.shape == s.shape == (n_rays, n_circles)
    assert t.tobytes() == t_ref.tobytes() and s.tobytes() == s_ref.tobytes()
    assert t_only.tobytes() == t_ref.tobytes()
    assert not s_zero.any()


def test_a_ray_from_the_surface_reads_zero_and_one_from_inside_meets_the_far_side():
    o = np.zeros((2, 2))
    d = np.array([[1.0, 0.0], [-1.0, 0.0]])
    t, s = _ray_circles(o, d, np.array([[1.0, 0.0], [0.2, 0.0]]), np.array([1.0, 0.5]), o[:1])
    assert t[:, 0].tolist() == [0.0, 0.0]  # the origin lies on circle 0
    assert t[:, 1].tolist() == [0.5 + 0.2, 0.5 - 0.2]  # inside circle 1: where the ray leaves
    assert s[0, 1] == (0.0 + np.pi) * 0.5 and s[1, 1] == (np.pi + np.pi) * 0.5
