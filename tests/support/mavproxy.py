"""Driving a headless MAVProxy and an `aerosurv fly` process from a test, every wait bounded."""

from __future__ import annotations

import queue
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

MAVPROXY = shutil.which("mavproxy.py") or str(Path(sys.executable).parent / "mavproxy.py")


def _command() -> list[str]:
    """The MAVProxy command; CI installs it with the dev extra, so its absence is a failure, not a skip."""
    assert Path(MAVPROXY).exists(), "MAVProxy is missing: pip install -e '.[gcs]'"
    return [sys.executable, MAVPROXY]


def start_mavproxy(tmp_path: Path, *args: str) -> subprocess.Popen:
    """MAVProxy with its console on pipes (driven by `Console`), its state files in tmp_path."""
    return subprocess.Popen([*_command(), *args, f"--state-basedir={tmp_path}"], stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, cwd=tmp_path)


def start_fly(out: Path, *args: str, stderr: int = subprocess.DEVNULL) -> subprocess.Popen:
    """`aerosurv fly quickstart --policy random --quiet --out OUT ARGS...` in its own process."""
    return subprocess.Popen([sys.executable, "-m", "aerosurv_fdm.cli", "fly", "quickstart", "--policy", "random",
                             "--quiet", "--out", str(out), *args], stdout=subprocess.DEVNULL, stderr=stderr, text=True,
                            preexec_fn=_ctrl_c_as_usual)


def _ctrl_c_as_usual() -> None:
    """Ctrl-C reaches the child as it does from a terminal: a shell's background job (CI started with `&`)
    would otherwise hand it SIGINT ignored, and a test that interrupts the flight would wait forever."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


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


def quit_mavproxy(mavproxy: subprocess.Popen) -> None:
    """End MAVProxy as a user would (EOF on its console), and stop it if it does not go."""
    if mavproxy.stdin:
        mavproxy.stdin.close()
    try:
        mavproxy.wait(timeout=10)
    except subprocess.TimeoutExpired:
        stop(mavproxy)


def stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=5)
