"""The paper's kinematics against hand-computed cases: moves, Eq. 6-7, snapping, detection, outcomes, Eq. 1."""

from __future__ import annotations

import math

import numpy as np
import pytest

from aerosurv_fdm.policies.baselines import PursuitPolicy
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world import physics, rules
from aerosurv_fdm.world.base import Outcome
from aerosurv_fdm.world.episodes import draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld
from aerosurv_fdm.world.params import EpisodeConditions, physics_params

FAR = np.array([[250.0, 0.0]])  # UFV far from every searcher
PAPER = "detection: {rule: paper}"  # the paper's discrete detection rule
NO_REPULSION = "ufv: {a2: 0, b2: 0}"  # the UFV flies straight at its destination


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
    p = physics_params(make_mission())
    q = physics_params(make_mission(overrides=("ufv.far_field=continuous",)))
    assert rules.attraction(dd, p) == pytest.approx(printed)
    assert rules.attraction(dd, q) == pytest.approx(continuous)


@pytest.mark.parametrize("di, force", [(0.0, 60.0), (10.0, 57.0), (100.0, 30.0), (199.0, 0.3), (200.0, 0.0),
                                       (450.0, 0.0)])
def test_repulsion_both_branches_and_threshold(make_mission, di, force):
    assert rules.repulsion(di, physics_params(make_mission())) == pytest.approx(force)


def test_resultant_force_is_attraction_plus_repulsions(make_mission):
    p = physics_params(make_mission())
    searchers = np.array([[0.0, 100.0], [0.0, -150.0], [400.0, 0.0]])  # 30 down, 15 up, out of range
    fx, fy = rules.ufv_force(0.0, 0.0, 100.0, 0.0, searchers, p)
    assert (fx, fy) == pytest.approx((210.0, -30.0 + 15.0))


@pytest.mark.parametrize("rule, x_seen", [("paper", -60.0), ("simultaneous", -30.0)])
def test_ufv_steers_along_the_resultant_force(placed_world, rule, x_seen):
    """The paper's UFV reacts to the searchers' new positions, the simultaneous one to where they start."""
    world, tr = placed_world(f"detection: {{rule: {rule}}}", ufv_xy=np.array([[0.0, 0.0]]),
                             dest_xy=np.array([[300.0, 0.0]]),
                             searcher_xy=np.array([[[-30.0, 130.0], [-30.0, -500.0], [-30.0, 500.0]]]),
                             searcher_heading=np.full((1, 3), math.pi))
    world.step(np.full((1, 3), 2))  # straight on: searcher 0 moves from (-30, 130) to (-60, 130)
    d = math.hypot(x_seen, 130.0)
    fr = -0.3 * d + 60.0
    fx, fy = 210.0 - fr * x_seen / d, fr * -130.0 / d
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
    world, tr = placed_world(PAPER, ufv_xy=np.array([[offset, 130.0]]), dest_xy=np.array([[offset, 130.0]]))
    world.step(np.full((1, 3), 2))
    assert bool(tr.outcome[0] == Outcome.SUCCESS) == seen


def test_detection_after_the_ufv_move_wins_over_reaching(placed_world):
    world, tr = placed_world(PAPER, ufv_xy=np.array([[0.0, 200.0]]), dest_xy=np.array([[0.0, 170.0]]))
    world.step(np.full((1, 3), 2))  # searcher 0 at (0, 130): 70 km before, 40 km after the UFV's move
    assert tr.outcome[0] == Outcome.SUCCESS


@pytest.mark.parametrize("mode, outcome", [("swept", Outcome.SUCCESS), ("point", Outcome.REACHED)])
def test_swept_detection_catches_a_pass_between_points(placed_world, mode, outcome):
    # searcher 0 flies (0, 100) -> (0, 130); the UFV waits at (49, 115): 51.2 km from both ends, 49 from the leg
    still = np.array([[49.0, 115.0]])
    world, tr = placed_world(f"detection: {{rule: paper, mode: {mode}}}", ufv_xy=still, dest_xy=still)
    world.step(np.full((1, 3), 2))
    assert tr.outcome[0] == outcome


