"""The project's only door to pymavlink: frame encoding, robust parsing, signing and UDP links.

Why one module: pymavlink's defaults are unsafe for a receiver (non-robust parsing on a raw
`MAVLink` object, a signature check that stores the stream timestamp before comparing the
HMAC, so one forged frame locks out the real key holder, parser state carried across UDP
datagrams). Wrapping it here fixes each once and keeps every other module free of its API.

Messages are read through pymavlink's message interface (field attributes, `get_type()`,
`get_srcSystem()`, ...): well-formed frames decode to `Decoded` tuples, everything else goes through
pymavlink's own parser and objects. Other modules build frames through `Codec.encode(NAME, **fields)`,
or, on the hot path, `Codec.frame(layout(NAME, FIELDS), *values)`.
"""

from __future__ import annotations

import os

os.environ["MAVLINK20"] = "1"  # before the dialect import: MAVLink 2 framing and signing

import binascii  # noqa: E402
import errno  # noqa: E402
import hashlib  # noqa: E402
import hmac  # noqa: E402
import inspect  # noqa: E402
import ipaddress  # noqa: E402
import logging  # noqa: E402
import operator  # noqa: E402
import select  # noqa: E402
import socket  # noqa: E402
import struct  # noqa: E402
import time  # noqa: E402
from collections import Counter, deque  # noqa: E402
from collections.abc import Iterable  # noqa: E402
from typing import Any, Protocol  # noqa: E402

from pymavlink.dialects.v20 import ardupilotmega as _mav  # noqa: E402

from aerosurv_fdm.errors import AerosurvError  # noqa: E402

Message = Any  # a `Decoded` or a pymavlink message object; typed loosely so no other module needs pymavlink
log = logging.getLogger("aerosurv.mavlink")


def count(stats: Counter[str], reason: str, detail: str = "") -> None:
    """Count an event and log the first three of its kind, then every 1000th (floods stay readable)."""
    stats[reason] += 1
    n = stats[reason]
    if n <= 3 or n % 1000 == 0:
        log.info("%s (%d so far)%s", reason, n, f": {detail}" if detail else "")


# --- constants the rest of the package uses ------------------------------------------------------
TYPE_FIXED_WING = _mav.MAV_TYPE_FIXED_WING
TYPE_GCS = _mav.MAV_TYPE_GCS
TYPE_ONBOARD_CONTROLLER = _mav.MAV_TYPE_ONBOARD_CONTROLLER
AUTOPILOT_ARDUPILOTMEGA = _mav.MAV_AUTOPILOT_ARDUPILOTMEGA
AUTOPILOT_INVALID = _mav.MAV_AUTOPILOT_INVALID
STATE_ACTIVE = _mav.MAV_STATE_ACTIVE
MODE_FLAG_CUSTOM = _mav.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
MODE_FLAG_ARMED = _mav.MAV_MODE_FLAG_SAFETY_ARMED
MODE_FLAG_STABILIZE = _mav.MAV_MODE_FLAG_STABILIZE_ENABLED
MODE_FLAG_GUIDED = _mav.MAV_MODE_FLAG_GUIDED_ENABLED
FRAME_GLOBAL = _mav.MAV_FRAME_GLOBAL
FRAME_GLOBAL_RELATIVE_ALT = _mav.MAV_FRAME_GLOBAL_RELATIVE_ALT
FRAME_GLOBAL_RELATIVE_ALT_INT = _mav.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT

CMD_DO_SET_MODE = _mav.MAV_CMD_DO_SET_MODE
CMD_DO_REPOSITION = _mav.MAV_CMD_DO_REPOSITION
CMD_GUIDED_CHANGE_HEADING = _mav.MAV_CMD_GUIDED_CHANGE_HEADING
CMD_REQUEST_MESSAGE = _mav.MAV_CMD_REQUEST_MESSAGE
CMD_GET_HOME_POSITION = _mav.MAV_CMD_GET_HOME_POSITION
CMD_REQUEST_AUTOPILOT_CAPABILITIES = _mav.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES
REPOSITION_FLAG_CHANGE_MODE = _mav.MAV_DO_REPOSITION_FLAGS_CHANGE_MODE

