"""MAPPO: multi-agent PPO with a shared actor and a centralised critic, on the batched compiled world.

One iteration is one rollout of `mappo.envs` episodes flown side by side to their end (one
`physics.step` call and one batched sentinel observation per decision step, never a loop over
episodes or searchers), followed by `mappo.epochs` passes of minibatch PPO over every decision in it.
Rollouts of whole episodes, not a fixed horizon, make the budget a number of episodes (comparable
with PSw/EV's) and let a curriculum stage change the world between iterations.

Reward: Eq. 1 at the end of an episode (r on success, else -(final distance / D) r per searcher),
plus, if the mission asks, potential-based shaping gamma Phi(s') - Phi(s) with Phi = 0 at the end.

Every random stream is seeded from the mission's seed: episodes from the "episodes" generator (its
state is checkpointed), each decision's uniform from `decision_uniforms` (a counter-based hash: no
state), the initial weights from a torch.Generator, the minibatch order from a numpy generator (its
state is checkpointed). So a run killed at any moment and resumed gives the same metrics on CPU.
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
from torch import nn

from aerosurv_fdm import scenarios
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.evasion.world import Evader, evaded
from aerosurv_fdm.learn import curriculum, mappo_checkpoint
from aerosurv_fdm.learn.checkpoint import CheckpointError
from aerosurv_fdm.learn.mappo_net import Actor, Critic, RunningNorm, features
from aerosurv_fdm.learn.mappo_policy import MappoPolicy, inverse_cdf
from aerosurv_fdm.learn.run_folder import OUTCOMES, RunFolder, TrainingSummary
from aerosurv_fdm.mission import Mission
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.base import Episodes, Truth
from aerosurv_fdm.world.episodes import decision_uniforms, draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld

_INIT_STREAM, _SHUFFLE_STREAM = 101, 102  # SeedSequence spawn keys of the weight init and minibatch order


def resolve_device(name: str) -> torch.device:
    """`auto` = CUDA when present, else CPU; asking for CUDA without one is a user error."""
    if name == "cuda" and not torch.cuda.is_available():
        raise AerosurvError("--device cuda: no CUDA device is available here (use --device cpu or auto)")
    return torch.device("cuda" if name == "cuda" or (name == "auto" and torch.cuda.is_available()) else "cpu")


def _seed_generator(seed: int, stream: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(stream,)))


# --- the joint state, the reward ---------------------------------------------------------------------------

def joint_state(truth: Truth, scale: float, t_max: float) -> tuple[np.ndarray, np.ndarray]:
    """The critic's view of the truth: searchers (B, n, 4) and world (B, 7), lengths / `scale`."""
    sh = truth.searcher_heading
    searchers = np.concatenate([truth.searcher_xy / scale, np.cos(sh)[..., None], np.sin(sh)[..., None]], axis=2)
    world = np.concatenate([truth.ufv_xy / scale, np.cos(truth.ufv_heading)[:, None],
                            np.sin(truth.ufv_heading)[:, None], truth.dest_xy / scale,
                            (truth.t / t_max)[:, None]], axis=1)
    return searchers, world


def host_first(searchers: np.ndarray) -> np.ndarray:
    """(B, n, F) -> (B, n, n, F): row i lists searcher i, then the others in cyclic order (as the sentinel)."""
    n = searchers.shape[1]
    return searchers[:, (np.arange(n)[:, None] + np.arange(n)[None, :]) % n]


def potential(truth: Truth, kind: str, coef: float, diameter: float) -> np.ndarray:
    """Phi per searcher (B, n): minus coef times its own, or the team's smallest, distance to the UFV / D."""
    d = np.linalg.norm(truth.searcher_xy - truth.ufv_xy[:, None], axis=2) / diameter
    if kind == "none":
        return np.zeros_like(d)
    if kind == "closest":
        d = np.repeat(d.min(axis=1, keepdims=True), d.shape[1], axis=1)
    return -coef * d


# --- the two formulas of PPO -------------------------------------------------------------------------------

def gae(rewards: np.ndarray, values: np.ndarray, alive: np.ndarray, gamma: float,
        lam: float) -> tuple[np.ndarray, np.ndarray]:
    """Advantages and returns (T, B, n) of whole episodes.

    rewards/values (T, B, n): the reward after decision t and V(s_t); alive (T, B): episode b takes
    decision t. An episode ends after its last alive step, so V after it is 0 (no bootstrap).
    """
    adv = np.zeros_like(rewards)
    last = np.zeros(rewards.shape[1:])
    for t in range(len(rewards) - 1, -1, -1):
        going = (alive[t + 1] if t + 1 < len(rewards) else np.zeros(alive.shape[1], bool))[:, None]
        next_value = np.where(going, values[t + 1] if t + 1 < len(rewards) else 0.0, 0.0)
        delta = rewards[t] + gamma * next_value - values[t]
        last = delta + gamma * lam * going * last
        adv[t] = np.where(alive[t][:, None], last, 0.0)
    return adv, adv + values


