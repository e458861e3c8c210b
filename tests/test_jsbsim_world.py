"""The JSBSim world against the kinematic one: same protocol, endpoints per action, several FDMs, guards."""

from __future__ import annotations

import math

import numpy as np
import pytest
from support.jsbsim_quiet import load

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.mission import MissionError
from aerosurv_fdm.world.base import Episodes, Outcome
from aerosurv_fdm.world.jsbsim.errors import FlightError
from aerosurv_fdm.world.jsbsim.world import JsbsimWorld
from aerosurv_fdm.world.kinematic import KinematicWorld

EPISODE = Episodes(np.array([0.3]), np.array([2.5]))
ACTION_OF = {-90.0: 0, -45.0: 1, 0.0: 2, 45.0: 3, 90.0: 4}


@pytest.fixture(scope="module")
def endpoints() -> dict[float, np.ndarray]:
    """|JSBSim - kinematic| per searcher after one 0.1 h step, for each action."""
    m = load()
    out = {}
    for delta, a in ACTION_OF.items():
        worlds = [KinematicWorld(m), JsbsimWorld(m)]
        ends = []
        for w in worlds:
            w.reset(EPISODE)
            ends.append(w.step(np.full((1, 3), a)).searcher_xy[0].copy())
        out[delta] = np.hypot(*(ends[1] - ends[0]).T)
    return out


@pytest.mark.parametrize(("delta", "limit_km"), [(90, 2.0), (-90, 2.0), (45, 0.8), (-45, 0.8), (0, 0.1)])
def test_one_step_lands_near_the_kinematic_endpoint(endpoints: dict, delta: float, limit_km: float) -> None:
    assert endpoints[float(delta)].max() <= limit_km


def test_turn_gap_is_the_turn_radius_effect(endpoints: dict) -> None:
    """The 90 deg gap is ~1.15 R + roll-in (1.4-1.9 km), not a mapping error: 0 deg is 30x smaller."""
    assert np.all((endpoints[90.0] > 1.3) & (endpoints[90.0] < 1.9))
    assert endpoints[0.0].max() < endpoints[90.0].min() / 10.0


def test_positive_action_turns_left() -> None:
    m = load()
    w = JsbsimWorld(m)
    tr = w.reset(EPISODE)
    h0 = tr.searcher_heading.copy()
    tr = w.step(np.full((1, 3), ACTION_OF[90.0]))
    turned = (tr.searcher_heading - h0 + np.pi) % (2 * np.pi) - np.pi
    np.testing.assert_allclose(turned, np.pi / 2, atol=math.radians(0.5))


def test_several_fdms_match_one_alone() -> None:
    """Two episodes in one world, and a world of its own, fly bit-identical searchers."""
    m = load()
    actions = [4, 1]
    both = JsbsimWorld(m)
    tr2 = both.reset(Episodes(np.array([0.3, 0.3]), np.array([2.5, 2.5])))
    alone = JsbsimWorld(m)
    tr1 = alone.reset(EPISODE)
    for a in actions:
        tr2 = both.step(np.array([[a, 2, 4 - a], [a, 2, 4 - a]]))
        tr1 = alone.step(np.array([[a, 2, 4 - a]]))
    assert np.array_equal(tr2.searcher_xy[0], tr1.searcher_xy[0])
    assert np.array_equal(tr2.searcher_xy[1], tr1.searcher_xy[0])


def test_truth_has_the_protocol_shapes_and_outcomes_end() -> None:
    """With the paper's rules an episode ends in a valid outcome; finished episodes stop moving."""
    m = mission_mod.load("smoke", ("failures.t_max=3",))
    w = JsbsimWorld(m)
    tr = w.reset(Episodes(np.array([0.0, 1.6]), np.array([np.pi, 1.7])))  # episode 1 is reached at once
    assert tr.searcher_xy.shape == (2, 3, 2) and tr.searcher_heading.shape == (2, 3)
    np.testing.assert_allclose(tr.searcher_xy[0], KinematicWorld(m).reset(EPISODE).searcher_xy[0], atol=1e-6)
    while tr.running.any():
        frozen = ~tr.running
        before = tr.searcher_xy[frozen].copy()
        tr = w.step(np.full((2, 3), 2))
        assert np.array_equal(tr.searcher_xy[frozen], before)
    assert tr.outcome.tolist() == [Outcome.TIMEOUT, Outcome.REACHED] and tr.t.tolist() == [3, 1]


def test_advance_and_set_course_fly_a_commanded_true_course() -> None:
    """The MAVLink path: a true course handed over mid-step, flown in 10 s pieces."""
    m = load()
    w = JsbsimWorld(m)
    w.reset(EPISODE)
    w.set_course(0, 1, 135.0)
    for _ in range(12):
        w.advance(10.0)
    s = w.flight_state(0, 1)
    assert s["track_true_deg"] == pytest.approx(135.0, abs=0.5)
    assert w.truth.t[0] == 0 and w.time_s == pytest.approx(120.0)
    for key in ("lat_deg", "lon_deg", "alt_m", "tas_ms", "groundspeed_ms", "roll_deg", "pitch_deg",
                "yaw_deg", "climb_ms", "x_km", "y_km"):
        assert math.isfinite(s[key])
    w.advance(240.0)
    assert w.truth.t[0] == 1  # the decision step closed after 0.1 h of flight


