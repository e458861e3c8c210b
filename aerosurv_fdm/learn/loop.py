"""The compiled training loop: environment, selection, and PSw/EV update for a chunk of episodes.

Why: per-episode updates on tiny arrays are dominated by Python call overhead, not arithmetic; with
the whole loop in one compiled call (the world's own kernels with a batch of one, so it trains on
whichever `detection.rule` and turn model the mission names) the time goes to the RBF sums. Every
random number arrives as an array drawn in Python, so a chunk's result depends only on its inputs
(deterministic, and resumable at any chunk boundary). The kernel takes its inputs as named records
(typing.NamedTuple, which numba compiles like tuples): the tables, the world's arrays, the scene's
constants, the draws, the grid, the PSw/EV rates, the scratch and the log buffers.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numba as nb
import numpy as np

from aerosurv_fdm.learn.boltzmann import select
from aerosurv_fdm.learn.psev import PsevRates, TableArrays, update_episode
from aerosurv_fdm.learn.rbf import RbfShape, Scratch, action_weights, cell_index, neighbours
from aerosurv_fdm.radar import Radar, new_track
from aerosurv_fdm.sentinel import observe_sensed_into
from aerosurv_fdm.world import physics, rules
from aerosurv_fdm.world.params import EpisodeConditions, PhysicsParams


class WorldArrays(NamedTuple):
    """A batch of B episodes' state, as `physics.step` takes it; advanced in place."""

    sxy: np.ndarray  # (B, n, 2) searcher positions
    sh: np.ndarray  # (B, n) searcher headings
    uxy: np.ndarray  # (B, 2) UFV position
    uh: np.ndarray  # (B,) UFV heading
    dest: np.ndarray  # (B, 2) UFV destination
    t: np.ndarray  # (B,) decision steps taken
    outcome: np.ndarray  # (B,) physics.RUNNING until the episode ends
    cond: EpisodeConditions  # the episodes' wind, seeds and alive flags (the world's `conditions`)

    @classmethod
    def of(cls, truth: Any, cond: EpisodeConditions) -> WorldArrays:
        """The arrays of a world's `Truth` and conditions (shared, not copied)."""
        return cls(truth.searcher_xy, truth.searcher_heading, truth.ufv_xy, truth.ufv_heading, truth.dest_xy,
                   truth.t, truth.outcome, cond)


class Scene(NamedTuple):
    """The constants of the world the chunk trains in."""

    deltas: np.ndarray  # heading changes of the actions
    params: PhysicsParams  # the world's physics (world.params), passed to `physics.step` as they come
    distance_scale: float  # the sentinel's distance scale, km
    reward_r: float  # r of Eq. 1
    diameter: float  # the area's diameter, km (Eq. 1's D)
    radar: Radar  # the sentinel's radar (`radar.radar_of` of the mission's sensing)


class Draws(NamedTuple):
    """Every random number a chunk uses, drawn in Python before it runs."""

    temps: np.ndarray  # (B,) Boltzmann temperature per episode
    uniforms: np.ndarray  # (B, t_cap, n) one number per decision, t_cap at least `physics.step_limit`


class UpdateLogBuffers(NamedTuple):
    """Where the chunk appends its updates (state, action, eta * delta); grown as needed and returned."""

    s: np.ndarray  # (L, k) float64
    a: np.ndarray  # (L,) int64
    step: np.ndarray  # (L,) float64

@nb.njit(cache=True)
def _grown(buf: np.ndarray, need: int) -> np.ndarray:
    out = np.empty(max(need, 2 * buf.shape[0]), buf.dtype)
    out[: buf.shape[0]] = buf
    return out


@nb.njit(cache=True)
def train_chunk(tables: TableArrays, world: WorldArrays, scene: Scene, draws: Draws, grid: RbfShape,
                rates: PsevRates, scratch: Scratch, log: UpdateLogBuffers
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Run, and learn from, every episode of a chunk; the world's arrays advance in place.

    Every update (state, action, eta * delta) is appended to the log arrays, in update order; they grow
    as needed and are returned with the number of records: (log_s, log_a, log_step, count).
    """
    w = tables.w
    sxy, sh, uxy, uh, dest, t, outcome, cond = world
    alive, index, seed = cond.alive, cond.index, cond.seed
    temps, uniforms = draws.temps, draws.uniforms
    k_inputs, centres, r_cut, sigma, box = grid.inputs, grid.centres, grid.r_cut, grid.sigma, grid.box
    idx_a, d2_a, idx_b, d2_b, diffs = scratch
    log_s, log_a, log_step = log.s, log.a, log.step
    n = sxy.shape[1]
    t_cap = uniforms.shape[1]
    n_actions = w.shape[1]
    obs = np.empty((1, n, k_inputs))
    track = new_track(1, scene.radar.latency)  # one episode at a time: row 0 starts again at each t == 0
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
            observe_sensed_into(scene.radar, track, seed, index[e:e + 1], t[e:e + 1], sxy[e:e + 1], sh[e:e + 1],
                                alive[e:e + 1], uxy[e:e + 1], uh[e:e + 1], outcome[e:e + 1], False,
                                scene.distance_scale, obs)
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
            one = EpisodeConditions(cond.seed, cond.index[e:e + 1], cond.wind[e:e + 1], cond.alive[e:e + 1],
                                    cond.course[e:e + 1], cond.ufv_command[e:e + 1])
            physics.step(sxy[e:e + 1], sh[e:e + 1], act, scene.deltas, uxy[e:e + 1], uh[e:e + 1],
                         dest[e:e + 1], t[e:e + 1], outcome[e:e + 1], scene.params, one)
            tau += 1
        rules.rewards(sxy[e:e + 1], uxy[e:e + 1], outcome[e:e + 1], scene.reward_r, scene.diameter, rew)
        update_episode(tables, tau, actions, cells, starts, counts, idx, phi, rew[0], rates, steps)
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
