"""A world presented as continuous flight of one episode: what the MAVLink vehicles report and steer.

Why: the vehicles need positions between decision points (telemetry at 4 Hz) and a place to
hand a commanded course, or an orbit to follow (RTL, LOITER, CIRCLE, a go-to point), to a
searcher's autopilot, while the worlds think in 0.1 h decision steps. Two adapters give both
worlds the same small interface:

* `FineFlight` (JSBSim world): flies in 1-sample pieces with `advance`; a course command
  turns the aircraft at once, as in ArduPlane GUIDED; an orbit is flown by handing the
  autopilot the guidance law's course at every sample (`JsbsimWorld.set_course`).
* `StepFlight` (kinematic world): the world takes one whole step when a leg starts, with the
  exact heading change each searcher was commanded; a searcher following an orbit flies the
  same guidance law as a kinematic leg (`guidance.fly`) and the step is closed by the world's
  own `step_flown`, so detection along that leg is the world's. Positions inside the leg are
  interpolated along each searcher's track. A command given in the middle of a leg takes
  effect at the next decision point.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Protocol

import numpy as np

from aerosurv_fdm import guidance
from aerosurv_fdm.geodesy import LocalFrame, point_plane_heading, point_true_course, wrap_pi
from aerosurv_fdm.mavlink.telemetry import AircraftState
from aerosurv_fdm.world.base import Episodes, Truth

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission
    from aerosurv_fdm.world.jsbsim.world import JsbsimWorld
    from aerosurv_fdm.world.kinematic import KinematicWorld


class Flight(Protocol):
    """One episode of a world as flight; the truth is valid at decision points."""

    frame: LocalFrame
    dt_s: float
    speed_ms: float
    home_xy: np.ndarray  # (n, 2) km: each searcher's start position, its home

    def reset(self, episode: Episodes) -> Truth: ...

    def steer_delta(self, i: int, delta_rad: float) -> None:
        """Direct guidance: searcher i turns by an action's delta (as the world's own `step` would)."""

    def steer_course(self, i: int, course_deg: float) -> None:
        """MAVLink guidance: searcher i flies this true course from its present position."""

    def follow(self, i: int, orbit: guidance.Orbit | None) -> None:
        """Searcher i follows this orbit's guidance law from now on (None: it holds its course)."""

    def set_bank_limit(self, i: int, bank_deg: float) -> None:
        """The bank limit of searcher i's autopilot (ROLL_LIMIT_DEG)."""

    def advance(self, seconds: float) -> bool:
        """Fly on; True once the decision step has closed (the truth is then at the next decision)."""

    def position(self, i: int) -> tuple[float, float, float]:
        """Searcher i's plane position (km) and heading (rad) now."""

    def searchers(self) -> list[AircraftState]: ...

    def searcher(self, i: int) -> AircraftState: ...

    def ufv(self) -> tuple[float, float, float, float]:
        """UFV (lat deg, lon deg, true course deg, ground speed m/s)."""

    @property
    def truth(self) -> Truth: ...


class _WorldFlight:
    """What both adapters keep of a world: its step and speeds, and per searcher its home, orbit and bank limit."""

    def __init__(self, mission: Mission, world: KinematicWorld | JsbsimWorld) -> None:
        self.world = world
        self.dt_s = mission.dt_h * 3600.0
        self.speed_ms = mission.searchers.speed_kmh / 3.6
        self.ufv_speed_ms = mission.ufv.speed_kmh / 3.6
        self.n = mission.searchers.count
        self.home_xy = world.start_xy
        self.orbits: list[guidance.Orbit | None] = [None] * self.n
        self.bank_deg = [mission.jsbsim.bank_limit_deg] * self.n

    @property
    def truth(self) -> Truth:
        return self.world.truth


