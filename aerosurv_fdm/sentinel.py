"""The sentinel: the world's truth turned into each searcher's normalised state.

Why: it is the seam between worlds and learners. Condition 1 gives (d_s, theta_s, phi_s);
condition 2 adds (d_sj, theta_sj) of the other searchers in cyclic order i+1, i+2, ... so
the searchers are interchangeable and one network serves them all. Distances are divided by
a fixed scale (600 km, also in smaller areas, so a small area's states are a subset of the
large one's) and clipped to [0, 1]; angles are wrapped to [-pi, pi) and mapped to [0, 1).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numba
import numpy as np

from aerosurv_fdm.world.base import Truth
from aerosurv_fdm.world.physics import wrap

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission


def state_size(condition: int, n_searchers: int) -> int:
    """Inputs per searcher: 3, or 3 + 2J with J = n - 1 other searchers."""
    return 3 if condition == 1 else 3 + 2 * (n_searchers - 1)


@numba.njit(cache=True)
def _angle01(a: float) -> float:
    return (wrap(a) + math.pi) / (2.0 * math.pi)


@numba.njit(cache=True)
def _dist01(d: float, scale: float) -> float:
    return min(d / scale, 1.0)


@numba.njit(cache=True)
def observe_into(sxy: np.ndarray, sh: np.ndarray, uxy: np.ndarray, uh: np.ndarray,
                 scale: float, out: np.ndarray) -> None:
    """Fill out (B, n, k) with every searcher's state; k = 3 gives condition 1."""
    n = sxy.shape[1]
    others = (out.shape[2] - 3) // 2
    for b in range(sxy.shape[0]):
        for i in range(n):
            x, y, h = sxy[b, i, 0], sxy[b, i, 1], sh[b, i]
            dx, dy = uxy[b, 0] - x, uxy[b, 1] - y
            out[b, i, 0] = _dist01(math.hypot(dx, dy), scale)
            out[b, i, 1] = _angle01(math.atan2(dy, dx) - h)
            out[b, i, 2] = _angle01(uh[b] - h)
            for j in range(others):
                o = (i + 1 + j) % n
                ox, oy = sxy[b, o, 0] - x, sxy[b, o, 1] - y
                out[b, i, 3 + 2 * j] = _dist01(math.hypot(ox, oy), scale)
                out[b, i, 4 + 2 * j] = _angle01(math.atan2(oy, ox) - h)


class Sentinel:
    """Observes a batch of truths for one state condition."""

    def __init__(self, condition: int, n_searchers: int, distance_scale_km: float) -> None:
        self.size = state_size(condition, n_searchers)
        self.scale = distance_scale_km

    def observe(self, truth: Truth) -> np.ndarray:
        """States (B, n, k) in [0, 1]."""
        b, n = truth.searcher_heading.shape
        out = np.empty((b, n, self.size))
        observe_into(truth.searcher_xy, truth.searcher_heading, truth.ufv_xy, truth.ufv_heading,
                     self.scale, out)
        return out

    def geometry(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(d_s km, theta_s rad, phi_s rad) back from states: what a baseline policy may know."""
        return (states[..., 0] * self.scale, states[..., 1] * 2 * np.pi - np.pi,
                states[..., 2] * 2 * np.pi - np.pi)

    @classmethod
    def for_mission(cls, mission: Mission) -> Sentinel:
        return cls(mission.state.condition, mission.searchers.count, mission.state.distance_scale_km)