RESULT_ACCEPTED = _mav.MAV_RESULT_ACCEPTED
RESULT_DENIED = _mav.MAV_RESULT_DENIED
RESULT_UNSUPPORTED = _mav.MAV_RESULT_UNSUPPORTED
RESULT_FAILED = _mav.MAV_RESULT_FAILED
RESULT_TEMPORARILY_REJECTED = _mav.MAV_RESULT_TEMPORARILY_REJECTED

MSG_ID_SET_MODE = _mav.MAVLINK_MSG_ID_SET_MODE
MSG_ID_AUTOPILOT_VERSION = _mav.MAVLINK_MSG_ID_AUTOPILOT_VERSION
CMD_NAV_WAYPOINT = _mav.MAV_CMD_NAV_WAYPOINT
CMD_NAV_LOITER_UNLIM = _mav.MAV_CMD_NAV_LOITER_UNLIM
CMD_NAV_RETURN_TO_LAUNCH = _mav.MAV_CMD_NAV_RETURN_TO_LAUNCH
CMD_NAV_FENCE_CIRCLE_INCLUSION = _mav.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION
CMD_NAV_RALLY_POINT = _mav.MAV_CMD_NAV_RALLY_POINT
CMD_MISSION_START = _mav.MAV_CMD_MISSION_START
CMD_COMPONENT_ARM_DISARM = _mav.MAV_CMD_COMPONENT_ARM_DISARM
CMD_DO_CHANGE_SPEED = _mav.MAV_CMD_DO_CHANGE_SPEED
CMD_DO_SET_HOME = _mav.MAV_CMD_DO_SET_HOME
CMD_SET_MESSAGE_INTERVAL = _mav.MAV_CMD_SET_MESSAGE_INTERVAL
CMD_GET_MESSAGE_INTERVAL = _mav.MAV_CMD_GET_MESSAGE_INTERVAL

MISSION_TYPE_MISSION = _mav.MAV_MISSION_TYPE_MISSION
MISSION_TYPE_FENCE = _mav.MAV_MISSION_TYPE_FENCE
MISSION_TYPE_RALLY = _mav.MAV_MISSION_TYPE_RALLY
MISSION_ACCEPTED = _mav.MAV_MISSION_ACCEPTED
MISSION_DENIED = _mav.MAV_MISSION_DENIED
MISSION_UNSUPPORTED = _mav.MAV_MISSION_UNSUPPORTED
MISSION_INVALID_SEQUENCE = _mav.MAV_MISSION_INVALID_SEQUENCE
MISSION_INVALID = _mav.MAV_MISSION_INVALID

SEVERITY_WARNING = _mav.MAV_SEVERITY_WARNING
SEVERITY_INFO = _mav.MAV_SEVERITY_INFO

CAPABILITIES = (  # what the vehicles really do (AUTOPILOT_VERSION); no FTP, no offboard position targets
    _mav.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    | _mav.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
    | _mav.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    | _mav.MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT
    | _mav.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE
    | _mav.MAV_PROTOCOL_CAPABILITY_MISSION_RALLY
    | _mav.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
    | _mav.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST
)
SENSORS_PRESENT = (
    _mav.MAV_SYS_STATUS_SENSOR_3D_GYRO
    | _mav.MAV_SYS_STATUS_SENSOR_3D_ACCEL
    | _mav.MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
    | _mav.MAV_SYS_STATUS_SENSOR_DIFFERENTIAL_PRESSURE
    | _mav.MAV_SYS_STATUS_SENSOR_GPS
    | _mav.MAV_SYS_STATUS_SENSOR_ANGULAR_RATE_CONTROL
    | _mav.MAV_SYS_STATUS_SENSOR_ATTITUDE_STABILIZATION
    | _mav.MAV_SYS_STATUS_SENSOR_YAW_POSITION
    | _mav.MAV_SYS_STATUS_SENSOR_XY_POSITION_CONTROL
    | _mav.MAV_SYS_STATUS_SENSOR_MOTOR_OUTPUTS
    | _mav.MAV_SYS_STATUS_AHRS
    | _mav.MAV_SYS_STATUS_GEOFENCE
    | _mav.MAV_SYS_STATUS_PREARM_CHECK
)
ADSB_ALTITUDE_GEOMETRIC = _mav.ADSB_ALTITUDE_TYPE_GEOMETRIC
ADSB_EMITTER_UAV = _mav.ADSB_EMITTER_TYPE_UAV
ADSB_FLAGS = (
    _mav.ADSB_FLAGS_VALID_COORDS
    | _mav.ADSB_FLAGS_VALID_ALTITUDE
    | _mav.ADSB_FLAGS_VALID_HEADING
    | _mav.ADSB_FLAGS_VALID_VELOCITY
    | _mav.ADSB_FLAGS_VALID_CALLSIGN
    | _mav.ADSB_FLAGS_SIMULATED
)
GPS_FIX_3D = _mav.GPS_FIX_TYPE_3D_FIX
PARAM_TYPE_REAL32 = _mav.MAV_PARAM_TYPE_REAL32
PARAM_TYPE_INT16 = _mav.MAV_PARAM_TYPE_INT16

