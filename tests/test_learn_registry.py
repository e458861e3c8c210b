"""The learner frame: one registry names the learners (CLI choices included), and the train/run/sweep
commands reach them only through the library's API."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from aerosurv_fdm import api
from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.cli import build_parser
from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.learn import checkpoint, mappo_checkpoint, registry
from aerosurv_fdm.learn.run_folder import RunFolder, TrainingSummary
from aerosurv_fdm.policies.baselines import PursuitPolicy

COMMANDS = Path(__file__).resolve().parents[1] / "aerosurv_fdm" / "commands"
ALLOWED = ("aerosurv_fdm.api", "aerosurv_fdm.results", "aerosurv_fdm.errors", "aerosurv_fdm.progress",
           "aerosurv_fdm.commands")


class PursuitTrainer:
    """A 'learner' that trains nothing into a real run folder and hands back the pursuit baseline."""

    def __init__(self, mission, run_dir, episodes=None, progress=None) -> None:
        self.mission, self.folder = mission, RunFolder(run_dir, mission, "pursuit.json")

    def intro(self) -> str:
        return "pursuit needs no training"

    def run(self, resume: bool = False) -> TrainingSummary:
        self.folder.resuming(resume)
        self.folder.begin()
        self.folder.checkpoint.write_text("{}", encoding="utf-8")
        return TrainingSummary(self.folder.path, 0, 0, (), 0.0, 0.0, learner="pursuit")

    def policy(self, greedy: bool = False) -> PursuitPolicy:
        return PursuitPolicy(self.mission)


def _learner_choices(command: str) -> list[str]:
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command").choices[command]
    return list(next(a for a in sub._actions if a.dest == "learner").choices)


def test_the_cli_choices_are_the_registered_learners():
    assert registry.names() == ("psev", "mappo") == api.learner_names()
    assert _learner_choices("train") == _learner_choices("sweep") == ["psev", "mappo"]
    assert registry.get("psev").checkpoint == checkpoint.FILENAME
    assert registry.get("mappo").checkpoint == mappo_checkpoint.FILENAME
    with pytest.raises(AerosurvError, match="unknown learner 'nope'; known: psev, mappo"):
        registry.get("nope")
    with pytest.raises(ValueError, match="registered already"):
        registry.register(registry.get("psev"))


def test_a_registered_learner_is_offered_and_trains_through_the_api(tmp_path):
    spec = registry.register(registry.LearnerSpec("pursuit", "the pursuit baseline", f"{__name__}:PursuitTrainer",
                                                  "pursuit.json"))
    try:
        assert "pursuit" in _learner_choices("train")
        mission = mission_mod.load("smoke")
        trainer = api.make_trainer(mission, tmp_path / "run", learner="pursuit", device="cuda")  # not its option
        assert trainer.intro() == "pursuit needs no training" and trainer.run().learner == "pursuit"
        assert (tmp_path / "run" / "mission.yaml").is_file() and (tmp_path / "run" / spec.checkpoint).is_file()
        with pytest.raises(AerosurvError, match="already holds a run; pass --resume"):
            api.make_trainer(mission, tmp_path / "run", learner="pursuit").run()
    finally:
        registry._LEARNERS.pop("pursuit")


@pytest.mark.parametrize("command", ["train", "run", "sweep"])
def test_the_training_commands_import_only_the_api(command):
    tree = ast.parse((COMMANDS / f"{command}.py").read_text(encoding="utf-8"))
    names = [a.name for node in ast.walk(tree) if isinstance(node, ast.Import) for a in node.names]
    names += [node.module + (f".{a.name}" if node.module == "aerosurv_fdm" else "")
              for node in ast.walk(tree) if isinstance(node, ast.ImportFrom) and node.module for a in node.names]
    ours = [n for n in names if n.startswith("aerosurv_fdm")]
    assert ours and all(n.startswith(ALLOWED) for n in ours), ours
