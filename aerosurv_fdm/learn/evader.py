"""PPO for the UFV: a learned evader trained against a fixed team, on the batched kinematic world.

Why this shape: it is MAPPO's machinery with one agent per episode. One iteration flies `envs` episodes
side by side to their end (one `physics.step` per decision step; the team acts through the mission's
sentinel exactly as in `evaluate`, the evader through `evasion.view` and `world.command_ufv`), then
`epochs` passes of clipped PPO (`mappo.gae`, `mappo.surrogate`, `mappo.descend`) over every evader decision.

Reward: `evasion.reward` (1 when the episode ends REACHED, the destination undetected; 0 for any other
ending unless `if_blocked` prices being detected or leaving). Optional potential-based shaping adds
gamma Phi(s') - Phi(s), Phi = -shaping_coef * (distance to the destination / area diameter) while the
episode runs and 0 once it ended: shaping of that form leaves the optimal policy unchanged.

Seeds: the episodes come from the mission's "episodes" generator (state checkpointed), the evader's and
the team's draws from `decision_uniforms` (the team's searchers are items 0..n-1, the evader item n:
one hash, no state), the initial weights from a torch generator and the minibatch order from a numpy
generator (checkpointed), so a run killed at any moment and resumed gives the same metrics on CPU.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.evasion import view
from aerosurv_fdm.evasion.reward import IF_BLOCKED, ending_reward
from aerosurv_fdm.learn import mappo_checkpoint
from aerosurv_fdm.learn.checkpoint import CheckpointError
from aerosurv_fdm.learn.evader_net import EvaderNets
from aerosurv_fdm.learn.mappo import descend, draw, gae, surrogate
from aerosurv_fdm.learn.run_folder import OUTCOMES, RunFolder, TrainingSummary
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.policies import Policy, start_episodes
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.base import Episodes
from aerosurv_fdm.world.episodes import decision_uniforms, draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld

CHECKPOINT = "evader.pt"  # an evader run folder's checkpoint (mappo_checkpoint's format, meta side "ufv")
SIDE = "ufv"
_INIT_STREAM, _SHUFFLE_STREAM = 201, 202  # SeedSequence spawn keys of the weight init and minibatch order


@dataclass(frozen=True)
class EvaderConfig:
    """The evader learner's budget and PPO constants (recorded in its checkpoint; a resume keeps them)."""

    episodes: int = 1_000_000  # the default plan (--episodes overrides it): ~3.5 min of one core (docs/evasion.md)
    envs: int = 1024
    hidden: int = 64
    lr: float = 1e-3
    lr_final: float = 1e-4
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip: float = 0.2
    epochs: int = 4
    minibatches: int = 4
    value_coef: float = 0.5
    entropy: float = 0.01
    max_grad_norm: float = 0.5
    shaping_coef: float = 1.0
    if_blocked: str = "either"  # IF_BLOCKED: what the evader prefers where it cannot get through


def _seed_generator(seed: int, stream: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(stream,)))


def make_nets(hidden: int, seed: int) -> EvaderNets:
    """The evader's networks, initialised from the run's seed."""
    gen = torch.Generator().manual_seed(int(_seed_generator(seed, _INIT_STREAM).integers(2**62)))
    return EvaderNets(hidden, gen)


@dataclass
class Batch:
    """Every evader decision of one rollout (M = the alive episodes of all steps), and how the episodes ended."""

    obs: torch.Tensor  # (M, view.SIZE)
    decisions: tuple[torch.Tensor, torch.Tensor]  # (M,) each: the actions and their log-probabilities
    targets: tuple[torch.Tensor, torch.Tensor]  # (M,) each: GAE advantages and returns
    ended: tuple[np.ndarray, np.ndarray]  # (B,) each: outcome codes and steps taken


def potential(world: KinematicWorld, coef: float) -> np.ndarray:
    """Phi (B,): minus coef times each UFV's distance to its destination / area diameter (0 once ended)."""
    tr = world.truth
    d = np.linalg.norm(tr.dest_xy - tr.ufv_xy, axis=1) / world.params.diameter
    return np.where(tr.running, -coef * d, 0.0)


