"""Baseline policies: random, pursuit and intercept.

Why: they bound what learning must beat, and they read only the sentinel's states (as a
learned policy does), converted back to geometry in the host searcher's own frame.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numba
import numpy as np

from aerosurv_fdm.geodesy import wrap_pi
from aerosurv_fdm.sentinel import Sentinel

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission


@numba.njit(cache=True)
def _closest(bearing: np.ndarray, deltas: np.ndarray, out: np.ndarray) -> None:
    for k in range(bearing.size):
        best, best_err = 0, 10.0
        for a in range(deltas.size):
            err = abs(wrap_pi(bearing[k] - deltas[a]))
            if err < best_err:
                best, best_err = a, err
        out[k] = best


def closest_action(bearing: np.ndarray, deltas: np.ndarray) -> np.ndarray:
    """The action whose new heading is closest to `bearing` (rad, relative to the host's heading)."""
    flat = np.ascontiguousarray(bearing, dtype=float).reshape(-1)
    out = np.empty(flat.size, dtype=np.int64)
    _closest(flat, deltas, out)
    return out.reshape(np.shape(bearing))


class RandomPolicy:
    """Uniform over the actions: the paper's untrained searchers."""

    def __init__(self, mission: Mission) -> None:
        self.n_actions = len(mission.actions.deltas_deg)

    def act(self, states: np.ndarray, uniforms: np.ndarray) -> np.ndarray:
        return np.minimum((uniforms * self.n_actions).astype(np.int64), self.n_actions - 1)


class PursuitPolicy:
    """Turn toward the UFV's current position."""

    def __init__(self, mission: Mission) -> None:
        self.sentinel = Sentinel.for_mission(mission)
        self.deltas = np.radians(np.asarray(mission.actions.deltas_deg, dtype=float))

    def act(self, states: np.ndarray, uniforms: np.ndarray) -> np.ndarray:
        _, theta, _ = self.sentinel.geometry(states)
        return closest_action(theta, self.deltas)


class InterceptPolicy:
    """Steer to the earliest point where a straight-flying UFV can be brought within detection range.

    Smallest tau >= 0 with |p_u + v_u tau - p_s| = v_s tau + r_detect; with no root, steer to the
    closest point of the UFV's predicted ray ahead of it.
    """

    def __init__(self, mission: Mission) -> None:
        self.sentinel = Sentinel.for_mission(mission)
        self.deltas = np.radians(np.asarray(mission.actions.deltas_deg, dtype=float))
        self.v_s = mission.searchers.speed_kmh
        self.v_u = mission.ufv.speed_kmh
        self.r = mission.detection.radius_km

    def act(self, states: np.ndarray, uniforms: np.ndarray) -> np.ndarray:
        d, theta, phi = self.sentinel.geometry(states)
        px, py = d * np.cos(theta), d * np.sin(theta)  # UFV relative to the host, host heading = +x
        vx, vy = self.v_u * np.cos(phi), self.v_u * np.sin(phi)
        tau = intercept_time(px, py, vx, vy, self.v_s, self.r)
        ray = np.maximum(0.0, -(px * vx + py * vy) / (self.v_u**2))
        tau = np.where(np.isnan(tau), ray, tau)
        aim = np.arctan2(py + vy * tau, px + vx * tau)
        return closest_action(aim, self.deltas)


def intercept_time(px: np.ndarray, py: np.ndarray, vx: np.ndarray, vy: np.ndarray, v_s: float, r: float) -> np.ndarray:
    """Smallest non-negative root of |p + v tau| = v_s tau + r (NaN where none exists); float arrays, broadcast."""
    a = vx * vx + vy * vy - v_s * v_s
    b = 2.0 * (px * vx + py * vy - v_s * r)
    c = px * px + py * py - r * r
    with np.errstate(invalid="ignore", divide="ignore"):
        disc = b * b - 4 * a * c
        sq = np.sqrt(np.where(disc >= 0, disc, np.nan))
        lin = np.where(b != 0, -c / b, np.nan)  # a == 0: equal speeds
        r1 = np.where(a != 0, (-b - sq) / (2 * a), lin)
        r2 = np.where(a != 0, (-b + sq) / (2 * a), lin)
    lo, hi = np.fmin(r1, r2), np.fmax(r1, r2)
    tau = np.where(lo >= 0, lo, np.where(hi >= 0, hi, np.nan))
    return np.where(c <= 0, 0.0, tau)


BASELINES = {"random": RandomPolicy, "pursuit": PursuitPolicy, "intercept": InterceptPolicy}
