"""Pack a finished MAPPO run folder into a shipped team, aerosurv_fdm/pretrained/NAME/, with a measured card.

Why a tool: a card must say what trained the team and how well it plays, and every figure on it must
come from a command. This keeps the actor's weights only (the critic and the optimiser serve training),
writes them with their SHA-256, then evaluates the packed team exactly as a user would
(`aerosurv evaluate MISSION --policy pretrained:NAME --episodes N --seed S`) and writes the outcome rates
with 95 % Wilson intervals on the card. The seed defaults to the mission's held-out seed, which no
training run draws (docs/seeds.md).

Run (after `aerosurv train MISSION --learner mappo --seed 1 --out RUN --json --quiet > RUN.json`):
  .venv/bin/python tools/make_pretrained.py RUN NAME --train-json RUN.json --commit HASH \
      --command "aerosurv train MISSION --learner mappo --seed 1 --out RUN" [--episodes 3000] [--seed S]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))

from compare_backends import wilson  # noqa: E402  (tools/compare_backends.py beside this file)

from aerosurv_fdm import api  # noqa: E402
from aerosurv_fdm.errors import AerosurvError, run_tool  # noqa: E402
from aerosurv_fdm.learn import mappo_checkpoint  # noqa: E402
from aerosurv_fdm.policies.pretrained import CARD, PREFIX, root  # noqa: E402
from aerosurv_fdm.results import RATED  # noqa: E402
from aerosurv_fdm.world.base import Outcome  # noqa: E402

WEIGHTS = "mappo.pt"
KEPT_META = ("mission_hash", "seed", "interface", "architecture", "episodes_done")


def pack(run_dir: Path, folder: Path) -> dict[str, Any]:
    """Write the run's actor (weights and the meta that plays it) into `folder`; the checkpoint's meta."""
    tensors, meta = mappo_checkpoint.load(run_dir)
    actor = {k: v for k, v in tensors["nets"].items() if k.startswith("actor.")}
    folder.mkdir(parents=True, exist_ok=True)
    mappo_checkpoint.save(folder / WEIGHTS, {"nets": actor}, {k: meta[k] for k in KEPT_META})
    return meta


def measured(name: str, mission_name: str, episodes: int, seed: int | None) -> dict[str, Any]:
    """The packed team's evaluation: the command, its seed and episodes, every rate with its interval."""
    mission = api.load_mission(mission_name)
    result = api.evaluate_policy(mission, f"{PREFIX}{name}", episodes=episodes, seed=seed, greedy=True)
    rates: dict[str, Any] = {}
    for outcome in RATED:
        k = int((result.outcomes == outcome).sum())
        lo, hi = wilson(k, result.episodes)
        rates[outcome.label] = {"rate": round(k / result.episodes, 5), "wilson95": [round(lo, 5), round(hi, 5)]}
    hits = result.outcomes == Outcome.SUCCESS
    steps = float(result.steps[hits].mean()) if hits.any() else None
    return {"command": f"aerosurv evaluate {mission_name} --policy {PREFIX}{name} --episodes {episodes} "
                       f"--seed {result.seed} --json",
            "backend": "kinematic", "seed": result.seed, "episodes": result.episodes, **rates,
            "mean_steps_to_detection": None if steps is None else round(steps, 3)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir", type=Path)
    ap.add_argument("name")
    ap.add_argument("--train-json", type=Path, required=True, help="the last stdout line of `aerosurv train --json`")
    ap.add_argument("--command", required=True, help="the exact `aerosurv train ...` command that made RUN_DIR")
    ap.add_argument("--commit", required=True, help="`git rev-parse HEAD` of the code that trained it")
    ap.add_argument("--mission", default=None, help="preset it is evaluated on (default: the run's mission name)")
    ap.add_argument("--episodes", type=int, default=3000)
    ap.add_argument("--seed", type=int, default=None, help="evaluation root seed (default: the held-out seed)")
    ap.add_argument("--note", default="", help="a sentence for the card (e.g. which seeds were tried)")
    args = ap.parse_args()
    trained = json.loads(args.train_json.read_text().strip().splitlines()[-1])
    mission_name = args.mission or yaml.safe_load((args.run_dir / "mission.yaml").read_text())["name"]
    folder = root() / args.name
    api.load_mission(mission_name)  # a wrong --mission is refused before anything is written
    if (folder / CARD).exists():
        raise AerosurvError(f"{folder / CARD} exists; remove the folder to pack {args.name!r} again")
    meta = pack(args.run_dir, folder)
    card: dict[str, Any] = {
        "name": args.name, "mission": mission_name, "mission_hash": meta["mission_hash"], "learner": "mappo",
        "command": args.command, "commit": args.commit, "weights": WEIGHTS,
        "sha256": hashlib.sha256((folder / WEIGHTS).read_bytes()).hexdigest(), "greedy": True,
        "evaluation": "pending",  # measured below, through the card: the team must load to be evaluated
        "training": {"wall_s": round(float(trained["wall_s"]), 1), "cpu_s": round(float(trained["cpu_s"]), 1),
                     "episodes": int(meta["episodes_done"]),
                     "seed": int(meta["seed"]),
                     "machine": "2 cores shared with other jobs; one torch thread (the trainer's own)"},
    }
    (folder / CARD).write_text(yaml.safe_dump(card, sort_keys=False))
    try:
        card["evaluation"] = measured(args.name, mission_name, args.episodes, args.seed)
    except BaseException:
        (folder / CARD).unlink()  # no half-made team: the next run packs it again
        raise
    if args.note:
        card["note"] = args.note
    (folder / CARD).write_text(yaml.safe_dump(card, sort_keys=False, width=200))
    print(yaml.safe_dump(card["evaluation"], sort_keys=False, width=200), end="")
    return 0


if __name__ == "__main__":
    run_tool("make_pretrained", main)
