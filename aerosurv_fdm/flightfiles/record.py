"""The flight record: per episode, per object, timestamped geodetic positions and attitude, events, outcome.

Why: the writers (ACMI, KML, HTML) must show the same flight the same way whatever flew it, so the sources
convert into this one form and the writers never see a world, a fleet or a tlog.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from datetime import UTC, datetime

import numpy as np

SEARCHER, UFV, SENTINEL = "searcher", "ufv", "sentinel"
END_EVENTS = {"success": "detection", "reached": "arrival", "escaped": "escape", "timeout": "timeout",
              "flight_error": "flight error"}  # outcome -> the event that ends the episode
REFERENCE_TIME = datetime(2026, 1, 1, tzinfo=UTC)  # simulated flights have no date: a fixed one


@dataclass
class Track:
    """One object of one episode: `t_s` seconds since the episode began, geodetic position, attitude (deg)."""

    name: str
    role: str  # SEARCHER, UFV or SENTINEL
    t_s: np.ndarray
    lat_deg: np.ndarray
    lon_deg: np.ndarray
    alt_m: np.ndarray
    roll_deg: np.ndarray
    pitch_deg: np.ndarray
    yaw_deg: np.ndarray  # true heading (track over ground where the source has no heading)

    @classmethod
    def of(cls, name: str, role: str, t_s: list[float], lat: list[float], lon: list[float], alt: list[float],
           roll: list[float] | None = None, pitch: list[float] | None = None,
           yaw: list[float] | None = None) -> Track:
        zeros = [0.0] * len(t_s)
        arrays = [np.asarray(v if v is not None else zeros, dtype=float)
                  for v in (t_s, lat, lon, alt, roll, pitch, yaw)]
        return cls(name, role, *arrays)

    def __len__(self) -> int:
        return len(self.t_s)

    def cut(self, t_end: float) -> Track:
        """The track up to `t_end` (a flight stopped there)."""
        keep = self.t_s <= t_end + 1e-9
        return Track(self.name, self.role, *(getattr(self, f)[keep] for f in _ARRAYS))


_ARRAYS = ("t_s", "lat_deg", "lon_deg", "alt_m", "roll_deg", "pitch_deg", "yaw_deg")


@dataclass
class Event:
    """Something that happened at an instant: a detection, an arrival, an escape, a timeout, a flight error."""

    t_s: float
    kind: str
    text: str
    lat_deg: float
    lon_deg: float
    subject: str = ""  # the track it concerns (the UFV for an end of episode)


@dataclass
class EpisodeRecord:
    """One flown episode; `destination` and `entry` are (lat, lon) when the source knows them."""

    index: int
    outcome: str  # 'success', 'reached', 'escaped', 'timeout', 'flight_error' or 'unfinished'
    steps: int
    tracks: list[Track] = field(default_factory=list)
    events: list[Event] = field(default_factory=list)
    destination: tuple[float, float] | None = None
    entry: tuple[float, float] | None = None

    @property
    def duration_s(self) -> float:
        ends = [float(tr.t_s[-1]) for tr in self.tracks if len(tr)]
        return max(ends + [e.t_s for e in self.events], default=0.0)

    def track(self, role: str) -> list[Track]:
        return [tr for tr in self.tracks if tr.role == role]


@dataclass
class FlightRecord:
    """A flight of one mission: the area (centre, radius), the detection radius, and its episodes in order."""

    title: str
    centre_lat_deg: float
    centre_lon_deg: float
    radius_m: float
    detect_m: float
    episodes: list[EpisodeRecord] = field(default_factory=list)
    reference_time: datetime = REFERENCE_TIME

    def circle(self, radius_m: float | None = None, lat: float | None = None, lon: float | None = None,
               points: int = 72) -> list[tuple[float, float]]:
        """(lat, lon) of a closed ring of `radius_m` (default: the area) about a point (default: the centre)."""
        lat = self.centre_lat_deg if lat is None else lat
        lon = self.centre_lon_deg if lon is None else lon
        r = self.radius_m if radius_m is None else radius_m
        return ring(lat, lon, r, points)


def ring(lat_deg: float, lon_deg: float, radius_m: float, points: int = 72) -> list[tuple[float, float]]:
    """A closed ring of points on a sphere of the WGS-84 mean radius (metres of error at 300 km, far below any
    viewer's line width)."""
    earth = 6371008.8
    lat0, lon0, d = math.radians(lat_deg), math.radians(lon_deg), radius_m / earth
    out = []
    for k in range(points + 1):
        b = 2.0 * math.pi * k / points
        lat = math.asin(math.sin(lat0) * math.cos(d) + math.cos(lat0) * math.sin(d) * math.cos(b))
        lon = lon0 + math.atan2(math.sin(b) * math.sin(d) * math.cos(lat0),
                                math.cos(d) - math.sin(lat0) * math.sin(lat))
        out.append((math.degrees(lat), math.degrees(lon)))
    return out


def end_event(outcome: str, t_s: float, lat: float, lon: float, steps: int,
              searchers: list[Track] = ()) -> Event | None:
    """The event that ends an episode with this outcome, at the UFV's last position; a detection names the
    searcher nearest the UFV then."""
    kind = END_EVENTS.get(outcome)
    if kind is None:
        return None
    by = ""
    if kind == "detection" and searchers:
        def gap(tr: Track) -> float:
            k = int(np.argmin(np.abs(tr.t_s - t_s)))
            dlon = (tr.lon_deg[k] - lon) * math.cos(math.radians(lat))
            return float(np.hypot(tr.lat_deg[k] - lat, dlon))

        by = f" by {min(searchers, key=gap).name}"
    return Event(t_s, kind, f"{kind}{by} after {steps} steps", lat, lon, subject="UFV")
