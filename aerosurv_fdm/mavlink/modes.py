"""ArduPlane's flight modes: their numbers and names, the ones a searcher flies, and why the rest are refused.

Why ArduPlane's numbers: ground stations pick mode names from (vehicle type, autopilot); with
FIXED_WING + ARDUPILOTMEGA, MAVProxy and QGroundControl show these names for these numbers. The
table is pymavlink's (the one MAVProxy uses), so a mode ArduPlane adds arrives with pymavlink.
"""

from __future__ import annotations

from aerosurv_fdm.mavlink.constants import PLANE_MODE_NAMES

NAMES: dict[int, str] = PLANE_MODE_NAMES
_NUMBER = {mode_name: mode for mode, mode_name in NAMES.items()}

MANUAL, CIRCLE, FBWA, AUTO, RTL, LOITER, TAKEOFF, GUIDED, AUTOLAND = (
    _NUMBER[m] for m in ("MANUAL", "CIRCLE", "FBWA", "AUTO", "RTL", "LOITER", "TAKEOFF", "GUIDED", "AUTOLAND")
)

SUPPORTED = frozenset({AUTO, GUIDED, RTL, LOITER, CIRCLE})

_STICKS = "needs stick input (RC or MANUAL_CONTROL), which the simulation does not take"
_WHY = {
    **dict.fromkeys(("MANUAL", "STABILIZE", "TRAINING", "ACRO", "FBWA", "FBWB", "CRUISE"), _STICKS),
    "AUTOTUNE": "the autopilot's gains are fixed",
    "TAKEOFF": "already airborne",
    "AUTOLAND": "the searchers do not land: an episode ends in the air",
    "AVOID_ADSB": "entered by an autopilot's own avoidance only",
    "INITIALISING": "set by an autopilot at boot only",
    "THERMAL": "no thermals in the simulation",
}


def _why(mode_name: str) -> str:
    if mode_name in _WHY:
        return _WHY[mode_name]
    return "not a quadplane" if mode_name.startswith("Q") or mode_name.endswith("QLAND") else "not simulated"


REFUSED = {mode: _why(mode_name) for mode, mode_name in NAMES.items() if mode not in SUPPORTED}


def name(mode: int) -> str:
    """ArduPlane's name of a mode number, or 'mode N' for one that does not exist."""
    return NAMES.get(mode, f"mode {mode}")
