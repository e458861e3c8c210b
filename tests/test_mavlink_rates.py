"""Telemetry rates on the GCS link are within 10 % of the configured ones; bytes per second per vehicle."""

from __future__ import annotations

import time
from collections import defaultdict

from test_mavlink_support import make_fleet

from aerosurv_fdm.mavlink import link

WINDOW_S = 3.2


def test_rates_within_ten_percent():
    mission, fleet, _ = make_fleet()
    observer = link.open_link("udpin:127.0.0.1:0")
    fleet.add_link("gcs-udp", link.open_link(f"udpout:127.0.0.1:{observer.local_port}"))
    parser = link.Parser()
    seen: dict[tuple[int, str], list[float]] = defaultdict(list)
    nbytes: dict[int, int] = defaultdict(int)
    start = time.monotonic()
    while time.monotonic() - start < WINDOW_S:
        fleet.idle(0.005)
        for datagram in observer.recv(0.0):
            now = time.monotonic()
            for msg in parser.feed(datagram):
                seen[(msg.get_srcSystem(), msg.get_type())].append(now)
                nbytes[msg.get_srcSystem()] += len(datagram)
    cfg = mission.mavlink
    want = {
        "HEARTBEAT": cfg.status_hz,
        "SYS_STATUS": cfg.status_hz,
        "ADSB_VEHICLE": cfg.status_hz,
        "GPS_RAW_INT": cfg.gps_hz,
        "GLOBAL_POSITION_INT": cfg.position_hz,
        "ATTITUDE": cfg.position_hz,
        "VFR_HUD": cfg.position_hz,
    }
    sysids = [v.sysid for v in fleet.vehicles.values()]
    report = []
    for sysid in sysids:
        for kind, hz in want.items():
            stamps = seen[(sysid, kind)]
            assert len(stamps) >= 3, (sysid, kind)
            rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
            report.append(f"{sysid}:{kind} {rate:.2f}")
            assert abs(rate - hz) <= 0.1 * hz, (sysid, kind, rate)
    per_vehicle = sum(nbytes.values()) / len(sysids) / WINDOW_S
    print(f"rates: {', '.join(report)}; {per_vehicle:.0f} B/s per vehicle")
    assert per_vehicle > 100
    observer.close()
