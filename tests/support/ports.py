"""Loopback ports free right now, for tests that start servers or other processes."""

from __future__ import annotations

import socket


def free_udp_port(count: int = 1) -> int | tuple[int, ...]:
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


def free_tcp_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]
