"""End to end: a third-party client (pymavlink's mavutil, not this project's parser) sees each flying searcher
in the air, with its home at its own start point and altitude, streamed and on request, from a running `aerosurv fly`.

Why: ground-station SDKs show a vehicle as "in the air" from EXTENDED_SYS_STATE's landed_state only,
and take home from HOME_POSITION.
"""

from __future__ import annotations

import os
import subprocess
import time

import pytest
from support.mavproxy import start_fly as _start_fly
from support.mavproxy import stop as _stop
from support.ports import free_udp_port as _free_udp_port

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.geodesy import LocalFrame
from aerosurv_fdm.world.episodes import searcher_start

os.environ["MAVLINK20"] = "1"
from pymavlink import mavutil  # noqa: E402

pytestmark = pytest.mark.e2e

REQUEST_MESSAGE = mavutil.mavlink.MAV_CMD_REQUEST_MESSAGE
WAIT_S = 90.0  # the first run compiles kernels; then everything arrives within seconds


def _expected_homes(mission) -> dict[int, tuple[int, int, int]]:
    """sysid -> (lat 1e-7 deg, lon 1e-7 deg, alt mm) of each searcher's start, from the world's own start positions."""
    xy, _ = searcher_start(mission)
    lat, lon = LocalFrame(mission.jsbsim.ref_lat_deg, mission.jsbsim.ref_lon_deg).to_geodetic(xy[:, 0], xy[:, 1])
    first = mission.mavlink.first_searcher_sysid
    alt_mm = round(mission.jsbsim.altitude_m * 1000)
    return {first + i: (round(lat[i] * 1e7), round(lon[i] * 1e7), alt_mm) for i in range(len(xy))}


def test_a_pymavlink_client_sees_every_searcher_in_the_air_with_its_own_home(tmp_path):
    mission = mission_mod.load("quickstart")
    homes = _expected_homes(mission)
    port = _free_udp_port()
    gcs = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=255, source_component=190)
    fly = _start_fly(tmp_path / "out", "--backend", "kinematic", "--gcs", f"udpout:127.0.0.1:{port}", "--speed", "60",
                     "--episodes", "50", stderr=subprocess.PIPE)
    landed: dict[int, int] = {}
    home: dict[int, tuple[int, int, int]] = {}
    fixes: dict[int, set[tuple[int, int]]] = {s: set() for s in homes}
    try:
        deadline = time.monotonic() + WAIT_S
        while time.monotonic() < deadline and (
            landed.keys() != homes.keys() or home.keys() != homes.keys() or min(map(len, fixes.values())) < 2
        ):
            m = gcs.recv_match(type=["EXTENDED_SYS_STATE", "HOME_POSITION", "GLOBAL_POSITION_INT"], blocking=True,
                               timeout=1.0)
            src = m.get_srcSystem() if m is not None else None
            if src not in homes:
                continue
            if m.get_type() == "EXTENDED_SYS_STATE":
                landed[src] = m.landed_state
            elif m.get_type() == "HOME_POSITION":
                home[src] = (m.latitude, m.longitude, m.altitude)
            else:
                fixes[src].add((m.lat, m.lon))
        assert landed == dict.fromkeys(homes, mavutil.mavlink.MAV_LANDED_STATE_IN_AIR)
        assert all(len(f) >= 2 for f in fixes.values()), "a searcher did not move: not flying"
        for sysid, (lat, lon, alt) in homes.items():  # 1e-7 deg is 1 cm: the start itself, not the area centre
            got = home[sysid]
            assert abs(got[0] - lat) <= 1 and abs(got[1] - lon) <= 1 and got[2] == alt, (sysid, got, homes[sysid])
        for sysid in homes:  # and on request, as QGC and MAVSDK ask for it
            gcs.mav.command_long_send(sysid, 1, REQUEST_MESSAGE, 0,
                                      mavutil.mavlink.MAVLINK_MSG_ID_HOME_POSITION, 0, 0, 0, 0, 0, 0)
            ack, until = None, time.monotonic() + 10.0
            while ack is None and time.monotonic() < until:
                m = gcs.recv_match(type="COMMAND_ACK", blocking=True, timeout=1.0)
                if m is not None and m.get_srcSystem() == sysid and m.command == REQUEST_MESSAGE:
                    ack = m
            assert ack is not None and ack.result == mavutil.mavlink.MAV_RESULT_ACCEPTED, sysid
        assert fly.poll() is None, fly.stderr.read()
    finally:
        _stop(fly)
        gcs.close()