SIGNED_FLAG = _mav.MAVLINK_IFLAG_SIGNED
SIGNING_EPOCH_S = 1420070400  # 2015-01-01T00:00:00Z, the origin of signing timestamps
UNSIGNED_OK = frozenset({"HEARTBEAT", "RADIO_STATUS"})  # harmless ids accepted without a signature


class LinkError(AerosurvError):
    """A connection string or link that cannot be used, with what to change (a user error: rc 2)."""


def message_id(name: str) -> int:
    """MAVLink id of a message name ('HEARTBEAT' -> 0)."""
    return getattr(_mav, f"MAVLINK_MSG_ID_{name}")


def message_name(msgid: int) -> str | None:
    """Name of a message id ('HEARTBEAT'), None if the dialect has no such message."""
    cls = _mav.mavlink_map.get(msgid)
    return cls.msgname if cls is not None else None


def command_name(command: int) -> str:
    """'MAV_CMD_...' name of a command id, or its number."""
    entry = _mav.enums["MAV_CMD"].get(command)
    return entry.name if entry else str(command)


def signing_timestamp(now_s: float | None = None) -> int:
    """Signing timestamp (10 us units since 2015) for a wall-clock time."""
    return int(((time.time() if now_s is None else now_s) - SIGNING_EPOCH_S) * 100_000)


_REVERSED = bytes(int(f"{b:08b}"[::-1], 2) for b in range(256))
# the 2 wire bytes (little-endian, bits reflected back) of every CRC-16/CCITT value: one slice per frame
_CRC_WIRE = bytearray(131072)
_CRC_WIRE[0::2] = b"".join(bytes((r,)) * 256 for r in _REVERSED)
_CRC_WIRE[1::2] = _REVERSED * 256
_CRC_WIRE = bytes(_CRC_WIRE)


def x25_crc(data: bytes) -> int:
    """MAVLink's CRC-16/MCRF4XX, computed in C.

    Why not pymavlink's x25crc: it loops over the bytes in Python (about 4 us a frame). MCRF4XX is the
    bit-reflected form of CRC-16/CCITT, so binascii.crc_hqx over bit-reversed bytes, reversed back, is it.
    """
    crc = binascii.crc_hqx(data.translate(_REVERSED), 0xFFFF)
    return _REVERSED[crc >> 8] | _REVERSED[crc & 0xFF] << 8


def _crc_wire(data: bytes) -> bytes:
    """`x25_crc` of data as the two bytes a frame carries."""
    c = binascii.crc_hqx(data.translate(_REVERSED), 0xFFFF) * 2
    return _CRC_WIRE[c : c + 2]


class Decoded(tuple):
    """A message decoded by the fast path: its fields, then (src system, src component, seq, frame, link id).

    Why a tuple: building it is one C call, and its fields are read through C itemgetters, where a
    pymavlink message costs a header object and two dict updates. It offers pymavlink's reading
    interface (field attributes, get_type(), get_srcSystem(), to_dict(), ...), which is all the project
    uses; the link id is None unless the frame's signature verified.
    """

    __slots__ = ()
    _type = ""
    _msgid = 0
    _fieldnames: tuple[str, ...] = ()

    def get_type(self) -> str:
        return self._type

    def get_msgId(self) -> int:  # noqa: N802 - pymavlink's name
        return self._msgid

    def get_srcSystem(self) -> int:  # noqa: N802
        return self[-5]

    def get_srcComponent(self) -> int:  # noqa: N802
        return self[-4]

    def get_seq(self) -> int:
        return self[-3]

    def get_msgbuf(self) -> bytes:
        return self[-2]

    def get_signed(self) -> bool:
        return self[-1] is not None

    def get_link_id(self) -> int | None:
        return self[-1]

    @property
    def _signed(self) -> bool:
        return self[-1] is not None

    def get_fieldnames(self) -> tuple[str, ...]:
        return self._fieldnames

    def format_attr(self, field: str) -> Any:
        """A field as pymavlink shows it (text decoded)."""
        value = getattr(self, field)
        return value.decode(errors="backslashreplace").rstrip("\x00") if isinstance(value, bytes) else value

    def to_dict(self) -> dict[str, Any]:
        return {"mavpackettype": self._type, **{f: self.format_attr(f) for f in self._fieldnames}}

    def __repr__(self) -> str:
        return f"{self._type} {{{', '.join(f'{f} : {self.format_attr(f)}' for f in self._fieldnames)}}}"

    __str__ = __repr__


