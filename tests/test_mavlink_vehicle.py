"""A searcher answers like ArduPlane: modes, heading change and reposition ACKs, connect requests."""

from __future__ import annotations

from test_mavlink_support import GCS_COMPID, GCS_SYSID, command_int, command_long, make_fleet, set_guided

from aerosurv_fdm.mavlink import link
from aerosurv_fdm.mavlink.modes import AUTO as MODE_AUTO
from aerosurv_fdm.mavlink.modes import GUIDED as MODE_GUIDED

HEADING = link.CMD_GUIDED_CHANGE_HEADING


def _exchange(fleet, gcs, *frames: bytes) -> list:
    for f in frames:
        gcs.send(f)
    fleet.service()
    return [m for d in gcs.recv() for m in link.Parser().feed(d)]


def _results(msgs) -> list[tuple[int, int]]:
    return [(m.command, m.result) for m in msgs if m.get_type() == "COMMAND_ACK"]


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
