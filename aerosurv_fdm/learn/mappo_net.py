"""The MAPPO networks: one actor shared by every searcher, and a centralised critic for training.

Why these shapes:
- The actor reads only a searcher's own sentinel state (B, k) with k = 3 + 2J: what the baselines and
  PSw/EV get. Angles arrive mapped to [0, 1), which jumps at +-pi; the network sees their sine and
  cosine instead.
- Teammates are a set, not a list: each teammate's (d_j, theta_j) pair, with the UFV as seen from
  that teammate, goes through one small encoder and the embeddings are pooled (mean and max), so
  the output does not depend on their order and the same weights take any team size (DeepSets).
- The rich observation (`state.observation: rich`, `sentinel.state_size`) adds each teammate's heading
  relative to the host's to that teammate's row (its sine and cosine: RICH_MATE) and the host's own extras
  (distance from the area centre, the centre's bearing as sine and cosine, elapsed time, radar-track age:
  RICH_OWN) to the host's own part; the paper's features stay as they are.
- The critic is used in training only, so it may read the world's truth: every searcher's position
  and heading, the UFV's, its destination and the time. Its value is per searcher (Eq. 1 rewards
  differ per searcher on a failure).
"""

from __future__ import annotations

import math

import torch
from torch import nn

from aerosurv_fdm.sentinel import CENTRE_BEARING, CENTRE_DISTANCE, ELAPSED, OWN_SIZE, RICH_GLOBAL, TRACK_AGE

OWN = 5  # d, sin/cos theta, sin/cos phi
MATE = 5  # d_j, sin/cos theta_j, the UFV minus the teammate (x, y) in the host's frame
SEARCHER = 4  # x, y (/ distance scale), cos h, sin h: a searcher in the critic's joint state
WORLD = 7  # UFV x, y, cos, sin; destination x, y; t / t_max
RICH_OWN = 5  # rich: centre distance, sin/cos of the centre's bearing, elapsed time, track age
RICH_MATE = 2  # rich: sin/cos of the teammate's heading relative to the host's


def _angle(x: torch.Tensor) -> torch.Tensor:
    return x * (2.0 * math.pi) - math.pi


def own_features(states: torch.Tensor) -> torch.Tensor:
    """(M, k) sentinel states -> (M, OWN)."""
    theta, phi = _angle(states[:, 1]), _angle(states[:, 2])
    return torch.stack([states[:, 0], theta.sin(), theta.cos(), phi.sin(), phi.cos()], dim=1)


def mate_features(states: torch.Tensor) -> torch.Tensor:
    """(M, k) sentinel states -> (M, J, MATE), one row per teammate."""
    pairs = states[:, 3:].reshape(states.shape[0], -1, 2)
    d, theta = pairs[..., 0], _angle(pairs[..., 1])
    ufv_theta = _angle(states[:, 1:2])
    ux, uy = states[:, 0:1] * ufv_theta.cos(), states[:, 0:1] * ufv_theta.sin()
    return torch.stack([d, theta.sin(), theta.cos(), ux - d * theta.cos(), uy - d * theta.sin()], dim=2)


def features(states: torch.Tensor, rich: bool = False) -> tuple[torch.Tensor, torch.Tensor]:
    """What both networks read of a sentinel state (M, k): (own (M, OWN), teammates (M, J, MATE)), with
    RICH_OWN and RICH_MATE more columns for the rich observation (k = 3 + 2J + J + RICH_GLOBAL).

    Computed once per rollout batch, not once per minibatch pass: it has no weights.
    """
    if not rich:
        return own_features(states), mate_features(states)
    mates = (states.shape[1] - OWN_SIZE - RICH_GLOBAL) // 3
    paper, extra = states[:, :OWN_SIZE + 2 * mates], states[:, -RICH_GLOBAL:]
    heading = _angle(states[:, OWN_SIZE + 2 * mates:OWN_SIZE + 3 * mates])
    bearing = _angle(extra[:, CENTRE_BEARING])
    own = torch.cat([own_features(paper), torch.stack([extra[:, CENTRE_DISTANCE], bearing.sin(), bearing.cos(),
                                                       extra[:, ELAPSED], extra[:, TRACK_AGE]], dim=1)], dim=1)
    return own, torch.cat([mate_features(paper), torch.stack([heading.sin(), heading.cos()], dim=2)], dim=2)