def rollout(world: KinematicWorld, team: Policy, sentinel: Sentinel, episodes: Episodes, nets: EvaderNets,
            cfg: EvaderConfig, seed: int) -> Batch:
    """Fly every episode to its end with the current evader (float32), recording what PPO needs."""
    truth = world.reset(episodes)
    start_episodes(team, np.ones(len(episodes), dtype=bool))
    b, n = truth.searcher_heading.shape
    phi = potential(world, cfg.shaping_coef)
    alive_l, values_l, rewards_l, rec = [], [], [], []
    while truth.running.any():
        alive = truth.running.copy()
        idx = np.flatnonzero(alive)
        u = decision_uniforms(seed, episodes.index, truth.t, n + 1)
        team_actions = team.act(sentinel.observe(truth), u[:, :n])
        obs = torch.as_tensor(view.observe(truth, world.params)[idx], dtype=torch.float32)
        with torch.no_grad():
            actions, logp = draw(nets.actor(obs), torch.as_tensor(u[idx, n], dtype=torch.float32))
            value = nets.value(obs)
        chosen = np.zeros(b, np.int64)
        chosen[idx] = actions.numpy()
        world.command_ufv(np.where(alive, view.headings(truth, chosen), np.nan))
        truth = world.step(team_actions)
        phi_next = potential(world, cfg.shaping_coef)
        reward = np.where(alive, cfg.gamma * phi_next - phi, 0.0)
        reward += np.where(alive, ending_reward(truth.outcome, cfg.if_blocked), 0.0)
        phi = phi_next
        v = np.zeros(b)
        v[idx] = value.numpy()
        alive_l.append(alive)
        values_l.append(v)
        rewards_l.append(reward)
        rec.append((obs, actions, logp))
    adv, ret = gae(np.stack(rewards_l)[..., None], np.stack(values_l)[..., None], np.stack(alive_l), cfg.gamma,
                   cfg.gae_lambda)

    def flat(x: np.ndarray) -> torch.Tensor:
        return torch.as_tensor(np.concatenate([x[t, alive_l[t], 0] for t in range(len(x))]), dtype=torch.float32)

    obs, actions, logp = (torch.cat([r[i] for r in rec]) for i in range(3))
    return Batch(obs, (actions, logp), (flat(adv), flat(ret)), (truth.outcome.copy(), truth.t.copy()))


def update(nets: EvaderNets, optimiser: torch.optim.Optimizer, batch: Batch, cfg: EvaderConfig,
           gen: np.random.Generator) -> dict[str, float]:
    """`epochs` passes of clipped PPO over the batch in seeded random minibatches; mean statistics."""
    (actions, old_logp), (advantages, returns) = batch.decisions, batch.targets
    nets.vnorm.update(returns)
    target = nets.vnorm.normalise(returns)
    m = len(actions)
    size = math.ceil(m / cfg.minibatches)
    sums = {"policy_loss": 0.0, "value_loss": 0.0, "entropy": 0.0, "approx_kl": 0.0}
    count = 0
    for _ in range(cfg.epochs):
        order = torch.as_tensor(gen.permutation(m))
        for lo in range(0, m, size):
            mb = order[lo:lo + size]
            policy_loss, entropy, logp = surrogate(nets.actor(batch.obs[mb]), actions[mb], old_logp[mb],
                                                   advantages[mb], cfg.clip)
            value_loss = 0.5 * (nets.normalised_value(batch.obs[mb]) - target[mb]).pow(2).mean()
            loss = policy_loss - cfg.entropy * entropy + cfg.value_coef * value_loss
            descend(optimiser, nets, loss, cfg.max_grad_norm)
            with torch.no_grad():
                log_ratio = logp - old_logp[mb]
                kl = (log_ratio.exp() - 1.0 - log_ratio).mean()
            for k, v in (("policy_loss", policy_loss), ("value_loss", value_loss), ("entropy", entropy),
                         ("approx_kl", kl)):
                sums[k] += float(v.detach())
            count += 1
    return {k: round(v / count, 6) for k, v in sums.items()}


