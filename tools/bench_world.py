"""Benchmark of the kinematic world: episodes/s of each baseline, and the issue's 100 000-episode command.

Run: .venv/bin/python tools/bench_world.py [--episodes 100000] [--missions paper-cond2 flight-cond2]
     [--conditions-only]
The command timing is the wall time of a fresh `aerosurv evaluate` process (imports and compiled-kernel
cache load included); the per-policy figures are measured in this process after one warm-up run.
`conditions` is intercept's episodes/s in calm air and with every operating condition on at once (ALL, the
`all` scenario's settings), measured in the same run, and their ratio (issue 17: at least 0.5).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from functools import partial
from pathlib import Path

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.evaluate import evaluate
from aerosurv_fdm.policies.baselines import BASELINES
from aerosurv_fdm.results import Evaluation
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.base import Episodes
from aerosurv_fdm.world.episodes import draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld

ALL = ("weather.wind_speed_ms=15", "weather.wind_from=random", "weather.turbulence=moderate",
       "sensing.radar_pd=0.7", "sensing.radar_sigma_km=10", "sensing.radar_heading_sigma_deg=10",
       "sensing.radar_period_steps=2", "sensing.radar_latency_steps=1", "sensing.searcher_pd=0.8",
       "comms.command_loss=0.1", "attrition.rate_per_h=0.2")


def measured(m: mission_mod.Mission, policy_name: str, eps: Episodes) -> Evaluation:
    """One policy's evaluation on the kinematic world, after a warm-up run (compilation, caches)."""
    make, policy = partial(KinematicWorld, m), BASELINES[policy_name](m)
    evaluate(make, policy, Sentinel.for_mission(m), eps.take(slice(0, 1000)), 1)
    return evaluate(make, policy, Sentinel.for_mission(m), eps, 1)


def conditions(mission: str, eps: Episodes) -> dict:
    """Intercept's episodes/s in calm air and with ALL, alternated twice (the best of each), and the ratio."""
    calm, degraded = mission_mod.load(mission), mission_mod.load(mission, ALL)
    speed = {"calm": 0.0, "all": 0.0}
    for _ in range(2):
        speed["calm"] = max(speed["calm"], len(eps) / measured(calm, "intercept", eps).wall_s)
        speed["all"] = max(speed["all"], len(eps) / measured(degraded, "intercept", eps).wall_s)
    return {k: round(v) for k, v in speed.items()} | {"ratio": round(speed["all"] / speed["calm"], 3)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=100_000)
    ap.add_argument("--missions", nargs="+", default=["paper-cond2", "flight-cond2"])
    ap.add_argument("--conditions-only", action="store_true", help="only the calm / all-conditions figures")
    args = ap.parse_args()
    eps = draw_episodes(rng(1, "episodes"), args.episodes, 1)
    report: dict = {}
    for mission in args.missions:
        row = report[mission] = {"conditions": conditions(mission, eps)}
        if args.conditions_only:
            continue
        m = mission_mod.load(mission)
        for name in BASELINES:
            res = measured(m, name, eps)
            row[name] = {"episodes_per_s": round(args.episodes / res.wall_s), "wall_s": round(res.wall_s, 3),
                         "success_rate": float(res.rates()["success_rate"])}
        aerosurv = Path(sys.executable).with_name("aerosurv")
        cmd = [str(aerosurv), "evaluate", mission, "--policy", "pursuit", "--episodes", str(args.episodes),
               "--seed", "1", "--json", "--quiet"]
        start = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        row["command_wall_s"] = round(time.perf_counter() - start, 3)
        row["command"] = " ".join(["aerosurv", *cmd[1:]])
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
