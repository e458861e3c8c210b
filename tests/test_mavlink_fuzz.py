"""Robustness: garbage, bad CRC, truncation, unknown ids, absurd values and floods never crash or steer."""

from __future__ import annotations

import math
import os
import time

import numpy as np
from support.mavlink import (
    GCS_COMPID,
    GCS_SYSID,
    acks,
    command_int,
    command_long,
    make_fleet,
    set_guided,
)

from aerosurv_fdm.geodesy import LocalFrame
from aerosurv_fdm.mavlink import link
from aerosurv_fdm.mavlink.session import make_pilot
from aerosurv_fdm.policies.baselines import PursuitPolicy

KEY = os.urandom(32)
N_FRAMES = 100_000


def _corpus(gen: np.random.Generator, codec: link.Codec, targets: list[int]) -> list[bytes]:
    """Valid signed commands of every kind the vehicles obey, to be mutated."""
    out = []
    for t in targets:
        out += [
            set_guided(codec, t),
            command_long(codec, t, link.CMD_GUIDED_CHANGE_HEADING, 0, 90, 5.66),
            command_int(codec, t, link.CMD_GUIDED_CHANGE_HEADING, 0, 200, 5.66),
            command_int(codec, t, link.CMD_DO_REPOSITION, -1, 1, 0, 453000000, 101000000, 4000),
            codec.encode("SET_MODE", target_system=t, base_mode=1, custom_mode=15),
        ]
    return out


def _mutate(gen: np.random.Generator, frame: bytes) -> bytes:
    buf = bytearray(frame)
    kind = gen.integers(0, 6)
    if kind == 0:  # pure noise
        return gen.bytes(int(gen.integers(0, 300)))
    if kind == 1:  # bit flips, CRC left bad
        for _ in range(int(gen.integers(1, 4))):
            buf[int(gen.integers(0, len(buf)))] ^= 1 << int(gen.integers(0, 8))
        return bytes(buf)
    if kind == 2:  # truncation
        return bytes(buf[: int(gen.integers(0, len(buf)))])
    if kind == 3:  # payload changed, CRC repaired: must fail the HMAC
        i = int(gen.integers(10, max(11, len(buf) - 15)))
        buf[i] = int(gen.integers(0, 256))
        return link.with_fixed_crc(bytes(buf))
    if kind == 4:  # unknown or different message id, CRC repaired
        buf[7], buf[8] = int(gen.integers(0, 256)), int(gen.integers(0, 256))
        return link.with_fixed_crc(bytes(buf))
    return gen.bytes(int(gen.integers(0, 40))) + bytes(buf) + gen.bytes(int(gen.integers(0, 40)))


def test_fuzz_100k_frames_no_crash_no_accepted_command():
    gen = np.random.default_rng(5)
    _, fleet, gcs = make_fleet(KEY)
    targets = [v.sysid for v in fleet.vehicles.values()]
    corpus = _corpus(gen, link.Codec(GCS_SYSID, GCS_COMPID, KEY), targets)
    corpus += _corpus(gen, link.Codec(GCS_SYSID, GCS_COMPID), targets)  # unsigned copies
    for frame in corpus:  # delivered once for real: every intact copy below is a replay
        gcs.send(frame)
    fleet.service()
    assert any(a[2] == link.RESULT_ACCEPTED for a in acks(gcs))
    before = {v.sysid: (v.mode, v.guidance.serial) for v in fleet.vehicles.values()}
    for k in range(0, N_FRAMES, 1000):
        for _ in range(1000):
            gcs.send(_mutate(gen, corpus[int(gen.integers(0, len(corpus)))]))
        fleet.service()
        assert all(a[2] != link.RESULT_ACCEPTED for a in acks(gcs)), k
    counters = fleet.counters()
    assert {v.sysid: (v.mode, v.guidance.serial) for v in fleet.vehicles.values()} == before
    assert counters.get("handler_exception", 0) == 0 and counters.get("gcs.parser_exception", 0) == 0
    rejected = sum(v for k, v in counters.items() if k.startswith("gcs."))
    assert rejected > N_FRAMES * 0.8, counters


