"""MAPPO's parts against hand computations and invariants: GAE, the clipped loss, the teammate encoder,
batched observation and action, reproducible training."""

from __future__ import annotations

import math

import numpy as np
import pytest
import torch

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.learn import mappo_checkpoint
from aerosurv_fdm.learn.mappo import MappoTrainer, clipped_loss, gae, host_first, potential
from aerosurv_fdm.learn.mappo_net import Actor, Critic, features
from aerosurv_fdm.learn.mappo_policy import MappoPolicy, inverse_cdf
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.episodes import decision_uniforms, draw_episodes, rng
from aerosurv_fdm.world.kinematic import KinematicWorld

TINY = ("training.learner=mappo", "mappo.envs=128", "mappo.hidden=32", "mappo.embed=8", "mappo.epochs=2",
        "mappo.minibatches=2")


def test_gae_on_a_hand_computed_three_step_episode():
    # episode 0 runs 3 steps (reward 1 at the end), episode 1 ends after one step (reward 2);
    # the values episode 1 never reached (99) must not leak into anything
    rewards = np.array([[0.0, 2.0], [0.0, 0.0], [1.0, 0.0]])[..., None]
    values = np.array([[0.5, 1.0], [0.6, 99.0], [0.7, 99.0]])[..., None]
    alive = np.array([[True, True], [True, False], [True, False]])
    adv, ret = gae(rewards, values, alive, gamma=0.9, lam=0.8)
    # t=2: 1 - 0.7; t=1: 0.9 * 0.7 - 0.6 + 0.72 * 0.3; t=0: 0.9 * 0.6 - 0.5 + 0.72 * 0.246
    assert adv[:, 0, 0] == pytest.approx([0.21712, 0.246, 0.3])
    assert ret[:, 0, 0] == pytest.approx([0.71712, 0.846, 1.0])
    assert adv[:, 1, 0] == pytest.approx([1.0, 0.0, 0.0])


def test_clipped_loss_on_a_hand_made_batch():
    ratio = torch.tensor([1.5, 0.5, 1.0, 1.1, 0.5])
    adv = torch.tensor([1.0, 1.0, -1.0, -1.0, -1.0])
    old = torch.tensor([-1.0, -0.3, -2.0, -0.7, -1.2])
    loss = clipped_loss(old + ratio.log(), old, adv, clip=0.2)
    # min(r A, clip(r) A): 1.2, 0.5, -1.0, -1.1, -0.8
    assert float(loss) == pytest.approx(-(1.2 + 0.5 - 1.0 - 1.1 - 0.8) / 5)


def test_inverse_cdf_draws_by_the_cumulative_probabilities():
    probs = torch.tensor([[0.2, 0.3, 0.5]] * 5)
    u = torch.tensor([0.0, 0.19999, 0.2, 0.5, 0.9999999])
    assert inverse_cdf(probs, u).tolist() == [0, 0, 1, 2, 2]


def _states(rng_, m, mates):
    return torch.as_tensor(rng_.random((m, 3 + 2 * mates)), dtype=torch.float32)


def test_teammate_encoder_is_permutation_invariant_and_takes_any_team_size():
    actor = Actor(5, 32, 8, torch.Generator().manual_seed(3))
    states = _states(np.random.default_rng(0), 50, 4)
    pairs = states[:, 3:].reshape(50, 4, 2)
    shuffled = torch.cat([states[:, :3], pairs[:, [2, 0, 3, 1]].reshape(50, 8)], dim=1)
    assert torch.allclose(actor(*features(states)), actor(*features(shuffled)), atol=1e-6)
    for mates in (0, 1, 2, 6):
        assert actor(*features(_states(np.random.default_rng(mates), 7, mates))).shape == (7, 5)
    # the teammates do matter
    moved = torch.cat([states[:, :3], 1 - states[:, 3:]], dim=1)
    assert not torch.allclose(actor(*features(states)), actor(*features(moved)))


def test_critic_is_invariant_to_the_order_of_the_other_searchers():
    critic = Critic(32, 8, torch.Generator().manual_seed(4))
    g = np.random.default_rng(1)
    states, world = _states(g, 20, 3), torch.as_tensor(g.random((20, 7)), dtype=torch.float32)
    searchers = torch.as_tensor(g.random((20, 4, 4)), dtype=torch.float32)
    swapped = searchers[:, [0, 3, 1, 2]]
    assert torch.allclose(critic(*features(states), searchers, world), critic(*features(states), swapped, world),
                          atol=1e-6)


def test_host_first_puts_each_searcher_first_then_the_others_in_cyclic_order():
    s = np.arange(3)[None, :, None] * np.ones((2, 3, 1))
    assert host_first(s)[0, :, :, 0].tolist() == [[0, 1, 2], [1, 2, 0], [2, 0, 1]]


