"""Turbulence in the kinematic world: seeded per-step perturbations of each searcher's flown leg.

Why: JSBSim flies its own MIL-F-8785C turbulence model (world/jsbsim/fdm.MILSPEC: light / moderate / severe
are the spec's exceedance probabilities 1e-2 / 1e-3 / 1e-5); the kinematic world (the training backend)
cannot, so it draws perturbations whose statistics are fitted to what the JSBSim aircraft fly at each
severity. STATS is written by

    .venv/bin/python tools/fit_turbulence.py --write      (defaults: --episodes 8 --steps 10 --seed 1)

which flies flight-cond2's aircraft (OV10, 4000 m, 300 km/h) through a fixed mix of straight and 45/90 deg
turning decision steps in calm air and at each severity, and takes, per step and searcher, the RMS of the
turbulent leg minus the calm leg on the same command: along and across the commanded heading (km) and the
ground track at the step's end (deg). The tool prints the table (mean, straight and turning legs apart).
Fitted (240 legs per level; severe 183, 3 of its 8 episodes ended by the stall guard): the along-track error
is mostly a shortfall (mean -0.04 / -0.20 / -1.38 km per step: in gusts the aircraft fly slower than
commanded, severe at full throttle), which these zero-mean sigmas carry only as spread.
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
    "light": TurbulenceStats(0.107, 0.03, 0.094),
    "moderate": TurbulenceStats(0.273, 0.045, 0.163),
    "severe": TurbulenceStats(1.499, 0.1, 0.533),
}
