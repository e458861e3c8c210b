"""The seeded chances of the operating conditions: which command is lost, which searcher is lost when,
which detection is missed, where the wind blows from.

Why here, once: both worlds, the learners' compiled loops, the env and MAVLink flights must draw the same
numbers for the same episode, so every chance is a pure function of (root seed, episode number, step,
searcher) through `episodes.counter_uniform`, never a generator whose state depends on batching.
Each function has a scalar form callable inside numba kernels and, where Python callers need it, an
array form.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numba
import numpy as np

from aerosurv_fdm.world.episodes import _GOLDEN, _mix, counter_table, counter_uniform, stream_key

if TYPE_CHECKING:
    from aerosurv_fdm.conditions import WeatherConfig

WEATHER, DETECTION, COMMS, ATTRITION, TURBULENCE = (
    stream_key(s) for s in ("weather", "detection", "comms", "attrition", "turbulence"))


@numba.njit(cache=True)
def command_lost(seed: np.uint64, index: int, t: int, i: int, loss: float) -> bool:
    """Whether searcher i's command for step t of episode `index` is lost (probability `loss`)."""
    return loss > 0.0 and counter_uniform(seed, COMMS, index, t, i) < loss


@numba.njit(cache=True)
def detection_missed(seed: np.uint64, index: int, t: int, i: int, pd: float) -> bool:
    """Whether searcher i misses, in step t, a UFV that came within its radius (probability 1 - pd)."""
    return pd < 1.0 and counter_uniform(seed, DETECTION, index, t, i) >= pd


@numba.njit(cache=True)
def loss_time_steps(seed: np.uint64, index: int, i: int, rate_per_step: float) -> float:
    """When searcher i of episode `index` is lost, in decision steps from the start: exponential with the
    given rate (inf when the rate is 0). The draw does not depend on the step, so the time is fixed."""
    if rate_per_step <= 0.0:
        return math.inf
    return -math.log1p(-counter_uniform(seed, ATTRITION, index, 0, i)) / rate_per_step


@numba.njit(cache=True)
def turbulence_key(seed: np.uint64, index: int, t: int) -> np.uint64:
    """The hash state of step t of episode `index` on the turbulence stream: `counter_uniform`'s first
    three mixes, shared by every searcher's draws of the step (the same numbers, a quarter of the work)."""
    key = _mix(_mix(seed) + _GOLDEN * TURBULENCE)
    return _mix(_mix(key + _GOLDEN * np.uint64(index)) + _GOLDEN * np.uint64(t))


@numba.njit(cache=True)
def _keyed_uniform(step_key: np.uint64, item: int) -> float:
    """counter_uniform(seed, TURBULENCE, index, t, item) from its step's `turbulence_key`."""
    return np.float64(_mix(step_key + _GOLDEN * np.uint64(item)) >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@numba.njit(cache=True)
def _normal_pair(step_key: np.uint64, item: int) -> tuple:
    """Two independent standard normals (Box-Muller) from the turbulence stream's items `item`, `item + 1`."""
    r = math.sqrt(-2.0 * math.log1p(-_keyed_uniform(step_key, item)))
    a = 2.0 * math.pi * _keyed_uniform(step_key, item + 1)
    return r * math.cos(a), r * math.sin(a)


@numba.njit(cache=True)
def turbulence_normals(step_key: np.uint64, i: int) -> tuple:
    """Searcher i's three standard normals of a step (along, cross, track), from items 4i .. 4i + 3 of the
    turbulence stream; `step_key` is the step's `turbulence_key`."""
    along, cross = _normal_pair(step_key, 4 * i)
    return along, cross, _normal_pair(step_key, 4 * i + 2)[0]


def lost_commands(seed: int, index: np.ndarray, t: np.ndarray, n: int, loss: float) -> np.ndarray:
    """(B, n) bool: the commands lost in the current step of each episode (array form of `command_lost`)."""
    if loss <= 0.0:
        return np.zeros((len(index), n), dtype=np.bool_)
    return counter_table(seed, COMMS, index, t, n) < loss


def loss_times(seed: int, index: np.ndarray, n: int, rate_per_step: float) -> np.ndarray:
    """(B, n) loss time of each searcher in decision steps (array form of `loss_time_steps`)."""
    s = np.uint64(seed & 0xFFFFFFFFFFFFFFFF)
    return np.array([[loss_time_steps(s, int(e), i, rate_per_step) for i in range(n)] for e in index],
                    dtype=float).reshape(len(index), n)


def wind_from_rad(weather: WeatherConfig, seed: int, index: np.ndarray) -> np.ndarray:
    """(B,) true direction the wind blows from in each episode, rad clockwise from north: the mission's
    fixed direction, or (wind_from: random) a uniform direction per episode."""
    if weather.wind_from == "fixed":
        return np.full(len(index), math.radians(weather.wind_from_deg))
    return 2.0 * math.pi * counter_table(seed, WEATHER, index, 0, 1)[:, 0]


def wind_velocity_ms(weather: WeatherConfig, seed: int, index: np.ndarray) -> np.ndarray:
    """(B, 2) the air's velocity in each episode, m/s (east, north): where the wind blows to."""
    to = wind_from_rad(weather, seed, index) + math.pi
    return weather.wind_speed_ms * np.stack([np.sin(to), np.cos(to)], axis=1)
