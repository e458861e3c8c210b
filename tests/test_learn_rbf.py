"""The truncated RBF sum against the dense one (Eq. 3-4), the cell index and the automatic eta."""

from __future__ import annotations

import numpy as np
import pytest

from aerosurv_fdm.learn.rbf import (
    GridError,
    RbfGrid,
    action_weights,
    auto_eta,
    cell_index,
    dense_phi,
    neighbours,
)


def _sparse(grid: RbfGrid, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    idx, phi = np.empty(grid.box, np.int64), np.empty(grid.box)
    n = neighbours(s, grid.centres, grid.r_cut, grid.sigma, *grid.scratch(), idx, phi, 0)
    return idx[:n], phi[:n]


@pytest.mark.parametrize("inputs, centres", [(3, 10), (4, 7), (2, 25)])
def test_sparse_enumerates_exactly_the_ball_and_matches_the_dense_sum(inputs, centres):
    grid = RbfGrid(inputs, centres, 0.142, 1e-5, 5)
    rng = np.random.default_rng(3)
    w = rng.normal(size=(grid.units, 5)).astype(np.float32)
    states = np.vstack([rng.random((40, inputs)), np.zeros(inputs), np.ones(inputs)])
    for s in states:
        idx, phi = _sparse(grid, s)
        dense = dense_phi(s, grid)
        inside = np.flatnonzero(dense >= grid.eps)
        assert np.array_equal(np.sort(idx), inside)
        np.testing.assert_allclose(phi, dense[idx], rtol=1e-12)
        out = np.empty(5)
        action_weights(w, idx, phi, 0, len(idx), out)
        full = dense @ w.astype(float)
        # what the cut-off drops is below eps per unit
        bound = grid.eps * np.abs(w[dense < grid.eps]).sum(axis=0)
        assert np.all(np.abs(out - full) <= bound + 1e-9)


def test_cell_index_is_the_nearest_centre_row_major():
    grid = RbfGrid(3, 10, 0.142, 1e-5, 5)
    s = np.array([0.04, 0.55, 1.0])
    assert cell_index(s, 10) == 0 * 100 + 5 * 10 + 9
    d2 = (dense_phi(s, grid))
    assert cell_index(s, 10) == int(np.argmax(d2))


def test_box_bounds_the_candidates_and_eta_is_positive():
    grid = RbfGrid(7, 10, 0.142, 1e-5, 5)
    assert grid.box == 6**7  # at most 5 centres per input lie within r_cut = 0.232; one spare
    assert abs(grid.r_cut - 0.142**2 * np.log(1e5)) < 1e-15
    small = RbfGrid(3, 10, 0.142, 1e-5, 5)
    eta = auto_eta(small)
    assert 1.0 < eta < 1e4
    assert auto_eta(small) == eta  # depends on the grid only


def test_a_grid_too_large_for_memory_is_refused_with_a_fix():
    grid = RbfGrid(9, 10, 0.142, 1e-5, 5)  # condition 2 with 4 searchers: 10^9 units, 28 GB
    with pytest.raises(GridError, match="centres_per_input"):
        grid.require_memory()
    RbfGrid(9, 6, 0.142, 1e-5, 5).require_memory()  # 6^9 = 1.0e7 units fits


def test_a_grid_too_coarse_for_the_kernel_is_refused():
    with pytest.raises(GridError, match="no unit within"):
        auto_eta(RbfGrid(11, 4, 0.142, 1e-5, 5))


@pytest.mark.parametrize("n_actions", [5, 3])
def test_action_weights_equal_the_plain_sum(n_actions):
    rng = np.random.default_rng(2)
    w = rng.normal(size=(500, n_actions)).astype(np.float32)
    idx, phi = rng.integers(0, 500, 300), rng.random(300)
    out = np.empty(n_actions)
    action_weights(w, idx, phi, 10, 250, out)
    expect = np.zeros(n_actions)
    for k, f in zip(idx[10:260], phi[10:260]):
        expect += w[k].astype(float) * f
    np.testing.assert_array_equal(out, expect)
