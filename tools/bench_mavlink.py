"""Benchmark of the MAVLink path: overhead against direct guidance at --speed max, stream rates, GCS-link bytes/s.

    python tools/bench_mavlink.py [--episodes 200] [--repeat 5] [--jsbsim-episodes 3] [--equivalence 1000]
                                  [--window 20] [--policy intercept]

Overhead: the same seeded episodes flown with direct guidance and with the in-process pilot over
MAVLink (lock-stepped, unpaced), after one warm-up episode each (compiled kernels, JSBSim load), the
two modes interleaved `--repeat` times; the ratio is the best MAVLink time / the best direct time in
this one run, in wall time and in CPU time of the process (CPU time is the steadier figure on a shared
machine). Two wirings: `bare` (nothing attached: direct guidance then encodes no telemetry at all) and
`same_outputs` (both modes write a tlog, so both present the same telemetry; the difference is the
guidance path alone); JSBSim: bare, best of 3. Rates: a real UDP ground-station link at --speed 120
for `--window` seconds of wall time, counted per (vehicle, message) at the receiving socket, with the
bytes. Equivalence: per baseline, seeded episodes whose outcome or length differ between the two modes.
"""

from __future__ import annotations

import argparse
import json
import os
import threading
import time
import timeit
from collections import Counter
from pathlib import Path

import numpy as np

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.mavlink import link
from aerosurv_fdm.mavlink.session import FlyOptions, fly
from aerosurv_fdm.mavlink.streams import default_rates
from aerosurv_fdm.policies.resolve import make_policy

WIRINGS = {"bare": None, "same_outputs": Path(os.devnull)}


def overhead(mission: mission_mod.Mission, backend: str, episodes: int, repeat: int, policy: str,
             wirings: tuple[str, ...] = tuple(WIRINGS)) -> dict:
    out: dict = {"backend": backend, "episodes": episodes, "policy": policy, "repeat": repeat}
    for wiring in wirings:
        tlog = WIRINGS[wiring]
        for guidance in ("direct", "mavlink"):  # warm-up
            fly(mission, make_policy(policy, mission), FlyOptions(guidance=guidance), 1, seed=99, backend=backend)
        wall: dict[str, list[float]] = {"direct": [], "mavlink": []}
        cpu: dict[str, list[float]] = {"direct": [], "mavlink": []}
        outcomes, decisions = {}, 0
        for _ in range(repeat):
            for guidance in ("direct", "mavlink"):
                start = time.process_time()
                s = fly(mission, make_policy(policy, mission), FlyOptions(guidance=guidance, tlog=tlog), episodes,
                        seed=1, backend=backend)
                cpu[guidance].append(time.process_time() - start)
                wall[guidance].append(s["wall_s"])
                outcomes[guidance], decisions = s["outcomes"], sum(s["steps"])
        best = {k: (min(wall[k]), min(cpu[k])) for k in wall}
        out[wiring] = {
            "decisions": decisions,
            "direct_wall_s": round(best["direct"][0], 4),
            "mavlink_wall_s": round(best["mavlink"][0], 4),
            "ratio_wall": round(best["mavlink"][0] / best["direct"][0], 3),
            "direct_cpu_us_per_decision": round(best["direct"][1] / decisions * 1e6, 1),
            "mavlink_cpu_us_per_decision": round(best["mavlink"][1] / decisions * 1e6, 1),
            "ratio_cpu": round(best["mavlink"][1] / best["direct"][1], 3),
            "same_outcomes": outcomes["direct"] == outcomes["mavlink"],
        }
    return out


def equivalence(mission: mission_mod.Mission, episodes: int) -> dict:
    """Per baseline: episodes whose outcome or length differ between guidance modes; end-position spread."""
    out = {}
    for policy in ("intercept", "pursuit", "random"):
        runs = {
            g: fly(mission, make_policy(policy, mission), FlyOptions(guidance=g), episodes, seed=1)
            for g in ("direct", "mavlink")
        }
        d, m = runs["direct"], runs["mavlink"]
        differ = sum(
            a != b or c != e for a, b, c, e in zip(d["outcomes"], m["outcomes"], d["steps"], m["steps"])
        )
        dev = [
            float(np.abs(np.subtract(a, b)).max()) * 1000.0
            for a, b in zip(d["final_searcher_xy_km"], m["final_searcher_xy_km"])
        ]
        out[policy] = {
            "episodes": episodes,
            "differ": differ,
            "success_direct": d["success_rate"],
            "success_mavlink": m["success_rate"],
            "end_dev_median_m": round(float(np.median(dev)), 1),
            "missed_decisions": m["counters"].get("missed_decisions", 0),
        }
    return out


