"""A world whose UFV is flown by a trained evader instead of the paper's force law.

Why a wrapper: every loop that flies episodes (evaluate, fly, the bench, the env) builds a world and calls
`reset` and `step`; wrapping the world there replaces the force law everywhere at once, in both backends,
without those loops knowing. Before each step the evader reads the truth as it stands at the step's start
(`evasion.view`) and commands every running UFV's heading (`world.command_ufv`); the step then flies it.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from aerosurv_fdm.world.base import Episodes, Truth, World
from aerosurv_fdm.world.params import PhysicsParams


class Evader(Protocol):
    """Anything that picks each episode's UFV heading (B,) rad from the truth at a step's start."""

    def headings(self, truth: Truth, params: PhysicsParams) -> np.ndarray: ...


class EvadedWorld:
    """`world` with its UFV steered by `evader`; every other attribute is the wrapped world's."""

    def __init__(self, world: World, evader: Evader) -> None:
        object.__setattr__(self, "world", world)
        object.__setattr__(self, "evader", evader)

    def reset(self, episodes: Episodes) -> Truth:
        return self.world.reset(episodes)

    def step(self, actions: np.ndarray) -> Truth:
        self.steer()
        return self.world.step(actions)

    def steer(self) -> None:
        """Command the evader's heading for every running episode (NaN, the force law, for the others)."""
        truth = self.world.truth
        heading = np.where(truth.running, self.evader.headings(truth, self.world.params), np.nan)
        self.world.command_ufv(heading)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.world, name)

    def __setattr__(self, name: str, value: Any) -> None:
        setattr(self.world, name, value)


def evaded(make: Any, evader: Evader | None) -> Any:
    """A world factory whose worlds are evaded by `evader` (the factory itself when None)."""
    if evader is None:
        return make

    def build(*args: Any, **kwargs: Any) -> EvadedWorld:
        return EvadedWorld(make(*args, **kwargs), evader)

    return build
