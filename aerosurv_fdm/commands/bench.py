"""`aerosurv bench SUITE --policies P1,P2 [--seeds 1-3] [--episodes N] --out DIR`: every policy on the same
seeded episodes of every scenario of a suite; bench.csv, bench.json, report.md and heatmap.png in DIR.

Each (policy, scenario, seed) cell is stored in DIR/cells/ as it finishes; rerunning the same command after
Ctrl-C (or a crash) computes only the missing cells and writes the same files.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from aerosurv_fdm import api
from aerosurv_fdm.commands import common
from aerosurv_fdm.commands.workers import add_worker_options, workers_of
from aerosurv_fdm.progress import Progress


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench", help="benchmark policies on a suite of scenarios, with intervals; a report")
    p.add_argument("suite", help=f"a suite YAML file or a shipped suite ({', '.join(api.bench_suites())})")
    p.add_argument("--policies", required=True, metavar="P1,P2,...",
                   help="comma-separated policies, each as `evaluate --policy` takes it")
    p.add_argument("--seeds", default="1-3",
                   help="bench seeds: 1-3, 1,4,7 or 3 (default 1-3); seed s draws the episodes `evaluate` draws "
                        "for a mission seeded s (docs/bench.md)")
    p.add_argument("--episodes", type=common.positive_int, default=None,
                   help="episodes per cell (default: the suite's, else 1000)")
    p.add_argument("--backend", choices=api.BACKENDS, default=None, help="world (default: the suite's, else kinematic)")
    p.add_argument("--out", type=common.out_folder, default=None, help="bench folder (default runs/bench-<suite>)")
    common.add_ufv_policy_option(p)
    common.add_output_options(p)
    add_worker_options(p, "cells")
    p.set_defaults(func=main)


def main(args: argparse.Namespace) -> int:
    workers = workers_of(args)
    plan = api.plan_bench(args.suite, args.policies, seeds=args.seeds, episodes=args.episodes, backend=args.backend,
                          ufv_policy=args.ufv_policy)
    out = Path(args.out) if args.out else common.RUNS_DIR / f"bench-{plan.suite.name}"
    bar = Progress(plan.total_episodes, f"bench {plan.suite.name}", quiet=args.quiet)
    try:
        with common.resumable(args, out):
            result = api.run_bench(plan, out, workers, bar)
    finally:
        bar.close()
    summary = result.to_dict()
    if not plan.suite.scenarios:
        print(f"suite {plan.suite.name}: no scenarios here (it matched no mission): not applicable", file=sys.stderr)
    text = (f"suite {plan.suite.name}: {common.plural(len(plan.cells), 'cell')} ({result.computed} computed, "
            f"{result.reused} read back, {result.not_applicable} not applicable) in {result.wall_s:.1f} s; "
            f"report in {out / 'report.md'}\n\n{api.bench_table(result.bench)}")
    common.emit(args, summary, text)
    return 0
