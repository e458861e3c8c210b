"""A tlog read back as episodes: each vehicle's positions and attitude, the UFV's reports, each episode's end.

Why: `aerosurv replay` draws a recorded flight and writes its flight files, and the same reading serves the
Python API. Episodes are cut at the fleet's end-of-episode STATUSTEXT ("episode N: OUTCOME after S steps");
times are the vehicles' time_boot_ms (simulated time) since the episode's first position report.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.mavlink import protocol, tlog
from aerosurv_fdm.mavlink.config import MavlinkConfig


@dataclass
class Sample:
    """One position report: seconds since the episode began, lat/lon deg, alt m, course and attitude deg."""

    t_s: float
    lat_deg: float
    lon_deg: float
    alt_m: float
    course_deg: float
    roll_deg: float = 0.0
    pitch_deg: float = 0.0


@dataclass
class Episode:
    """One episode's tracks from a tlog: (lon, lat) per point and the timed samples, keyed by system id."""

    title: str = "unfinished episode"
    vehicles: dict[int, list[tuple[float, float]]] = field(default_factory=lambda: defaultdict(list))
    ufv: list[tuple[float, float]] = field(default_factory=list)
    ufv_name: str = "UFV"
    samples: dict[int, list[Sample]] = field(default_factory=lambda: defaultdict(list))
    ufv_samples: list[Sample] = field(default_factory=list)
    index: int | None = None
    outcome: str = "unfinished"
    steps: int = 0


def read_episodes(path: Path, cfg: MavlinkConfig) -> tuple[list[Episode], int]:
    """The tlog cut into episodes at the fleet's end-of-episode messages; also the number of frames.

    A file that holds no MAVLink frame at all is refused in one line (not a tlog)."""
    episodes, frames = [Episode()], 0
    start_ms: int | None = None
    now_s = 0.0
    attitude: dict[int, tuple[float, float]] = {}
    for _, msg in tlog.read(path):
        frames += 1
        kind, ep = msg.get_type(), episodes[-1]
        if kind == "ATTITUDE" and msg.get_srcComponent() == 1:
            attitude[msg.get_srcSystem()] = (msg.roll, msg.pitch)
        elif kind == "GLOBAL_POSITION_INT" and msg.get_srcComponent() == 1:
            sysid = msg.get_srcSystem()
            start_ms = msg.time_boot_ms if start_ms is None else start_ms
            now_s = (msg.time_boot_ms - start_ms) / 1000.0
            ep.vehicles[sysid].append((msg.lon / 1e7, msg.lat / 1e7))
            roll, pitch = attitude.get(sysid, (0.0, 0.0))
            ep.samples[sysid].append(Sample(now_s, msg.lat / 1e7, msg.lon / 1e7, msg.alt / 1000.0, msg.hdg / 100.0,
                                            math.degrees(roll), math.degrees(pitch)))
        elif kind == "ADSB_VEHICLE" and msg.ICAO_address == cfg.ufv_icao:
            point = (msg.lon / 1e7, msg.lat / 1e7)
            if not ep.ufv or ep.ufv[-1] != point:  # every vehicle reports the same target: keep one
                ep.ufv.append(point)
                ep.ufv_samples.append(Sample(now_s, msg.lat / 1e7, msg.lon / 1e7, msg.altitude / 1000.0,
                                             msg.heading / 100.0))
            ep.ufv_name = f"UFV ({msg.callsign.strip()})" if msg.callsign.strip() else "UFV"
        elif kind == "STATUSTEXT" and isinstance(end := protocol.decode(msg.text), protocol.EpisodeEnd):
            ep.title = f"episode {end.episode}: {end.outcome.lower()} after {end.steps} steps"
            ep.index, ep.outcome, ep.steps = end.episode, end.outcome.lower(), end.steps
            episodes.append(Episode())
            start_ms = None
    if frames == 0:
        raise AerosurvError(f"{path}: not a tlog (no MAVLink frame in it)")
    return [e for e in episodes if e.vehicles], frames


def vehicle_name(sysid: int, cfg: MavlinkConfig) -> str:
    if sysid == cfg.sentinel_sysid:
        return "sentinel"
    return f"searcher {sysid - cfg.first_searcher_sysid + 1}" if sysid >= cfg.first_searcher_sysid else f"sysid {sysid}"
