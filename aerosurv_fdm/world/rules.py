"""The rules of a step that do not move searchers: the UFV's force law, detection geometry, outcomes, Eq. 1.

Why apart from the step kernels (`physics`): these are the paper's equations and the outcome rules, each
written once; the step kernels only decide who moves where and in which order these rules are applied.
Every kernel reads the mission through a `PhysicsParams` record. Arrays: B episodes, n searchers; km, rad.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from aerosurv_fdm.world.base import Outcome
from aerosurv_fdm.world.params import PhysicsParams

RUNNING = int(Outcome.RUNNING)
SUCCESS = int(Outcome.SUCCESS)
REACHED = int(Outcome.REACHED)
ESCAPED = int(Outcome.ESCAPED)
TIMEOUT = int(Outcome.TIMEOUT)


@numba.njit(cache=True)
def attraction(dd: float, p: PhysicsParams) -> float:
    """|F_a| of Eq. 6 at distance dd to the destination."""
    if dd < p.dth1:
        return p.a1 * dd + p.b1
    if p.far_continuous:
        return p.a1 * p.dth1 + p.b1
    return p.b1


@numba.njit(cache=True)
def repulsion(di: float, p: PhysicsParams) -> float:
    """|F_r| of Eq. 7 from one searcher at distance di."""
    if di < p.dth2:
        return p.a2 * di + p.b2
    return 0.0


@numba.njit(cache=True)
def ufv_force(ux: float, uy: float, dx: float, dy: float, sxy: np.ndarray, p: PhysicsParams) -> tuple:
    """F_a + F_r at the UFV (ux, uy) for destination (dx, dy) and searchers sxy (n, 2)."""
    ex, ey = dx - ux, dy - uy
    dd = math.hypot(ex, ey)
    fx = fy = 0.0
    if dd > 0.0:
        fa = attraction(dd, p)
        fx, fy = fa * ex / dd, fa * ey / dd
    for i in range(sxy.shape[0]):
        rx, ry = ux - sxy[i, 0], uy - sxy[i, 1]
        di = math.hypot(rx, ry)
        if di > 0.0:
            fr = repulsion(di, p)
            fx += fr * rx / di
            fy += fr * ry / di
    return fx, fy


@numba.njit(cache=True)
def ufv_leg(ux: float, uy: float, uh: float, dx: float, dy: float, sxy: np.ndarray, cmd: float,
            p: PhysicsParams) -> tuple:
    """The UFV's next leg: (heading, end x, end y, arrived). Straight onto its destination when that is
    within one step, else along the commanded heading `cmd` (a learned evader) or, when cmd is NaN, along
    F_a + F_r of the searchers at sxy (n, 2); heading kept if the force is 0."""
    dd = math.hypot(dx - ux, dy - uy)
    if dd <= p.ufv_step:
        return (math.atan2(dy - uy, dx - ux) if dd > 0.0 else uh), dx, dy, True
    if cmd == cmd:
        uh = cmd
    else:
        fx, fy = ufv_force(ux, uy, dx, dy, sxy, p)
        if fx != 0.0 or fy != 0.0:
            uh = math.atan2(fy, fx)
    return uh, ux + p.ufv_step * math.cos(uh), uy + p.ufv_step * math.sin(uh), False


@numba.njit(cache=True)
def _point_segment(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Distance from point p to segment ab."""
    vx, vy = bx - ax, by - ay
    vv = vx * vx + vy * vy
    t = 0.0 if vv == 0.0 else max(0.0, min(1.0, ((px - ax) * vx + (py - ay) * vy) / vv))
    return math.hypot(px - (ax + t * vx), py - (ay + t * vy))


@numba.njit(cache=True)
def closest_to_still_ufv(txy: np.ndarray, tn: np.ndarray, ux: float, uy: float, swept: bool,
                         sees: np.ndarray) -> float:
    """How close any searcher i with sees[i] came to the UFV at (ux, uy) while flying its polyline
    txy[i, :tn[i]]."""
    best = math.inf
    for i in range(txy.shape[0]):
        if not sees[i]:
            continue
        last = tn[i] - 1
        if swept:
            for k in range(last):
                best = min(best, _point_segment(ux, uy, txy[i, k, 0], txy[i, k, 1], txy[i, k + 1, 0],
                                                txy[i, k + 1, 1]))
        else:
            best = min(best, math.hypot(txy[i, last, 0] - ux, txy[i, last, 1] - uy))
    return best


