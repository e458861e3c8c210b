"""A bench stopped by `kill -9` or Ctrl-C resumes to identical files without recomputing a finished cell; the
files do not depend on the worker count."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from aerosurv_fdm import api
from aerosurv_fdm.cli import main

ROOT = Path(__file__).resolve().parents[1]
SUITE = "- mission: paper-cond2\n- mission: quickstart\n"
ARGS = ["--policies", "random,intercept", "--seeds", "1-3", "--episodes", "8000", "--quiet"]
FILES = ("bench.csv", "bench.json", "report.md", "heatmap.png")


def _start(suite: Path, out: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen([sys.executable, "-m", "aerosurv_fdm.cli", "bench", str(suite), *ARGS, "--out", str(out)],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))


def _cells(out: Path) -> dict[Path, int]:
    return {p: p.stat().st_mtime_ns for p in (out / "cells").rglob("*.json")} if (out / "cells").exists() else {}


def _stop_after_first_cell(proc: subprocess.Popen, out: Path, sig: int) -> None:
    deadline = time.monotonic() + 120
    while not _cells(out) and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    proc.send_signal(sig)
    proc.wait(timeout=60)


def _finish(suite: Path, out: Path, capsys: pytest.CaptureFixture, cells_before: dict[Path, int]) -> dict:
    assert main(["bench", str(suite), *ARGS, "--out", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert summary["reused"] == len(cells_before) and summary["computed"] == 12 - len(cells_before)
    after = _cells(out)
    assert all(after[p] == t for p, t in cells_before.items())  # a finished cell is never written again
    return summary


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The files of one uninterrupted bench."""
    folder = tmp_path_factory.mktemp("reference")
    (folder / "suite.yaml").write_text(SUITE, encoding="utf-8")
    assert main(["bench", str(folder / "suite.yaml"), *ARGS, "--out", str(folder / "out")]) == 0
    return {name: (folder / "out" / name).read_bytes() for name in FILES}


def test_kill_9_then_rerun_finishes_with_identical_files_and_recomputes_nothing(tmp_path, reference, capsys):
    suite, out = tmp_path / "suite.yaml", tmp_path / "out"
    suite.write_text(SUITE, encoding="utf-8")
    proc = _start(suite, out)
    _stop_after_first_cell(proc, out, signal.SIGKILL)
    assert proc.returncode == -signal.SIGKILL
    before = _cells(out)
    assert 0 < len(before) < 12 and not (out / "bench.json").exists()
    _finish(suite, out, capsys, before)
    assert {name: (out / name).read_bytes() for name in FILES} == reference


def test_ctrl_c_exits_130_with_the_command_that_resumes(tmp_path, reference, capsys):
    suite, out = tmp_path / "suite.yaml", tmp_path / "out"
    suite.write_text(SUITE, encoding="utf-8")
    proc = _start(suite, out)
    _stop_after_first_cell(proc, out, signal.SIGINT)
    err = proc.stderr.read()
    assert proc.returncode == 130, err
    assert "interrupted, resume with: aerosurv bench" in err and "Traceback" not in err
    _finish(suite, out, capsys, _cells(out))
    assert {name: (out / name).read_bytes() for name in FILES} == reference


def test_two_workers_write_the_files_of_one(tmp_path):
    plan = api.plan_bench("evasion", "random,encircle", seeds="1-2", episodes=500)
    one, two = api.run_bench(plan, tmp_path / "one", 1), api.run_bench(plan, tmp_path / "two", 2)
    assert one.computed == two.computed == 8
    for name in FILES:
        assert (tmp_path / "one" / name).read_bytes() == (tmp_path / "two" / name).read_bytes(), name
