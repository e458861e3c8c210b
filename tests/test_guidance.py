"""The guidance laws: home from far away with the distance falling, then an orbit of the asked radius."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aerosurv_fdm import guidance
from aerosurv_fdm.turns import turn_radius_km

SPEED_MS = 300 / 3.6


def _flown(orbit: guidance.Orbit, x: float, y: float, h: float, bank: float = 30.0, seconds: float = 7200.0):
    _, xy, _ = guidance.fly(orbit, x, y, h, SPEED_MS, bank, seconds)
    return xy, np.hypot(xy[:, 0] - orbit.cx, xy[:, 1] - orbit.cy)


@pytest.mark.parametrize("start_heading", [0.0, 1.0, math.pi, -2.0])
def test_from_far_away_the_distance_falls_then_it_orbits_within_twice_the_radius(start_heading):
    orbit = guidance.loiter(10.0, -20.0, 2500.0)
    xy, d = _flown(orbit, 160.0, 90.0, start_heading)
    turning_back = int(np.argmax(np.diff(d) < 0))  # heading away at the start: the first turn back
    first_inside = int(np.argmax(d <= 2 * orbit.radius_km))
    assert np.all(np.diff(d[turning_back + 5 : first_inside]) < 0)
    assert np.all(d[first_inside:] <= 2 * orbit.radius_km)
    settled = d[-500:]
    assert abs(settled.mean() - orbit.radius_km) < 0.15 * orbit.radius_km


@pytest.mark.parametrize("radius_m, sense", [(2500.0, -1.0), (-2500.0, 1.0)])
def test_positive_radius_flies_clockwise(radius_m, sense):
    orbit = guidance.loiter(0.0, 0.0, radius_m)
    xy, _ = _flown(orbit, 30.0, 0.0, math.pi, seconds=3600.0)
    rel = xy[-200:]
    cross = rel[:-1, 0] * np.diff(rel[:, 1]) - rel[:-1, 1] * np.diff(rel[:, 0])  # z of r x v: + = counter-clockwise
    assert np.sign(cross).mean() == pytest.approx(sense)


def test_circle_is_a_right_turn_at_a_third_of_the_roll_limit():
    heading = 0.7
    orbit = guidance.circle(5.0, 5.0, heading, SPEED_MS, 30.0)
    r = turn_radius_km(SPEED_MS, 10.0)
    assert orbit.radius_km == pytest.approx(r) and orbit.clockwise
    assert math.hypot(5.0 - orbit.cx, 5.0 - orbit.cy) == pytest.approx(r)  # entered on the circle
    assert orbit.heading(5.0, 5.0) == pytest.approx(heading)  # along the present heading
    _, d = _flown(orbit, 5.0, 5.0, heading, seconds=1800.0)
    assert np.all(np.abs(d - r) < 0.05 * r)


def test_the_bank_limit_bounds_the_turn():
    orbit = guidance.loiter(0.0, 0.0, 1000.0)  # tighter than a 10 deg bank can fly
    _, xy, _ = guidance.fly(orbit, 20.0, 0.0, math.pi / 2, SPEED_MS, 10.0, 3600.0)
    seg = np.diff(xy, axis=0)
    turn = np.abs(np.diff(np.unwrap(np.arctan2(seg[:, 1], seg[:, 0]))))
    dt = 3600.0 / len(seg)
    assert turn.max() <= 9.80665 * math.tan(math.radians(10.0)) / SPEED_MS * dt * 1.001
