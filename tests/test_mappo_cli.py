"""A MAPPO run folder as a user meets it: `train --learner mappo`, then a --policy wherever one is taken."""

from __future__ import annotations

import pytest
import torch
from support.cli import json_tail as _json_tail

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.cli import main
from aerosurv_fdm.learn import mappo_checkpoint

TINY = ("mappo.envs=128", "mappo.hidden=32", "mappo.embed=8", "mappo.epochs=2", "mappo.minibatches=2")


def _sets(*overrides: str) -> list[str]:
    return [a for o in overrides for a in ("--set", o)]


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli") / "run"
    assert main(["train", "paper-cond2", "--learner", "mappo", "--episodes", "256", "--out", str(out), "--json",
                 "--quiet", *_sets(*TINY)]) == 0
    return out


def test_train_writes_a_self_describing_run_folder(run):
    for name in ("mission.yaml", "metrics.csv", "learning_curve.png", mappo_checkpoint.FILENAME):
        assert (run / name).is_file(), name
    assert mission_mod.load(run / "mission.yaml").training.learner == "mappo"


def test_train_prints_a_json_summary(tmp_path, capsys):
    assert main(["train", "paper-cond2", "--learner", "mappo", "--episodes", "128", "--out", str(tmp_path / "r"),
                 "--json", "--quiet", *_sets(*TINY)]) == 0
    r = _json_tail(capsys.readouterr().out)
    assert r["learner"] == "mappo" and r["episodes"] == 128 and len(r["blocks"]) == 1 and r["device"] == "cpu"


@pytest.mark.parametrize("extra", [[], ["--greedy"], _sets("searchers.count=5"), _sets("searchers.count=2")])
def test_evaluate_takes_the_run_folder(run, capsys, extra):
    assert main(["evaluate", "paper-cond2", "--policy", str(run), "--episodes", "200", "--json", "--quiet",
                 *extra]) == 0
    r = _json_tail(capsys.readouterr().out)
    assert r["episodes"] == 200 and 0.0 < r["success_rate"] < 1.0


def test_evaluate_in_jsbsim(run, capsys):
    assert main(["evaluate", "paper-cond2", "--policy", str(run), "--backend", "jsbsim", "--episodes", "1",
                 "--greedy", "--json", "--quiet"]) == 0
    assert _json_tail(capsys.readouterr().out)["episodes"] == 1


def test_fly_in_jsbsim_writes_logs(run, tmp_path, capsys):
    out = tmp_path / "fly"
    assert main(["fly", "paper-cond2", "--policy", str(run), "--episodes", "1", "--out", str(out), "--json",
                 "--quiet"]) == 0
    assert len(list(out.glob("episode000-searcher*.csv"))) == 3
    assert (out / "episode000-jsbsim-vs-kinematic.png").exists()


def test_fly_over_mavlink_matches_direct_guidance(run, tmp_path, capsys):
    outcomes = []
    for guidance in ("direct", "mavlink"):
        assert main(["fly", "paper-cond2", "--policy", str(run), "--backend", "kinematic", "--guidance", guidance,
                     "--episodes", "4", "--json", "--quiet", "--out", str(tmp_path / guidance)]) == 0
        outcomes.append(_json_tail(capsys.readouterr().out)["outcomes"])
    assert outcomes[0] == outcomes[1] and len(outcomes[0]) == 4


@pytest.mark.skipif(torch.cuda.is_available(), reason="CUDA is present here")
def test_asking_for_cuda_without_one_is_a_one_line_error(tmp_path, capsys):
    assert main(["train", "paper-cond2", "--learner", "mappo", "--device", "cuda", "--episodes", "128", "--out",
                 str(tmp_path / "r"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "CUDA" in err


def test_a_wrong_mappo_field_is_located(tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("training:\n  learner: mappo\nmappo:\n  envs: 4\n")
    assert main(["train", str(bad), "--out", str(tmp_path / "r"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:4" in err and "mappo.envs" in err
    bad.write_text("training:\n  learner: ppo\n")
    assert main(["check", str(bad)]) == 2
    assert "training.learner" in capsys.readouterr().err


def test_run_trains_the_missions_learner(tmp_path, capsys):
    assert main(["run", "paper-cond2", "--episodes", "128", "--eval-episodes", "50", "--fly-episodes", "1",
                 "--plot-episodes", "0", "--out", str(tmp_path / "r"), "--json", "--quiet",
                 *_sets("training.learner=mappo", *TINY)]) == 0
    r = _json_tail(capsys.readouterr().out)
    assert r["training"]["learner"] == "mappo" and r["training"]["episodes"] == 128
    assert set(r["evaluation"]) == {"trained", "random", "pursuit", "intercept", "encircle"}
    assert len(r["jsbsim"]["outcomes"]) == 1
