"""Filling the flight record from what a world flew: decision points (kinematic) or samples (JSBSim).

Why: the kinematic world only knows where everyone is at each decision point (0.1 h apart), but a viewer
needs a picture at least every 30 s; each searcher's leg is re-flown with the world's own track geometry
(`physics.searcher_track`) and the UFV's at its constant speed, so the record is the path the world
computed, not a straight chord. JSBSim samples are taken as they are (the aircraft's own rate).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from aerosurv_fdm.flightfiles.record import SEARCHER, SENTINEL, UFV, EpisodeRecord, FlightRecord, Track, end_event
from aerosurv_fdm.geodesy import LocalFrame, wrap_pi

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission
    from aerosurv_fdm.world.params import PhysicsParams

SAMPLE_S = 30.0  # most time between two points of a kinematic track
G_MS2 = 9.80665


@dataclass
class Decisions:
    """One episode at its decision points: searchers (T+1, n, 2) km and headings (T+1, n) rad, UFV (T+1, 2)."""

    searcher_xy: np.ndarray
    searcher_heading: np.ndarray
    ufv_xy: np.ndarray
    entry_xy: np.ndarray
    dest_xy: np.ndarray


def frame_of(mission: Mission) -> LocalFrame:
    return LocalFrame(mission.jsbsim.ref_lat_deg, mission.jsbsim.ref_lon_deg)


def empty_record(mission: Mission, title: str) -> FlightRecord:
    """The record of a flight of `mission` before any episode: the area and the detection radius."""
    cfg = mission.jsbsim
    return FlightRecord(title, cfg.ref_lat_deg, cfg.ref_lon_deg, mission.area.radius_km * 1000.0,
                        mission.detection.radius_km * 1000.0)


def _geo(frame: LocalFrame, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    lat, lon = frame.to_geodetic(xy[:, 0], xy[:, 1])
    return np.atleast_1d(lat), np.atleast_1d(lon)


def _course(frame: LocalFrame, xy: np.ndarray, lat: np.ndarray, lon: np.ndarray) -> np.ndarray:
    """True course (deg) along a polyline: each point's course is that of the segment it starts (the last
    point keeps the one before)."""
    d = np.diff(xy, axis=0)
    heading = np.arctan2(d[:, 1], d[:, 0]) if len(d) else np.zeros(0)
    for k in range(1, len(heading)):  # standing still (arrived, waiting): the heading it had
        if not d[k].any():
            heading[k] = heading[k - 1]
    heading = np.append(heading, heading[-1] if len(heading) else 0.0)
    return np.asarray(frame.true_course_deg(heading, lat, lon))


def _leg(mission: Mission, params: PhysicsParams, xy0: np.ndarray, h0: float, xy1: np.ndarray, h1: float
         ) -> tuple[np.ndarray, np.ndarray]:
    """A searcher's leg as (times as fractions of the step, positions km): the world's track if it ends where
    the world put the searcher, else the straight chord (an orbit flown over MAVLink, a detection mid-step)."""
    from aerosurv_fdm.world import physics

    tt, txy = np.zeros(physics.TRACK_POINTS), np.zeros((physics.TRACK_POINTS, 2))
    k = physics.searcher_track(float(xy0[0]), float(xy0[1]), float(h0), float(wrap_pi(h1 - h0)), params, tt, txy)[0]
    if np.hypot(*(txy[k - 1] - xy1)) < 0.01:
        return tt[:k], txy[:k]
    return np.array([0.0, 1.0]), np.stack([xy0, xy1])


def _resample(tt: np.ndarray, txy: np.ndarray, grid: np.ndarray) -> np.ndarray:
    return np.stack([np.interp(grid, tt, txy[:, 0]), np.interp(grid, tt, txy[:, 1])], axis=1)


def _roll(xy: np.ndarray, t_s: np.ndarray, speed_ms: float) -> np.ndarray:
    """Bank (deg, right wing down positive) of a coordinated turn at the track's rate of turn."""
    d = np.diff(xy, axis=0)
    heading = np.unwrap(np.arctan2(d[:, 1], d[:, 0])) if len(d) > 1 else np.zeros(len(d))
    rate = np.zeros(len(xy))
    if len(d) > 1:
        dt = np.maximum(np.diff(t_s)[1:], 1e-9)
        rate[1:-1] = np.diff(heading) / dt
    return -np.degrees(np.arctan(speed_ms * rate / G_MS2))


