"""The omniscient-rollout yardstick: how much could a team with the whole truth and a perfect model add to a policy?

Why: a learned team short of a bar may be short of the geometry, not of training. This tool plays each seeded
episode with a rollout planner built on a base policy (a rule or a trained team): at every decision step it
tries every joint action of the team (5^3 = 125 for three searchers) on an exact copy of the kinematic world,
lets the base policy fly each copy to its end, and takes the joint action whose copy ends in the earliest
detection (the base policy's own action when it does as well). The copies know what no policy may know (the
UFV's destination, hence its whole force-law future), so the result is what full information and one step of
exact lookahead add to the base policy; by the rollout property it never does worse than the base policy itself.
The force-law UFV only, and a perfect radar: every chance of wind, turbulence, lost commands, missed
detections and lost searchers is a function of (seed, episode, step, searcher), so a copy meets the very same
ones (and knows them in advance), but a radar track is the sentinel's memory, which a copy cannot share. Run
(figures quoted in docs/mappo.md and docs/scenarios.md):

  .venv/bin/python tools/headroom.py flight-cond2 --policy intercept --episodes 3000 --seed 4294967297
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import mission_args  # noqa: E402  (tools/mission_args.py and tools/rates.py beside this file)
from rates import rate, shown  # noqa: E402

from aerosurv_fdm.errors import AerosurvError, run_tool  # noqa: E402
from aerosurv_fdm.evaluate import evaluate  # noqa: E402
from aerosurv_fdm.mission import Mission  # noqa: E402
from aerosurv_fdm.policies import Policy  # noqa: E402
from aerosurv_fdm.policies.resolve import make_policy  # noqa: E402
from aerosurv_fdm.sentinel import Sentinel  # noqa: E402
from aerosurv_fdm.world.base import Episodes, Outcome  # noqa: E402
from aerosurv_fdm.world.episodes import decision_uniforms, draw_episodes, rng  # noqa: E402
from aerosurv_fdm.world.kinematic import KinematicWorld  # noqa: E402

ROWS = 400  # episodes whose candidate copies run in one batch (400 x 125 copies)


class Planner:
    """The rollout planner over `policy` on `mission`'s kinematic world (seed: the policy's draws)."""

    def __init__(self, mission: Mission, policy: Policy, seed: int) -> None:
        self.sentinel = Sentinel.for_mission(mission)
        if self.sentinel.radar.active:
            raise AerosurvError(f"{mission.name}'s radar keeps a track (sensing.radar_*): a copy of its world "
                                "would not see what the original sees")
        if callable(getattr(policy, "reset", None)):
            raise AerosurvError("the base policy keeps memory, and a copy of the world cannot copy it")
        self.mission, self.policy, self.seed = mission, policy, seed
        self.shape = (len(mission.actions.deltas_deg),) * mission.searchers.count  # actions per searcher
        self.joint = np.array(list(itertools.product(*map(range, self.shape))), dtype=np.int64)  # (J, n), row-major

    def act(self, world: KinematicWorld, episodes: Episodes) -> np.ndarray:
        """The base policy's actions, or where a copy shows an earlier detection, that copy's first action
        (`episodes`: the batch the world was reset with; the copies start from it)."""
        tr = world.truth
        chosen = self.policy.act(self.sentinel.observe(tr), decision_uniforms(self.seed, tr.episode_index, tr.t,
                                                                               self.joint.shape[1]))
        running = np.flatnonzero(tr.running)
        for lo in range(0, len(running), ROWS):
            rows = running[lo:lo + ROWS]
            ends = self._copies_end(world, episodes.take(rows), rows)
            own = np.ravel_multi_index(tuple(chosen[rows].T), self.shape)  # the base action's row of `joint`
            best = ends.argmin(axis=1)
            better = ends[np.arange(len(rows)), best] < ends[np.arange(len(rows)), own]
            chosen[rows[better]] = self.joint[best[better]]
        return chosen

    def _copies_end(self, world: KinematicWorld, episodes: Episodes, rows: np.ndarray) -> np.ndarray:
        """(len(rows), J): the step of each copy's detection after its joint action (inf when not detected)."""
        j = len(self.joint)
        copy = KinematicWorld(self.mission, world.radius_km)
        copy.reset(episodes.take(np.repeat(np.arange(len(rows)), j)))
        for f in dataclasses.fields(world.truth):
            value = getattr(world.truth, f.name)
            if isinstance(value, np.ndarray):
                getattr(copy.truth, f.name)[...] = np.repeat(value[rows], j, axis=0)
        for name, value in world.conditions._asdict().items():
            if isinstance(value, np.ndarray) and name != "alive":  # alive is the truth's own array, copied above
                getattr(copy.conditions, name)[...] = np.repeat(value[rows], j, axis=0)
        tr = copy.step(np.tile(self.joint, (len(rows), 1)))
        finish(copy, self.policy, self.sentinel, self.seed)
        return np.where(tr.outcome == Outcome.SUCCESS, tr.t, np.inf).reshape(len(rows), j)


def finish(world: KinematicWorld, policy: Policy, sentinel: Sentinel, seed: int) -> None:
    """Fly every running episode of `world` to its end with `policy`."""
    tr = world.truth
    while tr.running.any():
        tr = world.step(policy.act(sentinel.observe(tr), decision_uniforms(seed, tr.episode_index, tr.t,
                                                                           tr.searcher_heading.shape[1])))


def outcomes(mission: Mission, policy: Policy, episodes: Episodes, seed: int, planned: bool) -> np.ndarray:
    """(episodes,) Outcome codes of the base policy alone, or of the rollout planner over it."""
    if not planned:
        return evaluate(lambda: KinematicWorld(mission), policy, Sentinel.for_mission(mission), episodes, seed).outcomes
    world = KinematicWorld(mission)
    world.reset(episodes)
    planner = Planner(mission, policy, seed)
    while world.truth.running.any():
        world.step(planner.act(world, episodes))
    return world.truth.outcome.copy()


def main() -> int:
    p = mission_args.parser(__doc__, 3000, 4294967297, "the episodes' root seed")
    p.add_argument("--policy", default="intercept", help="the base policy: a rule or a run folder (greedy)")
    args = p.parse_args()
    mission = mission_args.mission(args)
    policy = make_policy(args.policy, mission, greedy=True)
    episodes = draw_episodes(rng(args.seed, "episodes"), args.episodes, args.seed)
    result = {"mission": mission.name, "policy": args.policy, "episodes": args.episodes, "seed": args.seed}
    for key, planned in (("base", False), ("rollout", True)):
        result[key] = rate(outcomes(mission, policy, episodes, args.seed, planned) == Outcome.SUCCESS)
    line = (f"{mission.name}, {args.policy}: {shown(result['base'])} alone, {shown(result['rollout'])} with the "
            f"omniscient one-step rollout ({args.episodes} episodes, seed {args.seed})")
    print(json.dumps(result) if args.json else line)
    return 0


if __name__ == "__main__":
    run_tool("headroom", main)
