"""The straight-line reachability yardstick: in how many episodes could any searcher detect the UFV at all?

For each seeded episode the UFV is taken to fly straight from its entry to its destination at its
speed (no evasion); a searcher, from its start position, may fly any course at its speed (no
discrete headings, no turn). The episode counts as reachable when some searcher can be within the
detection radius of the UFV where the mission's rule looks. The paper's rule: at the decision
steps, the UFV's new position, and with `detection.after_searcher_move` also its position before
its move (the searchers' new positions are checked against it). The simultaneous rule (or swept
detection): at any moment of the UFV's flight (the smallest tau >= 0 with |p_ufv(tau) - p_searcher|
= v_s tau + r, the lead-point intercept's own equation, exists within the flight). It ignores the
headings and the evasion, so it is a yardstick of how much room a learner had, not an upper bound. Usage:

    python tools/reachability.py paper-cond2 [--episodes 20000] [--seed 1001] [--set key=value] [--json]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import mission_args  # noqa: E402  (tools/mission_args.py beside this file)

from aerosurv_fdm.errors import run_tool
from aerosurv_fdm.mission import Mission  # noqa: E402
from aerosurv_fdm.policies.baselines import intercept_time  # noqa: E402
from aerosurv_fdm.world.episodes import draw_episodes, initial_truth, rng, searcher_start  # noqa: E402


def reachable(mission: Mission, episodes: int, seed: int) -> np.ndarray:
    """(episodes,) bool: some searcher could reach the UFV's straight path in time (the episodes of `seed`)."""
    start_xy, start_heading = searcher_start(mission)
    truth = initial_truth(draw_episodes(rng(seed, "episodes"), episodes), start_xy, start_heading,
                          mission.area.radius_km)
    path = truth.dest_xy - truth.entry_xy
    length = np.linalg.norm(path, axis=1)
    unit = path / length[:, None]
    ufv_step, searcher_step = mission.ufv.speed_kmh * mission.dt_h, mission.searchers.speed_kmh * mission.dt_h
    steps = np.ceil(length / ufv_step).astype(np.int64)  # the UFV is at its destination after this step
    if mission.failures.timeout:
        steps = np.minimum(steps, mission.failures.t_max)
    r = mission.detection.radius_km
    if mission.detection.rule == "simultaneous" or mission.detection.mode == "swept":
        v = mission.ufv.speed_kmh * unit
        rel = truth.entry_xy[:, None, :] - start_xy[None]  # UFV relative to each searcher at t = 0, (B, n, 2)
        tau = intercept_time(rel[..., 0], rel[..., 1], v[:, None, 0], v[:, None, 1], mission.searchers.speed_kmh, r)
        en_route = tau <= (length / mission.ufv.speed_kmh)[:, None]  # NaN (no root) compares False
        to_dest = np.linalg.norm(truth.dest_xy[:, None] - start_xy[None], axis=2)
        at_dest = to_dest <= (steps * searcher_step)[:, None] + r
        return np.any(en_route | at_dest, axis=1)
    looks = [0, 1] if mission.detection.after_searcher_move else [0]  # UFV moves behind: this step's, the last
    out = np.zeros(episodes, bool)
    for k in range(1, int(steps.max(initial=0)) + 1):
        for back in looks:
            ufv = truth.entry_xy + np.minimum((k - back) * ufv_step, length)[:, None] * unit
            gap = np.linalg.norm(ufv[:, None] - start_xy[None], axis=2).min(axis=1)
            out |= (k <= steps) & (gap <= k * searcher_step + r)
    return out


def share(mission: Mission, episodes: int, seed: int) -> float:
    """The reachable share of the episodes of `seed`."""
    return float(reachable(mission, episodes, seed).mean())


def main() -> None:
    args = mission_args.parser(__doc__, 20000, 1001, "the episodes' root seed (default 1001, the benchmark's)"
                               ).parse_args()
    mission = mission_args.mission(args)
    value = share(mission, args.episodes, args.seed)
    result = {"mission": mission.name, "episodes": args.episodes, "seed": args.seed, "reachable_rate": value}
    print(json.dumps(result) if args.json else f"{mission.name}: {100 * value:.2f} % of {args.episodes} episodes "
          f"(seed {args.seed}) reachable on the UFV's straight path")


if __name__ == "__main__":
    run_tool("reachability", main)
