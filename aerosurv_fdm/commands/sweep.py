"""`aerosurv sweep MISSION --seeds 1-5 [--grid key=v1,v2 ...]`: a training run per (grid point, seed), then a table.

Every run gets its own folder under --out (default runs/sweep-<mission>), is trained, then evaluated on
new episodes; the table (sweep.csv, sweep.json, printed) gives success, reached, escaped and timeout, the
mean and min-max over seeds, per grid point, and learning_curves.png draws them. Rerunning the same
command skips finished runs and resumes interrupted ones from their checkpoints.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from aerosurv_fdm import api
from aerosurv_fdm.commands import common
from aerosurv_fdm.commands.train import add_learner_option
from aerosurv_fdm.commands.workers import add_worker_options, workers_of
from aerosurv_fdm.errors import Interrupted
from aerosurv_fdm.progress import Progress


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("sweep", help="train and evaluate a mission over seeds (and a grid of settings); a table")
    common.add_mission_argument(p)
    p.add_argument("--seeds", type=str, default="1-3", help="root seeds: 1-5, 1,4,7 or 3 (default 1-3)")
    p.add_argument("--grid", action="append", default=[], metavar="KEY=V1,V2",
                   help="a mission field and the values to try, e.g. learner.eta=0.5,1 (repeatable: every "
                        "combination is run)")
    add_learner_option(p)
    p.add_argument("--episodes", type=common.positive_int, default=None,
                   help="training episodes per run (default: the mission's plan)")
    p.add_argument("--eval-episodes", type=common.non_negative_int, default=5000,
                   help="evaluation episodes per trained run, on new episodes (default 5000; 0: none)")
    p.add_argument("--out", type=common.out_folder, default=None, help="sweep folder (default runs/sweep-<mission>)")
    p.add_argument("--json", action="store_true", help="print one JSON object as the last stdout line")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no line per run")
    add_worker_options(p, "training runs")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    workers = workers_of(args)
    overrides = (*args.overrides, *([f"training.learner={args.learner}"] if args.learner else ()))
    name = api.load_mission(args.mission, overrides).name
    out = Path(args.out) if args.out else common.RUNS_DIR / f"sweep-{name}"
    runs = api.plan_sweep(args.mission, overrides, args.seeds, args.grid, out, args.episodes, args.eval_episodes)
    bar = Progress(sum(r.planned for r in runs), f"sweep {name}", quiet=args.quiet)
    records = []
    try:
        for run, record in zip(runs, api.run_sweep(runs, workers, bar)):
            records.append(record)
            if not args.quiet:
                ev = record["evaluation"]
                score = f"evaluation success {100 * ev['success']:.1f} %" if ev else \
                    f"final block success {100 * record['final_block']['success']:.1f} %"
                print(f"\r{run.label}, seed {run.mission.seed}: {record['status']}, {score} ({run.run_dir})",
                      file=sys.stderr, flush=True)
    except KeyboardInterrupt:
        bar.close()
        print(f"aerosurv sweep: {len(records)} of {len(runs)} runs done; the finished runs are kept and a rerun "
              "continues the others from their checkpoints", file=sys.stderr)
        raise Interrupted(common.resume_command(args, out)) from None
    bar.close()
    summary, text = api.write_sweep_report(out, runs, records, args.seeds, args.grid, args.eval_episodes)
    common.emit(args, summary, text)
    return 0
