"""The `mavlink:` section of a mission: identities, telemetry rates and timing of the MAVLink adapter."""

from __future__ import annotations

from dataclasses import dataclass

from aerosurv_fdm.fields import param
from aerosurv_fdm.turns import lateral_accel_ms2


@dataclass(frozen=True)
class MavlinkConfig:
    """System ids, stream rates and command timing; keys never live here (see `aerosurv keygen`)."""

    first_searcher_sysid: int = param(1, lo=1, hi=250, doc="sysid of searcher 0; the others follow")
    sentinel_sysid: int = param(10, lo=1, hi=254, doc="sysid of the sentinel vehicle")
    pilot_sysid: int = param(246, lo=1, hi=255, doc="sysid of the policy process")
    pilot_compid: int = param(191, lo=1, hi=255, doc="component id of the policy process")
    position_hz: float = param(4.0, lo=0.1, hi=50.0, doc="GLOBAL_POSITION_INT, ATTITUDE, VFR_HUD rate")
    gps_hz: float = param(2.0, lo=0.1, hi=50.0, doc="GPS_RAW_INT rate")
    status_hz: float = param(1.0, lo=0.1, hi=10.0, doc="HEARTBEAT, SYS_STATUS and ADSB_VEHICLE rate")
    adsb_from: str = param(
        "all",
        choices=("all", "sentinel"),
        doc="which vehicles report the UFV (MAVProxy shows ADSB of the selected vehicle only)",
    )
    ufv_icao: int = param(0x00C0DE, lo=0x004000, hi=0x9FFFFF, doc="24-bit ICAO address of the UFV report")
    ufv_alt_m: float = param(300.0, lo=0.0, hi=20000.0, doc="altitude reported for the UFV")
    sentinel_alt_m: float = param(8000.0, lo=0.0, hi=20000.0, doc="altitude of the sentinel's orbit")
    turn_accel_ms2: float = param(
        0.0,
        lo=0.0,
        hi=20.0,
        doc="GUIDED_CHANGE_HEADING param3 (ArduPlane: centripetal accel); 0 = g tan(jsbsim.bank_limit_deg)",
    )
    loiter_radius_m: float = param(
        2500.0,
        lo=-32767.0,
        hi=32767.0,
        doc="WP_LOITER_RAD: orbit radius of LOITER, RTL and GUIDED (positive clockwise, as ArduPlane)",
    )
    ack_timeout_s: float = param(0.5, lo=0.01, hi=10.0, doc="pilot: wall time before a command is resent")
    retries: int = param(3, lo=0, hi=10, doc="pilot: resends of a command without ACK")
    lockstep_timeout_s: float = param(
        10.0, lo=0.1, hi=600.0, doc="fleet: wall time it waits at a decision point for the pilot's commands"
    )
    connect_timeout_s: float = param(
        30.0, lo=0.5, hi=3600.0, doc="fleet and pilot: wall time they wait for each other before giving up"
    )


def turn_accel_ms2(cfg: MavlinkConfig, bank_limit_deg: float) -> float:
    """GUIDED_CHANGE_HEADING param3 the pilot sends (ArduPlane: the turn's most centripetal acceleration):
    `mavlink.turn_accel_ms2` if set (runs written before it followed the bank limit hold 5.66), else a
    level turn at the mission's bank limit, jsbsim.bank_limit_deg (30 deg: 5.66 m/s^2)."""
    return cfg.turn_accel_ms2 or lateral_accel_ms2(bank_limit_deg)