class StepFlight(_WorldFlight):
    """The kinematic world, one episode, legs interpolated for display."""

    def __init__(self, mission: Mission) -> None:
        from aerosurv_fdm.world.kinematic import KinematicWorld

        super().__init__(mission, KinematicWorld(mission))
        self.frame = LocalFrame(mission.jsbsim.ref_lat_deg, mission.jsbsim.ref_lon_deg)
        self.alt_m = mission.jsbsim.altitude_m

    def reset(self, episode: Episodes) -> Truth:
        truth = self.world.reset(episode)
        self._target = truth.searcher_heading[0].copy()
        self._tracks: list[tuple[np.ndarray, np.ndarray]] | None = None  # an orbit leg's (times, xy) per searcher
        self._from_xy = truth.searcher_xy[0].copy()
        self._ufv_from = truth.ufv_xy[0].copy()
        self._elapsed: float | None = None  # None: the next leg has not started
        self._geo: tuple[list[float], list[float], list[float]] | None = None
        return truth

    def steer_delta(self, i: int, delta_rad: float) -> None:
        self.orbits[i] = None
        heading = float(self.truth.searcher_heading[0, i]) + delta_rad
        self._target[i] = wrap_pi(heading)

    def steer_course(self, i: int, course_deg: float) -> None:
        self.orbits[i] = None
        if self._elapsed is None:  # at a decision point: the north rotation is known from the last report
            rot = self._decision_geo()[2][i]
        else:
            x, y, _ = self.position(i)
            rot = self.frame.point_geodetic_rotation(x, y)[2]
        self._target[i] = point_plane_heading(course_deg, rot)

    def follow(self, i: int, orbit: guidance.Orbit | None) -> None:
        self.orbits[i] = orbit  # None: the next leg holds the heading this one ends with

    def set_bank_limit(self, i: int, bank_deg: float) -> None:
        self.bank_deg[i] = bank_deg

    def _start_leg(self) -> None:
        tr = self.truth
        self._ufv_from = tr.ufv_xy[0].copy()
        self._from_xy = tr.searcher_xy[0].copy()
        turns = np.asarray(wrap_pi(self._target - tr.searcher_heading[0]), dtype=float)
        if any(o is not None for o in self.orbits):
            self._tracks = self._step_flown(turns)
        else:  # the exact commanded change, not rounded to the nearest discrete action
            self._tracks = None  # straight from start to end, for display
            self.world.step_turns(turns[None])
        self._target = tr.searcher_heading[0].copy()
        self._elapsed = 0.0
        self._geo = None

    def _step_flown(self, turns: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """One step with some searchers on orbits: their guidance-law legs, the others' ordinary tracks."""
        from aerosurv_fdm.world import physics

        tr, n = self.truth, self.n
        legs: list[tuple[np.ndarray, np.ndarray, float] | None] = [None] * n
        for i, orbit in enumerate(self.orbits):
            if orbit is not None:
                x, y = tr.searcher_xy[0, i]
                t, xy, h = guidance.fly(orbit, x, y, tr.searcher_heading[0, i], self.speed_ms, self.bank_deg[i],
                                        self.dt_s)
                legs[i] = (t / self.dt_s, xy, h)
        m = max([physics.TRACK_POINTS] + [len(leg[0]) for leg in legs if leg is not None])
        track_t, track_xy = np.zeros((1, n, m)), np.zeros((1, n, m, 2))
        track_n, heading = np.zeros((1, n), dtype=np.int64), np.zeros((1, n))
        for i, leg in enumerate(legs):
            if leg is None:
                x, y = tr.searcher_xy[0, i]
                k, _, _, h = physics.searcher_track(x, y, tr.searcher_heading[0, i], turns[i], self.world.params,
                                                    track_t[0, i], track_xy[0, i])
            else:
                k, h = len(leg[0]), leg[2]
                track_t[0, i, :k], track_xy[0, i, :k] = leg[0], leg[1]
            track_n[0, i], heading[0, i] = k, h
        self.world.step_flown(track_t, track_xy, track_n, heading)
        return [(track_t[0, i, : track_n[0, i]], track_xy[0, i, : track_n[0, i]]) for i in range(n)]

    def advance(self, seconds: float) -> bool:
        if self._elapsed is None:
            self._start_leg()
        self._elapsed = min(self.dt_s, self._elapsed + seconds)
        if self._elapsed >= self.dt_s:
            self._elapsed = None
            return True
        return False

    def _frac(self) -> float:
        return 1.0 if self._elapsed is None else self._elapsed / self.dt_s

    def position(self, i: int) -> tuple[float, float, float]:
        tr = self.truth
        if self._elapsed is None:
            return float(tr.searcher_xy[0, i, 0]), float(tr.searcher_xy[0, i, 1]), float(tr.searcher_heading[0, i])
        f = self._frac()
        if self._tracks is None:
            t, xy = (0.0, 1.0), (self._from_xy[i], tr.searcher_xy[0, i])
        else:
            t, xy = self._tracks[i]
        k = min(max(int(np.searchsorted(t, f, side="right")) - 1, 0), len(t) - 2)
        seg = xy[k + 1] - xy[k]
        w = 0.0 if t[k + 1] <= t[k] else (f - t[k]) / (t[k + 1] - t[k])
        p = xy[k] + min(max(w, 0.0), 1.0) * seg
        heading = math.atan2(seg[1], seg[0]) if np.any(seg) else float(tr.searcher_heading[0, i])
        return float(p[0]), float(p[1]), heading

    def _decision_geo(self) -> tuple[list[float], list[float], list[float]]:
        """Searchers' and then the UFV's lat, lon and north rotation at the decision point, computed once."""
        if self._geo is None:
            tr, convert = self.truth, self.frame.point_geodetic_rotation
            points = [convert(x, y) for x, y in tr.searcher_xy[0].tolist()]
            points.append(convert(*tr.ufv_xy[0].tolist()))
            lat, lon, rot = zip(*points)
            self._geo = (list(lat), list(lon), list(rot))
        return self._geo

    def searchers(self) -> list[AircraftState]:
        if self._elapsed is not None:
            return [self.searcher(i) for i in range(self.n)]
        lat, lon, rot = self._decision_geo()
        heading = self.truth.searcher_heading[0].tolist()
        return [
            AircraftState(lat[i], lon[i], self.alt_m, point_true_course(heading[i], rot[i]), self.speed_ms)
            for i in range(self.n)
        ]

    def searcher(self, i: int) -> AircraftState:
        x, y, heading = self.position(i)
        return _state(self.frame, x, y, heading, self.alt_m, self.speed_ms)

    def ufv(self) -> tuple[float, float, float, float]:
        tr, f = self.truth, self._frac()
        if self._elapsed is None:
            lat, lon, rot = self._decision_geo()
            return lat[-1], lon[-1], point_true_course(float(tr.ufv_heading[0]), rot[-1]), self.ufv_speed_ms
        xy = self._ufv_from + f * (tr.ufv_xy[0] - self._ufv_from)
        st = _state(self.frame, float(xy[0]), float(xy[1]), float(tr.ufv_heading[0]), 0.0, self.ufv_speed_ms)
        return st.lat_deg, st.lon_deg, st.course_deg, self.ufv_speed_ms


def _state(frame: LocalFrame, x: float, y: float, heading: float, alt_m: float, speed_ms: float) -> AircraftState:
    lat, lon, rot = frame.point_geodetic_rotation(x, y)
    return AircraftState(lat, lon, alt_m, point_true_course(heading, rot), speed_ms)


class FineFlight(_WorldFlight):
    """The JSBSim world, one episode, flown one detection sample at a time."""

    def __init__(self, mission: Mission) -> None:
        from aerosurv_fdm.world.jsbsim.world import JsbsimWorld

        super().__init__(mission, JsbsimWorld(mission))
        self.frame = self.world.frame

    def reset(self, episode: Episodes) -> Truth:
        self._t = int(self.world.reset(episode).t[0])
        self._debt_s = 0.0
        for i, bank in enumerate(self.bank_deg):  # new aircraft, new autopilots: the limit set over MAVLink stays
            self.set_bank_limit(i, bank)
        return self.world.truth

    def steer_delta(self, i: int, delta_rad: float) -> None:
        self.orbits[i] = None
        st = self.world.flight_state(0, i)
        heading = wrap_pi(st["heading_cmd_rad"] + delta_rad)
        self.world.set_course(0, i, float(self.frame.true_course_deg(heading, st["lat_deg"], st["lon_deg"])))

    def steer_course(self, i: int, course_deg: float) -> None:
        self.orbits[i] = None
        self.world.set_course(0, i, course_deg)

    def follow(self, i: int, orbit: guidance.Orbit | None) -> None:
        self.orbits[i] = orbit
        if orbit is not None:
            self._steer_orbit(i, orbit)

    def set_bank_limit(self, i: int, bank_deg: float) -> None:
        self.bank_deg[i] = bank_deg
        if self.world.truth is not None:
            self.world.set_bank_limit(0, i, bank_deg)

    def _steer_orbit(self, i: int, orbit: guidance.Orbit) -> None:
        x, y = self.world.truth.searcher_xy[0, i]
        s = self.world.flight_state(0, i)
        self.world.set_course(0, i, float(self.frame.true_course_deg(orbit.heading(x, y), s["lat_deg"], s["lon_deg"])))

    def advance(self, seconds: float) -> bool:
        w = self.world
        self._debt_s += seconds
        samples = min(int(self._debt_s / w.sample_s + 1e-9), w.samples_per_step - w.sample_k)
        if samples <= 0:
            return False
        self._debt_s = max(0.0, self._debt_s - samples * w.sample_s)
        orbiting = [(i, o) for i, o in enumerate(self.orbits) if o is not None]
        if orbiting:  # the guidance law's course at every sample
            for _ in range(samples):
                for i, orbit in orbiting:
                    self._steer_orbit(i, orbit)
                tr = w.advance(w.sample_s)
        else:
            tr = w.advance(samples * w.sample_s)  # never past the decision point: it closes the step
        if int(tr.t[0]) != self._t or not tr.running[0]:
            self._t = int(tr.t[0])
            return True
        return False

    def position(self, i: int) -> tuple[float, float, float]:
        tr = self.truth
        return float(tr.searcher_xy[0, i, 0]), float(tr.searcher_xy[0, i, 1]), float(tr.searcher_heading[0, i])

    def searchers(self) -> list[AircraftState]:
        return [self.searcher(i) for i in range(self.n)]

    def searcher(self, i: int) -> AircraftState:
        s = self.world.flight_state(0, i)
        return AircraftState(
            s["lat_deg"],
            s["lon_deg"],
            s["alt_m"],
            s["track_true_deg"],
            s["groundspeed_ms"],
            s["climb_ms"],
            math.radians(s["roll_deg"]),
            math.radians(s["pitch_deg"]),
        )

    def ufv(self) -> tuple[float, float, float, float]:
        tr = self.truth
        st = _state(self.frame, float(tr.ufv_xy[0, 0]), float(tr.ufv_xy[0, 1]), float(tr.ufv_heading[0]), 0.0,
                    self.ufv_speed_ms)
        return st.lat_deg, st.lon_deg, st.course_deg, self.ufv_speed_ms


def make_flight(mission: Mission, backend: str) -> Flight:
    """The flight adapter of a world backend ('kinematic' or 'jsbsim')."""
    return FineFlight(mission) if backend == "jsbsim" else StepFlight(mission)
