"""A pool of UFV opponents for a team phase of `--opponents pool`: the force law and learned evaders.

Why a counter-based choice: which opponent flies episode k must not depend on how the episodes are
batched or on where a killed run resumed, so it is a hash of (root seed, episode index), as every other
per-episode draw (`world.episodes.counter_table`, stream "opponents"). A share `force_law_share` of the
episodes keeps the paper's force law (NaN rows: `world.command_ufv` leaves them to the law, bit for bit),
the rest is split equally among the pool's evaders, each flying only its own episodes.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from aerosurv_fdm.evasion.world import Evader
from aerosurv_fdm.world.base import Truth
from aerosurv_fdm.world.episodes import counter_table, stream_key
from aerosurv_fdm.world.params import PhysicsParams

FORCE_LAW = -1  # `opponents`' code of an episode the force law flies


def opponents(seed: int, index: np.ndarray, force_law_share: float, pool_size: int) -> np.ndarray:
    """(B,) the opponent of each episode number: FORCE_LAW, or the number 0..pool_size-1 of an evader."""
    u = counter_table(seed, stream_key("opponents"), np.asarray(index), 0, 1)[:, 0]
    if pool_size == 0 or force_law_share >= 1.0:
        return np.full(len(u), FORCE_LAW, np.int64)
    k = np.minimum(((u - force_law_share) / (1.0 - force_law_share) * pool_size).astype(np.int64), pool_size - 1)
    return np.where(u < force_law_share, FORCE_LAW, k)


class PoolEvader:
    """An `Evader` whose episodes are flown by the force law or by one of `evaders`, chosen per episode."""

    def __init__(self, evaders: Sequence[Evader], force_law_share: float) -> None:
        self.evaders, self.force_law_share = list(evaders), force_law_share

    def headings(self, truth: Truth, params: PhysicsParams) -> np.ndarray:
        who = opponents(truth.seed, truth.episode_index, self.force_law_share, len(self.evaders))
        out = np.full(len(who), np.nan)
        for k, evader in enumerate(self.evaders):
            rows = np.flatnonzero(who == k)
            if len(rows):
                out[rows] = evader.headings(_rows(truth, rows), params)
        return out


def _rows(truth: Truth, rows: np.ndarray) -> Truth:
    """The truth of some episodes only (every per-episode array indexed by `rows`)."""
    fields = {k: (v[rows] if isinstance(v, np.ndarray) else v) for k, v in vars(truth).items()}
    return type(truth)(**fields)
