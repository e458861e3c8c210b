"""The fast codec in codec.py and parser.py gives exactly pymavlink's frames and messages, good input and bad."""

from __future__ import annotations

import os

import numpy as np
import pytest
from pymavlink.dialects.v20 import ardupilotmega as reference

from aerosurv_fdm.mavlink import link

MESSAGES = [
    ("GLOBAL_POSITION_INT", dict(time_boot_ms=360000, lat=453000000, lon=-101000000, alt=4000000,
                                 relative_alt=0, vx=-3, vy=8000, vz=0, hdg=35999)),
    ("HEARTBEAT", dict(type=1, autopilot=3, base_mode=153, custom_mode=11, system_status=4, mavlink_version=3)),
    ("COMMAND_INT", dict(target_system=2, target_component=1, frame=0, command=43002, current=0, autocontinue=0,
                         param1=0.0, param2=271.5, param3=5.66, param4=0.0, x=0, y=0, z=0.0)),
    ("COMMAND_ACK", dict(command=43002, result=0, progress=0, result_param2=0, target_system=246,
                         target_component=191)),
    ("STATUSTEXT", dict(severity=6, text=b"episode 3: SUCCESS after 4 steps", id=0, chunk_seq=0)),
    ("ADSB_VEHICLE", dict(ICAO_address=0xC0DE, lat=1, lon=2, altitude_type=1, altitude=300000, heading=9000,
                          hor_velocity=12500, ver_velocity=0, callsign=b"UFV1", emitter_type=14, tslc=0, flags=95,
                          squawk=0o1200)),
    ("HOME_POSITION", dict(latitude=1, longitude=2, altitude=3, x=0.0, y=0.0, z=0.0, q=[1.0, 0.0, 0.0, 0.0],
                           approach_x=0.0, approach_y=0.0, approach_z=0.0, time_usec=7)),
    ("PARAM_VALUE", dict(param_id=b"ROLL_LIMIT_DEG", param_value=30.0, param_type=9, param_count=12,
                         param_index=3)),
    ("COMMAND_LONG", dict(target_system=3, target_component=1, command=176, confirmation=1, param1=1.0,
                          param2=15.0, param3=0.0, param4=0.0, param5=0.0, param6=0.0, param7=0.0)),
    ("EXTENDED_SYS_STATE", dict(vtol_state=0, landed_state=2)),
]
HOT = ("HEARTBEAT", "GLOBAL_POSITION_INT", "ADSB_VEHICLE", "COMMAND_INT", "COMMAND_LONG", "COMMAND_ACK")


def _pymavlink(sysid: int, key: bytes | None, stamp: int) -> reference.MAVLink:
    mav = reference.MAVLink(None, sysid, 1)
    if key is not None:
        mav.signing.secret_key, mav.signing.link_id, mav.signing.timestamp = key, 4, stamp
        mav.signing.sign_outgoing = True
    return mav


def test_frames_are_byte_identical_to_pymavlink_signed_or_not():
    for key in (None, os.urandom(32)):
        ours = link.Codec(7, 1, key, link_id=4, timestamp=10**12)
        theirs = _pymavlink(7, key, 10**12)
        for _ in range(2):  # sequence numbers and signing timestamps advance alike
            for name, fields in MESSAGES:
                expected = reference.mavlink_map[link.message_id(name)](**fields).pack(theirs)
                theirs.seq = (theirs.seq + 1) % 256
                assert ours.encode(name, **fields) == expected, name


def test_positional_frames_of_the_hot_messages_are_byte_identical_to_pymavlink():
    fields_of = dict(MESSAGES)
    for key in (None, os.urandom(32)):
        ours = link.Codec(7, 1, key, link_id=4, timestamp=10**12)
        theirs = _pymavlink(7, key, 10**12)
        for name in HOT:
            lay = link.layout(name)
            fields = fields_of[name]
            expected = reference.mavlink_map[lay.msgid](**fields).pack(theirs)
            theirs.seq = (theirs.seq + 1) % 256
            assert ours.frame(lay, *(fields[f] for f in lay.fields)) == expected, name


