"""Flight in a moving air mass: the wind triangle and turns flown in the air, as compiled kernels.

Why: an aircraft in wind holds its commanded GROUND TRACK at its airspeed (the JSBSim autopilot does): it
crabs into the wind, so its ground speed depends on the track, and a turn is a circle in the air that the
wind carries along. The still-air kernels (`physics`) stay as they are; these run only when
`PhysicsParams.windy` or `turbulent` is set.

Units: km per decision step for speeds and the wind (w), times as fractions of the step, math angles.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from aerosurv_fdm.geodesy import wrap_pi
from aerosurv_fdm.world.params import PhysicsParams

ARC_TOLERANCE_KM = 0.001  # most a chord may stray from the arc it stands for
MAX_CHORDS = 64
TRACK_POINTS = MAX_CHORDS + 3  # start, roll-in end, chords, end


@numba.njit(cache=True)
def arc_chords(r: float, turned: float) -> int:
    """Chords standing for an arc of radius r over `turned` rad: each strays <= r a^2 / 8 from the arc at
    the same instant (a = angle per chord), kept under ARC_TOLERANCE_KM where MAX_CHORDS allow (the wind
    moves chord ends and arc alike, so the bound holds in wind too)."""
    if turned == 0.0:
        return 1
    per = math.sqrt(8.0 * ARC_TOLERANCE_KM / r)
    return min(MAX_CHORDS, max(1, int(math.ceil(abs(turned) / per))))


@numba.njit(cache=True)
def _crab_unit(ch: float, sh: float, wx: float, wy: float, air: float) -> tuple:
    """`crab` for the track of unit vector (ch, sh)."""
    cross = -wx * sh + wy * ch
    ac = -max(-air, min(air, cross))
    al = math.sqrt(air * air - ac * ac)
    return al * ch - ac * sh, al * sh + ac * ch


@numba.njit(cache=True)
def crab(h: float, wx: float, wy: float, air: float) -> tuple:
    """Air velocity (ax, ay) that holds ground track h at airspeed `air` in wind (wx, wy): the crosswind is
    cancelled (as far as the airspeed allows; beyond, the aircraft heads straight into it and drifts)."""
    return _crab_unit(math.cos(h), math.sin(h), wx, wy, air)


@numba.njit(cache=True)
def ground_velocity(h: float, wx: float, wy: float, air: float) -> tuple:
    """Ground velocity (vx, vy) of an aircraft holding track h at airspeed `air` in wind (wx, wy)."""
    ax, ay = crab(h, wx, wy, air)
    return ax + wx, ay + wy


@numba.njit(cache=True)
def _air_turn(d: float, delta: float) -> float:
    """The air heading change d (wrapped to +-pi), taken the way `delta` turns the track."""
    if d * delta < 0.0:
        d += math.copysign(2.0 * math.pi, delta)
    return d


@numba.njit(cache=True)
def wind_track(x: float, y: float, h: float, delta: float, wx: float, wy: float, p: PhysicsParams,
               tt: np.ndarray, txy: np.ndarray, chords: bool) -> tuple:
    """One decision step of a searcher holding ground tracks in wind, as a timed polyline (true times).

    Straight: on track h + delta at the wind triangle's ground speed (the paper's instant turn, or no turn).
    Arc: the roll-in on the old track, then the air heading turns at the bank's rate (a circle of the turn
    radius in the air, carried by the wind) from the crab of the old track to the crab of the new one,
    then straight on the new track. With `chords` the arc is followed by chords (`arc_chords`),
    else only its end is kept (the paper rule's corners); the end is the same either way.
    Returns (points, x, y, ground track at the end).
    """
    air = p.searcher_step
    tt[0], txy[0, 0], txy[0, 1] = 0.0, x, y
    h2 = h + delta
    if not (p.turn_arc and delta != 0.0):
        vx, vy = ground_velocity(h2, wx, wy, air)
        tt[1], txy[1, 0], txy[1, 1] = 1.0, x + vx, y + vy
        return 2, x + vx, y + vy, wrap_pi(h2)
    r = p.turn_radius
    d = min(p.turn_delay, air)
    t1 = d / air
    ax0, ay0 = crab(h, wx, wy, air)
    x1, y1 = x + (ax0 + wx) * t1, y + (ay0 + wy) * t1
    tt[1], txy[1, 0], txy[1, 1] = t1, x1, y1
    ax1, ay1 = crab(h2, wx, wy, air)
    c0, s0 = ax0 / air, ay0 / air  # cos, sin of the air heading on the old track (no atan2 needed)
    dpsi = _air_turn(math.atan2(c0 * ay1 - s0 * ax1, c0 * ax1 + s0 * ay1), delta)
    arc = min(r * abs(dpsi), air - d)
    complete = arc == r * abs(dpsi)
    turned = dpsi if complete else math.copysign(arc / r, dpsi)
    side = 1.0 if dpsi > 0.0 else -1.0
    k = 2
    if chords:
        pieces = arc_chords(r, turned)
        # points on the air circle about (cx, cy), the radius vector turned chord by chord (one rotation
        # each), each carried by the air for the time since the roll-in's end
        cx, cy = x1 - side * r * s0, y1 + side * r * c0
        sa, ca = s0, c0
        sd, cd = math.sin(turned / pieces), math.cos(turned / pieces)
        for c in range(1, pieces):
            sa, ca = sa * cd + ca * sd, ca * cd - sa * sd
            drift = arc * c / pieces / air
            txy[k, 0], txy[k, 1] = cx + side * r * sa + wx * drift, cy - side * r * ca + wy * drift
            tt[k] = t1 + drift
            k += 1
    if complete:  # the air heading at the arc's end is the new track's crab
        c2, s2 = ax1 / air, ay1 / air
    else:
        c2, s2 = math.cos(turned), math.sin(turned)
        c2, s2 = c0 * c2 - s0 * s2, s0 * c2 + c0 * s2
    t2 = (d + arc) / air
    x2 = x1 + side * r * (s2 - s0) + wx * (t2 - t1)
    y2 = y1 + side * r * (c0 - c2) + wy * (t2 - t1)
    tt[k], txy[k, 0], txy[k, 1] = t2, x2, y2
    if not complete:  # the step ended inside the turn: the track the air heading reached
        return k + 1, x2, y2, math.atan2(air * s2 + wy, air * c2 + wx)
    rest = 1.0 - t2
    x3, y3 = x2 + (ax1 + wx) * rest, y2 + (ay1 + wy) * rest
    tt[k + 1], txy[k + 1, 0], txy[k + 1, 1] = 1.0, x3, y3
    return k + 2, x3, y3, wrap_pi(h2)


@numba.njit(cache=True)
def ufv_leg_wind(ux: float, uy: float, uh: float, dx: float, dy: float, fx: float, fy: float, wx: float,
                 wy: float, p: PhysicsParams) -> tuple:
    """The UFV's next leg in wind: (track, ground vx, vy per step, end x, end y, arrived). It holds the track
    of the force (fx, fy) (kept if the force is 0) at its airspeed; straight onto its destination, ending
    there, when its ground speed on that bearing reaches it within the step."""
    air = p.ufv_step
    ex, ey = dx - ux, dy - uy
    dd = math.hypot(ex, ey)
    if dd > 0.0:
        ax, ay = _crab_unit(ex / dd, ey / dd, wx, wy, air)
        vx, vy = ax + wx, ay + wy
        if dd <= math.hypot(vx, vy):
            return math.atan2(ey, ex), vx, vy, dx, dy, True
    else:
        vx, vy = ground_velocity(uh, wx, wy, air)
        return uh, vx, vy, dx, dy, True
    f = math.hypot(fx, fy)
    if f > 0.0:
        uh = math.atan2(fy, fx)
        ax, ay = _crab_unit(fx / f, fy / f, wx, wy, air)
        vx, vy = ax + wx, ay + wy
    else:
        vx, vy = ground_velocity(uh, wx, wy, air)
    return uh, vx, vy, ux + vx, uy + vy, False
