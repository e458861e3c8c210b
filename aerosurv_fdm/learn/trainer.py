"""Training runs: the chunked compiled loop, per-block metrics, checkpoints and resume.

Why: a run is a folder (resolved mission, metrics.csv, checkpoint, learning curve) that can be killed
at any moment and resumed to the very same result: each block ends with an atomic checkpoint holding
the tables and the positions of both random streams (episodes, policy), and every random number of a
chunk is drawn before the compiled loop runs it.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from aerosurv_fdm import mission as mission_io
from aerosurv_fdm.compiled import deferred_interrupt
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.learn import checkpoint, curriculum
from aerosurv_fdm.learn.boltzmann import temperatures
from aerosurv_fdm.learn.loop import train_chunk
from aerosurv_fdm.learn.policy import RbfPolicy, final_temperature
from aerosurv_fdm.learn.psev import Tables
from aerosurv_fdm.learn.rbf import RbfGrid, learning_rate
from aerosurv_fdm.learn.report import plot_curve, write_metrics
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.world import rules
from aerosurv_fdm.world.base import Outcome
from aerosurv_fdm.world.episodes import draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld

OUTCOMES = (Outcome.SUCCESS, Outcome.REACHED, Outcome.ESCAPED, Outcome.TIMEOUT)


@dataclass(frozen=True)
class TrainingSummary:
    """What a call of `Trainer.run` did: the run folder's size, this call's share, the learning curve."""

    run_dir: Path
    episodes: int  # episodes the run folder holds now
    trained_now: int  # of those, trained by this call (0: the run was already complete)
    block_success: tuple[float, ...]  # success rate per metrics block, first to last
    wall_s: float
    cpu_s: float
    learner: str = "psev"
    eta: float | None = None  # PSw/EV's learning rate
    details: dict[str, Any] = field(default_factory=dict)  # learner-specific figures for --json (device, ...)

    @property
    def final_success_rate(self) -> float | None:
        return self.block_success[-1] if self.block_success else None

    @property
    def episodes_per_s(self) -> float | None:
        """Training speed of this call (None when it trained nothing)."""
        return round(self.trained_now / self.wall_s, 1) if self.trained_now and self.wall_s > 0 else None

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (`--json`)."""
        eta = {} if self.eta is None else {"eta": self.eta}
        return {"learner": self.learner, "episodes": self.episodes, "trained_now": self.trained_now,
                "blocks": list(self.block_success), "final_success_rate": self.final_success_rate,
                "wall_s": self.wall_s, "cpu_s": self.cpu_s, "episodes_per_s": self.episodes_per_s, **eta,
                **self.details, "run_dir": str(self.run_dir)}


class RunError(AerosurvError):
    """A run folder that cannot be used as asked (exists without --resume, nothing to resume...)."""


