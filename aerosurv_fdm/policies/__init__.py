"""Policies: states (B, n, k) -> action indices (B, n). Baselines here; the learner's in learn/."""

from __future__ import annotations

from typing import Protocol

import numpy as np


class Policy(Protocol):
    """Anything that picks one discrete action per searcher from sentinel states."""

    def act(self, states: np.ndarray, rng: np.random.Generator) -> np.ndarray: ...
