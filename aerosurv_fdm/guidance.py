"""Guidance laws for a searcher the policy is not flying: the course that flies it onto an orbit, from where it is.

Why one world-agnostic module: an operator's RTL, LOITER, CIRCLE or "go to" must be the same manoeuvre
in both worlds. JSBSim asks `Orbit.heading` for a course at every sample and hands it to its autopilot;
the kinematic world flies the same law as a kinematic leg (`fly`), with the bank limited as the
autopilot limits it, and checks detection along that leg like along any other.

The law is a vector field around a circle (centre c, radius r, direction): at distance d from c and
bearing gamma from c, the heading is the circle's tangent bent inward by atan(K (d - r) / r). Far
away it points at the centre, so "go home" needs no separate leg; on the circle it is the tangent;
inside it points outward. The distance to the centre falls monotonically while d > r.

Plane coordinates as everywhere: km, x east, y north, headings in rad counter-clockwise from +x.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from aerosurv_fdm.geodesy import wrap_pi
from aerosurv_fdm.turns import K_TRACK, turn_radius_km, turn_rate

K_ORBIT = 2.0  # inward bend per relative radius error (1: gentle spiral in; larger: tighter capture)


@dataclass(frozen=True)
class Orbit:
    """A circle to fly: centre (km), radius (km), and the sense of flight."""

    cx: float
    cy: float
    radius_km: float
    clockwise: bool = True

    def heading(self, x: float, y: float) -> float:
        """The plane heading (rad) the law asks for at (x, y)."""
        dx, dy = x - self.cx, y - self.cy
        d = math.hypot(dx, dy)
        gamma = math.atan2(dy, dx) if d > 0.0 else 0.0
        bend = math.atan(K_ORBIT * (d - self.radius_km) / self.radius_km)
        h = gamma - math.pi / 2.0 - bend if self.clockwise else gamma + math.pi / 2.0 + bend
        return wrap_pi(h)


def loiter(x: float, y: float, radius_m: float) -> Orbit:
    """ArduPlane LOITER / RTL geometry: a circle about (x, y); a negative radius flies it counter-clockwise."""
    return Orbit(x, y, abs(radius_m) / 1000.0, clockwise=radius_m >= 0.0)


def circle(x: float, y: float, heading: float, speed_ms: float, roll_limit_deg: float) -> Orbit:
    """ArduPlane CIRCLE: a right turn at a third of the roll limit, entered from the present heading."""
    r = turn_radius_km(speed_ms, roll_limit_deg / 3.0)
    return Orbit(x + r * math.sin(heading), y - r * math.cos(heading), r, clockwise=True)


def fly(
    orbit: Orbit, x: float, y: float, h: float, speed_ms: float, bank_limit_deg: float, seconds: float,
    sub_s: float = 2.0,
) -> tuple[np.ndarray, np.ndarray, float]:
    """Fly the law for `seconds` as a kinematic aircraft: (times s (m,), positions km (m, 2), end heading).

    The follower banks k_track x heading error, up to the bank limit, and turns at g tan(bank) / v:
    the autopilot's track loop without its roll dynamics.
    """
    m = max(1, math.ceil(seconds / sub_s - 1e-9))
    dt = seconds / m
    step_km = speed_ms * dt / 1000.0
    limit = math.radians(bank_limit_deg)
    t = np.linspace(0.0, seconds, m + 1)
    xy = np.empty((m + 1, 2))
    xy[0] = x, y
    for k in range(1, m + 1):
        err = wrap_pi(orbit.heading(x, y) - h)
        bank = max(-limit, min(limit, K_TRACK * err))
        rate = turn_rate(speed_ms, bank)  # rad/s, + = left (counter-clockwise)
        h_mid = h + 0.5 * rate * dt
        x, y = x + step_km * math.cos(h_mid), y + step_km * math.sin(h_mid)
        h = wrap_pi(h + rate * dt)
        xy[k] = x, y
    return t, xy, h
