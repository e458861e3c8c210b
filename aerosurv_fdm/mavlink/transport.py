"""Datagram links: UDP sockets on loopback (`udpin:`/`udpout:` strings, as MAVProxy writes them), in-process
pipes, and a loss injector around either (`--link-loss`).

Why datagrams: a MAVLink peer frames its own messages, so a link moves whole datagrams and knows
nothing of MAVLink; the parser (parser.py) reads each datagram on its own.
"""

from __future__ import annotations

import errno
import ipaddress
import select
import socket
import time
from collections import deque
from typing import Any, Protocol

import numpy as np

from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.world.episodes import rng

LINK_BRANCH = 0x11  # the link's draws within the "comms" stream (the kernel's command loss uses counter draws)


class LinkError(AerosurvError):
    """A connection string or link that cannot be used, with what to change (a user error: rc 2)."""


class Transport(Protocol):
    """A datagram link: whole frames in, whole frames out."""

    bytes_sent: int

    def send(self, data: bytes) -> None: ...

    def recv(self, timeout: float = 0.0) -> list[bytes]: ...

    def recv_from(self, timeout: float = 0.0) -> list[tuple[bytes, Any]]:
        """Every (datagram, sender address or None) waiting."""
        ...

    def close(self) -> None: ...


def _parse_url(url: str) -> tuple[str, str, int]:
    kind, _, rest = url.partition(":")
    host, _, port = rest.rpartition(":")
    if kind not in ("udpin", "udpout") or not host or not port.isdigit():
        raise LinkError(f"{url!r}: expected udpin:127.0.0.1:PORT or udpout:127.0.0.1:PORT")
    if host == "localhost":
        host = "127.0.0.1"
    try:
        loopback = ipaddress.ip_address(host).is_loopback
    except ValueError:
        loopback = False
    if not loopback:
        raise LinkError(f"{url!r}: only loopback addresses (127.0.0.1) are allowed")
    port_no = int(port)
    if not 0 <= port_no <= 65535:
        raise LinkError(f"{url!r}: port out of range")
    return kind, host, port_no


class UdpLink:
    """`udpin:HOST:PORT` binds and answers every peer it has heard; `udpout:HOST:PORT` sends there.

    Send errors (nobody listening yet) are counted, not raised: a GCS may come and go.
    """

    MAX_PEERS = 8

    def __init__(self, url: str) -> None:
        self.url = url
        kind, host, port = _parse_url(url)
        self._sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        self._sock.setblocking(False)
        self._peers: deque[tuple[str, int]] = deque(maxlen=self.MAX_PEERS)
        self.send_errors = 0
        self.bytes_sent = 0
        if kind == "udpin":
            try:  # no SO_REUSEADDR: on Linux it would let two processes share a UDP port silently
                self._sock.bind((host, port))
            except OSError as exc:
                self._sock.close()
                why = f"port {port} is in use (another fleet or ground station?)" if exc.errno == errno.EADDRINUSE \
                    else f"cannot bind: {exc.strerror}"
                raise LinkError(f"{url}: {why}") from None
        else:
            self._sock.bind(("127.0.0.1", 0))
            self._peers.append((host, port))
        self.fixed = kind == "udpout"

    @property
    def local_port(self) -> int:
        return self._sock.getsockname()[1]

    def send(self, data: bytes) -> None:
        for peer in self._peers:
            try:
                self._sock.sendto(data, peer)
                self.bytes_sent += len(data)
            except OSError:
                self.send_errors += 1

    def recv_from(self, timeout: float = 0.0) -> list[tuple[bytes, tuple[str, int]]]:
        """Every (datagram, sender) waiting, after waiting at most `timeout` s for the first."""
        if timeout > 0:
            ready, _, _ = select.select([self._sock], [], [], timeout)
            if not ready:
                return []
        out = []
        for _ in range(4096):
            try:
                out.append(self._sock.recvfrom(65535))
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                self.send_errors += 1  # ICMP port unreachable from an earlier send
        return out

    def add_peer(self, peer: tuple[str, int]) -> None:
        """Answer this sender from now on (udpin); a receiver calls it only for senders of valid frames."""
        if not self.fixed and peer not in self._peers:
            self._peers.append(peer)

    def recv(self, timeout: float = 0.0) -> list[bytes]:
        """Every datagram waiting; every sender becomes a peer (clients that trust their link)."""
        out = []
        for data, peer in self.recv_from(timeout):
            self.add_peer(peer)
            out.append(data)
        return out

    def fileno(self) -> int:
        return self._sock.fileno()

    def close(self) -> None:
        self._sock.close()


