"""`aerosurv run [MISSION]`: the quick start's main job.

It trains the mission's policy (resuming a finished or interrupted run in the same folder), then
evaluates it beside the three baselines on the same seeded episodes, draws a few of its episodes
and prints a short summary.
"""

from __future__ import annotations

import argparse
from functools import partial
from pathlib import Path

from aerosurv_fdm.commands.common import add_mission_argument, emit, load_mission, rates_table
from aerosurv_fdm.evaluate import evaluate
from aerosurv_fdm.learn.trainer import Trainer, default_run_dir, with_seed
from aerosurv_fdm.policies.baselines import BASELINES
from aerosurv_fdm.progress import Progress
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.backends import make_world
from aerosurv_fdm.world.base import Outcome
from aerosurv_fdm.world.episodes import draw_episodes, rng


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="train, evaluate and draw a mission (default: missions/quickstart.yaml)")
    add_mission_argument(p, optional=True)
    p.add_argument("--seed", type=int, default=None, help="root seed (default: the mission's seed)")
    p.add_argument("--episodes", type=int, default=None, help="training episodes (default: the mission's plan)")
    p.add_argument("--eval-episodes", type=int, default=5000, help="evaluation episodes per policy")
    p.add_argument("--plot-episodes", type=int, default=3, metavar="K")
    p.add_argument("--fly-episodes", type=int, default=2, help="of the evaluation episodes, fly this many in JSBSim")
    p.add_argument("--out", default=None, help="run folder (default runs/<mission>__s<seed>)")
    p.add_argument("--json", action="store_true", help="print one JSON object as the last stdout line")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    from aerosurv_fdm.plots import plot_trajectories  # matplotlib only when drawing

    mission = with_seed(load_mission(args), args.seed)
    out = Path(args.out) if args.out else default_run_dir(mission)
    bar = Progress(args.episodes or mission.total_episodes, f"train {mission.name}", quiet=args.quiet)
    trainer = Trainer(mission, out, episodes=args.episodes,
                      progress=lambda done, total, s: bar.update(done, f"success {100 * s:5.1f}% (last block)"))
    trained = trainer.run(resume=True)
    bar.close()

    policies = {"trained": trainer.policy(), **{n: cls(mission) for n, cls in BASELINES.items()}}
    episodes = draw_episodes(rng(mission.seed + 1, "episodes"), args.eval_episodes)  # unseen by training
    rows, pictures = {}, []
    for name, policy in policies.items():
        result = evaluate(partial(make_world, mission), policy, Sentinel.for_mission(mission), episodes,
                          mission.seed + 1, record=args.plot_episodes)
        rows[name] = result.summary()
        pictures += plot_trajectories(result.trajectories, mission.detection.radius_km, out / "episodes", name)
    flown = {}
    if args.fly_episodes:
        jsb = evaluate(partial(make_world, mission, "jsbsim"), policies["trained"], Sentinel.for_mission(mission),
                       episodes.take(slice(0, args.fly_episodes)), mission.seed + 1, batch=1,
                       record=args.fly_episodes)
        flown = {"outcomes": [Outcome(o).name.lower() for o in jsb.outcomes], "steps": jsb.steps.tolist(),
                 "wall_s": round(jsb.wall_s, 2)}
        pictures += plot_trajectories(jsb.trajectories, mission.detection.radius_km, out / "episodes", "jsbsim")
    blocks = trained["blocks"]
    text = (f"mission {mission.name}, seed {mission.seed}: trained {trained['episodes']} episodes in "
            f"{trained['wall_s']:.1f} s ({trained['trained_now']} now), eta = {trained['eta']:.4g}\n"
            f"training success per block of {mission.training.block}: first {100 * blocks[0]:.1f} %, "
            f"last {100 * blocks[-1]:.1f} %\n"
            f"evaluation on {args.eval_episodes} new episodes (seed {mission.seed + 1}):\n{rates_table(rows)}\n"
            + (f"JSBSim flights of the first {args.fly_episodes} (trained policy): {', '.join(flown['outcomes'])} "
               f"in {flown['wall_s']} s\n" if flown else "")
            + f"learning curve {out / 'learning_curve.png'}, {len(pictures)} trajectory pictures in "
            f"{out / 'episodes'}")
    emit(args, {"mission": mission.name, "seed": mission.seed, "training": trained, "evaluation": rows, "jsbsim": flown,
                "out": str(out)}, text)
    return 0
