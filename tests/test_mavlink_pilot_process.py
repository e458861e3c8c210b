"""`aerosurv pilot` as its own process, signed, over UDP: the same outcomes as direct guidance."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from support.ports import free_udp_port

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm import seeds
from aerosurv_fdm.mavlink.session import FlyOptions, fly
from aerosurv_fdm.mavlink.signing import generate
from aerosurv_fdm.policies.resolve import make_policy

pytestmark = pytest.mark.e2e
EPISODES = 8


def test_external_signed_pilot_matches_direct(tmp_path):
    key = tmp_path / "fleet.key"
    generate(key)
    port = free_udp_port()
    cli = [sys.executable, "-m", "aerosurv_fdm.cli"]
    fleet = subprocess.Popen(
        [
            *cli,
            "fly",
            "quickstart",
            "--policy",
            "intercept",
            "--backend",
            "kinematic",
            "--guidance",
            "mavlink",
            "--pilot-link",
            f"udpin:127.0.0.1:{port}",
            "--signing-key",
            str(key),
            "--episodes",
            str(EPISODES),
            "--json",
            "--quiet",
            "--out",
            str(tmp_path / "out"),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    pilot = subprocess.Popen(
        [
            *cli,
            "pilot",
            "quickstart",
            "--policy",
            "intercept",
            "--link",
            f"udpout:127.0.0.1:{port}",
            "--signing-key",
            str(key),
            "--idle-timeout",
            "20",
            "--json",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        fleet_out, fleet_err = fleet.communicate(timeout=90)
        pilot_out, pilot_err = pilot.communicate(timeout=30)
    finally:
        for proc in (fleet, pilot):
            if proc.poll() is None:
                proc.kill()
                proc.wait(timeout=5)
    assert fleet.returncode == 0, fleet_err
    assert pilot.returncode == 0, pilot_err
    flown = json.loads(fleet_out.strip().splitlines()[-1])
    piloted = json.loads(pilot_out.strip().splitlines()[-1])
    mission = mission_mod.load("quickstart")
    direct = fly(mission, make_policy("intercept", mission), FlyOptions(), EPISODES, seed=seeds.held_out(mission.seed))
    assert flown["outcomes"] == direct["outcomes"] and flown["steps"] == direct["steps"]
    assert flown["counters"].get("missed_decisions", 0) == 0
    assert piloted["decisions"] == sum(direct["steps"])
    assert not any(k.endswith(("unsigned_rejected", "bad_signature")) for k in flown["counters"])