# how often each part of the MAVLink path runs per decision point (3 searchers): the lock-step round
PER_DECISION = {
    "geodesy plane -> lat/lon, north rotation (fleet, 1 point)": 4,
    "build + encode GLOBAL_POSITION_INT (fleet)": 3,
    "build + encode ADSB_VEHICLE (fleet)": 1,
    "parse GLOBAL_POSITION_INT + ADSB_VEHICLE datagram (pilot, 4 frames)": 1,
    "handle GLOBAL_POSITION_INT (pilot)": 3,
    "geodesy lat/lon -> plane, north rotation (pilot, 1 point)": 4,
    "encode COMMAND_INT (pilot)": 3,
    "parse COMMAND_INT datagram (fleet, 3 frames)": 1,
    "answer COMMAND_INT: route, rules, ACK frame, steer (fleet)": 3,
    "parse COMMAND_ACK datagram (pilot, 3 frames)": 1,
    "handle COMMAND_ACK (pilot)": 3,
}


def floor(mission: mission_mod.Mission, number: int = 20000) -> dict:
    """CPU us of each part of the MAVLink path in isolation (hot caches: a best case), and their sum per decision.

    The in-loop cost is higher (the parts evict each other from the caches); the difference between
    the two is what no single part shows.
    """
    from aerosurv_fdm.mavlink import modes, pilot, telemetry, vehicle
    from aerosurv_fdm.mavlink.fleet import Fleet
    from aerosurv_fdm.mavlink.flight import StepFlight
    from aerosurv_fdm.mavlink.session import make_pilot
    from aerosurv_fdm.world.episodes import draw_episodes, rng

    flight = StepFlight(mission)
    fleet = Fleet(mission, flight)
    fleet_end, pilot_end = link.memory_pair()
    port = fleet.add_link("pilot", fleet_end)
    flight.reset(draw_episodes(rng(1, "episodes"), 1))
    for v in fleet.searchers:
        v.control.mode = modes.GUIDED  # as the pilot leaves them
    me = make_pilot(mission, make_policy("intercept", mission), pilot_end, 1, None, flight.frame)
    state = flight.searchers()[0]
    target = fleet._target()
    lat, lon = state.lat_deg, state.lon_deg
    codec, parser = link.Codec(2, 1), link.Parser()
    position = telemetry.global_position(codec, state, 360000, 0.0)
    burst = position * 3 + telemetry.adsb(codec, target)
    command = link.Codec(246, 191).frame(pilot.COMMAND_INT, 2, 1, 0, link.CMD_GUIDED_CHANGE_HEADING, 0, 0, 0.0,
                                         123.0, 5.66, 0.0, 0, 0, 0.0)
    ack = codec.frame(vehicle.COMMAND_ACK, link.CMD_GUIDED_CHANGE_HEADING, 0, 0, 0, 246, 191)
    (position_msg,), (command_msg,), (ack_msg,) = parser.feed(position), parser.feed(command), parser.feed(ack)
    ops = {
        "geodesy plane -> lat/lon, north rotation (fleet, 1 point)": lambda: flight.frame.point_geodetic_rotation(
            120.0, -80.0),
        "build + encode GLOBAL_POSITION_INT (fleet)": lambda: telemetry.global_position(codec, state, 360000, 0.0),
        "build + encode ADSB_VEHICLE (fleet)": lambda: telemetry.adsb(codec, target),
        "parse GLOBAL_POSITION_INT + ADSB_VEHICLE datagram (pilot, 4 frames)": lambda: me.parser.feed(burst),
        "handle GLOBAL_POSITION_INT (pilot)": lambda: me._handle(position_msg),
        "geodesy lat/lon -> plane, north rotation (pilot, 1 point)": lambda: flight.frame.point_plane_rotation(
            lat, lon),
        "encode COMMAND_INT (pilot)": lambda: codec.frame(pilot.COMMAND_INT, 2, 1, 0, 43002, 0, 0, 0.0, 123.0, 5.66,
                                                          0.0, 0, 0, 0.0),
        "parse COMMAND_INT datagram (fleet, 3 frames)": lambda: port.parser.feed(command * 3),
        "answer COMMAND_INT: route, rules, ACK frame, steer (fleet)": lambda: fleet._dispatch(port, command_msg, [],
                                                                                             []),
        "parse COMMAND_ACK datagram (pilot, 3 frames)": lambda: me.parser.feed(ack * 3),
        "handle COMMAND_ACK (pilot)": lambda: me._handle(ack_msg),  # no command pending: the shortest path
    }
    each = {
        name: round(min(timeit.repeat(op, number=number, repeat=7, timer=time.process_time)) / number * 1e6, 3)
        for name, op in ops.items()
    }
    return {"us_each": each, "per_decision": PER_DECISION,
            "us_per_decision": round(sum(each[k] * n for k, n in PER_DECISION.items()), 1)}