class MemoryLink:
    """One end of an in-process datagram pipe (see `memory_pair`); never blocks."""

    def __init__(self, inbox: deque[bytes], outbox: deque[bytes]) -> None:
        self._inbox, self._outbox = inbox, outbox
        self.bytes_sent = 0

    def send(self, data: bytes) -> None:
        self._outbox.append(data)
        self.bytes_sent += len(data)

    def waiting(self) -> bool:
        return bool(self._inbox)

    def recv(self, timeout: float = 0.0) -> list[bytes]:
        out = list(self._inbox)
        self._inbox.clear()
        return out

    def recv_from(self, timeout: float = 0.0) -> list[tuple[bytes, None]]:
        """As `UdpLink.recv_from`; an in-process peer has no address."""
        out = [(d, None) for d in self._inbox]
        self._inbox.clear()
        return out

    def close(self) -> None:
        self._inbox.clear()


def wait_any(transports: list[Transport], timeout: float) -> None:
    """Wait at most `timeout` s for a datagram on any of `transports` (in-process ones never block)."""
    bases = [t.inner if isinstance(t, LossyTransport) else t for t in transports]
    if any(isinstance(b, MemoryLink) and b.waiting() for b in bases):
        return
    fds = [b for b in bases if isinstance(b, UdpLink)]
    if fds:
        select.select(fds, [], [], timeout)
    else:
        time.sleep(timeout)


def memory_pair() -> tuple[MemoryLink, MemoryLink]:
    """Two connected in-process links (fleet side, pilot side)."""
    a_to_b: deque[bytes] = deque()
    b_to_a: deque[bytes] = deque()
    return MemoryLink(b_to_a, a_to_b), MemoryLink(a_to_b, b_to_a)


def open_link(url: str) -> UdpLink:
    """A UDP link from a connection string (loopback only)."""
    return UdpLink(url)


class LossyTransport:
    """A link that drops each datagram, both ways, with probability `loss` (a radio's lost packets).

    Why a wrapper: the fleet, the pilot and a ground station keep their own links and learn of the
    loss only as MAVLink does, from missing ACKs and telemetry. Each direction draws from its own
    seeded generator, so a run's draws repeat (which datagrams they hit depends on wall-clock timing);
    `end` tells apart the draws of the fleet's end (0) and the pilot's (1) of one seed.
    """

    def __init__(self, inner: Transport, loss: float, seed: int, end: int = 0) -> None:
        if not 0.0 <= loss < 1.0:
            raise LinkError(f"link loss {loss:g}: must be in [0, 1)")
        self.inner, self.loss = inner, loss
        self._send_draws, self._recv_draws = (rng(seed, "comms", (LINK_BRANCH, end, way)) for way in (0, 1))
        self.dropped = {"sent": 0, "received": 0}
        self.passed = {"sent": 0, "received": 0}

    @property
    def bytes_sent(self) -> int:
        return self.inner.bytes_sent

    def _keep(self, way: str, draws: np.random.Generator) -> bool:
        kept = draws.random() >= self.loss
        (self.passed if kept else self.dropped)[way] += 1
        return kept

    def send(self, data: bytes) -> None:
        if self._keep("sent", self._send_draws):
            self.inner.send(data)

    def recv_from(self, timeout: float = 0.0) -> list[tuple[bytes, Any]]:
        return [(d, peer) for d, peer in self.inner.recv_from(timeout) if self._keep("received", self._recv_draws)]

    def recv(self, timeout: float = 0.0) -> list[bytes]:
        """As the inner link's `recv` (every sender of a kept datagram becomes a peer)."""
        out = []
        for data, peer in self.recv_from(timeout):
            if peer is not None:
                self.add_peer(peer)
            out.append(data)
        return out

    def add_peer(self, peer: Any) -> None:
        if isinstance(self.inner, UdpLink):
            self.inner.add_peer(peer)

    def close(self) -> None:
        self.inner.close()
