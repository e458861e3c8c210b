"""The omniscient-rollout yardstick (tools/headroom.py): its world copies fly as the original, so it never loses."""

from __future__ import annotations

import numpy as np
import pytest
from support.tools import load_tool

from aerosurv_fdm import mission as mission_io
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.policies.resolve import make_policy
from aerosurv_fdm.world.base import Outcome
from aerosurv_fdm.world.episodes import draw_episodes, rng


def test_the_rollout_keeps_every_detection_of_its_base_policy_and_adds_some():
    headroom = load_tool("headroom")
    mission = mission_io.load("smoke")
    policy = make_policy("intercept", mission)
    episodes = draw_episodes(rng(7, "episodes"), 60, 7)
    base = headroom.outcomes(mission, policy, episodes, 7, planned=False) == Outcome.SUCCESS
    planned = headroom.outcomes(mission, policy, episodes, 7, planned=True) == Outcome.SUCCESS
    assert not np.any(base & ~planned)  # the rollout property: exact copies can only find earlier detections
    assert planned.sum() > base.sum()


def test_a_mission_whose_copies_would_draw_other_chances_is_refused():
    headroom = load_tool("headroom")
    mission = mission_io.load("scenarios/windy")
    with pytest.raises(AerosurvError, match="not calm"):
        headroom.Planner(mission, make_policy("intercept", mission), 1)
