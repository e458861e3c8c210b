"""Turbulence in the kinematic world: seeded per-step perturbations of each searcher's flown leg.

Why: JSBSim flies its own MIL-spec turbulence model; the kinematic world (the training backend) cannot,
so it draws perturbations whose statistics are fitted to what the JSBSim aircraft fly at each severity.
PROVISIONAL: the values below are placeholders until the fit (tools/fit_turbulence.py) writes them.
"""

from __future__ import annotations

from typing import NamedTuple


class TurbulenceStats(NamedTuple):
    """1-sigma perturbation of one decision step's leg, drawn independently per searcher and step."""

    along_km: float  # error of the distance flown along the commanded track
    cross_km: float  # error across the track at the end of the step
    track_deg: float  # error of the ground track at the end of the step


STATS = {
    "none": TurbulenceStats(0.0, 0.0, 0.0),
    "light": TurbulenceStats(0.0, 0.0, 0.0),
    "moderate": TurbulenceStats(0.0, 0.0, 0.0),
    "severe": TurbulenceStats(0.0, 0.0, 0.0),
}
