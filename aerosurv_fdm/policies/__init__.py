"""Policies: states (B, n, k) -> action indices (B, n). Baselines here; the learner's in learn/."""

from __future__ import annotations

from typing import Protocol

import numpy as np


class Policy(Protocol):
    """Anything that picks one discrete action per searcher from sentinel states.

    `uniforms` (B, n) holds one number in [0, 1) per decision (`episodes.decision_uniforms`): a
    stochastic policy draws from it and nothing else, so its choices do not depend on batching.
    A policy that keeps memory between decisions may also have `reset(starting)`: see `start_episodes`.
    """

    def act(self, states: np.ndarray, uniforms: np.ndarray) -> np.ndarray: ...


def start_episodes(policy: Policy, starting: np.ndarray) -> None:
    """Tell a policy with memory that the episodes of rows `starting` (bool (B,)) of the next batch begin.

    Why: every loop that flies episodes calls this before an episode's first decision, so a policy that
    remembers (a filter, a recurrent state, a phase) forgets the last episode's; a memoryless one has
    no `reset` and nothing happens.
    """
    reset = getattr(policy, "reset", None)
    if callable(reset):
        reset(starting)
