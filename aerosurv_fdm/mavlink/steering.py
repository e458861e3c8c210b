"""Turning what a searcher's vehicle accepted into flight: a course, an orbit, or nothing (hold the course).

Why apart from the fleet: the fleet routes messages and keeps time; this is the one place where a
mode's guidance, WP_LOITER_RAD and ROLL_LIMIT_DEG become what the flight flies.
"""

from __future__ import annotations

from aerosurv_fdm import guidance
from aerosurv_fdm.mavlink.control import Guidance
from aerosurv_fdm.mavlink.flight import Flight
from aerosurv_fdm.mavlink.vehicle import VehicleEndpoint

LOITER_KINDS = frozenset({"loiter", "home", "point"})  # orbits whose radius is WP_LOITER_RAD unless given


class Steering:
    """The guidance of searchers 0..n-1 handed to their flight."""

    def __init__(self, flight: Flight, searchers: list[VehicleEndpoint]) -> None:
        self.flight, self.searchers = flight, searchers
        self._orbit_entry: dict[int, tuple[int, float, float, float]] = {}  # i -> (serial, x, y, heading) at entry

    def apply_guidance(self, i: int) -> None:
        """Hand searcher i's guidance to the flight: a course, an orbit, or nothing (hold the course)."""
        g = self.searchers[i].guidance
        if g.kind == "course":
            self.flight.steer_course(i, g.course_deg)
        else:
            self.flight.follow(i, None if g.kind == "none" else self._orbit(i, g))

    def _orbit(self, i: int, g: Guidance) -> guidance.Orbit:
        """The orbit a guidance kind means, with WP_LOITER_RAD and ROLL_LIMIT_DEG as they are now."""
        table = self.searchers[i].params
        radius_m = table["WP_LOITER_RAD"]
        if g.kind == "point":
            x, y = self.flight.frame.to_plane(*g.point)
            return guidance.loiter(float(x), float(y), g.radius_m or radius_m)
        if g.kind == "home":
            hx, hy = self.flight.home_xy[i]
            return guidance.loiter(float(hx), float(hy), radius_m)
        entry = self._orbit_entry.get(i)
        if entry is None or entry[0] != g.serial:  # loiter and circle start where the mode was entered
            entry = self._orbit_entry[i] = (g.serial, *self.flight.position(i))
        _, x, y, heading = entry
        if g.kind == "circle":
            return guidance.circle(x, y, heading, self.flight.speed_ms, table["ROLL_LIMIT_DEG"])
        return guidance.loiter(x, y, radius_m)

    def apply_param(self, i: int, name: str) -> None:
        """A parameter that changed takes effect in flight."""
        v = self.searchers[i]
        if name == "ROLL_LIMIT_DEG":
            self.flight.set_bank_limit(i, v.params[name])
        if (name == "ROLL_LIMIT_DEG" and v.guidance.kind == "circle") or (
            name == "WP_LOITER_RAD" and v.guidance.kind in LOITER_KINDS
        ):
            self.apply_guidance(i)
