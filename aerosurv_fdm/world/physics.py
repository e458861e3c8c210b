"""The paper's kinematics as compiled kernels over a batch of episodes: the searchers' moves and the step.

Why: this is the one implementation of the searcher moves (instant or arc turns) and of the order in
which a step applies the UFV force law, detection and the outcome rules (`rules`) and the episode cap.
The batched `KinematicWorld` calls it with thousands of episodes at once, the learner from inside its
compiled training loop with a batch of one, and `JsbsimWorld` with the tracks its aircraft flew
(`step_flown`), so every backend and learner applies the same step rule.

Every kernel takes the mission's physics as a `PhysicsParams` record (`params.physics_params`), and the
step kernels each episode's conditions as an `EpisodeConditions` record (`params.episode_conditions`).
Operating conditions, applied here so that every world and learner applies them alike:
  * wind: the legs of `airmass` (ground tracks held at airspeed, turns flown in the air mass), the UFV too;
  * turbulence: each leg's end perturbed by seeded normals of 1-sigma PhysicsParams.turb_* (along the
    track, across it, and the track itself);
  * command loss: a lost command turns 0 for that step (the searcher holds its course);
  * attrition: at the first step start with t >= its loss time a searcher is lost (Truth.searcher_alive
    False): it stays where it is, and neither detects nor repels the UFV; its actions are ignored;
  * searcher_pd: a searcher may miss, in one step, a UFV it came within the radius of (one draw per step).
Arrays: B episodes, n searchers; km, rad, math angles (CCW from +x).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from aerosurv_fdm.geodesy import wrap_pi
from aerosurv_fdm.world.airmass import TRACK_POINTS, arc_chords, ufv_leg_wind, wind_track
from aerosurv_fdm.world.chance import (
    command_lost,
    detection_missed,
    loss_time_steps,
    turbulence_key,
    turbulence_normals,
)
from aerosurv_fdm.world.params import EpisodeConditions, PhysicsParams
from aerosurv_fdm.world.rules import (
    RUNNING,
    SUCCESS,
    closest_to_still_searchers,
    closest_to_still_ufv,
    failure,
    first_contact,
    polyline_at,
    ufv_force,
    ufv_leg,
)

__all__ = ["TRACK_POINTS", "arc_chords", "move_searcher", "searcher_track", "step", "step_flown"]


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
def _begin(b: int, t: np.ndarray, p: PhysicsParams, c: EpisodeConditions, sees: np.ndarray) -> None:
    """Start of episode b's step: searchers lost by now leave it; `sees` (n,) gets who may detect in it."""
    live = c.alive[b]
    for i in range(live.shape[0]):
        if p.attrition > 0.0 and live[i] and t[b] >= loss_time_steps(c.seed, c.index[b], i, p.attrition):
            live[i] = False
        sees[i] = live[i] and not detection_missed(c.seed, c.index[b], t[b], i, p.searcher_pd)


@numba.njit(cache=True)
def _ufv_move(ux: float, uy: float, uh: float, dx: float, dy: float, repel: np.ndarray, cmd: float, wx: float,
              wy: float, p: PhysicsParams) -> tuple:
    """The UFV's leg: (heading, ground vx, vy per step, end x, end y, arrived). It flies the commanded heading
    `cmd` (a learned evader), or, when cmd is NaN, the force law of the searchers at `repel` (n, 2)."""
    if p.windy:
        if cmd == cmd:  # not NaN
            fx, fy = math.cos(cmd), math.sin(cmd)
        else:
            fx, fy = ufv_force(ux, uy, dx, dy, repel, p)
        return ufv_leg_wind(ux, uy, uh, dx, dy, fx, fy, wx, wy, p)
    h, nx, ny, arrived = ufv_leg(ux, uy, uh, dx, dy, repel, cmd, p)
    return h, p.ufv_step * math.cos(h), p.ufv_step * math.sin(h), nx, ny, arrived


