"""Parameters: the whole table with correct count and index, writes that take effect, refusals echoed and said."""

from __future__ import annotations

import math

from support.mavlink import GCS_COMPID, GCS_SYSID, exchange, make_fleet, set_mode, texts

from aerosurv_fdm.mavlink import link, modes

CODEC = link.Codec(GCS_SYSID, GCS_COMPID)


def _values(msgs: list) -> list:
    return [m for m in msgs if m.get_type() == "PARAM_VALUE"]


def _set(target: int, name: str, value: float) -> bytes:
    return CODEC.encode("PARAM_SET", target_system=target, target_component=1, param_id=name.encode(),
                        param_value=value, param_type=link.PARAM_TYPE_REAL32)


def _read(target: int, name: str = "", index: int = -1) -> bytes:
    return CODEC.encode("PARAM_REQUEST_READ", target_system=target, target_component=1, param_id=name.encode(),
                        param_index=index)


def _list(target: int) -> bytes:
    return CODEC.encode("PARAM_REQUEST_LIST", target_system=target, target_component=1)


def test_list_has_every_index_once_and_maps_to_the_mission():
    mission, fleet, gcs = make_fleet()
    for v in fleet.vehicles.values():
        got = _values(exchange(fleet, gcs, _list(v.sysid)))
        count = got[0].param_count
        assert sorted(m.param_index for m in got) == list(range(count)) and {m.param_count for m in got} == {count}
        table = {m.param_id: m.param_value for m in got}
        assert table["SYSID_THISMAV"] == v.sysid and table["SYSID_MYGCS"] == mission.mavlink.pilot_sysid
        assert table["FENCE_RADIUS"] == mission.area.radius_km * 1000.0
        if v.guidable:
            assert table["ROLL_LIMIT_DEG"] == mission.jsbsim.bank_limit_deg
            assert table["WP_LOITER_RAD"] == mission.mavlink.loiter_radius_m
            assert math.isclose(table["AIRSPEED_CRUISE"], mission.searchers.speed_kmh / 3.6, rel_tol=1e-7)


def test_read_by_name_and_by_index():
    _, fleet, gcs = make_fleet()
    (by_name,) = _values(exchange(fleet, gcs, _read(2, "WP_LOITER_RAD")))
    (by_index,) = _values(exchange(fleet, gcs, _read(2, index=by_name.param_index)))
    assert by_index.param_id == "WP_LOITER_RAD" and by_index.param_value == by_name.param_value
    assert _values(exchange(fleet, gcs, _read(2, index=999), _read(2, "NO_SUCH"))) == []
    counters = fleet.counters()
    assert counters["vehicle2.param_bad_index"] == 1 and counters["vehicle2.param_unknown"] == 1


def test_set_in_bounds_takes_effect_and_is_echoed():
    _, fleet, gcs = make_fleet()
    (echo,) = _values(exchange(fleet, gcs, _set(1, "ROLL_LIMIT_DEG", 20.0)))
    assert (echo.param_id, echo.param_value) == ("ROLL_LIMIT_DEG", 20.0)
    assert fleet.flight.bank_deg[0] == 20.0  # the autopilot's limit (the kinematic follower's here)
    exchange(fleet, gcs, set_mode(CODEC, 1, modes.LOITER))
    before = fleet.flight.orbits[0]
    (echo,) = _values(exchange(fleet, gcs, _set(1, "WP_LOITER_RAD", -4000.0)))
    after = fleet.flight.orbits[0]
    assert echo.param_value == -4000.0
    assert (after.cx, after.cy) == (before.cx, before.cy)  # the same centre, a new circle flown the other way
    assert after.radius_km == 4.0 and not after.clockwise


def test_refused_writes_are_echoed_unchanged_with_the_reason():
    _, fleet, gcs = make_fleet()
    cases = [
        ("ROLL_LIMIT_DEG", 90.0, "out of range 5..60"),
        ("ROLL_LIMIT_DEG", math.nan, "not a number"),
        ("ROLL_LIMIT_DEG", 12.0, "tighter than"),  # the 2500 m loiter would need more bank
        ("WP_LOITER_RAD", 300.0, "tighter than"),
        ("AIRSPEED_CRUISE", 50.0, "read-only"),
        ("SYSID_THISMAV", 7.0, "read-only"),
    ]
    for name, value, why in cases:
        before = fleet.searchers[0].params[name]
        msgs = exchange(fleet, gcs, _set(1, name, value))
        (echo,) = _values(msgs)
        assert echo.param_id == name and echo.param_value == before, name
        assert any(why in t for t in texts(msgs)), (name, texts(msgs))
    msgs = exchange(fleet, gcs, _set(1, "NO_SUCH_PARAM", 1.0))
    assert _values(msgs) == [] and any("no parameter" in t for t in texts(msgs))
    counters = fleet.counters()
    assert counters["vehicle1.param_refused"] == len(cases) and counters["vehicle1.param_unknown"] == 1
    assert fleet.flight.bank_deg[0] == 30.0


def test_a_flood_of_list_requests_gets_one_table():
    _, fleet, gcs = make_fleet()
    got = _values(exchange(fleet, gcs, *[_list(3)] * 500))
    assert len(got) == got[0].param_count
    assert fleet.counters()["vehicle3.param_list_flood"] == 499
    fleet.clock.now += 1.0  # a later request (a ground station retrying) is answered
    assert len(_values(exchange(fleet, gcs, _list(3)))) == got[0].param_count
