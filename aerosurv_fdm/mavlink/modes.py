"""ArduPlane's flight modes: their numbers and names, the ones a searcher flies, and why the rest are refused.

Why ArduPlane's numbers: ground stations pick mode names from (vehicle type, autopilot); with
FIXED_WING + ARDUPILOTMEGA, MAVProxy and QGroundControl show these names for these numbers.
"""

from __future__ import annotations

MANUAL, CIRCLE, STABILIZE, TRAINING, ACRO, FBWA, FBWB, CRUISE, AUTOTUNE = 0, 1, 2, 3, 4, 5, 6, 7, 8
AUTO, RTL, LOITER, TAKEOFF, AVOID_ADSB, GUIDED, INITIALISING = 10, 11, 12, 13, 14, 15, 16

NAMES = {
    MANUAL: "MANUAL",
    CIRCLE: "CIRCLE",
    STABILIZE: "STABILIZE",
    TRAINING: "TRAINING",
    ACRO: "ACRO",
    FBWA: "FBWA",
    FBWB: "FBWB",
    CRUISE: "CRUISE",
    AUTOTUNE: "AUTOTUNE",
    AUTO: "AUTO",
    RTL: "RTL",
    LOITER: "LOITER",
    TAKEOFF: "TAKEOFF",
    AVOID_ADSB: "AVOID_ADSB",
    GUIDED: "GUIDED",
    INITIALISING: "INITIALISING",
    17: "QSTABILIZE",
    18: "QHOVER",
    19: "QLOITER",
    20: "QLAND",
    21: "QRTL",
    22: "QAUTOTUNE",
    23: "QACRO",
    24: "THERMAL",
    25: "LOITER_ALT_QLAND",
}

SUPPORTED = frozenset({AUTO, GUIDED, RTL, LOITER, CIRCLE})

_STICKS = "needs stick input (RC or MANUAL_CONTROL), which the simulation does not take"
REFUSED = {
    MANUAL: _STICKS,
    STABILIZE: _STICKS,
    TRAINING: _STICKS,
    ACRO: _STICKS,
    FBWA: _STICKS,
    FBWB: _STICKS,
    CRUISE: _STICKS,
    AUTOTUNE: "the autopilot's gains are fixed",
    TAKEOFF: "already airborne",
    AVOID_ADSB: "entered by an autopilot's own avoidance only",
    INITIALISING: "set by an autopilot at boot only",
    24: "no thermals in the simulation",
    **{m: "not a quadplane" for m in (17, 18, 19, 20, 21, 22, 23, 25)},
}


def name(mode: int) -> str:
    """ArduPlane's name of a mode number, or 'mode N' for one that does not exist."""
    return NAMES.get(mode, f"mode {mode}")
