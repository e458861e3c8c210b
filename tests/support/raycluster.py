"""A Ray cluster of local nodes started with `ray start`, exactly as docs/usage.md's 'Running on a cluster' says.

Why here and not `ray stop`: `ray stop` ends every Ray process of the machine, including other people's;
this stops only the processes of the cluster it started (found by its GCS port, and their children).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from support.ports import free_tcp_port

RAY = Path(sys.executable).with_name("ray")


def _processes() -> dict[int, tuple[int, str]]:
    """pid -> (parent pid, command line) of every process we can see."""
    out = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            continue
        out[int(entry.name)] = (ppid, cmdline)
    return out


def descendants(roots: set[int], table: dict[int, tuple[int, str]] | None = None) -> set[int]:
    """The roots and every process below them."""
    table = _processes() if table is None else table
    found, grew = set(roots), True
    while grew:
        more = {pid for pid, (ppid, _) in table.items() if ppid in found} - found
        found |= more
        grew = bool(more)
    return found


class LocalCluster:
    """`ray start --head` plus `ray start --address` for each further node, all on this machine."""

    def __init__(self, nodes: int = 2, cpus_per_node: int = 1) -> None:
        self.port = free_tcp_port()
        self.address = f"127.0.0.1:{self.port}"
        self.env = {**os.environ, "RAY_USAGE_STATS_ENABLED": "0"}
        head = [str(RAY), "start", "--head", f"--port={self.port}", f"--num-cpus={cpus_per_node}",
                "--include-dashboard=false", "--disable-usage-stats", f"--ray-client-server-port={free_tcp_port()}"]
        self._start(head)
        for _ in range(nodes - 1):
            self._start([str(RAY), "start", f"--address={self.address}", f"--num-cpus={cpus_per_node}",
                         "--disable-usage-stats"])

    def _start(self, cmd: list[str]) -> None:
        proc = subprocess.run(cmd, capture_output=True, text=True, env=self.env, timeout=120)
        if proc.returncode != 0:
            self.stop()
            raise RuntimeError(f"{' '.join(cmd)} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}")

    def pids(self) -> set[int]:
        """Every process of this cluster: those naming its GCS port, and their children (workers, agents)."""
        table = _processes()
        port = str(self.port)
        roots = {pid for pid, (_, cmd) in table.items()
                 if f":{port} " in f"{cmd} " or f"={port} " in f"{cmd} " or f":{port}'" in cmd}
        return descendants(roots, table) - {os.getpid()}

    def stop(self, grace_s: float = 5.0) -> None:
        """SIGTERM to every process of the cluster, SIGKILL to what is left after `grace_s`."""
        pids = self.pids()
        for sig in (signal.SIGTERM, signal.SIGKILL):
            for pid in pids:
                try:
                    os.kill(pid, sig)
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + grace_s
            while time.monotonic() < deadline and (pids := pids & set(_processes())):
                time.sleep(0.2)
            if not pids:
                break
        # what `ray start --head` wrote for `--ray-address auto`, in Ray's temporary folder
        marker = Path(os.environ.get("RAY_TMPDIR", tempfile.gettempdir())) / "ray" / "ray_current_cluster"
        try:
            if marker.read_text().strip().endswith(f":{self.port}"):
                marker.unlink()
        except OSError:
            pass
