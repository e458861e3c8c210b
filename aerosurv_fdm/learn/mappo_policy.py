"""A trained MAPPO actor behind the same `act(states, uniforms)` as every other policy.

Why float64 here: an episode must play out the same however it is batched (evaluation batches of
100 000, JSBSim one at a time, a MAPPO pilot per decision). A float32 matrix product may round
differently for another batch size, which could move a sampled or greedy action on a near tie; in
float64 that difference is ~1e-16 and never decides. Training rollouts stay in float32 (speed).
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import torch

from aerosurv_fdm.learn import mappo_checkpoint
from aerosurv_fdm.learn.checkpoint import CheckpointError
from aerosurv_fdm.learn.mappo_net import Actor, features
from aerosurv_fdm.mission import Mission


def inverse_cdf(probs: torch.Tensor, uniforms: torch.Tensor) -> torch.Tensor:
    """The action a with cdf(a - 1) <= u < cdf(a) for each row of probs (M, A) and u (M,)."""
    cdf = probs.cumsum(dim=1)
    return (uniforms[:, None] >= cdf).sum(dim=1).clamp_max(probs.shape[1] - 1)


def build_actor(meta: dict) -> Actor:
    """An actor of the architecture recorded in a checkpoint (weights loaded separately)."""
    arch, rich = meta["architecture"], mappo_checkpoint.observation(meta) == "rich"
    return Actor(arch["n_actions"], arch["hidden"], arch["embed"], torch.Generator().manual_seed(0), rich)


class MappoPolicy:
    """Categorical draw (inverse CDF of the actor's softmax) from the given uniforms; greedy = argmax."""

    def __init__(self, actor: Actor, greedy: bool = False) -> None:
        self.actor = copy.deepcopy(actor).to("cpu", torch.float64).eval()
        self.greedy = greedy

    def probabilities(self, states: np.ndarray) -> np.ndarray:
        """Action probabilities (..., A) for states (..., k)."""
        flat = torch.from_numpy(np.ascontiguousarray(states, dtype=np.float64).reshape(-1, states.shape[-1]))
        with torch.no_grad():
            probs = torch.softmax(self.actor(*features(flat, self.actor.rich)), dim=1)
        return probs.numpy().reshape(*states.shape[:-1], -1)

    def act(self, states: np.ndarray, uniforms: np.ndarray) -> np.ndarray:
        """Actions (B, n) for states (B, n, k) and one uniform per decision (B, n)."""
        probs = torch.from_numpy(self.probabilities(states).reshape(-1, self._actions()))
        if self.greedy:
            out = probs.argmax(dim=1)
        else:
            u = torch.from_numpy(np.ascontiguousarray(uniforms, dtype=np.float64).reshape(-1))
            out = inverse_cdf(probs, u)
        return out.numpy().astype(np.int64).reshape(states.shape[:2])

    def _actions(self) -> int:
        return self.actor.body[-1].out_features


def load_policy(path: Path, mission: Mission, greedy: bool = False) -> MappoPolicy:
    """The policy of a MAPPO run folder or checkpoint, for any mission with the same state/action interface."""
    tensors, meta = mappo_checkpoint.load(path)
    if meta.get("side", "team") != "team":
        raise CheckpointError(f"{mappo_checkpoint.file_of(path)}: a learned evader's checkpoint, not a team's "
                              "(fly it with --ufv-policy)")
    mappo_checkpoint.check_interface(path, meta, mission)
    return MappoPolicy(load_actor(build_actor(meta), tensors, mappo_checkpoint.file_of(path)), greedy=greedy)


def load_actor(actor: torch.nn.Module, tensors: dict, source: object) -> torch.nn.Module:
    """`actor` with the "actor." weights of a checkpoint's nets; CheckpointError naming `source` if they do not fit."""
    try:
        actor.load_state_dict({k.removeprefix("actor."): v for k, v in tensors["nets"].items()
                               if k.startswith("actor.")})
    except (KeyError, RuntimeError) as exc:
        reason = str(exc).strip().splitlines()[0][:160]
        raise CheckpointError(f"{source}: actor weights do not fit ({reason})") from None
    return actor
