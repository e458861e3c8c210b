"""`aerosurv train --opponents pool`: who flies each episode's UFV, the run folder, and what is refused."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
from support.cli import metrics_rows

from aerosurv_fdm.cli import main
from aerosurv_fdm.evasion.pool import FORCE_LAW, PoolEvader, opponents
from aerosurv_fdm.learn.pool import phases
from aerosurv_fdm.world.base import Episodes
from aerosurv_fdm.world.kinematic import KinematicWorld

TINY = [a for o in ("mappo.envs=64", "mappo.hidden=16", "mappo.embed=4", "mappo.epochs=1", "mappo.episodes=128",
                    "pool.rounds=1", "pool.team_episodes=128", "pool.evader_episodes=256") for a in ("--set", o)]


def _pool(out, *extra: str) -> int:
    return main(["train", "paper-cond2", "--opponents", "pool", "--out", str(out), "--quiet", *TINY, *extra])


@pytest.fixture(scope="module")
def pool_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("pool") / "run"
    assert _pool(out) == 0
    return out


def test_the_opponents_keep_their_shares_and_do_not_depend_on_the_batch():
    index = np.arange(20_000, dtype=np.int64)
    who = opponents(7, index, 0.5, 2)
    shares = [np.mean(who == k) for k in (FORCE_LAW, 0, 1)]
    assert abs(shares[0] - 0.5) < 0.02 and abs(shares[1] - 0.25) < 0.02 and abs(shares[2] - 0.25) < 0.02
    assert np.array_equal(opponents(7, index[5000:5100], 0.5, 2), who[5000:5100])
    assert not np.array_equal(opponents(8, index, 0.5, 2), who)
    assert (opponents(7, index, 0.5, 0) == FORCE_LAW).all() and (opponents(7, index, 1.0, 3) == FORCE_LAW).all()


class _Fixed:
    """An evader that flies heading `k` (rad) and records how many episodes it was asked for."""

    def __init__(self, k: float) -> None:
        self.k, self.asked = k, 0

    def headings(self, truth, params):
        self.asked += len(truth.ufv_xy)
        return np.full(len(truth.ufv_xy), self.k)


def test_each_episode_is_flown_by_its_own_opponent_only(make_mission):
    world = KinematicWorld(make_mission())
    truth = world.reset(Episodes(np.zeros(400), np.full(400, np.pi), np.arange(1000, 1400), seed=3))
    evaders = [_Fixed(1.0), _Fixed(2.0)]
    out = PoolEvader(evaders, 0.5).headings(truth, world.params)
    who = opponents(3, truth.episode_index, 0.5, 2)
    assert np.isnan(out[who == FORCE_LAW]).all()
    assert (out[who == 0] == 1.0).all() and (out[who == 1] == 2.0).all()
    assert [e.asked for e in evaders] == [np.sum(who == 0), np.sum(who == 1)]


def test_a_pool_run_holds_the_team_the_evaders_and_its_phases(pool_run, capsys):
    state = json.loads((pool_run / "pool.json").read_text())
    assert state["done"] == phases(1) == ["team-0", "evader-1", "team-1"]
    assert [int(float(r["episode_end"])) for r in metrics_rows(pool_run)] == [64, 128, 192, 256]
    assert [int(float(r["episode_end"])) for r in metrics_rows(pool_run / "evaders" / "1")] == [256]
    assert main(["evaluate", "paper-cond2", "--policy", str(pool_run), "--greedy", "--episodes", "20", "--quiet",
                 "--ufv-policy", str(pool_run / "evaders" / "1")]) == 0
    assert _pool(pool_run, "--resume") == 0
    assert "nothing to train" in capsys.readouterr().out


def test_the_team_phases_after_the_first_meet_the_evaders(pool_run, tmp_path):
    assert _pool(tmp_path / "law", "--set", "pool.force_law_share=1.0") == 0
    rows, law = metrics_rows(pool_run), metrics_rows(tmp_path / "law")
    assert rows[:2] == law[:2] and rows[2:] != law[2:]


@pytest.mark.parametrize("argv,says", [
    (["--opponents", "pool", "--side", "ufv", "--against", "intercept"], "--opponents pool trains a team"),
    (["--opponents", "pool", "--learner", "psev"], "--opponents pool trains MAPPO, not --learner psev"),
    (["--opponents", "pool", "--episodes", "64"], "not --episodes"),
    (["--greedy"], "--greedy is for --side ufv"),
    (["--opponents", "pool", "--if-blocked", "stay"], "--set pool.if_blocked=stay"),
])
def test_pool_option_errors_are_one_line_exit_2(tmp_path, capsys, argv, says):
    code = main(["train", "paper-cond2", "--out", str(tmp_path / "x"), "--quiet", *argv])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and says in err, err


def test_a_pool_folder_and_a_plain_one_do_not_mix(pool_run, tmp_path, capsys):
    copy = tmp_path / "copy"
    shutil.copytree(pool_run, copy)
    plain = ["train", "paper-cond2", "--learner", "mappo", "--quiet", *TINY]
    assert main([*plain, "--out", str(copy), "--resume", "--episodes", "512"]) == 2
    assert "trained against opponents 'pool'" in capsys.readouterr().err
    assert main([*plain, "--out", str(tmp_path / "plain"), "--episodes", "64"]) == 0
    capsys.readouterr()
    assert _pool(tmp_path / "plain") == 2
    assert "not a pool run" in capsys.readouterr().err
    assert _pool(copy) == 2
    assert "pass --resume" in capsys.readouterr().err
    assert _pool(copy, "--resume", "--set", "pool.evader_episodes=512") == 2
    assert "another schedule" in capsys.readouterr().err


def test_the_pools_tie_break_reaches_its_evaders_and_a_resume_must_keep_it(pool_run, tmp_path, capsys):
    assert _pool(tmp_path / "stay", "--set", "pool.if_blocked=stay") == 0
    stay = tmp_path / "stay"
    assert metrics_rows(stay)[:2] == metrics_rows(pool_run)[:2]  # team phase 0 meets no evader
    assert metrics_rows(stay / "evaders" / "1") != metrics_rows(pool_run / "evaders" / "1")
    capsys.readouterr()
    assert _pool(stay, "--resume") == 2
    assert "another schedule" in capsys.readouterr().err
    assert _pool(stay, "--resume", "--set", "pool.if_blocked=stay") == 0


def test_a_pool_run_from_before_the_tie_break_resumes_as_either(pool_run, tmp_path, capsys):
    old = tmp_path / "old"
    shutil.copytree(pool_run, old)
    state = json.loads((old / "pool.json").read_text())
    del state["schedule"]["if_blocked"]
    (old / "pool.json").write_text(json.dumps(state))
    assert _pool(old, "--resume") == 0
    assert "nothing to train" in capsys.readouterr().out
