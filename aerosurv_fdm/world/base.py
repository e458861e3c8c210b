"""The World protocol both backends implement, and the truth they expose.

Why: the policy, the sentinel and the evaluation code must run unchanged on the kinematic
model and on JSBSim. Everything they may read of a world is in `Truth`; everything they may
do to it is `reset` and `step`.

Conventions: the plane is x = east, y = north, in km, centred on the area centre. Headings
are mathematical angles in rad (counter-clockwise from +x), so a positive action delta is a
left turn. Arrays are batched: B episodes, n searchers.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum
from typing import Protocol

import numpy as np


class Outcome(IntEnum):
    """How an episode ended (RUNNING while it has not): the one outcome vocabulary of every result.

    FLIGHT_ERROR is not an ending of the task: JSBSim could not fly the episode on (crash, stall, no
    trim). It is counted beside the others, never dropped, so a backend cannot look better by failing.
    """

    RUNNING = 0
    SUCCESS = 1
    REACHED = 2
    ESCAPED = 3
    TIMEOUT = 4
    FLIGHT_ERROR = -1

    @property
    def label(self) -> str:
        """'success', 'reached', 'escaped', 'timeout', 'running' or 'flight_error': the name in results."""
        return self.name.lower()


ENDINGS = (Outcome.SUCCESS, Outcome.REACHED, Outcome.ESCAPED, Outcome.TIMEOUT)  # how the task ends an episode


@dataclass
class Episodes:
    """What makes episodes differ: the UFV's rim entry and destination angles (rad), one per episode.

    `index` is each episode's number within its run (0, 1, ... by default). The policy's random
    numbers are drawn from it (`episodes.decision_uniforms`), so an episode plays out the same
    whether it runs alone, in a batch, or on another worker.
    """

    entry_angle: np.ndarray
    dest_angle: np.ndarray
    index: np.ndarray | None = None
    seed: int = 0  # the run's root seed: with `index`, it keys each episode's operating-condition draws

    def __post_init__(self) -> None:
        if self.index is None:
            self.index = np.arange(len(self.entry_angle), dtype=np.int64)

    def __len__(self) -> int:
        return len(self.entry_angle)

    def take(self, index: np.ndarray | slice) -> Episodes:
        return Episodes(self.entry_angle[index], self.dest_angle[index], self.index[index], self.seed)


@dataclass
class Truth:
    """The world's state as the sentinel sees it (B episodes, n searchers)."""

    searcher_xy: np.ndarray  # (B, n, 2) km
    searcher_heading: np.ndarray  # (B, n) rad
    ufv_xy: np.ndarray  # (B, 2) km
    ufv_heading: np.ndarray  # (B,) rad
    dest_xy: np.ndarray  # (B, 2) km
    entry_xy: np.ndarray  # (B, 2) km
    t: np.ndarray  # (B,) decision steps taken
    outcome: np.ndarray  # (B,) int8 Outcome codes
    radius_km: float  # area radius of this world
    searcher_alive: np.ndarray  # (B, n) bool: False once a searcher is lost (attrition.rate_per_h)
    episode_index: np.ndarray  # (B,) int64 each episode's number in its run (Episodes.index)
    seed: int  # the run's root seed (Episodes.seed): with episode_index it keys the sensing draws

    @property
    def running(self) -> np.ndarray:
        return self.outcome == Outcome.RUNNING


class World(Protocol):
    """A batch of surveillance episodes that advances one decision step (0.1 h) at a time."""

    def reset(self, episodes: Episodes) -> Truth:
        """Start one episode per entry of `episodes`; searchers at their mission start."""
        ...

    def step(self, actions: np.ndarray) -> Truth:
        """Apply one action index per searcher, shape (B, n); finished episodes ignore theirs."""
        ...
