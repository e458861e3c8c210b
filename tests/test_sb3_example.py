"""examples/sb3_supersuit_ppo.py: SB3 PPO trains on the env through SuperSuit and plays as a project policy."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from support.cli import json_tail

from aerosurv_fdm import api, seeds
from aerosurv_fdm.cli import main
from aerosurv_fdm.env import parallel_env

pytest.importorskip("stable_baselines3")
pytest.importorskip("supersuit")

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "examples"))
import sb3_supersuit_ppo as example  # noqa: E402


@pytest.fixture(scope="module")
def model(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("sb3")
    record = example.train("smoke", out, timesteps=64, copies=2, n_steps=16)
    assert record["timesteps"] >= 64 and (out / "model.zip").is_file()
    return out / "model.zip"


def test_each_copy_starts_the_stream_the_env_seeding_gives_it():
    vec = example.vector_env("smoke", 3)
    first = vec.reset()  # SB3's seedless reset: the next episode of each copy's seeded stream
    for k in range(3):
        alone = parallel_env("smoke", dtype="float32")
        alone.reset(seed=seeds.env_copy(alone.mission.seed, k))
        obs, _ = alone.reset()
        n = len(alone.possible_agents)
        assert np.array_equal(first[n * k : n * (k + 1)], np.stack([obs[a] for a in alone.possible_agents]))
    vec.close()


def test_sb3_seed_argument_is_the_documented_failure():
    """Why the example seeds by hand: if SB3 or SuperSuit fix this, the docs' advice can be revisited."""
    from stable_baselines3 import PPO

    with pytest.raises(AttributeError, match="seed"):
        PPO("MlpPolicy", example.vector_env("smoke", 2), seed=1, n_steps=16, batch_size=16)


def test_the_wrapper_plays_episodes_deterministically(model):
    mission = api.load_mission("smoke")
    policy = example.Sb3Policy(mission, model)
    runs = [api.evaluate_policy(mission, policy, episodes=n, seed=5) for n in (60, 60, 25)]
    assert np.array_equal(runs[0].outcomes, runs[1].outcomes) and np.array_equal(runs[0].steps, runs[1].steps)
    assert np.array_equal(runs[0].outcomes[:25], runs[2].outcomes)  # the same episode in another batch size


def test_the_wrapper_is_a_policy_spec_for_evaluate(model, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    monkeypatch.setenv(example.MODEL_VARIABLE, str(model))
    assert main(["evaluate", "smoke", "--policy", "examples.sb3_supersuit_ppo:Sb3Policy", "--episodes", "40",
                 "--json", "--quiet"]) == 0
    assert json_tail(capsys.readouterr().out)["episodes"] == 40
    monkeypatch.setenv(example.MODEL_VARIABLE, str(model.parent / "missing.zip"))
    assert main(["evaluate", "smoke", "--policy", "examples.sb3_supersuit_ppo:Sb3Policy", "--episodes", "4"]) == 2
    assert "no SB3 model" in capsys.readouterr().err
