"""The omniscient-rollout yardstick (tools/headroom.py): its world copies fly as the original, so it never loses."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from aerosurv_fdm import mission as mission_io
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.policies.resolve import make_policy
from aerosurv_fdm.world.base import Outcome
from aerosurv_fdm.world.episodes import draw_episodes, rng

TOOLS = Path(__file__).resolve().parents[1] / "tools"


def _tool():
    sys.path.insert(0, str(TOOLS))  # it imports tools/rates.py beside it
    spec = importlib.util.spec_from_file_location("headroom", TOOLS / "headroom.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_rollout_keeps_every_detection_of_its_base_policy_and_adds_some():
    headroom = _tool()
    mission = mission_io.load("smoke")
    policy = make_policy("intercept", mission)
    episodes = draw_episodes(rng(7, "episodes"), 60, 7)
    base = headroom.outcomes(mission, policy, episodes, 7, planned=False) == Outcome.SUCCESS
    planned = headroom.outcomes(mission, policy, episodes, 7, planned=True) == Outcome.SUCCESS
    assert not np.any(base & ~planned)  # the rollout property: exact copies can only find earlier detections
    assert planned.sum() > base.sum()


def test_a_mission_whose_copies_would_draw_other_chances_is_refused():
    headroom = _tool()
    mission = mission_io.load("scenarios/windy")
    with pytest.raises(AerosurvError, match="not calm"):
        headroom.Planner(mission, make_policy("intercept", mission), 1)
