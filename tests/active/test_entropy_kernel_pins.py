"""The compiled kernel's logarithm and argument checks (repro.active.entropy_kernel)."""

import math

import numpy as np
import pytest

from repro.active.entropy_kernel import fast_log


@pytest.mark.parametrize("bad", [np.inf, np.nan, 0.0, -1.0, 1e-310])
def test_fast_log_refuses_what_it_cannot_take(bad):
    with pytest.raises(ValueError, match=r"^fast_log needs finite numbers >= the smallest "
                                         r"normal double$"):
        fast_log(np.array([1.0, bad]))


def test_fast_log_of_integers_and_extremes():
    """Integer input is converted; the extremes of the normal range are exact to 1 ulp."""
    got = fast_log(np.array([1, 2, 10]))
    np.testing.assert_allclose(got, [0.0, math.log(2), math.log(10)], rtol=2e-16, atol=0)
    tiny, big = 2.2250738585072014e-308, np.finfo(float).max
    np.testing.assert_allclose(fast_log(np.array([tiny, big])), [math.log(tiny), math.log(big)],
                               rtol=2e-16)


def _grid_case(rng, nx, no, n_part):
    """Training poses on (nx x 2 positions, 0.6 m x 0.7 m apart) x (no pans), and particles."""
    pos = np.array([(0.6 * a, 0.7 * b) for b in range(2) for a in range(nx)])
    ori = np.deg2rad(np.linspace(-150, 150, no))
    poses = np.column_stack([np.repeat(pos, no, 0), np.tile(ori, len(pos))])
    x = np.column_stack([rng.uniform(0, 0.6 * (nx - 1), n_part), rng.uniform(0, 0.7, n_part),
                         rng.uniform(-np.pi, np.pi, n_part)])
    return ori, poses, x, rng.random(n_part) + 0.1


def test_kernel_tables_follow_a_replaced_sensor_model():
    """The neighbour tables are cached on the model for its sensor; a model given another
    sensor (other neighbours, same training poses) must not reuse them."""
    from repro.active.entropy import EntropyModel, entropy_fig1_literal
    from repro.active.entropy_kernel import evaluate
    from repro.appearance.sensor_model import NearestNeighbourSensorModel

    rng = np.random.default_rng(4)
    ori, poses, x, w = _grid_case(rng, 3, 5, 8)
    feats = rng.normal(size=(len(poses), 3))
    kw = dict(pose_sigma=[0.35, 0.4, 0.3], periodic=[False, False, True])
    sen2 = NearestNeighbourSensorModel.fit(feats, poses, 2, **kw)
    sen5 = NearestNeighbourSensorModel.fit(feats[::-1].copy(), poses, 5, **kw)
    model = EntropyModel.build(sen2, [0.6, 0.7, ori[1] - ori[0]])
    shifts = np.zeros((5, 3))
    shifts[:, 2] = ori - ori[1]
    h2 = evaluate(model, x, w, shifts)
    np.testing.assert_allclose(h2, entropy_fig1_literal(model, x, w, shifts), rtol=1e-9)
    model.sensor = sen5
    other = EntropyModel.build(sen5, [0.6, 0.7, ori[1] - ori[0]])
    np.testing.assert_allclose(evaluate(model, x, w, shifts),
                               entropy_fig1_literal(other, x, w, shifts), rtol=1e-9)


def test_kernel_shift_tables_are_cached_per_shift_set_and_bounded():
    from repro.active.entropy import EntropyModel, entropy_fig1_literal
    from repro.active.entropy_kernel import _shift_keys, evaluate
    from repro.appearance.sensor_model import NearestNeighbourSensorModel

    rng = np.random.default_rng(9)
    ori, poses, x, w = _grid_case(rng, 2, 4, 6)
    sen = NearestNeighbourSensorModel.fit(rng.normal(size=(len(poses), 3)), poses, 3,
                                          pose_sigma=[0.35, 0.4, 0.3],
                                          periodic=[False, False, True])
    model = EntropyModel.build(sen, [0.6, 0.7, ori[1] - ori[0]])
    a = np.zeros((4, 3))
    a[:, 2] = ori - ori[0]
    b = a.copy()
    b[:, :2] = [[0.0, 0.0], [0.3, 0.0], [0.0, 0.2], [0.3, 0.2]]  # another set of actions
    for shifts in (a, b, a):
        np.testing.assert_allclose(evaluate(model, x, w, shifts),
                                   entropy_fig1_literal(model, x, w, shifts), rtol=1e-9)
    plans = model._kernel_cache[2]
    for k in range(70):
        s = a.copy()
        s[0, 2] += 1e-3 * (k + 1)
        _shift_keys(model, s)
        assert 1 <= len(plans) <= 64
