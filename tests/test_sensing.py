"""The sensed target picture (mission.sensing, radar.py): what each knob does to the states, that every caller
sees the same picture of the same episode, and that the neutral settings read the truth exactly."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.conditions import SensingConfig
from aerosurv_fdm.env import parallel_env
from aerosurv_fdm.evaluate import evaluate
from aerosurv_fdm.geodesy import wrap_pi
from aerosurv_fdm.learn.loop import Draws, Scene, UpdateLogBuffers, WorldArrays, train_chunk
from aerosurv_fdm.learn.psev import PsevRates, Tables
from aerosurv_fdm.learn.rbf import RbfGrid
from aerosurv_fdm.mavlink.session import FlyOptions, fly
from aerosurv_fdm.policies import start_episodes
from aerosurv_fdm.policies.resolve import make_policy
from aerosurv_fdm.radar import radar_of
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world import rules
from aerosurv_fdm.world.episodes import decision_uniforms, draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld

SEED = 7


def _mission(*sets: str) -> mission_mod.Mission:
    return mission_mod.load("flight-cond2", tuple(f"sensing.{s}" for s in sets))


class _Recording:
    """Intercept, remembering every batch of states it was shown."""

    def __init__(self, mission: mission_mod.Mission) -> None:
        self.inner, self.seen = make_policy("intercept", mission), []

    def act(self, states: np.ndarray, uniforms: np.ndarray) -> np.ndarray:
        self.seen.append(states.copy())
        return self.inner.act(states, uniforms)


def _fly(mission: mission_mod.Mission, episodes: int, batch: int) -> tuple[list[np.ndarray], np.ndarray]:
    """Every episode's states (steps, n, k) under intercept, and the outcomes."""
    policy = _Recording(mission)
    eps = draw_episodes(rng(SEED, "episodes"), episodes, SEED)
    res = evaluate(lambda: KinematicWorld(mission), policy, Sentinel.for_mission(mission), eps, SEED, batch=batch)
    return [np.stack(_calls_of(policy.seen, res.steps, batch, e)) for e in range(episodes)], res.outcomes