class _Layout:
    """The wire layout of one message type, read once from pymavlink's generated class.

    Encoding packs the fields with it directly (pymavlink builds a message object and a header object per
    frame); decoding unpacks the payload into a `Decoded` tuple of this type's own class.
    """

    def __init__(self, cls: type) -> None:
        self.name, self.msgid, self.crc_extra = cls.msgname, cls.id, cls.crc_extra
        self.struct = cls.unpacker
        self.fields: tuple[str, ...] = tuple(cls.fieldnames)  # definition order, as `Codec.frame` takes them
        types = dict(zip(cls.fieldnames, cls.fieldtypes))
        self.wire = [(f, n, types[f] == "char") for f, n in zip(cls.ordered_fieldnames, cls.array_lengths)]
        self.names = frozenset(cls.fieldnames)
        sig = inspect.signature(cls.__init__).parameters
        self.defaults = {f: p.default for f, p in sig.items() if p.default is not inspect.Parameter.empty}
        self.msgid_bytes = struct.pack("<I", cls.id)[:3]
        self.crc_extra_byte = bytes((cls.crc_extra,))
        self.zeros = bytes(self.struct.size)  # pads a truncated payload (MAVLink 2 drops trailing zeros)
        # the common case, no field an array or text: one C call each way, fields in wire order in the tuple
        # (and more than one field: an itemgetter of one item gives the item, not a tuple)
        self.plain = all(n == 0 for _, n, _ in self.wire) and "char" not in cls.fieldtypes and len(self.wire) > 1
        wire_index = {f: k for k, (f, _, _) in enumerate(self.wire)}
        # `Codec.frame` takes every type whose only arrays are text (one bytes value each)
        self.positional = all(n == 0 or char for _, n, char in self.wire) and len(self.wire) > 1
        order = [self.fields.index(f) for f, _, _ in self.wire]
        self._to_wire: Any = None
        if self.positional:
            self._to_wire = _SAME_ORDER if order == sorted(order) else operator.itemgetter(*order)
        self._wire_getter = operator.itemgetter(*(f for f, _, _ in self.wire))
        # per field in definition order: where its value starts in the unpacked tuple, and how many items it has
        self._slices = [(sum(cls.lengths[:o]), cls.lengths[o]) for o in cls.orders]
        # decoded fields stay in wire order unless there are arrays (then: definition order, arrays as lists)
        self._texts = [k for k, (_, _, char) in enumerate(self.wire) if char] if self.positional else None
        position = wire_index if self.positional else {f: k for k, f in enumerate(self.fields)}
        attrs: dict[str, Any] = {f: property(operator.itemgetter(position[f])) for f in self.fields}
        attrs.update(__slots__=(), _type=self.name, _msgid=self.msgid, _fieldnames=self.fields)
        self.decoded: type[Decoded] = type(f"{self.name}_decoded", (Decoded,), attrs)

    def values(self, fields: dict[str, Any]) -> tuple[Any, ...] | list[Any]:
        """Field values in wire order, arrays flattened; TypeError for unknown or missing fields."""
        if self.plain and len(fields) == len(self.wire):
            try:
                return self._wire_getter(fields)
            except KeyError:
                pass  # the general path says which field
        if not fields.keys() <= self.names:
            raise TypeError(f"{self.name}: unknown fields {sorted(fields.keys() - self.names)}")
        out: list[Any] = []
        for name, length, char in self.wire:
            value = fields[name] if name in fields else self.defaults.get(name, _MISSING)
            if value is _MISSING:
                raise TypeError(f"{self.name}: missing field {name!r}")
            if length and not char:
                out.extend(value)
            else:
                out.append(value.encode() if char and isinstance(value, str) else value)
        return out

    def decode(self, payload: bytes, tail: tuple[Any, ...]) -> Decoded:
        """The message of a payload at least the struct's size and header `tail` (pymavlink's values)."""
        t = self.struct.unpack_from(payload)
        if self.plain:
            return self.decoded(t + tail)
        if self._texts is not None:
            values = [*t, *tail]
            for k in self._texts:
                values[k] = _text(values[k])
            return self.decoded(values)
        values = [t[tip] if n == 1 or isinstance(t[tip], bytes) else list(t[tip : tip + n]) for tip, n in self._slices]
        return self.decoded([*(_text(v) if isinstance(v, bytes) else v for v in values), *tail])


