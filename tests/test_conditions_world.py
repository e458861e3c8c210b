"""The operating conditions in the kinematic kernels: wind triangle and air-mass turns, turbulence, command
loss, attrition and searcher_pd, each wired in, neutral when neutral, and the same however episodes are batched."""

from __future__ import annotations

import math

import numba
import numpy as np
import pytest

from aerosurv_fdm.evaluate import evaluate
from aerosurv_fdm.learn.trainer import Trainer
from aerosurv_fdm.policies.baselines import InterceptPolicy, PursuitPolicy
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world import airmass, chance, physics, turbulence
from aerosurv_fdm.world.base import Outcome
from aerosurv_fdm.world.episodes import counter_uniform, draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld
from aerosurv_fdm.world.params import physics_params

FLIGHT = "searchers: {turn: arc}\ndetection: {rule: simultaneous}"
PAPER = "detection: {rule: paper}"
STRONG = {
    "wind": ("weather.wind_speed_ms=30", "weather.wind_from=random"),
    "turbulence": ("weather.turbulence=severe",),
    "searcher_pd": ("sensing.searcher_pd=0.5",),
    "command_loss": ("comms.command_loss=0.5",),
    "attrition": ("attrition.rate_per_h=3",),
}
NEUTRAL = ("weather.wind_speed_ms=0", "weather.wind_from=random", "weather.wind_from_deg=123",
           "sensing.searcher_pd=1", "comms.command_loss=0", "attrition.rate_per_h=0")


@pytest.fixture
def test_sigmas(monkeypatch):
    """A nonzero turbulence at 'severe' whatever the fitted values are (2 km along and across, 5 deg)."""
    monkeypatch.setitem(turbulence.STATS, "severe", turbulence.TurbulenceStats(2.0, 2.0, 5.0))


def _run(mission, n=400, policy=PursuitPolicy, batch=100_000):
    eps = draw_episodes(rng(3, "episodes"), n, seed=3)
    res = evaluate(lambda: KinematicWorld(mission), policy(mission), Sentinel.for_mission(mission), eps, 3,
                   batch=batch)
    return res.outcomes.copy(), res.steps.copy()


@pytest.mark.parametrize("text", [FLIGHT, PAPER])
def test_neutral_settings_give_the_calm_outcomes(make_mission, text):
    calm, steps = _run(make_mission(text))
    neutral, neutral_steps = _run(make_mission(text, NEUTRAL))
    np.testing.assert_array_equal(calm, neutral)
    np.testing.assert_array_equal(steps, neutral_steps)


@pytest.mark.parametrize("text", [FLIGHT, PAPER])
@pytest.mark.parametrize("knob", sorted(STRONG))
def test_every_knob_changes_some_outcomes(make_mission, test_sigmas, text, knob):
    calm, steps = _run(make_mission(text))
    strong, strong_steps = _run(make_mission(text, STRONG[knob]))
    assert (calm != strong).any() or (steps != strong_steps).any()
    assert (calm != strong).sum() >= 5, (calm != strong).sum()


def test_all_conditions_batched_equal_one_at_a_time(make_mission, test_sigmas):
    m = make_mission(FLIGHT, sum(STRONG.values(), ()))
    whole = _run(m, 60, InterceptPolicy)
    single = _run(m, 60, InterceptPolicy, batch=1)
    np.testing.assert_array_equal(whole[0], single[0])
    np.testing.assert_array_equal(whole[1], single[1])


def test_straight_legs_follow_the_wind_triangle(make_mission):
    p = physics_params(make_mission(FLIGHT))
    a, w = p.searcher_step, 5.0
    tt, txy = np.zeros(physics.TRACK_POINTS), np.zeros((physics.TRACK_POINTS, 2))
    _, x, y, h = airmass.wind_track(0.0, 0.0, 0.0, 0.0, -w, 0.0, p, tt, txy, True)  # headwind
    assert (x, y, h) == pytest.approx((a - w, 0.0, 0.0))
    _, x, y, h = airmass.wind_track(0.0, 0.0, 0.0, 0.0, 0.0, w, p, tt, txy, True)  # crosswind: crab, hold track
    assert (x, y, h) == pytest.approx((math.sqrt(a * a - w * w), 0.0, 0.0), abs=1e-12)


