"""Frames out and payloads in: MAVLink 2 encoding, decoding of well-formed frames, CRC and signing.

Why not pymavlink's encoder: it builds a message object and a header object per frame and computes
the CRC in Python; here a frame is one struct pack and one C CRC, byte-identical to pymavlink's
(tested). Other modules build frames through `Codec.encode(NAME, **fields)`, or, on the hot path,
`Codec.frame(layout(NAME, FIELDS), *values)`. Well-formed frames decode to `Decoded` tuples that
offer pymavlink's reading interface (parser.py).
"""

from __future__ import annotations

import binascii
import hashlib
import inspect
import operator
import struct
import time
from typing import Any

from aerosurv_fdm.mavlink.constants import SIGNED_FLAG, dialect, message_id

SIGNING_EPOCH_S = 1420070400  # 2015-01-01T00:00:00Z, the origin of signing timestamps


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


def crc_wire(data: bytes) -> bytes:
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
LAYOUTS: dict[int, _Layout] = {}
_BY_NAME: dict[str, _Layout] = {}


def layout(name: str, fields: str | None = None) -> _Layout:
    """The layout of a message type by name (built once).

    `fields`, the field names in definition order separated by spaces, is checked against the dialect:
    a caller of `Codec.frame` names the order it passes values in, and a dialect that changed it fails
    at import instead of swapping fields silently.
    """
    lay = _BY_NAME.get(name)
    if lay is None:
        lay = _BY_NAME[name] = layout_by_id(message_id(name))
    if fields is not None and tuple(fields.split()) != lay.fields:
        raise RuntimeError(f"{name}: fields are {' '.join(lay.fields)}, not {fields}")
    return lay


def layout_by_id(msgid: int) -> _Layout | None:
    """The layout of a message id (built once), None if the dialect has no such message."""
    lay = LAYOUTS.get(msgid)
    if lay is None:
        cls = dialect.mavlink_map.get(msgid)
        if cls is None:
            return None
        lay = LAYOUTS[msgid] = _Layout(cls)
    return lay


_HEADER = struct.Struct("<BBBBBB3s")  # a MAVLink 2 header after the magic byte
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
        crc = binascii.crc_hqx((core + lay.crc_extra_byte).translate(_REVERSED), 0xFFFF) * 2  # see crc_wire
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
    cls = dialect.mavlink_map.get(msgid)
    if cls is None:
        return bytes(buf)
    crc = dialect.x25crc(bytes(buf[1:end]))
    crc.accumulate(struct.pack("B", cls.crc_extra))
    buf[end : end + 2] = struct.pack("<H", crc.crc)
    return bytes(buf)