# --- the simultaneous rule: searchers and UFV move at the same time -----------------------------------


def _pair(placed_world, rule: str, ufv: tuple, dest: tuple):
    """Searcher 0 flies (0, 100) -> (0, 130) north; the others are far away; the UFV flies straight."""
    world, tr = placed_world(f"{NO_REPULSION}\ndetection: {{rule: {rule}}}", ufv_xy=np.array([ufv]),
                             dest_xy=np.array([dest]),
                             searcher_xy=np.array([[[0.0, 100.0], [-2000.0, 0.0], [2000.0, 0.0]]]),
                             searcher_heading=np.full((1, 3), math.pi / 2))
    world.step(np.full((1, 3), 2))
    return tr


def test_head_on_legs_crossing_mid_step_are_a_detection(placed_world):
    # the UFV flies (40, 137.5) -> (40, 92.5): 54.8 km apart at both ends of the step, 40 km at mid-step
    assert math.hypot(40.0, 37.5) > 50.0
    tr = _pair(placed_world, "simultaneous", (40.0, 137.5), (40.0, -300.0))
    assert tr.outcome[0] == Outcome.SUCCESS
    # the truth holds the moment of detection: 50 km apart, when the gap along y has closed to 30 km
    assert np.hypot(*(tr.ufv_xy[0] - tr.searcher_xy[0, 0])) == pytest.approx(50.0)
    tau = (37.5 - 30.0) / 75.0
    np.testing.assert_allclose(tr.searcher_xy[0, 0], [0.0, 100.0 + 30.0 * tau], atol=1e-9)


def test_parallel_legs_60_km_apart_are_no_detection(placed_world):
    for rule in ("simultaneous", "paper"):
        tr = _pair(placed_world, rule, (60.0, 100.0), (60.0, 300.0))
        assert tr.outcome[0] == Outcome.RUNNING


def test_a_ufv_outrunning_a_searcher_behind_it_is_seen_only_by_the_paper_rule(placed_world):
    # 75 km ahead, 450 km/h vs 300 km/h: the gap opens to 90 km; the paper rule compares the searcher's new
    # position (0, 130) with the UFV's old one (0, 175): 45 km
    assert _pair(placed_world, "simultaneous", (0.0, 175.0), (0.0, 400.0)).outcome[0] == Outcome.RUNNING
    assert _pair(placed_world, "paper", (0.0, 175.0), (0.0, 400.0)).outcome[0] == Outcome.SUCCESS


def test_a_leg_onto_the_destination_ends_there(placed_world):
    # the UFV reaches (0, 175) from (0, 205) after 2/3 of the step, 75 - 30 * 2/3 = 55 km from searcher 0
    # (which ends the step 45 km from that point, too late)
    tr = _pair(placed_world, "simultaneous", (0.0, 205.0), (0.0, 175.0))
    assert tr.outcome[0] == Outcome.REACHED


def _arc_path(x, y, h, delta, p, tau):
    """Positions at step fractions tau of the arc turn model (roll-in, arc, straight), independent of physics.py."""
    step, d, r = p.searcher_step, min(p.turn_delay, p.searcher_step), p.turn_radius
    arc = min(r * abs(delta), step - d)
    side, turned = math.copysign(1.0, delta), math.copysign(arc / r, delta)
    s = np.asarray(tau) * step
    px, py = x + np.minimum(s, d) * math.cos(h), y + np.minimum(s, d) * math.sin(h)
    on_arc = np.clip(s - d, 0.0, arc) / r * side
    px = px + side * r * (np.sin(h + on_arc) - math.sin(h))
    py = py + side * r * (math.cos(h) - np.cos(h + on_arc))
    rest = np.maximum(s - d - arc, 0.0)
    return px + rest * math.cos(h + turned), py + rest * math.sin(h + turned)


def _dense_closest(x, y, h, delta, p, u0, v, samples=10_000):
    """Closest simultaneous distance over the step, the arc model sampled densely, and the fraction of the step
    at which it falls."""
    tau = np.linspace(0.0, 1.0, samples + 1)
    px, py = _arc_path(x, y, h, delta, p, tau)
    gap = np.hypot(px - (u0[0] + v[0] * tau), py - (u0[1] + v[1] * tau))
    k = int(np.argmin(gap))
    return float(gap[k]), float(tau[k])


