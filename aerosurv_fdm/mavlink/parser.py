"""Datagrams in, good messages out: every corrupt, forged or unknown frame is counted, never raised.

Why wrap pymavlink's parser: its defaults are unsafe for a receiver (non-robust parsing on a raw
`MAVLink` object, a signature check that stores the stream timestamp before comparing the HMAC,
parser state carried across UDP datagrams). The `Parser` here fixes each once; plainly good frames
take a fast path (codec.py) and everything else goes through pymavlink's robust parser, which
classifies it.
"""

from __future__ import annotations

import hashlib
import hmac
import logging
import struct
from collections import Counter
from collections.abc import Iterable

from aerosurv_fdm.mavlink.codec import LAYOUTS, crc_wire, layout_by_id, signing_timestamp
from aerosurv_fdm.mavlink.constants import SIGNED_FLAG, UNSIGNED_OK, Message, dialect, message_id

log = logging.getLogger("aerosurv.mavlink")
_WIRE_HEAD = struct.Struct("<BBBBBBBHB")  # magic, length, incompat flags, compat flags, seq, sys, comp, msgid


def count(stats: Counter[str], reason: str, detail: str = "") -> None:
    """Count an event and log the first three of its kind, then every 1000th (floods stay readable)."""
    stats[reason] += 1
    n = stats[reason]
    if n <= 3 or n % 1000 == 0:
        log.info("%s (%d so far)%s", reason, n, f": {detail}" if detail else "")


class _VerifiedMAVLink(dialect.MAVLink):
    """pymavlink's MAVLink with the signature check done in the safe order (HMAC, then timestamp).

    Why not pymavlink's: it stores the timestamp before the HMAC check, so one forged frame locks the key holder out.
    """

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
        self._mav.expected_length = dialect.HEADER_LEN_V1 + 2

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
            lay = LAYOUTS.get(msgid) or layout_by_id(msgid)
            if lay is None or crc_wire(datagram[i + 1 : end] + lay.crc_extra_byte) != datagram[end : end + 2]:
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
