"""`aerosurv evaluate MISSION --policy P`: success, reached, escaped and timeout rates over seeded episodes."""

from __future__ import annotations

import argparse
from functools import partial
from pathlib import Path

from aerosurv_fdm.commands.common import (
    RUNS_DIR,
    add_episode_options,
    add_mission_argument,
    emit,
    load_mission,
    non_negative_int,
    plural,
    rates_table,
    seed_of,
)
from aerosurv_fdm.evaluate import evaluate
from aerosurv_fdm.policies.resolve import make_policy
from aerosurv_fdm.progress import Progress
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.backends import BACKENDS, make_world
from aerosurv_fdm.world.episodes import draw_episodes, rng


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("evaluate", help="evaluate a policy on seeded episodes")
    add_mission_argument(p)
    p.add_argument("--policy", required=True, help="random | pursuit | intercept | RUN_DIR | CHECKPOINT")
    p.add_argument("--greedy", action="store_true", help="trained policy: argmax instead of Boltzmann")
    p.add_argument("--backend", choices=BACKENDS, default="kinematic")
    p.add_argument("--plot-episodes", type=non_negative_int, default=0, metavar="K",
                   help="write PNGs of the first K episodes")
    p.add_argument("--out", default=None, help="folder for pictures (default runs/<mission>-eval)")
    add_episode_options(p, episodes=1000)
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    mission = load_mission(args)
    seed = seed_of(args, mission)
    policy = make_policy(args.policy, mission, greedy=args.greedy)
    episodes = draw_episodes(rng(seed, "episodes"), args.episodes)
    progress = Progress(args.episodes, f"evaluate {args.policy}", quiet=args.quiet)
    result = evaluate(partial(make_world, mission, args.backend), policy, Sentinel.for_mission(mission),
                      episodes, seed, record=args.plot_episodes, progress=progress,
                      batch=100_000 if args.backend == "kinematic" else 1)
    progress.close()
    summary = {"mission": mission.name, "policy": args.policy, "backend": args.backend, "seed": seed,
               **result.summary()}
    if args.backend == "jsbsim":  # simulated flight time / wall time, whole episodes (all searchers at once)
        summary["realtime_factor"] = round(float(result.steps.sum()) * mission.dt_h * 3600.0 / result.wall_s, 1)
    text = rates_table({args.policy: summary}, f"mission {mission.name}, seed {seed}, "
                       f"{plural(args.episodes, 'episode')}, {args.backend} world:")
    if args.plot_episodes:
        from aerosurv_fdm.plots import plot_trajectories  # matplotlib only when drawing

        out = args.out or RUNS_DIR / f"{mission.name}-eval"
        paths = plot_trajectories(result.trajectories, mission.detection.radius_km,
                                  Path(out), f"{args.backend}-{args.policy}",
                                  title=f"{mission.name}, {args.backend}, policy {args.policy}")
        summary["plots"] = [str(p) for p in paths]
        text += f"\n{plural(len(paths), 'trajectory picture')} in {out}"
    emit(args, summary, text)
    return 0
