"""Grid Markov localization at the numeric edges: a motion noise far below the cell moves the
mass to the nearest cells (log-space kernels) instead of resetting the belief silently; a
noise too small to represent, a grid with no cells and malformed beliefs, likelihoods,
displacements and positions are one line naming the argument."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from repro.estimation.grid_markov import GridMarkov, PositionGrid


def _grid(nx=7, ny=5, cell=0.5):
    return PositionGrid(np.arange(nx) * cell, np.arange(ny) * cell, np.ones((ny, nx), bool))


def _nearest_after(grid, iy, ix, u):
    """Slow reference for sigma -> 0: the free cell nearest to the moved centre."""
    target = np.array([grid.xs[ix] + u[0], grid.ys[iy] + u[1]])
    gx, gy = np.meshgrid(grid.xs, grid.ys)
    d = np.hypot(gx - target[0], gy - target[1])
    return np.unravel_index(np.argmin(d), d.shape)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.floats(-300, 1).map(lambda e: 10.0 ** e), st.integers(1, 3), st.integers(1, 5),
       st.floats(-0.6, 0.6), st.floats(-0.6, 0.6))
def test_any_motion_noise_gives_a_normalised_belief_or_one_line(sigma, iy, ix, dx, dy):
    grid = _grid()
    m = GridMarkov(grid, sigma, 0.0)
    b = np.zeros(grid.free.shape)
    b[iy, ix] = 1.0
    try:
        out = m.predict(b, [dx, dy])
    except ValueError as exc:
        assert "sigma0 or sigma_per_m" in str(exc) and "\n" not in str(exc)
        return
    assert np.all(np.isfinite(out)) and out.min() >= 0 and np.isclose(out.sum(), 1.0)
    assert m.resets == 0  # the mass stays on the grid: never a silent uniform reset
    if sigma < 1e-4:  # far below the 0.5 m cell: the mass goes to the nearest cell
        near = _nearest_after(grid, iy, ix, (dx, dy))
        dist = [np.hypot(grid.xs[ix] + dx - grid.xs[j], grid.ys[iy] + dy - grid.ys[i])
                for i, j in zip(*np.nonzero(out > 1e-9), strict=True)]
        assert out[near] > 0 and np.allclose(dist, min(dist))  # only equally near cells


def test_tiny_sigma_moves_a_point_belief_instead_of_resetting_it():
    grid = _grid()
    b = np.zeros(grid.free.shape)
    b[2, 1] = 1.0
    out = GridMarkov(grid, 1e-6, 0.0).predict(b, [0.62, -0.4])
    assert out[1, 2] == 1.0  # (x 0.5 + 0.62 -> 1.0, y 1.0 - 0.4 -> 0.5)


def test_all_mass_off_the_grid_restarts_uniform_and_is_counted():
    grid = _grid()
    m = GridMarkov(grid, 0.01, 0.0)
    b = np.zeros(grid.free.shape)
    b[2, 6] = 1.0  # the east edge, moved 10 m east
    out = m.predict(b, [10.0, 0.0])
    assert np.allclose(out, m.uniform()) and m.resets == 1


@pytest.mark.parametrize("make, match", [
    (lambda: PositionGrid([], [], np.zeros((0, 0), bool)), "a grid with no cells"),
    (lambda: PositionGrid([0.0], [], np.zeros((0, 1), bool)), "a grid with no cells"),
    (lambda: PositionGrid(np.zeros((2, 2)), [0.0], [[True]]), "1-D arrays"),
    (lambda: PositionGrid([0.0, 1.0], [0.0], [[False, False]]), "no free cell"),
    (lambda: PositionGrid([0.0, 1.0, 3.0], [0.0], [[True] * 3]), "evenly spaced"),
    (lambda: PositionGrid([1.0, 0.0], [0.0], [[True] * 2]), "increasing"),
    (lambda: PositionGrid([0.0, np.nan], [0.0], [[True] * 2]), "finite"),
    (lambda: PositionGrid([0.0, 1.0], [0.0], [[True]]), "free must have shape"),
    (lambda: PositionGrid("ab", [0.0], [[True]]), "arrays"),
    (lambda: GridMarkov(_grid(), 0.0), "sigma0 must be a finite number positive"),
    (lambda: GridMarkov(_grid(), np.nan), "sigma0"),
    (lambda: GridMarkov(_grid(), "a"), "sigma0"),
    (lambda: GridMarkov(_grid(), 0.1, -1.0), "sigma_per_m must be a finite number >= 0"),
    (lambda: GridMarkov(_grid(), 5e-324, 0.0).predict(GridMarkov(_grid()).uniform(),
                                                      [0.3, 0.0]), "sigma0 or sigma_per_m"),
    (lambda: GridMarkov(_grid()).sigma(3.0), "u must be a finite displacement"),
    (lambda: GridMarkov(_grid()).predict(GridMarkov(_grid()).uniform(), [np.inf, 0]), "u must"),
    (lambda: GridMarkov(_grid()).expected_sq_error(GridMarkov(_grid()).uniform(), 1.0),
     "x_true must be a finite position"),
    (lambda: GridMarkov(_grid()).mean(np.zeros((5, 7))), "belief has no mass"),
    (lambda: GridMarkov(_grid()).mean(np.full((5, 7), np.nan)), "finite probabilities"),
    (lambda: GridMarkov(_grid()).mean(-np.ones((5, 7))), "finite probabilities"),
    (lambda: GridMarkov(_grid()).mean(np.ones((2, 2))), "belief must have the grid's shape"),
    (lambda: GridMarkov(_grid()).update(GridMarkov(_grid()).uniform(),
                                        np.r_[np.inf, np.zeros(34)]), "contains \\+inf"),
    (lambda: GridMarkov(_grid()).update(GridMarkov(_grid()).uniform(),
                                        np.full(35, -np.inf)), "log_likelihood is -inf"),
    (lambda: GridMarkov(_grid()).update(GridMarkov(_grid()).uniform(),
                                        np.r_[np.nan, np.zeros(34)]), "contains NaN"),
    (lambda: GridMarkov(_grid()).update(GridMarkov(_grid()).uniform(), np.zeros(3)),
     "one value per free cell"),
])
def test_bad_grids_and_arguments_are_one_line(make, match, refuses):
    refuses(make, ValueError, match)