def clipped_loss(logp: torch.Tensor, old_logp: torch.Tensor, adv: torch.Tensor, clip: float) -> torch.Tensor:
    """PPO's clipped surrogate, to minimise: -mean(min(ratio A, clip(ratio, 1 -+ clip) A))."""
    ratio = (logp - old_logp).exp()
    return -torch.min(ratio * adv, ratio.clamp(1.0 - clip, 1.0 + clip) * adv).mean()


def draw(logits: torch.Tensor, uniforms: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """A categorical draw from logits (M, A) by inverse CDF of the given uniforms (M,), and its log-probability."""
    logp_all = torch.log_softmax(logits, dim=1)
    actions = inverse_cdf(logp_all.exp(), uniforms)
    return actions, logp_all.gather(1, actions[:, None]).squeeze(1)


def surrogate(logits: torch.Tensor, actions: torch.Tensor, old_logp: torch.Tensor, adv: torch.Tensor,
              clip: float) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """(clipped loss, entropy, log-probabilities) of a minibatch, its advantages normalised."""
    logp_all = torch.log_softmax(logits, dim=1)
    logp = logp_all.gather(1, actions[:, None]).squeeze(1)
    entropy = -(logp_all.exp() * logp_all).sum(dim=1).mean()
    adv = (adv - adv.mean()) / (adv.std(unbiased=False) + 1e-8)
    return clipped_loss(logp, old_logp, adv, clip), entropy, logp


def descend(optimiser: torch.optim.Optimizer, module: nn.Module, loss: torch.Tensor, max_grad_norm: float) -> None:
    """One optimiser step on `loss`, the gradient norm of `module` clipped to `max_grad_norm`."""
    optimiser.zero_grad(set_to_none=True)
    loss.backward()
    nn.utils.clip_grad_norm_(module.parameters(), max_grad_norm)
    optimiser.step()


# --- rollouts and updates ----------------------------------------------------------------------------------

@dataclass
class Batch:
    """Every decision of one rollout (M = all searchers of all alive episodes of all steps)."""

    own: torch.Tensor  # (M, OWN): mappo_net.features of the sentinel states
    mates: torch.Tensor  # (M, J, MATE)
    searchers: torch.Tensor  # (M, n, 4), host first
    world: torch.Tensor  # (M, 7)
    actions: torch.Tensor  # (M,)
    logp: torch.Tensor  # (M,)
    advantages: torch.Tensor  # (M,)
    returns: torch.Tensor  # (M,)
    outcomes: np.ndarray  # (B,)
    steps: np.ndarray  # (B,)


class Nets(nn.Module):
    """Actor, critic and the value normaliser: one state_dict."""

    def __init__(self, n_actions: int, hidden: int, embed: int, seed: int, rich: bool = False) -> None:
        super().__init__()
        gen = torch.Generator().manual_seed(int(_seed_generator(seed, _INIT_STREAM).integers(2**62)))
        self.actor = Actor(n_actions, hidden, embed, gen, rich)
        self.critic = Critic(hidden, embed, gen, rich)
        self.vnorm = RunningNorm()

    def value(self, own: torch.Tensor, mates: torch.Tensor, searchers: torch.Tensor,
              world: torch.Tensor) -> torch.Tensor:
        return self.vnorm.denormalise(self.critic(own, mates, searchers, world))


def rollout(world: KinematicWorld, episodes: Episodes, nets: Nets, mission: Mission, seed: int,
            device: torch.device) -> Batch:
    """Fly every episode to its end with the current actor (float32), recording what PPO needs."""
    cfg, sentinel = mission.mappo, Sentinel.for_mission(mission, world.params.ufv_step)
    scale, t_max, diameter = mission.state.distance_scale_km, float(mission.failures.t_max), world.params.diameter
    truth = world.reset(episodes)
    b, n = truth.searcher_heading.shape
    phi = potential(truth, cfg.shaping, cfg.shaping_coef, diameter)
    alive_l, values_l, rewards_l, rec = [], [], [], []
    while truth.running.any():
        alive = truth.running.copy()
        idx = np.flatnonzero(alive)
        states = torch.as_tensor(sentinel.observe(truth)[idx].reshape(len(idx) * n, -1), dtype=torch.float32,
                                 device=device)
        searchers, world_state = joint_state(truth, scale, t_max)
        searchers = torch.as_tensor(host_first(searchers[idx]).reshape(len(idx) * n, n, -1), dtype=torch.float32,
                                    device=device)
        world_state = torch.as_tensor(np.repeat(world_state[idx], n, axis=0), dtype=torch.float32, device=device)
        u = torch.as_tensor(decision_uniforms(seed, episodes.index[idx], truth.t[idx], n).reshape(-1),
                            dtype=torch.float32, device=device)
        own, mates = features(states, nets.actor.rich)
        with torch.no_grad():
            actions, logp = draw(nets.actor(own, mates), u)
            value = nets.value(own, mates, searchers, world_state)
        full = np.zeros((b, n), np.int64)
        full[idx] = actions.cpu().numpy().reshape(-1, n)
        truth = world.step(full)
        phi_next = potential(truth, cfg.shaping, cfg.shaping_coef, diameter) * truth.running[:, None]
        reward = np.where(alive[:, None], cfg.gamma * phi_next - phi, 0.0)
        ended = alive & ~truth.running
        reward[ended] += world.rewards()[ended]
        phi = phi_next
        v = np.zeros((b, n))
        v[idx] = value.cpu().numpy().reshape(-1, n)
        alive_l.append(alive)
        values_l.append(v)
        rewards_l.append(reward)
        rec.append((own, mates, searchers, world_state, actions, logp))
    adv, ret = gae(np.stack(rewards_l), np.stack(values_l), np.stack(alive_l), cfg.gamma, cfg.gae_lambda)

    def flat(x: np.ndarray) -> torch.Tensor:
        return torch.as_tensor(np.concatenate([x[t][alive_l[t]].reshape(-1) for t in range(len(x))]),
                               dtype=torch.float32, device=device)

    return Batch(*(torch.cat([r[i] for r in rec]) for i in range(6)), flat(adv), flat(ret),
                 truth.outcome.copy(), truth.t.copy())


def mixed_rollout(worlds: list[KinematicWorld], missions: list[Mission], episodes: Episodes, nets: Nets, seed: int,
                  device: torch.device) -> tuple[Batch, np.ndarray]:
    """One rollout across the scenario sub-worlds (episode k in sub-world k mod S): the joined batch, in
    sub-world order, and each of its episodes' scenario number. One sub-world is `rollout` itself."""
    if len(worlds) == 1:
        return rollout(worlds[0], episodes, nets, missions[0], seed, device), np.zeros(len(episodes), np.int64)
    parts = [(k, rollout(worlds[k], episodes.take(pos), nets, missions[k], seed, device))
             for k, pos in enumerate(scenarios.split(episodes.index, len(worlds))) if len(pos)]
    joined = [torch.cat(f) if isinstance(f[0], torch.Tensor) else np.concatenate(f)
              for f in zip(*([getattr(b, f.name) for f in dataclasses.fields(b)] for _, b in parts))]
    return Batch(*joined), np.concatenate([np.full(len(b.outcomes), k) for k, b in parts])


def update(nets: Nets, optimiser: torch.optim.Optimizer, batch: Batch, mission: Mission, entropy_coef: float,
           gen: np.random.Generator) -> dict[str, float]:
    """`epochs` passes of clipped PPO over the batch in seeded random minibatches; mean statistics."""
    cfg = mission.mappo
    nets.vnorm.update(batch.returns)
    target = nets.vnorm.normalise(batch.returns)
    m = len(batch.actions)
    size = math.ceil(m / cfg.minibatches)
    sums = {"policy_loss": 0.0, "value_loss": 0.0, "entropy": 0.0, "approx_kl": 0.0, "clip_frac": 0.0}
    count = 0
    for _ in range(cfg.epochs):
        order = torch.as_tensor(gen.permutation(m), device=batch.actions.device)
        for lo in range(0, m, size):
            mb = order[lo:lo + size]
            own, mates = batch.own[mb], batch.mates[mb]
            policy_loss, entropy, logp = surrogate(nets.actor(own, mates), batch.actions[mb], batch.logp[mb],
                                                   batch.advantages[mb], cfg.clip)
            value = nets.critic(own, mates, batch.searchers[mb], batch.world[mb])
            value_loss = 0.5 * (value - target[mb]).pow(2).mean()
            loss = policy_loss - entropy_coef * entropy + cfg.value_coef * value_loss
            descend(optimiser, nets, loss, cfg.max_grad_norm)
            with torch.no_grad():
                log_ratio = logp - batch.logp[mb]
                stats = {"policy_loss": policy_loss, "value_loss": value_loss, "entropy": entropy,
                         "approx_kl": (log_ratio.exp() - 1.0 - log_ratio).mean(),
                         "clip_frac": ((log_ratio.exp() - 1.0).abs() > cfg.clip).float().mean()}
            for k, v in stats.items():
                sums[k] += float(v.detach())
            count += 1
    return {k: round(v / count, 6) for k, v in sums.items()}


# --- a training run ----------------------------------------------------------------------------------------

class MappoTrainer:
    """Trains a mission's MAPPO policy into a run folder; same folder contract as PSw/EV's Trainer."""

    def __init__(self, mission: Mission, run_dir: Path, episodes: int | None = None,
                 progress: Callable[[int, int, float], None] | None = None, device: str = "cpu",
                 threads: int | None = None, opponents: str = "force-law", evader: Evader | None = None,
                 horizon: int | None = None) -> None:
        self.mission, self.run_dir, self.episodes, self.progress = mission, Path(run_dir), episodes, progress
        # --opponents pool (learn/pool.py): the UFV's `evader` in every world, the step size and entropy annealed
        # over the `horizon` of all the team's phases rather than this call's plan
        self.opponents, self.evader, self.horizon = opponents, evader, horizon
        self.folder = RunFolder(self.run_dir, mission, mappo_checkpoint.FILENAME)
        self.device = resolve_device(device)
        self.threads = threads or 1  # one torch thread: docs/mappo.md (speed) has the measurement behind it
        torch.set_num_threads(self.threads)
        cfg = mission.mappo
        self.subs = scenarios.sub_missions(mission)  # (name, mission) per scenario of the mixture; one if none
        self.nets = Nets(len(mission.actions.deltas_deg), cfg.hidden, cfg.embed, mission.seed,
                         mission.state.observation == "rich").to(self.device)
        self.optimiser = torch.optim.Adam(self.nets.parameters(), lr=cfg.lr, eps=1e-5)

    def intro(self) -> None:
        """Nothing to say before training (the device is in the summary)."""
        return None

    def policy(self, greedy: bool = False) -> MappoPolicy:
        """The trained policy from the in-memory actor (after `run`)."""
        return MappoPolicy(self.nets.actor, greedy=greedy)

    def _meta(self, done: int, total: int, gen_ep: np.random.Generator, gen_mb: np.random.Generator,
              rows: list[dict[str, Any]]) -> dict[str, Any]:
        cfg = self.mission.mappo
        mixture = {"scenarios": scenarios.record(self.subs)} if self.mission.training.scenarios else {}
        if self.opponents != "force-law":
            mixture["opponents"] = self.opponents
        return {**mixture, "mission_hash": mappo_checkpoint.mission_hash(self.mission), "seed": self.mission.seed,
                "interface": mappo_checkpoint.interface(self.mission),
                "architecture": {"n_actions": len(self.mission.actions.deltas_deg), "hidden": cfg.hidden,
                                 "embed": cfg.embed},
                "episodes_done": done, "episodes_planned": total, "rng_episodes": gen_ep.bit_generator.state,
                "rng_shuffle": gen_mb.bit_generator.state, "metrics": rows}

    def _resume(self, ckpt: Path, gen_ep: np.random.Generator, gen_mb: np.random.Generator
                ) -> tuple[int, int | None, list[dict[str, Any]]]:
        tensors, meta = mappo_checkpoint.load(ckpt)
        if meta.get("mission_hash") != mappo_checkpoint.mission_hash(self.mission):
            raise CheckpointError(f"{ckpt}: trained on another mission (physics, state or mappo section differ)")
        self.folder.check_seed(meta)
        if meta.get("opponents", "force-law") != self.opponents:
            raise CheckpointError(f"{ckpt}: a team trained against opponents {meta.get('opponents', 'force-law')!r}, "
                                  f"not {self.opponents!r} (--opponents)")
        if meta.get("scenarios", {}) != scenarios.record(self.subs):
            raise CheckpointError(f"{ckpt}: trained under other scenario conditions (a preset of "
                                  "training.scenarios changed since the run began)")
        try:
            self.nets.load_state_dict(tensors["nets"])
            self.optimiser.load_state_dict(tensors["optimiser"])
        except (KeyError, RuntimeError, ValueError) as exc:
            raise CheckpointError(f"{ckpt}: weights do not fit this mission's networks ({exc})") from None
        gen_ep.bit_generator.state = meta["rng_episodes"]
        gen_mb.bit_generator.state = meta["rng_shuffle"]
        return meta["episodes_done"], meta["episodes_planned"], meta["metrics"]

    def run(self, resume: bool = False) -> TrainingSummary:
        """Train to the end of the plan (resuming from the run's checkpoint if asked); return a summary."""
        folder = self.folder
        gen_ep, gen_mb = rng(self.mission.seed, "episodes"), _seed_generator(self.mission.seed, _SHUFFLE_STREAM)
        done, planned, rows = 0, None, []
        if folder.resuming(resume):
            done, planned, rows = self._resume(folder.checkpoint, gen_ep, gen_mb)
        total = self.episodes or planned or self.mission.mappo.episodes
        folder.check_plan(done, total)
        plan = curriculum.stages(self.mission, total)
        folder.begin()
        started, cpu = time.perf_counter(), time.process_time()
        trained, steps = self._train(plan, done, total, rows, gen_ep, gen_mb)
        wall, cpu = time.perf_counter() - started, time.process_time() - cpu
        folder.finish(rows, f"{self.mission.name} (MAPPO)")
        return TrainingSummary(run_dir=self.run_dir, episodes=total, trained_now=trained,
                               block_success=tuple(r["success_rate"] for r in rows), wall_s=round(wall, 3),
                               cpu_s=round(cpu, 3), learner="mappo",
                               details={"env_steps_per_s": round(steps / wall, 1) if wall > 0 else None,
                                        "device": str(self.device), "threads": self.threads})

    def _train(self, plan: tuple, done: int, total: int, rows: list[dict[str, Any]], gen_ep: np.random.Generator,
               gen_mb: np.random.Generator) -> tuple[int, int]:
        cfg = self.mission.mappo
        worlds: dict[tuple[float, float], list[KinematicWorld]] = {}
        names, missions = [name for name, _ in self.subs], [sub for _, sub in self.subs]
        trained = steps = 0
        for chunk in curriculum.chunks(plan, cfg.envs, done):
            t0 = time.perf_counter()
            speed = plan[chunk.stage].ufv_speed_kmh or self.mission.ufv.speed_kmh
            if (chunk.radius_km, speed) not in worlds:
                worlds[chunk.radius_km, speed] = [evaded(KinematicWorld, self.evader)(
                    dataclasses.replace(m, ufv=dataclasses.replace(m.ufv, speed_kmh=speed)), chunk.radius_km)
                    for m in missions]
            episodes = draw_episodes(gen_ep, chunk.stop - chunk.start, self.mission.seed, chunk.start)
            frac = chunk.start / (self.horizon or total)
            lr = cfg.lr + (cfg.lr_final - cfg.lr) * frac
            entropy_coef = cfg.entropy_start + (cfg.entropy_final - cfg.entropy_start) * frac
            for group in self.optimiser.param_groups:
                group["lr"] = lr
            with self.folder.block():  # a Ctrl-C ends the run after this iteration's checkpoint, never inside numba
                batch, which = mixed_rollout(worlds[chunk.radius_km, speed], missions, episodes, self.nets,
                                             self.mission.seed, self.device)
                stats = update(self.nets, self.optimiser, batch, self.mission, entropy_coef, gen_mb)
                rates = {f"{o.name.lower()}_rate": float(np.mean(batch.outcomes == o)) for o in OUTCOMES}
                rates.update({f"success_rate_{name}": float(np.mean(batch.outcomes[which == k] == OUTCOMES[0]))
                              if np.any(which == k) else float("nan") for k, name in enumerate(names) if name})
                rows.append({"block": len(rows) + 1, "episode_end": chunk.stop, "stage": chunk.stage + 1,
                             "radius_km": chunk.radius_km, "ufv_speed_kmh": speed, "episodes": len(batch.outcomes),
                             **rates,
                             "mean_steps": float(batch.steps.mean()), **stats, "lr": lr,
                             "entropy_coef": entropy_coef, "wall_s": round(time.perf_counter() - t0, 4)})
                mappo_checkpoint.save(self.folder.checkpoint, {"nets": self.nets.state_dict(),
                                             "optimiser": self.optimiser.state_dict()},
                                      self._meta(chunk.stop, total, gen_ep, gen_mb, rows))
                self.folder.write_metrics(rows)
            trained += len(batch.outcomes)
            steps += int(batch.steps.sum())
            if self.progress is not None:
                self.progress(chunk.stop, total, rows[-1]["success_rate"])
        return trained, steps
