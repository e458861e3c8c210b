"""Link mistakes and missing peers on the command line: a one-line error and exit code 2, never a traceback."""

from __future__ import annotations

import socket

import pytest

from aerosurv_fdm.cli import main

FLY = ["fly", "quickstart", "--policy", "random", "--backend", "kinematic", "--episodes", "1", "--quiet"]


def _error_line(capsys, argv: list[str]) -> str:
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert "Traceback" not in "\n".join(err)
    assert err[-1].startswith(f"aerosurv {argv[0]}: error: ")
    return err[-1]


def test_a_udp_port_in_use_is_a_one_line_error(capsys):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as busy:
        busy.bind(("127.0.0.1", 0))
        port = busy.getsockname()[1]
        line = _error_line(capsys, [*FLY, "--guidance", "mavlink", "--pilot-link", f"udpin:127.0.0.1:{port}"])
        assert f"port {port} is in use" in line
        line = _error_line(capsys, ["pilot", "quickstart", "--policy", "random", "--link", f"udpin:127.0.0.1:{port}"])
        assert f"port {port} is in use" in line


@pytest.mark.parametrize("url, says", [("tcp:127.0.0.1:5760", "expected udpin"),
                                       ("udpout:10.1.2.3:14550", "loopback"),
                                       ("udpout:127.0.0.1:99999", "port out of range")])
def test_a_url_we_cannot_use_is_a_one_line_error(capsys, url, says):
    assert says in _error_line(capsys, [*FLY, "--gcs", url])
    assert says in _error_line(capsys, ["pilot", "quickstart", "--policy", "random", "--link", url])


def test_a_fleet_without_its_pilot_says_it_waits_then_gives_up(capsys):
    argv = [*FLY, "--guidance", "mavlink", "--pilot-link", "udpin:127.0.0.1:0",
            "--set", "mavlink.connect_timeout_s=0.5"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[0].startswith("aerosurv fly: waiting for the pilot on udpin:127.0.0.1:0 (aerosurv pilot")
    assert err[-1] == "aerosurv fly: error: no pilot (sysid 246) heard on pilot in 0.5 s" and len(err) == 2


def test_a_pilot_without_its_fleet_says_it_waits_then_gives_up(capsys):
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as nobody:
        nobody.bind(("127.0.0.1", 0))
        port = nobody.getsockname()[1]
    argv = ["pilot", "quickstart", "--policy", "random", "--link", f"udpout:127.0.0.1:{port}", "--idle-timeout", "0.5"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[0] == f"aerosurv pilot: waiting for the fleet at udpout:127.0.0.1:{port}"
    assert err[-1] == (f"aerosurv pilot: error: the fleet at udpout:127.0.0.1:{port} never answered: "
                       "nothing received for 0.5 s") and len(err) == 2
