"""Record, or check against a record, the outcome rates of every preset under every baseline policy.

Why: a refactor or a new mission section must leave every existing mission's numbers exactly as they were.
This runs `aerosurv evaluate MISSION --policy P --episodes N --seed S --json` through the CLI (so it keeps
working whatever moves inside the library) and compares success, reached, escaped, timeout and mean steps.

    .venv/bin/python tools/outcome_snapshot.py --write tests/data/outcomes.json
    .venv/bin/python tools/outcome_snapshot.py --check tests/data/outcomes.json
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

POLICIES = ("random", "pursuit", "intercept")
FIELDS = ("success_rate", "reached_rate", "escaped_rate", "timeout_rate", "mean_steps")
JSBSIM_MISSIONS = ("flight-cond2", "quickstart")


def presets() -> list[str]:
    folder = Path(__file__).resolve().parent.parent / "missions"
    return sorted(p.stem for p in folder.glob("*.yaml"))


def evaluate(mission: str, policy: str, backend: str, episodes: int, seed: int, extra: list[str]) -> dict:
    cmd = [sys.executable, "-m", "aerosurv_fdm.cli", "evaluate", mission, "--policy", policy, "--backend", backend,
           "--episodes", str(episodes), "--seed", str(seed), "--json", "--quiet", *extra]
    out = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if out.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({out.returncode}): {out.stderr.strip()}")
    row = json.loads(out.stdout.strip().splitlines()[-1])
    return {k: row[k] for k in FIELDS}


def snapshot(episodes: int, jsbsim_episodes: int, seed: int, extra: list[str], jsbsim: bool) -> dict:
    rows: dict[str, dict] = {}
    for mission in presets():
        for policy in POLICIES:
            rows[f"kinematic/{mission}/{policy}"] = evaluate(mission, policy, "kinematic", episodes, seed, extra)
    if jsbsim:
        for mission in JSBSIM_MISSIONS:
            for policy in POLICIES:
                rows[f"jsbsim/{mission}/{policy}"] = evaluate(mission, policy, "jsbsim", jsbsim_episodes, seed,
                                                              extra)
    return {"episodes": episodes, "jsbsim_episodes": jsbsim_episodes, "seed": seed, "rows": rows}


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--write", type=Path, help="record the snapshot into this JSON file")
    g.add_argument("--check", type=Path, help="compare with this recorded snapshot; exit 1 on any difference")
    p.add_argument("--episodes", type=int, default=3000)
    p.add_argument("--jsbsim-episodes", type=int, default=12)
    p.add_argument("--seed", type=int, default=11)
    p.add_argument("--no-jsbsim", action="store_true", help="kinematic rows only")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a mission override for every row (neutral settings must change nothing)")
    args = p.parse_args()
    extra = [a for kv in args.set for a in ("--set", kv)]
    if args.write:
        snap = snapshot(args.episodes, args.jsbsim_episodes, args.seed, extra, not args.no_jsbsim)
        args.write.parent.mkdir(parents=True, exist_ok=True)
        args.write.write_text(json.dumps(snap, indent=1, sort_keys=True) + "\n", encoding="utf-8")
        print(f"{len(snap['rows'])} rows written to {args.write}")
        return 0
    ref = json.loads(args.check.read_text(encoding="utf-8"))
    want = ref["rows"] if not args.no_jsbsim else {k: v for k, v in ref["rows"].items() if k.startswith("kinematic")}
    now = snapshot(ref["episodes"], ref["jsbsim_episodes"], ref["seed"], extra,
                   jsbsim=any(k.startswith("jsbsim") for k in want))["rows"]
    bad = [k for k in want if now.get(k) != want[k]]
    for k in bad:
        print(f"DIFFERS {k}: recorded {want[k]}, now {now.get(k)}")
    print(f"{len(want) - len(bad)}/{len(want)} rows identical")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
