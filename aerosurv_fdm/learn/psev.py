"""Profit sharing with expected value (Eq. 2) on the RBF network, and the E(s) table.

Why: after an episode every searcher's every decision moves the taken action's output toward
gamma^(tau - t) (R - E(s_t)): w_k^{a_t} += eta * delta * phi_k(s_t) over the units near s_t. E(s) is
the mean reward of earlier searcher-episodes that visited the nearest-centre cell of s, counted once
per searcher-episode and updated only after the weight update, so all deltas of an episode see the
same E. One set of tables serves every searcher (one shared network).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import NamedTuple

import numba as nb
import numpy as np

from aerosurv_fdm.learn.prefetch import AHEAD, prefetch_row
from aerosurv_fdm.learn.rbf import RbfGrid, RbfShape, Scratch, cells_of, neighbours


class PsevRates(NamedTuple):
    """The two constants of Eq. 2, by name (a compiled kernel's record, never two loose floats)."""

    eta: float  # learning rate: w += eta * delta * phi
    gamma: float  # discount per decision back from the episode's end


class TableArrays(NamedTuple):
    """The arrays of `Tables` a compiled kernel updates in place."""

    w: np.ndarray  # (K, N) float32
    e_sum: np.ndarray  # (K,) float32
    e_cnt: np.ndarray  # (K,) int32


@dataclass
class UpdateLog:
    """Every update since zero weights, as (state, action, eta * delta): a compact exact record of W.

    Why: in 7 inputs an episode updates thousands of rows, so after 20 000 episodes most of the 10^7
    rows are non-zero and storing them costs ~150 MB, while the updates that made them are ~30 MB.
    """

    inputs: int
    parts: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = field(default_factory=list)
    nbytes: int = 0
    # per checkpoint path: how many parts its segment files hold, and their entries (checkpoint.py)
    saved: dict[str, tuple[int, list[dict]]] = field(default_factory=dict)

    def append(self, s: np.ndarray, a: np.ndarray, step: np.ndarray) -> None:
        self.parts.append((s.copy(), a.astype(np.int16), step.copy()))
        self.nbytes += s.nbytes + 2 * len(a) + step.nbytes

    def arrays(self, first: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Parts first.. concatenated: states (M, k), actions (M,), steps (M,)."""
        parts = self.parts[first:]
        if not parts:
            return np.empty((0, self.inputs)), np.empty(0, np.int16), np.empty(0)
        return tuple(np.concatenate([p[j] for p in parts]) for j in range(3))


@dataclass
class Tables:
    """The learner's mutable state: weights, E as sum and count, and the update log."""

    w: np.ndarray  # (K, N) float32 connection weights
    e_sum: np.ndarray  # (K,) float32 sum of rewards per cell
    e_cnt: np.ndarray  # (K,) int32 searcher-episodes per cell
    log: UpdateLog | None  # None once it is no smaller than the dense rows
    centres: int
    # sorted cells with e_cnt > 0, kept as chunks run so a checkpoint need not scan the K cells
    e_cells: np.ndarray = field(default_factory=lambda: np.empty(0, np.int64))

    @classmethod
    def zeros(cls, grid: RbfGrid) -> Tables:
        grid.require_memory()
        k = grid.units
        return cls(np.zeros((k, grid.n_actions), np.float32), np.zeros(k, np.float32), np.zeros(k, np.int32),
                   UpdateLog(grid.inputs), grid.centres)

    def arrays(self) -> TableArrays:
        return TableArrays(self.w, self.e_sum, self.e_cnt)

    def record(self, s: np.ndarray, a: np.ndarray, step: np.ndarray) -> None:
        """Note a chunk's updates: the cells whose E changed, and the log while smaller than the table."""
        self.e_cells = np.union1d(self.e_cells, cells_of(s, self.centres))
        if self.log is None:
            return
        self.log.append(s, a, step)
        if self.log.nbytes > self.w.nbytes:
            self.log = None  # the log only grows; the non-zero rows are now the smaller record

    def reset_expected(self) -> None:
        """Forget E (a transfer-learning stage keeps W only)."""
        self.e_sum[:] = 0.0
        self.e_cnt[:] = 0
        self.e_cells = np.empty(0, np.int64)


@nb.njit(cache=True)
def expected(e_sum: np.ndarray, e_cnt: np.ndarray, cell: int) -> float:
    """E(s) of a cell: mean reward so far, 0 for a cell never seen."""
    c = e_cnt[cell]
    return e_sum[cell] / c if c > 0 else 0.0


@nb.njit(cache=True)
def apply_step(w: np.ndarray, idx: np.ndarray, phi: np.ndarray, start: int, count: int, action: int,
               step: float) -> None:
    """w_k^a += step * phi_k over one state's listed units (step = eta * delta)."""
    end = start + count
    for p in range(start, end):
        if p + AHEAD < end:
            prefetch_row(w, idx[p + AHEAD])
        k = idx[p]
        w[k, action] += step * phi[p]


@nb.njit(cache=True)
def update_episode(tables: TableArrays, tau: int, actions: np.ndarray, cells: np.ndarray, starts: np.ndarray,
                   counts: np.ndarray, idx: np.ndarray, phi: np.ndarray, rewards: np.ndarray, rates: PsevRates,
                   steps: np.ndarray) -> None:
    """Apply Eq. 2 for decisions t = 1..tau of every searcher (arrays (t, i), 0-based t), then E.

    The last action gets weight gamma^0 = 1; rewards[i] is searcher i's R of Eq. 1. The update order
    (t from tau down, then i) is fixed, and each eta * delta is written to steps[t, i], so the update
    log replays to the same float32 weights bit for bit.
    """
    w, e_sum, e_cnt = tables.w, tables.e_sum, tables.e_cnt
    eta, gamma = rates.eta, rates.gamma
    n = rewards.shape[0]
    g = 1.0
    for t in range(tau - 1, -1, -1):
        for i in range(n):
            step = eta * g * (rewards[i] - expected(e_sum, e_cnt, cells[t, i]))
            steps[t, i] = step
            apply_step(w, idx, phi, starts[t, i], counts[t, i], actions[t, i], step)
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


@nb.njit(cache=True)
def replay(w: np.ndarray, log_s: np.ndarray, log_a: np.ndarray, log_step: np.ndarray, grid: RbfShape,
           scratch: Scratch, idx: np.ndarray, phi: np.ndarray) -> None:
    """Re-apply an update log to weights (zero at the log's start): the same float32 result bit for bit.

    log_s (M, k), log_a (M,), log_step (M,) as UpdateLog.arrays; idx, phi (at least grid.box) as `neighbours`.
    """
    idx_a, d2_a, idx_b, d2_b, diffs = scratch
    for m in range(log_s.shape[0]):
        cnt = neighbours(log_s[m], grid.centres, grid.r_cut, grid.sigma, idx_a, d2_a, idx_b, d2_b, diffs, idx, phi, 0)
        apply_step(w, idx, phi, 0, cnt, log_a[m], log_step[m])
