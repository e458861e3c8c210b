"""The frames a vehicle reports about itself: identity, status, position, the UFV as traffic, text.

Why ArduPlane's shapes: a ground station cannot then tell a simulated searcher from an ArduPlane
(HEARTBEAT FIXED_WING + ARDUPILOTMEGA with ArduPlane mode numbers, GLOBAL_POSITION_INT hdg = course
over ground, the UFV as ADSB_VEHICLE, which QGroundControl shows only when a vehicle it knows sends it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from aerosurv_fdm.geodesy import wrap_pi
from aerosurv_fdm.mavlink import constants as mav
from aerosurv_fdm.mavlink import modes
from aerosurv_fdm.mavlink.codec import Codec, layout

FLIGHT_SW_VERSION = 0x04050000  # reported as ArduPlane 4.5 (the command semantics followed)
TEXT_LEN = 50


@dataclass(slots=True)
class AircraftState:
    """What telemetry reports of an aircraft (true course and heading in degrees, SI units)."""

    lat_deg: float
    lon_deg: float
    alt_m: float
    course_deg: float
    groundspeed_ms: float
    climb_ms: float = 0.0
    roll_rad: float = 0.0
    pitch_rad: float = 0.0


@dataclass(slots=True)
class TargetReport:
    """The UFV as non-cooperative traffic."""

    lat_deg: float
    lon_deg: float
    alt_m: float
    course_deg: float
    speed_ms: float
    icao: int
    callsign: str = "UFV1"


def boot_wrap_ms(dt_s: float) -> int:
    """Where the fleet's time_boot_ms (a uint32, 49.7 days) wraps: the largest multiple of the decision step
    that fits, so that decision points stay multiples of the step however long a run flies."""
    dt_ms = round(dt_s * 1000)
    return dt_ms * (2**32 // dt_ms)


def deg_e7(value: float) -> int:
    return round(value * 1e7)


def _clamp(value: float, lo: int, hi: int) -> int:
    return int(max(lo, min(hi, round(value))))


def _mm(value_m: float) -> int:
    return max(-(2**31), min(2**31 - 1, round(value_m * 1000.0)))


def _cdeg(course_deg: float) -> int:
    return round(course_deg * 100) % 36000


# the hot messages, encoded positionally (`Codec.frame`) in the field order named here
HEARTBEAT = layout("HEARTBEAT", "type autopilot base_mode custom_mode system_status mavlink_version")
GLOBAL_POSITION_INT = layout("GLOBAL_POSITION_INT", "time_boot_ms lat lon alt relative_alt vx vy vz hdg")
ADSB_VEHICLE = layout(
    "ADSB_VEHICLE",
    "ICAO_address lat lon altitude_type altitude heading hor_velocity ver_velocity callsign emitter_type tslc flags"
    " squawk",
)
_BASE_MODE = mav.MODE_FLAG_CUSTOM | mav.MODE_FLAG_ARMED | mav.MODE_FLAG_STABILIZE


def heartbeat(codec: Codec, mode: int) -> bytes:
    base = _BASE_MODE | mav.MODE_FLAG_GUIDED if mode == modes.GUIDED else _BASE_MODE
    return codec.frame(HEARTBEAT, mav.TYPE_FIXED_WING, mav.AUTOPILOT_ARDUPILOTMEGA, base, mode, mav.STATE_ACTIVE, 3)


def sys_status(codec: Codec) -> bytes:
    s = mav.SENSORS_PRESENT
    return codec.encode(
        "SYS_STATUS",
        onboard_control_sensors_present=s,
        onboard_control_sensors_enabled=s,
        onboard_control_sensors_health=s,
        load=200,
        voltage_battery=24000,
        current_battery=1000,
        battery_remaining=90,
        drop_rate_comm=0,
        errors_comm=0,
        errors_count1=0,
        errors_count2=0,
        errors_count3=0,
        errors_count4=0,
    )


def extended_sys_state(codec: Codec) -> bytes:
    """In the air: a simulated aircraft is airborne from its first frame to its last (it never lands)."""
    return codec.encode("EXTENDED_SYS_STATE", vtol_state=mav.VTOL_STATE_UNDEFINED, landed_state=mav.LANDED_STATE_IN_AIR)


def gps_raw(codec: Codec, st: AircraftState, time_ms: int) -> bytes:
    return codec.encode(
        "GPS_RAW_INT",
        time_usec=time_ms * 1000,
        fix_type=mav.GPS_FIX_3D,
        lat=deg_e7(st.lat_deg),
        lon=deg_e7(st.lon_deg),
        alt=_mm(st.alt_m),
        eph=80,
        epv=120,
        vel=_clamp(st.groundspeed_ms * 100, 0, 65534),
        cog=_cdeg(st.course_deg),
        satellites_visible=14,
    )


def global_position(codec: Codec, st: AircraftState, time_ms: int, home_alt_m: float) -> bytes:
    """GLOBAL_POSITION_INT: what the pilot and a ground station's map read (hdg = course over ground)."""
    course, v, alt_mm = math.radians(st.course_deg), st.groundspeed_ms * 100.0, st.alt_m * 1000.0
    return codec.frame(
        GLOBAL_POSITION_INT,
        time_ms % 2**32,
        round(st.lat_deg * 1e7),
        round(st.lon_deg * 1e7),
        max(-(2**31), min(2**31 - 1, round(alt_mm))),
        max(-(2**31), min(2**31 - 1, round((st.alt_m - home_alt_m) * 1000.0))),
        max(-32768, min(32767, round(v * math.cos(course)))),
        max(-32768, min(32767, round(v * math.sin(course)))),
        max(-32768, min(32767, round(st.climb_ms * -100.0))),
        round(st.course_deg * 100) % 36000,
    )


