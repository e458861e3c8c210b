"""The `jsbsim:` section of a mission: how searchers are flown in the flight-dynamics backend."""

from __future__ import annotations

from dataclasses import dataclass

from aerosurv_fdm.fields import param


@dataclass(frozen=True)
class JsbsimConfig:
    """Aircraft, autopilot, sampling and geodesy settings for the JSBSim backend."""

    aircraft: str = param("ov10", choices=("ov10", "t6texan2"), doc="searcher configuration in aircraft/")
    altitude_m: float = param(4000.0, lo=3000.0, hi=4000.0, doc="cruise altitude AMSL")
    rate_hz: float = param(20.0, lo=10.0, hi=1200.0, doc="JSBSim integration rate (dt = 1/rate); 20 Hz is "
                           "within 10 m of 60 Hz per 0.1 h leg (docs/sim-to-sim.md)")
    autopilot_hz: float = param(10.0, lo=1.0, hi=1200.0, doc="rate the autopilot runs at; divides rate_hz")
    bank_limit_deg: float = param(30.0, lo=5.0, hi=60.0, doc="bank command limit")
    bank_slew_deg_s: float = param(15.0, lo=1.0, hi=90.0, doc="bank command slew-rate limit")
    detection_hz: float = param(1.0, lo=1.0, hi=60.0,
                                doc="how often searcher positions are sampled in flight (the tracks the "
                                "detection rule reads)")
    ref_lat_deg: float = param(45.0, lo=-80.0, hi=80.0, doc="geodetic latitude of the area centre")
    ref_lon_deg: float = param(10.0, lo=-180.0, hi=180.0, doc="longitude of the area centre")
