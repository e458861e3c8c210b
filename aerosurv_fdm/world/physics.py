"""The paper's kinematics as compiled kernels over a batch of episodes.

Why: this is the one implementation of the searcher moves, the UFV force law (Eq. 6, 7),
detection and the outcome rules. The batched `KinematicWorld` calls it from Python with
thousands of episodes at once, and the learner calls the same kernels from inside its
compiled training loop with a batch of one, so both always agree.

Every kernel takes the mission's physics packed into a float64 array (`pack`), indexed by
the constants below. Arrays: B episodes, n searchers; km, rad, math angles (CCW from +x).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numba
import numpy as np

from aerosurv_fdm.world.base import Outcome

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission

# indices into the packed physics array
SEARCHER_STEP = 0
UFV_STEP = 1
RADIUS = 2
DETECT = 3
A1 = 4
B1 = 5
DTH1 = 6
FAR_CONTINUOUS = 7
A2 = 8
B2 = 9
DTH2 = 10
SWEPT = 11
CHECK_AFTER_SEARCHERS = 12
FAIL_REACHED = 13
FAIL_ESCAPED = 14
FAIL_TIMEOUT = 15
T_MAX = 16
TURN_ARC = 17
TURN_RADIUS = 18
TURN_DELAY = 19
N_PARAMS = 20

RUNNING = int(Outcome.RUNNING)
SUCCESS = int(Outcome.SUCCESS)
REACHED = int(Outcome.REACHED)
ESCAPED = int(Outcome.ESCAPED)
TIMEOUT = int(Outcome.TIMEOUT)

G_MS2 = 9.80665


def pack(mission: Mission, radius_km: float | None = None) -> np.ndarray:
    """The mission's physics as the float64 array the kernels read."""
    p = np.zeros(N_PARAMS)
    s, u, d, f = mission.searchers, mission.ufv, mission.detection, mission.failures
    p[SEARCHER_STEP] = s.speed_kmh * mission.dt_h
    p[UFV_STEP] = u.speed_kmh * mission.dt_h
    p[RADIUS] = mission.area.radius_km if radius_km is None else radius_km
    p[DETECT] = d.radius_km
    p[A1], p[B1], p[DTH1] = u.a1, u.b1, u.dth1_km
    p[FAR_CONTINUOUS] = u.far_field == "continuous"
    p[A2], p[B2], p[DTH2] = u.a2, u.b2, u.dth2_km
    p[SWEPT] = d.mode == "swept"
    p[CHECK_AFTER_SEARCHERS] = d.after_searcher_move
    p[FAIL_REACHED], p[FAIL_ESCAPED], p[FAIL_TIMEOUT] = f.reached, f.escaped, f.timeout
    p[T_MAX] = f.t_max
    p[TURN_ARC] = s.turn == "arc"
    v_ms = s.speed_kmh / 3.6
    p[TURN_RADIUS] = v_ms**2 / (G_MS2 * math.tan(math.radians(s.turn_bank_deg))) / 1000.0
    p[TURN_DELAY] = s.speed_kmh * s.turn_delay_s / 3600.0
    return p


@numba.njit(cache=True)
def wrap(a: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))


@numba.njit(cache=True)
def attraction(dd: float, p: np.ndarray) -> float:
    """|F_a| of Eq. 6 at distance dd to the destination."""
    if dd < p[DTH1]:
        return p[A1] * dd + p[B1]
    if p[FAR_CONTINUOUS] > 0.0:
        return p[A1] * p[DTH1] + p[B1]
    return p[B1]


@numba.njit(cache=True)
def repulsion(di: float, p: np.ndarray) -> float:
    """|F_r| of Eq. 7 from one searcher at distance di."""
    if di < p[DTH2]:
        return p[A2] * di + p[B2]
    return 0.0


