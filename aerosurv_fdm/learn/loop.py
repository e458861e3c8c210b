"""The compiled training loop: environment, selection, and PSw/EV update for a chunk of episodes.

Why: per-episode updates on tiny arrays are dominated by Python call overhead, not arithmetic; with
the whole loop in one compiled call (the world's own kernels with a batch of one, so it trains on
whichever `detection.rule` and turn model the mission names) the time goes to the RBF sums. Every
random number arrives as an array drawn in Python, so a chunk's result depends only on its inputs
(deterministic, and resumable at any chunk boundary).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from aerosurv_fdm.learn.boltzmann import select
from aerosurv_fdm.learn.psev import update_episode
from aerosurv_fdm.learn.rbf import action_weights, cell_index, neighbours
from aerosurv_fdm.sentinel import observe_into
from aerosurv_fdm.world import physics, rules
from aerosurv_fdm.world.params import PhysicsParams


@nb.njit(cache=True)
def _grown(buf: np.ndarray, need: int) -> np.ndarray:
    out = np.empty(max(need, 2 * buf.shape[0]), buf.dtype)
    out[: buf.shape[0]] = buf
    return out


@nb.njit(cache=True)
def train_chunk(w: np.ndarray, e_sum: np.ndarray, e_cnt: np.ndarray,
                sxy: np.ndarray, sh: np.ndarray, uxy: np.ndarray, uh: np.ndarray, dest: np.ndarray, t: np.ndarray,
                outcome: np.ndarray,
                deltas: np.ndarray, params: PhysicsParams, scale: float, reward_r: float, diameter: float,
                temps: np.ndarray, uniforms: np.ndarray, k_inputs: int, centres: int, r_cut: float, sigma: float,
                box: int, eta: float, gamma: float,
                idx_a: np.ndarray, d2_a: np.ndarray, idx_b: np.ndarray, d2_b: np.ndarray, diffs: np.ndarray,
                log_s: np.ndarray, log_a: np.ndarray, log_step: np.ndarray,
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Run, and learn from, every episode of a chunk; world arrays (B, ...) advance in place.

    Every update (state, action, eta * delta) is appended to the log arrays, in update order; they grow
    as needed and are returned with the number of records: (log_s, log_a, log_step, count).

    uniforms (B, t_cap, n): one number per decision, t_cap at least `rules.step_limit`;
    temps (B,): Boltzmann temperature per episode. w, e_sum, e_cnt: the Tables arrays; world arrays as
    physics.step; idx_a..diffs as RbfGrid.scratch; log_s (L, k) float64, log_a (L,) int64, log_step (L,).
    """
    n = sxy.shape[1]
    t_cap = uniforms.shape[1]
    n_actions = w.shape[1]
    obs = np.empty((1, n, k_inputs))
    act = np.empty((1, n), np.int64)
    rew = np.empty((1, n))
    wv = np.empty(n_actions)
    pbuf = np.empty(n_actions)
    states = np.empty((t_cap, n, k_inputs))
    steps = np.empty((t_cap, n))
    actions = np.empty((t_cap, n), np.int64)
    cells = np.empty((t_cap, n), np.int64)
    starts = np.empty((t_cap, n), np.int64)
    counts = np.empty((t_cap, n), np.int64)
    idx = np.empty(max(4 * box, 1 << 16), np.int64)
    phi = np.empty(idx.shape[0])
    logged = 0
    for e in range(sxy.shape[0]):
        used = 0
        tau = 0
        while outcome[e] == physics.RUNNING:
            if tau == t_cap:
                raise ValueError("episode longer than the uniforms drawn for it")
            observe_into(sxy[e:e + 1], sh[e:e + 1], uxy[e:e + 1], uh[e:e + 1], scale, obs)
            for i in range(n):
                if used + box > idx.shape[0]:
                    idx = _grown(idx, used + box)
                    phi = _grown(phi, used + box)
                s = obs[0, i]
                states[tau, i] = s
                cnt = neighbours(s, centres, r_cut, sigma, idx_a, d2_a, idx_b, d2_b, diffs, idx, phi, used)
                action_weights(w, idx, phi, used, cnt, wv)
                a = select(wv, temps[e], uniforms[e, tau, i], pbuf)
                act[0, i] = a
                actions[tau, i] = a
                cells[tau, i] = cell_index(s, centres)
                starts[tau, i] = used
                counts[tau, i] = cnt
                used += cnt
            physics.step(sxy[e:e + 1], sh[e:e + 1], act, deltas, uxy[e:e + 1], uh[e:e + 1],
                         dest[e:e + 1], t[e:e + 1], outcome[e:e + 1], params)
            tau += 1
        rules.rewards(sxy[e:e + 1], uxy[e:e + 1], outcome[e:e + 1], reward_r, diameter, rew)
        update_episode(w, e_sum, e_cnt, tau, actions, cells, starts, counts, idx, phi, rew[0],
                       gamma, eta, steps)
        if logged + tau * n > log_a.shape[0]:
            need = logged + tau * n
            log_a = _grown(log_a, need)
            log_step = _grown(log_step, need)
            grown = np.empty((log_a.shape[0], k_inputs))
            grown[:logged] = log_s[:logged]
            log_s = grown
        for tt in range(tau - 1, -1, -1):
            for i in range(n):
                log_s[logged] = states[tt, i]
                log_a[logged] = actions[tt, i]
                log_step[logged] = steps[tt, i]
                logged += 1
    return log_s, log_a, log_step, logged
