"""The paper's kinematics as compiled kernels over a batch of episodes.

Why: this is the one implementation of the searcher moves, the UFV force law (Eq. 6, 7),
detection (both `detection.rule` values), the outcome rules and the episode cap. The batched
`KinematicWorld` calls it with thousands of episodes at once, the learner from inside its
compiled training loop with a batch of one, and `JsbsimWorld` with the tracks its aircraft
flew (`step_flown`), so every backend and learner applies the same step rule.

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
SIMULTANEOUS = 20
N_PARAMS = 21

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
    p[SIMULTANEOUS] = d.rule == "simultaneous"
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
def step_limit(p: np.ndarray) -> int:
    """The most decision steps an episode can take: t_max, or 20 x t_max when the timeout is off.

    Why: an episode with the timeout switched off must still end; this is the one place of that cap.
    """
    return int(p[T_MAX]) if p[FAIL_TIMEOUT] > 0.0 else 20 * int(p[T_MAX])


@numba.njit(cache=True)
def _point_segment(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Distance from point p to segment ab."""
    vx, vy = bx - ax, by - ay
    vv = vx * vx + vy * vy
    t = 0.0 if vv == 0.0 else max(0.0, min(1.0, ((px - ax) * vx + (py - ay) * vy) / vv))
    return math.hypot(px - (ax + t * vx), py - (ay + t * vy))


