"""The omniscient-rollout yardstick (tools/headroom.py): its world copies fly as the original, so it never loses."""

from __future__ import annotations

import numpy as np
import pytest
from support.tools import load_tool

from aerosurv_fdm import mission as mission_io
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.evaluate import evaluate
from aerosurv_fdm.policies.resolve import make_policy
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.base import Outcome
from aerosurv_fdm.world.episodes import decision_uniforms, draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld

# every chance a copy of the world must meet as the original does: wind from a random direction, turbulence,
# lost commands, missed detections, lost searchers
WEATHER_AND_LOSSES = ("weather.wind_speed_ms=15", "weather.wind_from=random", "weather.turbulence=moderate",
                      "comms.command_loss=0.2", "sensing.searcher_pd=0.7", "attrition.rate_per_h=1.0")


CONDITIONS = pytest.mark.parametrize("overrides", [(), WEATHER_AND_LOSSES], ids=["calm", "weather-and-losses"])


def _intercept_on_smoke(overrides, seed, n):
    """The tool, `smoke` with `overrides`, intercept on it, and n episodes of `seed`."""
    mission = mission_io.load("smoke", overrides)
    return (load_tool("headroom"), mission, make_policy("intercept", mission),
            draw_episodes(rng(seed, "episodes"), n, seed))


@CONDITIONS
def test_the_rollout_keeps_every_detection_of_its_base_policy_and_adds_some(overrides):
    headroom, mission, policy, episodes = _intercept_on_smoke(overrides, 7, 150)
    base = headroom.outcomes(mission, policy, episodes, 7, planned=False) == Outcome.SUCCESS
    planned = headroom.outcomes(mission, policy, episodes, 7, planned=True) == Outcome.SUCCESS
    assert not np.any(base & ~planned)  # the rollout property: exact copies can only find earlier detections
    assert planned.sum() > base.sum()


@CONDITIONS
def test_a_copy_given_the_base_policys_own_action_ends_as_the_original(overrides):
    headroom, mission, policy, episodes = _intercept_on_smoke(overrides, 3, 100)
    alone = evaluate(lambda: KinematicWorld(mission), policy, Sentinel.for_mission(mission), episodes, 3)
    world = KinematicWorld(mission)
    truth = world.reset(episodes)
    planner = headroom.Planner(mission, policy, 3)
    own = policy.act(planner.sentinel.observe(truth), decision_uniforms(3, truth.episode_index, truth.t, 3))
    rows = np.arange(len(episodes))
    ends = planner._copies_end(world, episodes, rows)[rows, np.ravel_multi_index(tuple(own.T), planner.shape)]
    assert np.array_equal(ends, np.where(alone.outcomes == Outcome.SUCCESS, alone.steps, np.inf))


def test_a_mission_whose_radar_keeps_a_track_is_refused():
    headroom = load_tool("headroom")
    mission = mission_io.load("scenarios/noisy-radar")
    with pytest.raises(AerosurvError, match="radar keeps a track"):
        headroom.Planner(mission, make_policy("intercept", mission), 1)
