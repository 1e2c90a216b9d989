"""Robot motion noise models."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from repro.world import DiscreteOutcomeModel, OdometryNoise, Robot, wrap_angle


def test_discrete_outcome_frequencies_match_table():
    m = DiscreteOutcomeModel({0: 0.2, 1: 0.6, 2: 0.15, 3: 0.05})
    rng = np.random.default_rng(0)
    draws = np.array([m.sample(rng) for _ in range(20000)])
    freq = np.bincount(draws, minlength=4) / len(draws)
    assert np.allclose(freq, [0.2, 0.6, 0.15, 0.05], atol=0.01)


@pytest.mark.parametrize("probs", [{}, {0: 0.5, 1: 0.6}, {0: -0.1, 1: 1.1},
                                   {0: float("nan"), 1: 1.0}])
def test_discrete_outcome_rejects_bad_tables(probs):
    with pytest.raises(ValueError):
        DiscreteOutcomeModel(probs)


def test_noise_free_move_is_exact():
    r = Robot((0, 0, 0))
    r.move(1.0, np.pi / 2)
    assert np.allclose(r.pose, [0, 1, np.pi / 2])


def test_slip_drifts_to_the_right():
    r = Robot((0, 0, 0), OdometryNoise(slip=-0.2))
    for _ in range(10):
        r.move(0.1, 0.0)
    assert r.pose[1] < -0.05 and r.pose[2] == pytest.approx(-0.2)


def test_same_seed_same_trajectory():
    poses = []
    for _ in range(2):
        rng = np.random.default_rng(5)
        r = Robot((0, 0, 0), OdometryNoise(0.05, 0.05, -0.01))
        poses.append(np.array([r.move(0.2, 0.1, rng) for _ in range(50)]))
    assert np.array_equal(poses[0], poses[1])


def test_bad_pose_and_noise_rejected():
    with pytest.raises(ValueError, match="pose"):
        Robot((0, 0))
    with pytest.raises(ValueError, match="sigma_d"):
        OdometryNoise(sigma_d=-1)


@given(st.floats(-100, 100, allow_nan=False))
def test_wrap_angle_range(a):
    w = float(wrap_angle(a))
    assert -np.pi <= w < np.pi
    assert np.isclose(np.cos(w), np.cos(a)) and np.isclose(np.sin(w), np.sin(a))
