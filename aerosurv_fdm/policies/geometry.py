"""Geometry shared by the rule-based policies: the nearest discrete action and the lead-point time.

Why: pursuit, intercept and encircle all end in "turn toward this bearing", and intercept and
encircle both lead the UFV by the same closing equation.
"""

from __future__ import annotations

import numba
import numpy as np

from aerosurv_fdm.geodesy import wrap_pi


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


def lead_point(px: np.ndarray, py: np.ndarray, vx: np.ndarray, vy: np.ndarray, v_u: float, v_s: float,
               r: float) -> np.ndarray:
    """Bearing (host frame) of the earliest point where a UFV at p flying v (|v| = v_u) straight can be
    brought within r; with no such point, of the closest point of its ray ahead."""
    tau = intercept_time(px, py, vx, vy, v_s, r)
    ray = np.maximum(0.0, -(px * vx + py * vy) / (v_u**2))
    tau = np.where(np.isnan(tau), ray, tau)
    return np.arctan2(py + vy * tau, px + vx * tau)
