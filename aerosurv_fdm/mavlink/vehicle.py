"""One simulated aircraft as a MAVLink vehicle: its telemetry frames and its command handling.

Why: a ground station or the pilot must not be able to tell a simulated searcher from an
ArduPlane in GUIDED. The endpoint speaks ArduPlane's identity, mode numbers and ACK semantics
and turns an accepted guidance command into a course target for the searcher's autopilot;
everything it cannot or must not do is answered (UNSUPPORTED, DENIED, FAILED) and counted,
never raised. It owns no socket and no world: the fleet feeds it states and messages.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass, field

from aerosurv_fdm.mavlink import link
from aerosurv_fdm.mavlink.link import Message

# ArduPlane custom mode numbers (Plane/mode.h)
MODE_MANUAL, MODE_AUTO, MODE_RTL, MODE_LOITER, MODE_GUIDED = 0, 10, 11, 12, 15
MODE_NAMES = {
    MODE_MANUAL: "MANUAL",
    MODE_AUTO: "AUTO",
    MODE_RTL: "RTL",
    MODE_LOITER: "LOITER",
    MODE_GUIDED: "GUIDED",
}
HEADING_TYPE_COURSE, HEADING_TYPE_HEADING = 0, 1
COMPID_AUTOPILOT = 1


@dataclass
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


@dataclass
class TargetReport:
    """The UFV as non-cooperative traffic."""

    lat_deg: float
    lon_deg: float
    alt_m: float
    course_deg: float
    speed_ms: float
    icao: int
    callsign: str = "UFV1"


@dataclass
class Guidance:
    """The latest accepted guidance: a true course, or a point to fly to (re-aimed as it flies)."""

    course_deg: float | None = None
    point: tuple[float, float] | None = None  # lat, lon deg
    serial: int = 0  # increments on every accepted guidance command


def _deg_e7(value: float) -> int:
    return int(round(value * 1e7))


def _clamp(value: float, lo: int, hi: int) -> int:
    return int(max(lo, min(hi, round(value))))


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def valid_latlon(lat: float, lon: float) -> bool:
    return _finite(lat, lon) and -90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0 and (lat, lon) != (0.0, 0.0)


@dataclass
class Reply:
    """Frames to send back to the link the message came from, and what changed."""

    frames: list[bytes] = field(default_factory=list)
    guidance_changed: bool = False


class VehicleEndpoint:
    """A searcher (guidable, starts in AUTO) or the sentinel (not guidable, LOITER)."""

    def __init__(
        self, codec: link.Codec, guidable: bool, home: AircraftState, params: dict[str, float] | None = None
    ) -> None:
        self.codec = codec
        self.sysid = codec.sysid
        self.guidable = guidable
        self.mode = MODE_AUTO if guidable else MODE_LOITER
        self.home = home
        self.params = dict(params or {})
        self.guidance = Guidance()
        self.decisions = 0  # guidance commands accepted (the fleet's lock-step counts them)
        self.stats: Counter[str] = Counter()
        self.boot_ms = 0

    # --- telemetry ----------------------------------------------------------------------------

    def _frame(self, name: str, **fields: object) -> bytes:
        return self.codec.encode(name, **fields)

    def heartbeat(self) -> bytes:
        base = link.MODE_FLAG_CUSTOM | link.MODE_FLAG_ARMED | link.MODE_FLAG_STABILIZE
        if self.mode == MODE_GUIDED:
            base |= link.MODE_FLAG_GUIDED
        return self._frame(
            "HEARTBEAT",
            type=link.TYPE_FIXED_WING,
            autopilot=link.AUTOPILOT_ARDUPILOTMEGA,
            base_mode=base,
            custom_mode=self.mode,
            system_status=link.STATE_ACTIVE,
            mavlink_version=3,
        )

    def sys_status(self) -> bytes:
        s = link.SENSORS_PRESENT
        return self._frame(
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

    def gps_raw(self, st: AircraftState, time_ms: int) -> bytes:
        return self._frame(
            "GPS_RAW_INT",
            time_usec=time_ms * 1000,
            fix_type=link.GPS_FIX_3D,
            lat=_deg_e7(st.lat_deg),
            lon=_deg_e7(st.lon_deg),
            alt=_clamp(st.alt_m * 1000, -(2**31), 2**31 - 1),
            eph=80,
            epv=120,
            vel=_clamp(st.groundspeed_ms * 100, 0, 65534),
            cog=int(round(st.course_deg * 100)) % 36000,
            satellites_visible=14,
        )

    def global_position(self, st: AircraftState, time_ms: int) -> bytes:
        """GLOBAL_POSITION_INT: what the pilot and a GCS map read (hdg = course over ground)."""
        self.boot_ms = time_ms
        course = math.radians(st.course_deg)
        vn, ve = st.groundspeed_ms * math.cos(course), st.groundspeed_ms * math.sin(course)
        return self._frame(
            "GLOBAL_POSITION_INT",
            time_boot_ms=time_ms % 2**32,
            lat=_deg_e7(st.lat_deg),
            lon=_deg_e7(st.lon_deg),
            alt=_clamp(st.alt_m * 1000, -(2**31), 2**31 - 1),
            relative_alt=_clamp((st.alt_m - self.home.alt_m) * 1000, -(2**31), 2**31 - 1),
            vx=_clamp(vn * 100, -32768, 32767),
            vy=_clamp(ve * 100, -32768, 32767),
            vz=_clamp(-st.climb_ms * 100, -32768, 32767),
            hdg=int(round(st.course_deg * 100)) % 36000,
        )

    def position(self, st: AircraftState, time_ms: int) -> list[bytes]:
        """GLOBAL_POSITION_INT, ATTITUDE and VFR_HUD (one 4 Hz group)."""
        course = math.radians(st.course_deg)
        return [
            self.global_position(st, time_ms),
            self._frame(
                "ATTITUDE",
                time_boot_ms=time_ms % 2**32,
                roll=st.roll_rad,
                pitch=st.pitch_rad,
                yaw=math.atan2(math.sin(course), math.cos(course)),
                rollspeed=0.0,
                pitchspeed=0.0,
                yawspeed=0.0,
            ),
            self._frame(
                "VFR_HUD",
                airspeed=st.groundspeed_ms,
                groundspeed=st.groundspeed_ms,
                heading=int(round(st.course_deg)) % 360,
                throttle=60,
                alt=st.alt_m,
                climb=st.climb_ms,
            ),
        ]

    def adsb(self, target: TargetReport) -> bytes:
        return self._frame(
            "ADSB_VEHICLE",
            ICAO_address=target.icao,
            lat=_deg_e7(target.lat_deg),
            lon=_deg_e7(target.lon_deg),
            altitude_type=link.ADSB_ALTITUDE_GEOMETRIC,
            altitude=_clamp(target.alt_m * 1000, -(2**31), 2**31 - 1),
            heading=int(round(target.course_deg * 100)) % 36000,
            hor_velocity=_clamp(target.speed_ms * 100, 0, 65535),
            ver_velocity=0,
            callsign=target.callsign.encode()[:8],
            emitter_type=link.ADSB_EMITTER_UAV,
            tslc=0,
            flags=link.ADSB_FLAGS,
            squawk=0o1200,
        )

    def statustext(self, text: str, severity: int = 6) -> bytes:
        return self._frame("STATUSTEXT", severity=severity, text=text.encode()[:50], id=0, chunk_seq=0)

    # --- commands -----------------------------------------------------------------------------

    def _count(self, reason: str, detail: str) -> None:
        link.count(self.stats, reason, f"vehicle {self.sysid}: {detail}")

    def _ack(self, msg: Message, command: int, result: int) -> bytes:
        self.stats[f"ack_{result}"] += 1
        return self._frame(
            "COMMAND_ACK",
            command=command,
            result=result,
            progress=0,
            result_param2=0,
            target_system=msg.get_srcSystem(),
            target_component=msg.get_srcComponent(),
        )

    def for_me(self, msg: Message) -> bool:
        """True if the message is addressed to this vehicle's autopilot (or to all components)."""
        system = getattr(msg, "target_system", None)
        if system is None:
            return False
        component = getattr(msg, "target_component", 0)
        return system == self.sysid and component in (0, COMPID_AUTOPILOT)

    def handle(self, msg: Message) -> Reply:
        """Answer one message addressed to this vehicle; never raises on field values."""
        kind = msg.get_type()
        if kind == "COMMAND_LONG":
            return self._command(msg, is_int=False)
        if kind == "COMMAND_INT":
            return self._command(msg, is_int=True)
        if kind == "SET_MODE":
            result = (
                self._set_mode(msg.custom_mode)
                if msg.base_mode & link.MODE_FLAG_CUSTOM
                else link.RESULT_DENIED
            )
            return Reply([self._ack(msg, link.MSG_ID_SET_MODE, result)], result == link.RESULT_ACCEPTED)
        if kind == "PARAM_REQUEST_LIST":
            return Reply(self._param_values())
        if kind == "PARAM_REQUEST_READ":
            return Reply(self._param_values(msg.param_id, msg.param_index))
        if kind == "MISSION_REQUEST_LIST":
            return Reply(
                [
                    self._frame(
                        "MISSION_COUNT",
                        target_system=msg.get_srcSystem(),
                        target_component=msg.get_srcComponent(),
                        count=0,
                        mission_type=msg.mission_type,
                    )
                ]
            )
        self._count("ignored", kind)
        return Reply()

    def _param_values(self, name: str | None = None, index: int = -1) -> list[bytes]:
        names = sorted(self.params)
        frames = []
        for i, key in enumerate(names):
            if name is None or key == name or (index >= 0 and i == index):
                frames.append(
                    self._frame(
                        "PARAM_VALUE",
                        param_id=key.encode(),
                        param_value=float(self.params[key]),
                        param_type=link.PARAM_TYPE_REAL32,
                        param_count=len(names),
                        param_index=i,
                    )
                )
        return frames

    def _set_mode(self, custom_mode: float) -> int:
        if not self.guidable:
            return link.RESULT_FAILED
        if not _finite(custom_mode) or custom_mode not in (MODE_AUTO, MODE_GUIDED):
            return link.RESULT_FAILED
        mode = int(custom_mode)
        if mode != self.mode:
            self.guidance = Guidance(serial=self.guidance.serial + 1)  # ArduPlane: a mode change clears it
        self.mode = mode
        return link.RESULT_ACCEPTED

    def _command(self, msg: Message, is_int: bool) -> Reply:
        cmd = msg.command
        p1, p2, p3 = msg.param1, msg.param2, msg.param3
        changed = False
        if cmd == link.CMD_DO_SET_MODE:
            result = self._set_mode(p2) if _finite(p1) and int(p1) & 1 else link.RESULT_DENIED
            changed = result == link.RESULT_ACCEPTED
        elif cmd == link.CMD_GUIDED_CHANGE_HEADING:
            result = self._change_heading(p1, p2, p3)
            changed = result == link.RESULT_ACCEPTED
        elif cmd == link.CMD_DO_REPOSITION:
            if is_int:
                lat, lon = msg.x / 1e7, msg.y / 1e7
            else:
                lat, lon = msg.param5, msg.param6
            result = self._reposition(p2, lat, lon)
            changed = result == link.RESULT_ACCEPTED
        elif cmd in (link.CMD_GET_HOME_POSITION, link.CMD_REQUEST_AUTOPILOT_CAPABILITIES) or (
            cmd == link.CMD_REQUEST_MESSAGE
            and p1 in (link.MSG_ID_HOME_POSITION, link.MSG_ID_AUTOPILOT_VERSION)
        ):
            wants_home = cmd == link.CMD_GET_HOME_POSITION or p1 == link.MSG_ID_HOME_POSITION
            extra = self._home_position() if wants_home else self._autopilot_version()
            return Reply([self._ack(msg, cmd, link.RESULT_ACCEPTED), extra])
        else:
            self._count("unsupported", link.command_name(cmd))
            result = link.RESULT_UNSUPPORTED
        if result in (link.RESULT_DENIED, link.RESULT_FAILED):
            self._count("refused", f"{link.command_name(cmd)} p1={p1} p2={p2} -> {result}")
        return Reply([self._ack(msg, cmd, result)], changed)

    def _change_heading(self, heading_type: float, heading: float, accel: float) -> int:
        """ArduPlane semantics: FAILED outside GUIDED, DENIED for a bad type or course, else hold it."""
        if not self.guidable or self.mode != MODE_GUIDED:
            return link.RESULT_FAILED
        if heading_type not in (HEADING_TYPE_COURSE, HEADING_TYPE_HEADING):
            return link.RESULT_DENIED
        if not _finite(heading, accel) or not 0.0 <= heading < 360.0:
            return link.RESULT_DENIED
        self.guidance = Guidance(course_deg=float(heading), serial=self.guidance.serial + 1)
        self.decisions += 1
        return link.RESULT_ACCEPTED

    def _reposition(self, flags: float, lat: float, lon: float) -> int:
        if not self.guidable:
            return link.RESULT_FAILED
        if not valid_latlon(lat, lon):
            return link.RESULT_DENIED
        if self.mode != MODE_GUIDED:
            if not (_finite(flags) and int(flags) & link.REPOSITION_FLAG_CHANGE_MODE):
                return link.RESULT_FAILED
            self.mode = MODE_GUIDED
        self.guidance = Guidance(point=(float(lat), float(lon)), serial=self.guidance.serial + 1)
        self.decisions += 1
        return link.RESULT_ACCEPTED

    def _home_position(self) -> bytes:
        h = self.home
        return self._frame(
            "HOME_POSITION",
            latitude=_deg_e7(h.lat_deg),
            longitude=_deg_e7(h.lon_deg),
            altitude=_clamp(h.alt_m * 1000, -(2**31), 2**31 - 1),
            x=0.0,
            y=0.0,
            z=0.0,
            q=[1.0, 0.0, 0.0, 0.0],
            approach_x=0.0,
            approach_y=0.0,
            approach_z=0.0,
            time_usec=self.boot_ms * 1000,
        )

    def _autopilot_version(self) -> bytes:
        return self._frame(
            "AUTOPILOT_VERSION",
            capabilities=link.CAPABILITIES,
            flight_sw_version=0x04050000,
            middleware_sw_version=0,
            os_sw_version=0,
            board_version=0,
            flight_custom_version=[0] * 8,
            middleware_custom_version=[0] * 8,
            os_custom_version=[0] * 8,
            vendor_id=0,
            product_id=0,
            uid=self.sysid,
        )