def _text(raw: bytes) -> str:
    """A char field as pymavlink decodes it: up to the first NUL, ASCII."""
    return raw.split(b"\0", 1)[0].decode("ascii", errors="replace")


_MISSING = object()
_SAME_ORDER = object()  # a type whose wire order is its definition order: values go to struct.pack as given
_LAYOUTS: dict[int, _Layout] = {}
_BY_NAME: dict[str, _Layout] = {}


def layout(name: str, fields: str | None = None) -> _Layout:
    """The layout of a message type by name (built once).

    `fields`, the field names in definition order separated by spaces, is checked against the dialect:
    a caller of `Codec.frame` names the order it passes values in, and a dialect that changed it fails
    at import instead of swapping fields silently.
    """
    lay = _BY_NAME.get(name)
    if lay is None:
        lay = _BY_NAME[name] = _layout(message_id(name))
    if fields is not None and tuple(fields.split()) != lay.fields:
        raise RuntimeError(f"{name}: fields are {' '.join(lay.fields)}, not {fields}")
    return lay


def _layout(msgid: int) -> _Layout | None:
    lay = _LAYOUTS.get(msgid)
    if lay is None:
        cls = _mav.mavlink_map.get(msgid)
        if cls is None:
            return None
        lay = _LAYOUTS[msgid] = _Layout(cls)
    return lay


_HEADER = struct.Struct("<BBBBBB3s")  # a MAVLink 2 header after the magic byte
_WIRE_HEAD = struct.Struct("<BBBBBBBHB")  # magic, length, incompat flags, compat flags, seq, sys, comp, msgid
_SIGN_BLOCK = struct.Struct("<BQ")
_MAGIC = b"\xfd"


class Codec:
    """Frame encoder of one (system, component): its own sequence counter, optional signing.

    Frames are byte-identical to pymavlink's (tested).
    """

    def __init__(
        self,
        sysid: int,
        compid: int,
        key: bytes | None = None,
        link_id: int = 0,
        timestamp: int | None = None,
    ) -> None:
        self.sysid, self.compid = sysid, compid
        self.seq = 0
        self.key, self.link_id = key, link_id
        self._flags = SIGNED_FLAG if key is not None else 0
        self.timestamp = (signing_timestamp() if timestamp is None else timestamp) if key is not None else 0

    def encode(self, name: str, **fields: Any) -> bytes:
        """One frame of message `name`; raises ValueError for field values the wire cannot carry."""
        lay = layout(name)
        try:
            payload = lay.struct.pack(*lay.values(fields))
        except (struct.error, OverflowError) as exc:
            raise ValueError(f"{name}: field out of range: {exc}") from None
        return self._frame(lay, payload)

    def frame(self, lay: _Layout, *values: Any) -> bytes:
        """One frame from the field values in definition order, text as bytes; no other arrays.

        The hot path's encoder: `lay.fields` names the order (pymavlink's constructor order, the
        message definition's). ValueError as `encode`.
        """
        to_wire = lay._to_wire
        if to_wire is None:
            raise TypeError(f"{lay.name} has array fields: use encode()")
        try:
            payload = lay.struct.pack(*(values if to_wire is _SAME_ORDER else to_wire(values)))
        except (struct.error, OverflowError) as exc:
            raise ValueError(f"{lay.name}: field out of range: {exc}") from None
        return self._frame(lay, payload)

    def _frame(self, lay: _Layout, payload: bytes) -> bytes:
        payload = payload.rstrip(b"\0") or payload[:1]  # MAVLink 2 drops trailing zero bytes, keeps one
        seq = self.seq
        self.seq = (seq + 1) & 0xFF
        core = _HEADER.pack(len(payload), self._flags, 0, seq, self.sysid, self.compid, lay.msgid_bytes) + payload
        crc = binascii.crc_hqx((core + lay.crc_extra_byte).translate(_REVERSED), 0xFFFF) * 2  # see _crc_wire
        frame = b"".join((_MAGIC, core, _CRC_WIRE[crc : crc + 2]))
        if self.key is not None:
            frame += _SIGN_BLOCK.pack(self.link_id, self.timestamp)[:7]
            frame += hashlib.sha256(self.key + frame).digest()[:6]
            self.timestamp += 1
        return frame


