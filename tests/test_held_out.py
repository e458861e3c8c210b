"""The seed scheme end to end: `aerosurv evaluate MISSION --policy RUN` without --seed never scores a run on an
episode it trained on (docs/seeds.md). The episodes are those the world was really reset with, caught in flight."""

from __future__ import annotations

import json

import pytest

from aerosurv_fdm import seeds
from aerosurv_fdm.cli import main
from aerosurv_fdm.world.kinematic import KinematicWorld

SMOKE_SEED = 7  # missions/smoke.yaml


@pytest.fixture
def worlds(monkeypatch):
    """Every episode any kinematic world is reset with, as (entry angle, dest angle), under the current label."""
    seen: dict[str, set[tuple[float, float]]] = {}
    label = ["train"]
    reset = KinematicWorld.reset

    def spy(self, episodes):
        seen.setdefault(label[0], set()).update(zip(episodes.entry_angle.tolist(), episodes.dest_angle.tolist()))
        return reset(self, episodes)

    monkeypatch.setattr(KinematicWorld, "reset", spy)
    return seen, label


def _evaluate(capsys, run, *extra: str) -> dict:
    assert main(["evaluate", "smoke", "--policy", str(run), "--episodes", "2000", "--json", "--quiet", *extra]) == 0
    return json.loads(capsys.readouterr().out.strip().splitlines()[-1])


def test_evaluate_without_seed_never_meets_a_training_episode(tmp_path, capsys, worlds):
    seen, label = worlds
    run = tmp_path / "run"
    assert main(["train", "smoke", "--out", str(run), "--quiet"]) == 0
    label[0] = "default"
    default = _evaluate(capsys, run)
    label[0] = "training seed"
    _evaluate(capsys, run, "--seed", str(SMOKE_SEED))
    label[0] = "reported seed"
    again = _evaluate(capsys, run, "--seed", str(default["seed"]))

    assert len(seen["train"]) == 300 and len(seen["default"]) == 2000
    assert not seen["train"] & seen["default"]
    assert default["seed"] == seeds.held_out(SMOKE_SEED) and seeds.purpose(default["seed"]) == "held-out"
    assert seen["train"] <= seen["training seed"]  # the check can fail: the training seed meets every one
    assert seen["reported seed"] == seen["default"] and again == {**default, "wall_s": again["wall_s"],
                                                                  "episodes_per_s": again["episodes_per_s"]}