class EvaderTrainer:
    """Trains a best-response evader against the team `against` (a `policies.resolve` spec) into a run folder."""

    def __init__(self, mission: Mission, run_dir: Path, against: str, team: Policy, episodes: int | None = None,
                 progress: Callable[[int, int, float], None] | None = None,
                 config: EvaderConfig | None = None) -> None:
        self.mission, self.run_dir, self.against, self.team = mission, Path(run_dir), against, team
        self.episodes, self.progress, self.cfg = episodes, progress, config or EvaderConfig()
        if self.cfg.if_blocked not in IF_BLOCKED:
            raise AerosurvError(f"if_blocked {self.cfg.if_blocked!r}: expected one of {', '.join(IF_BLOCKED)}")
        self.folder = RunFolder(self.run_dir, mission, CHECKPOINT)
        torch.set_num_threads(1)  # one thread, as MAPPO: the machine's cores are shared
        self.nets = make_nets(self.cfg.hidden, mission.seed)
        self.optimiser = torch.optim.Adam(self.nets.parameters(), lr=self.cfg.lr, eps=1e-5)

    def intro(self) -> str | None:
        """Nothing to say before training."""
        return None

    def _settings(self) -> dict[str, Any]:
        """The config a resume must keep: everything but the plan's length."""
        return {k: v for k, v in dataclasses.asdict(self.cfg).items() if k != "episodes"}

    def _meta(self, done: int, total: int, gen_ep: np.random.Generator, gen_mb: np.random.Generator,
              rows: list[dict[str, Any]]) -> dict[str, Any]:
        return {"side": SIDE, "against": self.against, "seed": self.mission.seed, "interface": view.interface(),
                "config": self._settings(), "episodes_done": done, "episodes_planned": total,
                "rng_episodes": gen_ep.bit_generator.state, "rng_shuffle": gen_mb.bit_generator.state,
                "metrics": rows}

    def _resume(self, gen_ep: np.random.Generator, gen_mb: np.random.Generator
                ) -> tuple[int, int | None, list[dict[str, Any]]]:
        ckpt = self.folder.checkpoint
        tensors, meta = mappo_checkpoint.load(ckpt)
        if meta.get("side") != SIDE:
            raise CheckpointError(f"{ckpt}: not an evader checkpoint")
        self.folder.check_seed(meta)
        if meta.get("against") != self.against:
            raise CheckpointError(f"{ckpt}: trained against {meta.get('against')!r}, not {self.against!r}")
        recorded = {"if_blocked": "either", **meta.get("config", {})}  # runs from before the option: "either"
        if recorded["if_blocked"] != self.cfg.if_blocked:
            raise CheckpointError(f"{ckpt}: trained with --if-blocked {recorded['if_blocked']}, not "
                                  f"{self.cfg.if_blocked}")
        if recorded != self._settings() or meta.get("interface") != view.interface():
            raise CheckpointError(f"{ckpt}: trained with other evader settings or another observation")
        self.nets.load_state_dict(tensors["nets"])
        self.optimiser.load_state_dict(tensors["optimiser"])
        gen_ep.bit_generator.state = meta["rng_episodes"]
        gen_mb.bit_generator.state = meta["rng_shuffle"]
        return meta["episodes_done"], meta["episodes_planned"], meta["metrics"]

    def run(self, resume: bool = False) -> TrainingSummary:
        """Train to the end of the plan (resuming from the run's checkpoint if asked); return a summary."""
        folder, cfg, mission = self.folder, self.cfg, self.mission
        gen_ep, gen_mb = rng(mission.seed, "episodes"), _seed_generator(mission.seed, _SHUFFLE_STREAM)
        done, planned, rows = 0, None, []
        if folder.resuming(resume):
            done, planned, rows = self._resume(gen_ep, gen_mb)
        total = self.episodes or planned or cfg.episodes
        folder.check_plan(done, total, cfg.envs)
        folder.begin()
        started, cpu = time.perf_counter(), time.process_time()
        world, sentinel = KinematicWorld(mission), Sentinel.for_mission(mission)
        trained = 0
        for start in range(done, total, cfg.envs):
            t0 = time.perf_counter()
            stop = min(start + cfg.envs, total)
            episodes = draw_episodes(gen_ep, stop - start, mission.seed, start)
            lr = cfg.lr + (cfg.lr_final - cfg.lr) * start / total
            for group in self.optimiser.param_groups:
                group["lr"] = lr
            with folder.block():  # a Ctrl-C ends the run after this iteration's checkpoint
                batch = rollout(world, self.team, sentinel, episodes, self.nets, cfg, mission.seed)
                stats = update(self.nets, self.optimiser, batch, cfg, gen_mb)
                outcomes, steps = batch.ended
                rates = {f"{o.name.lower()}_rate": float(np.mean(outcomes == o)) for o in OUTCOMES}
                rows.append({"block": len(rows) + 1, "episode_end": stop, "stage": 1, "episodes": stop - start,
                             **rates, "mean_steps": float(steps.mean()), **stats, "lr": lr,
                             "wall_s": round(time.perf_counter() - t0, 4)})
                mappo_checkpoint.save(folder.checkpoint, {"nets": self.nets.state_dict(),
                                                          "optimiser": self.optimiser.state_dict()},
                                      self._meta(stop, total, gen_ep, gen_mb, rows))
                folder.write_metrics(rows)
            trained += stop - start
            if self.progress is not None:
                self.progress(stop, total, rows[-1]["reached_rate"])
        wall, cpu = time.perf_counter() - started, time.process_time() - cpu
        folder.finish(rows, f"{mission.name} (evader against {self.against})")
        return TrainingSummary(run_dir=self.run_dir, episodes=total, trained_now=trained,
                               block_success=tuple(r["success_rate"] for r in rows), wall_s=round(wall, 3),
                               cpu_s=round(cpu, 3), learner="evader",
                               details={"against": self.against, "if_blocked": cfg.if_blocked,
                                        "final_reached_rate": rows[-1]["reached_rate"] if rows else None})
