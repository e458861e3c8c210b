"""The scenario presets (missions/scenarios/) and the all-weather mixture: every preset loads and runs with
every command; a mixture splits episodes by number among sub-worlds of the right conditions, repeats and resumes
exactly, and refuses a bad entry in one located line."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from support.cli import json_tail

from aerosurv_fdm import api, scenario_rules, scenarios
from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.cli import main
from aerosurv_fdm.learn import mappo, mappo_checkpoint
from aerosurv_fdm.learn.checkpoint import CheckpointError
from aerosurv_fdm.learn.run_folder import read_metrics

PRESETS = ("windy", "gusty", "storm", "noisy-radar", "late-radar", "lossy-link", "attrition", "all")
TINY = ("mappo.envs=24", "mappo.hidden=16", "mappo.embed=4", "mappo.epochs=1", "mappo.minibatches=2")
MIX = ("training.learner=mappo", "training.scenarios=[calm, windy, lossy-link]", *TINY)
SHORT = ("failures.t_max=2",)


def test_every_issue_preset_ships_with_a_comment_and_only_its_conditions_differ_from_flight_cond2():
    base = mission_mod.load("flight-cond2")
    assert set(PRESETS) <= set(scenario_rules.known())
    for name in PRESETS:
        path = scenario_rules.path_of(name)
        assert path.read_text().startswith("# Scenario preset"), name
        m = mission_mod.load(f"scenarios/{name}")
        assert m.name == name
        assert all(getattr(m, s) == getattr(base, s) for s in scenario_rules.PHYSICS), name
        assert scenarios.conditions(m) != scenarios.conditions(base), name
    every = mission_mod.load("scenarios/all")
    assert (every.weather.wind_speed_ms, every.sensing.searcher_pd, every.comms.command_loss,
            every.attrition.rate_per_h) == (15.0, 0.8, 0.1, 0.2)


def test_presets_are_listed_and_unknown_ones_named(capsys):
    assert "scenarios/windy" in mission_mod.preset_names()
    assert main(["check", "scenarios/wndy"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "scenarios/windy" in err[0]


@pytest.mark.parametrize("name", [*PRESETS, "all-weather-training"])
def test_each_preset_evaluates_through_the_cli(name, capsys):
    assert main(["evaluate", f"scenarios/{name}", "--policy", "intercept", "--episodes", "20", "--seed", "3",
                 "--json", "--quiet"]) == 0
    out = json_tail(capsys.readouterr().out)
    assert out["episodes"] == 20 and out["mission"] == name


def test_a_preset_trains_sweeps_and_runs_in_the_api_and_the_env(tmp_path, capsys):
    overrides = ("training.episodes=40", "training.block=20", *SHORT)
    mission = api.load_mission("scenarios/all", overrides)
    assert api.train(mission, tmp_path / "psev").summary.episodes == 40
    result = api.evaluate_policy(mission, tmp_path / "psev", episodes=10, seed=2)
    assert len(result.outcomes) == 10
    sets = [a for o in overrides for a in ("--set", o)]
    assert main(["sweep", "scenarios/gusty", "--seeds", "1", "--eval-episodes", "10", "--json", "--quiet",
                 "--out", str(tmp_path / "sweep"), *sets]) == 0
    assert json_tail(capsys.readouterr().out)["runs"]
    pytest.importorskip("pettingzoo")
    from aerosurv_fdm.env import parallel_env

    env = parallel_env("scenarios/lossy-link", overrides=SHORT)
    obs, _ = env.reset(seed=4)
    assert set(obs) == set(env.agents)


def test_a_preset_flies_in_jsbsim(tmp_path, capsys):
    pytest.importorskip("jsbsim")
    assert main(["fly", "scenarios/windy", "--policy", "pursuit", "--episodes", "1", "--seed", "3", "--out",
                 str(tmp_path), "--json", "--set", "failures.t_max=1"]) == 0
    assert json_tail(capsys.readouterr().out)["episodes"]


def test_sub_missions_carry_each_scenarios_conditions_on_the_base_physics():
    base = mission_mod.load("flight-cond2", MIX)
    subs = scenarios.sub_missions(base)
    assert [n for n, _ in subs] == ["calm", "windy", "lossy-link"]
    windy, lossy = mission_mod.load("scenarios/windy"), mission_mod.load("scenarios/lossy-link")
    assert scenarios.conditions(subs[0][1]) == scenarios.conditions(mission_mod.load("flight-cond2"))
    assert scenarios.conditions(subs[1][1]) == scenarios.conditions(windy)
    assert scenarios.conditions(subs[2][1]) == scenarios.conditions(lossy)
    for _, sub in subs:
        assert sub.mappo == base.mappo and sub.seed == base.seed and not sub.training.scenarios
        assert all(getattr(sub, s) == getattr(base, s) for s in scenario_rules.PHYSICS)
    assert scenarios.sub_missions(mission_mod.load("flight-cond2")) == (("", mission_mod.load("flight-cond2")),)


def test_the_split_is_by_episode_number_so_any_chunking_gives_the_same_scenario():
    index = np.arange(5, 17)
    parts = scenarios.split(index, 3)
    assert [list(index[p]) for p in parts] == [[6, 9, 12, 15], [7, 10, 13, 16], [5, 8, 11, 14]]
    whole = {int(i): k for k, p in enumerate(parts) for i in index[p]}
    halves = [scenarios.split(index[:7], 3), scenarios.split(index[7:], 3)]
    again = {int(index[:7][i]): k for k, p in enumerate(halves[0]) for i in p}
    again |= {int(index[7:][i]): k for k, p in enumerate(halves[1]) for i in p}
    assert again == whole


def test_each_rollout_flies_each_sub_world_on_its_own_episodes(tmp_path, monkeypatch):
    seen = []
    real = mappo.rollout

    def spy(world, episodes, nets, mission, seed, device):
        seen.append((mission.weather, mission.comms, episodes.index.copy(), world.mission.weather))
        return real(world, episodes, nets, mission, seed, device)

    monkeypatch.setattr(mappo, "rollout", spy)
    mission = mission_mod.load("flight-cond2", MIX)
    mappo.MappoTrainer(mission, tmp_path / "run", episodes=48).run()
    rows = read_metrics(tmp_path / "run")
    subs = dict(scenarios.sub_missions(mission))
    assert len(seen) == 6  # 2 rollouts of 24 episodes x 3 scenarios
    for k, (weather, comms, index, world_weather) in enumerate(seen):
        name = ["calm", "windy", "lossy-link"][k % 3]
        assert (weather, comms, world_weather) == (subs[name].weather, subs[name].comms, subs[name].weather)
        assert len(index) == 8 and np.all(index % 3 == k % 3)
    assert sorted(np.concatenate([s[2] for s in seen]).tolist()) == list(range(48))  # each episode once
    assert {"success_rate_calm", "success_rate_windy", "success_rate_lossy-link"} <= set(rows[0])
    for row in rows:
        assert row["success_rate"] == pytest.approx(np.mean([row[f"success_rate_{n}"] for n in subs]))


def _run(path, episodes, resume=False):
    trainer = mappo.MappoTrainer(mission_mod.load("flight-cond2", MIX), path, episodes=episodes)
    trainer.run(resume=resume)
    return read_metrics(path), mappo_checkpoint.load(path)[0]["nets"]


def test_a_mixture_repeats_and_resumes_exactly(tmp_path):
    rows, nets = _run(tmp_path / "whole", 72)
    again, _ = _run(tmp_path / "again", 72)
    _run(tmp_path / "split", 24)
    resumed, resumed_nets = _run(tmp_path / "split", 72, resume=True)
    drop = ("wall_s",)
    strip = [[{k: v for k, v in r.items() if k not in drop} for r in x] for x in (rows, again, resumed)]
    assert strip[0] == strip[1] == strip[2]
    assert all(np.array_equal(nets[k].numpy(), resumed_nets[k].numpy()) for k in nets)


def test_resume_refuses_scenarios_whose_conditions_changed(tmp_path, monkeypatch):
    _run(tmp_path / "run", 24)
    real = scenarios.sub_missions

    def windier(mission):
        subs = list(real(mission))
        name, m = subs[1]
        subs[1] = (name, dataclasses.replace(m, weather=dataclasses.replace(m.weather, wind_speed_ms=20.0)))
        return tuple(subs)

    monkeypatch.setattr(scenarios, "sub_missions", windier)
    with pytest.raises(CheckpointError, match="other scenario conditions"):
        _run(tmp_path / "run", 48, resume=True)


@pytest.mark.parametrize(("sets", "field", "says"), [
    (("training.scenarios=[calm, wndy]",), "training.scenarios.1", "did you mean 'windy'"),
    (("training.scenarios=[windy, windy]",), "training.scenarios.1", "appears twice"),
    (("training.scenarios=[windy]", "training.learner=psev"), "training.scenarios", "MAPPO option"),
    (("training.scenarios=[windy]", "sensing.radar_pd=0.5"), "sensing.radar_pd", "must stay neutral"),
    (("training.scenarios=[windy]", "failures.t_max=9"), "training.scenarios.0", "failures differ"),
])
def test_a_bad_mixture_is_one_located_line(sets, field, says, capsys):
    argv = ["check", "flight-cond2", "--set", "training.learner=mappo"]
    assert main([*argv, *(a for s in sets for a in ("--set", s))]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"field '{field}'" in err[0] and says in err[0], err


def test_a_bad_entry_in_a_file_names_its_line(tmp_path):
    text = scenario_rules.path_of("all-weather-training").read_text().replace("late-radar", "late-radr")
    path = tmp_path / "mix.yaml"
    path.write_text(text)
    line = next(i for i, t in enumerate(text.splitlines(), 1) if "late-radr" in t)
    with pytest.raises(mission_mod.MissionError, match=rf"^{path}:{line}: field 'training.scenarios.5'"):
        mission_mod.load(path)


def test_the_wheel_ships_every_scenario_preset():
    import tomllib
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    patterns = tomllib.loads((root / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]
    shipped = {p for pattern in patterns["aerosurv_fdm.missions"] for p in (root / "missions").glob(pattern)}
    assert set((root / "missions" / "scenarios").glob("*.yaml")) <= shipped
    assert len(list((root / "missions" / "scenarios").glob("*.yaml"))) == len(PRESETS) + 1
