"""Eq. 2 on a tiny episode against a plain numpy re-implementation, and the E(s) bookkeeping."""

from __future__ import annotations

import numpy as np

from aerosurv_fdm.learn.psev import PsevRates, Tables, replay, update_episode
from aerosurv_fdm.learn.rbf import RbfGrid, cell_index, neighbours

# one input, centres 0.125 .. 0.875, sigma^2 = 0.25, eps 0.01: r_cut = 1.15 covers all four units
GRID = RbfGrid(inputs=1, centres=4, sigma=0.5, eps=0.01, n_actions=2)
STATES = np.array([[0.1, 0.6], [0.4, 0.9]])  # (t, searcher)
ACTIONS = np.array([[0, 1], [1, 1]])
REWARDS = np.array([1.0, -0.5])
RATES = PsevRates(eta=2.0, gamma=0.9)


def _reference_weights(e_before: dict[int, float]) -> np.ndarray:
    """Eq. 2 written out in float64 numpy, without the library's kernels: every decision (t, i) moves
    w[k, a_t] by eta * gamma^(tau-1-t) * (R_i - E(cell of s_t)) * exp(-|s_t - mu_k| / sigma^2), with
    mu_k = (k + 0.5) / 4, over the units within r_cut = sigma^2 ln(1/eps) (here all four)."""
    mu = (np.arange(4) + 0.5) / 4
    sigma2, r_cut = 0.5**2, 0.5**2 * np.log(1 / 0.01)
    w = np.zeros((4, 2))
    tau = len(STATES)
    for t in range(tau):
        for i in range(STATES.shape[1]):
            s = STATES[t, i]
            cell = min(int(s * 4), 3)
            delta = RATES.gamma ** (tau - 1 - t) * (REWARDS[i] - e_before.get(cell, 0.0))
            near = np.abs(s - mu) <= r_cut
            w[near, ACTIONS[t, i]] += RATES.eta * delta * np.exp(-np.abs(s - mu[near]) / sigma2)
    return w


def _run(tables: Tables, states: np.ndarray, actions: np.ndarray, rewards: np.ndarray) -> np.ndarray:
    tau, n = states.shape
    idx, phi = np.empty(64, np.int64), np.empty(64)
    starts, counts, cells = (np.zeros((tau, n), np.int64) for _ in range(3))
    used = 0
    for t in range(tau):
        for i in range(n):
            s = states[t, i : i + 1]
            scratch = GRID.scratch()
            counts[t, i] = neighbours(s, GRID.centres, GRID.r_cut, GRID.sigma, *scratch, idx, phi, used)
            starts[t, i], cells[t, i] = used, cell_index(s, GRID.centres)
            used += counts[t, i]
    steps = np.empty((tau, n))
    update_episode(tables.arrays(), tau, actions, cells, starts, counts,
                   idx, phi, rewards, RATES, steps)
    return steps


def test_update_matches_a_plain_numpy_reimplementation():
    tables = Tables.zeros(GRID)
    tables.e_sum[0], tables.e_cnt[0] = 0.6, 2
    steps = _run(tables, STATES, ACTIONS, REWARDS)
    reference = _reference_weights({0: 0.6 / 2})
    assert np.abs(reference).min() > 0.05  # every unit and action moved: the comparison covers them all
    np.testing.assert_allclose(tables.w, reference, atol=1e-6)
    assert tables.w.dtype == np.float32
    np.testing.assert_allclose(steps, 2.0 * np.array([[0.9 * 0.7, 0.9 * -0.5], [1.0, -0.5]]))
    # E afterwards: each visited cell gains its searcher's reward once
    np.testing.assert_allclose(tables.e_sum, [1.6, 1.0, -0.5, -0.5])
    np.testing.assert_array_equal(tables.e_cnt, [3, 1, 1, 1])


def test_a_cell_counts_once_per_searcher_episode_and_deltas_use_the_old_E():
    tables = Tables.zeros(GRID)
    states = np.array([[0.1, 0.1], [0.2, 0.15]])  # every state in cell 0
    steps = _run(tables, states, np.zeros((2, 2), np.int64), np.array([1.0, -1.0]))
    assert tables.e_cnt[0] == 2 and tables.e_sum[0] == 0.0  # once per searcher, not once per state
    np.testing.assert_allclose(steps, 2.0 * np.array([[0.9, -0.9], [1.0, -1.0]]))  # E was 0 throughout


def test_replaying_the_log_gives_the_same_float32_weights():
    tables = Tables.zeros(GRID)
    steps = _run(tables, STATES, ACTIONS, REWARDS)
    order = [(t, i) for t in (1, 0) for i in (0, 1)]
    log_s = np.array([[STATES[t, i]] for t, i in order])
    log_a = np.array([ACTIONS[t, i] for t, i in order], np.int16)
    log_step = np.array([steps[t, i] for t, i in order])
    again = Tables.zeros(GRID)
    replay(again.w, log_s, log_a, log_step, GRID.shape(), GRID.scratch(), np.empty(64, np.int64), np.empty(64))
    assert np.array_equal(again.w, tables.w)
