"""The seed scheme keeps training, held-out evaluation and env copies apart."""

import numpy as np
import pytest

from aerosurv_fdm import seeds
from aerosurv_fdm.world.episodes import rng


@pytest.mark.parametrize("mission_seed", [0, 1, 11, 2**32 - 1])
def test_roots_of_different_jobs_never_coincide(mission_seed: int) -> None:
    others = [seeds.held_out(s) for s in (0, 1, 11, 2**32 - 1)]
    others += [seeds.env_copy(s, k) for s in (0, 11) for k in range(3)]
    assert seeds.training(mission_seed) not in others
    assert seeds.purpose(seeds.training(mission_seed)) == "training"
    assert seeds.purpose(seeds.held_out(mission_seed)) == "held-out"
    assert seeds.purpose(seeds.env_copy(mission_seed, 2)) == "env copy 2"


def test_held_out_stream_draws_other_numbers() -> None:
    train = rng(seeds.training(11), "episodes").random(1000)
    held = rng(seeds.held_out(11), "episodes").random(1000)
    assert not np.intersect1d(train, held).size


@pytest.mark.parametrize("bad", [-1, 2**32])
def test_out_of_range_mission_seed_is_refused(bad: int) -> None:
    with pytest.raises(ValueError, match="mission seed"):
        seeds.held_out(bad)
