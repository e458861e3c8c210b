"""`aerosurv run [MISSION]`: the quick start's main job on the default mission.

It evaluates the three baselines on the same seeded episodes, draws a few of them and prints
a short summary.
"""

from __future__ import annotations

import argparse
from functools import partial

from aerosurv_fdm.commands.common import (
    RUNS_DIR,
    add_episode_options,
    add_mission_argument,
    emit,
    load_mission,
    rates_table,
    seed_of,
)
from aerosurv_fdm.evaluate import evaluate
from aerosurv_fdm.policies.baselines import BASELINES
from aerosurv_fdm.progress import Progress
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.backends import make_world
from aerosurv_fdm.world.episodes import draw_episodes, rng


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="the main job on a mission (default: missions/quickstart.yaml)")
    add_mission_argument(p, optional=True)
    p.add_argument("--plot-episodes", type=int, default=3, metavar="K")
    add_episode_options(p, episodes=20_000)
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    mission = load_mission(args)
    seed = seed_of(args, mission)
    out = RUNS_DIR / f"{mission.name}__s{seed}"
    episodes = draw_episodes(rng(seed, "episodes"), args.episodes)
    from aerosurv_fdm.plots import plot_trajectories  # matplotlib only when drawing

    rows, pictures = {}, []
    for name, cls in BASELINES.items():
        progress = Progress(args.episodes, f"baseline {name}", quiet=args.quiet)
        result = evaluate(partial(make_world, mission), cls(mission), Sentinel.for_mission(mission), episodes,
                          rng(seed, "policy"), record=args.plot_episodes, progress=progress)
        progress.close()
        rows[name] = result.summary()
        pictures += plot_trajectories(result.trajectories, mission.detection.radius_km, out / "baselines", name)
    text = (f"mission {mission.name}, seed {seed}, {args.episodes} episodes per policy\n"
            f"{rates_table(rows)}\n{len(pictures)} trajectory pictures in {out / 'baselines'}")
    emit(args, {"mission": mission.name, "seed": seed, "baselines": rows, "out": str(out)}, text)
    return 0
