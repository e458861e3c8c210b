"""The Python API: the README's examples run as written, typed results, a light import."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import aerosurv_fdm as af

ROOT = Path(__file__).resolve().parents[1]
HEAVY = ("numba", "matplotlib", "jsbsim", "torch", "ray", "pettingzoo")


def _readme_blocks(kind: str) -> list[str]:
    """The `kind` code blocks of the README's "Python API" section (up to the next top-level section)."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text[text.index("## Python API"):]
    section = section[:section.index("\n## ", 1)]
    return re.findall(rf"```{kind}\n(.*?)```", section, flags=re.S)


def _readme_examples() -> list[str]:
    return _readme_blocks("python")


def _run(code: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True, timeout=600)


def test_readme_has_the_examples():
    assert len(_readme_examples()) == 2


def test_readme_worked_example_runs(tmp_path):
    api, env = _readme_examples()
    done = _run(api, tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout == _readme_blocks("text")[0]  # what the README says it prints
    assert (tmp_path / "runs" / "api-example" / "checkpoint.npz").is_file()
    played = _run(env, tmp_path)
    assert played.returncode == 0 and "'outcome': " in played.stdout, played.stderr


def test_import_is_light_until_a_call_needs_more():
    code = ("import sys, aerosurv_fdm as af\n"
            f"heavy = {HEAVY!r}\n"
            "print([h for h in heavy if h in sys.modules])\n"
            "m = af.load_mission('paper-cond2')\n"
            "print([h for h in heavy if h in sys.modules])\n"
            "af.evaluate_policy(m, 'random', episodes=10)\n"
            "print([h for h in heavy if h in sys.modules])\n")
    done = _run(code, ROOT)
    assert done.stdout.splitlines() == ["[]", "[]", "['numba']"], done.stderr


def test_results_are_typed_and_consistent():
    mission = af.load_mission("smoke", ["detection.radius_km=60"])
    assert mission.detection.radius_km == 60
    result = af.evaluate_policy(mission, "intercept", episodes=500, seed=9, record=2)
    assert isinstance(result, af.Evaluation) and result.episodes == 500 and len(result.trajectories) == 2
    rates = [result.success_rate, result.reached_rate, result.escaped_rate, result.timeout_rate]
    assert sum(rates) == pytest.approx(1.0)
    assert result.success_rate == np.mean(result.outcomes == af.Outcome.SUCCESS)
    again = af.evaluate_policy(mission, af.make_policy("intercept", mission), episodes=500, seed=9)
    assert np.array_equal(again.outcomes, result.outcomes)
    assert set(result.to_dict()) >= {"mission", "policy", "seed", "episodes", "success_rate", "mean_steps"}


def test_bad_override_names_the_field():
    with pytest.raises(af.MissionError, match="ufv.sped_kmh"):
        af.load_mission("paper-cond2", {"ufv.sped_kmh": 400})


def test_run_pipeline_takes_another_learner(tmp_path):
    """The learner step is pluggable: here one that 'learns' the pursuit baseline."""
    from aerosurv_fdm.learn.trainer import TrainingSummary
    from aerosurv_fdm.policies.baselines import PursuitPolicy

    def pursuit_learner(mission, run_dir, episodes, progress):
        summary = TrainingSummary(run_dir=run_dir, episodes=0, trained_now=0, block_success=(), wall_s=0.0,
                                  cpu_s=0.0, learner="pursuit")
        return af.Trained(summary, PursuitPolicy(mission))

    mission = af.load_mission("smoke")
    result = af.run_pipeline(mission, tmp_path / "run", eval_episodes=300, plot_episodes=0, fly_episodes=0,
                             learner=pursuit_learner)
    assert isinstance(result, af.RunResult) and result.flights is None and result.pictures == ()
    trained, pursuit = result.evaluations["trained"], result.evaluations["pursuit"]
    assert np.array_equal(trained.outcomes, pursuit.outcomes)  # same policy, same episodes
    assert result.to_dict()["evaluation"]["pursuit"]["episodes"] == 300


def test_no_exported_name_is_also_a_submodule():
    """Importing a submodule binds its name on the package; an API name must never be one (e.g. evaluate)."""
    import importlib.util

    clashes = [n for n in af.__all__ if n != "__version__" and importlib.util.find_spec(f"aerosurv_fdm.{n}")]
    assert clashes == []
    assert callable(af.evaluate_policy) and callable(af.train) and callable(af.fly)


def test_what_the_commands_call_is_api(tmp_path):
    """The functions behind evaluate, check and keygen: the held-out default seed, the mission's YAML, keys."""
    from aerosurv_fdm import api, seeds

    mission = af.load_mission("smoke")
    held = api.evaluate_policy(mission, "random", episodes=50)
    assert held.seed == api.default_seed(mission) == seeds.held_out(mission.seed) and held.policy == "random"
    again = api.evaluate_policy(mission, "random", episodes=50, seed=held.seed)
    trained_on = api.evaluate_policy(mission, "random", episodes=50, seed=mission.seed)
    assert np.array_equal(held.outcomes, again.outcomes) and not np.array_equal(held.steps, trained_on.steps)
    rows = api.write_per_episode(tmp_path / "rows.csv", held).read_text().splitlines()
    assert rows[0] == "episode,outcome,steps" and len(rows) == 51 and rows[1].split(",")[1] in held.outcome_names
    assert "smoke" in api.mission_presets() and api.mission_path("smoke").name == "smoke.yaml"
    (tmp_path / "m.yaml").write_text(api.mission_yaml(mission))
    assert af.load_mission(tmp_path / "m.yaml") == mission
    passphrase = api.make_signing_key(tmp_path / "keys" / "k", parents=True)
    assert len(api.load_signing_key(tmp_path / "keys" / "k")) == 32 and len(passphrase) >= 16
    with pytest.raises(af.AerosurvError, match="--parents"):
        api.make_signing_key(tmp_path / "none" / "k")


def test_one_result_type_and_one_outcome_vocabulary():
    """Flight errors are an Outcome; the evaluation loop's result is the labelled Evaluation the API returns."""
    from aerosurv_fdm.evaluate import EvalResult
    from aerosurv_fdm.results import Evaluation

    assert EvalResult is Evaluation and af.Outcome(-1) is af.Outcome.FLIGHT_ERROR
    part = Evaluation(np.array([1, 2, -1, -1], np.int8), np.array([3, 4, 1, 0]), 2.0, errors={2: "stall", 3: "stall"})
    assert part.rates() == {"success_rate": 0.25, "reached_rate": 0.25, "escaped_rate": 0.0, "timeout_rate": 0.0,
                            "flight_error_rate": 0.5}
    assert part.outcome_names == ["success", "reached", "flight_error", "flight_error"] and part.mean_steps == 2.0
    both = Evaluation.concat([part, part], 1.0).labelled("m", "p", "jsbsim", 3)
    assert both.episodes == 8 and both.flight_error_rate == 0.5 and both.episodes_per_s == 8.0
    assert list(both.to_dict()) == ["mission", "policy", "backend", "seed", "episodes", "success_rate",
                                    "reached_rate", "escaped_rate", "timeout_rate", "flight_error_rate",
                                    "mean_steps", "wall_s", "episodes_per_s"]
