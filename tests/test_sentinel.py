"""State normalisation, angle wrapping and the cyclic order of the other searchers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aerosurv_fdm.geodesy import wrap_pi
from aerosurv_fdm.learn.rbf import RbfGrid
from aerosurv_fdm.sentinel import (
    LOST_BEARING,
    LOST_DISTANCE,
    OWN_SIZE,
    UFV_BEARING,
    UFV_DISTANCE,
    UFV_HEADING,
    Sentinel,
    state_size,
)


@pytest.mark.parametrize("a, wrapped", [(math.pi, -math.pi), (-math.pi, -math.pi), (3 * math.pi, -math.pi),
                                        (math.pi - 1e-9, math.pi - 1e-9), (2 * math.pi, 0.0), (-0.5, -0.5),
                                        (7.0, 7.0 - 2 * math.pi)])
def test_wrap_to_half_open_interval(a, wrapped):
    assert wrap_pi(a) == pytest.approx(wrapped, abs=1e-12)
    assert -math.pi <= wrap_pi(a) < math.pi


def test_state_sizes():
    assert state_size(1, 3) == 3 and state_size(2, 3) == 7 and state_size(2, 5) == 11


@pytest.mark.parametrize("text", ["state: {condition: 1}", "state: {condition: 2}",
                                  "state: {condition: 2}\nsearchers: {count: 4}"])
def test_the_network_has_one_input_per_state_entry(make_mission, text):
    m = make_mission(text)
    assert RbfGrid.from_mission(m).inputs == Sentinel.for_mission(m).size


def test_named_entries_are_the_ufv_geometry(placed_world):
    tr = _truth(placed_world, searcher_xy=np.array([[[0.0, 0.0], [0.0, 300.0], [-120.0, 0.0]]]),
                searcher_heading=np.array([[0.0, 0.0, 0.0]]), ufv_xy=np.array([[0.0, 60.0]]),
                ufv_heading=np.array([math.pi]))
    s = Sentinel(2, 3, 600.0).observe(tr)[0, 0]
    assert s[UFV_DISTANCE] == pytest.approx(0.1) and s[UFV_BEARING] == pytest.approx(0.75)  # 60 km, to the left
    assert s[UFV_HEADING] == pytest.approx(0.0)  # opposite heading: -pi maps to 0
    assert s[OWN_SIZE] == pytest.approx(0.5)  # searcher 1, 300 km away


def _truth(placed_world, **kw):
    return placed_world(**kw)[1]


def test_condition2_state_by_hand(placed_world):
    tr = _truth(placed_world,
                searcher_xy=np.array([[[0.0, 0.0], [0.0, 300.0], [-120.0, 0.0]]]),
                searcher_heading=np.array([[0.0, math.pi / 2, math.pi]]),
                ufv_xy=np.array([[300.0, 300.0]]), ufv_heading=np.array([-math.pi / 2]))
    s = Sentinel(2, 3, 600.0).observe(tr)[0]
    d = math.hypot(300, 300)
    # host 0 heading east: UFV at bearing 45 deg, UFV heading -90 deg; others: searcher 1 (north), 2 (west)
    np.testing.assert_allclose(s[0], [d / 600, (math.pi / 4 + math.pi) / (2 * math.pi), 0.25,
                                      0.5, 0.75, 120 / 600, 0.0], atol=1e-12)
    # host 2 heading west: UFV bearing atan2(300, 420) - pi; others in cyclic order 0 then 1
    b = math.atan2(300, 420) - math.pi
    np.testing.assert_allclose(s[2][:3], [math.hypot(420, 300) / 600, (b + math.pi) / (2 * math.pi),
                                          (-math.pi / 2 - math.pi + 2 * math.pi + math.pi) / (2 * math.pi)])
    np.testing.assert_allclose(s[2][3:], [120 / 600, 0.0, math.hypot(120, 300) / 600,
                                          (math.atan2(300, 120) - math.pi + math.pi) / (2 * math.pi)])


def test_distances_clip_at_one_and_angles_stay_in_unit_interval(placed_world):
    tr = _truth(placed_world, searcher_xy=np.array([[[-900.0, 0.0], [0.0, 0.0], [10.0, 0.0]]]),
                ufv_xy=np.array([[0.0, 0.0]]), searcher_heading=np.array([[math.pi, -math.pi, 3.0]]))
    s = Sentinel(2, 3, 600.0).observe(tr)
    assert s[0, 0, 0] == 1.0
    assert (s >= 0).all() and (s < 1.0 + 1e-12).all()


def test_condition1_is_the_first_three_inputs(placed_world):
    tr = _truth(placed_world)
    np.testing.assert_allclose(Sentinel(1, 3, 600.0).observe(tr), Sentinel(2, 3, 600.0).observe(tr)[..., :3])


def test_lost_searchers_read_as_absent_and_keep_the_layout(placed_world):
    tr = _truth(placed_world, searcher_xy=np.array([[[0.0, 0.0], [0.0, 300.0], [-120.0, 0.0]]]),
                searcher_heading=np.array([[0.0, math.pi / 2, math.pi]]), ufv_xy=np.array([[300.0, 300.0]]))
    before = Sentinel(2, 3, 600.0).observe(tr)
    tr.searcher_alive[0, 1] = False
    s = Sentinel(2, 3, 600.0).observe(tr)
    assert s.shape == before.shape
    np.testing.assert_array_equal(s[0, 1], 0.0)  # the lost searcher's own state
    np.testing.assert_array_equal(s[0, 0, OWN_SIZE:OWN_SIZE + 2], [LOST_DISTANCE, LOST_BEARING])  # 1 is 0's first
    np.testing.assert_array_equal(s[0, 2, OWN_SIZE + 2:], [LOST_DISTANCE, LOST_BEARING])  # and 2's second
    np.testing.assert_array_equal(s[0, 0, :OWN_SIZE], before[0, 0, :OWN_SIZE])  # the rest as before
    np.testing.assert_array_equal(s[0, 0, OWN_SIZE + 2:], before[0, 0, OWN_SIZE + 2:])
    np.testing.assert_array_equal(s[0, 2, :OWN_SIZE + 2], before[0, 2, :OWN_SIZE + 2])