def default_run_dir(mission: Mission) -> Path:
    """runs/<mission>__s<seed>: where a run of this mission and seed goes unless told otherwise."""
    return Path("runs") / f"{mission.name}__s{mission.seed}"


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
        self.episodes = episodes
        self.progress = progress
        self.grid = RbfGrid.from_mission(mission)
        self.grid.require_memory()
        self.eta = learning_rate(mission, self.grid)

    def run(self, resume: bool = False) -> TrainingSummary:
        """Train to the end of the plan (resuming from the run's checkpoint if asked); return a summary."""
        ckpt = self.run_dir / checkpoint.FILENAME
        if resume and ckpt.exists():
            check_same_mission(self.run_dir, self.mission)
        gen_ep, gen_pol = rng(self.mission.seed, "episodes"), rng(self.mission.seed, "policy")
        rows: list[dict[str, Any]] = []
        done = 0
        total = self.episodes
        if resume and ckpt.exists():
            tables, meta = checkpoint.load(ckpt, self.grid, self.mission)
            if meta["seed"] != self.mission.seed:
                raise RunError(f"{ckpt}: trained with seed {meta['seed']}, not {self.mission.seed}")
            gen_ep.bit_generator.state = meta["rng_episodes"]
            gen_pol.bit_generator.state = meta["rng_policy"]
            rows, done = meta["metrics"], meta["episodes_done"]
            total = meta["episodes_planned"] if total is None else total
            if total < done or (total > done and done % self.mission.training.block):
                raise RunError(f"{ckpt}: has {done} episodes; cannot continue to {total}")
        elif ckpt.exists():
            raise RunError(f"{self.run_dir} already holds a run; pass --resume or choose another --out")
        else:
            tables = Tables.zeros(self.grid)
        plan = curriculum.stages(self.mission, total)
        total = sum(s.episodes for s in plan)
        self.run_dir.mkdir(parents=True, exist_ok=True)
        (self.run_dir / "mission.yaml").write_text(mission_io.dumps(self.mission), encoding="utf-8")
        self.tables = tables
        started, cpu = time.perf_counter(), time.process_time()
        trained = self._train(tables, plan, done, total, rows, gen_ep, gen_pol, ckpt)
        wall, cpu = time.perf_counter() - started, time.process_time() - cpu
        write_metrics(self.run_dir / "metrics.csv", rows)
        m = self.mission
        plot_curve(self.run_dir / "learning_curve.png", rows,
                   f"{m.name}, seed {m.seed}: outcomes per block of {m.training.block}")
        return TrainingSummary(run_dir=self.run_dir, episodes=total, trained_now=trained,
                               block_success=tuple(r["success_rate"] for r in rows), wall_s=round(wall, 3),
                               cpu_s=round(cpu, 3), eta=self.eta)


    def policy(self, greedy: bool = False) -> RbfPolicy:
        """The trained policy from the in-memory tables (after `run`; no checkpoint replay needed)."""
        return RbfPolicy(self.grid, self.tables.w, final_temperature(self.mission), greedy=greedy)

    def _train(self, tables: Tables, plan: tuple, done: int, total: int, rows: list[dict[str, Any]],
               gen_ep: np.random.Generator, gen_pol: np.random.Generator, ckpt: Path) -> int:
        grid, lr = self.grid, self.mission.learner
        scratch = grid.scratch()
        log_buffers = (np.empty((0, grid.inputs)), np.empty(0, np.int64), np.empty(0))
        worlds: dict[float, KinematicWorld] = {}
        block = _Block()
        trained = 0
        for chunk in curriculum.chunks(plan, self.mission.training.block, done):
            if chunk.radius_km not in worlds:
                worlds[chunk.radius_km] = KinematicWorld(self.mission, chunk.radius_km)
            world = worlds[chunk.radius_km]
            n = chunk.stop - chunk.start
            truth = world.reset(draw_episodes(gen_ep, n))
            uniforms = gen_pol.random((n, rules.step_limit(world.params), self.mission.searchers.count))
            temps = temperatures(lr, chunk.start, n, total)
            if chunk.new_stage:
                tables.reset_expected()
            t0 = time.perf_counter()
            with deferred_interrupt():  # Ctrl-C between chunks, never inside numba's boxing of the result
                log_s, log_a, log_step, logged = train_chunk(tables.w, tables.e_sum, tables.e_cnt,
                            truth.searcher_xy, truth.searcher_heading, truth.ufv_xy, truth.ufv_heading,
                            truth.dest_xy, truth.t, truth.outcome, world.deltas, world.params,
                            self.mission.state.distance_scale_km, self.mission.reward.r, world.params.diameter,
                            temps, uniforms, grid.inputs, grid.centres, grid.r_cut, grid.sigma, grid.box,
                            self.eta, lr.gamma, *scratch, *log_buffers)
            tables.record(log_s[:logged], log_a[:logged], log_step[:logged])
            log_buffers = (log_s, log_a, log_step)
            block.add(truth.t, truth.outcome, time.perf_counter() - t0)
            trained += n
            if chunk.ends_block:
                rows.append(block.row(chunk))
                block = _Block()
                meta = {"mission_hash": checkpoint.mission_hash(self.mission), "seed": self.mission.seed,
                        "episodes_done": chunk.stop, "episodes_planned": total, "stage": chunk.stage + 1,
                        "eta": self.eta, "rng_episodes": gen_ep.bit_generator.state,
                        "rng_policy": gen_pol.bit_generator.state, "metrics": rows}
                checkpoint.save(ckpt, grid, tables, meta)
                write_metrics(self.run_dir / "metrics.csv", rows)
                if self.progress is not None:
                    self.progress(chunk.stop, total, rows[-1]["success_rate"])
        return trained


def check_same_mission(run_dir: Path, mission: Mission) -> None:
    """A resumed run continues the mission it began with (any learner); only how far it goes may change.

    The jsbsim and mavlink sections are free: they do not touch training.
    """
    saved_path = run_dir / "mission.yaml"
    if not saved_path.is_file():
        return
    saved = mission_io.load(saved_path)
    differ = _differences(saved.to_dict(), mission.to_dict(), skip=("jsbsim", "mavlink"))
    if differ:
        shown = ", ".join(differ[:4]) + (f" and {len(differ) - 4} more" if len(differ) > 4 else "")
        asked = ("with other settings" if (saved.name, saved.seed) == (mission.name, mission.seed)
                 else f"as mission '{mission.name}' (seed {mission.seed})")
        raise RunError(f"{run_dir} holds a run of mission '{saved.name}' (seed {saved.seed}); it cannot be "
                       f"resumed {asked}: {shown} differ{'s' if len(differ) == 1 else ''}. "
                       "Choose another --out (or change only --episodes)")


def _differences(a: dict[str, Any], b: dict[str, Any], skip: tuple[str, ...] = (), prefix: str = "") -> list[str]:
    """Dotted paths of the fields where two mission dicts differ."""
    out: list[str] = []
    for key in sorted(set(a) | set(b)):
        if key in skip:
            continue
        va, vb = a.get(key), b.get(key)
        if isinstance(va, dict) and isinstance(vb, dict):
            out += _differences(va, vb, prefix=f"{prefix}{key}.")
        elif va != vb:
            out.append(f"{prefix}{key}")
    return out


def with_seed(mission: Mission, seed: int | None) -> Mission:
    """The mission with its root seed replaced (the run folder records the seed it used)."""
    return mission if seed is None else dataclasses.replace(mission, seed=seed)
