"""The MAVLink tests' fleet on an in-memory link and a GCS-side codec."""

from __future__ import annotations

from aerosurv_fdm import mission as mission_mod
from aerosurv_fdm.mavlink import link
from aerosurv_fdm.mavlink.fleet import Fleet
from aerosurv_fdm.mavlink.flight import StepFlight
from aerosurv_fdm.world.episodes import draw_episodes, rng

GCS_SYSID, GCS_COMPID = 255, 190


class Clock:
    """A wall clock the test moves by hand: rates and intervals become counts, not timings."""

    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


def make_fleet(key: bytes | None = None, overrides: tuple[str, ...] = (), clock: Clock | None = None):
    """(mission, fleet, gcs end of a memory link) with the first seeded episode reset."""
    mission = mission_mod.loads("", "<test>", overrides)
    flight = StepFlight(mission)
    fleet = Fleet(mission, flight, key, clock=clock or Clock())
    fleet_end, gcs_end = link.memory_pair()
    fleet.add_link("gcs", fleet_end)
    flight.reset(draw_episodes(rng(1, "episodes"), 1))
    return mission, fleet, gcs_end


def command_long(codec: link.Codec, target: int, command: int, *params: float) -> bytes:
    p = [*params, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0][:7]
    return codec.encode(
        "COMMAND_LONG",
        target_system=target,
        target_component=1,
        command=command,
        confirmation=0,
        param1=p[0],
        param2=p[1],
        param3=p[2],
        param4=p[3],
        param5=p[4],
        param6=p[5],
        param7=p[6],
    )


def command_int(
    codec: link.Codec,
    target: int,
    command: int,
    p1: float = 0.0,
    p2: float = 0.0,
    p3: float = 0.0,
    x: int = 0,
    y: int = 0,
    z: float = 0.0,
) -> bytes:
    return codec.encode(
        "COMMAND_INT",
        target_system=target,
        target_component=1,
        frame=link.FRAME_GLOBAL,
        command=command,
        current=0,
        autocontinue=0,
        param1=p1,
        param2=p2,
        param3=p3,
        param4=0.0,
        x=x,
        y=y,
        z=z,
    )


def set_guided(codec: link.Codec, target: int) -> bytes:
    return command_long(codec, target, link.CMD_DO_SET_MODE, 1.0, 15.0)


def acks(gcs_end: link.Transport, parser: link.Parser | None = None) -> list[tuple[int, int, int]]:
    """(source sysid, command, result) of every COMMAND_ACK waiting for the GCS."""
    parser = parser or link.Parser()
    out = []
    for datagram in gcs_end.recv(0.0):
        for msg in parser.feed(datagram):
            if msg.get_type() == "COMMAND_ACK":
                out.append((msg.get_srcSystem(), msg.command, msg.result))
    return out


def exchange(fleet, gcs_end: link.Transport, *frames: bytes, parser: link.Parser | None = None) -> list:
    """Send frames from the GCS end, let the fleet answer, return every message that came back."""
    for f in frames:
        gcs_end.send(f)
    fleet.service()
    parser = parser or link.Parser()
    return [m for d in gcs_end.recv() for m in parser.feed(d)]


def results(msgs: list) -> list[tuple[int, int]]:
    """(command, result) of every COMMAND_ACK among msgs."""
    return [(m.command, m.result) for m in msgs if m.get_type() == "COMMAND_ACK"]


def texts(msgs: list) -> list[str]:
    """The STATUSTEXT texts among msgs, chunked ones joined (MAVLink 2: same sender and id, chunk_seq order)."""
    out, chunks = [], {}
    for m in msgs:
        if m.get_type() != "STATUSTEXT":
            continue
        if m.id == 0:
            out.append(str(m.text))
        else:
            key = (m.get_srcSystem(), m.id)
            if key not in chunks:
                chunks[key] = []
                out.append(key)
            chunks[key].append(str(m.text))
    return [t if isinstance(t, str) else "".join(chunks[t]) for t in out]


def set_mode(codec: link.Codec, target: int, mode: float) -> bytes:
    return command_long(codec, target, link.CMD_DO_SET_MODE, 1.0, mode)
