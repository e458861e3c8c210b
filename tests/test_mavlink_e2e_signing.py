"""End to end with signing: an unkeyed MAVProxy still sees the fleet but is not obeyed; a keyed one is."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest
from support.mavproxy import Console, quit_mavproxy, start_fly, start_mavproxy, stop
from support.ports import free_udp_port

from aerosurv_fdm.mavlink.signing import generate

pytestmark = pytest.mark.e2e


def _run(
    tmp_path: Path, key: Path, passphrase: str | None
) -> tuple[Console, subprocess.Popen, subprocess.Popen]:
    port = free_udp_port()
    fly = start_fly(tmp_path / "out", "--backend", "kinematic", "--gcs", f"udpout:127.0.0.1:{port}", "--speed", "60",
                    "--episodes", "50", "--signing-key", str(key))
    keyed = [f"--cmd=signing key {passphrase}"] if passphrase else []
    mavproxy = start_mavproxy(tmp_path, f"--master=udpin:127.0.0.1:{port}", *keyed)
    return Console(mavproxy), mavproxy, fly


@pytest.mark.parametrize("keyed", [False, True])
def test_only_a_keyed_mavproxy_is_obeyed(tmp_path, keyed):
    key = tmp_path / "fleet.key"
    passphrase = generate(key)
    console, mavproxy, fly = _run(tmp_path, key, passphrase if keyed else None)
    try:
        console.expect(r"Detected vehicle 1:1 on link", timeout=30)
        console.send("mode GUIDED")
        if keyed:
            console.expect(r"DO_SET_MODE: ACCEPTED", timeout=15)
        else:
            with pytest.raises(AssertionError):
                console.expect(r"DO_SET_MODE", timeout=2.5)
            console.send("status HEARTBEAT")
            console.expect(r"custom_mode : 10\b", timeout=5)  # still AUTO
    finally:
        quit_mavproxy(mavproxy)
        stop(fly)
