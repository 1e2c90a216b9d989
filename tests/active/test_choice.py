"""The choice rule (repro.active.choice): the lowest action index among those within
SELECT_RTOL of the minimum H(u), for every evaluation; entropy_fast is the compiled kernel."""

import numpy as np
import pytest

from repro.active.choice import SELECT_RTOL, entropy_fast, select_action, tied_actions
from repro.active.entropy import (
    EntropyModel,
    entropy_exact,
    entropy_fig1_literal,
    entropy_vectorised,
)
from repro.appearance.sensor_model import NearestNeighbourSensorModel


def _pan_case(seed, n_pos, n_ori, j, n_part, now):
    """Training poses on n_pos positions 0.75 m apart in a row x n_ori orientations over the
    full circle, random features, particles near the row, and the pans from pan ``now``."""
    rng = np.random.default_rng(seed)
    ori = np.linspace(-np.pi, np.pi, n_ori, endpoint=False)
    pos = np.array([(0.75 * i, 0.0) for i in range(n_pos)])
    poses = np.column_stack([np.repeat(pos, n_ori, 0), np.tile(ori, n_pos)])
    sen = NearestNeighbourSensorModel.fit(rng.normal(size=(len(poses), 3)), poses, j,
                                          pose_sigma=[0.375, 0.375, 0.3],
                                          periodic=[False, False, True])
    model = EntropyModel.build(sen, [0.75, 0.75, ori[1] - ori[0]])
    x = np.column_stack([rng.uniform(0, 0.75 * (n_pos - 1), n_part),
                         rng.uniform(-0.2, 0.2, n_part), rng.uniform(-np.pi, np.pi, n_part)])
    shifts = np.zeros((n_ori, 3))
    shifts[:, 2] = ori - ori[now]
    return model, x, rng.random(n_part), shifts


def test_lowest_index_within_the_tolerance_of_the_minimum():
    h = np.array([2.0, 1.0 + 0.5 * SELECT_RTOL, 1.0, 3.0])
    assert select_action(h) == 1 and tied_actions(h).tolist() == [1, 2]
    h = np.array([2.0, 1.0 + 2 * SELECT_RTOL, 1.0, 3.0])
    assert select_action(h) == 2  # outside the tolerance: the minimum
    big = np.array([-5e6 + 4e-3, -5e6])  # relative for |H| > 1: 5e6 x 1e-9 = 5e-3
    assert select_action(big) == 0
    assert select_action(np.array([-5e6 + 6e-3, -5e6])) == 1
    small = np.array([1e-10 + 5e-10, 1e-10])  # absolute 1e-9 for |H| < 1
    assert select_action(small) == 0
    assert select_action([3.0, 1.0, 1.0, 2.0]) == 1
    assert select_action([np.nan, 2.0, 1.5]) == 2
    assert select_action([np.nan, 1.5, 1.5]) == 1


@pytest.mark.parametrize("bad", [[], [np.nan, np.nan], [1.0, np.inf], [[1.0, 2.0]]])
def test_bad_entropies_raise(bad):
    with pytest.raises(ValueError, match="entropy"):
        select_action(np.array(bad, dtype=float))


def test_evaluations_that_tie_to_rounding_choose_the_same_action():
    """Actions with equal H in exact arithmetic (the best pan, and the same pan written 2 pi
    and -4 pi further, which wrap to the same camera orientation up to rounding): every
    evaluation finds the same tied set and chooses its lowest index."""
    model, x, w, pans = _pan_case(0, n_pos=2, n_ori=8, j=3, n_part=12, now=3)
    best = int(np.argmin(entropy_fig1_literal(model, x, w, pans)))
    twin = pans[best] + [0.0, 0.0, 2 * np.pi]
    shifts = np.vstack([pans[:best], twin, pans[best:], pans[best] - [0.0, 0.0, 4 * np.pi]])
    hs = [fn(model, x, w, shifts) for fn in (entropy_fig1_literal, entropy_vectorised,
                                             entropy_exact, entropy_fast)]
    for h in hs[1:]:
        np.testing.assert_allclose(h, hs[0], rtol=1e-12, atol=1e-12)
    for h in hs:
        assert tied_actions(h).tolist() == [best, best + 1, len(shifts) - 1]
        assert select_action(h) == best


def test_entropy_fast_is_the_compiled_kernel():
    model, x, w, shifts = _pan_case(3, n_pos=3, n_ori=6, j=4, n_part=9, now=0)
    np.testing.assert_array_equal(entropy_fast(model, x, w, shifts),
                                  entropy_exact(model, x, w, shifts))