def _calls_of(seen: list[np.ndarray], steps: np.ndarray, batch: int, e: int) -> list[np.ndarray]:
    """The states episode e was shown, one per step, from the recorded calls of its batch."""
    lo = (e // batch) * batch
    before = 0
    for b0 in range(0, lo, batch):
        before += int(steps[b0:b0 + batch].max())
    return [seen[before + t][e - lo] for t in range(int(steps[e]))]


def _truths(mission: mission_mod.Mission, episodes: int, steps: int = 10**9):
    """Fly intercept on the truth (calm sentinel), keeping every step's truth and calm states (first `steps`)."""
    calm = dataclasses.replace(mission, sensing=SensingConfig())
    world, sentinel = KinematicWorld(calm), Sentinel.for_mission(calm)
    policy = make_policy("intercept", calm)
    truth = world.reset(draw_episodes(rng(SEED, "episodes"), episodes, SEED))
    frames = []
    while truth.running.any() and len(frames) < steps:
        states = sentinel.observe(truth)
        frames.append((dataclasses.replace(truth, searcher_xy=truth.searcher_xy.copy(),
                                           searcher_heading=truth.searcher_heading.copy(), ufv_xy=truth.ufv_xy.copy(),
                                           ufv_heading=truth.ufv_heading.copy(), t=truth.t.copy(),
                                           outcome=truth.outcome.copy()), states))
        truth = world.step(policy.act(states, None))
    return frames


def _pictures(mission: mission_mod.Mission, frames) -> list[tuple[np.ndarray, np.ndarray]]:
    """The sensed picture (xy, heading) at each recorded truth, observed in order."""
    sentinel = Sentinel.for_mission(mission)
    out = []
    for truth, _ in frames:
        sentinel.observe(truth)
        out.append((sentinel.track.xy.copy(), sentinel.track.h.copy()))
    return out


def test_neutral_settings_read_the_truth_exactly():
    frames = _truths(_mission(), 40)
    written = _mission("radar_pd=1.0", "radar_sigma_km=0", "radar_period_steps=1", "radar_latency_steps=0")
    assert not Sentinel.for_mission(written).radar.active
    forced = Sentinel.for_mission(written)
    forced.radar = forced.radar._replace(active=True)  # the radar's own code path, at neutral settings
    for truth, calm in frames:
        np.testing.assert_array_equal(forced.observe(truth), calm)
        np.testing.assert_array_equal(forced.track.xy[truth.running], truth.ufv_xy[truth.running])


def test_a_radar_that_never_updates_keeps_the_first_picture_propagated():
    m = _mission("radar_pd=0")
    frames = _truths(m, 20)
    first = frames[0][0]
    step = m.ufv.speed_kmh * m.dt_h
    for (truth, _), (xy, h) in zip(frames, _pictures(m, frames)):
        live = truth.running
        t = truth.t[live][:, None]
        expected = first.ufv_xy[live] + t * step * np.stack([np.cos(first.ufv_heading[live]),
                                                             np.sin(first.ufv_heading[live])], axis=1)
        np.testing.assert_allclose(xy[live], expected, atol=1e-9)
        np.testing.assert_array_equal(h[live], first.ufv_heading[live])


def test_a_scan_every_k_steps_updates_only_then():
    m = _mission("radar_period_steps=3")
    frames = _truths(m, 20)
    step = m.ufv.speed_kmh * m.dt_h
    pictures, moved = _pictures(m, frames), 0
    for k, ((truth, _), (xy, h)) in enumerate(zip(frames, pictures)):
        live = truth.running
        last = frames[k - k % 3][0]  # the last scan step (every episode's step is k while it runs)
        age = k % 3
        expected = last.ufv_xy[live] + age * step * np.stack([np.cos(last.ufv_heading[live]),
                                                              np.sin(last.ufv_heading[live])], axis=1)
        np.testing.assert_allclose(xy[live], expected, atol=1e-9)
        np.testing.assert_array_equal(h[live], last.ufv_heading[live])
        moved += age > 0 and not np.allclose(xy[live], truth.ufv_xy[live], atol=1e-6)
    assert moved  # a repelled UFV leaves the propagated track between scans


def test_latency_gives_the_truth_of_that_many_steps_ago():
    m = _mission("radar_latency_steps=2")
    frames = _truths(m, 20)
    for k, ((truth, _), (xy, h)) in enumerate(zip(frames, _pictures(m, frames))):
        live = truth.running
        old = frames[max(k - 2, 0)][0]
        np.testing.assert_array_equal(xy[live], old.ufv_xy[live])
        np.testing.assert_array_equal(h[live], old.ufv_heading[live])


def test_noise_has_the_requested_spread():
    m = _mission("radar_sigma_km=10", "radar_heading_sigma_deg=20")
    frames = _truths(m, 4000, steps=3)
    err, herr = [], []
    for (truth, _), (xy, h) in zip(frames, _pictures(m, frames)):
        live = truth.running
        err.append((xy - truth.ufv_xy)[live].reshape(-1))
        herr.append(wrap_pi(h - truth.ufv_heading)[live])
    err, herr = np.concatenate(err), np.degrees(np.concatenate(herr))
    # about 24 000 position and 12 000 heading errors: the sample sd is within 1 % of sigma (1 se), 5 % is 5 se
    assert err.std() == pytest.approx(10.0, rel=0.05) and abs(err.mean()) < 0.5
    assert herr.std() == pytest.approx(20.0, rel=0.05) and abs(herr.mean()) < 1.0
    assert abs(np.corrcoef(err[0::2], err[1::2])[0, 1]) < 0.05  # the two axes are independent


def test_a_scan_succeeds_with_probability_pd_independently_per_step():
    m = _mission("radar_pd=0.5")
    sentinel, fresh = Sentinel.for_mission(m), []
    for truth, _ in _truths(m, 4000, steps=3):
        sentinel.observe(truth)
        fresh.append(sentinel.track.report_t == truth.t)
        live = truth.running  # the episodes still running at step 2 (over 3600): the others are not observed
    fresh = [f[live] for f in fresh]
    assert fresh[0].all()  # the first picture always arrives
    # a rate's standard error is under 0.009, so 0.04 is over 4 of them
    assert fresh[1].mean() == pytest.approx(0.5, abs=0.04) and fresh[2].mean() == pytest.approx(0.5, abs=0.04)
    assert (fresh[1] & fresh[2]).mean() == pytest.approx(0.25, abs=0.04)


def test_the_same_episode_gives_the_same_picture_alone_in_a_batch_and_in_the_env():
    m = _mission("radar_pd=0.5", "radar_sigma_km=20", "radar_period_steps=2", "radar_latency_steps=1",
                 "radar_heading_sigma_deg=10")
    alone, out1 = _fly(m, 6, batch=1)
    together, out6 = _fly(m, 6, batch=6)
    np.testing.assert_array_equal(out1, out6)
    for a, b in zip(alone, together):
        np.testing.assert_array_equal(a, b)
    env, policy = parallel_env(m), make_policy("intercept", m)
    for e in range(3):
        obs, _ = env.reset(seed=SEED if e == 0 else None)
        start_episodes(policy, np.ones(1, dtype=bool))
        for t in range(len(alone[e])):
            states = np.stack([obs[a] for a in env.possible_agents])[None]
            np.testing.assert_array_equal(states[0], alone[e][t])
            actions = policy.act(states, decision_uniforms(SEED, np.array([e]), np.array([t]), 3))[0]
            obs, *_ = env.step({a: int(x) for a, x in zip(env.possible_agents, actions)})


def test_the_psev_loop_sees_the_python_sentinels_picture():
    m = _mission("radar_pd=0.5", "radar_sigma_km=20", "radar_period_steps=2", "radar_latency_steps=1")
    grid, world = RbfGrid.from_mission(m), KinematicWorld(m)
    eps = draw_episodes(rng(SEED, "episodes"), 3, SEED)
    truth = world.reset(eps)
    draws = Draws(np.full(3, 90.0), rng(SEED, "policy").random((3, rules.step_limit(world.params), 3)))
    scene = Scene(world.deltas, world.params, 600.0, m.reward.r, world.params.diameter,
                  radar_of(m.sensing, world.params.ufv_step))
    log = UpdateLogBuffers(np.empty((0, grid.inputs)), np.empty(0, np.int64), np.empty(0))
    log_s, log_a, _, count = train_chunk(Tables.zeros(grid).arrays(), WorldArrays.of(truth, world.conditions), scene,
                                         draws, grid.shape(), PsevRates(eta=0.0, gamma=0.9), grid.scratch(), log)
    taus, at = truth.t.copy(), 0
    for e in range(3):  # the log holds each episode's decisions last step first: replay them in order
        tau = int(taus[e])
        s = log_s[at:at + tau * 3].reshape(tau, 3, -1)[::-1]
        a = log_a[at:at + tau * 3].reshape(tau, 3)[::-1]
        at += tau * 3
        replay, sentinel = KinematicWorld(m), Sentinel.for_mission(m)
        tr = replay.reset(eps.take(slice(e, e + 1)))
        for k in range(tau):
            np.testing.assert_array_equal(sentinel.observe(tr)[0], s[k])
            tr = replay.step(a[k][None])
    assert at == count


@pytest.mark.parametrize("knob", ["radar_pd=0.2", "radar_sigma_km=30", "radar_heading_sigma_deg=60",
                                  "radar_period_steps=4", "radar_latency_steps=3"])
def test_each_knob_changes_some_intercept_outcomes(knob):
    _, calm = _fly(_mission(), 200, batch=200)
    _, sensed = _fly(_mission(knob), 200, batch=200)
    assert (calm != sensed).any()


def test_a_mavlink_pilot_sees_the_picture_direct_guidance_sees():
    m = mission_mod.loads("sensing: {radar_pd: 0.5, radar_sigma_km: 20, radar_period_steps: 2, "
                          "radar_latency_steps: 1}", "<test>")
    runs = {g: fly(m, make_policy("intercept", m), FlyOptions(guidance=g), 30, seed=3) for g in ("direct", "mavlink")}
    calm = mission_mod.loads("", "<test>")
    assert runs["mavlink"]["outcomes"] == runs["direct"]["outcomes"]
    assert runs["mavlink"]["steps"] == runs["direct"]["steps"]
    assert runs["direct"]["steps"] != fly(calm, make_policy("intercept", calm), FlyOptions(), 30, seed=3)["steps"]
