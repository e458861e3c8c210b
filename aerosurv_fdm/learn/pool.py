"""`aerosurv train MISSION --opponents pool`: a MAPPO team trained against a growing pool of evaders.

Why fictitious self-play: a team trained against the force law alone is beaten by an evader that learns
(docs/robust.md); training it against one best response only teaches it that one. So the phases alternate
(the schedule is the mission's `pool:` section): team phase 0 is MAPPO against the force law; round k
then trains evader k, a fresh best response to the team as it is evaluated (greedy), and team phase k
continues the same MAPPO run against the pool (the force law on a share of the episodes, evaders 1..k
equally on the rest: `evasion.pool`). The step size and the entropy bonus anneal once, over all team phases.

The run folder is a MAPPO run folder (mappo.pt, metrics.csv: `--policy RUN` flies the robust team) plus
evaders/<k>/ (each an evader run folder: `--ufv-policy RUN/evaders/k`) and pool.json, the schedule and
the phases finished, rewritten atomically after each phase. Every phase is itself resumable, so a run
killed at any moment and resumed with --resume replays the rest of its phase and goes on to the very
result an uninterrupted run gives.
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from aerosurv_fdm.evasion.pool import PoolEvader
from aerosurv_fdm.learn import mappo_checkpoint
from aerosurv_fdm.learn.evader import EvaderConfig, EvaderTrainer
from aerosurv_fdm.learn.evader_policy import load_evader
from aerosurv_fdm.learn.mappo import MappoTrainer
from aerosurv_fdm.learn.mappo_policy import load_policy
from aerosurv_fdm.learn.run_folder import RunError, TrainingSummary
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.storage import atomic_write_text

STATE_FILE = "pool.json"
EVADERS = "evaders"
OPPONENTS = "pool"  # the team checkpoint's `opponents`: a plain `aerosurv train --resume` refuses the folder
_EVADER_SEED_STREAM = 301  # SeedSequence spawn key of each evader phase's seed


def phases(rounds: int) -> list[str]:
    """The phases in order: team-0, evader-1, team-1, ..., evader-R, team-R."""
    return ["team-0", *(f"{side}-{k}" for k in range(1, rounds + 1) for side in ("evader", "team"))]


def evader_seed(seed: int, k: int) -> int:
    """The root seed of evader phase k: its own episodes and initial weights, the same on every resume."""
    return int(np.random.SeedSequence(seed, spawn_key=(_EVADER_SEED_STREAM, k)).generate_state(1)[0])


class PoolTrainer:
    """Runs the phases of a pool schedule into one run folder (see the module docstring)."""

    def __init__(self, mission: Mission, run_dir: Path, progress: Callable[[int, int, float], None] | None = None,
                 device: str = "cpu") -> None:
        self.mission, self.run_dir, self.progress, self.device = mission, Path(run_dir), progress, device
        cfg = mission.pool
        self.team_plan = [mission.mappo.episodes + k * cfg.team_episodes for k in range(cfg.rounds + 1)]
        self.total = self.team_plan[-1] + cfg.rounds * cfg.evader_episodes  # team and evader episodes, all phases

    def intro(self) -> str | None:
        """Nothing to say before training."""
        return None

    @property
    def state_file(self) -> Path:
        return self.run_dir / STATE_FILE

    def _state(self) -> dict[str, Any]:
        return {"schedule": dataclasses.asdict(self.mission.pool), "first_team_episodes": self.mission.mappo.episodes,
                "seed": self.mission.seed}

    def _begin(self, resume: bool) -> list[str]:
        """The phases already finished; refuses a folder that is not this pool run's (or not to be resumed)."""
        if not self.state_file.is_file():
            if mappo_checkpoint.file_of(self.run_dir).exists():
                raise RunError(f"{self.run_dir} holds a MAPPO run trained against the force law, not a pool run; "
                               "choose another --out")
            self.run_dir.mkdir(parents=True, exist_ok=True)
            self._record([])
            return []
        if not resume:
            raise RunError(f"{self.run_dir} already holds a run; pass --resume or choose another --out")
        try:
            saved = json.loads(self.state_file.read_text(encoding="utf-8"))
            done = list(saved["done"])
            # pool runs from before `pool.if_blocked` trained their evaders as "either"
            saved["schedule"] = {"if_blocked": "either", **saved["schedule"]}
        except (OSError, ValueError, KeyError, TypeError) as exc:
            raise RunError(f"{self.state_file}: not a readable pool state ({exc})") from None
        if {k: saved.get(k) for k in self._state()} != self._state():
            raise RunError(f"{self.state_file}: a pool run of another schedule, budget or seed; choose another --out")
        return done

    def _record(self, done: list[str]) -> None:
        atomic_write_text(self.state_file, json.dumps({**self._state(), "done": done}, indent=1) + "\n")

    def run(self, resume: bool = False) -> TrainingSummary:
        """Every phase not finished yet, in order (each resuming its own checkpoint); a summary of the team."""
        done = self._begin(resume)
        started, cpu = time.perf_counter(), time.process_time()
        trained, summary, plan = 0, None, phases(self.mission.pool.rounds)
        for phase in plan:
            if phase in done and phase != plan[-1]:  # the last phase runs (or finds nothing left) for the summary
                continue
            side, k = phase.split("-")
            summary = self._team(int(k)) if side == "team" else self._evader(int(k))
            trained += summary.trained_now
            if phase not in done:
                done.append(phase)
                self._record(done)
        assert summary is not None  # the last phase is a team phase
        return dataclasses.replace(summary, trained_now=trained, wall_s=round(time.perf_counter() - started, 3),
                                   cpu_s=round(time.process_time() - cpu, 3), learner="mappo-pool",
                                   details={**summary.details, "phases": done, "evaders": self.mission.pool.rounds,
                                            "episodes_all_phases": self.total})

    def _report(self, before: int, first: int) -> Callable[[int, int, float], None] | None:
        """The progress callback of a phase whose episodes `first`.. count from `before` in the whole run."""
        if self.progress is None:
            return None
        progress = self.progress
        return lambda stop, _total, rate: progress(before + stop - first, self.total, rate)

    def _team(self, k: int) -> TrainingSummary:
        cfg = self.mission.pool
        evaders = [load_evader(self.run_dir / EVADERS / str(j)) for j in range(1, k + 1)]
        first = self.team_plan[k - 1] if k else 0
        before = first + k * cfg.evader_episodes
        trainer = MappoTrainer(self.mission, self.run_dir, episodes=self.team_plan[k],
                               progress=self._report(before, first), device=self.device, opponents=OPPONENTS,
                               evader=PoolEvader(evaders, cfg.force_law_share) if evaders else None,
                               horizon=self.team_plan[-1])
        return trainer.run(resume=k > 0 or mappo_checkpoint.file_of(self.run_dir).exists())

    def _evader(self, k: int) -> TrainingSummary:
        cfg = self.mission.pool
        mission = dataclasses.replace(self.mission, seed=evader_seed(self.mission.seed, k))
        team = load_policy(self.run_dir, self.mission, greedy=True)
        folder = self.run_dir / EVADERS / str(k)
        trainer = EvaderTrainer(mission, folder, f"the pool's team after team phase {k - 1} (greedy)", team,
                                episodes=cfg.evader_episodes, config=EvaderConfig(if_blocked=cfg.if_blocked),
                                progress=self._report(self.team_plan[k - 1] + (k - 1) * cfg.evader_episodes, 0))
        return trainer.run(resume=True)
