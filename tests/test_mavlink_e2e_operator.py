"""End to end: an operator in MAVProxy (headless) takes searcher 2 over and gives it back, on the JSBSim fleet.

`aerosurv fly` runs the JSBSim world with the in-process pilot at 300x real time and streams to MAVProxy
and to an observer (a second ground station that raises its own ATTITUDE / GLOBAL_POSITION_INT rates
with SET_MESSAGE_INTERVAL). In MAVProxy: `param fetch` lists the table, `param set ROLL_LIMIT_DEG 20`
on searcher 1 takes effect (its JSBSim bank then stays within 21 deg), `wp list` / `fence list` /
`rally list` return the items, `mode RTL` on searcher 2 brings it home (the distance falls in
GLOBAL_POSITION_INT, then it loiters within 2 x WP_LOITER_RAD) while searchers 1 and 3 keep getting the
policy's guidance, and `mode AUTO` hands it back to the policy. MAVProxy never prints "FTP: request
timed out". Times are simulated (time_boot_ms); the wall-clock bounds only stop a hung run.
"""

from __future__ import annotations

import math
import signal
import subprocess
import time
from collections import defaultdict

import pytest
from support.mavproxy import Console, quit_mavproxy, start_fly, start_mavproxy, stop
from support.ports import free_udp_port

from aerosurv_fdm.geodesy import LocalFrame
from aerosurv_fdm.mavlink import link, modes, tlog

pytestmark = pytest.mark.e2e
LONG = ["--set", "ufv.speed_kmh=100", "--set", "detection.radius_km=1", "--set", "failures.t_max=200"]
LOITER_KM = 2.5  # mavlink.loiter_radius_m of the quickstart mission


class Observer:
    """A second ground station: everything the fleet streams to it, by sysid, with simulated time."""

    def __init__(self, port: int) -> None:
        self.link = link.open_link(f"udpin:127.0.0.1:{port}")
        self.parser = link.Parser()
        self.codec = link.Codec(254, 190)
        self.log: dict[tuple[int, str], list] = defaultdict(list)

    def pump(self, seconds: float = 0.1) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            for datagram in self.link.recv(0.02):
                for m in self.parser.feed(datagram):
                    self.log[(m.get_srcSystem(), m.get_type())].append(m)

    def until(self, what: str, done, timeout: float = 60.0) -> None:
        deadline = time.monotonic() + timeout
        while not done():
            assert time.monotonic() < deadline, f"observer: never saw {what}"
            self.pump()

    def raise_rate(self, sysid: int, name: str, hz: float) -> None:
        self.link.send(self.codec.encode(
            "COMMAND_LONG", target_system=sysid, target_component=1, command=link.CMD_SET_MESSAGE_INTERVAL,
            confirmation=0, param1=link.message_id(name), param2=1e6 / hz, param3=0, param4=0, param5=0, param6=0,
            param7=0))