def with_fixed_crc(frame: bytes) -> bytes:
    """A hand-modified frame with its CRC made valid again (tamper and fuzz cases reach past the CRC).

    The signature, if any, is left as it was, so a tampered signed frame must fail the HMAC.
    """
    buf = bytearray(frame)
    if len(buf) < 12 or buf[0] not in (0xFD, 0xFE):
        return bytes(buf)
    header = 10 if buf[0] == 0xFD else 6
    signed = buf[0] == 0xFD and buf[2] & SIGNED_FLAG
    end = header + buf[1]
    if len(buf) < end + 2 + (13 if signed else 0):
        return bytes(buf)
    msgid = buf[7] | buf[8] << 8 | buf[9] << 16 if header == 10 else buf[5]
    cls = _mav.mavlink_map.get(msgid)
    if cls is None:
        return bytes(buf)
    crc = _mav.x25crc(bytes(buf[1:end]))
    crc.accumulate(struct.pack("B", cls.crc_extra))
    buf[end : end + 2] = struct.pack("<H", crc.crc)
    return bytes(buf)


class _VerifiedMAVLink(_mav.MAVLink):
    """pymavlink's MAVLink with the signature check done in the safe order (HMAC, then timestamp)."""

    sig_failure = "bad_signature"

    def check_signature(self, msgbuf: bytearray, srcSystem: int, srcComponent: int) -> bool:  # noqa: N803
        key = self.signing.secret_key
        digest = hashlib.sha256(key + bytes(msgbuf[:-6])).digest()[:6]
        if not hmac.compare_digest(digest, bytes(msgbuf[-6:])):
            self.sig_failure = "bad_signature"
            return False
        tlow, thigh = struct.unpack("<IH", bytes(msgbuf[-12:-6]))
        stamp = tlow + (thigh << 32)
        stream = (msgbuf[-13], srcSystem, srcComponent)
        last = self.signing.stream_timestamps.get(stream)
        if last is not None and stamp <= last:
            self.sig_failure = "replayed"
            return False
        if last is None and stamp + 60 * 100_000 < self.signing.timestamp:
            self.sig_failure = "stale_stream"  # a new stream more than a minute in the past
            return False
        self.signing.stream_timestamps[stream] = stamp
        self.signing.timestamp = max(self.signing.timestamp, stamp)
        return True


def _reason(bad: Message, sig_failure: str) -> str:
    """Counter name for a BAD_DATA object."""
    text = str(bad.reason)
    if "signature" in text:
        data = bytes(bad.data)
        signed = len(data) > 2 and data[0] == 0xFD and data[2] & SIGNED_FLAG
        return sig_failure if signed else "unsigned_rejected"
    if "prefix" in text:
        return "garbage"
    if "CRC" in text:
        return "bad_crc"
    if "incompat" in text:
        return "bad_flags"
    return "bad_frame"


