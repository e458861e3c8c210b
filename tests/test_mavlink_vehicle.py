"""A searcher answers like ArduPlane: modes, commands, heading change and reposition ACKs, connect requests."""

from __future__ import annotations

import math
import os
import struct

import pytest
from support.mavlink import (
    GCS_COMPID,
    GCS_SYSID,
    command_int,
    command_long,
    make_fleet,
    set_guided,
    set_mode,
    texts,
)
from support.mavlink import exchange as _exchange
from support.mavlink import results as _results

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402 - MAVProxy's own mode names, to check ours against

from aerosurv_fdm.mavlink import link, modes
from aerosurv_fdm.mavlink.modes import AUTO as MODE_AUTO
from aerosurv_fdm.mavlink.modes import GUIDED as MODE_GUIDED

HEADING = link.CMD_GUIDED_CHANGE_HEADING


def test_heading_change_needs_guided_and_a_valid_course():
    _, fleet, gcs = make_fleet()
    codec = link.Codec(GCS_SYSID, GCS_COMPID)
    v = fleet.searchers[1]
    assert _results(_exchange(fleet, gcs, command_int(codec, v.sysid, HEADING, 0, 90, 5.66))) == [
        (HEADING, link.RESULT_FAILED)
    ]
    assert _results(_exchange(fleet, gcs, set_guided(codec, v.sysid))) == [
        (link.CMD_DO_SET_MODE, link.RESULT_ACCEPTED)
    ]
    assert v.mode == MODE_GUIDED
    got = _results(
        _exchange(
            fleet,
            gcs,
            command_int(codec, v.sysid, HEADING, 0, 360, 5.66),
            command_int(codec, v.sysid, HEADING, 2, 90, 5.66),
            command_long(codec, v.sysid, HEADING, 0, 135.5, 5.66),
        )
    )
    assert got == [
        (HEADING, link.RESULT_DENIED),
        (HEADING, link.RESULT_DENIED),
        (HEADING, link.RESULT_ACCEPTED),
    ]
    assert v.guidance.course_deg == 135.5
    fleet.flight.advance(fleet.flight.dt_s)  # kinematic: the leg after the command is flown on the new course
    fleet.flight.advance(fleet.flight.dt_s)
    assert abs(fleet.flight.searcher(1).course_deg - 135.5) < 1.0


def test_mode_change_clears_guidance_and_ack_goes_to_the_sender():
    _, fleet, gcs = make_fleet()
    codec = link.Codec(GCS_SYSID, GCS_COMPID)
    v = fleet.searchers[0]
    _exchange(fleet, gcs, set_guided(codec, v.sysid), command_int(codec, v.sysid, HEADING, 0, 10, 5.66))
    msgs = _exchange(fleet, gcs, command_long(codec, v.sysid, link.CMD_DO_SET_MODE, 1, MODE_AUTO))
    ack = next(m for m in msgs if m.get_type() == "COMMAND_ACK")
    assert (ack.target_system, ack.target_component, ack.result) == (
        GCS_SYSID,
        GCS_COMPID,
        link.RESULT_ACCEPTED,
    )
    assert v.mode == MODE_AUTO and v.guidance.course_deg is None


def test_set_mode_message_is_acked_with_command_11():
    _, fleet, gcs = make_fleet()
    codec = link.Codec(GCS_SYSID, GCS_COMPID)
    v = fleet.searchers[2]
    msgs = _exchange(fleet, gcs, codec.encode("SET_MODE", target_system=v.sysid, base_mode=1, custom_mode=15))
    assert _results(msgs) == [(link.MSG_ID_SET_MODE, link.RESULT_ACCEPTED)] and v.mode == MODE_GUIDED


def test_reposition_switches_to_guided_with_the_flag_only():
    _, fleet, gcs = make_fleet()
    codec = link.Codec(GCS_SYSID, GCS_COMPID)
    v = fleet.searchers[0]
    point = dict(x=453000000, y=101000000, z=4000.0)
    got = _results(
        _exchange(
            fleet,
            gcs,
            command_int(codec, v.sysid, link.CMD_DO_REPOSITION, -1, 0, 0, **point),
            command_int(codec, v.sysid, link.CMD_DO_REPOSITION, -1, 1, 0, **point),
        )
    )
    assert got == [
        (link.CMD_DO_REPOSITION, link.RESULT_FAILED),
        (link.CMD_DO_REPOSITION, link.RESULT_ACCEPTED),
    ]
    assert v.mode == MODE_GUIDED and v.guidance.point == (45.3, 10.1)
    huge = command_int(codec, v.sysid, link.CMD_DO_REPOSITION, -1, 1, 1e9, **point)
    assert _results(_exchange(fleet, gcs, huge)) == [(link.CMD_DO_REPOSITION, link.RESULT_DENIED)]


