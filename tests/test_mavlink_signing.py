"""Signing: unsigned, wrong-key, replayed, tampered and MAVLink1 commands are refused; no lock-out."""

from __future__ import annotations

import os

from support.mavlink import GCS_COMPID, GCS_SYSID, acks, command_long, exchange, make_fleet, set_guided, set_mode

from aerosurv_fdm.mavlink import link, modes
from aerosurv_fdm.mavlink.modes import AUTO as MODE_AUTO
from aerosurv_fdm.mavlink.modes import GUIDED as MODE_GUIDED

KEY = os.urandom(32)


def _send(fleet, gcs, frame: bytes) -> list[tuple[int, int, int]]:
    gcs.send(frame)
    fleet.service()
    return acks(gcs)


def test_only_signed_commands_with_the_key_are_obeyed():
    _, fleet, gcs = make_fleet(KEY)
    v = fleet.searchers[0]
    assert _send(fleet, gcs, set_guided(link.Codec(GCS_SYSID, GCS_COMPID), v.sysid)) == []
    assert _send(fleet, gcs, set_guided(link.Codec(GCS_SYSID, GCS_COMPID, os.urandom(32)), v.sysid)) == []
    assert v.mode == MODE_AUTO
    good = link.Codec(GCS_SYSID, GCS_COMPID, KEY)
    assert _send(fleet, gcs, set_guided(good, v.sysid)) == [
        (v.sysid, link.CMD_DO_SET_MODE, link.RESULT_ACCEPTED)
    ]
    assert v.mode == MODE_GUIDED
    stats = fleet.ports[0].parser.stats
    assert stats["unsigned_rejected"] == 1 and stats["bad_signature"] == 1


def test_replay_and_tamper_are_refused_and_the_stream_goes_on():
    _, fleet, gcs = make_fleet(KEY)
    v = fleet.searchers[1]
    good = link.Codec(GCS_SYSID, GCS_COMPID, KEY)
    assert _send(fleet, gcs, set_guided(good, v.sysid))[0][2] == link.RESULT_ACCEPTED
    frame = command_long(good, v.sysid, link.CMD_GUIDED_CHANGE_HEADING, 0, 90, 5.66)
    assert _send(fleet, gcs, frame)[0][2] == link.RESULT_ACCEPTED
    assert _send(fleet, gcs, frame) == []  # exact replay
    tampered = bytearray(command_long(good, v.sysid, link.CMD_GUIDED_CHANGE_HEADING, 0, 100, 5.66))
    tampered[14] ^= 0x40  # inside param2, CRC made valid again: only the HMAC can tell
    assert _send(fleet, gcs, link.with_fixed_crc(bytes(tampered))) == []
    assert v.guidance.course_deg == 90.0
    nxt = command_long(good, v.sysid, link.CMD_GUIDED_CHANGE_HEADING, 0, 180, 5.66)
    assert _send(fleet, gcs, nxt)[0][2] == link.RESULT_ACCEPTED
    stats = fleet.ports[0].parser.stats
    assert stats["replayed"] == 1 and stats["bad_signature"] == 1


def test_mavlink1_command_is_refused():
    _, fleet, gcs = make_fleet(KEY)
    codec = link.Codec(GCS_SYSID, GCS_COMPID)
    msg_frame = bytearray(set_guided(codec, fleet.searchers[0].sysid))
    # rebuild as MAVLink 1: 0xFE, len, seq, sys, comp, msgid(8 bit) + payload (v1 has no truncation)
    payload = bytes(msg_frame[10 : 10 + msg_frame[1]]).ljust(33, b"\0")
    v1 = link.with_fixed_crc(bytes([0xFE, len(payload), 0, GCS_SYSID, GCS_COMPID, 76]) + payload + b"\0\0")
    assert _send(fleet, gcs, v1) == []
    assert fleet.ports[0].parser.stats["unsigned_rejected"] == 1


def test_forged_timestamp_does_not_lock_out_the_key_holder():
    _, fleet, gcs = make_fleet(KEY)
    v = fleet.searchers[2]
    good = link.Codec(GCS_SYSID, GCS_COMPID, KEY, link_id=3)
    forger = link.Codec(GCS_SYSID, GCS_COMPID, os.urandom(32), link_id=3, timestamp=2**48 - 2)
    assert _send(fleet, gcs, set_guided(forger, v.sysid)) == []
    assert _send(fleet, gcs, set_guided(good, v.sysid)) == [
        (v.sysid, link.CMD_DO_SET_MODE, link.RESULT_ACCEPTED)
    ]


def test_unsigned_heartbeat_is_accepted_and_counted():
    _, fleet, gcs = make_fleet(KEY)
    hb = link.Codec(GCS_SYSID, GCS_COMPID).encode(
        "HEARTBEAT",
        type=link.TYPE_GCS,
        autopilot=link.AUTOPILOT_INVALID,
        base_mode=0,
        custom_mode=0,
        system_status=4,
        mavlink_version=3,
    )
    gcs.send(hb)
    fleet.service()
    assert (GCS_SYSID, GCS_COMPID) in fleet.ports[0].heard
    assert fleet.ports[0].parser.stats["unsigned_accepted"] == 1


def _operator_requests(codec: link.Codec, sysid: int) -> list[bytes]:
    """A parameter write, a mode change, a mission download and a stream-rate change."""
    return [
        codec.encode("PARAM_SET", target_system=sysid, target_component=1, param_id=b"ROLL_LIMIT_DEG",
                     param_value=20.0, param_type=link.PARAM_TYPE_REAL32),
        set_mode(codec, sysid, modes.RTL),
        codec.encode("MISSION_REQUEST_LIST", target_system=sysid, target_component=1, mission_type=1),
        codec.encode("PARAM_REQUEST_LIST", target_system=sysid, target_component=1),
        command_long(codec, sysid, link.CMD_SET_MESSAGE_INTERVAL, link.message_id("ATTITUDE"), -1),
    ]


def test_unsigned_operator_requests_are_ignored_signed_ones_answered():
    _, fleet, gcs = make_fleet(KEY)
    v = fleet.searchers[1]
    assert exchange(fleet, gcs, *_operator_requests(link.Codec(GCS_SYSID, GCS_COMPID), v.sysid)) == []
    assert fleet.ports[0].parser.stats["unsigned_rejected"] == 5
    assert v.mode == MODE_AUTO and v.params["ROLL_LIMIT_DEG"] == 30.0 and fleet.flight.orbits[1] is None
    got = exchange(fleet, gcs, *_operator_requests(link.Codec(GCS_SYSID, GCS_COMPID, KEY), v.sysid),
                   parser=link.Parser(KEY))
    assert {"PARAM_VALUE", "COMMAND_ACK", "MISSION_COUNT", "HEARTBEAT"} <= {m.get_type() for m in got}
    assert all(link.is_signed(m) for m in got)
    assert v.mode == modes.RTL and v.params["ROLL_LIMIT_DEG"] == 20.0
