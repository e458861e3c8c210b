"""The evader's networks: an actor over the heading offsets and a critic, both MLPs on `evasion.view`.

Why plain MLPs: the view is already a fixed-size, destination-aligned vector with the searchers sorted by
range (empty slots zero and flagged), so no set encoder is needed; the weights come from a seeded
generator (MAPPO's `mlp`), so a run's initial networks are a function of its seed.
"""

from __future__ import annotations

import torch
from torch import nn

from aerosurv_fdm.evasion import view
from aerosurv_fdm.learn.mappo_net import RunningNorm, mlp


class EvaderActor(nn.Module):
    """(M, view.SIZE) observations -> (M, len(OFFSETS_DEG)) logits."""

    def __init__(self, hidden: int, generator: torch.Generator) -> None:
        super().__init__()
        self.body = mlp([view.SIZE, hidden, hidden, len(view.OFFSETS_DEG)], generator, 0.01)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        return self.body(obs)


class EvaderNets(nn.Module):
    """Actor, critic and value normaliser: one state_dict."""

    def __init__(self, hidden: int, generator: torch.Generator) -> None:
        super().__init__()
        self.actor = EvaderActor(hidden, generator)
        self.critic = mlp([view.SIZE, hidden, hidden, 1], generator, 1.0)
        self.vnorm = RunningNorm()

    def normalised_value(self, obs: torch.Tensor) -> torch.Tensor:
        return self.critic(obs).squeeze(1)

    def value(self, obs: torch.Tensor) -> torch.Tensor:
        return self.vnorm.denormalise(self.normalised_value(obs))