def test_connect_requests_are_answered_and_unknown_commands_unsupported():
    _, fleet, gcs = make_fleet()
    codec = link.Codec(GCS_SYSID, GCS_COMPID)
    s = fleet.sentinel.sysid
    msgs = _exchange(
        fleet,
        gcs,
        command_long(codec, s, link.CMD_REQUEST_MESSAGE, link.MSG_ID_AUTOPILOT_VERSION),
        command_long(codec, s, link.CMD_GET_HOME_POSITION),
        command_long(codec, s, 31000),
        command_long(codec, s, link.CMD_DO_SET_MODE, 1, 15),
        codec.encode("PARAM_REQUEST_LIST", target_system=s, target_component=1),
        codec.encode("MISSION_REQUEST_LIST", target_system=s, target_component=1, mission_type=0),
    )
    kinds = [m.get_type() for m in msgs]
    assert {"AUTOPILOT_VERSION", "HOME_POSITION", "PARAM_VALUE", "MISSION_COUNT"} <= set(kinds)
    home = next(m for m in msgs if m.get_type() == "HOME_POSITION")  # the sentinel's: the centre, at its altitude
    assert (home.latitude, home.longitude) == (round(fleet.flight.frame.ref_lat_deg * 1e7),
                                               round(fleet.flight.frame.ref_lon_deg * 1e7))
    assert home.altitude == round(fleet.cfg.sentinel_alt_m * 1000)
    assert _results(msgs) == [
        (link.CMD_REQUEST_MESSAGE, link.RESULT_ACCEPTED),
        (link.CMD_GET_HOME_POSITION, link.RESULT_ACCEPTED),
        (31000, link.RESULT_UNSUPPORTED),
        (link.CMD_DO_SET_MODE, link.RESULT_FAILED),
    ]  # the sentinel is not guidable


def test_commands_for_other_systems_are_ignored():
    _, fleet, gcs = make_fleet()
    codec = link.Codec(GCS_SYSID, GCS_COMPID)
    assert _exchange(fleet, gcs, set_guided(codec, 77)) == []
    assert fleet.counters()["not_for_me"] == 1


def test_the_five_modes_are_flown_and_mavproxy_names_them():
    _, fleet, gcs = make_fleet()
    codec = link.Codec(GCS_SYSID, GCS_COMPID)
    v = fleet.searchers[1]
    for mode, kind in [(modes.RTL, "home"), (modes.LOITER, "loiter"), (modes.CIRCLE, "circle"),
                       (modes.GUIDED, "loiter"), (modes.AUTO, "none")]:
        msgs = _exchange(fleet, gcs, set_mode(codec, v.sysid, mode))
        assert _results(msgs) == [(link.CMD_DO_SET_MODE, link.RESULT_ACCEPTED)]
        assert (v.mode, v.guidance.kind) == (mode, kind)
        beat = next(m for m in msgs if m.get_type() == "HEARTBEAT")  # sent at once, not at the next 1 Hz tick
        assert mavutil.mode_string_v10(beat) == modes.NAMES[mode]
    orbits = fleet.flight.orbits
    assert orbits[1] is None  # AUTO: nothing to follow


def test_other_modes_are_refused_with_the_reason_and_counted():
    _, fleet, gcs = make_fleet()
    codec = link.Codec(GCS_SYSID, GCS_COMPID)
    v = fleet.searchers[0]
    for mode, result, why in [
        (modes.MANUAL, link.RESULT_FAILED, "stick input"),
        (modes.FBWA, link.RESULT_FAILED, "stick input"),
        (modes.TAKEOFF, link.RESULT_FAILED, "airborne"),
        (18, link.RESULT_FAILED, "quadplane"),
        (26, link.RESULT_FAILED, "AUTOLAND refused: the searchers do not land"),
        (99, link.RESULT_DENIED, "no ArduPlane mode 99"),
        (9, link.RESULT_DENIED, "no ArduPlane mode 9"),
        (10.5, link.RESULT_DENIED, "no ArduPlane mode"),
        (math.nan, link.RESULT_DENIED, "no ArduPlane mode"),
    ]:
        msgs = _exchange(fleet, gcs, set_mode(codec, v.sysid, mode))
        assert _results(msgs) == [(link.CMD_DO_SET_MODE, result)], mode
        assert any(why in t for t in texts(msgs)), (mode, texts(msgs))
    assert v.mode == MODE_AUTO and v.control.held_by is None
    assert fleet.counters()[f"vehicle{v.sysid}.refused"] == 9


def test_every_arduplane_mode_is_flown_or_refused_by_its_name():
    _, fleet, gcs = make_fleet()
    codec = link.Codec(GCS_SYSID, GCS_COMPID)
    v = fleet.searchers[0]
    assert modes.name(modes.AUTOLAND) == "AUTOLAND"
    for mode in modes.NAMES:
        msgs = _exchange(fleet, gcs, set_mode(codec, v.sysid, mode))
        if mode in modes.SUPPORTED:
            assert _results(msgs) == [(link.CMD_DO_SET_MODE, link.RESULT_ACCEPTED)], mode
        else:
            assert _results(msgs) == [(link.CMD_DO_SET_MODE, link.RESULT_FAILED)], mode
            assert any(t.startswith(f"DO_SET_MODE: {mavutil.mode_mapping_apm[mode]} refused: ") for t in texts(msgs))
    assert fleet.counters()[f"vehicle{v.sysid}.refused"] == len(modes.NAMES) - len(modes.SUPPORTED)