def test_a_caller_naming_the_wrong_field_order_fails_at_once():
    assert link.layout("COMMAND_ACK", "command result progress result_param2 target_system target_component")
    with pytest.raises(RuntimeError, match="fields are"):
        link.layout("COMMAND_ACK", "result command progress result_param2 target_system target_component")
    with pytest.raises(TypeError, match="array"):
        link.Codec(1, 1).frame(link.layout("HOME_POSITION"), *range(11))


def test_decoded_hot_messages_read_as_pymavlink_reads_them():
    codec = link.Codec(9, 1)
    for name in HOT:
        frame = codec.encode(name, **dict(MESSAGES)[name])
        (ours,) = link.Parser().feed(frame)
        theirs = reference.MAVLink(None).parse_buffer(frame)[0]
        assert ours.get_type() == theirs.get_type() == name
        assert ours.get_msgId() == theirs.get_msgId() and ours.get_seq() == theirs.get_seq()
        assert (ours.get_srcSystem(), ours.get_srcComponent()) == (theirs.get_srcSystem(), theirs.get_srcComponent())
        for field in theirs.get_fieldnames():
            assert getattr(ours, field) == getattr(theirs, field), (name, field)
        assert bytes(ours.get_msgbuf()) == bytes(theirs.get_msgbuf()) and not link.is_signed(ours)


def _reference_parse(datagram: bytes) -> list:
    mav = reference.MAVLink(None)
    mav.robust_parsing = True
    try:
        out = mav.parse_buffer(datagram) or []
    except Exception:  # noqa: BLE001 - our parser counts what pymavlink raises
        return []
    return [m for m in out if m.get_type() != "BAD_DATA" and not m.get_type().startswith("UNKNOWN")]


def _summary(msgs: list) -> list:
    return [(m.get_type(), m.get_srcSystem(), m.get_srcComponent(), m.get_seq(), repr(m.to_dict()),
             bytes(m.get_msgbuf())) for m in msgs]


def test_parser_returns_what_pymavlink_returns_on_good_and_mutated_datagrams():
    gen = np.random.default_rng(11)
    codec = link.Codec(5, 1)
    frames = [codec.encode(name, **fields) for name, fields in MESSAGES]
    parser = link.Parser()
    checked = 0
    for _ in range(5000):
        parts = [frames[int(i)] for i in gen.integers(0, len(frames), int(gen.integers(1, 4)))]
        buf = bytearray(b"".join(parts))
        kind = gen.integers(0, 5)
        if kind == 1:
            buf[int(gen.integers(0, len(buf)))] ^= 1 << int(gen.integers(0, 8))
        elif kind == 2:
            buf = buf[: int(gen.integers(1, len(buf)))]
        elif kind == 3:
            buf = bytearray(gen.bytes(int(gen.integers(1, 20)))) + buf
        elif kind == 4:
            buf[7] = int(gen.integers(0, 256))
            buf = bytearray(link.with_fixed_crc(bytes(buf)))
        datagram = bytes(buf)
        assert _summary(parser.feed(datagram)) == _summary(_reference_parse(datagram)), datagram.hex()
        checked += 1
    assert checked == 5000 and parser.stats.get("parser_exception", 0) == 0


def test_ignored_ids_are_skipped_and_the_rest_still_parsed():
    codec = link.Codec(5, 1)
    frames = [codec.encode(name, **fields) for name, fields in MESSAGES]
    parser = link.Parser(ignore=("HEARTBEAT", "STATUSTEXT"))
    got = [m.get_type() for m in parser.feed(b"".join(frames))]
    assert got == [name for name, _ in MESSAGES if name not in ("HEARTBEAT", "STATUSTEXT")]
    assert not parser.stats


def test_crc_matches_pymavlink():
    gen = np.random.default_rng(3)
    for n in (0, 1, 7, 64, 255):
        data = gen.bytes(n)
        assert link.x25_crc(data) == reference.x25crc(data).crc
