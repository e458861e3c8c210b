"""End to end: MAVProxy (headless, driven through stdin) against `aerosurv fly` streaming to it.

It must detect the three searchers and the sentinel, see the UFV as ADSB traffic, switch
searcher 2 to GUIDED, get a heading change ACCEPTED, and the aircraft must then turn to it
(checked on MAVProxy's --out, as a second ground station would see it). Every wait is bounded.
"""

from __future__ import annotations

import queue
import re
import shutil
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from aerosurv_fdm.mavlink import link

MAVPROXY = shutil.which("mavproxy.py") or str(Path(sys.executable).parent / "mavproxy.py")
HEADING = 270.0


def _mavproxy() -> list[str]:
    """The MAVProxy command; CI installs it with the test extra, so its absence is a failure, not a skip."""
    assert Path(MAVPROXY).exists(), "MAVProxy is missing: pip install -e '.[gcs]'"
    return [sys.executable, MAVPROXY]


def _start_mavproxy(tmp_path: Path, *args: str) -> subprocess.Popen:
    """MAVProxy with its console on pipes (driven by `Console`), its state files in tmp_path."""
    return subprocess.Popen([*_mavproxy(), *args, f"--state-basedir={tmp_path}"], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=tmp_path)


def _start_fly(out: Path, *args: str, stderr: int = subprocess.DEVNULL) -> subprocess.Popen:
    """`aerosurv fly quickstart --policy random --quiet --out OUT ARGS...` in its own process."""
    return subprocess.Popen([sys.executable, "-m", "aerosurv_fdm.cli", "fly", "quickstart", "--policy", "random",
                             "--quiet", "--out", str(out), *args], stdout=subprocess.DEVNULL, stderr=stderr, text=True)


def _free_udp_port(count: int = 1) -> int | tuple[int, ...]:
    """Ports free right now; held together while choosing, so two calls cannot return the same one."""
    socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(count)]
    try:
        for s in socks:
            s.bind(("127.0.0.1", 0))
        ports = tuple(s.getsockname()[1] for s in socks)
    finally:
        for s in socks:
            s.close()
    return ports[0] if count == 1 else ports


class Console:
    """MAVProxy's stdout as a queue of lines; `expect` waits for a regex, bounded."""

    def __init__(self, proc: subprocess.Popen) -> None:
        self.proc, self.lines, self.seen = proc, queue.Queue(), []
        threading.Thread(target=self._pump, daemon=True).start()

    def _pump(self) -> None:
        for line in self.proc.stdout:
            self.lines.put(line.rstrip())

    def send(self, command: str) -> None:
        self.proc.stdin.write(command + "\n")
        self.proc.stdin.flush()

    def expect(self, pattern: str, timeout: float = 15.0) -> re.Match:
        regex = re.compile(pattern)
        for line in self.seen:
            if m := regex.search(line):
                self.seen.remove(line)
                return m
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                line = self.lines.get(timeout=0.2)
            except queue.Empty:
                continue
            if m := regex.search(line):
                return m
            self.seen.append(line)
        raise AssertionError(f"MAVProxy never printed /{pattern}/ in {timeout} s; got: {self.seen[-15:]}")


def _quit_mavproxy(mavproxy: subprocess.Popen) -> None:
    """End MAVProxy as a user would (EOF on its console), and stop it if it does not go."""
    if mavproxy.stdin:
        mavproxy.stdin.close()
    try:
        mavproxy.wait(timeout=10)
    except subprocess.TimeoutExpired:
        _stop(mavproxy)


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=5)


@pytest.mark.parametrize("backend", ["kinematic", pytest.param("jsbsim", marks=pytest.mark.slow)])
def test_mavproxy_sees_the_fleet_and_turns_a_searcher(tmp_path, backend):
    gcs_port, out_port = _free_udp_port(2)
    observer = link.open_link(f"udpin:127.0.0.1:{out_port}")
    fly = _start_fly(tmp_path / "out", "--backend", backend, "--gcs", f"udpout:127.0.0.1:{gcs_port}", "--speed", "120",
                     "--episodes", "50", "--tlog", str(tmp_path / "fly.tlog"), stderr=subprocess.PIPE)
    mavproxy = _start_mavproxy(tmp_path, f"--master=udpin:127.0.0.1:{gcs_port}",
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
        _quit_mavproxy(mavproxy)
        _stop(fly)
        observer.close()
