"""MAPPO on the rich observation: its features, and checkpoints that refuse the other observation in one line."""

from __future__ import annotations

import numpy as np
import pytest

torch = pytest.importorskip("torch")

from aerosurv_fdm import mission as mission_mod  # noqa: E402
from aerosurv_fdm.cli import main  # noqa: E402
from aerosurv_fdm.learn import mappo_checkpoint  # noqa: E402
from aerosurv_fdm.learn.mappo import MappoTrainer  # noqa: E402
from aerosurv_fdm.learn.mappo_net import MATE, OWN, RICH_MATE, RICH_OWN, Actor, features  # noqa: E402
from aerosurv_fdm.learn.mappo_policy import load_policy  # noqa: E402
from aerosurv_fdm.sentinel import Sentinel  # noqa: E402
from aerosurv_fdm.world.episodes import draw_episodes, rng  # noqa: E402
from aerosurv_fdm.world.kinematic import KinematicWorld  # noqa: E402

TINY = ("training.learner=mappo", "mappo.envs=128", "mappo.hidden=32", "mappo.embed=8", "mappo.epochs=2",
        "mappo.minibatches=2")
RICH = ("state.observation=rich",)


def _rich(g: np.random.Generator, m: int, mates: int) -> torch.Tensor:
    return torch.as_tensor(g.random((m, 3 + 3 * mates + 4)), dtype=torch.float32)


def test_rich_features_extend_the_paper_ones():
    g = np.random.default_rng(0)
    states = _rich(g, 40, 3)
    own, mates = features(states, rich=True)
    assert own.shape == (40, OWN + RICH_OWN) and mates.shape == (40, 3, MATE + RICH_MATE)
    paper_own, paper_mates = features(states[:, :3 + 6])
    torch.testing.assert_close(own[:, :OWN], paper_own)
    torch.testing.assert_close(mates[..., :MATE], paper_mates)
    angle = states[:, 9:12] * 2 * np.pi - np.pi  # each teammate's heading joins its own row, in order
    torch.testing.assert_close(mates[..., MATE:], torch.stack([angle.sin(), angle.cos()], dim=2))
    torch.testing.assert_close(own[:, OWN], states[:, 12])
    torch.testing.assert_close(own[:, OWN + 3:], states[:, 14:])


def test_a_rich_actor_is_invariant_to_its_teammates_order_and_takes_any_team():
    actor = Actor(5, 32, 8, torch.Generator().manual_seed(3), rich=True)
    states = _rich(np.random.default_rng(1), 30, 4)
    order = [2, 0, 3, 1]
    pairs, heads = states[:, 3:11].reshape(30, 4, 2)[:, order].reshape(30, 8), states[:, 11:15][:, order]
    shuffled = torch.cat([states[:, :3], pairs, heads, states[:, 15:]], dim=1)
    torch.testing.assert_close(actor(*features(states, True)), actor(*features(shuffled, True)))
    for mates in (0, 1, 5):
        assert actor(*features(_rich(np.random.default_rng(mates), 7, mates), True)).shape == (7, 5)
    turned = torch.cat([states[:, :11], 1 - states[:, 11:15], states[:, 15:]], dim=1)  # the headings matter
    assert not torch.allclose(actor(*features(states, True)), actor(*features(turned, True)))


@pytest.fixture(scope="module")
def rich_run(tmp_path_factory):
    mission = mission_mod.load("paper-cond2", (*TINY, *RICH))
    run = tmp_path_factory.mktemp("rich") / "run"
    MappoTrainer(mission, run, episodes=256).run()
    return mission, run


def test_a_rich_team_records_its_observation_and_plays_the_rich_state(rich_run):
    mission, run = rich_run
    _, meta = mappo_checkpoint.load(run)
    assert meta["interface"]["observation"] == "rich"
    policy = load_policy(run, mission, greedy=True)
    world, sentinel = KinematicWorld(mission), Sentinel.for_mission(mission)
    states = sentinel.observe(world.reset(draw_episodes(rng(2, "episodes"), 6, 2)))
    assert states.shape[-1] == 13 and policy.act(states, np.zeros((6, 3))).shape == (6, 3)


@pytest.mark.parametrize("which", ["rich team, paper mission", "paper team, rich mission"])
def test_a_team_refuses_the_other_observation_in_one_line(rich_run, which, capsys):
    _, run = rich_run
    if which.startswith("rich"):
        args, words = ["--policy", str(run)], "observation rich vs paper"
    else:  # a shipped team, written before the field existed: it read the paper's state
        args, words = ["--policy", "pretrained:quickstart", "--set", "state.observation=rich"], \
            "observation paper vs rich"
    assert main(["evaluate", "paper-cond2", *args, "--episodes", "5", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_psev_training_on_the_rich_observation_is_one_located_line(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["train", "smoke", "--set", "state.observation=rich", "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "field 'state.observation'" in err and "PSw/EV" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
