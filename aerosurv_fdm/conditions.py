"""The operating conditions of a mission: weather, sensing, comms and attrition sections.

Why: the paper's world is still air, a perfect sentinel and a link that never drops. These four
sections say how far from that a mission flies; both worlds, the learners, the env and MAVLink
flights read the same sections, so a degradation means the same thing wherever it is applied.
Every default is the neutral setting: a mission without these sections flies exactly as before.
"""

from __future__ import annotations

from dataclasses import dataclass

from aerosurv_fdm.fields import param

TURBULENCE_LEVELS = ("none", "light", "moderate", "severe")


@dataclass(frozen=True)
class WeatherConfig:
    wind_speed_ms: float = param(0.0, lo=0.0, hi=40.0, doc="steady wind speed, m/s")
    wind_from_deg: float = param(0.0, lo=0.0, hi=360.0, doc="true direction the wind blows from")
    wind_from: str = param("fixed", choices=("fixed", "random"),
                           doc="fixed: wind_from_deg; random: a new direction each episode, seeded")
    turbulence: str = param("none", choices=TURBULENCE_LEVELS, doc="turbulence severity")


@dataclass(frozen=True)
class SensingConfig:
    radar_pd: float = param(1.0, lo=0.0, hi=1.0, doc="probability that a sentinel scan updates the target track")
    radar_sigma_km: float = param(0.0, lo=0.0, hi=300.0,
                                  doc="1-sigma position error of the reported target, per axis")
    radar_heading_sigma_deg: float = param(0.0, lo=0.0, hi=180.0, doc="1-sigma error of the reported heading")
    radar_period_steps: int = param(1, lo=1, hi=1000, doc="a scan every k decision steps")
    radar_latency_steps: int = param(0, lo=0, hi=1000, doc="the picture the searchers get is this many steps old")
    searcher_pd: float = param(1.0, lo=0.0, hi=1.0,
                               doc="probability that a searcher whose range fell within detection.radius detects")


@dataclass(frozen=True)
class CommsConfig:
    command_loss: float = param(0.0, lo=0.0, hi=1.0,
                                doc="probability that a searcher's command for a step is lost (it holds its course)")


@dataclass(frozen=True)
class AttritionConfig:
    rate_per_h: float = param(0.0, lo=0.0, hi=100.0,
                              doc="searcher loss rate; a lost searcher leaves the episode, the others fly on")
