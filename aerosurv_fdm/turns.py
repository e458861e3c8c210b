"""The level-turn physics every part of the project shares: gravity, turn radius, turn rate, lateral acceleration.

Why one module: the kinematic arc turn, the guidance laws, the JSBSim autopilot and the MAVLink heading
command all fly the same coordinated level turn, so its constants and formulas are written once here. A
coordinated turn at bank phi and speed v has lateral acceleration g tan(phi), radius v^2 / (g tan(phi)) and
rate g tan(phi) / v.
"""

from __future__ import annotations

import math

G_MS2 = 9.80665  # standard gravity
K_TRACK = 2.5  # bank (rad) per rad of track error: the JSBSim autopilot's track loop and guidance's follower


def lateral_accel_ms2(bank_deg: float) -> float:
    """Centripetal acceleration of a level turn at this bank (30 deg: 5.66 m/s^2)."""
    return G_MS2 * math.tan(math.radians(bank_deg))


def turn_radius_km(speed_ms: float, bank_deg: float) -> float:
    """Radius of a level turn at this speed and bank."""
    return speed_ms**2 / lateral_accel_ms2(bank_deg) / 1000.0


def turn_rate(speed_ms: float, bank_rad: float) -> float:
    """Heading rate (rad/s, positive = counter-clockwise for a positive bank) of a level turn."""
    return G_MS2 * math.tan(bank_rad) / speed_ms
