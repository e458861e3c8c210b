"""A user policy with memory (`support.memory_policies:StepClock`) that checks its per-episode reset.

Why: a policy that remembers must forget at every episode's start, in every loop that flies it. This one
counts each row's decisions since its last reset and compares the count with the rich observation's clock
(ELAPSED x t_max, which the world restarts): a reset that is missed or comes late shows as a mismatch.
"""

from __future__ import annotations

import numpy as np

from aerosurv_fdm.sentinel import ELAPSED, RICH_GLOBAL


class StepClock:
    """Flies straight (action 2 of the default set); counts resets, checked decisions and mismatches."""

    def __init__(self, mission) -> None:
        self.t_max = mission.failures.t_max
        self.steps = np.zeros(0, dtype=np.int64)
        self.resets = self.checked = self.mismatches = 0

    def reset(self, starting: np.ndarray) -> None:
        if len(self.steps) != len(starting):
            self.steps = np.zeros(len(starting), dtype=np.int64)
        self.steps[starting] = 0
        self.resets += 1

    def act(self, states: np.ndarray, uniforms: np.ndarray) -> np.ndarray:
        if len(self.steps) != len(states):  # a batch that began without a reset: every row is wrong
            self.mismatches += len(states)
            self.steps = np.zeros(len(states), dtype=np.int64)
        clock = np.rint(states[:, 0, -RICH_GLOBAL + ELAPSED] * self.t_max)
        live = states[:, 0].any(axis=1)  # ended episodes (and a lost searcher 0) read zeros
        self.checked += int(live.sum())
        self.mismatches += int((clock != self.steps)[live].sum())
        self.steps += 1
        return np.full(states.shape[:2], 2, dtype=np.int64)