@pytest.mark.parametrize("delta_deg", [-90, -45, 45, 90])
def test_an_arc_turn_in_wind_is_the_still_air_turn_of_the_crab_headings_carried_by_the_air(make_mission, delta_deg):
    p = physics_params(make_mission(FLIGHT))
    wx, wy = 3.0, -4.0
    h, delta = 0.3, math.radians(delta_deg)
    tt, txy = np.zeros(physics.TRACK_POINTS), np.zeros((physics.TRACK_POINTS, 2))
    k, x, y, h_end = airmass.wind_track(10.0, 20.0, h, delta, wx, wy, p, tt, txy, True)
    psi0 = math.atan2(*airmass.crab(h, wx, wy, p.searcher_step)[::-1])
    psi1 = math.atan2(*airmass.crab(h + delta, wx, wy, p.searcher_step)[::-1])
    turn = math.remainder(psi1 - psi0, 2 * math.pi)
    ax, ay, _ = physics.move_searcher(10.0, 20.0, psi0, turn, p, np.empty((4, 2)))
    assert (x, y) == pytest.approx((ax + wx, ay + wy), abs=1e-9)
    assert math.cos(h_end - h - delta) == pytest.approx(1.0)
    assert tt[k - 1] == 1.0 and np.all(np.diff(tt[:k]) > 0)
    corners = airmass.wind_track(10.0, 20.0, h, delta, wx, wy, p, tt, txy, False)
    assert corners[1:3] == (x, y)  # the ends-only leg ends exactly where the chorded one does


def test_in_still_air_the_wind_leg_is_the_calm_leg(make_mission):
    p = physics_params(make_mission(FLIGHT))
    tt, txy = np.zeros(physics.TRACK_POINTS), np.zeros((physics.TRACK_POINTS, 2))
    for delta in np.radians([-90.0, -45.0, 0.0, 45.0, 90.0]):
        calm = physics.searcher_track(1.0, 2.0, 0.7, delta, p, tt.copy(), txy.copy())
        wind = airmass.wind_track(1.0, 2.0, 0.7, delta, 0.0, 0.0, p, tt, txy, True)
        assert wind[0] == calm[0]
        assert wind[1:] == pytest.approx(calm[1:], abs=1e-9)


def test_the_ufv_holds_its_track_at_airspeed_in_the_air(make_mission):
    p = physics_params(make_mission(FLIGHT))
    u, w = p.ufv_step, 4.0
    leg = airmass.ufv_leg_wind(0.0, 0.0, 0.0, 500.0, 0.0, 1.0, 0.0, w, 0.0, p)  # tailwind
    assert leg[3:] == pytest.approx((u + w, 0.0, False))
    leg = airmass.ufv_leg_wind(0.0, 0.0, 0.0, u + w - 0.1, 0.0, 1.0, 0.0, w, 0.0, p)  # reaches it with the wind
    assert leg[5] and leg[3] == u + w - 0.1


def test_a_lost_command_holds_the_course(placed_world):
    world, tr = placed_world("comms: {command_loss: 1.0}", ufv_xy=np.array([[250.0, 0.0]]),
                             dest_xy=np.array([[-300.0, 0.0]]))
    start, h0 = tr.searcher_xy[0].copy(), tr.searcher_heading[0].copy()
    world.step(np.zeros((1, 3), np.int64))  # every searcher asked for the hardest turn
    expected = start + 30.0 * np.stack([np.cos(h0), np.sin(h0)], axis=1)
    np.testing.assert_allclose(tr.searcher_xy[0], expected, atol=1e-9)