def kinematic_episode(mission: Mission, index: int, dec: Decisions, outcome: str, steps: int) -> EpisodeRecord:
    """An episode of the kinematic world (or a MAVLink flight of it) from its decision points."""
    from aerosurv_fdm.world.params import physics_params

    frame, params = frame_of(mission), physics_params(mission)
    dt = mission.dt_h * 3600.0
    per_step = max(1, math.ceil(dt / SAMPLE_S))
    grid = np.linspace(0.0, 1.0, per_step + 1)
    end = len(dec.ufv_xy) - 1
    ufv_step = mission.ufv.speed_kmh * mission.dt_h
    last_f = 1.0
    if outcome == "success" and mission.detection.rule == "simultaneous" and end > 0:
        last_f = min(1.0, float(np.hypot(*(dec.ufv_xy[end] - dec.ufv_xy[end - 1]))) / ufv_step)
    tracks = []
    speed_ms = mission.searchers.speed_kmh / 3.6
    for i in range(dec.searcher_xy.shape[1]):
        t_pts, xy_pts = [0.0], [dec.searcher_xy[0, i]]
        for k in range(end):
            f = last_f if k == end - 1 else 1.0
            tt, txy = _leg(mission, params, dec.searcher_xy[k, i], dec.searcher_heading[k, i],
                           dec.searcher_xy[k + 1, i], dec.searcher_heading[k + 1, i])
            g = grid[1:] * f if f == 1.0 else np.append(grid[grid < f][1:], f)
            pts = _resample(tt, txy, g)
            if f < 1.0:
                pts[-1] = dec.searcher_xy[k + 1, i]  # the world's position at the instant of detection
            t_pts += list((k + g) * dt)
            xy_pts += list(pts)
        xy, t = np.array(xy_pts), np.array(t_pts)
        lat, lon = _geo(frame, xy)
        tracks.append(Track(f"searcher {i + 1}", SEARCHER, t, lat, lon, np.full(len(t), mission.jsbsim.altitude_m),
                            _roll(xy, t, speed_ms), np.zeros(len(t)), _course(frame, xy, lat, lon)))
    tracks.append(ufv_track(mission, dec.ufv_xy, last_f))
    return _episode(mission, index, outcome, steps, tracks, dec)


def ufv_track(mission: Mission, ufv_xy: np.ndarray, last_f: float = 1.0) -> Track:
    """The UFV between its decision points, at its constant speed; `last_f` < 1: the episode ended at that
    fraction of its last step (a detection under the simultaneous rule)."""
    frame, dt = frame_of(mission), mission.dt_h * 3600.0
    ufv_step = mission.ufv.speed_kmh * mission.dt_h
    t_pts, xy_pts = [0.0], [ufv_xy[0]]
    end = len(ufv_xy) - 1
    for k in range(end):
        a, b = ufv_xy[k], ufv_xy[k + 1]
        frac = min(1.0, float(np.hypot(*(b - a))) / ufv_step) if ufv_step > 0 else 1.0
        if k == end - 1:
            frac = min(frac, last_f) if last_f < 1.0 else frac
        n = max(1, math.ceil(frac * dt / SAMPLE_S))
        for j in range(1, n + 1):
            t_pts.append((k + frac * j / n) * dt)
            xy_pts.append(a + (b - a) * j / n)
    if end > 0 and last_f == 1.0 and t_pts[-1] < end * dt - 1e-6:  # a short last leg (arrived, or the paper
        t_pts.append(end * dt)  # rule's detection before the UFV moved): it holds there to the end of the step
        xy_pts.append(ufv_xy[end])
    xy = np.array(xy_pts)
    lat, lon = _geo(frame, xy)
    alt = np.full(len(xy), mission.mavlink.ufv_alt_m)
    return Track("UFV", UFV, np.array(t_pts), lat, lon, alt, np.zeros(len(xy)), np.zeros(len(xy)),
                 _course(frame, xy, lat, lon))


def sentinel_track(lat: float, lon: float) -> Track:
    """The sentinel: the ground side that fuses the picture, a static object at the area centre."""
    return Track.of("sentinel", SENTINEL, [0.0], [lat], [lon], [0.0])


def _episode(mission: Mission, index: int, outcome: str, steps: int, tracks: list[Track],
             dec: Decisions) -> EpisodeRecord:
    frame = frame_of(mission)
    cfg = mission.jsbsim
    entry = tuple(float(v[0]) for v in _geo(frame, dec.entry_xy[None]))
    dest = tuple(float(v[0]) for v in _geo(frame, dec.dest_xy[None]))
    ep = EpisodeRecord(index, outcome, steps, [*tracks, sentinel_track(cfg.ref_lat_deg, cfg.ref_lon_deg)],
                       destination=dest, entry=entry)
    ufv = ep.track(UFV)[0]
    ev = end_event(outcome, float(ufv.t_s[-1]) if outcome == "success" else ep.duration_s,
                   float(ufv.lat_deg[-1]), float(ufv.lon_deg[-1]), steps, ep.track(SEARCHER))
    if ev is not None:
        ep.events.append(ev)
    return ep


def jsbsim_episode(mission: Mission, index: int, rows: list[list[dict[str, float]]], dec: Decisions,
                   outcome: str, steps: int) -> EpisodeRecord:
    """An episode flown in JSBSim: every sample of every aircraft as logged (`flight_state` rows with t_s)."""
    tracks = []
    for i, samples in enumerate(rows):
        col = {k: [s.get(k, 0.0) for s in samples]
               for k in ("t_s", "lat_deg", "lon_deg", "alt_m", "roll_deg", "pitch_deg", "yaw_deg")}
        if not any(col["yaw_deg"]):
            col["yaw_deg"] = [s["track_true_deg"] for s in samples]
        tracks.append(Track.of(f"searcher {i + 1}", SEARCHER, col["t_s"], col["lat_deg"], col["lon_deg"],
                               col["alt_m"], col["roll_deg"], col["pitch_deg"], col["yaw_deg"]))
    last_f = 1.0
    if outcome == "success" and mission.detection.rule == "simultaneous" and len(dec.ufv_xy) > 1:
        last_f = min(1.0, float(np.hypot(*(dec.ufv_xy[-1] - dec.ufv_xy[-2]))) / (mission.ufv.speed_kmh * mission.dt_h))
    tracks.append(ufv_track(mission, dec.ufv_xy, last_f))
    return _episode(mission, index, outcome, steps, tracks, dec)
