"""`aerosurv evaluate MISSION --policy P`: success, reached, escaped and timeout rates over seeded episodes."""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

from aerosurv_fdm import evaluate
from aerosurv_fdm.commands.common import (
    RUNS_DIR,
    add_episode_options,
    add_mission_argument,
    emit,
    load_mission,
    non_negative_int,
    out_file,
    out_folder,
    plural,
    positive_int,
    rates_table,
    seed_of,
)
from aerosurv_fdm.commands.workers import add_worker_options, workers_of
from aerosurv_fdm.policies.resolve import make_policy
from aerosurv_fdm.progress import Progress
from aerosurv_fdm.world.backends import BACKENDS
from aerosurv_fdm.world.episodes import draw_episodes, rng


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("evaluate", help="evaluate a policy on seeded episodes")
    add_mission_argument(p)
    p.add_argument("--policy", required=True,
                   help="random | pursuit | intercept | encircle | RUN_DIR | CHECKPOINT | module:Name (baselines.md)")
    p.add_argument("--greedy", action="store_true", help="trained policy: argmax instead of Boltzmann")
    p.add_argument("--backend", choices=BACKENDS, default="kinematic")
    p.add_argument("--plot-episodes", type=non_negative_int, default=0, metavar="K",
                   help="write PNGs of the first K episodes")
    p.add_argument("--out", type=out_folder, default=None, help="folder for pictures (default runs/<mission>-eval)")
    p.add_argument("--per-episode", type=out_file, default=None, metavar="CSV",
                   help="write every episode's outcome and steps (episode, outcome, steps) to this CSV")
    add_episode_options(p, episodes=1000)
    add_worker_options(p)
    p.add_argument("--chunk", type=positive_int, default=None, metavar="K",
                   help="episodes per Ray task (default: the fewest that keep Ray's overhead under 5 %%)")
    p.set_defaults(func=main)


def write_per_episode(path: Path, result: evaluate.EvalResult) -> None:
    """One row per episode, in episode order: the record two runs (or two clusters) can be compared by."""
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(("episode", "outcome", "steps"))
        w.writerows((e, evaluate.outcome_name(int(o)), int(t)) for e, (o, t) in enumerate(zip(result.outcomes,
                                                                                              result.steps)))


def main(args: argparse.Namespace) -> int:
    mission = load_mission(args)
    seed = seed_of(args, mission)
    workers = workers_of(args)
    policy = make_policy(args.policy, mission, greedy=args.greedy)
    episodes = draw_episodes(rng(seed, "episodes"), args.episodes)
    task = evaluate.EvalTask(mission, args.backend, policy, episodes, seed, record=args.plot_episodes)
    progress = Progress(args.episodes, f"evaluate {args.policy}", quiet=args.quiet)
    try:
        result, runner = evaluate.run(task, workers, args.chunk, progress)
    finally:
        progress.close()
    summary = {"mission": mission.name, "policy": args.policy, "backend": args.backend, "seed": seed,
               **result.summary()}
    if args.backend == "jsbsim":  # simulated flight time / wall time, whole episodes (all searchers at once)
        summary["realtime_factor"] = round(float(result.steps.sum()) * mission.dt_h * 3600.0 / result.wall_s, 1)
    if result.errors:
        summary["flight_errors"] = {str(i): msg for i, msg in result.errors.items()}
        first = min(result.errors)
        print(f"{plural(len(result.errors), 'episode')} stopped by a flight error (counted as flight_error); "
              f"episode {first}: {result.errors[first]}", file=sys.stderr)
    if workers.uses_ray:
        summary["ray"] = {"workers": workers.count, "address": workers.address or "local",
                          "startup_s": round(runner.startup_s, 3), **runner.placement.summary()}
    text = rates_table({args.policy: summary}, f"mission {mission.name}, seed {seed}, "
                       f"{plural(args.episodes, 'episode')}, {args.backend} world:")
    if args.per_episode:
        write_per_episode(Path(args.per_episode), result)
        summary["per_episode"] = args.per_episode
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