class Parser:
    """Decodes datagrams into good messages; every other input is counted, never raised.

    Each datagram is parsed on its own (a truncated frame cannot swallow the next datagram's
    first frame); with a key, only signed frames that pass the HMAC-first check are returned,
    except the harmless ids in `unsigned_ok`. Frames of the ids in `ignore` are skipped unread
    (a client that needs only a few messages does not decode the rest).

    Well-formed frames take a fast path (C-speed CRC, one struct unpack); from the first frame that
    is not plainly good (garbage, bad CRC or flags, unknown id, truncation, a signature that does not
    verify) the rest of the datagram goes through pymavlink's robust parser, which classifies it.
    Both paths give the same messages (tested against pymavlink itself).
    """

    def __init__(
        self, key: bytes | None = None, unsigned_ok: Iterable[str] = UNSIGNED_OK, ignore: Iterable[str] = ()
    ) -> None:
        self._mav = _VerifiedMAVLink(None)
        self._mav.robust_parsing = True
        self.stats: Counter[str] = Counter()
        self.signing = key is not None
        self._allowed = frozenset(message_id(name) for name in unsigned_ok)
        self._ignore = frozenset(message_id(name) for name in ignore)
        if key is not None:
            allowed = self._allowed
            self._mav.signing.secret_key = key
            self._mav.signing.timestamp = signing_timestamp()
            self._mav.signing.allow_unsigned_callback = lambda _mav_obj, msgid: msgid in allowed

    def _reset(self) -> None:
        self._mav.buf = bytearray()
        self._mav.buf_index = 0
        self._mav.expected_length = _mav.HEADER_LEN_V1 + 2

    def feed(self, datagram: bytes) -> list[Message]:
        """Good messages in one datagram (zero or more frames)."""
        good: list[Message] = []
        i, size = 0, len(datagram)
        while size - i >= 12:  # the fast path: plainly good frames, one after the other
            magic, plen, signed, _, seq, src, comp, id_low, id_high = _WIRE_HEAD.unpack_from(datagram, i)
            end = i + 10 + plen
            total = end + (15 if signed else 2)
            if magic != 0xFD or signed > 1 or total > size:
                break
            msgid = id_low | id_high << 16
            if msgid in self._ignore:
                i = total
                continue
            lay = _LAYOUTS.get(msgid) or _layout(msgid)
            if lay is None or _crc_wire(datagram[i + 1 : end] + lay.crc_extra_byte) != datagram[end : end + 2]:
                break
            frame = datagram if i == 0 and total == size else datagram[i:total]
            link_id = None
            if self.signing:
                if signed:
                    if not self._mav.check_signature(frame, src, comp):
                        break  # no state changed: the robust parser re-checks and counts why
                    link_id = frame[-13]
                elif msgid not in self._allowed:
                    break
            payload = datagram[i + 10 : end] + lay.zeros  # zero-extended (or cut) to the struct size, as pymavlink
            if lay.plain:
                good.append(lay.decoded(lay.struct.unpack_from(payload) + (src, comp, seq, frame, link_id)))
            else:
                try:
                    good.append(lay.decode(payload, (src, comp, seq, frame, link_id)))
                except Exception:  # noqa: BLE001 - whatever the fast path cannot build, the robust parser judges
                    break
            if self.signing and link_id is None:
                count(self.stats, "unsigned_accepted", lay.name)
            i = total
        if i < len(datagram):
            for msg in self._robust(datagram[i:]):
                kind = msg.get_type()
                if kind == "BAD_DATA":
                    count(self.stats, _reason(msg, self._mav.sig_failure), str(msg.reason))
                elif kind.startswith("UNKNOWN"):
                    count(self.stats, "unknown_id", kind)
                elif msg.get_msgId() not in self._ignore:
                    if self.signing and getattr(msg, "_signed", False) is False:
                        count(self.stats, "unsigned_accepted", kind)
                    good.append(msg)
        return good

    def _robust(self, data: bytes) -> list[Message]:
        self._reset()
        try:
            decoded = self._mav.parse_buffer(data) or []
        except Exception as exc:  # noqa: BLE001 - a receiver must survive any input
            count(self.stats, "parser_exception", repr(exc))
            decoded = []
        if self._mav.buf_len() > 0:
            count(self.stats, "truncated", f"{self._mav.buf_len()} bytes left")
        self._reset()
        return decoded


def frame_bytes(msg: Message) -> bytes:
    """The raw frame a decoded message came from (for tlogs)."""
    return bytes(msg.get_msgbuf())


def is_signed(msg: Message) -> bool:
    """True if the frame carried a signature that verified."""
    return bool(getattr(msg, "_signed", False))


# --- transports ------------------------------------------------------------------------------------


class Transport(Protocol):
    """A datagram link: whole frames in, whole frames out."""

    bytes_sent: int

    def send(self, data: bytes) -> None: ...

    def recv(self, timeout: float = 0.0) -> list[bytes]: ...

    def recv_from(self, timeout: float = 0.0) -> list[tuple[bytes, Any]]:
        """Every (datagram, sender address or None) waiting."""
        ...

    def close(self) -> None: ...