@numba.njit(cache=True)
def _close(b: int, tt: np.ndarray, txy: np.ndarray, tn: np.ndarray, sxy: np.ndarray, uxy: np.ndarray,
           uh: np.ndarray, dest: np.ndarray, t: np.ndarray, outcome: np.ndarray, p: PhysicsParams,
           c: EpisodeConditions, sees: np.ndarray) -> float:
    """The rest of episode b's step once its searchers have flown tracks (tt, txy, tn) to sxy[b].

    paper rule: the UFV re-steers at the END of the step, from the searchers' new positions, after a
    check of those positions against the UFV's old one; its leg is then checked against the
    searchers' new positions. simultaneous rule: the UFV re-steers at the START of the step, from the
    searchers' positions then (the tracks' first points), and everyone moves at once; a detection is the
    first instant their simultaneous distance is <= the radius, while the UFV is on its leg (a leg onto
    the destination ends there). On a detection the truth holds everyone's positions at that instant.
    Then reached, escaped, timeout. Success wins over any failure in the same step. Only the searchers
    in `sees` detect, only live ones repel. Returns the detection's time in the step (-1.0: none).
    A UFV with a commanded heading (EpisodeConditions.ufv_command, a learned evader) flies it instead of
    the force law, at the same point of the step; the evader chose it at the step's START from what it saw
    then, so under the paper rule it does not see the searchers' moves of the step that the force law
    re-steers from (docs/evasion.md).
    """
    t[b] += 1
    ux, uy = uxy[b, 0], uxy[b, 1]
    detect = p.detect
    live = c.alive[b]
    f_start, f_end = txy[:, 0, :], sxy[b]  # who repels: the live searchers (copies only once one is lost)
    if p.attrition > 0.0 and not live.all():
        lives = np.flatnonzero(live)
        f_start, f_end = txy[lives, 0, :], sxy[b][lives]
    wx, wy = c.wind[b, 0], c.wind[b, 1]
    cmd = c.ufv_command[b]
    if p.simultaneous:
        uh[b], vx, vy, nx, ny, arrived = _ufv_move(ux, uy, uh[b], dest[b, 0], dest[b, 1], f_start, cmd, wx, wy, p)
        speed = math.hypot(vx, vy) if p.windy else p.ufv_step
        t_end = math.hypot(nx - ux, ny - uy) / speed if arrived else 1.0
        hit = math.inf
        for i in range(txy.shape[0]):
            if sees[i]:
                hit = min(hit, first_contact(tt[i], txy[i], tn[i], ux, uy, vx, vy, t_end, detect))
        if hit < math.inf:
            uxy[b, 0], uxy[b, 1] = ux + vx * hit, uy + vy * hit
            for i in range(txy.shape[0]):
                if live[i]:
                    sxy[b, i, 0], sxy[b, i, 1] = polyline_at(tt[i], txy[i], tn[i], hit)
            outcome[b] = SUCCESS
            return hit
    else:
        swept = p.swept
        if p.check_after_searchers and closest_to_still_ufv(txy, tn, ux, uy, swept, sees) <= detect:
            outcome[b] = SUCCESS
            return 0.0
        uh[b], _, _, nx, ny, arrived = _ufv_move(ux, uy, uh[b], dest[b, 0], dest[b, 1], f_end, cmd, wx, wy, p)
        if closest_to_still_searchers(sxy[b], ux, uy, nx, ny, swept, sees) <= detect:
            uxy[b, 0], uxy[b, 1] = nx, ny
            outcome[b] = SUCCESS
            return 1.0
    uxy[b, 0], uxy[b, 1] = nx, ny
    outcome[b] = failure(arrived, nx, ny, t[b], p)
    return -1.0


@numba.njit(cache=True)
def _kick(step_key: np.uint64, i: int, p: PhysicsParams) -> tuple:
    """Searcher i's turbulent perturbation of a step: (along km, across km, track rad); zeros in calm air."""
    if not p.turbulent:
        return 0.0, 0.0, 0.0
    za, zc, zh = turbulence_normals(step_key, i)
    return p.turb_along * za, p.turb_cross * zc, p.turb_track * zh


