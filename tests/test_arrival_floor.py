"""The arrival floor (tools/arrival_floor.py): where no searcher can reach the straight path, a UFV that flies
straight at its destination arrives, whatever the team does. The bound docs/robust.md draws from it rests on this."""

from __future__ import annotations

import numpy as np
import pytest
from support.tools import load_tool

from aerosurv_fdm import api


@pytest.mark.parametrize("mission_name", ["paper-cond2", "flight-cond2"])  # the paper's rule, the simultaneous
@pytest.mark.parametrize("team", ["intercept", "random"])
def test_every_unreachable_episode_is_an_arrival_of_the_straight_ufv(mission_name, team):
    tool = load_tool("arrival_floor")
    mission = api.load_mission(mission_name)
    row = tool.floor(mission, team, [5], 400)
    assert row["unreachable_not_reached"] == 0
    assert 0 < row["floor"]["rate"] <= row["straight_reached"]["rate"] < 100


def test_the_straight_ufv_flies_one_leg_from_its_entry_toward_its_destination():
    tool = load_tool("arrival_floor")
    mission = api.load_mission("paper-cond2")
    result = api.evaluate_policy(mission, "random", episodes=50, seed=3, record=50, ufv_policy=tool.Straight())
    assert len(result.trajectories) == 50
    for tr in result.trajectories:
        legs = np.diff(np.asarray(tr.ufv_xy), axis=0)
        legs = legs[np.linalg.norm(legs, axis=1) > 0]  # the trajectory holds its last position once ended
        aim = np.asarray(tr.dest_xy) - np.asarray(tr.entry_xy)
        cos = legs @ aim / (np.linalg.norm(legs, axis=1) * np.linalg.norm(aim))
        assert np.allclose(cos, 1.0)
