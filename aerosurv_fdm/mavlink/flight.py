"""A world presented as continuous flight of one episode: what the MAVLink vehicles report and steer.

Why: the vehicles need positions between decision points (telemetry at 4 Hz) and a place to
hand a commanded true course to a searcher's autopilot, while the worlds think in 0.1 h
decision steps. Two adapters give both worlds the same small interface:

* `FineFlight` (JSBSim world): flies in 1-sample pieces with `advance`; a course command
  turns the aircraft at once, as in ArduPlane GUIDED.
* `StepFlight` (kinematic world): the world takes one whole step when a leg starts, with the
  exact heading change each searcher was commanded; positions inside the leg are interpolated
  along it. A course commanded in the middle of a leg takes effect at the next decision point.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Protocol

import numpy as np

from aerosurv_fdm.geodesy import LocalFrame, wrap_pi
from aerosurv_fdm.mavlink.vehicle import AircraftState
from aerosurv_fdm.world.base import Episodes, Truth

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission


class Flight(Protocol):
    """One episode of a world as flight; the truth is valid at decision points."""

    frame: LocalFrame
    dt_s: float

    def reset(self, episode: Episodes) -> Truth: ...

    def steer_delta(self, i: int, delta_rad: float) -> None:
        """Direct guidance: searcher i turns by an action's delta (as the world's own `step` would)."""

    def steer_course(self, i: int, course_deg: float) -> None:
        """MAVLink guidance: searcher i flies this true course from its present position."""

    def advance(self, seconds: float) -> bool:
        """Fly on; True once the decision step has closed (the truth is then at the next decision)."""

    def searcher(self, i: int) -> AircraftState: ...

    def ufv(self) -> tuple[float, float, float, float]:
        """UFV (lat deg, lon deg, true course deg, ground speed m/s)."""

    @property
    def truth(self) -> Truth: ...


def _state(
    frame: LocalFrame, x: float, y: float, heading: float, alt_m: float, speed_ms: float
) -> AircraftState:
    lat, lon = frame.to_geodetic(np.array(x), np.array(y))
    course = float(frame.true_course_deg(heading, lat, lon))
    return AircraftState(float(lat), float(lon), alt_m, course, speed_ms)


class StepFlight:
    """The kinematic world, one episode, legs interpolated for display."""

    def __init__(self, mission: Mission) -> None:
        from aerosurv_fdm.world.kinematic import KinematicWorld

        self.world = KinematicWorld(mission)
        self.frame = LocalFrame(mission.jsbsim.ref_lat_deg, mission.jsbsim.ref_lon_deg)
        self.dt_s = mission.dt_h * 3600.0
        self.alt_m = mission.jsbsim.altitude_m
        self.speed_ms = mission.searchers.speed_kmh / 3.6
        self.ufv_speed_ms = mission.ufv.speed_kmh / 3.6
        self.n = mission.searchers.count

    @property
    def truth(self) -> Truth:
        return self.world.truth

    def reset(self, episode: Episodes) -> Truth:
        truth = self.world.reset(episode)
        self._target = truth.searcher_heading[0].copy()
        self._from_xy = truth.searcher_xy[0].copy()
        self._ufv_from = truth.ufv_xy[0].copy()
        self._elapsed = None  # None: the next leg has not started
        return truth

    def steer_delta(self, i: int, delta_rad: float) -> None:
        self._target[i] = wrap_pi(self.truth.searcher_heading[0, i] + delta_rad)

    def steer_course(self, i: int, course_deg: float) -> None:
        tr, f = self.truth, self._frac()
        x, y = self._from_xy[i] + f * (tr.searcher_xy[0, i] - self._from_xy[i])
        lat, lon = self.frame.to_geodetic(np.array(x), np.array(y))
        self._target[i] = self.frame.plane_heading(course_deg, lat, lon)

    def _start_leg(self) -> None:
        tr = self.truth
        self._from_xy = tr.searcher_xy[0].copy()
        self._ufv_from = tr.ufv_xy[0].copy()
        # the exact commanded change, not rounded to the nearest discrete action
        self.world.step_turns(np.asarray(wrap_pi(self._target - tr.searcher_heading[0]), dtype=float)[None])
        self._target = tr.searcher_heading[0].copy()
        self._elapsed = 0.0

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

    def searcher(self, i: int) -> AircraftState:
        tr, f = self.truth, self._frac()
        xy = self._from_xy[i] + f * (tr.searcher_xy[0, i] - self._from_xy[i])
        return _state(self.frame, xy[0], xy[1], tr.searcher_heading[0, i], self.alt_m, self.speed_ms)

    def ufv(self) -> tuple[float, float, float, float]:
        tr, f = self.truth, self._frac()
        xy = self._ufv_from + f * (tr.ufv_xy[0] - self._ufv_from)
        st = _state(self.frame, xy[0], xy[1], tr.ufv_heading[0], 0.0, self.ufv_speed_ms)
        return st.lat_deg, st.lon_deg, st.course_deg, self.ufv_speed_ms


class FineFlight:
    """The JSBSim world, one episode, flown one detection sample at a time."""

    def __init__(self, mission: Mission) -> None:
        from aerosurv_fdm.world.jsbsim.world import JsbsimWorld

        self.world = JsbsimWorld(mission)
        self.frame = self.world.frame
        self.dt_s = mission.dt_h * 3600.0
        self.ufv_speed_ms = mission.ufv.speed_kmh / 3.6

    @property
    def truth(self) -> Truth:
        return self.world.truth

    def reset(self, episode: Episodes) -> Truth:
        self._t = int(self.world.reset(episode).t[0])
        self._debt_s = 0.0
        return self.world.truth

    def steer_delta(self, i: int, delta_rad: float) -> None:
        st = self.world.flight_state(0, i)
        heading = wrap_pi(st["heading_cmd_rad"] + delta_rad)
        self.world.set_course(0, i, float(self.frame.true_course_deg(heading, st["lat_deg"], st["lon_deg"])))

    def steer_course(self, i: int, course_deg: float) -> None:
        self.world.set_course(0, i, course_deg)

    def advance(self, seconds: float) -> bool:
        w = self.world
        self._debt_s += seconds
        samples = min(int(self._debt_s / w.sample_s + 1e-9), w.samples_per_step - w.sample_k)
        if samples <= 0:
            return False
        self._debt_s = max(0.0, self._debt_s - samples * w.sample_s)
        tr = w.advance(samples * w.sample_s)  # never past the decision point: it closes the step
        if int(tr.t[0]) != self._t or not tr.running[0]:
            self._t = int(tr.t[0])
            return True
        return False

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
        st = _state(self.frame, tr.ufv_xy[0, 0], tr.ufv_xy[0, 1], tr.ufv_heading[0], 0.0, self.ufv_speed_ms)
        return st.lat_deg, st.lon_deg, st.course_deg, self.ufv_speed_ms


def make_flight(mission: Mission, backend: str) -> Flight:
    """The flight adapter of a world backend ('kinematic' or 'jsbsim')."""
    return FineFlight(mission) if backend == "jsbsim" else StepFlight(mission)
