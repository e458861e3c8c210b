"""The PettingZoo environment: the API and seed tests, the same episodes and rates as `evaluate`, the end flags."""

from __future__ import annotations

import gc
import warnings
import weakref
from functools import partial

import numpy as np
import pytest
from pettingzoo.test import parallel_api_test, parallel_seed_test

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.env import parallel_env
from aerosurv_fdm.evaluate import evaluate
from aerosurv_fdm.policies.baselines import PursuitPolicy, RandomPolicy
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.backends import make_world
from aerosurv_fdm.world.base import Outcome
from aerosurv_fdm.world.episodes import draw_episodes, rng


def _play(env, choose, episodes: int, seed: int) -> list[dict]:
    """Run `episodes` episodes; `choose(observations) -> actions`; the final infos and rewards of each."""
    ends = []
    for e in range(episodes):
        obs, _ = env.reset(seed=seed if e == 0 else None)
        while env.agents:
            obs, rewards, terminated, truncated, infos = env.step(choose(obs))
        ends.append({**infos["searcher_0"], "rewards": rewards, "terminated": terminated, "truncated": truncated})
    return ends


def test_pettingzoo_api_and_seed_tests_pass():
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the API test reports what it dislikes as warnings
        parallel_api_test(parallel_env("paper-cond2"), num_cycles=1000)
        parallel_seed_test(partial(parallel_env, "paper-cond2"))


def test_agents_spaces_and_observations():
    env = parallel_env("paper-cond2")
    assert env.possible_agents == ["searcher_0", "searcher_1", "searcher_2"]
    assert all(env.action_space(a).n == 5 and env.observation_space(a).shape == (7,) for a in env.possible_agents)
    assert parallel_env("paper-cond1").observation_space("searcher_0").shape == (3,)
    assert parallel_env("smoke", overrides=("actions.deltas_deg=[-30, 0, 30]",)).action_space("searcher_0").n == 3
    obs, _ = env.reset(seed=5)
    assert all(env.observation_space(a).contains(o) for a, o in obs.items())


def test_the_same_episodes_as_evaluate():
    """A deterministic policy through the env plays evaluate's episodes of that seed, outcome for outcome."""
    mission = mission_mod.load("paper-cond2")
    policy = PursuitPolicy(mission)
    env = parallel_env(mission)
    agents = env.possible_agents

    def pursue(obs: dict) -> dict:
        states = np.stack([obs[a] for a in agents])[None]
        return dict(zip(agents, policy.act(states, np.zeros((1, len(agents))))[0]))

    ends = _play(env, pursue, 300, seed=11)
    reference = evaluate(partial(make_world, mission), policy, Sentinel.for_mission(mission),
                         draw_episodes(rng(11, "episodes"), 300), 11)
    assert [e["outcome"] for e in ends] == [Outcome(o).name.lower() for o in reference.outcomes]
    assert [e["steps"] for e in ends] == reference.steps.tolist()


def test_random_actions_give_evaluates_random_rates():
    """Sampled actions through the env against `evaluate --policy random`: the same rates within noise."""
    mission = mission_mod.load("paper-cond2")
    n = 4000
    env = parallel_env(mission)
    for i, agent in enumerate(env.possible_agents):
        env.action_space(agent).seed(100 + i)
    ends = _play(env, lambda obs: {a: env.action_space(a).sample() for a in obs}, n, seed=3)
    ours = np.array([Outcome[e["outcome"].upper()] for e in ends])
    theirs = evaluate(partial(make_world, mission), RandomPolicy(mission), Sentinel.for_mission(mission),
                      draw_episodes(rng(3, "episodes"), n), 3).outcomes
    for outcome in (Outcome.SUCCESS, Outcome.REACHED, Outcome.ESCAPED):
        p1, p2 = (ours == outcome).mean(), (theirs == outcome).mean()
        pooled = (p1 + p2) / 2
        assert abs(p1 - p2) <= 4 * np.sqrt(pooled * (1 - pooled) * 2 / n), (outcome.name, p1, p2)
    assert 0.15 < (ours == Outcome.SUCCESS).mean() < 0.45  # the printed law's random team: about 28 %


