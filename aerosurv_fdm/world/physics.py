"""The paper's kinematics as compiled kernels over a batch of episodes: the searchers' moves and the step.

Why: this is the one implementation of the searcher moves (instant or arc turns) and of the order in
which a step applies the UFV force law, detection and the outcome rules (`rules`) and the episode cap.
The batched `KinematicWorld` calls it with thousands of episodes at once, the learner from inside its
compiled training loop with a batch of one, and `JsbsimWorld` with the tracks its aircraft flew
(`step_flown`), so every backend and learner applies the same step rule.

Every kernel takes the mission's physics as a `PhysicsParams` record (`params.physics_params`).
Arrays: B episodes, n searchers; km, rad, math angles (CCW from +x).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from aerosurv_fdm.geodesy import wrap_pi
from aerosurv_fdm.world.params import PhysicsParams
from aerosurv_fdm.world.rules import (
    RUNNING,
    SUCCESS,
    closest_to_still_searchers,
    closest_to_still_ufv,
    failure,
    first_contact,
    polyline_at,
    ufv_leg,
)


@numba.njit(cache=True)
def _roll_in(delta: float, p: PhysicsParams) -> tuple:
    """Arc turn model: (roll-in distance, arc length flown, arc radius, angle turned) of one step."""
    step = p.searcher_step
    d = min(p.turn_delay, step)
    r = p.turn_radius
    arc = min(r * abs(delta), step - d)
    return d, arc, r, math.copysign(arc / r, delta)


@numba.njit(cache=True)
def _arc_point(x1: float, y1: float, h: float, r: float, turned: float, side: float) -> tuple:
    """The point reached after turning `turned` rad on a circle of radius r entered at (x1, y1), heading h."""
    return x1 + side * r * (math.sin(h + turned) - math.sin(h)), y1 + side * r * (math.cos(h) - math.cos(h + turned))


@numba.njit(cache=True)
def move_searcher(x: float, y: float, h: float, delta: float, p: PhysicsParams, path: np.ndarray) -> tuple:
    """One decision step of one searcher; `path` (4, 2) receives its corners (start, roll-in end,
    arc end, end) for the paper rule's swept check. Returns (x, y, heading) at the end of the step.

    Instant turn: the paper's model. Arc: fly straight for the roll-in delay, turn on a circle
    of the aircraft's turn radius, then straight for the rest of the step (the JSBSim shape).
    """
    step = p.searcher_step
    path[0, 0], path[0, 1] = x, y
    if p.turn_arc and delta != 0.0:
        d, arc, r, turned = _roll_in(delta, p)
        x1, y1 = x + d * math.cos(h), y + d * math.sin(h)
        x2, y2 = _arc_point(x1, y1, h, r, turned, 1.0 if delta > 0.0 else -1.0)
        h2 = h + turned
        rest = step - d - arc
        x3, y3 = x2 + rest * math.cos(h2), y2 + rest * math.sin(h2)
        path[1, 0], path[1, 1] = x1, y1
        path[2, 0], path[2, 1] = x2, y2
        path[3, 0], path[3, 1] = x3, y3
        return x3, y3, wrap_pi(h2)
    h2 = wrap_pi(h + delta)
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
def searcher_track(x: float, y: float, h: float, delta: float, p: PhysicsParams, tt: np.ndarray,
                   txy: np.ndarray) -> tuple:
    """One decision step of one searcher as a timed polyline for the simultaneous rule.

    tt (TRACK_POINTS,) receives times as fractions of the step, txy (TRACK_POINTS, 2) positions; the
    searcher flies at constant speed, so time is distance flown / step. An arc is followed by chords
    (`arc_chords`). Returns (points, x, y, heading) with the same end as `move_searcher`.
    """
    step = p.searcher_step
    tt[0], txy[0, 0], txy[0, 1] = 0.0, x, y
    if p.turn_arc and delta != 0.0:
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
        return k + 2, x3, y3, wrap_pi(h2)
    h2 = wrap_pi(h + delta)
    x3, y3 = x + step * math.cos(h2), y + step * math.sin(h2)
    tt[1], txy[1, 0], txy[1, 1] = 1.0, x3, y3
    return 2, x3, y3, h2


@numba.njit(cache=True)
def _close(b: int, tt: np.ndarray, txy: np.ndarray, tn: np.ndarray, sxy: np.ndarray, uxy: np.ndarray,
           uh: np.ndarray, dest: np.ndarray, t: np.ndarray, outcome: np.ndarray, p: PhysicsParams) -> None:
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
    detect = p.detect
    if p.simultaneous:
        uh[b], nx, ny, arrived = ufv_leg(ux, uy, uh[b], dest[b, 0], dest[b, 1], txy[:, 0, :], p)
        vx, vy = p.ufv_step * math.cos(uh[b]), p.ufv_step * math.sin(uh[b])
        t_end = math.hypot(nx - ux, ny - uy) / p.ufv_step if arrived else 1.0
        hit = math.inf
        for i in range(txy.shape[0]):
            hit = min(hit, first_contact(tt[i], txy[i], tn[i], ux, uy, vx, vy, t_end, detect))
        if hit < math.inf:
            uxy[b, 0], uxy[b, 1] = ux + vx * hit, uy + vy * hit
            for i in range(txy.shape[0]):
                sxy[b, i, 0], sxy[b, i, 1] = polyline_at(tt[i], txy[i], tn[i], hit)
            outcome[b] = SUCCESS
            return
    else:
        swept = p.swept
        if p.check_after_searchers and closest_to_still_ufv(txy, tn, ux, uy, swept) <= detect:
            outcome[b] = SUCCESS
            return
        uh[b], nx, ny, arrived = ufv_leg(ux, uy, uh[b], dest[b, 0], dest[b, 1], sxy[b], p)
        if closest_to_still_searchers(sxy[b], ux, uy, nx, ny, swept) <= detect:
            uxy[b, 0], uxy[b, 1] = nx, ny
            outcome[b] = SUCCESS
            return
    uxy[b, 0], uxy[b, 1] = nx, ny
    outcome[b] = failure(arrived, nx, ny, t[b], p)


@numba.njit(cache=True)
def step(sxy: np.ndarray, sh: np.ndarray, actions: np.ndarray, deltas: np.ndarray, uxy: np.ndarray, uh: np.ndarray,
         dest: np.ndarray, t: np.ndarray, outcome: np.ndarray, p: PhysicsParams) -> None:
    """Advance every running episode by one decision step of the kinematic world, in place.

    Each searcher turns by deltas[action] and flies its step (`move_searcher` corners for the paper
    rule, a timed `searcher_track` for the simultaneous one); `_close` does the rest. A searcher that
    starts farther from the UFV than both can fly in a step plus the radius cannot detect it in this
    step, so only its ends are kept (the same result, fewer points); if another searcher detects the
    UFV, its position at that instant is then taken from its full track.
    """
    n = sxy.shape[1]
    simultaneous = p.simultaneous
    reach = p.searcher_step + p.ufv_step + p.detect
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
            hit = math.hypot(uxy[b, 0] - ux, uxy[b, 1] - uy) / p.ufv_step
            for i in range(n):
                if ends_only[i]:
                    tn[i] = searcher_track(start[i, 0], start[i, 1], start[i, 2], start[i, 3], p, tt[i], txy[i])[0]
                    sxy[b, i, 0], sxy[b, i, 1] = polyline_at(tt[i], txy[i], tn[i], hit)


@numba.njit(cache=True)
def step_flown(track_t: np.ndarray, track_xy: np.ndarray, track_n: np.ndarray, heading_end: np.ndarray,
               sxy: np.ndarray, sh: np.ndarray, uxy: np.ndarray, uh: np.ndarray, dest: np.ndarray, t: np.ndarray,
               outcome: np.ndarray, p: PhysicsParams) -> None:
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
