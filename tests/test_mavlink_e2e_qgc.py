"""End to end: QGroundControl's initial connect, scripted in its order, against a running `aerosurv fly`.

QGC (its InitialConnectStateMachine) asks each vehicle for AUTOPILOT_VERSION, then (QGC 5) for its
standard modes and component metadata, downloads every parameter, then the mission, fence and rally
lists. Every request must be answered (an ACK, the message, or a refusal QGC moves on from), on the
first try, with every PARAM_VALUE index 0..count-1 and every list item. Waits are bounded; a wait that
runs out is a failure.
"""

from __future__ import annotations

import subprocess
import time

import pytest
from support.mavproxy import start_fly, stop
from support.ports import free_udp_port

from aerosurv_fdm.mavlink import link

pytestmark = pytest.mark.e2e
QGC_SYSID, QGC_COMPID = 255, 190
ANSWER_S = 10.0  # a generous bound for one answer; loopback answers take milliseconds
AVAILABLE_MODES, COMPONENT_METADATA = 435, 397  # QGC 5 asks for these; the dialect here has neither


class Qgc:
    """A ground station on udpin, as QGC's UDP autoconnect link on 14550."""

    def __init__(self, port: int) -> None:
        self.link = link.open_link(f"udpin:127.0.0.1:{port}")
        self.parser = link.Parser()
        self.codec = link.Codec(QGC_SYSID, QGC_COMPID)
        self.next_beat = 0.0
        self.backlog: list = []

    def send(self, name: str, **fields: object) -> None:
        self.link.send(self.codec.encode(name, **fields))

    def pump(self) -> None:
        now = time.monotonic()
        if now >= self.next_beat:
            self.next_beat = now + 1.0
            self.send("HEARTBEAT", type=link.TYPE_GCS, autopilot=link.AUTOPILOT_INVALID, base_mode=0, custom_mode=0,
                      system_status=link.STATE_ACTIVE, mavlink_version=3)
        for datagram in self.link.recv(0.05):
            self.backlog += [m for m in self.parser.feed(datagram) if getattr(m, "target_system", QGC_SYSID)
                             in (0, QGC_SYSID)]

    def wait(self, match, what: str) -> object:
        """The first message satisfying `match`, waiting at most ANSWER_S."""
        deadline = time.monotonic() + ANSWER_S
        while time.monotonic() < deadline:
            for k, m in enumerate(self.backlog):
                if match(m):
                    del self.backlog[k]
                    return m
            self.backlog = self.backlog[-2000:]
            self.pump()
        raise AssertionError(f"unanswered: {what}")

    def command(self, sysid: int, command: int, *params: float):
        p = [*params, 0, 0, 0, 0, 0, 0, 0][:7]
        self.send("COMMAND_LONG", target_system=sysid, target_component=1, command=command, confirmation=0,
                  param1=p[0], param2=p[1], param3=p[2], param4=p[3], param5=p[4], param6=p[5], param7=p[6])
        return self.wait(lambda m: m.get_type() == "COMMAND_ACK" and m.get_srcSystem() == sysid
                         and m.command == command, f"{link.command_name(command)} to {sysid}")

    def connect(self, sysid: int) -> dict:
        """QGC's initial connect with one vehicle; what it got."""
        from_it = lambda kind: lambda m: m.get_type() == kind and m.get_srcSystem() == sysid  # noqa: E731
        got: dict = {}
        ack = self.command(sysid, link.CMD_REQUEST_MESSAGE, link.MSG_ID_AUTOPILOT_VERSION)
        assert ack.result == link.RESULT_ACCEPTED
        got["version"] = self.wait(from_it("AUTOPILOT_VERSION"), "AUTOPILOT_VERSION")
        for msgid in (AVAILABLE_MODES, COMPONENT_METADATA):  # refused at once: QGC uses its built-in knowledge
            assert self.command(sysid, link.CMD_REQUEST_MESSAGE, msgid).result != link.RESULT_ACCEPTED
        self.send("PARAM_REQUEST_LIST", target_system=sysid, target_component=1)
        first = self.wait(from_it("PARAM_VALUE"), "PARAM_VALUE")
        params = {first.param_index: first}
        while len(params) < first.param_count:
            m = self.wait(from_it("PARAM_VALUE"), f"PARAM_VALUE {len(params)} of {first.param_count}")
            params[m.param_index] = m
        got["params"] = params
        for mission_type in (link.MISSION_TYPE_MISSION, link.MISSION_TYPE_FENCE, link.MISSION_TYPE_RALLY):
            self.send("MISSION_REQUEST_LIST", target_system=sysid, target_component=1, mission_type=mission_type)
            count = self.wait(lambda m, t=mission_type: from_it("MISSION_COUNT")(m) and m.mission_type == t,
                              f"MISSION_COUNT {mission_type}")
            items = []
            for seq in range(count.count):
                self.send("MISSION_REQUEST_INT", target_system=sysid, target_component=1, seq=seq,
                          mission_type=mission_type)
                items.append(self.wait(lambda m, s=seq, t=mission_type: from_it("MISSION_ITEM_INT")(m) and m.seq == s
                                       and m.mission_type == t, f"item {seq} of type {mission_type}"))
            self.send("MISSION_ACK", target_system=sysid, target_component=1, type=link.MISSION_ACCEPTED,
                      mission_type=mission_type)
            got[mission_type] = items
        return got


def test_qgc_initial_connect_completes_with_every_answer(tmp_path):
    port = free_udp_port()
    qgc = Qgc(port)
    fly = start_fly(tmp_path / "out", "--backend", "kinematic", "--gcs", f"udpout:127.0.0.1:{port}", "--speed", "60",
                    "--episodes", "50", stderr=subprocess.PIPE)
    try:
        vehicles = set()
        deadline = time.monotonic() + 60.0  # the first run compiles kernels
        while vehicles != {1, 2, 3, 10} and time.monotonic() < deadline:
            qgc.pump()
            vehicles |= {m.get_srcSystem() for m in qgc.backlog if m.get_type() == "HEARTBEAT"}
        assert vehicles == {1, 2, 3, 10}, f"heard only {vehicles}"
        for sysid in (1, 2, 3, 10):  # QGC creates a vehicle for every autopilot heartbeat and connects to each
            got = qgc.connect(sysid)
            assert got["version"].capabilities & link.CAPABILITIES == link.CAPABILITIES
            names = {m.param_id for m in got["params"].values()}
            assert {"SYSID_THISMAV", "FENCE_RADIUS"} <= names
            assert ("ROLL_LIMIT_DEG" in names) == (sysid != 10)
            assert [len(got[t]) for t in (0, 1, 2)] == [1, 1, 1]
            assert got[1][0].command == link.CMD_NAV_FENCE_CIRCLE_INCLUSION
        assert fly.poll() is None, fly.stderr.read()
    finally:
        stop(fly)
        qgc.link.close()
