"""The learned evader: its observation, its training run, and flying it where a force-law UFV flew."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from support.cli import metrics_rows

from aerosurv_fdm import api
from aerosurv_fdm.bench.cells import root_seed
from aerosurv_fdm.cli import main
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.evasion import view
from aerosurv_fdm.evasion.reward import ending_reward
from aerosurv_fdm.learn.evader import EvaderConfig, EvaderTrainer
from aerosurv_fdm.learn.evader_policy import load_evader
from aerosurv_fdm.learn.trainer import Trainer
from aerosurv_fdm.policies.baselines import InterceptPolicy
from aerosurv_fdm.world.base import Episodes, Outcome
from aerosurv_fdm.world.kinematic import KinematicWorld

TINY = EvaderConfig(envs=64, hidden=16, epochs=2, minibatches=2)


def _scene(make_mission, searchers: list[tuple[float, float]], alive=None):
    world = KinematicWorld(make_mission(f"searchers: {{count: {len(searchers)}}}"))
    tr = world.reset(Episodes(np.array([0.0]), np.array([math.pi])))
    tr.searcher_xy[0] = np.array(searchers, dtype=float)
    tr.searcher_heading[0] = np.linspace(0.0, 1.0, len(searchers))
    if alive is not None:
        tr.searcher_alive[0] = alive
    return world, tr


def test_searchers_in_range_fill_the_slots_nearest_first_and_the_rest_reads_zero(make_mission):
    near = [(300.0, 150.0), (300.0, -60.0), (200.0, 0.0), (300.0, 250.0), (120.0, 0.0)]  # 150, 60, 100, 250, 180
    world, tr = _scene(make_mission, near, alive=[True, True, True, True, False])
    assert tuple(tr.ufv_xy[0]) == (300.0, 0.0) and tuple(tr.dest_xy[0]) == pytest.approx((-300.0, 0.0))
    obs = view.observe(tr, world.params)[0]
    slots = obs[view.HEAD:].reshape(view.SLOTS, view.SLOT)
    ranges = slots[:, 2] * world.params.dth2
    np.testing.assert_allclose(ranges[:3], [60.0, 100.0, 150.0])  # in range, alive, sorted by range
    assert np.all(slots[:3, 5] == 1.0) and np.all(slots[3:] == 0.0)  # 250 km out of range, the 180 km one lost
    # the frame: x towards the destination (due west here), y to its left (south)
    np.testing.assert_allclose(slots[0, :2] * world.params.dth2, [0.0, 60.0], atol=1e-9)
    np.testing.assert_allclose(slots[1, :2] * world.params.dth2, [100.0, 0.0], atol=1e-9)
    assert obs[0] == pytest.approx(1.0)  # 600 km to go over the 600 km diameter
    np.testing.assert_allclose(obs[1:4], [-1.0, 0.0, 0.0], atol=1e-12)  # on the rim, behind the centre


def test_the_view_is_the_same_for_a_rotated_scene(make_mission):
    mates = [(250.0, 80.0), (150.0, -30.0), (0.0, 0.0)]
    world, tr = _scene(make_mission, mates)
    before = view.observe(tr, world.params)
    a = 0.9
    rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    for name in ("searcher_xy", "ufv_xy", "dest_xy"):
        setattr(tr, name, getattr(tr, name) @ rot.T)
    tr.searcher_heading = tr.searcher_heading + a
    np.testing.assert_allclose(view.observe(tr, world.params), before, atol=1e-12)


def test_an_action_is_an_offset_from_the_destination_bearing(make_mission):
    world, tr = _scene(make_mission, [(0.0, 0.0)])
    for k, offset in enumerate(view.OFFSETS_DEG):
        h = view.headings(tr, np.array([k]))[0]
        assert math.remainder(h - (math.pi + math.radians(offset)), 2 * math.pi) == pytest.approx(0.0, abs=1e-12)


@pytest.fixture(scope="module")
def evader_run(tmp_path_factory):
    """A tiny evader trained against intercept on paper-cond2."""
    mission = api.load_mission("paper-cond2")
    out = tmp_path_factory.mktemp("evader") / "run"
    EvaderTrainer(mission, out, "intercept", InterceptPolicy(mission), episodes=640, config=TINY).run()
    return out


def test_a_trained_evader_flies_the_ufv_the_same_in_any_batch(evader_run):
    mission = api.load_mission("paper-cond2")
    evader = load_evader(evader_run)
    free = api.evaluate_policy(mission, "intercept", episodes=400)
    evaded = api.evaluate_policy(mission, "intercept", episodes=400, ufv_policy=evader_run)
    assert not np.array_equal(free.outcomes, evaded.outcomes)
    from aerosurv_fdm import evaluate
    from aerosurv_fdm.world.episodes import draw_episodes, rng

    task = evaluate.EvalTask(mission, "kinematic", InterceptPolicy(mission),
                             draw_episodes(rng(free.seed, "episodes"), 400, free.seed), free.seed, ufv_policy=evader)
    parts = [task((lo, lo + 100)).outcomes for lo in range(0, 400, 100)]
    np.testing.assert_array_equal(np.concatenate(parts), evaded.outcomes)


def test_training_the_same_seed_twice_gives_the_same_metrics(evader_run, tmp_path):
    mission = api.load_mission("paper-cond2")
    EvaderTrainer(mission, tmp_path / "again", "intercept", InterceptPolicy(mission), episodes=640,
                  config=TINY).run()
    assert metrics_rows(tmp_path / "again") == metrics_rows(evader_run)


def test_a_resume_against_another_team_is_refused(evader_run, tmp_path, capsys):
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(evader_run, copy)
    assert main(["train", "paper-cond2", "--side", "ufv", "--against", "pursuit", "--out", str(copy),
                 "--resume", "--episodes", "1280", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "trained against 'intercept'" in err


def test_the_tie_break_prices_only_the_endings_it_names():
    endings = np.array([Outcome.REACHED, Outcome.SUCCESS, Outcome.ESCAPED, Outcome.TIMEOUT, Outcome.RUNNING])
    assert ending_reward(endings, "either").tolist() == [1.0, 0.0, 0.0, 0.0, 0.0]
    assert ending_reward(endings, "leave").tolist() == [1.0, -1.0, 0.0, 0.0, 0.0]
    assert ending_reward(endings, "stay").tolist() == [1.0, 0.0, -1.0, 0.0, 0.0]


def test_an_unknown_tie_break_is_refused_before_training(tmp_path):
    mission = api.load_mission("paper-cond2")
    with pytest.raises(AerosurvError, match="expected one of either, leave, stay"):
        api.make_evader_trainer(mission, tmp_path / "x", "intercept", if_blocked="sometimes")


def test_a_tie_break_changes_what_the_evader_learns_and_a_resume_must_keep_it(evader_run, tmp_path, capsys):
    mission = api.load_mission("paper-cond2")
    leave = tmp_path / "leave"
    EvaderTrainer(mission, leave, "intercept", InterceptPolicy(mission), episodes=640,
                  config=dataclasses.replace(TINY, if_blocked="leave")).run()
    assert metrics_rows(leave) != metrics_rows(evader_run)  # the same episodes and seed, another reward
    assert main(["train", "paper-cond2", "--side", "ufv", "--against", "intercept", "--out", str(leave),
                 "--resume", "--episodes", "1280", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "trained with --if-blocked leave, not either" in err, err


@pytest.fixture(scope="module")
def team_runs(tmp_path_factory):
    """A tiny MAPPO team folder and a tiny PSw/EV one."""
    root = tmp_path_factory.mktemp("teams")
    sets = [a for o in ("mappo.envs=64", "mappo.hidden=16", "mappo.embed=4", "mappo.epochs=1") for a in ("--set", o)]
    assert main(["train", "paper-cond2", "--learner", "mappo", "--episodes", "64", "--out", str(root / "mappo"),
                 "--quiet", *sets]) == 0
    Trainer(api.load_mission("smoke"), root / "psev", episodes=200).run()
    (root / "corrupt.pt").write_bytes(b"not a checkpoint at all")
    return root


@pytest.mark.parametrize("which,says", [("mappo", "a MAPPO team's run folder"), ("mappo/mappo.pt", "a team's"),
                                        ("psev", "not an evader's run folder"), ("corrupt.pt", "not a readable"),
                                        ("nowhere", "no such run folder")])
def test_a_ufv_policy_that_is_not_an_evader_is_one_line_exit_2(team_runs, capsys, which, says):
    code = main(["evaluate", "paper-cond2", "--policy", "intercept", "--episodes", "10", "--quiet",
                 "--ufv-policy", str(team_runs / which)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and says in err, err


def test_an_evader_is_not_a_team(evader_run, capsys):
    code = main(["evaluate", "paper-cond2", "--policy", str(evader_run / "evader.pt"), "--episodes", "10", "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "evader's checkpoint, not a team's" in err, err


@pytest.mark.parametrize("argv,says", [(["--against", "intercept"], "--against is for --side ufv only"),
                                       (["--side", "ufv"], "--side ufv needs --against"),
                                       (["--if-blocked", "leave"], "--if-blocked is for --side ufv"),
                                       (["--side", "ufv", "--against", "nonsense"], "not a baseline")])
def test_train_side_errors_are_one_line_exit_2(tmp_path, capsys, argv, says):
    code = main(["train", "paper-cond2", "--out", str(tmp_path / "x"), "--quiet", *argv])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and says in err, err


def test_the_env_flies_the_evader_as_evaluate_does(evader_run):
    from aerosurv_fdm.env import parallel_env
    from aerosurv_fdm.policies.baselines import PursuitPolicy

    mission = api.load_mission("paper-cond2")
    policy, env = PursuitPolicy(mission), parallel_env(mission, ufv_policy=evader_run)
    agents = env.possible_agents
    outcomes = []
    for e in range(150):
        obs, _ = env.reset(seed=11 if e == 0 else None)
        while env.agents:
            acts = policy.act(np.stack([obs[a] for a in agents])[None], np.zeros((1, 3)))[0]
            obs, _, _, _, infos = env.step(dict(zip(agents, acts)))
        outcomes.append(infos["searcher_0"]["outcome"])
    reference = api.evaluate_policy(mission, "pursuit", episodes=150, seed=11, ufv_policy=evader_run)
    free = api.evaluate_policy(mission, "pursuit", episodes=150, seed=11)
    assert outcomes == [api.outcome_name(int(o)) for o in reference.outcomes]
    assert outcomes != [api.outcome_name(int(o)) for o in free.outcomes]


def test_the_bench_flies_every_cell_against_the_evader_and_says_so(evader_run, tmp_path):
    plan = api.plan_bench("paper", "intercept", seeds="1", episodes=200, ufv_policy=evader_run)
    run = api.run_bench(plan, tmp_path / "bench")
    mission = api.load_mission("paper-cond2")
    alone = api.evaluate_policy(mission, "intercept", episodes=200, seed=root_seed(1), ufv_policy=evader_run)
    row = next(r for r in run.bench["rows"] if r["scenario"] == "paper-cond2")
    assert row["success_rate"] == alone.rates()["success_rate"]
    assert f"--ufv-policy {evader_run}" in (tmp_path / "bench" / "report.md").read_text()


def test_fly_flies_the_evader_in_the_kinematic_world(evader_run, tmp_path):
    mission = api.load_mission("paper-cond2")
    flown, _ = api.fly_logged(mission, "intercept", backend="kinematic", episodes=6, out=tmp_path / "fly",
                              ufv_policy=evader_run)
    reference = api.evaluate_policy(mission, "intercept", episodes=6, ufv_policy=evader_run)
    assert [f.outcome for f in flown] == [api.outcome_name(int(o)) for o in reference.outcomes]
    assert [f.steps for f in flown] == reference.steps.tolist()
