"""Policies: states (B, n, k) -> action indices (B, n). Baselines here; the learner's in learn/."""

from __future__ import annotations

from typing import Protocol

import numpy as np


class Policy(Protocol):
    """Anything that picks one discrete action per searcher from sentinel states.

    `uniforms` (B, n) holds one number in [0, 1) per decision (`episodes.decision_uniforms`): a
    stochastic policy draws from it and nothing else, so its choices do not depend on batching.
    """

    def act(self, states: np.ndarray, uniforms: np.ndarray) -> np.ndarray: ...
