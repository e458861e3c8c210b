"""Seeded episode draws and the searchers' start layout.

Why: both backends, every policy and every comparison must fly the *same* episodes for a
seed, so the draw lives in one place and depends only on the mission and a generator.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from aerosurv_fdm.world.base import Episodes, Outcome, Truth

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission

STREAMS = ("episodes", "policy", "jsbsim", "spare")


def rng(seed: int, stream: str) -> np.random.Generator:
    """An independent generator for one purpose of a run (no global RNG anywhere)."""
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(STREAMS.index(stream),)))


def draw_episodes(gen: np.random.Generator, n: int) -> Episodes:
    """UFV entry and destination: two independent uniform rim angles per episode."""
    angles = gen.uniform(0.0, 2.0 * np.pi, size=(n, 2))
    return Episodes(entry_angle=angles[:, 0].copy(), dest_angle=angles[:, 1].copy())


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
    return xy, (heading + np.pi) % (2 * np.pi) - np.pi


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
    )
