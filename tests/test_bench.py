"""`aerosurv bench`: suites checked before anything runs, rows equal to `evaluate`, n/a cells, the report."""

from __future__ import annotations

import json

import pytest

from aerosurv_fdm import api, seeds
from aerosurv_fdm.bench import report, suites
from aerosurv_fdm.cli import main
from aerosurv_fdm.learn.checkpoint import CheckpointError

SMALL = ("scenarios:\n  - mission: paper-cond2\n"
         "  - mission: quickstart\n    name: evading\n    set: [failures.t_max=30]\n")
RATE_KEYS = ("success_rate", "reached_rate", "escaped_rate", "timeout_rate", "flight_error_rate")


@pytest.fixture()
def small(tmp_path):
    path = tmp_path / "small.yaml"
    path.write_text(SMALL, encoding="utf-8")
    return path


def test_every_shipped_suite_loads_with_its_missions():
    assert {"paper", "weather", "evasion", "teams", "flight"} <= set(api.bench_suites())
    paper = suites.load_suite("paper")
    assert [s.name for s in paper.scenarios] == ["paper-cond1", "paper-cond2", "paper-cond3", "paper-calibrated-cond1",
                                                 "paper-calibrated-cond2", "paper-calibrated-cond3", "flight-cond2"]
    teams = suites.load_suite("teams")
    assert {s.mission.searchers.count for s in teams.scenarios} == {2, 3, 4, 6, 8}
    assert {s.mission.ufv.speed_kmh / s.mission.searchers.speed_kmh for s in teams.scenarios} == {1.0, 1.5, 2.0}
    assert suites.load_suite("flight").backend == "jsbsim"
    weather = suites.load_suite("weather")  # calm air, then whatever missions/scenarios/ holds now
    assert weather.scenarios[0].name == "calm" and weather.scenarios[0].source == "flight-cond2"
    assert all(s.source.startswith("scenarios/") for s in weather.scenarios[1:])
    assert not any(s.mission.training.scenarios for s in weather.scenarios)  # a training mixture is no scenario
    assert {"windy", "gusty", "storm", "noisy-radar", "late-radar", "lossy-link", "attrition", "all"} <= {
        s.name for s in weather.scenarios}