def test_eq1_reward_only_at_the_end():
    mission = mission_mod.load("paper-cond2")
    env = parallel_env(mission)
    env.reset(seed=2)
    seen = []
    while env.agents:
        _, rewards, _, _, infos = env.step(dict.fromkeys(env.agents, 2))
        seen.append(rewards)
    assert all(r == 0.0 for step in seen[:-1] for r in step.values())
    truth = env.world.truth
    final = seen[-1]
    if infos["searcher_0"]["outcome"] == "success":
        assert set(final.values()) == {mission.reward.r}
    else:
        d = np.hypot(*(truth.searcher_xy[0] - truth.ufv_xy[0]).T)
        assert list(final.values()) == pytest.approx(list(-d / (2 * truth.radius_km) * mission.reward.r))


def test_terminated_on_failure_truncated_on_the_episode_cap():
    far = ("area.radius_km=3000", "failures.t_max=1")  # the UFV is 2900 km away: no episode can succeed
    capped = _play(parallel_env("smoke", overrides=(*far, "failures.timeout=false")), lambda o: dict.fromkeys(o, 2),
                   3, seed=1)
    assert all(e["truncated"] == dict.fromkeys(e["truncated"], True) and not any(e["terminated"].values())
               and e["outcome"] == "timeout" and e["steps"] == 20 for e in capped)
    limited = _play(parallel_env("smoke", overrides=far), lambda o: dict.fromkeys(o, 2), 3, seed=1)
    assert all(all(e["terminated"].values()) and not any(e["truncated"].values()) and e["steps"] == 1
               for e in limited)


def test_render_draws_the_area():
    env = parallel_env("smoke", render_mode="rgb_array")
    env.reset(seed=1)
    env.step(dict.fromkeys(env.agents, 0))
    image = env.render()
    assert image.dtype == np.uint8 and image.ndim == 3 and image.shape[2] == 3
    assert len(np.unique(image.reshape(-1, 3), axis=0)) > 10  # a picture, not a blank canvas
    assert parallel_env("smoke").render() is None
    with pytest.raises(ValueError, match="render_mode"):
        parallel_env("smoke", render_mode="human")


def test_bad_actions_are_refused():
    env = parallel_env("smoke")
    env.reset(seed=1)
    with pytest.raises(ValueError, match="no action for searcher_2"):
        env.step({"searcher_0": 0, "searcher_1": 0})
    with pytest.raises(ValueError, match="not in Discrete"):
        env.step({"searcher_0": 0, "searcher_1": 0, "searcher_2": 7})


def test_jsbsim_backend_flies_and_close_releases_the_aircraft():
    env = parallel_env("smoke", backend="jsbsim", overrides=("failures.t_max=1",))
    obs, _ = env.reset(seed=4)
    assert all(env.observation_space(a).contains(o) for a, o in obs.items())
    _, rewards, terminated, _, infos = env.step(dict.fromkeys(env.agents, 4))
    assert all(terminated.values()) and infos["searcher_0"]["steps"] == 1 and not env.agents
    assert env.world.time_s == pytest.approx(360.0)
    aircraft = weakref.ref(env.world.fdms[0][0])
    env.close()
    gc.collect()
    assert aircraft() is None


def test_a_failed_jsbsim_flight_truncates_the_episode_and_says_why():
    env = parallel_env("smoke", backend="jsbsim")
    env.reset(seed=4)

    def dive() -> None:  # searcher 2's autopilot noses down with the engine off: the guards stop the flight
        props = env.world.fdms[0][2].props
        props.elevator.set_double_value(1.0)
        props.throttles[0].set_double_value(0.0)

    env.world.pilots[0][2].update = dive
    agents = list(env.agents)
    obs, rewards, terminated, truncated, infos = env.step(dict.fromkeys(agents, 2))
    assert all(truncated.values()) and not any(terminated.values()) and not env.agents
    assert set(rewards.values()) == {0.0} and set(obs) == set(agents)
    info = infos["searcher_0"]
    assert info["outcome"] == "flight_error" and "searcher 2 of episode 0" in info["error"]
    env.close()
