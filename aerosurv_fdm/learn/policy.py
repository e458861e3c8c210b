"""The trained policy: a checkpoint's RBF network behind the same `act(states, uniforms)` as the baselines.

Why: evaluation, JSBSim flights and MAVLink guidance take any Policy; a trained network must plug in
there unchanged, with Boltzmann selection as in training or greedy (argmax) for evaluation.
"""

from __future__ import annotations

from pathlib import Path

import numba as nb
import numpy as np

from aerosurv_fdm.learn import checkpoint
from aerosurv_fdm.learn.boltzmann import select
from aerosurv_fdm.learn.rbf import RbfGrid, RbfShape, Scratch, action_weights, neighbours
from aerosurv_fdm.mission import Mission


@nb.njit(cache=True)
def _act(w: np.ndarray, states: np.ndarray, uniforms: np.ndarray, temperature: float, grid: RbfShape,
         scratch: Scratch, idx: np.ndarray, phi: np.ndarray, out: np.ndarray) -> None:
    # states float64 (M, k), uniforms (M,), out int64 (M,); idx, phi as `neighbours`
    idx_a, d2_a, idx_b, d2_b, diffs = scratch
    wv = np.empty(w.shape[1])
    pbuf = np.empty(w.shape[1])
    for m in range(states.shape[0]):
        cnt = neighbours(states[m], grid.centres, grid.r_cut, grid.sigma, idx_a, d2_a, idx_b, d2_b, diffs, idx, phi,
                         0)
        action_weights(w, idx, phi, 0, cnt, wv)
        out[m] = select(wv, temperature, uniforms[m], pbuf)


class RbfPolicy:
    """Selects from W(s) = sum_k w_k phi_k(s); temperature <= 0 (or greedy) picks the argmax."""

    def __init__(self, grid: RbfGrid, w: np.ndarray, temperature: float, greedy: bool = False) -> None:
        self.grid, self.w = grid, w
        self.temperature = 0.0 if greedy else temperature
        self._buffers()

    def _buffers(self) -> None:
        self._scratch = self.grid.scratch()
        self._idx, self._phi = np.empty(self.grid.box, np.int64), np.empty(self.grid.box)

    def __getstate__(self) -> dict:
        """Pickled (to Ray workers) without its scratch buffers: the receiver may get every array as a
        read-only view of shared memory, fine for the weights, not for buffers it writes into."""
        return {"grid": self.grid, "w": self.w, "temperature": self.temperature}

    def __setstate__(self, state: dict) -> None:
        self.grid, self.w, self.temperature = state["grid"], state["w"], state["temperature"]
        self._buffers()

    def weights(self, states: np.ndarray) -> np.ndarray:
        """W_a(s) for states (..., k): (..., N), for inspection and tests."""
        flat = np.ascontiguousarray(states, dtype=float).reshape(-1, self.grid.inputs)
        out = np.empty((len(flat), self.grid.n_actions))
        for m, s in enumerate(flat):
            cnt = neighbours(s, self.grid.centres, self.grid.r_cut, self.grid.sigma, *self._scratch,
                             self._idx, self._phi, 0)
            action_weights(self.w, self._idx, self._phi, 0, cnt, out[m])
        return out.reshape(*states.shape[:-1], self.grid.n_actions)

    def act(self, states: np.ndarray, uniforms: np.ndarray) -> np.ndarray:
        """Actions (B, n) for states (B, n, k); Boltzmann draws by inverse CDF from `uniforms` (B, n)."""
        flat = np.ascontiguousarray(states, dtype=float).reshape(-1, self.grid.inputs)
        u = np.ascontiguousarray(uniforms, dtype=float).reshape(-1)
        out = np.empty(len(flat), np.int64)
        _act(self.w, flat, u, self.temperature, self.grid.shape(), self._scratch, self._idx, self._phi, out)
        return out.reshape(states.shape[:2])


def final_temperature(mission: Mission) -> float:
    """The temperature training ended at (the schedule's final value, or the constant one)."""
    lr = mission.learner
    return lr.temperature if lr.schedule == "constant" else lr.temperature_final


def load_policy(path: Path, mission: Mission, greedy: bool = False, strict: bool = True) -> RbfPolicy:
    """The policy of a run folder or checkpoint file, for `mission` (strict: the mission it was trained on).

    Raises CheckpointError for a missing, corrupt or mismatched checkpoint.
    """
    grid = RbfGrid.from_mission(mission)
    tables, _ = checkpoint.load(Path(path), grid, mission if strict else None)
    return RbfPolicy(grid, tables.w, final_temperature(mission), greedy=greedy)
