"""The shared turn physics and the one angle wrap, against independent formulas."""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest

from aerosurv_fdm import turns
from aerosurv_fdm.geodesy import wrap_pi
from aerosurv_fdm.mavlink.config import turn_accel_ms2


@pytest.mark.parametrize("speed_ms, bank_deg", [(83.333, 30.0), (50.0, 10.0), (120.0, 45.0), (70.0, 60.0)])
def test_turn_radius_rate_and_acceleration_agree_with_the_centripetal_law(speed_ms, bank_deg):
    """A level turn's lift balances gravity and the centripetal force: a = v^2 / r = g tan(bank), omega = v / r."""
    a = turns.lateral_accel_ms2(bank_deg)
    r_m = turns.turn_radius_km(speed_ms, bank_deg) * 1000.0
    lift_over_weight = 1.0 / math.cos(math.radians(bank_deg))  # the load factor n
    assert a == pytest.approx(9.80665 * math.sqrt(lift_over_weight**2 - 1.0), rel=1e-12)
    assert speed_ms**2 / r_m == pytest.approx(a, rel=1e-12)
    assert turns.turn_rate(speed_ms, math.radians(bank_deg)) == pytest.approx(speed_ms / r_m, rel=1e-12)


def test_thirty_degrees_of_bank_is_the_familiar_5_66_m_s2():
    assert turns.lateral_accel_ms2(30.0) == pytest.approx(5.66, abs=0.005)


def _accel(mission) -> float:
    return turn_accel_ms2(mission.mavlink, mission.jsbsim.bank_limit_deg)


def test_the_mavlink_turn_acceleration_follows_the_missions_bank_limit(make_mission):
    assert _accel(make_mission()) == pytest.approx(turns.lateral_accel_ms2(30.0))
    steep = make_mission("jsbsim: {bank_limit_deg: 45}")
    assert _accel(steep) == pytest.approx(9.80665, rel=1e-12)  # tan 45 deg = 1
    assert _accel(make_mission("mavlink: {turn_accel_ms2: 5.66}")) == 5.66  # a mission's own value stands


ANGLES = [0.0, 0.5, -0.5, math.pi, -math.pi, 3 * math.pi, -3 * math.pi, 2 * math.pi, 7.0, -7.0, 1e3, -1e3,
          math.pi - 1e-12, -math.pi + 1e-12, 123.456]


@pytest.mark.parametrize("a", ANGLES)
def test_wrap_pi_lands_in_the_half_open_interval_on_the_same_direction(a):
    w = wrap_pi(a)
    assert -math.pi <= w < math.pi
    turns_off = (a - w) / (2.0 * math.pi)
    assert turns_off == pytest.approx(round(turns_off), abs=1e-9)  # a whole number of turns away
    assert (math.cos(w), math.sin(w)) == pytest.approx((math.cos(a), math.sin(a)), abs=1e-9)


def test_wrap_pi_leaves_an_angle_in_range_bit_for_bit():
    a = np.random.default_rng(5).uniform(-math.pi, math.pi, 10_000)
    assert all(wrap_pi(float(x)) == x for x in a)
    np.testing.assert_array_equal(wrap_pi(a), a)


def test_wrap_pi_of_an_array_is_wrap_pi_of_each_element():
    a = np.random.default_rng(6).uniform(-50.0, 50.0, (40, 3))
    expected = np.array([[wrap_pi(float(x)) for x in row] for row in a])
    np.testing.assert_array_equal(wrap_pi(a), expected)
    np.testing.assert_array_equal(wrap_pi(a[:, 1]), expected[:, 1])  # a strided view too


def test_wrap_pi_is_callable_from_compiled_kernels():
    @numba.njit
    def twice(x: float) -> float:
        return wrap_pi(wrap_pi(x) + x)

    assert twice(5.0) == wrap_pi(wrap_pi(5.0) + 5.0)
