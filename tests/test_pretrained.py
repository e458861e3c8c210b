"""The shipped pretrained teams: `--policy pretrained:NAME` everywhere, cards that hold, checksums that bite."""

from __future__ import annotations

import shlex
import shutil
import tomllib
from pathlib import Path

import numpy as np
import pytest
import yaml
from support.cli import json_tail

from aerosurv_fdm import api
from aerosurv_fdm.cli import main
from aerosurv_fdm.learn import mappo_checkpoint
from aerosurv_fdm.policies import pretrained
from aerosurv_fdm.policies.pretrained import PREFIX, root, team, teams

pytest.importorskip("torch")

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ("quickstart", "flight-cond2", "paper-calibrated-cond2")


def test_the_teams_the_issue_asks_for_are_shipped_under_5_mb():
    assert set(SHIPPED) <= set(pretrained.names())
    files = [p for p in root().rglob("*") if p.is_file() and "__pycache__" not in p.parts]
    assert sum(p.stat().st_size for p in files) < 5 * 2**20


TIMING_FIELDS = ("wall_s", "cpu_s")  # recorded on every card (their values are the machine's, never checked)


def test_every_card_is_complete_and_its_checksum_matches():
    for shipped in teams():
        card = shipped.card
        assert shipped.verified() == shipped.weights
        assert card["commit"] and len(card["commit"]) == 40 and card["command"].startswith("aerosurv train ")
        assert card["training"]["episodes"] > 0 and set(TIMING_FIELDS) <= set(card["training"])
        ev = card["evaluation"]
        assert ev["episodes"] >= 3000 and ev["seed"] != card["training"]["seed"]
        lo, hi = ev["success"]["wilson95"]
        assert lo <= ev["success"]["rate"] <= hi
        _, meta = mappo_checkpoint.load(shipped.weights)
        assert meta["mission_hash"] == card["mission_hash"] and set(meta) >= {"architecture", "interface"}


def test_the_wheel_ships_every_team_file():
    setup = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert "aerosurv_fdm.pretrained" in setup["packages"]
    patterns = setup["package-data"]["aerosurv_fdm.pretrained"]
    shipped = {p for pattern in patterns for p in root().glob(pattern)}
    assert shipped == {p for p in root().glob("*/*") if p.is_file()}


def test_quickstart_team_holds_its_card_figure_and_the_issue_floor():
    """The card's evaluation, re-run through the API: the same rate to the episode, and >= MAPPO's 25.6 %."""
    ev = team("quickstart").card["evaluation"]
    mission = api.load_mission("quickstart")
    result = api.evaluate_policy(mission, f"{PREFIX}quickstart", episodes=ev["episodes"], seed=ev["seed"])
    assert result.success_rate == pytest.approx(ev["success"]["rate"], abs=1e-5)
    assert result.success_rate >= 0.256 and ev["seed"] == api.default_seed(mission)


def test_every_team_plays_in_the_cli(capsys):
    for name in pretrained.names():
        card = team(name).card
        assert main(["evaluate", card["mission"], "--policy", f"{PREFIX}{name}", "--episodes", "100", "--json",
                     "--quiet"]) == 0
        assert json_tail(capsys.readouterr().out)["episodes"] == 100



def test_a_team_flies(tmp_path, capsys):
    assert main(["fly", "quickstart", "--policy", "pretrained:quickstart", "--backend", "kinematic", "--episodes", "1",
                 "--out", str(tmp_path), "--json", "--quiet"]) == 0
    flown = json_tail(capsys.readouterr().out)
    assert flown["policy"] == "pretrained:quickstart" and len(flown["episodes"]) == 1


def test_a_team_plays_in_the_env_from_its_observations():
    """The PettingZoo env's observations are the states a policy acts on: a whole episode, greedily."""
    from aerosurv_fdm.env import parallel_env

    env = parallel_env("quickstart")
    policy = api.make_policy(f"{PREFIX}quickstart", env.mission)
    obs, _ = env.reset(seed=7)
    infos: dict = {}
    while env.agents:
        states = np.stack([obs[a] for a in env.agents])[None]
        actions = policy.act(states, np.zeros(states.shape[:2]))[0]
        obs, _, _, _, infos = env.step(dict(zip(env.agents, actions.tolist())))
    assert next(iter(infos.values()))["outcome"] in ("success", "reached", "escaped", "timeout")