@numba.njit(cache=True)
def _closest_to_still_ufv(txy: np.ndarray, tn: np.ndarray, ux: float, uy: float, swept: bool) -> float:
    """How close any searcher came to the UFV at (ux, uy) while flying its polyline txy[i, :tn[i]]."""
    best = math.inf
    for i in range(txy.shape[0]):
        last = tn[i] - 1
        if swept:
            for k in range(last):
                best = min(best, _point_segment(ux, uy, txy[i, k, 0], txy[i, k, 1], txy[i, k + 1, 0],
                                                txy[i, k + 1, 1]))
        else:
            best = min(best, math.hypot(txy[i, last, 0] - ux, txy[i, last, 1] - uy))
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
def _first_contact(tt: np.ndarray, txy: np.ndarray, count: int, ux: float, uy: float, vx: float, vy: float,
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
def _polyline_at(tt: np.ndarray, txy: np.ndarray, count: int, t: float) -> tuple:
    """Position on the timed polyline at time t (clamped to its ends)."""
    for k in range(count - 1):
        if t <= tt[k + 1]:
            span = tt[k + 1] - tt[k]
            f = 0.0 if span <= 0.0 else (t - tt[k]) / span
            return txy[k, 0] + f * (txy[k + 1, 0] - txy[k, 0]), txy[k, 1] + f * (txy[k + 1, 1] - txy[k, 1])
    return txy[count - 1, 0], txy[count - 1, 1]


@numba.njit(cache=True)
def _roll_in(delta: float, p: np.ndarray) -> tuple:
    """Arc turn model: (roll-in distance, arc length flown, arc radius, angle turned) of one step."""
    step = p[SEARCHER_STEP]
    d = min(p[TURN_DELAY], step)
    r = p[TURN_RADIUS]
    arc = min(r * abs(delta), step - d)
    return d, arc, r, math.copysign(arc / r, delta)


@numba.njit(cache=True)
def _arc_point(x1: float, y1: float, h: float, r: float, turned: float, side: float) -> tuple:
    """The point reached after turning `turned` rad on a circle of radius r entered at (x1, y1), heading h."""
    return x1 + side * r * (math.sin(h + turned) - math.sin(h)), y1 + side * r * (math.cos(h) - math.cos(h + turned))


@numba.njit(cache=True)
def move_searcher(x: float, y: float, h: float, delta: float, p: np.ndarray, path: np.ndarray) -> tuple:
    """One decision step of one searcher; `path` (4, 2) receives its corners (start, roll-in end,
    arc end, end) for the paper rule's swept check. Returns (x, y, heading) at the end of the step.

    Instant turn: the paper's model. Arc: fly straight for the roll-in delay, turn on a circle
    of the aircraft's turn radius, then straight for the rest of the step (the JSBSim shape).
    """
    step = p[SEARCHER_STEP]
    path[0, 0], path[0, 1] = x, y
    if p[TURN_ARC] > 0.0 and delta != 0.0:
        d, arc, r, turned = _roll_in(delta, p)
        x1, y1 = x + d * math.cos(h), y + d * math.sin(h)
        x2, y2 = _arc_point(x1, y1, h, r, turned, 1.0 if delta > 0.0 else -1.0)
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


ARC_TOLERANCE_KM = 0.001  # most a chord may stray from the arc it stands for
MAX_CHORDS = 64
TRACK_POINTS = MAX_CHORDS + 3  # start, roll-in end, chords, end


@numba.njit(cache=True)
def arc_chords(r: float, turned: float) -> int:
    """Chords standing for an arc of radius r over `turned` rad: each strays <= r a^2 / 8 from the arc at
    the same instant (a = angle per chord), kept under ARC_TOLERANCE_KM where MAX_CHORDS allow."""
    if turned == 0.0:
        return 1
    per = math.sqrt(8.0 * ARC_TOLERANCE_KM / r)
    return min(MAX_CHORDS, max(1, int(math.ceil(abs(turned) / per))))


@numba.njit(cache=True)
def searcher_track(x: float, y: float, h: float, delta: float, p: np.ndarray, tt: np.ndarray,
                   txy: np.ndarray) -> tuple:
    """One decision step of one searcher as a timed polyline for the simultaneous rule.

    tt (TRACK_POINTS,) receives times as fractions of the step, txy (TRACK_POINTS, 2) positions; the
    searcher flies at constant speed, so time is distance flown / step. An arc is followed by chords
    (`arc_chords`). Returns (points, x, y, heading) with the same end as `move_searcher`.
    """
    step = p[SEARCHER_STEP]
    tt[0], txy[0, 0], txy[0, 1] = 0.0, x, y
    if p[TURN_ARC] > 0.0 and delta != 0.0:
        d, arc, r, turned = _roll_in(delta, p)
        side = 1.0 if delta > 0.0 else -1.0
        x1, y1 = x + d * math.cos(h), y + d * math.sin(h)
        tt[1], txy[1, 0], txy[1, 1] = d / step, x1, y1
        chords = arc_chords(r, turned)
        # points on the circle about (cx, cy), the radius vector turned chord by chord (one rotation each)
        cx, cy = x1 - side * r * math.sin(h), y1 + side * r * math.cos(h)
        sa, ca = math.sin(h), math.cos(h)
        sd, cd = math.sin(turned / chords), math.cos(turned / chords)
        for c in range(1, chords):
            sa, ca = sa * cd + ca * sd, ca * cd - sa * sd
            txy[1 + c, 0], txy[1 + c, 1] = cx + side * r * sa, cy - side * r * ca
            tt[1 + c] = (d + arc * c / chords) / step
        k = chords + 1  # the arc's end, exactly where move_searcher puts it
        txy[k, 0], txy[k, 1] = _arc_point(x1, y1, h, r, turned, side)
        tt[k] = (d + arc) / step
        h2 = h + turned
        rest = step - d - arc
        x3, y3 = txy[k, 0] + rest * math.cos(h2), txy[k, 1] + rest * math.sin(h2)
        tt[k + 1], txy[k + 1, 0], txy[k + 1, 1] = 1.0, x3, y3
        return k + 2, x3, y3, wrap(h2)
    h2 = wrap(h + delta)
    x3, y3 = x + step * math.cos(h2), y + step * math.sin(h2)
    tt[1], txy[1, 0], txy[1, 1] = 1.0, x3, y3
    return 2, x3, y3, h2


@numba.njit(cache=True)
def _ufv_leg(ux: float, uy: float, uh: float, dx: float, dy: float, sxy: np.ndarray, p: np.ndarray) -> tuple:
    """The UFV's next leg: (heading, end x, end y, arrived). Straight onto its destination when that is
    within one step, else along F_a + F_r of the searchers at sxy (n, 2); heading kept if the force is 0."""
    dd = math.hypot(dx - ux, dy - uy)
    if dd <= p[UFV_STEP]:
        return (math.atan2(dy - uy, dx - ux) if dd > 0.0 else uh), dx, dy, True
    fx, fy = ufv_force(ux, uy, dx, dy, sxy, p)
    if fx != 0.0 or fy != 0.0:
        uh = math.atan2(fy, fx)
    return uh, ux + p[UFV_STEP] * math.cos(uh), uy + p[UFV_STEP] * math.sin(uh), False


@numba.njit(cache=True)
def _failure(arrived: bool, nx: float, ny: float, t: int, p: np.ndarray) -> int:
    """Reached, escaped, timeout (in this order), or still running, after the UFV's leg."""
    if arrived and p[FAIL_REACHED] > 0.0:
        return REACHED
    if p[FAIL_ESCAPED] > 0.0 and math.hypot(nx, ny) > p[RADIUS] * (1.0 + 1e-12):
        return ESCAPED
    if t >= step_limit(p):
        return TIMEOUT
    return RUNNING


@numba.njit(cache=True)
def _close(b: int, tt: np.ndarray, txy: np.ndarray, tn: np.ndarray, sxy: np.ndarray, uxy: np.ndarray,
           uh: np.ndarray, dest: np.ndarray, t: np.ndarray, outcome: np.ndarray, p: np.ndarray) -> None:
    """The rest of episode b's step once its searchers have flown tracks (tt, txy, tn) to sxy[b].

    paper rule: the UFV re-steers at the END of the step, from the searchers' new positions, after a
    check of those positions against the UFV's old one; its leg is then checked against the
    searchers' new positions. simultaneous rule: the UFV re-steers at the START of the step, from the
    searchers' positions then (the tracks' first points), and everyone moves at once; a detection is the
    first instant their simultaneous distance is <= the radius, while the UFV is on its leg (a leg onto
    the destination ends there). On a detection the truth holds everyone's positions at that instant.
    Then reached, escaped, timeout. Success wins over any failure in the same step.
    """
    t[b] += 1
    ux, uy = uxy[b, 0], uxy[b, 1]
    detect = p[DETECT]
    if p[SIMULTANEOUS] > 0.0:
        uh[b], nx, ny, arrived = _ufv_leg(ux, uy, uh[b], dest[b, 0], dest[b, 1], txy[:, 0, :], p)
        vx, vy = p[UFV_STEP] * math.cos(uh[b]), p[UFV_STEP] * math.sin(uh[b])
        t_end = math.hypot(nx - ux, ny - uy) / p[UFV_STEP] if arrived else 1.0
        hit = math.inf
        for i in range(txy.shape[0]):
            hit = min(hit, _first_contact(tt[i], txy[i], tn[i], ux, uy, vx, vy, t_end, detect))
        if hit < math.inf:
            uxy[b, 0], uxy[b, 1] = ux + vx * hit, uy + vy * hit
            for i in range(txy.shape[0]):
                sxy[b, i, 0], sxy[b, i, 1] = _polyline_at(tt[i], txy[i], tn[i], hit)
            outcome[b] = SUCCESS
            return
    else:
        swept = p[SWEPT] > 0.0
        if p[CHECK_AFTER_SEARCHERS] > 0.0 and _closest_to_still_ufv(txy, tn, ux, uy, swept) <= detect:
            outcome[b] = SUCCESS
            return
        uh[b], nx, ny, arrived = _ufv_leg(ux, uy, uh[b], dest[b, 0], dest[b, 1], sxy[b], p)
        if _closest_to_still_searchers(sxy[b], ux, uy, nx, ny, swept) <= detect:
            uxy[b, 0], uxy[b, 1] = nx, ny
            outcome[b] = SUCCESS
            return
    uxy[b, 0], uxy[b, 1] = nx, ny
    outcome[b] = _failure(arrived, nx, ny, t[b], p)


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
    """Advance every running episode by one decision step of the kinematic world, in place.

    Each searcher turns by deltas[action] and flies its step (`move_searcher` corners for the paper
    rule, a timed `searcher_track` for the simultaneous one); `_close` does the rest. A searcher that
    starts farther from the UFV than both can fly in a step plus the radius cannot detect it in this
    step, so only its ends are kept (the same result, fewer points); if another searcher detects the
    UFV, its position at that instant is then taken from its full track.
    """
    n = sxy.shape[1]
    simultaneous = p[SIMULTANEOUS] > 0.0
    reach = p[SEARCHER_STEP] + p[UFV_STEP] + p[DETECT]
    tt = np.zeros((n, TRACK_POINTS))
    txy = np.empty((n, TRACK_POINTS, 2))
    tn = np.empty(n, np.int64)
    start = np.empty((n, 4))  # x, y, heading, delta of the searchers kept as ends only
    ends_only = np.zeros(n, np.bool_)
    for b in range(sxy.shape[0]):
        if outcome[b] != RUNNING:
            continue
        ux, uy = uxy[b, 0], uxy[b, 1]
        for i in range(n):
            x, y, h, delta = sxy[b, i, 0], sxy[b, i, 1], sh[b, i], deltas[actions[b, i]]
            if not simultaneous:
                tn[i] = 4
                sxy[b, i, 0], sxy[b, i, 1], sh[b, i] = move_searcher(x, y, h, delta, p, txy[i])
            elif math.hypot(x - ux, y - uy) > reach:
                ends_only[i] = True
                start[i, 0], start[i, 1], start[i, 2], start[i, 3] = x, y, h, delta
                sxy[b, i, 0], sxy[b, i, 1], sh[b, i] = move_searcher(x, y, h, delta, p, txy[i])
                tn[i] = 2
                tt[i, 1], txy[i, 1, 0], txy[i, 1, 1] = 1.0, sxy[b, i, 0], sxy[b, i, 1]
            else:
                ends_only[i] = False
                tn[i], sxy[b, i, 0], sxy[b, i, 1], sh[b, i] = searcher_track(x, y, h, delta, p, tt[i], txy[i])
        _close(b, tt, txy, tn, sxy, uxy, uh, dest, t, outcome, p)
        if simultaneous and outcome[b] == SUCCESS:
            hit = math.hypot(uxy[b, 0] - ux, uxy[b, 1] - uy) / p[UFV_STEP]
            for i in range(n):
                if ends_only[i]:
                    tn[i] = searcher_track(start[i, 0], start[i, 1], start[i, 2], start[i, 3], p, tt[i], txy[i])[0]
                    sxy[b, i, 0], sxy[b, i, 1] = _polyline_at(tt[i], txy[i], tn[i], hit)


@numba.njit(cache=True)
def step_flown(
    track_t: np.ndarray,
    track_xy: np.ndarray,
    track_n: np.ndarray,
    heading_end: np.ndarray,
    sxy: np.ndarray,
    sh: np.ndarray,
    uxy: np.ndarray,
    uh: np.ndarray,
    dest: np.ndarray,
    t: np.ndarray,
    outcome: np.ndarray,
    p: np.ndarray,
) -> None:
    """As `step`, for searchers whose step was flown elsewhere (JSBSim aircraft, a held MAVLink vehicle).

    track_t (B, n, m) times as fractions of the step, track_xy (B, n, m, 2) positions (km), track_n
    (B, n) points used, heading_end (B, n) each searcher's heading at the end of the step (rad).
    """
    for b in range(sxy.shape[0]):
        if outcome[b] != RUNNING:
            continue
        for i in range(sxy.shape[1]):
            last = track_n[b, i] - 1
            sxy[b, i, 0], sxy[b, i, 1] = track_xy[b, i, last, 0], track_xy[b, i, last, 1]
            sh[b, i] = heading_end[b, i]
        _close(b, track_t[b], track_xy[b], track_n[b], sxy, uxy, uh, dest, t, outcome, p)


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