@numba.njit(cache=True)
def ufv_force(ux: float, uy: float, dx: float, dy: float, sxy: np.ndarray, p: np.ndarray) -> tuple:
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
def _point_segment(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Distance from point p to segment ab."""
    vx, vy = bx - ax, by - ay
    vv = vx * vx + vy * vy
    t = 0.0 if vv == 0.0 else max(0.0, min(1.0, ((px - ax) * vx + (py - ay) * vy) / vv))
    return math.hypot(px - (ax + t * vx), py - (ay + t * vy))


@numba.njit(cache=True)
def _closest_to_still_ufv(path: np.ndarray, ux: float, uy: float, swept: bool) -> float:
    """How close any searcher came to the UFV at (ux, uy) while the searchers flew their legs `path` (n, 4, 2)."""
    best = math.inf
    for i in range(path.shape[0]):
        if swept:
            for k in range(3):
                best = min(best, _point_segment(ux, uy, path[i, k, 0], path[i, k, 1], path[i, k + 1, 0],
                                                path[i, k + 1, 1]))
        else:
            best = min(best, math.hypot(path[i, 3, 0] - ux, path[i, 3, 1] - uy))
    return best


@numba.njit(cache=True)
def _closest_to_still_searchers(sxy: np.ndarray, ux: float, uy: float, nx: float, ny: float, swept: bool) -> float:
    """How close the UFV, flying (ux, uy) -> (nx, ny), came to any searcher waiting at sxy (n, 2)."""
    best = math.inf
    for i in range(sxy.shape[0]):
        if swept:
            best = min(best, _point_segment(sxy[i, 0], sxy[i, 1], ux, uy, nx, ny))
        else:
            best = min(best, math.hypot(sxy[i, 0] - nx, sxy[i, 1] - ny))
    return best


@numba.njit(cache=True)
def move_searcher(x: float, y: float, h: float, delta: float, p: np.ndarray, path: np.ndarray) -> tuple:
    """One decision step of one searcher; `path` (4, 2) receives the polyline it flew.

    Instant turn: the paper's model. Arc: fly straight for the roll-in delay, turn on a circle
    of the aircraft's turn radius, then straight for the rest of the step (the JSBSim shape).
    """
    step = p[SEARCHER_STEP]
    path[0, 0], path[0, 1] = x, y
    if p[TURN_ARC] > 0.0 and delta != 0.0:
        d = min(p[TURN_DELAY], step)
        x1, y1 = x + d * math.cos(h), y + d * math.sin(h)
        r = p[TURN_RADIUS]
        arc = min(r * abs(delta), step - d)
        turned = math.copysign(arc / r, delta)
        side = 1.0 if delta > 0.0 else -1.0
        x2 = x1 + side * r * (math.sin(h + turned) - math.sin(h))
        y2 = y1 + side * r * (math.cos(h) - math.cos(h + turned))
        h2 = h + turned
        rest = step - d - arc
        x3, y3 = x2 + rest * math.cos(h2), y2 + rest * math.sin(h2)
        path[1, 0], path[1, 1] = x1, y1
        path[2, 0], path[2, 1] = x2, y2
        path[3, 0], path[3, 1] = x3, y3
        return x3, y3, wrap(h2)
    h2 = wrap(h + delta)
    x3, y3 = x + step * math.cos(h2), y + step * math.sin(h2)
    for k in range(1, 4):
        path[k, 0], path[k, 1] = x3, y3
    return x3, y3, h2


@numba.njit(cache=True)
def step(
    sxy: np.ndarray,
    sh: np.ndarray,
    actions: np.ndarray,
    deltas: np.ndarray,
    uxy: np.ndarray,
    uh: np.ndarray,
    dest: np.ndarray,
    t: np.ndarray,
    outcome: np.ndarray,
    p: np.ndarray,
) -> None:
    """Advance every running episode by one decision step, in place.

    Order (docs/interpretation.md): searchers turn and move together; detection; the UFV reacts
    to their new positions (straight onto its destination when within one step, else along
    F_a + F_r); detection; then reached, escaped, timeout. Success wins over any failure.
    """
    n = sxy.shape[1]
    detect = p[DETECT]
    swept = p[SWEPT] > 0.0
    path = np.empty((n, 4, 2))
    for b in range(sxy.shape[0]):
        if outcome[b] != RUNNING:
            continue
        ux, uy = uxy[b, 0], uxy[b, 1]
        for i in range(n):
            sxy[b, i, 0], sxy[b, i, 1], sh[b, i] = move_searcher(
                sxy[b, i, 0], sxy[b, i, 1], sh[b, i], deltas[actions[b, i]], p, path[i]
            )
        t[b] += 1
        if p[CHECK_AFTER_SEARCHERS] > 0.0 and _closest_to_still_ufv(path, ux, uy, swept) <= detect:
            outcome[b] = SUCCESS
            continue
        dx, dy = dest[b, 0], dest[b, 1]
        dd = math.hypot(dx - ux, dy - uy)
        arrived = dd <= p[UFV_STEP]
        if arrived:
            nx, ny = dx, dy
            if dd > 0.0:
                uh[b] = math.atan2(dy - uy, dx - ux)
        else:
            fx, fy = ufv_force(ux, uy, dx, dy, sxy[b], p)
            if fx != 0.0 or fy != 0.0:
                uh[b] = math.atan2(fy, fx)
            nx = ux + p[UFV_STEP] * math.cos(uh[b])
            ny = uy + p[UFV_STEP] * math.sin(uh[b])
        uxy[b, 0], uxy[b, 1] = nx, ny
        if _closest_to_still_searchers(sxy[b], ux, uy, nx, ny, swept) <= detect:
            outcome[b] = SUCCESS
        elif arrived and p[FAIL_REACHED] > 0.0:
            outcome[b] = REACHED
        elif p[FAIL_ESCAPED] > 0.0 and math.hypot(nx, ny) > p[RADIUS] * (1.0 + 1e-12):
            outcome[b] = ESCAPED
        elif p[FAIL_TIMEOUT] > 0.0 and t[b] >= p[T_MAX]:
            outcome[b] = TIMEOUT
        elif t[b] >= 20.0 * p[T_MAX]:
            outcome[b] = TIMEOUT  # hard cap so an episode with timeout switched off still ends


@numba.njit(cache=True)
def rewards(sxy: np.ndarray, uxy: np.ndarray, outcome: np.ndarray, r: float, diameter: float,
            out: np.ndarray) -> None:
    """Eq. 1 per searcher: r on success, else -(final distance / D) * r."""
    for b in range(sxy.shape[0]):
        for i in range(sxy.shape[1]):
            if outcome[b] == SUCCESS:
                out[b, i] = r
            else:
                out[b, i] = -math.hypot(sxy[b, i, 0] - uxy[b, 0], sxy[b, i, 1] - uxy[b, 1]) / diameter * r
