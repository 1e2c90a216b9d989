"""The training-set geometry of the entropy model (repro.active.model.EntropyModel): which
snapping path a training set takes (uniform product grid, product grid, general) and that
every path finds the training pose nearest in the scaled, wrapped distance of Fig. 1."""

import numpy as np
import pytest


def _model(pos, ori, per=(False, False, True), scale=(0.5, 0.5, 0.3)):
    from repro.active.model import EntropyModel
    from repro.appearance.sensor_model import NearestNeighbourSensorModel

    pos = np.asarray(pos, float)
    poses = np.column_stack([np.repeat(pos, len(ori), 0), np.tile(ori, len(pos))])
    sen = NearestNeighbourSensorModel.fit(np.random.default_rng(0).normal(size=(len(poses), 2)),
                                          poses, 2, 0.3, periodic=per)
    return EntropyModel.build(sen, scale)


def test_grid_detection_states():
    """Which snapping the model uses: O(1) rounding on a uniform product grid, a search per
    factor on a product grid, a full search otherwise (all give the same minimiser)."""
    ori = np.deg2rad([-60.0, 0.0, 60.0])
    pos = [(x, y) for y in (0.0, 0.5) for x in (0.0, 0.5, 1.0)]
    m = _model(pos, ori)
    assert m.is_grid
    axes, lookup, centre = m._uniform
    assert axes[0] == (0.0, 0.5, 3) and axes[1] == (0.0, 0.5, 2)
    assert axes[2][0] == ori[0] and axes[2][2] == 3
    assert axes[2][1] == pytest.approx(np.deg2rad(60.0), rel=1e-12)
    np.testing.assert_array_equal(lookup, [[0, 3], [1, 4], [2, 5]])
    assert centre == pytest.approx(0.0, abs=1e-15)
    np.testing.assert_array_equal(m.grid_positions, pos)
    np.testing.assert_array_equal(m.grid_orientations, ori)
    # one position, one orientation per axis value: axes of length 1 have step 1
    one = _model([(2.0, 3.0)], ori)
    assert one._uniform[0][:2] == [(2.0, 1.0, 1), (3.0, 1.0, 1)]
    # uneven positions: a product grid without O(1) rounding
    uneven = _model([(x, y) for y in (0.0, 0.5) for x in (0.0, 0.5, 1.7)], ori)
    assert uneven.is_grid and uneven._uniform is None
    # a missing corner: still a product grid of positions x orientations, not a rectangle
    holes = _model(pos[:-1], ori)
    assert holes.is_grid and holes._uniform is None
    # uneven orientations
    assert _model(pos, np.deg2rad([-60.0, 0.0, 50.0]))._uniform is None
    # a full circle of orientations is uniform, more than a full circle cannot be
    full = _model(pos, np.linspace(-np.pi, np.pi, 6, endpoint=False))
    assert full._uniform is not None
    # not a grid: angles not periodic, or a periodic position, or 2-D poses
    assert not _model(pos, ori, per=(False, False, False)).is_grid
    assert not _model(pos, ori, per=(True, False, True)).is_grid
    assert not _model(pos, ori, per=(False, True, True)).is_grid
    shuffled = _model(pos, ori)
    x = shuffled.sensor.poses
    shuffled.sensor.poses = x[np.r_[1, 0, 2:len(x)]]
    shuffled.grid_positions = shuffled.grid_orientations = shuffled._uniform = None
    shuffled._detect_grid()
    assert not shuffled.is_grid


@pytest.mark.parametrize("case", ["uniform", "grid", "general"])
def test_snap_is_the_scaled_wrapped_nearest_training_pose(case):
    ori = np.deg2rad([-120.0, -40.0, 40.0, 120.0])
    xs = (0.0, 0.5, 1.0) if case != "grid" else (0.0, 0.5, 1.7)
    pos = [(x, y) for y in (0.0, 0.7) for x in xs]
    m = _model(pos, ori, scale=(0.5, 0.7, 1.2))
    if case == "general":
        m.grid_positions = m.grid_orientations = m._uniform = None
    assert m.is_grid == (case != "general") and (m._uniform is not None) == (case == "uniform")
    rng = np.random.default_rng(3)
    q = np.column_stack([rng.uniform(-1, 3, 300), rng.uniform(-1, 2, 300),
                         rng.uniform(-4, 4, 300)])
    q[:4, 2] = [np.pi, -np.pi, 2.9, -2.9]  # behind the camera: the gap between the ends
    d = q[:, None, :] - m.sensor.poses[None]
    d[..., 2] = (d[..., 2] + np.pi) % (2 * np.pi) - np.pi
    expect = np.argmin(((d / m.snap_scale) ** 2).sum(-1), axis=1)
    np.testing.assert_array_equal(m.snap(q), expect)
    assert m.snap(q.reshape(3, 100, 3)).shape == (3, 100)
