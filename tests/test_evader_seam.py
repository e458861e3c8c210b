"""The learned evader's seam in the world: a commanded UFV heading is flown (both detection rules, calm and
windy air), the destination-within-a-step rule still holds, and rows without a command fly the force law
exactly as a world that was never commanded."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aerosurv_fdm.policies.baselines import PursuitPolicy
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.airmass import ground_velocity
from aerosurv_fdm.world.episodes import decision_uniforms, draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld

PAPER = "detection: {rule: paper}"
FLIGHT = "searchers: {turn: arc}\ndetection: {rule: simultaneous}"
WIND = ("weather.wind_speed_ms=30", "weather.wind_from=random")


@pytest.mark.parametrize("text", [PAPER, FLIGHT])
@pytest.mark.parametrize("windy", [False, True])
def test_a_commanded_heading_is_flown(placed_world, text, windy):
    far = np.array([[[5000.0, 0.0], [-5000.0, 0.0], [0.0, 5000.0]]])  # nobody near: nothing but the command
    world, tr = placed_world(text + ("\nweather: {wind_speed_ms: 30, wind_from_deg: 40}" if windy else ""),
                             ufv_xy=np.array([[0.0, 0.0]]), dest_xy=np.array([[0.0, -280.0]]), searcher_xy=far)
    heading = math.radians(123.0)  # away from the destination: the force law would never fly it
    world.command_ufv(np.array([heading]))
    step = world.params.ufv_step
    want = np.array([step * math.cos(heading), step * math.sin(heading)])
    if windy:
        want = np.array(ground_velocity(heading, *world.conditions.wind[0], step))
    start = tr.ufv_xy[0].copy()
    world.step(np.zeros((1, 3), np.int64))
    np.testing.assert_allclose(tr.ufv_xy[0] - start, want, atol=1e-9)
    assert tr.ufv_heading[0] == pytest.approx(heading)


@pytest.mark.parametrize("text", [PAPER, FLIGHT])
def test_a_destination_within_one_step_is_reached_whatever_the_command(placed_world, text):
    far = np.array([[[5000.0, 0.0], [-5000.0, 0.0], [0.0, 5000.0]]])
    world, tr = placed_world(text, ufv_xy=np.array([[0.0, -260.0]]), dest_xy=np.array([[0.0, -290.0]]),
                             searcher_xy=far)
    world.command_ufv(np.array([math.pi / 2]))  # straight away from it
    world.step(np.zeros((1, 3), np.int64))
    np.testing.assert_array_equal(tr.ufv_xy[0], [0.0, -290.0])
    assert tr.outcome[0] == 2  # REACHED


def _fly(world: KinematicWorld, episodes, command: np.ndarray | None) -> tuple[np.ndarray, np.ndarray, list]:
    sentinel, policy = Sentinel.for_mission(world.mission), PursuitPolicy(world.mission)
    tr = world.reset(episodes)
    path = []
    while tr.running.any():
        if command is not None:
            world.command_ufv(command)
        tr = world.step(policy.act(sentinel.observe(tr), decision_uniforms(1, episodes.index, tr.t, 3)))
        path.append(tr.ufv_xy.copy())
    return tr.outcome.copy(), tr.t.copy(), path


@pytest.mark.parametrize("text,overrides", [(PAPER, ()), (FLIGHT, WIND)])
def test_rows_without_a_command_fly_the_force_law_bit_for_bit(make_mission, text, overrides):
    mission = make_mission(text, overrides)
    episodes = draw_episodes(rng(3, "episodes"), 300, seed=3)
    command = np.where(np.arange(300) % 2 == 0, np.nan, 0.7)
    plain, plain_t, plain_path = _fly(KinematicWorld(mission), episodes, None)
    mixed, mixed_t, mixed_path = _fly(KinematicWorld(mission), episodes, command)
    free = np.isnan(command)
    np.testing.assert_array_equal(mixed[free], plain[free])
    np.testing.assert_array_equal(mixed_t[free], plain_t[free])
    for a, b in zip(plain_path, mixed_path):
        np.testing.assert_array_equal(a[free], b[free])
    assert not np.array_equal(mixed[~free], plain[~free])  # the commanded half did fly something else


def test_a_command_of_the_wrong_size_is_refused(placed_world):
    world, _ = placed_world(PAPER)
    with pytest.raises(ValueError, match="headings for 1 episodes"):
        world.command_ufv(np.zeros(2))