@numba.njit(cache=True)
def closest_to_still_searchers(sxy: np.ndarray, ux: float, uy: float, nx: float, ny: float, swept: bool,
                               sees: np.ndarray) -> float:
    """How close the UFV, flying (ux, uy) -> (nx, ny), came to any searcher i with sees[i] waiting at sxy (n, 2)."""
    best = math.inf
    for i in range(sxy.shape[0]):
        if not sees[i]:
            continue
        if swept:
            best = min(best, _point_segment(sxy[i, 0], sxy[i, 1], ux, uy, nx, ny))
        else:
            best = min(best, math.hypot(sxy[i, 0] - nx, sxy[i, 1] - ny))
    return best


@numba.njit(cache=True)
def first_contact(tt: np.ndarray, txy: np.ndarray, count: int, ux: float, uy: float, vx: float, vy: float,
                   t_end: float, radius: float) -> float:
    """Earliest time in [0, t_end] at which a searcher on the timed polyline (tt, txy[:count]) is within
    `radius` of the UFV at (ux + vx t, uy + vy t); inf if never. Times are fractions of the step.

    On each segment both move linearly, so their separation is |r0 + w s|: the first s with
    |r0 + w s| = radius is the smaller root of a quadratic (closed form, no sampling).
    """
    r2 = radius * radius
    for k in range(count - 1):
        t0, t1 = tt[k], tt[k + 1]
        if t0 > t_end:
            break
        rx = txy[k, 0] - (ux + vx * t0)
        ry = txy[k, 1] - (uy + vy * t0)
        c = rx * rx + ry * ry - r2
        if c <= 0.0:
            return t0
        span = t1 - t0
        if span <= 0.0:
            continue
        wx = (txy[k + 1, 0] - txy[k, 0]) / span - vx
        wy = (txy[k + 1, 1] - txy[k, 1]) / span - vy
        a = wx * wx + wy * wy
        b = rx * wx + ry * wy
        disc = b * b - a * c
        if a == 0.0 or b >= 0.0 or disc < 0.0:
            continue  # parallel, opening, or passing wide on this segment
        s = c / (-b + math.sqrt(disc))  # the smaller root (-b - sqrt(disc)) / a, free of cancellation
        if s <= min(span, t_end - t0):
            return t0 + s
    return math.inf


@numba.njit(cache=True)
def polyline_at(tt: np.ndarray, txy: np.ndarray, count: int, t: float) -> tuple:
    """Position on the timed polyline at time t (clamped to its ends)."""
    for k in range(count - 1):
        if t <= tt[k + 1]:
            span = tt[k + 1] - tt[k]
            f = 0.0 if span <= 0.0 else (t - tt[k]) / span
            return txy[k, 0] + f * (txy[k + 1, 0] - txy[k, 0]), txy[k, 1] + f * (txy[k + 1, 1] - txy[k, 1])
    return txy[count - 1, 0], txy[count - 1, 1]


@numba.njit(cache=True)
def step_limit(p: PhysicsParams) -> int:
    """The most decision steps an episode can take: t_max, or 20 x t_max when the timeout is off.

    Why: an episode with the timeout switched off must still end; this is the one place of that cap.
    """
    return p.t_max if p.fail_timeout else 20 * p.t_max


@numba.njit(cache=True)
def failure(arrived: bool, nx: float, ny: float, t: int, p: PhysicsParams) -> int:
    """Reached, escaped, timeout (in this order), or still running, after the UFV's leg."""
    if arrived and p.fail_reached:
        return REACHED
    if p.fail_escaped and math.hypot(nx, ny) > p.radius * (1.0 + 1e-12):
        return ESCAPED
    if t >= step_limit(p):
        return TIMEOUT
    return RUNNING


@numba.njit(cache=True)
def rewards(sxy: np.ndarray, uxy: np.ndarray, outcome: np.ndarray, r: float, diameter: float,
            out: np.ndarray) -> None:
    """Eq. 1 per searcher: r on success, else -(final distance / diameter) * r; pass
    `PhysicsParams.diameter`, the diameter of the area flown."""
    for b in range(sxy.shape[0]):
        for i in range(sxy.shape[1]):
            if outcome[b] == SUCCESS:
                out[b, i] = r
            else:
                out[b, i] = -math.hypot(sxy[b, i, 0] - uxy[b, 0], sxy[b, i, 1] - uxy[b, 1]) / diameter * r
