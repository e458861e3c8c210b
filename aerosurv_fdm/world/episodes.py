"""Seeded episode draws and the searchers' start layout.

Why: both backends, every policy and every comparison must fly the *same* episodes for a
seed, so the draw lives in one place and depends only on the mission and a generator.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numba
import numpy as np

from aerosurv_fdm.geodesy import wrap_pi
from aerosurv_fdm.world.base import Episodes, Outcome, Truth

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission

# a stream's index is part of its seed: append, never reorder. The operating conditions (conditions.py) draw
# from "weather" .. "turbulence", each through `counter_uniform`, so a degradation never shifts another's numbers
STREAMS = ("episodes", "policy", "weather", "radar", "detection", "comms", "attrition", "turbulence",
           "opponents")


def rng(seed: int, stream: str, branch: tuple[int, ...] = ()) -> np.random.Generator:
    """An independent generator for one purpose of a run (no global RNG anywhere); `branch` tells apart the
    streams of one root seed that must differ (the env's copies), () for every other job."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(STREAMS.index(stream), *branch)))


_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)


@numba.njit(cache=True)
def _mix(z: np.uint64) -> np.uint64:
    """splitmix64's finaliser: a bijection of 64-bit words that scatters every input bit."""
    z = (z ^ (z >> np.uint64(30))) * _M1
    z = (z ^ (z >> np.uint64(27))) * _M2
    return z ^ (z >> np.uint64(31))


def stream_key(stream: str) -> np.uint64:
    """The key `counter_uniform` takes for a named stream (its index in STREAMS, plus one)."""
    return np.uint64(STREAMS.index(stream) + 1)


@numba.njit(cache=True)
def counter_uniform(seed: np.uint64, stream: np.uint64, index: int, t: int, i: int) -> float:
    """The uniform in [0, 1) of (root seed, stream, episode index, step, item): a hash, not a generator, so
    the same number comes out however episodes are batched, ordered or spread over workers, in Python and
    inside compiled kernels alike."""
    key = _mix(_mix(seed) + _GOLDEN * stream)
    episode = _mix(key + _GOLDEN * np.uint64(index))
    step = _mix(episode + _GOLDEN * np.uint64(t))
    return np.float64(_mix(step + _GOLDEN * np.uint64(i)) >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@numba.njit(cache=True)
def _uniforms(seed: np.uint64, stream: np.uint64, index: np.ndarray, t: np.ndarray, out: np.ndarray) -> None:
    for b in range(out.shape[0]):
        for i in range(out.shape[1]):
            out[b, i] = counter_uniform(seed, stream, index[b], t[b], i)


def counter_table(seed: int, stream: np.uint64, index: np.ndarray, t: np.ndarray | int, n: int) -> np.ndarray:
    """(B, n) `counter_uniform(seed, stream, index[b], t[b], i)` in one compiled call (t: per episode or one step)."""
    out = np.empty((len(index), n))
    _uniforms(np.uint64(seed & 0xFFFFFFFFFFFFFFFF), stream, np.ascontiguousarray(index, dtype=np.int64),
              np.ascontiguousarray(np.broadcast_to(t, len(index)), dtype=np.int64), out)
    return out


def decision_uniforms(seed: int, index: np.ndarray, t: np.ndarray, n: int) -> np.ndarray:
    """One uniform in [0, 1) per searcher (B, n) for the decision at step t[b] of episode index[b].

    Why: a counter-based draw (a hash of root seed, episode number, step and searcher) gives every
    decision its own number however episodes are batched, ordered or spread over workers, so a
    stochastic policy plays the same episode the same way on any backend and any worker count.
    """
    return counter_table(seed, stream_key("policy"), index, t, n)


def draw_episodes(gen: np.random.Generator, n: int, seed: int = 0, first: int = 0) -> Episodes:
    """UFV entry and destination: two independent uniform rim angles per episode, numbered first, first + 1, ...

    `seed` is the run's root seed: the operating conditions of each episode are drawn from it and the
    episode's number (`counter_uniform`), so give every run its own.
    """
    angles = gen.uniform(0.0, 2.0 * np.pi, size=(n, 2))
    return Episodes(entry_angle=angles[:, 0].copy(), dest_angle=angles[:, 1].copy(),
                    index=np.arange(first, first + n, dtype=np.int64), seed=seed)


def searcher_start(mission: Mission) -> tuple[np.ndarray, np.ndarray]:
    """Start positions (n, 2) km and headings (n,) rad: a ring (default) or explicit."""
    s = mission.searchers
    if s.positions_km:
        xy = np.asarray(s.positions_km, dtype=float)
    else:
        polar = np.radians(s.start_angle_deg) + 2 * np.pi * np.arange(s.count) / s.count
        xy = s.start_radius_km * np.stack([np.cos(polar), np.sin(polar)], axis=1)
    if s.start_heading == "explicit":
        heading = np.radians(np.asarray(s.headings_deg, dtype=float))
    else:
        outward = np.arctan2(xy[:, 1], xy[:, 0])
        heading = outward if s.start_heading == "outward" else outward + np.pi
    return xy, wrap_pi(heading)


def initial_truth(episodes: Episodes, start_xy: np.ndarray, start_heading: np.ndarray, radius_km: float) -> Truth:
    """Every episode at t = 0: searchers at their start, the UFV on the rim heading straight at its destination."""
    b = len(episodes)
    entry = radius_km * np.stack([np.cos(episodes.entry_angle), np.sin(episodes.entry_angle)], axis=1)
    dest = radius_km * np.stack([np.cos(episodes.dest_angle), np.sin(episodes.dest_angle)], axis=1)
    to_dest = dest - entry
    return Truth(
        searcher_xy=np.repeat(start_xy[None], b, axis=0),
        searcher_heading=np.repeat(start_heading[None], b, axis=0),
        ufv_xy=entry.copy(),
        ufv_heading=np.arctan2(to_dest[:, 1], to_dest[:, 0]),
        dest_xy=dest,
        entry_xy=entry,
        t=np.zeros(b, dtype=np.int64),
        outcome=np.full(b, Outcome.RUNNING, dtype=np.int8),
        radius_km=radius_km,
        searcher_alive=np.ones((b, len(start_heading)), dtype=np.bool_),
        episode_index=episodes.index.copy(),
        seed=episodes.seed,
    )
