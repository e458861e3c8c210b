"""Seeded episode draws and the searchers' start layout.

Why: both backends, every policy and every comparison must fly the *same* episodes for a
seed, so the draw lives in one place and depends only on the mission and a generator.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from aerosurv_fdm.world.base import Episodes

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