def attitude(codec: Codec, st: AircraftState, time_ms: int) -> bytes:
    course = math.radians(st.course_deg)
    return codec.encode(
        "ATTITUDE",
        time_boot_ms=time_ms % 2**32,
        roll=st.roll_rad,
        pitch=st.pitch_rad,
        yaw=wrap_pi(course),
        rollspeed=0.0,
        pitchspeed=0.0,
        yawspeed=0.0,
    )


def vfr_hud(codec: Codec, st: AircraftState) -> bytes:
    return codec.encode(
        "VFR_HUD",
        airspeed=st.groundspeed_ms,
        groundspeed=st.groundspeed_ms,
        heading=int(round(st.course_deg)) % 360,
        throttle=60,
        alt=st.alt_m,
        climb=st.climb_ms,
    )


def adsb(codec: Codec, target: TargetReport) -> bytes:
    return codec.frame(
        ADSB_VEHICLE,
        target.icao,
        deg_e7(target.lat_deg),
        deg_e7(target.lon_deg),
        mav.ADSB_ALTITUDE_GEOMETRIC,
        _mm(target.alt_m),
        _cdeg(target.course_deg),
        _clamp(target.speed_ms * 100, 0, 65535),
        0,
        target.callsign.encode()[:8],
        mav.ADSB_EMITTER_UAV,
        0,
        mav.ADSB_FLAGS,
        0o1200,
    )


def statustext(codec: Codec, text: str, severity: int = mav.SEVERITY_INFO, text_id: int = 0) -> list[bytes]:
    """STATUSTEXT frames of one text: one frame up to 50 characters, else 50-character chunks under `text_id`
    (MAVLink 2 chunking; a chunk shorter than 50, empty if need be, ends the text)."""
    raw = text.encode()
    if len(raw) <= TEXT_LEN:
        return [codec.encode("STATUSTEXT", severity=severity, text=raw, id=0, chunk_seq=0)]
    chunks = [raw[i : i + TEXT_LEN] for i in range(0, len(raw), TEXT_LEN)]
    if len(chunks[-1]) == TEXT_LEN:
        chunks.append(b"")
    return [
        codec.encode("STATUSTEXT", severity=severity, text=chunk, id=text_id, chunk_seq=k)
        for k, chunk in enumerate(chunks[:256])
    ]


def home_position(codec: Codec, home: AircraftState, time_ms: int) -> bytes:
    return codec.encode(
        "HOME_POSITION",
        latitude=deg_e7(home.lat_deg),
        longitude=deg_e7(home.lon_deg),
        altitude=_mm(home.alt_m),
        x=0.0,
        y=0.0,
        z=0.0,
        q=[1.0, 0.0, 0.0, 0.0],
        approach_x=0.0,
        approach_y=0.0,
        approach_z=0.0,
        time_usec=time_ms * 1000,
    )


def autopilot_version(codec: Codec) -> bytes:
    return codec.encode(
        "AUTOPILOT_VERSION",
        capabilities=mav.CAPABILITIES,
        flight_sw_version=FLIGHT_SW_VERSION,
        middleware_sw_version=0,
        os_sw_version=0,
        board_version=0,
        flight_custom_version=[0] * 8,
        middleware_custom_version=[0] * 8,
        os_custom_version=[0] * 8,
        vendor_id=0,
        product_id=0,
        uid=codec.sysid,
    )


WIND = layout("WIND", "direction speed speed_z")


def wind(codec: Codec, east_ms: float, north_ms: float) -> bytes:
    """ArduPilot's WIND (168) of an air velocity (east, north, m/s, where the air goes): the direction it
    comes FROM (deg, as a ground station draws it), its speed, and no vertical wind."""
    speed = math.hypot(east_ms, north_ms)
    from_deg = math.degrees(math.atan2(-east_ms, -north_ms)) % 360.0 if speed > 0 else 0.0
    return codec.frame(WIND, from_deg, speed, 0.0)
