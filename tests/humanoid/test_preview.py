import numpy as np

from repro.humanoid.cart_table import CartTable
from repro.humanoid.preview import preview_gains, riccati_iteration, track


def test_gains_match_iterated_riccati():
    m = CartTable(0.01, 0.26)
    g = preview_gains(m, 160)
    P = riccati_iteration(m)
    np.testing.assert_allclose(g.P, P, rtol=1e-6, atol=1e-10)
    assert np.isclose(g.Gp[0], -g.Gi)
    # preview gains decay: the far future matters little
    assert abs(g.Gp[-1]) < 1e-3 * abs(g.Gp[0])


def test_tracks_a_step_reference_with_bounded_error():
    m = CartTable(0.01, 0.26)
    g = preview_gains(m, 160)
    ref = np.concatenate([np.zeros(200), np.full(300, 0.05)])
    out = track(m, g, ref)
    err = np.abs(out["zmp"] - ref)
    assert err.max() < 0.025  # less than half the step, even at the jump
    assert err[-50:].max() < 1e-4  # settles on the new value
    assert abs(out["x"][-1, 0] - 0.05) < 1e-3  # the CoM ends over the ZMP
