"""`--policy package.module:Name`: a user's policy loads, plays and is reset per episode; a bad spec is one line."""

from __future__ import annotations

import json
import sys
import textwrap

import numpy as np
import pytest

from aerosurv_fdm import api
from aerosurv_fdm.cli import main
from aerosurv_fdm.mission import load
from aerosurv_fdm.policies import resolve, user

USER_MODULE = '''
import numpy as np

class Straight:
    """Never turns: action 2 is a zero heading change in the default action set."""

    def __init__(self, mission):
        self.n = mission.searchers.count

    def act(self, states, uniforms):
        return np.full(states.shape[:2], 2, dtype=np.int64)


class Counting:
    """Remembers how many decisions each row of the batch has taken since its episode began."""

    resets = []
    steps_at_reset = []

    def __init__(self, mission):
        self.steps = None

    def reset(self, starting):
        Counting.resets.append(len(starting))
        if self.steps is not None:
            Counting.steps_at_reset.append(self.steps.copy())
        self.steps = np.zeros(len(starting), dtype=np.int64)

    def act(self, states, uniforms):
        self.steps += 1
        return np.full(states.shape[:2], 2, dtype=np.int64)


def make_straight(mission):
    return Straight(mission)


NOT_A_CLASS = 3


class NoAct:
    def __init__(self, mission):
        pass
'''


@pytest.fixture
def user_module(tmp_path, monkeypatch):
    """A module `my_rules` in a fresh folder that is the current one (found there, as a user's script)."""
    name = f"my_rules_{tmp_path.name.replace('-', '_')}"
    (tmp_path / f"{name}.py").write_text(textwrap.dedent(USER_MODULE), encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "path", [p for p in sys.path if p not in ("", str(tmp_path))])
    yield name
    sys.modules.pop(name, None)


def _tail(out: str) -> dict:
    return json.loads(out.strip().splitlines()[-1])


def test_user_class_and_factory_run_via_evaluate(user_module, capsys):
    rates = []
    for name in ("Straight", "make_straight"):
        assert main(["evaluate", "smoke", "--policy", f"{user_module}:{name}", "--episodes", "200", "--seed", "3",
                     "--json", "--quiet"]) == 0
        r = _tail(capsys.readouterr().out)
        assert r["policy"] == f"{user_module}:{name}" and r["episodes"] == 200
        rates.append((r["success_rate"], r["reached_rate"], r["mean_steps"]))
    assert rates[0] == rates[1]  # the same rule through a class and a factory
    mission = load("smoke")
    straight = api.evaluate_policy(mission, resolve.make_policy(f"{user_module}:Straight", mission), episodes=200,
                                   seed=3)
    assert straight.success_rate == rates[0][0]


def test_memory_policy_is_reset_when_episodes_begin(user_module):
    mission = load("smoke")
    policy = resolve.make_policy(f"{user_module}:Counting", mission)
    cls = type(policy)
    cls.resets.clear()
    cls.steps_at_reset.clear()
    api.evaluate_policy(mission, policy, episodes=50, seed=4)
    api.evaluate_policy(mission, policy, episodes=30, seed=4)
    assert cls.resets == [50, 30]  # one call per batch start, one row per episode starting
    assert cls.steps_at_reset[0].shape == (50,) and cls.steps_at_reset[0].max() >= 1  # it had counted; now zero
    assert (policy.steps >= 1).all() and policy.steps.shape == (30,)


@pytest.mark.parametrize("spec, words", [
    ("no_such_module_xyz:Thing", "no module named 'no_such_module_xyz'"),
    ("{mod}:Missing", "has no 'Missing'"),
    ("{mod}:NOT_A_CLASS", "is not a class or factory"),
    ("{mod}:NoAct", "not a policy"),
    ("nonsense", "not a baseline"),
])
def test_bad_spec_is_one_line_and_exit_2(user_module, capsys, spec, words):
    spec = spec.format(mod=user_module)
    assert main(["evaluate", "smoke", "--policy", spec, "--episodes", "5", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert words in err and "Traceback" not in err and len(err.strip().splitlines()) == 1


def test_spec_shape():
    assert user.is_spec("pkg.mod:Name") and user.is_spec("mod:Outer.make")
    assert not user.is_spec("C:/runs/x") and not user.is_spec("runs/a:b") and not user.is_spec("mod:")


def test_entry_point_names_resolve(monkeypatch, tmp_path, user_module):
    """An installed distribution (its dist-info on sys.path) publishing a policy under the group."""
    info = tmp_path / "my_rules_dist-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: my-rules-dist\nVersion: 0.1\n", encoding="utf-8")
    (info / "entry_points.txt").write_text(f"[{user.GROUP}]\nstraight = {user_module}:Straight\n", encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert user.installed()["straight"] == f"{user_module}:Straight"
    mission = load("smoke")
    policy = resolve.make_policy("straight", mission)
    assert (policy.act(np.zeros((2, mission.searchers.count, 3)), None) == 2).all()
    assert main(["evaluate", "smoke", "--policy", "straight", "--episodes", "20", "--json", "--quiet"]) == 0


@pytest.mark.parametrize("guidance", ["direct", "mavlink"])
def test_mavlink_flights_reset_a_memory_policy_per_episode(user_module, guidance):
    from aerosurv_fdm.mavlink.session import FlyOptions, fly

    mission = load("smoke")
    policy = resolve.make_policy(f"{user_module}:Counting", mission)
    cls = type(policy)
    cls.resets.clear()
    cls.steps_at_reset.clear()
    summary = fly(mission, policy, FlyOptions(guidance=guidance), 3, seed=2, backend="kinematic")
    assert cls.resets == [1, 1, 1]  # before each episode's first decision, one row
    assert [int(s[0]) for s in cls.steps_at_reset] == list(summary["steps"][:2])  # it had counted the last one


CLOCK = "support.memory_policies:StepClock"


def test_a_memory_policy_restarts_its_count_every_episode_in_evaluate():
    """Batches of 40 of 100 episodes: every decision's count since the reset matches the episode's clock."""
    mission = load("smoke", ("state.observation=rich",))
    policy = resolve.make_policy(CLOCK, mission)
    api.evaluate_policy(mission, policy, episodes=100, seed=4, chunk=40)
    assert policy.resets == 3 and policy.checked > 300 and policy.mismatches == 0


def test_a_memory_policy_restarts_its_count_every_episode_in_the_env():
    """The env's user resets the policy at each env.reset (`policies.start_episodes`); the env's own
    observation clock restarts with it, episode after episode."""
    from aerosurv_fdm.env import parallel_env
    from aerosurv_fdm.policies import start_episodes

    env = parallel_env("smoke", overrides=("state.observation=rich",))
    policy = resolve.make_policy(CLOCK, env.mission)
    assert env.observation_space("searcher_0").shape == (7 + 2 + 4,)
    lengths = []
    for episode in range(4):
        obs, _ = env.reset(seed=9 if episode == 0 else None)
        start_episodes(policy, np.ones(1, dtype=bool))
        steps = 0
        while env.agents:
            states = np.stack([obs[a] for a in env.possible_agents])[None]
            obs, *_ = env.step(dict(zip(env.possible_agents, policy.act(states, np.zeros((1, 3)))[0])))
            steps += 1
        lengths.append(steps)
    assert policy.resets == 4 and policy.checked == sum(lengths) and policy.mismatches == 0
