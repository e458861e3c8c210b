"""End to end: MAVProxy (headless, driven through stdin) against `aerosurv fly` streaming to it.

It must detect the three searchers and the sentinel, see the UFV as ADSB traffic, switch
searcher 2 to GUIDED, get a heading change ACCEPTED, and the aircraft must then turn to it
(checked on MAVProxy's --out, as a second ground station would see it). Every wait is bounded.
"""

from __future__ import annotations

import subprocess
import time

import pytest
from support.mavproxy import Console, quit_mavproxy, start_fly, start_mavproxy, stop
from support.ports import free_udp_port

from aerosurv_fdm.mavlink import link

pytestmark = pytest.mark.e2e

HEADING = 270.0


@pytest.mark.parametrize("backend", ["kinematic", pytest.param("jsbsim", marks=pytest.mark.slow)])
def test_mavproxy_sees_the_fleet_and_turns_a_searcher(tmp_path, backend):
    gcs_port, out_port = free_udp_port(2)
    observer = link.open_link(f"udpin:127.0.0.1:{out_port}")
    fly = start_fly(tmp_path / "out", "--backend", backend, "--gcs", f"udpout:127.0.0.1:{gcs_port}", "--speed", "120",
                    "--episodes", "50", "--tlog", str(tmp_path / "fly.tlog"), stderr=subprocess.PIPE)
    mavproxy = start_mavproxy(tmp_path, f"--master=udpin:127.0.0.1:{gcs_port}",
                              f"--out=udpout:127.0.0.1:{out_port}")
    try:
        console = Console(mavproxy)
        for sysid in (1, 2, 3, 10):
            console.expect(rf"Detected vehicle {sysid}:1 on link", timeout=30)
        console.send("vehicle 2")
        console.expect(r"Set vehicle 2")
        for _ in range(10):  # ADSB_VEHICLE comes at 1 Hz: the selected vehicle may not have reported yet
            console.send("adsb status")
            if console.expect(r"total threat count: (\d+)").group(1) == "1":
                break
            time.sleep(1.0)
        else:
            raise AssertionError("MAVProxy never counted the UFV as ADS-B traffic")
        console.send("mode GUIDED")
        console.expect(r"DO_SET_MODE: ACCEPTED")
        console.send(f"command_int GLOBAL GUIDED_CHANGE_HEADING 0 0 0 {HEADING:.0f} 5.66 0 0 0 0")
        console.expect(r"GUIDED_CHANGE_HEADING: ACCEPTED")
        parser, deadline, last = link.Parser(), time.monotonic() + 20.0, None
        while time.monotonic() < deadline:
            for datagram in observer.recv(0.2):
                for msg in parser.feed(datagram):
                    if msg.get_type() == "GLOBAL_POSITION_INT" and msg.get_srcSystem() == 2:
                        last = msg.hdg / 100.0
            if last is not None and abs((last - HEADING + 180) % 360 - 180) < 2.0:
                break
        assert last is not None and abs((last - HEADING + 180) % 360 - 180) < 2.0, f"searcher 2 course {last}"
        assert fly.poll() is None, fly.stderr.read()
    finally:
        quit_mavproxy(mavproxy)
        stop(fly)
        observer.close()
