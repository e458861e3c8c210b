"""`aerosurv run [MISSION]`: the quick start's main job, `pipeline.run_pipeline` on the command line.

It trains the mission's policy (resuming a finished or interrupted run in the same folder), then
evaluates it beside the three baselines on the same seeded episodes, flies a few of them in JSBSim,
draws a few and prints a short summary.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from aerosurv_fdm import api
from aerosurv_fdm.commands import common
from aerosurv_fdm.commands.workers import add_worker_options, workers_of
from aerosurv_fdm.progress import Progress


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="train, evaluate, fly and draw a mission (default: quickstart)")
    common.add_mission_argument(p, optional=True)
    common.add_seed_option(p)
    p.add_argument("--episodes", type=common.positive_int, default=None,
                   help="training episodes (default: the mission's plan)")
    p.add_argument("--eval-episodes", type=common.positive_int, default=5000,
                   help="evaluation episodes per policy (default 5000)")
    p.add_argument("--plot-episodes", type=common.non_negative_int, default=3, metavar="K",
                   help="draw the first K evaluation episodes of every policy (default 3)")
    p.add_argument("--fly-episodes", type=common.non_negative_int, default=2,
                   help="of the evaluation episodes, fly this many in JSBSim (default 2)")
    p.add_argument("--out", type=common.out_folder, default=None, help="run folder (default runs/<mission>__s<seed>)")
    common.add_output_options(p)
    add_worker_options(p, "the evaluation episodes")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    mission = api.with_seed(common.load_mission(args), args.seed)
    out = Path(args.out) if args.out else api.default_run_dir(mission)
    workers = workers_of(args)
    bar: Progress | None = None

    def progress(done: int, total: int, success: float) -> None:
        nonlocal bar  # made at the first block: the learner knows its plan's length
        bar = bar or Progress(total, f"train {mission.name} ({mission.training.learner})", quiet=args.quiet)
        bar.update(done, f"success {100 * success:5.1f}% (last block)")

    with common.resumable(args, out):
        result = api.run_pipeline(mission, out, episodes=args.episodes, eval_episodes=args.eval_episodes,
                                  plot_episodes=args.plot_episodes, fly_episodes=args.fly_episodes,
                                  progress=progress, workers=workers)
    if bar is not None:
        bar.close()
    common.emit(args, result.to_dict(), summary_text(result))
    return 0


def summary_text(result: Any) -> str:
    """The run in a few lines: what training did, the evaluation table, the flights, where the pictures are."""
    t = result.training
    if t.trained_now:
        training = (f"trained {common.plural(t.trained_now, 'episode')} in {t.wall_s:.2f} s "
                    f"({t.episodes_per_s:,.0f} episodes/s)")
        if t.trained_now < t.episodes:
            training += (f", continuing the {common.plural(t.episodes - t.trained_now, 'episode')} "
                         "already in the folder")
    else:
        training = f"already complete ({common.plural(t.episodes, 'episode')}), nothing trained now"
    blocks = t.block_success
    evaluated = next(iter(result.evaluations.values())).episodes
    lines = [f"mission {result.mission}, seed {result.seed}, run folder {result.run_dir}",
             f"training ({t.learner}): {training}" + ("" if t.eta is None else f"; eta = {t.eta:.4g}"),
             f"training success per block: first {100 * blocks[0]:.1f} %, last {100 * blocks[-1]:.1f} %",
             common.rates_table({name: ev.to_dict() for name, ev in result.evaluations.items()},
                                f"evaluation on {common.plural(evaluated, 'new episode')} "
                                f"of {result.mission} (seed {result.eval_seed}), kinematic world:")]
    if result.flights is not None:
        f = result.flights
        lines.append(f"JSBSim, trained policy, the first {common.plural(f.episodes, 'evaluation episode')}: "
                     f"{', '.join(f.outcome_names)} ({f.wall_s:.1f} s)")
    where = f"{common.plural(len(result.pictures), 'trajectory picture')} in {result.run_dir / 'episodes'}"
    curve = f"learning curve {result.learning_curve}; " if result.learning_curve else ""
    lines.append(curve + where)
    return "\n".join(lines)
