"""Mission protocol: mission, fence and rally download what is true; upload and unknown types are refused."""

from __future__ import annotations

import math

import pytest
from support.mavlink import GCS_COMPID, GCS_SYSID, exchange, make_fleet, texts

from aerosurv_fdm.mavlink import link, modes

CODEC = link.Codec(GCS_SYSID, GCS_COMPID)
TO = dict(target_component=1)


def _download(fleet, gcs, sysid: int, mission_type: int, as_int: bool = True) -> list:
    """The items of one list, the way a ground station asks for them (count, each item, then ACK)."""
    (count,) = [m for m in exchange(fleet, gcs, CODEC.encode("MISSION_REQUEST_LIST", target_system=sysid, **TO,
                                                                 mission_type=mission_type))
                if m.get_type() == "MISSION_COUNT"]
    assert count.mission_type == mission_type
    request = "MISSION_REQUEST_INT" if as_int else "MISSION_REQUEST"
    items = []
    for seq in range(count.count):
        (item,) = exchange(fleet, gcs, CODEC.encode(request, target_system=sysid, **TO, seq=seq,
                                                    mission_type=mission_type))
        assert item.get_type() == ("MISSION_ITEM_INT" if as_int else "MISSION_ITEM") and item.seq == seq
        items.append(item)
    ack = CODEC.encode("MISSION_ACK", target_system=sysid, **TO, type=link.MISSION_ACCEPTED, mission_type=mission_type)
    assert exchange(fleet, gcs, ack) == []
    return items


def _latlon(item) -> tuple[float, float]:
    return (item.x / 1e7, item.y / 1e7) if item.get_type() == "MISSION_ITEM_INT" else (item.x, item.y)


@pytest.mark.parametrize("as_int", [True, False])
def test_mission_is_home_fence_is_the_area_rally_is_home(as_int):
    mission, fleet, gcs = make_fleet()
    frame = fleet.flight.frame
    for i, v in enumerate(fleet.searchers):
        home = fleet.flight.home_xy[i]
        (wp,) = _download(fleet, gcs, v.sysid, link.MISSION_TYPE_MISSION, as_int)
        (fence,) = _download(fleet, gcs, v.sysid, link.MISSION_TYPE_FENCE, as_int)
        (rally,) = _download(fleet, gcs, v.sysid, link.MISSION_TYPE_RALLY, as_int)
        assert wp.command == link.CMD_NAV_WAYPOINT and rally.command == link.CMD_NAV_RALLY_POINT
        for item in (wp, rally):
            x, y = frame.to_plane(*_latlon(item))
            assert math.hypot(x - home[0], y - home[1]) < 0.01
        for item in (wp, rally):  # home: the start, at the altitude it flies (above mean sea level)
            assert (item.frame, item.z) == (link.FRAME_GLOBAL, pytest.approx(mission.jsbsim.altitude_m))
        assert fence.command == link.CMD_NAV_FENCE_CIRCLE_INCLUSION
        assert fence.param1 == mission.area.radius_km * 1000.0
        assert _latlon(fence) == pytest.approx((frame.ref_lat_deg, frame.ref_lon_deg), abs=1e-7)


def test_upload_is_refused_with_a_reason_and_the_vehicle_keeps_flying_its_mode():
    _, fleet, gcs = make_fleet()
    for mission_type in (0, 1, 2):
        msgs = exchange(fleet, gcs, CODEC.encode("MISSION_COUNT", target_system=2, **TO, count=3,
                                                 mission_type=mission_type))
        (ack,) = [m for m in msgs if m.get_type() == "MISSION_ACK"]
        assert (ack.type, ack.mission_type) == (link.MISSION_UNSUPPORTED, mission_type)
        assert any("the policy flies" in t for t in texts(msgs))
    clear = CODEC.encode("MISSION_CLEAR_ALL", target_system=2, **TO, mission_type=0)
    assert [m.type for m in exchange(fleet, gcs, clear) if m.get_type() == "MISSION_ACK"] == [link.MISSION_UNSUPPORTED]
    assert fleet.counters()["vehicle2.mission_upload_refused"] == 4 and fleet.searchers[1].mode == modes.AUTO


def test_unknown_type_and_sequence_are_refused_and_counted():
    _, fleet, gcs = make_fleet()
    for t in (3, 7, 255):
        msgs = exchange(fleet, gcs, CODEC.encode("MISSION_REQUEST_LIST", target_system=1, **TO, mission_type=t))
        assert [m.type for m in msgs if m.get_type() == "MISSION_ACK"] == [link.MISSION_UNSUPPORTED]
    msgs = exchange(fleet, gcs, CODEC.encode("MISSION_REQUEST_INT", target_system=1, **TO, seq=5, mission_type=1))
    assert [m.type for m in msgs if m.get_type() == "MISSION_ACK"] == [link.MISSION_INVALID_SEQUENCE]
    counters = fleet.counters()
    assert counters["vehicle1.mission_bad_type"] == 3 and counters["vehicle1.mission_bad_seq"] == 1


def test_guided_goto_item_flies_to_the_point():
    _, fleet, gcs = make_fleet()
    item = dict(target_system=3, **TO, seq=0, frame=link.FRAME_GLOBAL_RELATIVE_ALT_INT, command=link.CMD_NAV_WAYPOINT,
                current=2, autocontinue=0, param1=0.0, param2=0.0, param3=0.0, param4=0.0, z=4000.0, mission_type=0)
    msgs = exchange(fleet, gcs, CODEC.encode("MISSION_ITEM_INT", **item, x=453000000, y=101000000))
    assert [m.type for m in msgs if m.get_type() == "MISSION_ACK"] == [link.MISSION_ACCEPTED]
    v = fleet.searchers[2]
    assert v.mode == modes.GUIDED and v.guidance.point == (45.3, 10.1) and v.control.held_by == GCS_SYSID
    bad = CODEC.encode("MISSION_ITEM_INT", **item, x=0, y=0)
    assert [m.type for m in exchange(fleet, gcs, bad) if m.get_type() == "MISSION_ACK"] == [link.MISSION_INVALID]
