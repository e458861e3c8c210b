"""Boltzmann action selection (Eq. 5), greedy selection, and the temperature schedule.

Why: W grows without bound under profit sharing, so exp(W / T) overflows unless the largest weight is
subtracted first; the draw uses one uniform number per decision, supplied by the caller, so a run is
reproducible from its seed and resumable mid-way.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from aerosurv_fdm.mission import LearnerConfig


@nb.njit(cache=True)
def probabilities(weights: np.ndarray, temperature: float, out: np.ndarray) -> None:
    """p_a = exp((W_a - max W) / T) / sum_b exp((W_b - max W) / T), written into `out`."""
    top = weights.max()
    total = 0.0
    for a in range(weights.shape[0]):
        out[a] = math.exp((weights[a] - top) / temperature)
        total += out[a]
    for a in range(weights.shape[0]):
        out[a] /= total


@nb.njit(cache=True)
def greedy(weights: np.ndarray) -> int:
    """Index of the largest weight (the lowest index on ties)."""
    return int(np.argmax(weights))


@nb.njit(cache=True)
def select(weights: np.ndarray, temperature: float, u: float, scratch: np.ndarray) -> int:
    """Draw an action by inverse CDF with the uniform number u in [0, 1); T <= 0 means greedy."""
    if temperature <= 0.0:
        return greedy(weights)
    probabilities(weights, temperature, scratch)
    acc = 0.0
    last = weights.shape[0] - 1
    for a in range(last):
        acc += scratch[a]
        if u < acc:
            return a
    return last


def temperatures(learner: LearnerConfig, first: int, count: int, total: int) -> np.ndarray:
    """T of episodes first..first+count-1 of `total`: constant, or linear/exponential in episodes."""
    t0, t1 = learner.temperature, learner.temperature_final
    if learner.schedule == "constant":
        return np.full(count, t0)
    frac = np.arange(first, first + count) / max(total - 1, 1)
    if learner.schedule == "linear":
        return t0 + (t1 - t0) * frac
    return t0 * (t1 / t0) ** frac