def test_command_table():
    _, fleet, gcs = make_fleet()
    codec = link.Codec(GCS_SYSID, GCS_COMPID)
    v = fleet.searchers[2]
    table = [
        (link.CMD_COMPONENT_ARM_DISARM, (1,), link.RESULT_ACCEPTED, MODE_AUTO),
        (link.CMD_COMPONENT_ARM_DISARM, (0,), link.RESULT_DENIED, MODE_AUTO),
        (link.CMD_DO_CHANGE_SPEED, (0, 50), link.RESULT_DENIED, MODE_AUTO),
        (link.CMD_DO_SET_HOME, (1,), link.RESULT_DENIED, MODE_AUTO),
        (link.CMD_NAV_RETURN_TO_LAUNCH, (), link.RESULT_ACCEPTED, modes.RTL),
        (link.CMD_NAV_LOITER_UNLIM, (), link.RESULT_ACCEPTED, modes.LOITER),
        (link.CMD_MISSION_START, (), link.RESULT_ACCEPTED, MODE_AUTO),
        (31000, (), link.RESULT_UNSUPPORTED, MODE_AUTO),
    ]
    for command, params, result, mode in table:
        assert _results(_exchange(fleet, gcs, command_long(codec, v.sysid, command, *params))) == [(command, result)]
        assert v.mode == mode, command


def test_autopilot_version_claims_only_what_is_true():
    _, fleet, gcs = make_fleet()
    codec = link.Codec(GCS_SYSID, GCS_COMPID)
    msgs = _exchange(fleet, gcs, command_long(codec, 1, link.CMD_REQUEST_MESSAGE, link.MSG_ID_AUTOPILOT_VERSION))
    caps = next(m for m in msgs if m.get_type() == "AUTOPILOT_VERSION").capabilities
    m = mavutil.mavlink
    for bit in ("MAVLINK2", "COMMAND_INT", "MISSION_INT", "PARAM_FLOAT", "MISSION_FENCE", "MISSION_RALLY"):
        assert caps & getattr(m, f"MAV_PROTOCOL_CAPABILITY_{bit}"), bit
    for bit in ("FTP", "SET_POSITION_TARGET_GLOBAL_INT", "TERRAIN", "SET_ATTITUDE_TARGET"):
        assert not caps & getattr(m, f"MAV_PROTOCOL_CAPABILITY_{bit}"), bit


def test_ftp_request_gets_a_nak_at_once():
    _, fleet, gcs = make_fleet()
    codec = link.Codec(GCS_SYSID, GCS_COMPID)
    request = struct.pack("<HBBBBBBI", 41, 0, 4, 20, 0, 0, 0, 0) + b"@PARAM/param.pck"  # OpenFileRO
    frame = codec.encode("FILE_TRANSFER_PROTOCOL", target_network=0, target_system=2, target_component=1,
                         payload=list(request.ljust(251, b"\0")))
    (reply,) = [m for m in _exchange(fleet, gcs, frame) if m.get_type() == "FILE_TRANSFER_PROTOCOL"]
    seq, session, opcode, size, req_opcode = struct.unpack("<HBBBB", bytes(reply.payload[:6]))
    assert (reply.target_system, reply.target_component) == (GCS_SYSID, GCS_COMPID)
    assert (seq, opcode, size, req_opcode, reply.payload[12]) == (42, 129, 1, 4, 7)  # NAK, unknown command


@pytest.mark.parametrize("ask", ["GET_HOME_POSITION", "REQUEST_MESSAGE"])
def test_home_position_is_the_searchers_start_at_its_altitude(ask):
    mission, fleet, gcs = make_fleet()
    codec = link.Codec(GCS_SYSID, GCS_COMPID)
    request = (link.CMD_GET_HOME_POSITION,) if ask == "GET_HOME_POSITION" else (
        link.CMD_REQUEST_MESSAGE, link.message_id("HOME_POSITION"))
    for i, v in enumerate(fleet.searchers):
        msgs = _exchange(fleet, gcs, command_long(codec, v.sysid, *request))
        assert _results(msgs) == [(request[0], link.RESULT_ACCEPTED)]
        home = next(m for m in msgs if m.get_type() == "HOME_POSITION")
        assert home.altitude == round(mission.jsbsim.altitude_m * 1000)  # mm above mean sea level
        x, y = fleet.flight.frame.to_plane(home.latitude / 1e7, home.longitude / 1e7)
        assert math.hypot(x - fleet.flight.home_xy[i, 0], y - fleet.flight.home_xy[i, 1]) < 1e-3
        assert abs(math.hypot(x, y) - mission.searchers.start_radius_km) < 1e-3
