"""The README's leaderboard: run the bench, keep its files in docs/results/, rewrite the README's table.

Usage (from the repository root):
  .venv/bin/python tools/leaderboard.py --policies random,pursuit,intercept,encircle   # bench + README
  .venv/bin/python tools/leaderboard.py --readme-only   # the README table again from docs/results/bench.json

Why: the README's results table is then never typed in: it is `api.leaderboard` of the committed
docs/results/bench.json (tests/test_leaderboard.py recomputes it), and that file is one `aerosurv bench` run,
made at one commit, with every policy on the same episodes. The bench's cells stay in --work (default
runs/leaderboard), so a rerun with one more policy computes only that policy's cells.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from aerosurv_fdm import api  # noqa: E402
from aerosurv_fdm.errors import AerosurvError, run_tool  # noqa: E402
from aerosurv_fdm.progress import Progress  # noqa: E402

RESULTS = ROOT / "docs" / "results"
README = ROOT / "README.md"
START, END = "<!-- leaderboard:start -->", "<!-- leaderboard:end -->"
FILES = ("bench.json", "bench.csv", "report.md", "heatmap.png")


def rewrite(readme: str, block: str) -> str:
    """`readme` with the text between the leaderboard markers replaced by `block`."""
    head, start, rest = readme.partition(START)
    _, end, tail = rest.partition(END)
    if not start or not end:
        raise AerosurvError(f"README.md: no {START} ... {END} markers")
    return f"{head}{START}\n{block}\n{END}{tail}"


def between(readme: str) -> str:
    """The text between the markers (what `rewrite` put there)."""
    return readme.partition(START)[2].partition(END)[0].strip("\n")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--suite", default="paper")
    p.add_argument("--policies", default="random,pursuit,intercept,encircle")
    p.add_argument("--seeds", default="1-3")
    p.add_argument("--episodes", type=int, default=5000)
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--work", type=Path, default=ROOT / "runs" / "leaderboard", help="the bench folder (cells)")
    p.add_argument("--readme-only", action="store_true", help="only rewrite the README from docs/results/")
    args = p.parse_args()
    if not args.readme_only:
        plan = api.plan_bench(args.suite, args.policies, seeds=args.seeds, episodes=args.episodes)
        bar = Progress(plan.total_episodes, f"leaderboard {args.suite}")
        try:
            run = api.run_bench(plan, args.work, args.workers, bar)
        finally:
            bar.close()
        RESULTS.mkdir(parents=True, exist_ok=True)
        for name in FILES:
            shutil.copyfile(args.work / name, RESULTS / name)
        print(f"{run.computed} cells computed, {run.reused} read back, in {run.wall_s:.1f} s", file=sys.stderr)
    bench = json.loads((RESULTS / "bench.json").read_text(encoding="utf-8"))
    README.write_text(rewrite(README.read_text(encoding="utf-8"), api.leaderboard(bench)), encoding="utf-8")
    print(f"README.md table from {RESULTS.relative_to(ROOT) / 'bench.json'}")
    return 0


if __name__ == "__main__":
    run_tool("leaderboard", main)
