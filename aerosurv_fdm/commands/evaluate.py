"""`aerosurv evaluate MISSION --policy P`: success, reached, escaped and timeout rates over seeded episodes."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from aerosurv_fdm import api
from aerosurv_fdm.commands import common
from aerosurv_fdm.commands.workers import add_worker_options, workers_of
from aerosurv_fdm.progress import Progress


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("evaluate", help="evaluate a policy on seeded episodes")
    common.add_mission_argument(p)
    common.add_policy_options(p)
    common.add_ufv_policy_option(p)
    p.add_argument("--backend", choices=api.BACKENDS, default="kinematic")
    p.add_argument("--plot-episodes", type=common.non_negative_int, default=0, metavar="K",
                   help="write PNGs of the first K episodes")
    p.add_argument("--out", type=common.out_folder, default=None,
                   help="folder for pictures (default runs/<mission>-eval)")
    p.add_argument("--per-episode", type=common.out_file, default=None, metavar="CSV",
                   help="write every episode's outcome and steps (episode, outcome, steps) to this CSV")
    common.add_episode_options(p, episodes=1000, seed=common.HELD_OUT)
    add_worker_options(p)
    p.add_argument("--chunk", type=common.positive_int, default=None, metavar="K",
                   help="episodes per Ray task (default: the fewest that keep Ray's overhead under 5 %%)")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    mission = common.load_mission(args)
    workers = workers_of(args)
    progress = Progress(args.episodes, f"evaluate {args.policy}", quiet=args.quiet)
    try:
        result = api.evaluate_policy(mission, args.policy, episodes=args.episodes, seed=args.seed,
                                     backend=args.backend, record=args.plot_episodes, workers=workers,
                                     greedy=args.greedy, chunk=args.chunk, progress=progress,
                                     ufv_policy=args.ufv_policy)
    finally:
        progress.close()
    summary = result.to_dict()
    if args.backend == "jsbsim":  # simulated flight time / wall time, whole episodes (all searchers at once)
        summary["realtime_factor"] = round(float(result.steps.sum()) * mission.dt_h * 3600.0 / result.wall_s, 1)
    if result.errors:
        summary["flight_errors"] = {str(i): msg for i, msg in result.errors.items()}
        first = min(result.errors)
        print(f"{common.plural(len(result.errors), 'episode')} stopped by a flight error (counted as flight_error); "
              f"episode {first}: {result.errors[first]}", file=sys.stderr)
    text = common.rates_table({args.policy: summary}, f"mission {mission.name}, seed {result.seed}, "
                              f"{common.plural(args.episodes, 'episode')}, {args.backend} world:")
    if args.per_episode:
        api.write_per_episode(args.per_episode, result)
        summary["per_episode"] = args.per_episode
    if args.plot_episodes:
        out = Path(args.out or common.RUNS_DIR / f"{mission.name}-eval")
        paths = api.draw_evaluation(result, mission, out, f"{mission.name}, {args.backend}, policy {args.policy}")
        summary["plots"] = [str(p) for p in paths]
        text += f"\n{common.plural(len(paths), 'trajectory picture')} in {out}"
    common.emit(args, summary, text)
    return 0
