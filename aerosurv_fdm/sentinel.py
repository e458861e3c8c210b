"""The sentinel: the world's truth turned into each searcher's normalised state.

Why: it is the seam between worlds and learners. Condition 1 gives (d_s, theta_s, phi_s);
condition 2 adds (d_sj, theta_sj) of the other searchers in cyclic order i+1, i+2, ... so
the searchers are interchangeable and one network serves them all (the layout, entry by entry, is
`state_size`'s docstring). Distances are divided by a fixed scale (600 km, also in smaller areas, so a
small area's states are a subset of the large one's) and clipped to [0, 1]; angles are wrapped to
[-pi, pi) and mapped to [0, 1).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numba
import numpy as np

from aerosurv_fdm.geodesy import wrap_pi
from aerosurv_fdm.world.base import Truth

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission

UFV_DISTANCE = 0  # index of d_s in a searcher's state
UFV_BEARING = 1  # index of theta_s
UFV_HEADING = 2  # index of phi_s
OWN_SIZE = 3  # entries of the searcher's own view: the whole state under condition 1


def state_size(condition: int, n_searchers: int) -> int:
    """Entries of one searcher's state vector: OWN_SIZE, or OWN_SIZE + 2 (n - 1) under condition 2.

    The state of searcher i, every entry in [0, 1] (a distance d as min(d / distance scale, 1), an angle a
    as (wrap_pi(a) + pi) / 2 pi, so 0.5 is "dead ahead" or "the same heading"):

    - UFV_DISTANCE (0), d_s: distance from searcher i to the UFV;
    - UFV_BEARING (1), theta_s: bearing of the UFV from searcher i, relative to i's heading;
    - UFV_HEADING (2), phi_s: the UFV's heading relative to i's heading;
    - condition 2 only, for k = 0 .. n - 2 and searcher j = (i + 1 + k) mod n: OWN_SIZE + 2k, d_sj, the
      distance from i to j; OWN_SIZE + 2k + 1, theta_sj, the bearing of j from i relative to i's heading.
    """
    return OWN_SIZE if condition == 1 else OWN_SIZE + 2 * (n_searchers - 1)


@numba.njit(cache=True)
def _angle01(a: float) -> float:
    return (wrap_pi(a) + math.pi) / (2.0 * math.pi)


@numba.njit(cache=True)
def _dist01(d: float, scale: float) -> float:
    return min(d / scale, 1.0)


@numba.njit(cache=True)
def _observe_one(sxy: np.ndarray, sh: np.ndarray, ux: float, uy: float, uh: float, scale: float,
                 out: np.ndarray) -> None:
    """One episode: sxy (n, 2), sh (n,) -> out (n, k)."""
    n = sxy.shape[0]
    others = (out.shape[1] - OWN_SIZE) // 2
    for i in range(n):
        x, y, h = sxy[i, 0], sxy[i, 1], sh[i]
        dx, dy = ux - x, uy - y
        out[i, UFV_DISTANCE] = _dist01(math.hypot(dx, dy), scale)
        out[i, UFV_BEARING] = _angle01(math.atan2(dy, dx) - h)
        out[i, UFV_HEADING] = _angle01(uh - h)
        for j in range(others):
            o = (i + 1 + j) % n
            ox, oy = sxy[o, 0] - x, sxy[o, 1] - y
            out[i, OWN_SIZE + 2 * j] = _dist01(math.hypot(ox, oy), scale)
            out[i, OWN_SIZE + 2 * j + 1] = _angle01(math.atan2(oy, ox) - h)


@numba.njit(cache=True)
def observe_into(sxy: np.ndarray, sh: np.ndarray, uxy: np.ndarray, uh: np.ndarray,
                 scale: float, out: np.ndarray) -> None:
    """Fill out (B, n, k) with every searcher's state; k = OWN_SIZE gives condition 1 (`state_size`)."""
    for b in range(sxy.shape[0]):
        _observe_one(sxy[b], sh[b], uxy[b, 0], uxy[b, 1], uh[b], scale, out[b])


@numba.njit(cache=True)
def observe_running_into(sxy: np.ndarray, sh: np.ndarray, uxy: np.ndarray, uh: np.ndarray,
                         outcome: np.ndarray, scale: float, out: np.ndarray) -> None:
    """As `observe_into`, skipping episodes that have ended (a large batch is mostly finished late on)."""
    for b in range(sxy.shape[0]):
        if outcome[b] == 0:
            _observe_one(sxy[b], sh[b], uxy[b, 0], uxy[b, 1], uh[b], scale, out[b])


class Sentinel:
    """Observes a batch of truths for one state condition."""

    def __init__(self, condition: int, n_searchers: int, distance_scale_km: float) -> None:
        self.size = state_size(condition, n_searchers)
        self.scale = distance_scale_km

    def observe(self, truth: Truth) -> np.ndarray:
        """States (B, n, k) in [0, 1]; zeros for episodes that have ended."""
        b, n = truth.searcher_heading.shape
        out = np.zeros((b, n, self.size))
        observe_running_into(truth.searcher_xy, truth.searcher_heading, truth.ufv_xy, truth.ufv_heading,
                             truth.outcome, self.scale, out)
        return out

    def geometry(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(d_s km, theta_s rad, phi_s rad) back from states: what a baseline policy may know."""
        return (states[..., UFV_DISTANCE] * self.scale, states[..., UFV_BEARING] * 2 * np.pi - np.pi,
                states[..., UFV_HEADING] * 2 * np.pi - np.pi)

    @classmethod
    def for_mission(cls, mission: Mission) -> Sentinel:
        return cls(mission.state.condition, mission.searchers.count, mission.state.distance_scale_km)
