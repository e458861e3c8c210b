"""A JSBSim test mission in which nothing ends: three searchers far from the centre (north rotation up to
~2.5 deg), a UFV never seen (a 1 m radius), no reached/escaped ending and a long time limit."""

from __future__ import annotations

from aerosurv_fdm import mission as mission_mod

QUIET = (
    "searchers.positions_km=[[250, -80], [-60, 240], [-200, -150]]",
    "searchers.start_heading=explicit",
    "searchers.headings_deg=[100, -30, 200]",
    "detection.radius_km=0.001",
    "failures.reached=false",
    "failures.escaped=false",
    "failures.t_max=1000",
)


def load(*extra: str) -> mission_mod.Mission:
    """The smoke mission made quiet, with `extra` overrides."""
    return mission_mod.load("smoke", QUIET + extra)
