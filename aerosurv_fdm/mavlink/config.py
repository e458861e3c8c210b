"""The `mavlink:` section of a mission: identities and telemetry rates of the MAVLink adapter."""

from __future__ import annotations

from dataclasses import dataclass

from aerosurv_fdm.fields import param


@dataclass(frozen=True)
class MavlinkConfig:
    """System ids and stream rates; keys never live here (see `aerosurv keygen`)."""

    first_searcher_sysid: int = param(1, lo=1, hi=250, doc="sysid of searcher 0; the others follow")
    sentinel_sysid: int = param(10, lo=1, hi=254, doc="sysid of the sentinel vehicle")
    pilot_sysid: int = param(246, lo=1, hi=255, doc="sysid of the policy process")
    position_hz: float = param(4.0, lo=0.1, hi=50.0, doc="GLOBAL_POSITION_INT, ATTITUDE, VFR_HUD rate")
    gps_hz: float = param(2.0, lo=0.1, hi=50.0, doc="GPS_RAW_INT rate")
    status_hz: float = param(1.0, lo=0.1, hi=10.0, doc="HEARTBEAT, SYS_STATUS and ADSB_VEHICLE rate")