def test_closest_potential_is_the_team_minimum(placed_world):
    world, tr = placed_world(searcher_xy=[[[0.0, 0.0], [100.0, 0.0], [0.0, 60.0]]], ufv_xy=[[0.0, 30.0]])
    own, team = potential(tr, "distance", 2.0, 600.0), potential(tr, "closest", 2.0, 600.0)
    assert own[0] == pytest.approx([-2 * 30 / 600, -2 * math.hypot(100, 30) / 600, -2 * 30 / 600])
    assert team[0] == pytest.approx([-2 * 30 / 600] * 3)


def _policy(seed=5):
    return MappoPolicy(Actor(5, 32, 8, torch.Generator().manual_seed(seed)))


@pytest.mark.parametrize("greedy", [False, True])
def test_batched_observation_and_actions_equal_one_episode_at_a_time(greedy):
    mission = mission_mod.load("paper-cond2")
    sentinel, policy = Sentinel.for_mission(mission), _policy()
    policy.greedy = greedy
    episodes = draw_episodes(rng(3, "episodes"), 40)
    batch = KinematicWorld(mission)
    singles = [KinematicWorld(mission) for _ in range(40)]
    truth = batch.reset(episodes)
    alone = [w.reset(episodes.take(slice(e, e + 1))) for e, w in enumerate(singles)]
    while truth.running.any():
        states = sentinel.observe(truth)
        actions = policy.act(states, decision_uniforms(9, episodes.index, truth.t, 3))
        for e, (w, tr) in enumerate(zip(singles, alone)):
            if tr.running[0]:
                one = sentinel.observe(tr)
                assert np.array_equal(one[0], states[e])
                a = policy.act(one, decision_uniforms(9, episodes.index[e:e + 1], tr.t, 3))
                assert np.array_equal(a[0], actions[e])
                w.step(a)
        truth = batch.step(actions)
    assert np.array_equal(truth.outcome, [tr.outcome[0] for tr in alone])


def test_seeded_training_is_reproducible(tmp_path):
    runs = []
    for name, seed in (("a", 7), ("b", 7), ("c", 8)):
        trainer = MappoTrainer(mission_mod.load("smoke", (*TINY, f"seed={seed}")), tmp_path / name, episodes=384)
        summary = trainer.run()
        states = _states(np.random.default_rng(2), 30, 2).numpy()
        runs.append((list(summary.block_success), trainer.policy().probabilities(states)))
    assert runs[0][0] == runs[1][0] and np.array_equal(runs[0][1], runs[1][1])
    assert not np.array_equal(runs[0][1], runs[2][1])
    # each folder records the seed it trained with, in its mission and its checkpoint
    assert [mission_mod.load(tmp_path / n / "mission.yaml").seed for n in "abc"] == [7, 7, 8]
    assert [mappo_checkpoint.load(tmp_path / n)[1]["seed"] for n in "abc"] == [7, 7, 8]


def test_learning_happens_on_a_tiny_mission(tmp_path):
    """Fixed seed, so deterministic: the printed-law UFV is met far more often after 24 rollouts."""
    mission = mission_mod.load("paper-cond2", (*TINY, "mappo.envs=256", "mappo.lr=0.002"))
    summary = MappoTrainer(mission, tmp_path / "run", episodes=256 * 24).run()
    first, last = np.mean(summary.block_success[:3]), np.mean(summary.block_success[-3:])
    assert last > first + 0.1, summary.block_success


@pytest.mark.skipif(not torch.cuda.is_available(), reason="no CUDA device here")
def test_training_on_cuda(tmp_path):
    mission = mission_mod.load("smoke", TINY)
    summary = MappoTrainer(mission, tmp_path / "run", episodes=256, device="cuda").run()
    assert summary.details["device"].startswith("cuda") and len(summary.block_success) == 2


def test_a_curriculum_stage_can_slow_the_ufv(tmp_path, make_mission):
    stages = "training.curriculum=[{radius_km: 300, episodes: 128, ufv_speed_kmh: 150}, {radius_km: 300, episodes: 1}]"
    mission = mission_mod.load("paper-cond2", (*TINY, stages))
    MappoTrainer(mission, tmp_path / "run", episodes=256).run()
    rows = (tmp_path / "run" / "metrics.csv").read_text().splitlines()
    speed = rows[0].split(",").index("ufv_speed_kmh")
    assert [float(r.split(",")[speed]) for r in rows[1:]] == [150.0, 450.0]
    slow_steps, fast_steps = (float(r.split(",")[rows[0].split(",").index("mean_steps")]) for r in rows[1:])
    assert slow_steps > fast_steps  # a slower UFV takes longer to cross the area or to be met
    with pytest.raises(mission_mod.MissionError, match="ufv_speed_kmh.*MAPPO option"):
        make_mission("training:\n  curriculum:\n    - {radius_km: 300, episodes: 10, ufv_speed_kmh: 150}\n")
