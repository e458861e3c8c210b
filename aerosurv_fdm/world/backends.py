"""Choosing a world backend by name, so the CLI and tools never import a backend they do not use."""

from __future__ import annotations

from typing import TYPE_CHECKING

from aerosurv_fdm.world.base import World

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission

BACKENDS = ("kinematic", "jsbsim")


def make_world(mission: Mission, backend: str = "kinematic", radius_km: float | None = None) -> World:
    """A fresh world of the named backend for `mission` (optionally in another area radius)."""
    if backend == "kinematic":
        from aerosurv_fdm.world.kinematic import KinematicWorld

        return KinematicWorld(mission, radius_km)
    if backend == "jsbsim":
        from aerosurv_fdm.world.jsbsim.world import JsbsimWorld

        return JsbsimWorld(mission, radius_km)
    raise ValueError(f"unknown backend {backend!r}; expected one of {BACKENDS}")