def test_policies_lists_every_team_with_its_card(capsys):
    assert main(["policies", "--json"]) == 0
    rows = json_tail(capsys.readouterr().out)["policies"]
    assert [r["policy"] for r in rows] == [f"{PREFIX}{n}" for n in pretrained.names()]
    assert all(r["command"].startswith("aerosurv train ") and 0 <= r["success_rate"] <= 1 for r in rows)
    assert main(["policies"]) == 0
    text = capsys.readouterr().out
    assert all(f"{PREFIX}{n}" in text for n in SHIPPED)
    assert main(["policies", "quickstart"]) == 0
    assert yaml.safe_load(capsys.readouterr().out)["mission"] == "quickstart"


@pytest.fixture
def copied(tmp_path, monkeypatch):
    """A copy of the shipped teams that the test may damage; the loader reads it instead."""
    shutil.copytree(root(), tmp_path / "teams")
    monkeypatch.setattr(pretrained, "root", lambda: tmp_path / "teams")
    return tmp_path / "teams" / "quickstart"


@pytest.mark.parametrize("damage", ["flip", "truncate"])
def test_a_corrupt_team_is_one_line_and_exit_2(copied, capsys, damage):
    weights = copied / team("quickstart").card["weights"]
    data = bytearray(weights.read_bytes())
    if damage == "flip":
        data[len(data) // 2] ^= 0xFF
    weights.write_bytes(bytes(data) if damage == "flip" else bytes(data[: len(data) // 3]))
    for argv in (["evaluate", "quickstart", "--policy", "pretrained:quickstart", "--episodes", "5"],
                 ["policies", "quickstart"]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and "checksum" in err and "Traceback" not in err


def test_a_card_without_its_fields_or_an_unknown_name_is_exit_2(copied, capsys):
    card = yaml.safe_load((copied / "card.yaml").read_text())
    del card["sha256"]
    (copied / "card.yaml").write_text(yaml.safe_dump(card))
    assert main(["evaluate", "quickstart", "--policy", "pretrained:quickstart", "--episodes", "5"]) == 2
    assert "lacks sha256" in capsys.readouterr().err
    for name in ("nonexistent", "../quickstart", ""):
        assert main(["evaluate", "quickstart", "--policy", f"pretrained:{name}", "--episodes", "5"]) == 2
        assert "no such pretrained team" in capsys.readouterr().err


def _card_command(name: str, out: Path, *extra: str) -> list[str]:
    """The card's training command as CLI arguments, into `out`, with `extra` options appended."""
    argv = shlex.split(team(name).card["command"])[1:]
    if "--out" in argv:
        i = argv.index("--out")
        del argv[i : i + 2]
    return [*argv, "--out", str(out), "--json", "--quiet", *extra]


def test_the_card_command_retrains_the_same_mission(tmp_path, capsys):
    """Fast: one rollout of the card's command trains on exactly the mission the card names (its hash)."""
    card = team("quickstart").card
    assert main(_card_command("quickstart", tmp_path / "run", "--episodes", "512")) == 0
    assert json_tail(capsys.readouterr().out)["episodes"] == 512
    _, meta = mappo_checkpoint.load(tmp_path / "run")
    assert meta["mission_hash"] == card["mission_hash"] and meta["seed"] == card["training"]["seed"]


@pytest.mark.slow
def test_the_card_command_with_a_short_budget_moves_toward_the_card(tmp_path, capsys):
    """A tenth of the budget of the card's command already lifts the team clearly above random
    (random 27 %, the card 68 % on flight-cond2), on the card's held-out episodes."""
    card = team("flight-cond2").card
    assert main(_card_command("flight-cond2", tmp_path / "run", "--episodes", "20480")) == 0
    capsys.readouterr()
    mission = api.load_mission("flight-cond2")
    seed, n = card["evaluation"]["seed"], 1000
    short = api.evaluate_policy(mission, str(tmp_path / "run"), episodes=n, seed=seed, greedy=True).success_rate
    rand = api.evaluate_policy(mission, "random", episodes=n, seed=seed).success_rate
    assert rand + 0.05 < short < card["evaluation"]["success"]["rate"] + 0.05
