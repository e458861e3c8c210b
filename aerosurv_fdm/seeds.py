"""The one seed scheme: which root seed each job draws its episodes from.

Why: a learned team scored on the episodes it trained on looks better than it is. A mission's seed
is a *training* seed in [0, 2**32); every other job adds its own multiple of 2**32 to it, so the
training, held-out evaluation and environment seeds of all missions are disjoint sets of integers
by construction, not by luck. Every job then draws from `world.episodes.rng(root, stream)`, so one
root seed always gives the same episodes on every backend, worker count and Ray node.

| job                                   | root seed                      |
|---------------------------------------|--------------------------------|
| training (PSw/EV, MAPPO, sweeps)      | `mission.seed`                 |
| evaluation without `--seed`           | `held_out(mission.seed)`       |
| env copy k without `reset(seed=...)`  | `env_copy(mission.seed, k)`    |
| anything with an explicit `--seed s`  | `s` (any seed; the user's pick)|
"""

from __future__ import annotations

SPACE = 2**32
_TRAINING, _HELD_OUT, _ENV = 0, 1, 2


def check_training(seed: int) -> int:
    """`seed` if it is a valid mission (training) seed; ValueError otherwise."""
    if not 0 <= seed < SPACE:
        raise ValueError(f"a mission seed is an integer in [0, 2**32), got {seed}")
    return seed


def training(seed: int) -> int:
    """The root seed of a run's training episodes: the mission seed itself."""
    return check_training(seed) + _TRAINING * SPACE


def held_out(seed: int) -> int:
    """The default evaluation root seed of mission seed `seed`: never a training seed."""
    return check_training(seed) + _HELD_OUT * SPACE


def env_copy(seed: int, copy: int = 0) -> int:
    """The root seed of env copy `copy` (0, 1, ...) of mission seed `seed` when it is reset unseeded."""
    if copy < 0:
        raise ValueError(f"an env copy number is 0 or more, got {copy}")
    return check_training(seed) + (_ENV + copy) * SPACE


def purpose(root: int) -> str:
    """Which job a root seed belongs to ("training", "held-out", "env copy k"); for messages and tests."""
    kind = root // SPACE
    return "training" if kind == _TRAINING else "held-out" if kind == _HELD_OUT else f"env copy {kind - _ENV}"
