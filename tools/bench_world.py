"""Benchmark of the kinematic world: episodes/s of each baseline, and the issue's 100 000-episode command.

Run: .venv/bin/python tools/bench_world.py [--episodes 100000] [--missions paper-cond2 flight-cond2]
The command timing is the wall time of a fresh `aerosurv evaluate` process (imports and compiled-kernel
cache load included); the per-policy figures are measured in this process after one warm-up run.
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
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.episodes import draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=100_000)
    ap.add_argument("--missions", nargs="+", default=["paper-cond2", "flight-cond2"])
    args = ap.parse_args()
    eps = draw_episodes(rng(1, "episodes"), args.episodes)
    report: dict = {}
    for mission in args.missions:
        m = mission_mod.load(mission)
        row = report[mission] = {}
        make = partial(KinematicWorld, m)
        for name, cls in BASELINES.items():
            policy = cls(m)
            evaluate(make, policy, Sentinel.for_mission(m), eps.take(slice(0, 1000)), 1)
            res = evaluate(make, policy, Sentinel.for_mission(m), eps, 1)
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
