"""Benchmark of the MAVLink path: overhead against direct guidance at --speed max, and GCS-link bytes/s.

    python tools/bench_mavlink.py [--episodes 200] [--jsbsim-episodes 3] [--equivalence 1000] [--window 20]

Overhead: the same seeded episodes flown with direct guidance and with the in-process pilot over
MAVLink (lock-stepped, unpaced), after one warm-up episode each (compiled kernels, JSBSim load);
the ratio is mavlink wall time / direct wall time in this one run. Bytes: a real UDP ground-station
link at --speed 120 for `--window` seconds of wall time, counted at the receiving socket.
Equivalence: per baseline, seeded episodes whose outcome or length differ between the two modes.
"""

from __future__ import annotations

import argparse
import json
import threading
import time

import numpy as np

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.mavlink import link
from aerosurv_fdm.mavlink.session import FlyOptions, fly
from aerosurv_fdm.policies.resolve import make_policy


def overhead(mission: mission_mod.Mission, backend: str, episodes: int) -> dict:
    policy = "intercept"
    for guidance in ("direct", "mavlink"):  # warm-up
        fly(mission, make_policy(policy, mission), FlyOptions(guidance=guidance), 1, seed=99, backend=backend)
    walls, outcomes = {}, {}
    for guidance in ("direct", "mavlink"):
        s = fly(
            mission,
            make_policy(policy, mission),
            FlyOptions(guidance=guidance),
            episodes,
            seed=1,
            backend=backend,
        )
        walls[guidance], outcomes[guidance] = s["wall_s"], s["outcomes"]
    return {
        "backend": backend,
        "episodes": episodes,
        "direct_s": walls["direct"],
        "mavlink_s": walls["mavlink"],
        "ratio": round(walls["mavlink"] / walls["direct"], 3),
        "same_outcomes": outcomes["direct"] == outcomes["mavlink"],
    }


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


def gcs_bytes(mission: mission_mod.Mission, window_s: float) -> dict:
    observer = link.open_link("udpin:127.0.0.1:0")
    counts = {"bytes": 0, "frames": 0}
    stop = threading.Event()

    def receive() -> None:
        start = time.monotonic()
        while not stop.is_set() and time.monotonic() - start < window_s:
            for datagram in observer.recv(0.1):
                counts["bytes"] += len(datagram)
                counts["frames"] += 1
        stop.set()

    opts = FlyOptions(guidance="mavlink", gcs=[f"udpout:127.0.0.1:{observer.local_port}"], speed=120.0)
    thread = threading.Thread(target=receive)
    thread.start()
    t0 = time.monotonic()
    episodes = 0
    while not stop.is_set():
        fly(mission, make_policy("intercept", mission), opts, 1, seed=episodes + 1, backend="kinematic")
        episodes += 1
    wall = time.monotonic() - t0
    thread.join()
    observer.close()
    vehicles = mission.searchers.count + 1
    return {
        "window_s": round(min(wall, window_s), 1),
        "vehicles": vehicles,
        "frames": counts["frames"],
        "bytes_per_s_per_vehicle": round(counts["bytes"] / window_s / vehicles, 1),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=200)
    ap.add_argument("--jsbsim-episodes", type=int, default=3)
    ap.add_argument("--window", type=float, default=20.0)
    ap.add_argument(
        "--equivalence", type=int, default=1000, metavar="N", help="episodes per baseline (0 = skip)"
    )
    args = ap.parse_args()
    mission = mission_mod.load("quickstart")
    out = {"kinematic": overhead(mission, "kinematic", args.episodes)}
    if args.jsbsim_episodes:
        out["jsbsim"] = overhead(mission, "jsbsim", args.jsbsim_episodes)
    if args.equivalence:
        out["equivalence"] = equivalence(mission, args.equivalence)
    if args.window:
        out["gcs_link"] = gcs_bytes(mission, args.window)
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