@pytest.mark.parametrize("text", [FLIGHT, PAPER])
def test_a_lost_searcher_stops_and_neither_detects_nor_repels(placed_world, text):
    far = [[5000.0, 0.0], [-5000.0, 0.0], [0.0, 5000.0]]
    world, tr = placed_world(f"{text}\nattrition: {{rate_per_h: 100}}", searcher_xy=far,
                             ufv_xy=np.array([[0.0, 250.0]]), dest_xy=np.array([[0.0, -300.0]]))
    world.step(np.full((1, 3), 2))  # rate 10 per step: no loss at t = 0, all lost by t = 1 (odds 1 - e^-10)
    assert tr.searcher_alive[0].all() and tr.outcome[0] == Outcome.RUNNING
    tr.searcher_xy[0, 0] = tr.ufv_xy[0] + [20.0, -100.0]  # searcher 0 right in the UFV's path
    lost_at = tr.searcher_xy[0].copy()
    world.step(np.full((1, 3), 0))
    assert not tr.searcher_alive[0].any()
    assert tr.outcome[0] == Outcome.RUNNING  # no detection by a lost searcher
    assert tr.ufv_xy[0, 0] == pytest.approx(0.0, abs=1e-9)  # no repulsion: straight at its destination
    np.testing.assert_array_equal(tr.searcher_xy[0], lost_at)


def test_a_searcher_that_never_detects_never_succeeds(make_mission):
    outcomes, _ = _run(make_mission(FLIGHT, ("sensing.searcher_pd=0",)), 200)
    assert not (outcomes == Outcome.SUCCESS).any()


def test_the_training_loop_applies_the_conditions(make_mission, tmp_path):
    calm = Trainer(make_mission(FLIGHT), tmp_path / "calm", episodes=200).run()
    lost = Trainer(make_mission(FLIGHT, ("attrition.rate_per_h=5",)), tmp_path / "lost", episodes=200).run()
    assert calm.block_success != lost.block_success


@pytest.mark.parametrize("sets, seen", [((), True), (("sensing.searcher_pd=0",), False)])
def test_flown_tracks_obey_searcher_pd(placed_world, sets, seen):
    """`step_flown` (the JSBSim world's step) applies searcher_pd: a track through the UFV detects only if it may."""
    text = FLIGHT + "".join(f"\nsensing: {{searcher_pd: {s.split('=')[1]}}}" for s in sets)
    world, tr = placed_world(text, ufv_xy=np.array([[0.0, 0.0]]), dest_xy=np.array([[0.0, -300.0]]))
    start = np.array([[55.0, 0.0], [5000.0, 0.0], [-5000.0, 0.0]])
    track = np.stack([start, start - [[30.0, 0.0], [0.0, 0.0], [0.0, 0.0]]], axis=1)[None]  # (1, n, 2, 2)
    world.step_flown(np.broadcast_to([0.0, 1.0], (1, 3, 2)), track, np.full((1, 3), 2), np.zeros((1, 3)))
    assert (tr.outcome[0] == Outcome.SUCCESS) == seen


def test_turbulence_moves_the_leg_end_but_not_the_course_turned_from(placed_world, test_sigmas):
    """A gust's track error does not carry into the next leg: each leg turns from the commanded course."""
    world, tr = placed_world("weather: {turbulence: severe}", ufv_xy=np.array([[250.0, 0.0]]),
                             dest_xy=np.array([[-300.0, 0.0]]))
    h0 = tr.searcher_heading[0].copy()
    for _ in range(3):
        world.step(np.full((1, 3), 2))  # straight on
    assert np.all(np.abs(np.sin(tr.searcher_heading[0] - h0)) > 0.0)  # the reported tracks carry the gust
    np.testing.assert_array_equal(world.conditions.course[0], h0)  # the course held does not


def test_turbulence_draws_are_the_turbulence_streams_counter_uniforms():
    seed, index, t = np.uint64(77), 12, 3
    key = np.uint64(chance.turbulence_key(seed, index, t))  # boxed to a Python int on the way out
    for item in range(8):
        expected = counter_uniform(seed, chance.TURBULENCE, index, t, item)
        assert chance._keyed_uniform(key, item) == expected
        assert _keyed_in_kernel(seed, index, t, item) == expected


@numba.njit
def _keyed_in_kernel(seed, index, t, item):
    return chance._keyed_uniform(chance.turbulence_key(seed, index, t), item)