def test_at_a_detection_every_searcher_is_where_it_was_at_that_instant(placed_world):
    """Far searchers mid-turn (kept as track ends by the kernel) are placed on their arcs at the hit instant."""
    world, tr = placed_world(f"{NO_REPULSION}\nsearchers: {{turn: arc}}", ufv_xy=np.array([[40.0, 137.5]]),
                             dest_xy=np.array([[40.0, -300.0]]),
                             searcher_xy=np.array([[[0.0, 100.0], [-2000.0, 0.0], [2000.0, 0.0]]]),
                             searcher_heading=np.full((1, 3), math.pi / 2))
    start = tr.searcher_xy[0].copy()
    world.step(np.array([[2, 4, 0]]))
    assert tr.outcome[0] == Outcome.SUCCESS
    tau = (tr.ufv_xy[0, 1] - 137.5) / -45.0
    for i, delta in ((1, math.pi / 2), (2, -math.pi / 2)):
        px, py = _arc_path(start[i, 0], start[i, 1], math.pi / 2, delta, world.params, tau)
        np.testing.assert_allclose(tr.searcher_xy[0, i], [px, py], atol=1e-3)  # the chords' 1 m tolerance


def test_arc_turns_detect_within_a_metre_of_dense_sampling(make_mission):
    """Random arc legs against straight UFV legs: the kernel's closest approach (chords) agrees with 10^4
    samples per step of the exact arc to within 3 m (the chords stray <= 1 m from the arc)."""
    m = make_mission(f"{NO_REPULSION}\nsearchers: {{turn: arc}}")
    p = physics_params(m)
    gen = np.random.default_rng(11)
    deltas = np.radians(np.asarray(m.actions.deltas_deg, dtype=float))
    on_arc = 0  # cases whose closest approach falls while the searcher is on its arc (the chords' own test)
    for _ in range(150):
        x, y, h = gen.uniform(-100, 100), gen.uniform(-100, 100), gen.uniform(-math.pi, math.pi)
        a = int(gen.choice([0, 1, 3, 4]))
        uh = gen.uniform(-math.pi, math.pi)
        v = 45.0 * np.array([math.cos(uh), math.sin(uh)])
        path = np.empty((4, 2))
        mid_xy = physics.move_searcher(x, y, h, deltas[a] * gen.uniform(0.2, 0.6), p, path)[:2]  # near the turn
        u0 = np.array(mid_xy) + gen.uniform(30, 70) * np.array([math.cos(uh + 1.3), math.sin(uh + 1.3)]) - 0.3 * v
        closest, at = _dense_closest(x, y, h, deltas[a], p, u0, v)
        d = min(p.turn_delay, p.searcher_step)
        arc = min(p.turn_radius * abs(deltas[a]), p.searcher_step - d)
        on_arc += d / p.searcher_step < at < (d + arc) / p.searcher_step
        for margin, seen in ((0.003, True), (-0.003, False)):
            q = p._replace(detect=closest + margin)
            sxy = np.array([[[x, y], [5000.0, 0.0], [-5000.0, 0.0]]])
            sh = np.array([[h, 0.0, 0.0]])
            uxy, uhs = u0[None].copy(), np.array([uh])
            dest = (u0 + 1000.0 * v / 45.0)[None]
            t, outcome = np.zeros(1, np.int64), np.zeros(1, np.int8)
            cond = EpisodeConditions(np.uint64(0), np.zeros(1, np.int64), np.zeros((1, 2)), np.ones((1, 3), np.bool_),
                                     sh.copy(), np.full(1, np.nan))
            physics.step(sxy, sh, np.array([[a, 2, 2]]), deltas, uxy, uhs, dest, t, outcome, q, cond)
            assert (outcome[0] == Outcome.SUCCESS) == seen, (closest, margin)
    assert on_arc >= 10, on_arc  # the arc is ~2 km of the 30 km step: 18 of these 150 cases meet it there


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
    p = physics_params(m)
    r = p.turn_radius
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
