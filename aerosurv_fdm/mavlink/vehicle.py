"""One simulated aircraft as a MAVLink vehicle: it answers every message addressed to it, like ArduPlane.

Why: a ground station or the pilot must not be able to tell a simulated searcher from an ArduPlane.
The endpoint routes each message to the protocol that owns it (control.py for modes and guidance,
params.py, mission_items.py, ftp.py, streams.py for SET_MESSAGE_INTERVAL) and answers everything:
what it cannot or must not do is refused with ArduPlane's result codes and a STATUSTEXT saying why,
and counted, never raised. It owns no socket and no world: the fleet feeds it messages and turns
what changed (guidance, parameters) into flight.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

from aerosurv_fdm.mavlink import constants as mav
from aerosurv_fdm.mavlink import ftp, modes, params, telemetry
from aerosurv_fdm.mavlink.codec import Codec, layout
from aerosurv_fdm.mavlink.constants import Message
from aerosurv_fdm.mavlink.control import ACCEPTED, Control, Guidance, Verdict
from aerosurv_fdm.mavlink.mission_items import MissionLists, goto_position, is_guided_goto
from aerosurv_fdm.mavlink.parser import count
from aerosurv_fdm.mavlink.streams import Streams
from aerosurv_fdm.mavlink.telemetry import AircraftState

HEADING_TYPE_COURSE, HEADING_TYPE_HEADING = 0, 1
MAX_ORBIT_M = 32767.0  # the largest WP_LOITER_RAD; a go-to's own radius may not exceed it either
COMPID_AUTOPILOT = 1
STREAMED_ON_REQUEST = frozenset(
    {"GLOBAL_POSITION_INT", "ATTITUDE", "VFR_HUD", "GPS_RAW_INT", "SYS_STATUS", "EXTENDED_SYS_STATE"}
)
CMD_GUIDED_CHANGE_HEADING = mav.CMD_GUIDED_CHANGE_HEADING
COMMAND_ACK = layout("COMMAND_ACK", "command result progress result_param2 target_system target_component")
MISSION_RESULT = {  # MAV_RESULT of a refused guided go-to -> MAV_MISSION_RESULT
    mav.RESULT_DENIED: mav.MISSION_INVALID,
    mav.RESULT_FAILED: mav.MISSION_DENIED,
    mav.RESULT_TEMPORARILY_REJECTED: mav.MISSION_DENIED,
}


def _finite(*values: float) -> bool:
    return all(math.isfinite(v) for v in values)


def valid_latlon(lat: float, lon: float) -> bool:
    return _finite(lat, lon) and -90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0 and (lat, lon) != (0.0, 0.0)


@dataclass(slots=True)
class Reply:
    """What one message caused: frames for its link, frames for every link, and what the fleet must apply."""

    frames: list[bytes] = field(default_factory=list)
    broadcast: list[bytes] = field(default_factory=list)
    guidance_changed: bool = False
    param: str = ""  # name of a parameter that changed
    wanted: list[str] = field(default_factory=list)  # streamed messages asked for now (REQUEST_MESSAGE)


class VehicleEndpoint:
    """A searcher (guidable, starts in AUTO) or the sentinel (not guidable, LOITER)."""

    def __init__(
        self,
        codec: Codec,
        guidable: bool,
        home: AircraftState,
        table: params.Table,
        missions: MissionLists,
        pilot_sysid: int,
    ) -> None:
        self.codec = codec
        self.sysid = codec.sysid
        self.guidable = guidable
        self.home = home
        self.params = table
        self.missions = missions
        self.control = Control(guidable, pilot_sysid)
        self.pilot = pilot_sysid
        self.stats: Counter[str] = Counter()
        self.boot_ms = 0
        self._lists_sent: dict[tuple[int, int], float] = {}  # requester -> when it last got the whole table
        self._text_id = 0  # id of the last chunked STATUSTEXT

    @property
    def mode(self) -> int:
        return self.control.mode

    @property
    def guidance(self) -> Guidance:
        return self.control.guidance

    @property
    def decisions(self) -> int:
        return self.control.decisions

    # --- helpers ------------------------------------------------------------------------------

    def _count(self, reason: str, detail: str) -> None:
        count(self.stats, reason, f"vehicle {self.sysid}: {detail}")

    def _text(self, text: str, severity: int = mav.SEVERITY_WARNING) -> list[bytes]:
        self._text_id = self._text_id % 65535 + 1
        return telemetry.statustext(self.codec, text, severity, self._text_id)

    def _ack(self, msg: Message, command: int, result: int) -> bytes:
        return self.codec.frame(COMMAND_ACK, command, result, 0, 0, msg.get_srcSystem(), msg.get_srcComponent())

    def for_me(self, msg: Message) -> bool:
        """True if the message is addressed to this vehicle's autopilot (or to all components)."""
        system = getattr(msg, "target_system", None)
        if system is None:
            return False
        component = getattr(msg, "target_component", 0)
        return system == self.sysid and component in (0, COMPID_AUTOPILOT)

    # --- dispatch -----------------------------------------------------------------------------

    def handle(self, msg: Message, now: float, streams: Streams) -> Reply:
        """Answer one message addressed to this vehicle; never raises on field values."""
        kind = msg.get_type()
        if kind in ("COMMAND_LONG", "COMMAND_INT"):
            return self._command(msg, kind == "COMMAND_INT", now, streams)
        if kind == "SET_MODE":
            before = self._before()
            verdict = (
                self.control.set_mode(msg.custom_mode, msg.get_srcSystem())
                if msg.base_mode & mav.MODE_FLAG_CUSTOM
                else Verdict(mav.RESULT_DENIED, "SET_MODE needs base_mode CUSTOM_MODE_ENABLED")
            )
            return self._verdict(msg, mav.MSG_ID_SET_MODE, verdict, before)
        if kind.startswith("PARAM_"):
            return self._param(msg, now)
        if is_guided_goto(msg):
            return self._goto(msg)
        if kind.startswith("MISSION_"):
            answer = self.missions.handle(self.codec, msg)
            reply = Reply(answer.frames)
            if answer.refused:
                self._count(answer.refused, answer.reason)
                if answer.reason and answer.refused != "ignored":
                    reply.frames += self._text(answer.reason)
            return reply
        if kind == "FILE_TRANSFER_PROTOCOL":
            self.stats["ftp_nak"] += 1
            return Reply([ftp.nak(self.codec, msg)])
        self._count("ignored", kind)
        return Reply()

    def _before(self) -> tuple[int, int | None, int]:
        c = self.control
        return c.mode, c.held_by, c.guidance.serial

    def _verdict(self, msg: Message, command: int, verdict: Verdict, before: tuple[int, int | None, int]) -> Reply:
        """The ACK of a mode or guidance command, the reason if refused, and news for every link if it changed."""
        reply = Reply([self._ack(msg, command, verdict.result)])
        self._changes(reply, before)
        if not verdict.accepted:
            self._refused(reply, msg, f"{mav.command_name(command).removeprefix('MAV_CMD_')}: {verdict.reason}",
                          verdict.result)
        return reply

    def _refused(self, reply: Reply, msg: Message, why: str, result: int) -> None:
        name = "temporarily_rejected" if result == mav.RESULT_TEMPORARILY_REJECTED else "refused"
        self._count(name, why)
        if msg.get_srcSystem() != self.pilot:  # a person reads STATUSTEXT; the pilot reads result codes
            reply.frames += self._text(why)

    def _changes(self, reply: Reply, before: tuple[int, int | None, int]) -> None:
        mode, held_by, serial = before
        c = self.control
        reply.guidance_changed = c.guidance.serial != serial
        if c.mode != mode:
            reply.broadcast.append(telemetry.heartbeat(self.codec, c.mode))  # everyone learns the mode at once
        if c.held_by != held_by:
            text = (
                f"operator {c.held_by} holds searcher {self.sysid} ({modes.name(c.mode)}); AUTO hands it back"
                if c.held_by is not None
                else f"searcher {self.sysid} back to the policy"
            )
            reply.broadcast += self._text(text, mav.SEVERITY_INFO)

    # --- commands -----------------------------------------------------------------------------

    def _command(self, msg: Message, is_int: bool, now: float, streams: Streams) -> Reply:
        cmd, src = msg.command, msg.get_srcSystem()
        p1, p2, p3 = msg.param1, msg.param2, msg.param3
        control = self.control
        before = self._before()
        if cmd == CMD_GUIDED_CHANGE_HEADING:
            verdict = self._heading(p1, p2, p3, src)
            if verdict is ACCEPTED and src == self.pilot:  # the pilot's every decision: only the course changed
                return Reply([self._ack(msg, cmd, mav.RESULT_ACCEPTED)], guidance_changed=True)
            return self._verdict(msg, cmd, verdict, before)
        if cmd == mav.CMD_DO_SET_MODE:
            verdict = (
                control.set_mode(p2, src)
                if _finite(p1) and int(p1) & 1
                else Verdict(mav.RESULT_DENIED, "param1 must have bit 0 (custom mode) set")
            )
        elif cmd == mav.CMD_DO_REPOSITION:
            lat, lon = (msg.x / 1e7, msg.y / 1e7) if is_int else (msg.param5, msg.param6)
            flags = p2 if _finite(p2) else 0.0
            verdict = self._reposition(int(flags) & mav.REPOSITION_FLAG_CHANGE_MODE, p3, lat, lon, src)
        elif cmd == mav.CMD_NAV_RETURN_TO_LAUNCH:
            verdict = control.set_mode(modes.RTL, src)
        elif cmd == mav.CMD_NAV_LOITER_UNLIM:
            verdict = control.set_mode(modes.LOITER, src)
        elif cmd == mav.CMD_MISSION_START:
            verdict = control.set_mode(modes.AUTO, src)
        elif cmd == mav.CMD_COMPONENT_ARM_DISARM:
            verdict = (
                ACCEPTED
                if p1 == 1.0
                else Verdict(mav.RESULT_DENIED, "airborne: disarming in flight is refused")
            )
        elif cmd == mav.CMD_DO_CHANGE_SPEED:
            speed = self.params["AIRSPEED_CRUISE"] if "AIRSPEED_CRUISE" in self.params.index else 0.0
            verdict = Verdict(mav.RESULT_DENIED, f"the speed is fixed at {speed:g} m/s: the policy is trained for it")
        elif cmd == mav.CMD_DO_SET_HOME:
            verdict = Verdict(mav.RESULT_DENIED, "home is the start position of the episode")
        elif cmd == mav.CMD_SET_MESSAGE_INTERVAL:
            why = streams.set_interval(self.sysid, p1, p2, now)
            verdict = Verdict(mav.RESULT_DENIED, why) if why else ACCEPTED
        else:
            return self._request(msg, cmd, p1, streams)
        return self._verdict(msg, cmd, verdict, before)

    def _request(self, msg: Message, cmd: int, p1: float, streams: Streams) -> Reply:
        """Commands that ask for a message: the ACK, then the message."""
        wanted = mav.message_name(int(p1)) if cmd == mav.CMD_REQUEST_MESSAGE and _finite(p1) and p1 >= 0 else None
        if cmd == mav.CMD_GET_HOME_POSITION or wanted == "HOME_POSITION":
            return Reply([self._ack(msg, cmd, mav.RESULT_ACCEPTED), self.home_position()])
        if cmd == mav.CMD_REQUEST_AUTOPILOT_CAPABILITIES or wanted == "AUTOPILOT_VERSION":
            return Reply([self._ack(msg, cmd, mav.RESULT_ACCEPTED), telemetry.autopilot_version(self.codec)])
        if cmd == mav.CMD_GET_MESSAGE_INTERVAL:
            msgid = int(p1) if _finite(p1) and 0 <= p1 < 2**16 else 0
            interval = streams.interval_us(self.sysid, p1)
            frame = self.codec.encode("MESSAGE_INTERVAL", message_id=msgid, interval_us=interval)
            return Reply([self._ack(msg, cmd, mav.RESULT_ACCEPTED), frame])
        if cmd == mav.CMD_REQUEST_MESSAGE:
            if wanted in STREAMED_ON_REQUEST:
                return Reply([self._ack(msg, cmd, mav.RESULT_ACCEPTED)], wanted=[wanted])
            reply = Reply([self._ack(msg, cmd, mav.RESULT_DENIED)])
            self._refused(reply, msg, f"REQUEST_MESSAGE: message {p1:g} is not provided", mav.RESULT_DENIED)
            return reply
        self._count("unsupported", mav.command_name(cmd))
        return Reply([self._ack(msg, cmd, mav.RESULT_UNSUPPORTED)])

    def _heading(self, heading_type: float, heading: float, accel: float, src: int) -> Verdict:
        """GUIDED_CHANGE_HEADING, ArduPlane semantics: course over ground (or heading), held until changed."""
        if heading_type not in (HEADING_TYPE_COURSE, HEADING_TYPE_HEADING):
            return Verdict(mav.RESULT_DENIED, f"heading type {heading_type:g}: 0 (course) or 1 (heading)")
        if not (math.isfinite(heading) and math.isfinite(accel) and 0.0 <= heading < 360.0):
            return Verdict(mav.RESULT_DENIED, f"course {heading:g}: must be in [0, 360)")
        return self.control.guide(Guidance("course", float(heading)), src)

    def _reposition(self, change_mode: int, radius_m: float, lat: float, lon: float, src: int) -> Verdict:
        """Fly to a point and orbit it (radius param3 if given, else WP_LOITER_RAD; negative: counter-clockwise)."""
        if not valid_latlon(lat, lon):
            return Verdict(mav.RESULT_DENIED, f"no such position ({lat:g}, {lon:g})")
        if _finite(radius_m) and abs(radius_m) > MAX_ORBIT_M:
            return Verdict(mav.RESULT_DENIED, f"orbit radius {radius_m:g} m: at most {MAX_ORBIT_M:g} m")
        radius = float(radius_m) if _finite(radius_m) and abs(radius_m) >= 1.0 else None
        target = Guidance("point", point=(float(lat), float(lon)), radius_m=radius)
        return self.control.guide(target, src, switch_mode=bool(change_mode))

    def _goto(self, msg: Message) -> Reply:
        """The legacy guided go-to (MISSION_ITEM current = 2): a reposition that enters GUIDED, MISSION_ACK'ed."""
        before = self._before()
        lat, lon = goto_position(msg)
        verdict = self._reposition(1, math.nan, lat, lon, msg.get_srcSystem())
        result = mav.MISSION_ACCEPTED if verdict.accepted else MISSION_RESULT.get(verdict.result, mav.MISSION_DENIED)
        reply = Reply([self.codec.encode("MISSION_ACK", target_system=msg.get_srcSystem(),
                                         target_component=msg.get_srcComponent(), type=result, mission_type=0)])
        self._changes(reply, before)
        if not verdict.accepted:
            self._refused(reply, msg, f"guided go-to: {verdict.reason}", verdict.result)
        return reply

    # --- parameters ---------------------------------------------------------------------------

    def _param(self, msg: Message, now: float) -> Reply:
        kind, table = msg.get_type(), self.params
        if kind == "PARAM_REQUEST_LIST":
            requester = (msg.get_srcSystem(), msg.get_srcComponent())
            if now - self._lists_sent.get(requester, -math.inf) < params.LIST_INTERVAL_S:
                self._count("param_list_flood", f"from {requester}")
                return Reply()
            self._lists_sent[requester] = now
            return Reply([params.value_frame(self.codec, table, s.name) for s in table.specs])
        if kind == "PARAM_REQUEST_READ":
            index = msg.param_index
            if index >= 0:
                if index >= len(table):
                    self._count("param_bad_index", str(index))
                    return Reply()
                return Reply([params.value_frame(self.codec, table, table.specs[index].name)])
            return self._param_named(msg, lambda name: Reply([params.value_frame(self.codec, table, name)]))
        if kind == "PARAM_SET":
            return self._param_named(msg, lambda name: self._param_set(name, msg.param_value))
        self._count("ignored", kind)
        return Reply()

    def _param_named(self, msg: Message, then: Callable[[str], Reply]) -> Reply:
        name = params.param_id(msg)
        if name not in self.params.index:
            self._count("param_unknown", name)
            return Reply(self._text(f"no parameter {name}")) if msg.get_type() == "PARAM_SET" else Reply()
        return then(name)

    def _param_set(self, name: str, value: float) -> Reply:
        why = self.params.set(name, float(value))
        frame = params.value_frame(self.codec, self.params, name)
        if why:
            self._count("param_refused", why)
            return Reply([frame, *self._text(why)])
        return Reply(broadcast=[frame], param=name)  # every ground station learns the new value

    # --- frames the fleet asks for ------------------------------------------------------------

    def home_position(self) -> bytes:
        return telemetry.home_position(self.codec, self.home, self.boot_ms)