@numba.njit(cache=True)
def _leg(x: float, y: float, h: float, delta: float, wx: float, wy: float, kick: tuple, p: PhysicsParams,
         tt: np.ndarray, txy: np.ndarray, near: bool) -> tuple:
    """A leg in wind (`airmass.wind_track`) with its end moved by `kick` (along, across the end track, and
    the track itself): the timed polyline (all points when `near`, else its corners) and
    (points, end x, end y, end track, end track before the kick: the course held)."""
    k, x3, y3, h3 = wind_track(x, y, h, delta, wx, wy, p, tt, txy, near)
    if not p.turbulent:
        return k, x3, y3, h3, h3
    ea, ec, eh = kick
    txy[k - 1, 0] = x3 + ea * math.cos(h3) - ec * math.sin(h3)
    txy[k - 1, 1] = y3 + ea * math.sin(h3) + ec * math.cos(h3)
    return k, txy[k - 1, 0], txy[k - 1, 1], wrap_pi(h3 + eh), h3


@numba.njit(cache=True)
def step(sxy: np.ndarray, sh: np.ndarray, actions: np.ndarray, deltas: np.ndarray, uxy: np.ndarray, uh: np.ndarray,
         dest: np.ndarray, t: np.ndarray, outcome: np.ndarray, p: PhysicsParams, c: EpisodeConditions) -> None:
    """Advance every running episode by one decision step of the kinematic world, in place.

    Each searcher turns by deltas[action] (0 if its command is lost) and flies its step
    (`move_searcher` corners for the paper rule, a timed `searcher_track` for the simultaneous one; in wind
    or turbulence `_leg`); `_close` does the rest. A searcher that starts farther from the UFV than
    both can fly in a step (relative to the air, which carries both alike) plus its turbulent kick plus the
    radius cannot detect it in this step, so only its ends are kept (the same result, fewer points); if
    another searcher detects the UFV, its position at that instant is then taken from its full track.
    """
    n = sxy.shape[1]
    simultaneous = p.simultaneous
    reach = p.searcher_step + p.ufv_step + p.detect
    moved = p.windy or p.turbulent
    tt = np.zeros((n, TRACK_POINTS))
    txy = np.empty((n, TRACK_POINTS, 2))
    tn = np.empty(n, np.int64)
    start = np.empty((n, 6))  # x, y, heading, delta, end x, end y of the searchers kept as ends only
    ends_only = np.zeros(n, np.bool_)
    sees = np.ones(n, np.bool_)
    for b in range(sxy.shape[0]):
        if outcome[b] != RUNNING:
            continue
        ux, uy = uxy[b, 0], uxy[b, 1]
        if p.attrition > 0.0 or p.searcher_pd < 1.0:
            _begin(b, t, p, c, sees)
        step_key = turbulence_key(c.seed, c.index[b], t[b]) if p.turbulent else np.uint64(0)
        for i in range(n):
            ends_only[i] = False
            if p.attrition > 0.0 and not c.alive[b, i]:
                continue
            x, y, h, delta = sxy[b, i, 0], sxy[b, i, 1], sh[b, i], deltas[actions[b, i]]
            if p.command_loss > 0.0 and command_lost(c.seed, c.index[b], t[b], i, p.command_loss):
                delta = 0.0
            if moved:
                if p.turbulent:  # turn from the commanded course, not from the track the gusts left
                    h = c.course[b, i]
                kick = _kick(step_key, i, p)
                far = simultaneous and math.hypot(x - ux, y - uy) > reach + math.hypot(kick[0], kick[1])
                k, sxy[b, i, 0], sxy[b, i, 1], sh[b, i], c.course[b, i] = _leg(
                    x, y, h, delta, c.wind[b, 0], c.wind[b, 1], kick, p, tt[i], txy[i], simultaneous and not far)
                tn[i] = k
                if far:
                    ends_only[i] = True
                    start[i, 0], start[i, 1], start[i, 2], start[i, 3] = x, y, h, delta
                    start[i, 4], start[i, 5] = sxy[b, i, 0], sxy[b, i, 1]
                    tn[i] = 2
                    tt[i, 1], txy[i, 1, 0], txy[i, 1, 1] = 1.0, sxy[b, i, 0], sxy[b, i, 1]
                elif not simultaneous:
                    for j in range(k, 4):
                        txy[i, j, 0], txy[i, j, 1] = sxy[b, i, 0], sxy[b, i, 1]
                    tn[i] = 4
            elif not simultaneous:
                tn[i] = 4
                sxy[b, i, 0], sxy[b, i, 1], sh[b, i] = move_searcher(x, y, h, delta, p, txy[i])
            elif math.hypot(x - ux, y - uy) > reach:
                ends_only[i] = True
                start[i, 0], start[i, 1], start[i, 2], start[i, 3] = x, y, h, delta
                sxy[b, i, 0], sxy[b, i, 1], sh[b, i] = move_searcher(x, y, h, delta, p, txy[i])
                tn[i] = 2
                tt[i, 1], txy[i, 1, 0], txy[i, 1, 1] = 1.0, sxy[b, i, 0], sxy[b, i, 1]
            else:
                tn[i], sxy[b, i, 0], sxy[b, i, 1], sh[b, i] = searcher_track(x, y, h, delta, p, tt[i], txy[i])
        hit = _close(b, tt, txy, tn, sxy, uxy, uh, dest, t, outcome, p, c, sees)
        if simultaneous and outcome[b] == SUCCESS:
            if not p.windy:
                hit = math.hypot(uxy[b, 0] - ux, uxy[b, 1] - uy) / p.ufv_step
            for i in range(n):
                if not ends_only[i]:
                    continue
                x, y, h, delta = start[i, 0], start[i, 1], start[i, 2], start[i, 3]
                if moved:
                    tn[i] = wind_track(x, y, h, delta, c.wind[b, 0], c.wind[b, 1], p, tt[i], txy[i], True)[0]
                    txy[i, tn[i] - 1, 0], txy[i, tn[i] - 1, 1] = start[i, 4], start[i, 5]
                else:
                    tn[i] = searcher_track(x, y, h, delta, p, tt[i], txy[i])[0]
                sxy[b, i, 0], sxy[b, i, 1] = polyline_at(tt[i], txy[i], tn[i], hit)


