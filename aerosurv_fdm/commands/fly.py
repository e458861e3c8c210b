"""`aerosurv fly MISSION --policy P`: fly episodes, log every searcher, draw the flight over the kinematic model's.

Why: the sim-to-sim numbers say how often the outcome changes; this shows one flight in detail. Per
episode it writes a CSV per searcher (time, lat, lon, alt, TAS, track, bank at every sample) and a
PNG with the flown tracks drawn over the kinematic model's tracks for the same episode and policy,
and on request the flight files (--acmi, --kml, --html). Without MAVLink options the episodes fly
directly on --backend (JSBSim by default, through evaluate(), in-process or on Ray workers with
--workers N; kinematic: the kinematic world itself, logged at every decision point); any MAVLink
option flies them through the fleet (commands/fly_mavlink.py). The work is the library's (flylog.py).
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path

from aerosurv_fdm import api
from aerosurv_fdm.commands import common, fly_mavlink
from aerosurv_fdm.commands.common import (
    HELD_OUT,
    RUNS_DIR,
    add_episode_options,
    add_mission_argument,
    emit,
    load_mission,
    out_folder,
    plural,
    seed_of,
)
from aerosurv_fdm.commands.flight_files import add_flight_file_options, files_of
from aerosurv_fdm.commands.workers import add_worker_options, workers_of
from aerosurv_fdm.errors import AerosurvError

WORLD_NAMES = {"jsbsim": "JSBSim", "kinematic": "the kinematic world"}


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("fly", help="fly episodes in JSBSim: per-searcher CSV logs, JSBSim-vs-kinematic PNGs, "
                                        "flight files (--acmi, --kml, --html)")
    add_mission_argument(p)
    p.add_argument("--policy", required=True,
                   help="random | pursuit | intercept | encircle | RUN_DIR | CHECKPOINT | module:Name (baselines.md)")
    p.add_argument("--greedy", action="store_true", help="trained policy: argmax instead of Boltzmann")
    common.add_ufv_policy_option(p)
    p.add_argument("--out", type=out_folder, default=None, help="output folder (default runs/<mission>-fly)")
    add_episode_options(p, episodes=1, seed=HELD_OUT)
    add_worker_options(p)
    add_flight_file_options(p)
    fly_mavlink.add_arguments(p)
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    mission = load_mission(args)
    seed = seed_of(args, mission)
    workers = workers_of(args)
    if fly_mavlink.wants_mavlink(args):
        if args.ufv_policy:
            raise AerosurvError("--ufv-policy flies direct episodes only (no MAVLink options): the fleet's "
                                "UFV follows the force law")
        if workers.uses_ray:
            raise AerosurvError("--workers N > 1 flies plain JSBSim episodes only: a MAVLink session (--gcs, "
                                "--guidance, --tlog, --speed, --pilot-link, ...) stays one process")
        emit(args, *fly_mavlink.run_command(args, mission, seed))
        return 0
    if workers.uses_ray and args.backend != "jsbsim":
        raise AerosurvError("--workers N > 1 flies JSBSim episodes only (the kinematic world is fast in one process)")
    out = Path(args.out) if args.out else RUNS_DIR / f"{mission.name}-fly"
    policy = api.make_policy(args.policy, mission, greedy=args.greedy)
    files = files_of(args, mission, f"{mission.name}, policy {args.policy}")
    world = WORLD_NAMES[args.backend]

    def progress(f: api.FlownEpisode) -> None:
        if not args.quiet:
            print(f"episode {f.episode + 1}/{args.episodes}: {world} {f.outcome} after {f.steps} steps, kinematic "
                  f"{f.kinematic_outcome} after {f.kinematic_steps}" + (f" ({f.error})" if f.error else ""),
                  file=sys.stderr, flush=True)

    flown, runner = api.fly_logged(mission, policy, backend=args.backend, episodes=args.episodes, seed=seed,
                                   workers=workers, out=out, files=files, on_episode=progress,
                                   name=args.policy, ufv_policy=args.ufv_policy)
    counts = Counter(f.outcome for f in flown)
    text = (f"flew {plural(len(flown), 'episode')} of {mission.name} (seed {seed}) in {world} with policy "
            f"{args.policy}: " + ", ".join(f"{v} {k}" for k, v in sorted(counts.items()))
            + f"; CSV logs and pictures in {out}" + (f"; flight files {', '.join(map(str, files.paths))}"
                                                     if files else ""))
    summary = {"mission": mission.name, "policy": args.policy, "seed": seed, "episodes": [f.to_dict() for f in flown]}
    if files:
        summary["flight_files"] = [str(p) for p in files.paths]
    if workers.uses_ray:
        summary["ray"] = {"workers": workers.count, "address": workers.address or "local",
                          "startup_s": round(runner.startup_s, 3), **runner.placement.summary()}
    emit(args, summary, text)
    return 0
