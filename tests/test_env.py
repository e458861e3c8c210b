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


# --- each copy its own stream, float32, the AEC form (issue 16) -------------------------------------------------

import copy as copying  # noqa: E402
import multiprocessing  # noqa: E402
import pickle  # noqa: E402

import cloudpickle  # noqa: E402
from pettingzoo.test import api_test  # noqa: E402

from aerosurv_fdm import seeds  # noqa: E402
from aerosurv_fdm.env import SurveillanceEnv, aec_env  # noqa: E402


def _first_episode(env) -> tuple[float, float]:
    """The UFV's entry point of the first unseeded episode: which stream the env draws from."""
    env.reset()
    return tuple(env.world.truth.entry_xy[0].round(9))


def _supersuit_copies(env, n: int) -> list:
    """Copies as SuperSuit's vector constructors make them: a cloudpickle round trip of the same env, n times."""
    return [cloudpickle.loads(cloudpickle.dumps(env)) for _ in range(n)]


def _entries_in_a_worker(env, n: int, out) -> None:
    out.put([_first_episode(c) for c in _supersuit_copies(env, n)])


def test_an_unseeded_env_draws_its_copy_stream_never_the_training_one():
    mission = mission_mod.load("smoke")
    env = SurveillanceEnv(mission, copy=3)
    env.reset()
    want = draw_episodes(rng(seeds.env_copy(mission.seed, 3), "episodes"), 1)
    training = draw_episodes(rng(mission.seed, "episodes"), 1)
    assert np.allclose(make_world(mission).reset(want).entry_xy, env.world.truth.entry_xy)
    assert not np.allclose(make_world(mission).reset(training).entry_xy, env.world.truth.entry_xy)
    with pytest.raises(ValueError, match="0 or more"):
        SurveillanceEnv(mission, copy=-1)


def test_every_copy_of_an_env_draws_its_own_episodes():
    """deepcopy, pickle and SuperSuit's cloudpickle copies, made here and in forked workers: all differ."""
    env = parallel_env("smoke")
    env.reset()  # a copy of a used env starts fresh: its own stream, not the source's next episode
    made = [parallel_env("smoke"), parallel_env("smoke"), copying.deepcopy(env), pickle.loads(pickle.dumps(env)),
            *_supersuit_copies(env, 3), *_supersuit_copies(copying.deepcopy(env), 2)]
    entries = [_first_episode(e) for e in made]
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    workers = [context.Process(target=_entries_in_a_worker, args=(env, 2, queue)) for _ in range(2)]
    for w in workers:
        w.start()
    for w in workers:
        entries += queue.get(timeout=120)
        w.join(timeout=30)
    assert len(entries) == len(made) + 4
    assert len(set(entries)) == len(entries), entries


def test_copies_are_numbered_deterministically():
    """The same copies of the same env made again draw the same episodes (copy numbers are not random)."""
    base = parallel_env("smoke", copy=5)
    again = parallel_env("smoke", copy=5)
    assert [_first_episode(c) for c in _supersuit_copies(base, 3)] == \
        [_first_episode(c) for c in _supersuit_copies(again, 3)]


def test_float32_observations():
    env = parallel_env("paper-cond2", dtype="float32")
    obs, _ = env.reset(seed=5)
    assert all(o.dtype == np.float32 and env.observation_space(a).contains(o) for a, o in obs.items())
    wide, _ = parallel_env("paper-cond2").reset(seed=5)
    assert all(np.allclose(obs[a], wide[a], atol=1e-6) and wide[a].dtype == np.float64 for a in obs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        parallel_api_test(parallel_env("paper-cond2", dtype="float32"), num_cycles=200)
    with pytest.raises(ValueError, match="dtype"):
        parallel_env("smoke", dtype="int8")


def test_the_aec_form_passes_pettingzoo_api_test():
    api_test(aec_env("paper-cond2"), num_cycles=200)
    env = aec_env("smoke", dtype="float32")
    env.reset(seed=2)
    outcomes = set()
    while env.agents:
        _, _, terminated, truncated, info = env.last()
        env.step(None if terminated or truncated else 2)
        outcomes.add(info.get("outcome"))
    assert outcomes & {"success", "reached", "escaped", "timeout"}


def test_supersuit_vector_copies_draw_their_own_episodes():
    """SuperSuit's vector env (in this process and over 2 worker processes), reset without a seed."""
    ss = pytest.importorskip("supersuit")
    for cpus in (0, 2):
        vector = ss.concat_vec_envs_v1(ss.pettingzoo_env_to_vec_env_v1(parallel_env("smoke")), 4, num_cpus=cpus)
        try:
            obs, _ = vector.reset()
        finally:
            vector.close()
        assert len({tuple(obs[3 * k].round(9)) for k in range(4)}) == 4  # searcher_0's state in each copy