class _WindowDone(Exception):
    """The measurement window is over."""


def gcs_link(mission: mission_mod.Mission, window_s: float) -> dict:
    """A real UDP ground station at --speed 120: message rates per vehicle and type, and bytes, over the window."""
    observer = link.open_link("udpin:127.0.0.1:0")
    parser = link.Parser()
    seen: Counter = Counter()
    first: dict[tuple[int, str], float] = {}
    last: dict[tuple[int, str], float] = {}
    counts = {"bytes": 0, "datagrams": 0}
    stop = threading.Event()
    measured = {}

    def receive() -> None:
        start = None
        while not stop.is_set():
            for datagram in observer.recv(0.1):
                start = start or time.monotonic()
                counts["bytes"] += len(datagram)
                counts["datagrams"] += 1
                now = time.monotonic()
                for m in parser.feed(datagram):
                    key = (m.get_srcSystem(), m.get_type())
                    seen[key] += 1
                    first.setdefault(key, now)
                    last[key] = now
            if start is not None and time.monotonic() - start >= window_s:
                measured["s"] = time.monotonic() - start
                stop.set()

    opts = FlyOptions(guidance="mavlink", gcs=[f"udpout:127.0.0.1:{observer.local_port}"], speed=120.0)
    thread = threading.Thread(target=receive)
    thread.start()

    def enough(*_: object) -> None:
        if stop.is_set():
            raise _WindowDone

    try:  # one fleet for the whole window: its schedules run undisturbed
        fly(mission, make_policy("intercept", mission), opts, 10**6, seed=1, backend="kinematic", on_episode=enough)
    except _WindowDone:
        pass
    thread.join()
    observer.close()
    window = measured["s"]
    vehicles = sorted({s for s, _ in seen})
    rates = default_rates(mission.mavlink)
    measured_hz = {  # (count - 1) / (last - first) per vehicle: the schedule's own period
        name: [round((seen[(s, name)] - 1) / (last[(s, name)] - first[(s, name)]), 3) for s in vehicles]
        for name in rates
    }
    return {
        "window_s": round(window, 1),
        "vehicles": vehicles,
        "configured_hz": rates,
        "measured_hz_per_vehicle": measured_hz,  # GLOBAL_POSITION_INT includes the decision-point bursts
        "datagrams": counts["datagrams"],
        "bytes_per_s_per_vehicle": round(counts["bytes"] / window / len(vehicles), 1),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=5, help="interleaved rounds of both modes; the best of each counts")
    ap.add_argument("--policy", default="intercept")
    ap.add_argument("--jsbsim-episodes", type=int, default=3)
    ap.add_argument("--floor", action=argparse.BooleanOptionalAction, default=True,
                    help="time each part of the MAVLink path alone (per frame and per decision)")
    ap.add_argument("--window", type=float, default=20.0, help="seconds of the GCS-link measurement (0 = skip)")
    ap.add_argument(
        "--equivalence", type=int, default=1000, metavar="N", help="episodes per baseline (0 = skip)"
    )
    args = ap.parse_args()
    mission = mission_mod.load("quickstart")
    out = {"load_average": os.getloadavg(), "kinematic": overhead(mission, "kinematic", args.episodes, args.repeat,
                                                                   args.policy)}
    if args.jsbsim_episodes:
        out["jsbsim"] = overhead(mission, "jsbsim", args.jsbsim_episodes, 3, args.policy, ("bare",))
    if args.floor:
        out["floor"] = floor(mission)
    if args.equivalence:
        out["equivalence"] = equivalence(mission, args.equivalence)
    if args.window:
        out["gcs_link"] = gcs_link(mission, args.window)
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
