"""Telemetry schedules, counted on a hand-moved clock: the configured rates, and SET_MESSAGE_INTERVAL per link.

(Rates measured against the real clock over UDP are in tools/bench_mavlink.py.)
"""

from __future__ import annotations

from collections import Counter

from support.mavlink import GCS_COMPID, GCS_SYSID, acks, command_long, make_fleet

from aerosurv_fdm.mavlink import link

WINDOW_S, TICK_S = 10.0, 0.001


def _run(fleet, *ends) -> list[Counter]:
    """Per link end: frames per (sysid, type), and bytes under "bytes", while the clock moves WINDOW_S in 1 ms ticks."""
    seen = [Counter() for _ in ends]
    parsers = [link.Parser() for _ in ends]
    start = fleet.clock.now
    while fleet.clock.now < start + WINDOW_S - 1e-9:
        fleet.telemetry(fleet.clock())
        for end, counter, parser in zip(ends, seen, parsers):
            for datagram in end.recv():
                counter["bytes"] += len(datagram)
                counter.update((m.get_srcSystem(), m.get_type()) for m in parser.feed(datagram))
        fleet.clock.now += TICK_S
    return seen


def test_every_vehicle_streams_at_the_configured_rates():
    """Each message at the rate of its group, the groups' rates set by the mission; nothing else streamed."""
    _, fleet, gcs = make_fleet(overrides=("mavlink.status_hz=2", "mavlink.gps_hz=3", "mavlink.position_hz=5"))
    (seen,) = _run(fleet, gcs)
    groups = {
        2.0: ("HEARTBEAT", "SYS_STATUS", "EXTENDED_SYS_STATE", "ADSB_VEHICLE"),  # status_hz
        3.0: ("GPS_RAW_INT",),  # gps_hz
        5.0: ("GLOBAL_POSITION_INT", "ATTITUDE", "VFR_HUD"),  # position_hz
        0.2: ("HOME_POSITION",),  # every 5 s whatever the mission
    }
    want = {kind: round(WINDOW_S * hz) for hz, kinds in groups.items() for kind in kinds}
    for v in fleet.vehicles.values():
        wind = {"WIND": round(WINDOW_S * 2.0)} if v in fleet.searchers else {}  # status_hz, the searchers only
        assert {key[1]: n for key, n in seen.items() if key != "bytes" and key[0] == v.sysid} == want | wind, v.sysid


def test_set_message_interval_changes_one_link_only():
    mission, fleet, gcs = make_fleet()
    other_fleet_end, other = link.memory_pair()
    fleet.add_link("other", other_fleet_end)
    codec = link.Codec(GCS_SYSID, GCS_COMPID)
    s = fleet.searchers[1].sysid
    gpi, att = link.message_id("GLOBAL_POSITION_INT"), link.message_id("ATTITUDE")
    for frame in (
        command_long(codec, s, link.CMD_SET_MESSAGE_INTERVAL, gpi, 50_000),  # 20 Hz
        command_long(codec, s, link.CMD_SET_MESSAGE_INTERVAL, att, -1),  # off
        command_long(codec, s, link.CMD_SET_MESSAGE_INTERVAL, link.message_id("HEARTBEAT"), 100_000),
        command_long(codec, s, link.CMD_SET_MESSAGE_INTERVAL, gpi, 1_000),  # 1 kHz: too fast
        command_long(codec, s, link.CMD_SET_MESSAGE_INTERVAL, 9999, 100_000),
    ):
        gcs.send(frame)
    fleet.service()
    results = [r for _, c, r in acks(gcs) if c == link.CMD_SET_MESSAGE_INTERVAL]
    assert results == [link.RESULT_ACCEPTED] * 2 + [link.RESULT_DENIED] * 3
    seen, seen_other = _run(fleet, gcs, other)
    hz = mission.mavlink.position_hz
    assert seen[(s, "GLOBAL_POSITION_INT")] == round(20 * WINDOW_S)
    assert seen[(s, "ATTITUDE")] == 0
    assert seen[(s, "HEARTBEAT")] == round(WINDOW_S * mission.mavlink.status_hz)  # refused: unchanged
    assert seen_other[(s, "GLOBAL_POSITION_INT")] == seen_other[(s, "ATTITUDE")] == round(hz * WINDOW_S)
    interval = command_long(codec, s, link.CMD_GET_MESSAGE_INTERVAL, gpi)
    gcs.send(interval)
    fleet.service()
    msgs = [m for d in gcs.recv() for m in link.Parser().feed(d)]
    assert [(m.message_id, m.interval_us) for m in msgs if m.get_type() == "MESSAGE_INTERVAL"] == [(gpi, 50_000)]


def test_bytes_per_vehicle_at_the_default_rates():
    _, fleet, gcs = make_fleet()
    (seen,) = _run(fleet, gcs)
    per_vehicle = seen["bytes"] / len(fleet.vehicles) / WINDOW_S
    print(f"{per_vehicle:.0f} B/s per vehicle at the default rates")
    assert 300 < per_vehicle < 1500  # a dozen frames a second of 20-60 bytes each