def mlp(sizes: list[int], generator: torch.Generator, out_gain: float) -> nn.Sequential:
    """ReLU layers with orthogonal initialisation from a seeded generator (gain sqrt 2, last out_gain)."""
    layers: list[nn.Module] = []
    for i, (a, b) in enumerate(zip(sizes, sizes[1:])):
        layer = nn.Linear(a, b)
        last = i == len(sizes) - 2
        nn.init.orthogonal_(layer.weight, out_gain if last else math.sqrt(2.0), generator=generator)
        nn.init.zeros_(layer.bias)
        layers.append(layer)
        if not last:
            layers.append(nn.ReLU())
    return nn.Sequential(*layers)


class SetEncoder(nn.Module):
    """Permutation-invariant embedding of a set (M, J, F) -> (M, 2E): mean and max of phi(each member).

    An empty set (a lone searcher) gives zeros.
    """

    def __init__(self, features: int, embed: int, generator: torch.Generator) -> None:
        super().__init__()
        self.embed = embed
        self.phi = mlp([features, embed, embed], generator, math.sqrt(2.0))

    def forward(self, members: torch.Tensor) -> torch.Tensor:
        if members.shape[1] == 0:
            return members.new_zeros(members.shape[0], 2 * self.embed)
        h = torch.relu(self.phi(members))
        return torch.cat([h.mean(dim=1), h.amax(dim=1)], dim=1)


def sizes(rich: bool) -> tuple[int, int]:
    """(own, teammate) feature widths of `features` for the paper's or the rich observation."""
    return (OWN + RICH_OWN, MATE + RICH_MATE) if rich else (OWN, MATE)


class Actor(nn.Module):
    """`features` of sentinel states -> action logits (M, A), for any number J of teammates. `rich`: it reads
    the rich observation (its `features(states, actor.rich)`)."""

    def __init__(self, n_actions: int, hidden: int, embed: int, generator: torch.Generator,
                 rich: bool = False) -> None:
        super().__init__()
        own, mate = sizes(rich)
        self.rich = rich
        self.mates = SetEncoder(mate, embed, generator)
        self.body = mlp([own + 2 * embed, hidden, hidden, n_actions], generator, 0.01)

    def forward(self, own: torch.Tensor, mates: torch.Tensor) -> torch.Tensor:
        return self.body(torch.cat([own, self.mates(mates)], dim=1))


class Critic(nn.Module):
    """(`features` of the sentinel state, searchers (M, n, SEARCHER) with the host first, world (M, WORLD))
    -> value (M,)."""

    def __init__(self, hidden: int, embed: int, generator: torch.Generator, rich: bool = False) -> None:
        super().__init__()
        own, mate = sizes(rich)
        self.mates = SetEncoder(mate, embed, generator)
        self.others = SetEncoder(SEARCHER + 2, embed, generator)
        self.body = mlp([own + SEARCHER + WORLD + 4 * embed, hidden, hidden, 1], generator, 1.0)

    def forward(self, own: torch.Tensor, mates: torch.Tensor, searchers: torch.Tensor,
                world: torch.Tensor) -> torch.Tensor:
        host, others = searchers[:, 0], searchers[:, 1:]
        relative = others[..., :2] - host[:, None, :2]
        x = torch.cat([own, host, world, self.mates(mates), self.others(torch.cat([others, relative], dim=2))], dim=1)
        return self.body(x).squeeze(1)


class RunningNorm(nn.Module):
    """Running mean and variance of the value targets (float64 buffers, saved with the critic).

    Why: the critic learns targets of unit scale whatever the reward constant r and shaping add up to.
    """

    def __init__(self) -> None:
        super().__init__()
        self.register_buffer("mean", torch.zeros((), dtype=torch.float64))
        self.register_buffer("var", torch.ones((), dtype=torch.float64))
        self.register_buffer("count", torch.zeros((), dtype=torch.float64))

    def update(self, x: torch.Tensor) -> None:
        x = x.double()
        n, mean, var = x.numel(), x.mean(), x.var(unbiased=False)
        total = self.count + n
        delta = mean - self.mean
        self.var.copy_((self.var * self.count + var * n + delta**2 * self.count * n / total) / total)
        self.mean.copy_(self.mean + delta * n / total)
        self.count.copy_(total)

    def normalise(self, x: torch.Tensor) -> torch.Tensor:
        return ((x - self.mean) / self.var.clamp_min(1e-8).sqrt()).to(x.dtype)

    def denormalise(self, x: torch.Tensor) -> torch.Tensor:
        return (x * self.var.clamp_min(1e-8).sqrt() + self.mean).to(x.dtype)
