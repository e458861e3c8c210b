"""Profit sharing with expected value (Eq. 2) on the RBF network, and the E(s) table.

Why: after an episode every searcher's every decision moves the taken action's output toward
gamma^(tau - t) (R - E(s_t)): w_k^{a_t} += eta * delta * phi_k(s_t) over the units near s_t. E(s) is
the mean reward of earlier searcher-episodes that visited the nearest-centre cell of s, counted once
per searcher-episode and updated only after the weight update, so all deltas of an episode see the
same E. One set of tables serves every searcher (one shared network).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from aerosurv_fdm.learn.rbf import RbfGrid


@dataclass
class Tables:
    """The learner's mutable state: weights, which rows were ever updated, and E as sum and count."""

    w: np.ndarray  # (K, N) float32 connection weights
    touched: np.ndarray  # (K,) bool: row updated at least once (what a checkpoint stores)
    e_sum: np.ndarray  # (K,) float32 sum of rewards per cell
    e_cnt: np.ndarray  # (K,) int32 searcher-episodes per cell

    @classmethod
    def zeros(cls, grid: RbfGrid) -> Tables:
        k = grid.units
        return cls(np.zeros((k, grid.n_actions), np.float32), np.zeros(k, np.bool_),
                   np.zeros(k, np.float32), np.zeros(k, np.int32))

    def reset_expected(self) -> None:
        """Forget E (a transfer-learning stage keeps W only)."""
        self.e_sum[:] = 0.0
        self.e_cnt[:] = 0


@nb.njit(cache=True)
def expected(e_sum, e_cnt, cell) -> float:
    """E(s) of a cell: mean reward so far, 0 for a cell never seen."""
    c = e_cnt[cell]
    return e_sum[cell] / c if c > 0 else 0.0


@nb.njit(cache=True)
def update_episode(w, touched, e_sum, e_cnt, tau, actions, cells, starts, counts, idx, phi, rewards,
                   gamma, eta) -> None:
    """Apply Eq. 2 for decisions t = 1..tau of every searcher (arrays (t, i), 0-based t), then E.

    The last action gets weight gamma^0 = 1. rewards[i] is searcher i's R of Eq. 1.
    """
    n = rewards.shape[0]
    g = 1.0
    for t in range(tau - 1, -1, -1):
        for i in range(n):
            step = eta * g * (rewards[i] - expected(e_sum, e_cnt, cells[t, i]))
            a = actions[t, i]
            for p in range(starts[t, i], starts[t, i] + counts[t, i]):
                k = idx[p]
                w[k, a] += step * phi[p]
                touched[k] = True
        g *= gamma
    for i in range(n):
        for t in range(tau):
            cell = cells[t, i]
            seen = False
            for q in range(t):
                if cells[q, i] == cell:
                    seen = True
                    break
            if not seen:
                e_sum[cell] += rewards[i]
                e_cnt[cell] += 1