@numba.njit(cache=True)
def step_flown(track_t: np.ndarray, track_xy: np.ndarray, track_n: np.ndarray, heading_end: np.ndarray,
               sxy: np.ndarray, sh: np.ndarray, uxy: np.ndarray, uh: np.ndarray, dest: np.ndarray, t: np.ndarray,
               outcome: np.ndarray, p: PhysicsParams, c: EpisodeConditions) -> None:
    """As `step`, for searchers whose step was flown elsewhere (JSBSim aircraft, a held MAVLink vehicle).

    track_t (B, n, m) times as fractions of the step, track_xy (B, n, m, 2) positions (km), track_n
    (B, n) points used, heading_end (B, n) each searcher's heading at the end of the step (rad). Wind and
    turbulence are in the flown tracks (the UFV gets the wind here), command loss in the commands the
    caller flew; attrition and searcher_pd apply here: a lost searcher keeps its position in sxy.
    """
    sees = np.ones(sxy.shape[1], np.bool_)
    for b in range(sxy.shape[0]):
        if outcome[b] != RUNNING:
            continue
        if p.attrition > 0.0 or p.searcher_pd < 1.0:
            _begin(b, t, p, c, sees)
        for i in range(sxy.shape[1]):
            if p.attrition > 0.0 and not c.alive[b, i]:
                continue
            last = track_n[b, i] - 1
            sxy[b, i, 0], sxy[b, i, 1] = track_xy[b, i, last, 0], track_xy[b, i, last, 1]
            sh[b, i] = heading_end[b, i]
        _close(b, track_t[b], track_xy[b], track_n[b], sxy, uxy, uh, dest, t, outcome, p, c, sees)
