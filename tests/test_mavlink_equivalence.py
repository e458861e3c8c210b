"""MAVLink guidance flies the same seeded episodes to the same outcomes as direct guidance."""

from __future__ import annotations

import numpy as np
import pytest

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.mavlink.session import FlyOptions, fly
from aerosurv_fdm.policies.resolve import make_policy

EPISODES = 40


@pytest.mark.parametrize("policy", ["intercept", "random"])
def test_mavlink_mode_equals_direct_mode(policy):
    mission = mission_mod.loads("", "<test>")
    runs = {
        g: fly(mission, make_policy(policy, mission), FlyOptions(guidance=g), EPISODES, seed=3)
        for g in ("direct", "mavlink")
    }
    direct, mav = runs["direct"], runs["mavlink"]
    assert mav["outcomes"] == direct["outcomes"]
    assert mav["steps"] == direct["steps"]
    assert mav["counters"].get("missed_decisions", 0) == 0
    assert mav["pilot"]["decisions"] == sum(direct["steps"])
    # what is left is the quantisation of the MAVLink fields (hdg in cdeg, lat/lon in degE7)
    dev = max(
        float(np.abs(np.subtract(a, b)).max())
        for a, b in zip(mav["final_searcher_xy_km"], direct["final_searcher_xy_km"])
    )
    print(f"{policy}: max end-position deviation {dev * 1000:.2f} m over {EPISODES} episodes")
    assert dev < 0.1


@pytest.mark.slow
def test_mavlink_mode_equals_direct_mode_in_jsbsim():
    mission = mission_mod.loads("", "<test>")
    runs = {
        g: fly(
            mission, make_policy("intercept", mission), FlyOptions(guidance=g), 3, seed=3, backend="jsbsim"
        )
        for g in ("direct", "mavlink")
    }
    assert runs["mavlink"]["outcomes"] == runs["direct"]["outcomes"]
    assert runs["mavlink"]["counters"].get("missed_decisions", 0) == 0
