"""A flight record from a tlog: what the vehicles reported, episode by episode.

Why: a recorded flight (ours or a real fleet's) deserves the same viewers as a live one. The tlog knows
positions, attitude and the end of each episode; the area comes from the mission when it is named, else
from the flight itself: its centre is the middle of the sentinel's orbit, its radius the distance of the
UFV's first report (it enters on the rim). The UFV's destination is where its first heading (straight at
it) meets the circle again. The detection radius is known only from a mission.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from aerosurv_fdm.flightfiles.build import sentinel_track
from aerosurv_fdm.flightfiles.record import SEARCHER, UFV, EpisodeRecord, FlightRecord, Track, end_event
from aerosurv_fdm.geodesy import LocalFrame
from aerosurv_fdm.mavlink.tlog_episodes import Episode, Sample, vehicle_name

if TYPE_CHECKING:
    from aerosurv_fdm.mavlink.config import MavlinkConfig
    from aerosurv_fdm.mission import Mission


def _track(name: str, role: str, samples: list[Sample]) -> Track:
    cols = list(zip(*[(s.t_s, s.lat_deg, s.lon_deg, s.alt_m, s.roll_deg, s.pitch_deg, s.course_deg)
                      for s in samples]))
    return Track.of(name, role, *cols)


def _area(episodes: list[Episode], cfg: MavlinkConfig, mission: Mission | None) -> tuple[float, float, float, float]:
    """(centre lat, centre lon, radius m, detection radius m)."""
    if mission is not None:
        return (mission.jsbsim.ref_lat_deg, mission.jsbsim.ref_lon_deg, mission.area.radius_km * 1000.0,
                mission.detection.radius_km * 1000.0)
    orbit = [s for ep in episodes for s in ep.samples.get(cfg.sentinel_sysid, [])]
    if orbit:
        lat, lon = float(np.mean([s.lat_deg for s in orbit])), float(np.mean([s.lon_deg for s in orbit]))
    else:
        pts = [s for ep in episodes for v in ep.samples.values() for s in v]
        lat, lon = float(np.mean([s.lat_deg for s in pts])), float(np.mean([s.lon_deg for s in pts]))
    frame = LocalFrame(lat, lon)
    firsts = [ep.ufv_samples[0] for ep in episodes if ep.ufv_samples]
    radius = max((math.hypot(*frame.point_plane_rotation(s.lat_deg, s.lon_deg)[:2]) * 1000.0 for s in firsts),
                 default=0.0)
    return lat, lon, radius, 0.0


def _destination(frame: LocalFrame, first: Sample) -> tuple[float, float] | None:
    x, y, _ = frame.point_plane_rotation(first.lat_deg, first.lon_deg)
    h = float(frame.plane_heading(first.course_deg, first.lat_deg, first.lon_deg))
    ux, uy = math.cos(h), math.sin(h)
    d = -2.0 * (x * ux + y * uy)
    if d <= 0.0:
        return None
    return frame.point_geodetic_rotation(x + d * ux, y + d * uy)[:2]


def record_from_tlog(episodes: list[Episode], cfg: MavlinkConfig, title: str,
                     mission: Mission | None = None) -> FlightRecord:
    """The episodes read from a tlog (`tlog_episodes.read_episodes`) as a flight record."""
    lat, lon, radius, detect = _area(episodes, cfg, mission)
    record = FlightRecord(title, lat, lon, radius, detect)
    frame = LocalFrame(lat, lon)
    for k, ep in enumerate(episodes):
        tracks = [_track(vehicle_name(sysid, cfg), SEARCHER, samples) for sysid, samples in sorted(ep.samples.items())
                  if sysid != cfg.sentinel_sysid]
        if ep.ufv_samples:
            tracks.append(_track("UFV", UFV, ep.ufv_samples))
        tracks.append(sentinel_track(lat, lon))
        index = ep.index if ep.index is not None else k
        out = EpisodeRecord(index, ep.outcome, ep.steps, tracks,
                            destination=_destination(frame, ep.ufv_samples[0]) if ep.ufv_samples else None,
                            entry=(ep.ufv_samples[0].lat_deg, ep.ufv_samples[0].lon_deg) if ep.ufv_samples else None)
        if ep.ufv_samples:
            last = ep.ufv_samples[-1]
            t_end = last.t_s if ep.outcome == "success" else out.duration_s
            ev = end_event(ep.outcome, t_end, last.lat_deg, last.lon_deg, ep.steps, out.track(SEARCHER))
            if ev is not None:
                out.events.append(ev)
        record.episodes.append(out)
    return record
