"""The paper's kinematics against hand-computed cases: moves, Eq. 6-7, snapping, detection, outcomes, Eq. 1."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aerosurv_fdm.policies.baselines import PursuitPolicy
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world import physics
from aerosurv_fdm.world.base import Outcome
from aerosurv_fdm.world.episodes import draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld

FAR = np.array([[250.0, 0.0]])  # UFV far from every searcher


@pytest.mark.parametrize("action, delta_deg", [(0, -90), (1, -45), (2, 0), (3, 45), (4, 90)])
def test_searcher_flies_30_km_on_the_turned_heading(placed_world, action, delta_deg):
    world, tr = placed_world(ufv_xy=FAR, dest_xy=np.array([[-300.0, 0.0]]))
    start, h0 = tr.searcher_xy[0].copy(), tr.searcher_heading[0].copy()
    world.step(np.full((1, 3), action))
    h = h0 + math.radians(delta_deg)
    expected = start + 30.0 * np.stack([np.cos(h), np.sin(h)], axis=1)
    np.testing.assert_allclose(tr.searcher_xy[0], expected, atol=1e-9)
    np.testing.assert_allclose(np.cos(tr.searcher_heading[0]), np.cos(h), atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(tr.searcher_xy[0] - start, axis=1), 30.0)


def test_ring_start_is_the_pinned_triangle(make_mission):
    world = KinematicWorld(make_mission())
    polar = np.radians([90.0, 210.0, 330.0])
    np.testing.assert_allclose(world.start_xy, 100 * np.stack([np.cos(polar), np.sin(polar)], axis=1), atol=1e-9)
    np.testing.assert_allclose(np.cos(world.start_heading - polar), 1.0)


@pytest.mark.parametrize("dd, printed, continuous", [
    (0.0, 210.0, 210.0), (10.0, 150.0, 150.0), (29.9, 30.6, 30.6), (30.0, 210.0, 30.0), (500.0, 210.0, 30.0),
])
def test_attraction_both_branches_and_threshold(make_mission, dd, printed, continuous):
    p = physics.pack(make_mission())
    q = physics.pack(make_mission(overrides=("ufv.far_field=continuous",)))
    assert physics.attraction(dd, p) == pytest.approx(printed)
    assert physics.attraction(dd, q) == pytest.approx(continuous)


@pytest.mark.parametrize("di, force", [(0.0, 60.0), (10.0, 57.0), (100.0, 30.0), (199.0, 0.3), (200.0, 0.0),
                                       (450.0, 0.0)])
def test_repulsion_both_branches_and_threshold(make_mission, di, force):
    assert physics.repulsion(di, physics.pack(make_mission())) == pytest.approx(force)


def test_resultant_force_is_attraction_plus_repulsions(make_mission):
    p = physics.pack(make_mission())
    searchers = np.array([[0.0, 100.0], [0.0, -150.0], [400.0, 0.0]])  # 30 down, 15 up, out of range
    fx, fy = physics.ufv_force(0.0, 0.0, 100.0, 0.0, searchers, p)
    assert (fx, fy) == pytest.approx((210.0, -30.0 + 15.0))


def test_ufv_steers_along_the_resultant_force(placed_world):
    world, tr = placed_world(ufv_xy=np.array([[0.0, 0.0]]), dest_xy=np.array([[300.0, 0.0]]),
                             searcher_xy=np.array([[[-30.0, 130.0], [-30.0, -500.0], [-30.0, 500.0]]]),
                             searcher_heading=np.full((1, 3), math.pi))
    world.step(np.full((1, 3), 2))  # straight on: searcher 0 moves to (-60, 130)
    d = math.hypot(60.0, 130.0)
    fr = -0.3 * d + 60.0
    fx, fy = 210.0 + fr * 60.0 / d, fr * -130.0 / d
    heading = math.atan2(fy, fx)
    assert tr.ufv_heading[0] == pytest.approx(heading)
    np.testing.assert_allclose(tr.ufv_xy[0], 45.0 * np.array([math.cos(heading), math.sin(heading)]))


def test_ufv_snaps_onto_a_destination_within_one_step(placed_world):
    world, tr = placed_world(ufv_xy=np.array([[-260.0, 0.0]]), dest_xy=np.array([[-300.0, 0.0]]))
    world.step(np.full((1, 3), 2))
    np.testing.assert_array_equal(tr.ufv_xy[0], [-300.0, 0.0])
    assert tr.outcome[0] == Outcome.REACHED


def test_ufv_just_beyond_one_step_does_not_snap(placed_world):
    world, tr = placed_world(ufv_xy=np.array([[-254.0, 0.0]]), dest_xy=np.array([[-300.0, 0.0]]),
                             searcher_xy=np.array([[[400.0, 0.0]] * 3]))
    world.step(np.full((1, 3), 2))
    assert tr.ufv_xy[0, 0] == pytest.approx(-299.0)
    assert tr.outcome[0] == Outcome.RUNNING


@pytest.mark.parametrize("offset, seen", [(50.0, True), (50.0 + 1e-9, False), (49.0, True)])
def test_detection_is_inclusive_at_the_radius(placed_world, offset, seen):
    # searcher 0 starts at (0, 100) heading north and flies to (0, 130); the UFV sits still at its destination
    world, tr = placed_world(ufv_xy=np.array([[offset, 130.0]]), dest_xy=np.array([[offset, 130.0]]))
    world.step(np.full((1, 3), 2))
    assert bool(tr.outcome[0] == Outcome.SUCCESS) == seen


def test_detection_after_the_ufv_move_wins_over_reaching(placed_world):
    world, tr = placed_world(ufv_xy=np.array([[0.0, 200.0]]), dest_xy=np.array([[0.0, 170.0]]))
    world.step(np.full((1, 3), 2))  # searcher 0 at (0, 130): 70 km before, 40 km after the UFV's move
    assert tr.outcome[0] == Outcome.SUCCESS


@pytest.mark.parametrize("mode, outcome", [("swept", Outcome.SUCCESS), ("point", Outcome.REACHED)])
def test_swept_detection_catches_a_pass_between_points(placed_world, mode, outcome):
    # searcher 0 flies (0, 100) -> (0, 130); the UFV waits at (49, 115): 51.2 km from both ends, 49 from the leg
    still = np.array([[49.0, 115.0]])
    world, tr = placed_world(f"detection: {{mode: {mode}}}", ufv_xy=still, dest_xy=still)
    world.step(np.full((1, 3), 2))
    assert tr.outcome[0] == outcome


def test_escape_needs_the_failure_switched_on(placed_world):
    text = "ufv: {b1: 10}\nfailures: {escaped: false}"
    world, tr = placed_world(text, ufv_xy=np.array([[0.0, 290.0]]), dest_xy=np.array([[0.0, -300.0]]),
                             searcher_xy=np.array([[[0.0, 200.0], [0.0, -500.0], [0.0, -500.0]]]),
                             searcher_heading=np.full((1, 3), -math.pi / 2))
    world.step(np.full((1, 3), 2))
    assert np.hypot(*tr.ufv_xy[0]) > 300.0 and tr.outcome[0] == Outcome.RUNNING
    world2, tr2 = placed_world("ufv: {b1: 10}", ufv_xy=np.array([[0.0, 290.0]]), dest_xy=np.array([[0.0, -300.0]]),
                               searcher_xy=np.array([[[0.0, 200.0], [0.0, -500.0], [0.0, -500.0]]]),
                               searcher_heading=np.full((1, 3), -math.pi / 2))
    world2.step(np.full((1, 3), 2))
    assert tr2.outcome[0] == Outcome.ESCAPED


def test_timeout_after_t_max_steps(placed_world):
    world, tr = placed_world("failures: {t_max: 3}")
    for _ in range(3):
        assert tr.outcome[0] == Outcome.RUNNING
        world.step(np.full((1, 3), 0))  # circle away from the UFV crossing at the far side
    assert tr.outcome[0] == Outcome.TIMEOUT and tr.t[0] == 3


def test_finished_episodes_ignore_further_steps(placed_world):
    world, tr = placed_world("failures: {t_max: 1}")
    world.step(np.full((1, 3), 0))
    before = tr.searcher_xy.copy()
    world.step(np.full((1, 3), 4))
    np.testing.assert_array_equal(tr.searcher_xy, before)


def test_eq1_rewards(placed_world):
    world, tr = placed_world()
    tr.ufv_xy[0] = [0.0, 0.0]
    tr.searcher_xy[0] = [[60.0, 0.0], [0.0, 120.0], [-300.0, 0.0]]
    tr.outcome[0] = Outcome.REACHED
    np.testing.assert_allclose(world.rewards()[0], [-60 / 600, -120 / 600, -300 / 600])
    tr.outcome[0] = Outcome.SUCCESS
    np.testing.assert_allclose(world.rewards()[0], [1.0, 1.0, 1.0])


def test_failure_reward_uses_the_diameter_of_the_area_flown(make_mission):
    world = KinematicWorld(make_mission(), radius_km=200.0)
    tr = world.reset(draw_episodes(rng(1, "episodes"), 1))
    tr.ufv_xy[0], tr.searcher_xy[0] = [0.0, 0.0], [[40.0, 0.0]] * 3
    tr.outcome[0] = Outcome.TIMEOUT
    np.testing.assert_allclose(world.rewards()[0], -40 / 400)


def test_arc_turn_endpoint_matches_geometry(make_mission):
    m = make_mission("searchers: {turn: arc, turn_delay_s: 0}")
    p = physics.pack(m)
    r = p[physics.TURN_RADIUS]
    assert r == pytest.approx(83.333**2 / (9.80665 * math.tan(math.radians(30))) / 1000, rel=1e-4)
    path = np.empty((4, 2))
    x, y, h = physics.move_searcher(0.0, 0.0, 0.0, math.pi / 2, p, path)
    # quarter circle to (r, r), then north for the remaining 30 - r*pi/2 km
    assert (x, y) == pytest.approx((r, r + 30.0 - r * math.pi / 2))
    assert h == pytest.approx(math.pi / 2)


def _run(mission, seed: int, n: int, batch: int):
    from aerosurv_fdm.evaluate import evaluate

    eps = draw_episodes(rng(seed, "episodes"), n)
    return evaluate(lambda: KinematicWorld(mission), PursuitPolicy(mission), Sentinel.for_mission(mission), eps,
                    seed, batch=batch)


def test_same_seed_same_episodes_other_seed_other(make_mission):
    m = make_mission()
    a, b, c = _run(m, 3, 300, 300), _run(m, 3, 300, 300), _run(m, 4, 300, 300)
    np.testing.assert_array_equal(a.outcomes, b.outcomes)
    np.testing.assert_array_equal(a.steps, b.steps)
    assert (a.outcomes != c.outcomes).any() or (a.steps != c.steps).any()
    e1, e2 = draw_episodes(rng(3, "episodes"), 5), draw_episodes(rng(4, "episodes"), 5)
    assert not np.allclose(e1.entry_angle, e2.entry_angle)


def test_batch_equals_one_at_a_time(make_mission):
    m = make_mission()
    batched, single = _run(m, 5, 120, 120), _run(m, 5, 120, 1)
    np.testing.assert_array_equal(batched.outcomes, single.outcomes)
    np.testing.assert_array_equal(batched.steps, single.steps)


def test_any_number_of_searchers(make_mission):
    for n in (1, 2, 5):
        m = make_mission(f"searchers: {{count: {n}}}")
        res = _run(m, 1, 200, 200)
        assert len(res.outcomes) == 200 and (res.outcomes != Outcome.RUNNING).all()


def test_decision_uniforms_depend_only_on_seed_episode_step_searcher():
    from aerosurv_fdm.world.episodes import decision_uniforms

    idx, t = np.arange(1000), np.full(1000, 3)
    u = decision_uniforms(7, idx, t, 3)
    assert u.shape == (1000, 3) and (u >= 0).all() and (u < 1).all()
    # any subset, in any order, gets the same numbers
    pick = np.array([999, 4, 500])
    np.testing.assert_array_equal(decision_uniforms(7, idx[pick], t[pick], 3), u[pick])
    # another seed, step or searcher count changes them; roughly uniform and uncorrelated
    assert not np.allclose(decision_uniforms(8, idx, t, 3), u)
    assert not np.allclose(decision_uniforms(7, idx, t + 1, 3), u)
    counts = np.histogram(u, bins=10, range=(0, 1))[0]
    assert counts.min() > 240 and counts.max() < 360
    assert abs(np.corrcoef(u[:, 0], u[:, 1])[0, 1]) < 0.1


def test_random_policy_batch_equals_one_at_a_time(make_mission):
    from aerosurv_fdm.evaluate import evaluate
    from aerosurv_fdm.policies.baselines import RandomPolicy

    m = make_mission()
    eps = draw_episodes(rng(5, "episodes"), 60)
    run = [evaluate(lambda: KinematicWorld(m), RandomPolicy(m), Sentinel.for_mission(m), eps, 5, batch=b)
           for b in (60, 7, 1)]
    for other in run[1:]:
        np.testing.assert_array_equal(run[0].outcomes, other.outcomes)
        np.testing.assert_array_equal(run[0].steps, other.steps)