def test_wind_is_flown_as_a_ground_track() -> None:
    """In a 15 m/s crosswind the searcher still goes where the plane model says (track hold, crab)."""
    calm, windy = load(), load("weather.wind_speed_ms=15", "weather.wind_from_deg=0")
    ends = []
    for m in (calm, windy):
        w = JsbsimWorld(m)
        w.reset(EPISODE)
        ends.append(w.step(np.full((1, 3), 2)).searcher_xy[0].copy())
        crab = w.flight_state(0, 2)["yaw_deg"] - w.flight_state(0, 2)["track_true_deg"]
        assert (abs(crab) > 5.0) == (m is windy)  # course ~250 deg: wind from 360 is mostly across
    start = KinematicWorld(calm).reset(EPISODE).searcher_xy[0]
    heading = np.radians([100.0, -30.0, 200.0])
    d = ends[1] - start
    cross = -d[:, 0] * np.sin(heading) + d[:, 1] * np.cos(heading)
    assert np.abs(cross).max() < 0.3  # km off the planned line after 30 km


def test_guard_stops_the_world_with_the_searcher_named() -> None:
    m = load()
    w = JsbsimWorld(m)
    w.reset(EPISODE)

    def dive() -> None:
        p = w.fdms[0][2].props
        p.elevator.set_double_value(1.0)
        p.throttles[0].set_double_value(0.0)

    w.pilots[0][2].update = dive
    with pytest.raises(FlightError, match="searcher 2 of episode 0"):
        w.step(np.full((1, 3), 2))


def test_rates_that_do_not_divide_are_mission_errors() -> None:
    with pytest.raises(MissionError, match="rate_hz / autopilot_hz"):
        JsbsimWorld(load("jsbsim.autopilot_hz=7"))


CHASE = ("searchers.positions_km=[[0, 0], [-250, 0], [0, -250]]", "searchers.start_heading=explicit",
         "searchers.headings_deg=[0, 180, -90]")


@pytest.mark.parametrize(("rule", "outcome"), [("paper", Outcome.SUCCESS), ("simultaneous", Outcome.RUNNING)])
def test_detection_rules_differ_on_a_chase(rule: str, outcome: Outcome) -> None:
    """A searcher ends 45 km from where the UFV *was*, but never within 50 km of where it *is*.

    The paper's rule (searchers' new positions vs the UFV's old one) calls that a detection; the
    simultaneous rule does not (docs/sim-to-sim.md).
    """
    w = JsbsimWorld(mission_mod.load("smoke", (*CHASE, f"detection.rule={rule}")))
    tr = w.reset(Episodes(np.array([np.pi / 2]), np.array([0.0])))  # destination (300, 0)
    tr.ufv_xy[0] = (75.0, 0.0)  # 75 km ahead of searcher 0, fleeing east at 450 km/h
    tr = w.step(np.full((1, 3), 2))
    assert tr.outcome[0] == outcome
    assert tr.searcher_xy[0, 0, 0] == pytest.approx(30.0, abs=0.1)


@pytest.mark.parametrize("rule", ["paper", "simultaneous"])
def test_both_worlds_close_a_step_with_the_same_kernel(rule: str) -> None:
    """The JSBSim world's step, replayed on the kinematic world from the tracks the aircraft flew,
    gives the identical UFV leg, detection and outcome (one step rule for both backends)."""
    m = mission_mod.load("smoke", (*CHASE, f"detection.rule={rule}", "failures.t_max=1"))
    jsb = JsbsimWorld(m)
    episode = Episodes(np.array([0.0]), np.array([np.pi]))  # destination (-300, 0)
    tr = jsb.reset(episode)
    tr.ufv_xy[0] = (75.0, 0.0)  # head-on with searcher 0: a detection within the step under both rules
    start = (tr.searcher_xy.copy(), tr.ufv_xy.copy(), tr.ufv_heading.copy())
    samples = [tr.searcher_xy[0].copy()]
    jsb.on_sample = lambda w: samples.append(w.truth.searcher_xy[0].copy())
    tr = jsb.step(np.array([[2, 3, 1]]))
    assert tr.t[0] == 1 and tr.outcome[0] == Outcome.SUCCESS

    kin = KinematicWorld(m)
    kt = kin.reset(episode)
    kt.searcher_xy[:], kt.ufv_xy[:], kt.ufv_heading[:] = start
    track = np.stack(samples)[None].transpose(0, 2, 1, 3)  # (1, n, S+1, 2)
    n, s = track.shape[1], track.shape[2]
    kt = kin.step_flown(np.broadcast_to(np.arange(s) / (s - 1), (1, n, s)), track, np.full((1, n), s),
                        tr.searcher_heading.copy())
    assert kt.outcome[0] == tr.outcome[0] and kt.t[0] == tr.t[0]
    np.testing.assert_array_equal(kt.ufv_xy, tr.ufv_xy)
    np.testing.assert_array_equal(kt.ufv_heading, tr.ufv_heading)
    np.testing.assert_array_equal(kt.searcher_xy, tr.searcher_xy)


@pytest.mark.parametrize("limit", [30.0, 20.0])
def test_bank_stays_within_the_mission_limit_through_90_degree_actions(limit: float) -> None:
    """The bank of every aircraft, at every autopilot cycle, stays within jsbsim.bank_limit_deg + 1 deg while
    the searchers fly -90 and +90 deg actions (and a 90 deg reversal) in the world."""
    w = JsbsimWorld(mission_mod.load("smoke", (f"jsbsim.bank_limit_deg={limit}", "failures.t_max=3",
                                               "jsbsim.detection_hz=10")))  # every autopilot cycle
    peak = [0.0]

    def watch(world: JsbsimWorld) -> None:
        for i in range(3):
            peak[0] = max(peak[0], abs(world.fdms[0][i].props.phi.get_double_value()))

    w.reset(EPISODE)
    w.on_sample = watch
    for actions in ([0, 4, 0], [4, 0, 4], [2, 2, 2]):
        w.step(np.array([actions]))
    assert limit - 5.0 < math.degrees(peak[0]) <= limit + 1.0
