"""Shared fixtures: missions built from text, and a one-episode world whose truth a test can place."""

from __future__ import annotations

import numpy as np
import pytest

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.world.base import Episodes
from aerosurv_fdm.world.kinematic import KinematicWorld


@pytest.fixture
def make_mission():
    def make(text: str = "", overrides: tuple[str, ...] = ()) -> mission_mod.Mission:
        return mission_mod.loads(text, "<test>", overrides)

    return make


@pytest.fixture
def placed_world(make_mission):
    """A world with one running episode; the test then writes positions into its truth."""

    def make(text: str = "", **truth):
        world = KinematicWorld(make_mission(text))
        tr = world.reset(Episodes(np.array([0.0]), np.array([np.pi])))
        for name, value in truth.items():
            getattr(tr, name)[...] = value
        return world, tr

    return make
