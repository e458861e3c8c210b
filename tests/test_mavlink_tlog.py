"""tlog round trip: what `fly --tlog` writes, mavlogdump.py reads back frame for frame; replay draws it."""

from __future__ import annotations

import csv
import io
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.mavlink import tlog
from aerosurv_fdm.mavlink.session import FlyOptions, fly
from aerosurv_fdm.policies.resolve import make_policy

MAVLOGDUMP = shutil.which("mavlogdump.py") or str(Path(sys.executable).parent / "mavlogdump.py")


@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    path = tmp_path_factory.mktemp("tlog") / "flight.tlog"
    mission = mission_mod.loads("", "<test>")
    summary = fly(
        mission, make_policy("intercept", mission), FlyOptions(guidance="mavlink", tlog=path), 2, seed=1
    )
    return path, summary


def test_mavlogdump_reads_every_position_we_wrote(flown):
    path, summary = flown
    ours = [(t, m) for t, m in tlog.read(path)]
    assert len(ours) == summary["tlog_frames"]
    positions = [
        (m.get_srcSystem(), m.lat, m.lon, m.hdg) for _, m in ours if m.get_type() == "GLOBAL_POSITION_INT"
    ]
    out = subprocess.run(
        [sys.executable, MAVLOGDUMP, "--types", "GLOBAL_POSITION_INT", "--format", "csv", str(path)],
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    ).stdout
    rows = list(csv.DictReader(io.StringIO(out)))
    assert len(rows) == len(positions) > 0
    assert [
        (
            int(r["GLOBAL_POSITION_INT.lat"]),
            int(r["GLOBAL_POSITION_INT.lon"]),
            int(r["GLOBAL_POSITION_INT.hdg"]),
        )
        for r in rows
    ] == [p[1:] for p in positions]
    assert abs(float(rows[0]["timestamp"]) - ours[0][0]) < 1e-3


def test_tlog_holds_both_directions(flown):
    path, _ = flown
    out = subprocess.run(
        [sys.executable, MAVLOGDUMP, "--show-source", "--types", "COMMAND_INT,COMMAND_ACK", str(path)],
        capture_output=True,
        text=True,
        timeout=60,
        check=True,
    ).stdout
    assert "COMMAND_INT" in out and "COMMAND_ACK" in out
    assert "srcSystem=246" in out  # the pilot's commands, as received
    acks = [line for line in out.splitlines() if "COMMAND_ACK" in line]
    assert acks and all("target_system : 246" in line for line in acks)  # the vehicles' answers, as sent


def test_replay_plots_the_flight(flown, tmp_path):
    path, _ = flown
    png = tmp_path / "flight.png"
    from aerosurv_fdm.cli import main

    assert main(["replay", str(path), "--out", str(png)]) == 0
    assert png.stat().st_size > 10_000


def test_writer_reader_round_trip(tmp_path):
    from aerosurv_fdm.mavlink import link

    codec = link.Codec(7, 1)
    frames = [
        codec.encode(
            "HEARTBEAT", type=1, autopilot=3, base_mode=0, custom_mode=i, system_status=4, mavlink_version=3
        )
        for i in range(5)
    ]
    w = tlog.TlogWriter(tmp_path / "x.tlog")
    for i, f in enumerate(frames):
        w.write(f, t_s=1000.0 + i)
    w.close()
    back = list(tlog.read(tmp_path / "x.tlog"))
    assert [t for t, _ in back] == [1000.0 + i for i in range(5)]
    assert [m.custom_mode for _, m in back] == list(range(5))


@pytest.mark.e2e
def test_mavproxy_watches_a_replayed_tlog(flown, tmp_path):
    from support.mavproxy import Console, quit_mavproxy, start_mavproxy
    from support.ports import free_udp_port

    path, _ = flown
    port = free_udp_port()
    mavproxy = start_mavproxy(tmp_path, f"--master=udpin:127.0.0.1:{port}")
    try:
        console = Console(mavproxy)
        console.expect(r"Waiting for heartbeat", timeout=30)
        replay = [
            sys.executable,
            "-m",
            "aerosurv_fdm.cli",
            "replay",
            str(path),
            "--to",
            f"udpout:127.0.0.1:{port}",
            "--speed",
            "1",
        ]
        assert "sent" in subprocess.run(replay, capture_output=True, text=True, timeout=60, check=True).stdout
        for sysid in (1, 2, 3, 10):
            console.expect(rf"Detected vehicle {sysid}:1", timeout=15)
    finally:
        quit_mavproxy(mavproxy)
