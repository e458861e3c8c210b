"""The JSBSim world in weather, with a lossy link and attrition: seeded turbulence, per-episode wind, lost
commands and lost searchers."""

from __future__ import annotations

import math

import numpy as np
import pytest
from support.jsbsim_quiet import load

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.world import chance
from aerosurv_fdm.world.base import Episodes
from aerosurv_fdm.world.jsbsim.world import JsbsimWorld, turbulence_seed


def episodes(index: list[int], seed: int = 7) -> Episodes:
    b = len(index)
    return Episodes(np.full(b, 0.3), np.full(b, 2.5), np.asarray(index, dtype=np.int64), seed)


def fly(m: mission_mod.Mission, eps: Episodes, actions: list[int]) -> np.ndarray:
    """Searcher positions (B, n, 2) after one step per action (every searcher the same action)."""
    w = JsbsimWorld(m)
    tr = w.reset(eps)
    for a in actions:
        tr = w.step(np.full(tr.searcher_heading.shape, a))
    return tr.searcher_xy.copy()


def test_turbulence_repeats_an_episode_and_differs_between_episodes() -> None:
    m = load("weather.turbulence=moderate")
    once, again = fly(m, episodes([3, 4]), [4]), fly(m, episodes([3]), [4])
    calm = fly(load(), episodes([3]), [4])
    assert np.array_equal(once[0], again[0])  # the same episode, alone or in a batch: the same gusts
    assert not np.array_equal(once[0], once[1])  # another episode number: other gusts
    assert np.abs(once[0] - calm[0]).max() > 0.01  # km: the gusts move the aircraft
    assert not np.array_equal(fly(m, episodes([3], seed=8), [4])[0], once[0])  # another root seed


def test_turbulence_seeds_are_distinct_and_in_jsbsim_range() -> None:
    seeds = {turbulence_seed(7, e, i) for e in range(50) for i in range(3)}
    assert len(seeds) == 150 and all(1 <= s <= 2**31 - 2 for s in seeds)


def test_random_wind_direction_is_drawn_per_episode() -> None:
    speed = 12.0
    m = load(f"weather.wind_speed_ms={speed}", "weather.wind_from=random")
    eps = episodes([0, 1, 2])
    w = JsbsimWorld(m)
    w.reset(eps)
    want = chance.wind_velocity_ms(m.weather, eps.seed, eps.index)  # (east, north)
    got = np.array([(east, north) for north, east in w.wind_ne])
    np.testing.assert_allclose(got, want, atol=1e-12)
    assert np.allclose(np.hypot(*got.T), speed) and len({round(math.atan2(*v), 6) for v in got}) == 3
    fixed = JsbsimWorld(load(f"weather.wind_speed_ms={speed}", "weather.wind_from_deg=90"))
    fixed.reset(eps)
    np.testing.assert_allclose(fixed.wind_ne, [(0.0, -speed)] * 3, atol=1e-12)  # from the east: blows west


def test_a_lost_command_holds_the_course() -> None:
    lost = fly(load("comms.command_loss=1.0"), episodes([0]), [4])  # every 90 deg turn lost
    straight = fly(load(), episodes([0]), [2])
    turned = fly(load(), episodes([0]), [4])
    assert np.array_equal(lost, straight) and np.abs(lost - turned).max() > 5.0


def test_some_commands_lost_at_a_partial_rate() -> None:
    m = load("comms.command_loss=0.5")
    eps = episodes([0, 1])
    drop = chance.lost_commands(eps.seed, eps.index, np.zeros(2, dtype=np.int64), 3, 0.5)
    assert drop.any() and not drop.all()  # this seed loses some commands of step 0, not all
    got = fly(m, eps, [4])
    straight, turned = fly(load(), eps, [2]), fly(load(), eps, [4])
    np.testing.assert_array_equal(got[drop], straight[drop])
    np.testing.assert_array_equal(got[~drop], turned[~drop])


def test_a_lost_searcher_stops_and_the_others_fly_on() -> None:
    rate_per_h = 8.0
    m = load(f"attrition.rate_per_h={rate_per_h}")
    eps = episodes([0, 1, 2])
    loss_t = chance.loss_times(eps.seed, eps.index, 3, rate_per_h * m.dt_h)
    gone = loss_t <= 1.0  # lost at the start of step 1
    assert gone.any() and (loss_t > 2.0).any()  # the seed gives both kinds
    w = JsbsimWorld(m)
    tr = w.reset(eps)
    assert tr.searcher_alive[loss_t > 0.0].all()
    tr = w.step(np.full((3, 3), 2))
    at_loss = tr.searcher_xy.copy()
    np.testing.assert_array_equal(tr.searcher_alive, ~gone)
    tr = w.step(np.full((3, 3), 4))
    moved = np.hypot(*(tr.searcher_xy - at_loss).transpose(2, 0, 1))
    assert np.all(moved[gone] == 0.0) and np.all(moved[loss_t > 2.0] > 20.0)
    np.testing.assert_array_equal(tr.searcher_alive, loss_t > 2.0)


@pytest.mark.parametrize("level", ["light", "moderate"])
def test_the_aircraft_fly_a_step_in_turbulence(level: str) -> None:
    """The autopilot holds the commanded line through the gusts: the leg ends within a km of calm air's."""
    calm = fly(load(), episodes([5]), [2])
    rough = fly(load(f"weather.turbulence={level}"), episodes([5]), [2])
    assert 0.0 < np.abs(rough - calm).max() < 1.0
