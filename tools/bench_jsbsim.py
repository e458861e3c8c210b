"""Speed of the JSBSim backend: real-time factor per aircraft, seconds per 3-searcher episode.

Why: the issue asks for >= 2500x real time per aircraft with the autopilot at dt = 1/60 s and one
3-searcher episode in <= 2 s; this measures both, for 60 Hz and for the mission's default rate,
and extrapolates the time for 1000 episodes. The box is shared: run it when nothing else runs,
and run it twice if the numbers look contended.

Run:
  .venv/bin/python tools/bench_jsbsim.py [--mission paper-cond3] [--episodes 20] [--seed 1] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time

import numpy as np

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.evaluate import evaluate
from aerosurv_fdm.policies.resolve import make_policy
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.base import Truth
from aerosurv_fdm.world.episodes import draw_episodes, rng
from aerosurv_fdm.world.jsbsim.autopilot import Autopilot
from aerosurv_fdm.world.jsbsim.fdm import AircraftSpec, SearcherFdm
from aerosurv_fdm.world.jsbsim.world import JsbsimWorld

RATES = ((60.0, 20.0), (20.0, 10.0), (10.0, 5.0))  # (JSBSim Hz, autopilot Hz)


def aircraft_rtf(rate_hz: float, ap_hz: float, hours: float, seed: int) -> float:
    """One trimmed OV10 flying random 0/45/90 deg decisions every 360 s; simulated s / wall s."""
    gen = np.random.default_rng(seed)
    fdm = SearcherFdm(AircraftSpec.load("ov10"), "bench", rate_hz=rate_hz, lat_deg=45.0, lon_deg=10.0,
                      alt_m=4000.0, course_deg=0.0, tas_ms=300 / 3.6)
    ap = Autopilot(fdm, dt=1.0 / ap_hz, alt_m=4000.0, tas_ms=300 / 3.6, bank_limit_deg=30.0,
                   bank_slew_deg_s=15.0)
    every, run, update = round(rate_hz / ap_hz), fdm.exec.run, ap.update
    course = 0.0
    start = time.perf_counter()
    for _ in range(round(hours * 10)):
        course = (course + math.radians(gen.choice([-90.0, -45.0, 0.0, 45.0, 90.0]))) % (2 * math.pi)
        ap.set_course(course)
        for _ in range(360):
            for _ in range(round(ap_hz)):
                update()
                for _ in range(every):
                    run()
            fdm.check()
    return hours * 3600.0 / (time.perf_counter() - start)


class EpisodeClock:
    """evaluate()'s step hook: the wall time at which each episode ends (JSBSim runs them one per world)."""

    def __init__(self) -> None:
        self.ends: list[float] = []

    def __call__(self, lo: int, world: object, truth: Truth, actions: np.ndarray | None) -> None:
        if actions is not None and not truth.running.any():
            self.ends.append(time.perf_counter())


def episode_times(mission: mission_mod.Mission, n: int, seed: int) -> tuple[list[float], list[int]]:
    """Wall seconds and decision steps of n pursuit episodes (build + trim included), one at a time."""
    policy, sentinel = make_policy("pursuit", mission), Sentinel.for_mission(mission)
    episodes = draw_episodes(rng(seed, "episodes"), n)
    clock = EpisodeClock()
    start = time.perf_counter()
    result = evaluate(lambda: JsbsimWorld(mission), policy, sentinel, episodes, seed, batch=1, on_step=clock)
    if result.errors:
        first = next(iter(result.errors.values()))
        raise SystemExit(f"bench_jsbsim: {len(result.errors)} flights failed, first: {first}")
    walls = np.diff([start, *clock.ends]).tolist()
    return walls, result.steps.tolist()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--mission", default="paper-cond3")
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--hours", type=float, default=1.0, help="simulated hours per real-time-factor run")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args(argv)
    result: dict = {"aircraft_rtf": {}, "episodes": {}}
    for rate, ap_hz in RATES:
        rtf = aircraft_rtf(rate, ap_hz, args.hours, args.seed)
        result["aircraft_rtf"][f"{rate:g}/{ap_hz:g} Hz"] = round(rtf)
        print(f"JSBSim {rate:g} Hz, autopilot {ap_hz:g} Hz: {rtf:,.0f}x real time per aircraft",
              file=sys.stderr)
    for rate, ap_hz in RATES[:2]:
        m = mission_mod.load(args.mission, (f"jsbsim.rate_hz={rate}", f"jsbsim.autopilot_hz={ap_hz}"))
        walls, steps = episode_times(m, args.episodes, args.seed)
        row = {"episodes": len(walls), "mean_s": round(statistics.mean(walls), 3),
               "median_s": round(statistics.median(walls), 3), "max_s": round(max(walls), 3),
               "mean_steps": round(statistics.mean(steps), 2),
               "s_per_decision_step": round(sum(walls) / sum(steps), 3),
               "est_1000_episodes_min": round(1000 * statistics.mean(walls) / 60, 1)}
        result["episodes"][f"{rate:g}/{ap_hz:g} Hz"] = row
        print(f"{args.mission} pursuit, {rate:g}/{ap_hz:g} Hz: {row}", file=sys.stderr)
    if args.json:
        print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