def test_operator_takes_a_searcher_home_and_gives_it_back(tmp_path):
    gcs_port, obs_port = free_udp_port(2)
    observer = Observer(obs_port)
    flight_log = tmp_path / "fly.tlog"
    fly = start_fly(tmp_path / "out", "--backend", "jsbsim", "--guidance", "mavlink",
                    "--gcs", f"udpout:127.0.0.1:{gcs_port}", "--gcs", f"udpout:127.0.0.1:{obs_port}",
                    "--speed", "300", "--episodes", "3",
                    "--tlog", str(flight_log), *LONG, stderr=subprocess.PIPE)
    mavproxy = start_mavproxy(tmp_path, f"--master=udpin:127.0.0.1:{gcs_port}")
    frame = LocalFrame(45.0, 10.0)
    try:
        console = Console(mavproxy)
        for sysid in (1, 2, 3, 10):
            console.expect(rf"Detected vehicle {sysid}:1 on link", timeout=60)
        observer.until("searchers", lambda: all(observer.log[(s, "HEARTBEAT")] for s in (1, 2, 3)))
        observer.raise_rate(1, "ATTITUDE", 20.0)
        observer.raise_rate(2, "GLOBAL_POSITION_INT", 20.0)

        console.send("vehicle 1")
        console.expect(r"Set vehicle 1")
        console.send("param fetch")
        assert console.expect(r"Received (\d+) parameters", timeout=30).group(1) == "8"  # the whole table
        console.send("param show ROLL_LIMIT_DEG")
        console.expect(r"ROLL_LIMIT_DEG\s+30(\.0)?\b")
        console.send("param set ROLL_LIMIT_DEG 20")
        observer.until("ROLL_LIMIT_DEG 20", lambda: any(
            m.param_id == "ROLL_LIMIT_DEG" and m.param_value == 20.0 for m in observer.log[(1, "PARAM_VALUE")]))
        limited_from_ms = observer.log[(1, "ATTITUDE")][-1].time_boot_ms + 15_000  # the bank command slews down
        for what, pattern in (("wp", r"^16 0 "), ("fence", r"^5003 0 "), ("rally", r"^5100 0 ")):
            console.send(f"{what} list")
            console.expect(pattern, timeout=20)

        home_lat, home_lon = _home(observer, 2)
        hx, hy = frame.to_plane(home_lat, home_lon)

        def from_home() -> float:
            m = observer.log[(2, "GLOBAL_POSITION_INT")][-1]
            x, y = frame.to_plane(m.lat / 1e7, m.lon / 1e7)
            return math.hypot(float(x - hx), float(y - hy))

        observer.until("searcher 2 far from home", lambda: from_home() > 30.0)  # not just after a reset
        console.send("vehicle 2")
        console.expect(r"Set vehicle 2")
        console.send("mode RTL")
        console.expect(r"DO_SET_MODE: ACCEPTED")
        console.expect(r"\bRTL>", timeout=10)  # MAVProxy names the mode (its prompt)
        observer.until("RTL", lambda: observer.log[(2, "HEARTBEAT")][-1].custom_mode == modes.RTL)
        rtl_at = len(observer.log[(2, "GLOBAL_POSITION_INT")])

        def distances() -> list[tuple[int, float]]:
            out = []
            for m in observer.log[(2, "GLOBAL_POSITION_INT")][rtl_at:]:
                x, y = frame.to_plane(m.lat / 1e7, m.lon / 1e7)
                out.append((m.time_boot_ms, math.hypot(float(x - hx), float(y - hy))))
            return out

        def loitered() -> bool:  # ten minutes of simulated flight inside 2 x WP_LOITER_RAD
            d = distances()
            inside = [t for t, km in d if km <= 2 * LOITER_KM]
            return bool(inside) and d[-1][0] - inside[0] >= 600_000

        observer.until("searcher 2 home and loitering", loitered, timeout=120)
        d = distances()
        first_inside = next(k for k, (_, km) in enumerate(d) if km <= 2 * LOITER_KM)
        # after turning for home, never further away (reports can repeat a position between 1 s flight samples)
        approach = [km for _, km in d[:first_inside + 1]]
        assert all(b <= a for a, b in zip(approach[5:], approach[6:])) and approach[-1] < approach[5] - 1.0, approach
        assert all(km <= 2 * LOITER_KM for _, km in d[first_inside:])
        rtl_ms = (d[0][0], d[-1][0])

        console.send("mode AUTO")
        console.expect(r"DO_SET_MODE: ACCEPTED")
        console.expect(r"\bAUTO>", timeout=10)
        observer.until("the pilot taking searcher 2 back (GUIDED after AUTO)", lambda: [
            m.custom_mode for m in observer.log[(2, "HEARTBEAT")]][-1:] == [modes.GUIDED], timeout=60)
        back_ms = observer.log[(2, "GLOBAL_POSITION_INT")][-1].time_boot_ms  # the fleet waits at a decision
        observer.until("a decision step flown after it", lambda: observer.log[(2, "GLOBAL_POSITION_INT")][
            -1].time_boot_ms > back_ms + 360_000)  # point for the pilot's course: it was in by then

        def banks() -> list[float]:
            return [abs(math.degrees(m.roll)) for m in observer.log[(1, "ATTITUDE")]
                    if m.time_boot_ms >= limited_from_ms]

        observer.until("searcher 1 turning under the new limit", lambda: max(banks(), default=0.0) >= 15.0)
        assert max(banks()) <= 21.0, max(banks())
        assert fly.poll() is None, fly.stderr.read()
        fly.send_signal(signal.SIGINT)  # the tlog is closed on the way out
        assert fly.wait(timeout=120) == 130
    finally:
        quit_mavproxy(mavproxy)
        stop(fly)
        observer.link.close()
    printed = "\n".join(console.seen)
    assert "FTP: request timed out" not in printed
    # the pilot's guidance: searchers 1 and 3 throughout the hold, searcher 2 again after AUTO
    accepted = _accepted_headings(flight_log)
    held = [t for s, t in accepted if s == 2 and rtl_ms[0] + 360_000 <= t <= rtl_ms[1]]
    assert held == []
    for s in (1, 3):
        assert sum(rtl_ms[0] <= t <= rtl_ms[1] for q, t in accepted if q == s) >= 2
    assert any(t > rtl_ms[1] for s, t in accepted if s == 2)


def _home(observer: Observer, sysid: int) -> tuple[float, float]:
    observer.link.send(observer.codec.encode(
        "COMMAND_LONG", target_system=sysid, target_component=1, command=link.CMD_GET_HOME_POSITION,
        confirmation=0, param1=0, param2=0, param3=0, param4=0, param5=0, param6=0, param7=0))
    observer.until("HOME_POSITION", lambda: observer.log[(sysid, "HOME_POSITION")])
    h = observer.log[(sysid, "HOME_POSITION")][-1]
    return h.latitude / 1e7, h.longitude / 1e7


def _accepted_headings(path) -> list[tuple[int, int]]:
    """(searcher, simulated ms) of every heading change the fleet ACCEPTED from the pilot, from its tlog."""
    now_ms, out = 0, []
    for _, m in tlog.read(path):
        kind = m.get_type()
        if kind == "GLOBAL_POSITION_INT" and m.get_srcSystem() in (1, 2, 3):
            now_ms = max(now_ms, m.time_boot_ms)
        elif (kind == "COMMAND_ACK" and m.command == link.CMD_GUIDED_CHANGE_HEADING and m.target_system == 246
              and m.result == link.RESULT_ACCEPTED):
            out.append((m.get_srcSystem(), now_ms))
    return out
