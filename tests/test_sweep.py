"""`aerosurv sweep`: plan, table, and the folder contract: Ctrl-C keeps every finished run, a rerun skips
them and resumes the interrupted ones, and the table then equals the one of an uninterrupted sweep."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from aerosurv_fdm import seeds, sweep
from aerosurv_fdm.cli import main
from aerosurv_fdm.learn.run_folder import read_metrics

SWEEP = ["sweep", "smoke", "--seeds", "1-3", "--episodes", "5000", "--eval-episodes", "200", "--json"]
# The child restores Python's Ctrl-C handler: a shell's background job may have inherited SIGINT ignored.
CHILD = ("import signal, sys; signal.signal(signal.SIGINT, signal.default_int_handler); "
         "from aerosurv_fdm.cli import main; sys.exit(main(sys.argv[1:]))")


def test_seeds_and_grid_parse_as_documented():
    assert sweep.parse_seeds("1-5") == [1, 2, 3, 4, 5]
    assert sweep.parse_seeds("1,4,7") == [1, 4, 7] and sweep.parse_seeds("3") == [3]
    assert sweep.parse_grid(["learner.eta=0.5,1", "actions.deltas_deg=[-90, 0, 90],[-45, 45]"]) == [
        ("learner.eta", ["0.5", "1"]), ("actions.deltas_deg", ["[-90, 0, 90]", "[-45, 45]"])]
    for bad in ("1-", "x", "2,2"):
        with pytest.raises(sweep.SweepError):
            sweep.parse_seeds(bad)
    with pytest.raises(sweep.SweepError):
        sweep.parse_grid(["learner.eta"])


def test_plan_gives_one_folder_per_point_and_seed(tmp_path):
    runs = sweep.plan("smoke", (), [1, 2], sweep.parse_grid(["learner.temperature=0.5,2"]), tmp_path)
    assert [(r.label, r.mission.seed) for r in runs] == [("learner.temperature=0.5", 1), ("learner.temperature=0.5", 2),
                                                         ("learner.temperature=2", 1), ("learner.temperature=2", 2)]
    assert len({r.run_dir for r in runs}) == 4 and all(r.run_dir.parent == tmp_path.resolve() for r in runs)
    assert [r.mission.learner.temperature for r in runs] == [0.5, 0.5, 2.0, 2.0]


def test_a_bad_grid_field_is_a_one_line_error_before_anything_runs(tmp_path, capsys):
    assert main(["sweep", "smoke", "--seeds", "1", "--grid", "learner.nonsense=1,2", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "learner.nonsense" in err
    assert not any(tmp_path.iterdir())


def test_a_mappo_sweep_trains_and_evaluates_each_seed(tmp_path, capsys):
    assert main(["sweep", "smoke", "--seeds", "1-2", "--learner", "mappo", "--episodes", "200", "--eval-episodes",
                 "100", "--json", "--quiet", "--out", str(tmp_path)]) == 0
    report = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert report["learner"] == "mappo" and [r["learner"] for r in report["runs"]] == ["mappo", "mappo"]
    # evaluated on each seed's held-out episodes, never on its training ones
    assert [(r["eval_seed"], r["evaluation"]["seed"]) for r in report["runs"]] == [
        (seeds.held_out(1), seeds.held_out(1)), (seeds.held_out(2), seeds.held_out(2))]
    point = report["points"][0]
    assert point["seeds"] == [1, 2] and set(point["evaluation"]) == set(sweep.OUTCOMES)
    assert (tmp_path / "sweep.csv").exists() and (tmp_path / "learning_curves.png").stat().st_size > 0


def _table(stdout: str) -> list:
    return json.loads(stdout.strip().splitlines()[-1])["points"]


def _trained(run_dir: Path) -> int:
    """Episodes a run folder's metrics say are trained (0 before its first block)."""
    try:
        return int(read_metrics(run_dir)[-1]["episode_end"])
    except (OSError, IndexError, KeyError, ValueError):  # not written yet (or being replaced)
        return 0


def _snapshot(run_dir: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in run_dir.iterdir() if p.is_file()}


@pytest.fixture(scope="module")
def straight(tmp_path_factory) -> list:
    """The table of the sweep run without interruption."""
    out = tmp_path_factory.mktemp("straight")
    proc = subprocess.run([sys.executable, "-c", CHILD, *SWEEP, "--quiet", "--out", str(out)], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return _table(proc.stdout)


@pytest.mark.parametrize("workers", ["1", "2"])
def test_ctrl_c_keeps_finished_runs_and_a_rerun_completes_the_same_table(tmp_path, capsys, straight, workers):
    """Interrupted in this process or with its runs on Ray workers; the rerun (in-process) finishes it."""
    out = tmp_path / "interrupted"
    argv = [*SWEEP, "--out", str(out)]
    child = subprocess.Popen([sys.executable, "-c", CHILD, *argv, "--workers", workers], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 180
    while time.monotonic() < deadline and child.poll() is None:  # one run finished, another mid-training
        done = [d for d in out.glob("*__s*") if (d / sweep.RESULT).exists()]
        if done and any(0 < _trained(d) <= 1000 for d in out.glob("*__s*") if d not in done):
            break
        time.sleep(0.01)
    assert child.poll() is None, "the sweep ended before it could be interrupted"
    kept = {d: _snapshot(d) for d in done}
    child.send_signal(signal.SIGINT)
    _, err = child.communicate(timeout=120)
    assert child.returncode == 130, err
    assert "finished runs are kept" in err and "resume with: aerosurv sweep" in err and "Traceback" not in err
    assert {d: _snapshot(d) for d in done} == kept  # the finished runs are intact

    assert main([*argv, "--quiet"]) == 0
    rerun = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    status = {Path(r["run_dir"]).name: r["status"] for r in rerun["runs"]}
    assert all(status[d.name] == "finished before" for d in done)
    assert any(s.startswith("resumed at episode") for s in status.values()), status
    assert {d: _snapshot(d) for d in done} == kept  # skipped, not rewritten
    assert rerun["points"] == straight
