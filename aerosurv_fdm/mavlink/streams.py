"""Telemetry schedules: one wall-clock interval per (vehicle, message) and link, as SET_MESSAGE_INTERVAL sets them.

Why per link: ArduPilot keeps stream rates per channel, so one ground station asking for 50 Hz ATTITUDE
does not flood another, and no ground station can starve the pilot. Rates are wall-clock rates
whatever the simulation speed, so a ground station sees what it expects. The decision-point burst
(fleet.py) is not a stream: every link gets it.
"""

from __future__ import annotations

import math

from aerosurv_fdm.mavlink import constants as mav
from aerosurv_fdm.mavlink.config import MavlinkConfig

MAX_HZ = 50.0
MIN_HZ = 0.01
HOME_HZ = 0.2  # HOME_POSITION every 5 s, as well as on request: a ground station that joins late learns home


class Rate:
    """A wall-clock schedule that keeps its average rate (next = previous due + period)."""

    def __init__(self, hz: float, now: float) -> None:
        self.period = 1.0 / hz
        self.next = now

    def due(self, now: float) -> bool:
        if now < self.next:
            return False
        self.next += self.period
        if self.next < now:  # fell more than a period behind: resynchronise rather than burst
            self.next = now + self.period
        return True


def default_rates(cfg: MavlinkConfig) -> dict[str, float]:
    """The mission's rate (Hz) of every streamed message, in the order a due group is sent."""
    return {
        "HEARTBEAT": cfg.status_hz,
        "SYS_STATUS": cfg.status_hz,
        "EXTENDED_SYS_STATE": cfg.status_hz,
        "ADSB_VEHICLE": cfg.status_hz,
        "WIND": cfg.status_hz,  # searchers only (fleet.py): the wind each one feels
        "HOME_POSITION": HOME_HZ,
        "GPS_RAW_INT": cfg.gps_hz,
        "GLOBAL_POSITION_INT": cfg.position_hz,
        "ATTITUDE": cfg.position_hz,
        "VFR_HUD": cfg.position_hz,
    }


class Streams:
    """The schedules of one link for every vehicle."""

    def __init__(self, defaults: dict[int, dict[str, float]], now: float) -> None:
        """`defaults`: vehicle sysid -> message name -> Hz."""
        self.defaults = defaults
        self.rates: dict[tuple[int, str], Rate | None] = {}
        for sysid, rates in defaults.items():
            for name, hz in rates.items():
                self.rates[(sysid, name)] = Rate(hz, now)
        self._next = now

    def due(self, now: float) -> list[tuple[int, str]]:
        """The (sysid, message) pairs due now, in schedule order."""
        if now < self._next:
            return []
        out = [key for key, rate in self.rates.items() if rate is not None and rate.due(now)]
        self._next = min((r.next for r in self.rates.values() if r is not None), default=math.inf)
        return out

    def set_interval(self, sysid: int, msgid: float, interval_us: float, now: float) -> str:
        """Apply SET_MESSAGE_INTERVAL; '' if applied, else why it was refused (DENIED)."""
        name = mav.message_name(int(msgid)) if math.isfinite(msgid) and msgid >= 0 else None
        if name is None or (sysid, name) not in self.rates:
            streamed = ", ".join(self.defaults[sysid])
            return f"message {msgid:g} is not streamed (streamed: {streamed})"
        if name == "HEARTBEAT":
            return "HEARTBEAT stays at its rate (ground stations drop a vehicle without it)"
        if not math.isfinite(interval_us):
            return "interval is not a number"
        if interval_us == -1:
            self.rates[(sysid, name)] = None
        else:
            hz = self.defaults[sysid][name] if interval_us == 0 else 1e6 / interval_us if interval_us > 0 else 0
            if not MIN_HZ <= hz <= MAX_HZ:
                return f"{name} at {interval_us:g} us is outside {MIN_HZ:g}..{MAX_HZ:g} Hz"
            self.rates[(sysid, name)] = Rate(hz, now)
        self._next = now
        return ""

    def interval_us(self, sysid: int, msgid: float) -> int:
        """MESSAGE_INTERVAL's interval: the period in us, -1 if switched off, 0 if not streamed."""
        name = mav.message_name(int(msgid)) if math.isfinite(msgid) and msgid >= 0 else None
        if (sysid, name) not in self.rates:
            return 0
        rate = self.rates[(sysid, name)]
        return -1 if rate is None else round(rate.period * 1e6)
