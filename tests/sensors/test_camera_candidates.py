"""The renderer's z-buffer over the candidate surfaces of each column
(``repro.sensors.camera._candidates``) against the z-buffer over every surface: the same
nearest covered surface (lowest index among equal depths) and the same depth in every pixel,
including infinite depths (missed surfaces), NaN bounds (a camera on a surface), equal depths
and surfaces that cover exactly the rows of a nearer one."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from repro.sensors.camera import _candidates


def _zbuffer(D, lo, hi, order, H):
    """(H, W) nearest covered surface among the columns' listed surfaces ``order`` and its
    depth, as Camera.render picks them."""
    rows = np.arange(H, dtype=float)[:, None, None]
    Dk = np.take_along_axis(D, order, axis=1)
    covered = ((rows >= np.take_along_axis(lo, order, axis=1)[None])
               & (rows <= np.take_along_axis(hi, order, axis=1)[None]))
    zb = np.where(covered, Dk[None], np.inf)
    k = np.argmin(zb, axis=2)
    d = np.take_along_axis(zb, k[..., None], axis=2)[..., 0]
    return order[np.arange(D.shape[0])[None, :], k], d


def _case(seed, W, M, H):
    rng = np.random.default_rng(seed)
    D = rng.choice([0.5, 1.0, 2.0, 3.0], (W, M)) * rng.choice([1.0, 1.0, 1.5], (W, M))
    D[rng.random((W, M)) < 0.3] = np.inf  # missed
    top = rng.integers(-2, H + 2, (W, M)).astype(float)
    bot = top + rng.integers(0, H, (W, M))
    lo, hi = top - 0.5, bot + 0.5
    same = rng.random((W, M)) < 0.2  # the bounds of surface 0 (nested or equal intervals)
    lo = np.where(same, lo[:, :1], lo)
    hi = np.where(same, hi[:, :1], hi)
    lo[rng.random((W, M)) < 0.05] = np.nan  # 0 / 0: a camera on the surface's edge
    return D, lo, hi


@settings(max_examples=300, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), W=st.integers(1, 6), M=st.integers(1, 9),
       H=st.integers(1, 12))
def test_candidates_give_the_zbuffer_of_every_surface(seed, W, M, H):
    D, lo, hi = _case(seed, W, M, H)
    every = np.broadcast_to(np.arange(M), (W, M))
    idx_all, d_all = _zbuffer(D, lo, hi, every, H)
    idx, d = _zbuffer(D, lo, hi, _candidates(D, lo, hi), H)
    assert d.tobytes() == d_all.tobytes()
    shown = np.isfinite(d_all)  # a pixel no surface covers shows a plane, whatever its index
    np.testing.assert_array_equal(idx[shown], idx_all[shown])


def test_a_surface_behind_the_nearest_within_its_rows_is_no_candidate():
    D = np.array([[2.0, 1.0, 3.0, 3.0, np.inf]])
    lo = np.array([[1.5, 0.5, 1.5, -0.5, 0.5]])
    hi = np.array([[4.5, 5.5, 5.5, 2.5, 2.5]])
    # 0 and 2 lie behind 1 and within its rows; 3 reaches a row above 1; 4 is missed
    np.testing.assert_array_equal(_candidates(D, lo, hi), [[1, 3]])


def test_no_surface_gives_no_candidate_column():
    assert _candidates(np.zeros((3, 0)), np.zeros((3, 0)), np.zeros((3, 0))).shape == (3, 0)
