"""Baselines decide from sentinel states: pursuit turns toward the UFV, intercept leads it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aerosurv_fdm.policies.baselines import InterceptPolicy, PursuitPolicy, closest_action, intercept_time
from aerosurv_fdm.sentinel import Sentinel

DELTAS = np.radians([-90.0, -45.0, 0.0, 45.0, 90.0])


@pytest.mark.parametrize("bearing_deg, action", [(0, 2), (20, 2), (30, 3), (80, 4), (179, 4), (-100, 0),
                                                 (-60, 1), (-22, 2)])
def test_closest_action(bearing_deg, action):
    assert closest_action(np.radians(np.array(bearing_deg, dtype=float)), DELTAS) == action


def test_head_on_intercept_time():
    # UFV 200 km ahead coming straight at the host: 200 - 450 tau = 300 tau + 50  ->  tau = 0.2 h
    assert intercept_time(np.array(200.0), np.array(0.0), np.array(-450.0), np.array(0.0), 300.0, 50.0) \
        == pytest.approx(0.2)


def test_crossing_intercept_satisfies_the_equation():
    p, v = np.array([100.0, 0.0]), np.array([-270.0, 360.0])  # 450 km/h, closing at an angle
    tau = float(intercept_time(p[0], p[1], v[0], v[1], 300.0, 50.0))
    assert tau >= 0
    assert np.linalg.norm(p + v * tau) == pytest.approx(300.0 * tau + 50.0)


def test_no_root_when_the_ufv_runs_away():
    assert math.isnan(float(intercept_time(np.array(100.0), np.array(0.0), np.array(450.0), np.array(0.0),
                                           300.0, 50.0)))


def test_inside_detection_range_is_time_zero():
    assert intercept_time(np.array(30.0), np.array(0.0), np.array(0.0), np.array(450.0), 300.0, 50.0) == 0.0


def _states(d_km: float, theta: float, phi: float) -> np.ndarray:
    s = np.zeros((1, 3, 7))
    s[..., 0] = d_km / 600
    s[..., 1] = (theta + math.pi) / (2 * math.pi)
    s[..., 2] = (phi + math.pi) / (2 * math.pi)
    return s


def test_pursuit_turns_toward_the_ufv(make_mission):
    pol = PursuitPolicy(make_mission())
    assert (pol.act(_states(300, math.radians(85), 0.0), np.zeros((1, 3))) == 4).all()
    assert (pol.act(_states(300, math.radians(-50), 0.0), np.zeros((1, 3))) == 1).all()


def test_intercept_leads_a_crossing_target(make_mission):
    m = make_mission()
    # UFV 200 km at 45 deg left, flying right-to-left across the host's bow: pursuit says +45, intercept leads more
    s = _states(200, math.radians(45), math.radians(180))
    assert (PursuitPolicy(m).act(s, None) == 3).all()
    assert (InterceptPolicy(m).act(s, None) == 4).all()


def test_intercept_runaway_steers_to_the_ray(make_mission):
    s = _states(100, 0.0, 0.0)  # straight ahead, flying away: closest ray point is the UFV itself
    assert (InterceptPolicy(make_mission()).act(s, None) == 2).all()


def test_geometry_round_trip(make_mission):
    d, th, ph = Sentinel.for_mission(make_mission()).geometry(_states(123.0, 0.3, -2.0))
    assert d[0, 0] == pytest.approx(123.0) and th[0, 0] == pytest.approx(0.3) and ph[0, 0] == pytest.approx(-2.0)