def test_absurd_values_are_denied_and_do_not_steer():
    _, fleet, gcs = make_fleet(KEY)
    codec = link.Codec(GCS_SYSID, GCS_COMPID, KEY)
    v = fleet.searchers[0]
    gcs.send(set_guided(codec, v.sysid))
    fleet.service()
    assert acks(gcs)[0][2] == link.RESULT_ACCEPTED
    heading = float(fleet.flight.truth.searcher_heading[0, 0])
    serial = v.guidance.serial
    bad = [
        command_int(codec, v.sysid, link.CMD_GUIDED_CHANGE_HEADING, 0, 720, 5.66),
        command_int(codec, v.sysid, link.CMD_GUIDED_CHANGE_HEADING, 0, math.nan, 5.66),
        command_int(codec, v.sysid, link.CMD_GUIDED_CHANGE_HEADING, 0, -10, 5.66),
        command_int(codec, v.sysid, link.CMD_GUIDED_CHANGE_HEADING, 7, 90, 5.66),
        command_int(codec, v.sysid, link.CMD_GUIDED_CHANGE_HEADING, 0, 90, math.inf),
        command_int(codec, v.sysid, link.CMD_DO_REPOSITION, -1, 1, 0, 2_000_000_000, 0, 100),
        command_long(codec, v.sysid, link.CMD_DO_REPOSITION, -1, 1, 0, 0, math.nan, 10.0, 100),
        command_long(codec, v.sysid, link.CMD_DO_SET_MODE, 1, 9999),
        command_long(codec, v.sysid, link.CMD_DO_SET_MODE, math.nan, 15),
    ]
    for frame in bad:
        gcs.send(frame)
    fleet.service()
    results = [a[2] for a in acks(gcs)]
    assert len(results) == len(bad) and link.RESULT_ACCEPTED not in results, results
    assert v.guidance.serial == serial and v.guidance.kind == "loiter"  # still GUIDED's loiter where it entered
    assert float(fleet.flight.truth.searcher_heading[0, 0]) == heading


def test_udp_flood_then_a_valid_command_is_answered():
    _, fleet, _ = make_fleet(KEY)
    port = link.open_link("udpin:127.0.0.1:0")
    fleet.add_link("udp", port)
    sender = link.open_link(f"udpout:127.0.0.1:{port.local_port}")
    gen = np.random.default_rng(2)
    for _ in range(20_000):
        sender.send(gen.bytes(int(gen.integers(1, 200))))
        if _ % 2000 == 0:
            fleet.service()
    fleet.service()
    codec = link.Codec(GCS_SYSID, GCS_COMPID, KEY)
    sender.send(set_guided(codec, fleet.searchers[0].sysid))
    deadline = time.monotonic() + 5.0
    got = []
    while not got and time.monotonic() < deadline:
        fleet.service(0.05)
        got = acks(sender)
    assert got and got[0][2] == link.RESULT_ACCEPTED
    assert fleet.counters().get("udp.garbage", 0) > 1000
    # a sender of nothing but junk never becomes a peer: it gets no telemetry, the real client does
    junk = link.open_link(f"udpout:127.0.0.1:{port.local_port}")
    junk.send(b"\xfd junk")
    fleet.service(0.05)
    fleet.clock.now += 10.0  # every stream due
    fleet.telemetry(fleet.clock())
    assert junk.recv(0.2) == [] and sender.recv(0.2)
    junk.close()
    sender.close()
    port.close()


def test_pilot_survives_fuzz_and_sends_nothing_for_it():
    mission, fleet, _ = make_fleet()
    pilot_end, feed = link.memory_pair()
    frame = LocalFrame(mission.jsbsim.ref_lat_deg, mission.jsbsim.ref_lon_deg)
    pilot = make_pilot(mission, PursuitPolicy(mission), pilot_end, 0, None, frame)
    gen = np.random.default_rng(9)
    codec = link.Codec(1, 1)
    seeds = [
        codec.encode(
            "GLOBAL_POSITION_INT",
            time_boot_ms=360000,
            lat=453000000,
            lon=101000000,
            alt=0,
            relative_alt=0,
            vx=0,
            vy=0,
            vz=0,
            hdg=9000,
        ),
        codec.encode(
            "COMMAND_ACK",
            command=43002,
            result=0,
            progress=0,
            result_param2=0,
            target_system=246,
            target_component=191,
        ),
    ]
    for _ in range(20):
        for _ in range(1000):
            feed.send(_mutate(gen, seeds[int(gen.integers(0, 2))]))
        pilot.poll()
    assert pilot.stats["handler_exception"] == 0 and pilot.stats["decisions"] == 0
    sent = [m for d in feed.recv() for m in link.Parser().feed(d)]
    assert {m.get_type() for m in sent} <= {"HEARTBEAT"}