def _parse_url(url: str) -> tuple[str, str, int]:
    kind, _, rest = url.partition(":")
    host, _, port = rest.rpartition(":")
    if kind not in ("udpin", "udpout") or not host or not port.isdigit():
        raise LinkError(f"{url!r}: expected udpin:127.0.0.1:PORT or udpout:127.0.0.1:PORT")
    if host == "localhost":
        host = "127.0.0.1"
    try:
        loopback = ipaddress.ip_address(host).is_loopback
    except ValueError:
        loopback = False
    if not loopback:
        raise LinkError(f"{url!r}: only loopback addresses (127.0.0.1) are allowed")
    port_no = int(port)
    if not 0 <= port_no <= 65535:
        raise LinkError(f"{url!r}: port out of range")
    return kind, host, port_no


class UdpLink:
    """`udpin:HOST:PORT` binds and answers every peer it has heard; `udpout:HOST:PORT` sends there.

    Send errors (nobody listening yet) are counted, not raised: a GCS may come and go.
    """

    MAX_PEERS = 8

    def __init__(self, url: str) -> None:
        self.url = url
        kind, host, port = _parse_url(url)
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        self._sock.setblocking(False)
        self._peers: deque[tuple[str, int]] = deque(maxlen=self.MAX_PEERS)
        self.send_errors = 0
        self.bytes_sent = 0
        if kind == "udpin":
            try:  # no SO_REUSEADDR: on Linux it would let two processes share a UDP port silently
                self._sock.bind((host, port))
            except OSError as exc:
                self._sock.close()
                why = f"port {port} is in use (another fleet or ground station?)" if exc.errno == errno.EADDRINUSE \
                    else f"cannot bind: {exc.strerror}"
                raise LinkError(f"{url}: {why}") from None
        else:
            self._sock.bind(("127.0.0.1", 0))
            self._peers.append((host, port))
        self.fixed = kind == "udpout"

    @property
    def local_port(self) -> int:
        return self._sock.getsockname()[1]

    def send(self, data: bytes) -> None:
        for peer in self._peers:
            try:
                self._sock.sendto(data, peer)
                self.bytes_sent += len(data)
            except OSError:
                self.send_errors += 1

    def recv_from(self, timeout: float = 0.0) -> list[tuple[bytes, tuple[str, int]]]:
        """Every (datagram, sender) waiting, after waiting at most `timeout` s for the first."""
        if timeout > 0:
            ready, _, _ = select.select([self._sock], [], [], timeout)
            if not ready:
                return []
        out = []
        for _ in range(4096):
            try:
                out.append(self._sock.recvfrom(65535))
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                self.send_errors += 1  # ICMP port unreachable from an earlier send
        return out

    def add_peer(self, peer: tuple[str, int]) -> None:
        """Answer this sender from now on (udpin); a receiver calls it only for senders of valid frames."""
        if not self.fixed and peer not in self._peers:
            self._peers.append(peer)

    def recv(self, timeout: float = 0.0) -> list[bytes]:
        """Every datagram waiting; every sender becomes a peer (clients that trust their link)."""
        out = []
        for data, peer in self.recv_from(timeout):
            self.add_peer(peer)
            out.append(data)
        return out

    def fileno(self) -> int:
        return self._sock.fileno()

    def close(self) -> None:
        self._sock.close()


class MemoryLink:
    """One end of an in-process datagram pipe (see `memory_pair`); never blocks."""

    def __init__(self, inbox: deque[bytes], outbox: deque[bytes]) -> None:
        self._inbox, self._outbox = inbox, outbox
        self.bytes_sent = 0

    def send(self, data: bytes) -> None:
        self._outbox.append(data)
        self.bytes_sent += len(data)

    def waiting(self) -> bool:
        return bool(self._inbox)

    def recv(self, timeout: float = 0.0) -> list[bytes]:
        out = list(self._inbox)
        self._inbox.clear()
        return out

    def recv_from(self, timeout: float = 0.0) -> list[tuple[bytes, None]]:
        """As `UdpLink.recv_from`; an in-process peer has no address."""
        out = [(d, None) for d in self._inbox]
        self._inbox.clear()
        return out

    def close(self) -> None:
        self._inbox.clear()


def memory_pair() -> tuple[MemoryLink, MemoryLink]:
    """Two connected in-process links (fleet side, pilot side)."""
    a_to_b: deque[bytes] = deque()
    b_to_a: deque[bytes] = deque()
    return MemoryLink(b_to_a, a_to_b), MemoryLink(a_to_b, b_to_a)


def open_link(url: str) -> UdpLink:
    """A UDP link from a connection string (loopback only)."""
    return UdpLink(url)
