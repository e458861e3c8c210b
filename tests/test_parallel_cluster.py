"""A Ray cluster of two nodes made with `ray start` on this machine (docs/usage.md, 'Running on a cluster'):
an evaluation spread over both nodes gives the per-episode results of the serial run."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from support.raycluster import LocalCluster

pytestmark = pytest.mark.e2e

AEROSURV = str(Path(sys.executable).with_name("aerosurv"))


def test_an_evaluation_over_two_nodes_gives_the_serial_episodes(tmp_path):
    cmd = [AEROSURV, "evaluate", "smoke", "--backend", "jsbsim", "--policy", "random", "--episodes", "6",
           "--seed", "3", "--set", "failures.t_max=2", "--json", "--quiet"]
    serial = subprocess.run([*cmd, "--per-episode", str(tmp_path / "serial.csv")], capture_output=True, text=True,
                            timeout=300)
    assert serial.returncode == 0, serial.stderr
    cluster = LocalCluster(nodes=2, cpus_per_node=1)
    try:
        spread = subprocess.run([*cmd, "--per-episode", str(tmp_path / "cluster.csv"), "--workers", "2",
                                 "--ray-address", "auto"], capture_output=True, text=True, timeout=300,
                                env=cluster.env)
        local = subprocess.run([*cmd, "--episodes", "2", "--workers", "2"], capture_output=True, text=True,
                               timeout=300, env=cluster.env)
    finally:
        cluster.stop()
    assert not cluster.pids(), "processes of the test cluster are still running"
    assert spread.returncode == 0, spread.stderr
    report = json.loads(spread.stdout.strip().splitlines()[-1])
    assert report["ray"]["nodes"] == 2 and report["ray"]["tasks"] == 6
    assert (tmp_path / "cluster.csv").read_text() == (tmp_path / "serial.csv").read_text()
    assert local.returncode == 0, local.stderr  # without --ray-address: its own local instance, not the cluster
    assert json.loads(local.stdout.strip().splitlines()[-1])["ray"]["nodes"] == 1