@pytest.mark.parametrize("text, message", [
    ("scenarios:\n  - mission: paper-cond2\n  - mission: nosuch\n", ":3: scenario 'nosuch': "),
    ("- mission: paper-cond2\n  set: [ufv.speed_kmh=-3]\n", ":1: scenario 'paper-cond2 ufv.speed_kmh=-3': "),
    ("- mission: paper-cond2\n- mission: paper-cond2\n", "two scenarios are named 'paper-cond2'"),
    ("- mission: paper-cond2\n  sett: [a=1]\n", ":1: unknown key 'sett'"),
    ("scenarios: 3\n", "expected a list of scenarios"),
])
def test_a_bad_suite_is_one_located_line_and_exit_code_2_before_any_episode(tmp_path, capsys, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text, encoding="utf-8")
    assert main(["bench", str(path), "--policies", "random", "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err and str(path) in err
    assert not (tmp_path / "out").exists()


def test_an_unknown_policy_or_suite_is_exit_code_2_before_any_episode(small, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["bench", str(small), "--policies", "random,no-such-policy", "--out", str(out), "--quiet"]) == 2
    assert "no-such-policy" in capsys.readouterr().err and not out.exists()
    assert main(["bench", "no-such-suite", "--policies", "random", "--quiet"]) == 2
    assert "'no-such-suite': no such suite" in capsys.readouterr().err


def test_every_row_equals_what_evaluate_gives_for_its_mission_policy_and_seed(small, tmp_path, capsys):
    plan = api.plan_bench(small, "random,intercept", seeds="1,4", episodes=300)
    bench = api.run_bench(plan, tmp_path / "b").bench
    assert len(bench["rows"]) == 2 * 2 * 2
    for row in bench["rows"]:
        overrides = next(s.overrides for s in plan.suite.scenarios if s.name == row["scenario"])
        args = ["evaluate", "paper-cond2" if row["scenario"] == "paper-cond2" else "quickstart", "--policy",
                row["policy"], "--episodes", "300", "--seed", str(seeds.held_out(row["seed"])), "--json", "--quiet"]
        assert main(args + [a for o in overrides for a in ("--set", o)]) == 0
        evaluated = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
        assert row["root_seed"] == evaluated["seed"] and row["episodes"] == evaluated["episodes"]
        assert {k: row[k] for k in RATE_KEYS} == {k: evaluated[k] for k in RATE_KEYS}
        assert row["successes"] == round(300 * evaluated["success_rate"])


def test_bench_seed_1_is_the_default_evaluation_of_a_mission_seeded_1(tmp_path):
    plan = api.plan_bench("evasion", ["intercept"], seeds=[1], episodes=200)
    row = api.run_bench(plan, tmp_path).bench["rows"][0]
    default = api.evaluate_policy(api.load_mission(row["mission"]), "intercept", episodes=200)
    assert row["root_seed"] == default.seed and row["success_rate"] == default.success_rate


def test_a_policy_that_cannot_fly_a_scenario_is_a_not_applicable_cell(tmp_path, monkeypatch):
    (tmp_path / "three_only.py").write_text(
        "from aerosurv_fdm.policies.baselines import BASELINES\n"
        "def ThreeOnly(mission):\n"
        "    if mission.searchers.count != 3:\n"
        "        raise ValueError(f'trained for 3 searchers, not {mission.searchers.count}')\n"
        "    return BASELINES['intercept'](mission)\n", encoding="utf-8")
    monkeypatch.syspath_prepend(str(tmp_path))
    suite = tmp_path / "teams.yaml"
    suite.write_text("- mission: quickstart\n- mission: quickstart\n  name: two\n  set: [searchers.count=2]\n")
    result = api.run_bench(api.plan_bench(suite, "three_only:ThreeOnly,random", seeds=[1], episodes=100),
                           tmp_path / "b")
    rows = {(r["scenario"], r["policy"]): r for r in result.bench["rows"]}
    na = rows[("two", "three_only:ThreeOnly")]
    assert not na["applicable"] and "trained for 3 searchers, not 2" in na["reason"] and na["success_rate"] is None
    assert rows[("quickstart", "three_only:ThreeOnly")]["applicable"] and result.not_applicable == 1
    md = (tmp_path / "b" / "report.md").read_text(encoding="utf-8")
    assert "| n/a |" in md and "trained for 3 searchers, not 2" in md
    csv_row = next(line for line in (tmp_path / "b" / "bench.csv").read_text().splitlines() if "ThreeOnly" in line
                   and line.startswith("two,"))
    assert ",False," in csv_row and ",0.0," not in csv_row  # blank, never a zero


def test_a_checkpoint_that_fits_no_scenario_gives_n_a_cells_not_an_error(small, tmp_path, monkeypatch):
    def refuse(spec, mission, greedy=False):
        raise CheckpointError(f"{spec}: trained on another mission")

    monkeypatch.setattr("aerosurv_fdm.api.missions.make_policy", refuse)
    plan = api.plan_bench(small, ["run/checkpoint"], seeds=[1], episodes=10)
    assert [c.reason for c in plan.cells] == ["run/checkpoint: trained on another mission"] * 2
    assert plan.total_episodes == 0


def test_wilson_interval_and_the_bold_winner():
    low, high = report.wilson(50, 100)
    assert (round(low, 4), round(high, 4)) == (0.4038, 0.5962)  # the textbook 95 % Wilson interval of 50/100
    assert report.wilson(0, 100)[0] == 0.0 and report.wilson(0, 0) == (0.0, 1.0)

    def entry(policy, k, n=1000):
        lo, hi = report.wilson(k, n)
        return {"policy": policy, "applicable": True, "success_rate": k / n, "low": lo, "high": hi}

    assert report.best([entry("a", 600), entry("b", 500), entry("c", 100)]) == "a"
    assert report.best([entry("a", 520), entry("b", 500)]) is None  # the intervals overlap: no bold
    assert report.best([entry("a", 10), {"policy": "b", "applicable": False}]) == "a"


def test_the_cli_prints_json_last_and_lists_the_suites(small, tmp_path, capsys):
    assert main(["bench", str(small), "--policies", "pursuit", "--seeds", "2", "--episodes", "50",
                 "--out", str(tmp_path / "b"), "--json", "--quiet"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["cells"] == 2 and summary["computed"] == 2 and summary["reused"] == 0
    assert sorted(p.rsplit("/", 1)[-1] for p in summary["files"]) == ["bench.csv", "bench.json", "heatmap.png",
                                                                        "report.md"]
    with pytest.raises(SystemExit):
        main(["bench", "--help"])
    assert "evasion" in capsys.readouterr().out


def test_a_suite_without_scenarios_is_not_applicable_not_an_error(tmp_path, capsys):
    path = tmp_path / "none.yaml"
    path.write_text("scenarios:\n  - mission: no-such-folder/*\n", encoding="utf-8")
    assert main(["bench", str(path), "--policies", "random", "--out", str(tmp_path / "b"), "--quiet"]) == 0
    assert "not applicable" in capsys.readouterr().err
    assert "No scenarios" in (tmp_path / "b" / "report.md").read_text(encoding="utf-8")
