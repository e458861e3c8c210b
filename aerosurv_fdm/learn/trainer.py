"""PSw/EV training runs: the chunked compiled loop, per-block metrics and checkpoints, in a run folder.

Why: a run can be killed at any moment and resumed to the very same result: each block ends with an
atomic checkpoint holding the tables and the positions of both random streams (episodes, policy), and
every random number of a chunk is drawn before the compiled loop runs it. The folder itself (mission,
metrics, resume rules, Ctrl-C) is `run_folder.RunFolder`, shared with every learner.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from aerosurv_fdm.learn import checkpoint, curriculum
from aerosurv_fdm.learn.boltzmann import temperatures
from aerosurv_fdm.learn.loop import Draws, Scene, UpdateLogBuffers, WorldArrays, train_chunk
from aerosurv_fdm.learn.policy import RbfPolicy, final_temperature
from aerosurv_fdm.learn.psev import PsevRates, Tables
from aerosurv_fdm.learn.rbf import RbfGrid, learning_rate
from aerosurv_fdm.learn.run_folder import OUTCOMES, RunFolder, TrainingSummary
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.radar import radar_of
from aerosurv_fdm.world import rules
from aerosurv_fdm.world.episodes import draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld


@dataclass
class _Block:
    """Outcome counts of the block being run."""

    episodes: int = 0
    steps: int = 0
    wall_s: float = 0.0
    counts: tuple[int, ...] = (0, 0, 0, 0)

    def add(self, t: np.ndarray, outcome: np.ndarray, wall_s: float) -> None:
        self.episodes += len(t)
        self.steps += int(t.sum())
        self.wall_s += wall_s
        self.counts = tuple(c + int((outcome == o).sum()) for c, o in zip(self.counts, OUTCOMES))

    def row(self, chunk: curriculum.Chunk) -> dict[str, Any]:
        rates = [c / self.episodes for c in self.counts]
        return {"block": chunk.block + 1, "episode_end": chunk.stop, "stage": chunk.stage + 1,
                "radius_km": chunk.radius_km, "episodes": self.episodes,
                "success_rate": rates[0], "reached_rate": rates[1], "escaped_rate": rates[2],
                "timeout_rate": rates[3], "mean_steps": self.steps / self.episodes,
                "wall_s": round(self.wall_s, 4)}


class Trainer:
    """Trains the shared RBF network of a mission into a run folder."""

    def __init__(self, mission: Mission, run_dir: Path, episodes: int | None = None,
                 progress: Callable[[int, int, float], None] | None = None) -> None:
        self.mission = mission
        self.run_dir = Path(run_dir)
        self.folder = RunFolder(self.run_dir, mission, checkpoint.FILENAME)
        self.episodes = episodes
        self.progress = progress
        self.grid = RbfGrid.from_mission(mission)
        self.grid.require_memory()
        self.eta = learning_rate(mission, self.grid)

    def intro(self) -> str:
        """The learning rate, said before a long run starts."""
        return f"eta = {self.eta:.6g} ({'mission' if self.mission.learner.eta > 0 else 'auto'})"

    def run(self, resume: bool = False) -> TrainingSummary:
        """Train to the end of the plan (resuming from the run's checkpoint if asked); return a summary."""
        folder, ckpt = self.folder, self.folder.checkpoint
        gen_ep, gen_pol = rng(self.mission.seed, "episodes"), rng(self.mission.seed, "policy")
        rows: list[dict[str, Any]] = []
        done = 0
        total = self.episodes
        if folder.resuming(resume):
            tables, meta = checkpoint.load(ckpt, self.grid, self.mission)
            folder.check_seed(meta)
            gen_ep.bit_generator.state = meta["rng_episodes"]
            gen_pol.bit_generator.state = meta["rng_policy"]
            rows, done = meta["metrics"], meta["episodes_done"]
            total = meta["episodes_planned"] if total is None else total
            folder.check_plan(done, total, self.mission.training.block)
        else:
            tables = Tables.zeros(self.grid)
        plan = curriculum.stages(self.mission, total)
        total = sum(s.episodes for s in plan)
        folder.begin()
        self.tables = tables
        started, cpu = time.perf_counter(), time.process_time()
        trained = self._train(tables, plan, done, total, rows, gen_ep, gen_pol)
        wall, cpu = time.perf_counter() - started, time.process_time() - cpu
        m = self.mission
        folder.finish(rows, f"{m.name}, seed {m.seed}: outcomes per block of {m.training.block}")
        return TrainingSummary(run_dir=self.run_dir, episodes=total, trained_now=trained,
                               block_success=tuple(r["success_rate"] for r in rows), wall_s=round(wall, 3),
                               cpu_s=round(cpu, 3), eta=self.eta)

    def policy(self, greedy: bool = False) -> RbfPolicy:
        """The trained policy from the in-memory tables (after `run`; no checkpoint replay needed)."""
        return RbfPolicy(self.grid, self.tables.w, final_temperature(self.mission), greedy=greedy)

    def _train(self, tables: Tables, plan: tuple, done: int, total: int, rows: list[dict[str, Any]],
               gen_ep: np.random.Generator, gen_pol: np.random.Generator) -> int:
        grid, lr, m = self.grid, self.mission.learner, self.mission
        scratch, shape, rates = grid.scratch(), grid.shape(), PsevRates(eta=self.eta, gamma=lr.gamma)
        log = UpdateLogBuffers(np.empty((0, grid.inputs)), np.empty(0, np.int64), np.empty(0))
        worlds: dict[float, KinematicWorld] = {}
        block = _Block()
        trained = 0
        for chunk in curriculum.chunks(plan, m.training.block, done):
            if chunk.radius_km not in worlds:
                worlds[chunk.radius_km] = KinematicWorld(m, chunk.radius_km)
            world = worlds[chunk.radius_km]
            n = chunk.stop - chunk.start
            truth = world.reset(draw_episodes(gen_ep, n, m.seed, chunk.start))
            uniforms = gen_pol.random((n, rules.step_limit(world.params), m.searchers.count))
            draws = Draws(temps=temperatures(lr, chunk.start, n, total), uniforms=uniforms)
            scene = Scene(world.deltas, world.params, m.state.distance_scale_km, m.reward.r, world.params.diameter,
                          radar_of(m.sensing, world.params.ufv_step))
            if chunk.new_stage:
                tables.reset_expected()
            t0 = time.perf_counter()
            with self.folder.block():  # Ctrl-C between chunks, never inside numba's boxing of the result
                arrays = WorldArrays.of(truth, world.conditions)
                log_s, log_a, log_step, logged = train_chunk(tables.arrays(), arrays, scene, draws, shape, rates,
                                                             scratch, log)
            tables.record(log_s[:logged], log_a[:logged], log_step[:logged])
            log = UpdateLogBuffers(log_s, log_a, log_step)
            block.add(truth.t, truth.outcome, time.perf_counter() - t0)
            trained += n
            if chunk.ends_block:
                rows.append(block.row(chunk))
                block = _Block()
                meta = {"mission_hash": checkpoint.mission_hash(m), "seed": m.seed,
                        "episodes_done": chunk.stop, "episodes_planned": total, "stage": chunk.stage + 1,
                        "eta": self.eta, "rng_episodes": gen_ep.bit_generator.state,
                        "rng_policy": gen_pol.bit_generator.state, "metrics": rows}
                checkpoint.save(self.folder.checkpoint, grid, tables, meta)
                self.folder.write_metrics(rows)
                if self.progress is not None:
                    self.progress(chunk.stop, total, rows[-1]["success_rate"])
        return trained
