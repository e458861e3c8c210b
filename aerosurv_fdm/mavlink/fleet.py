"""The fleet: every searcher and the sentinel as MAVLink vehicles over one flight, on one or more links.

Why: this is the simulator side of a real deployment. It streams telemetry at each link's rates
(wall clock, so a ground station sees the rates it expects whatever the speed), answers and
routes messages to the addressed vehicle, turns what they accept into flight (a course, an orbit
for RTL / LOITER / CIRCLE / a go-to point, a bank limit), and holds each decision point until
the pilot's commands for every searcher it flies have arrived (lock-step), so no decision is lost
at any speed. A searcher an operator holds is flown by its guidance and never waited for; it
stays a teammate at its real position in everyone's picture.

Decision points: at each one the searchers send GLOBAL_POSITION_INT stamped with the decision
time (time_boot_ms = k * dt exactly), then the sentinel sends ADSB_VEHICLE, all in one datagram;
telemetry inside a leg is stamped strictly before the next decision time, and an episode's end
is announced by STATUSTEXT from every vehicle instead (protocol.py), so a pilot can recognise a decision from
the traffic alone. Over a lossy link a pilot's resend may come after the fleet flew on: a heading command
tagged with another decision point is ACKed, not flown (lockstep.py).
"""

from __future__ import annotations

import logging
import math
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.mavlink import lockstep, modes, params, protocol, telemetry
from aerosurv_fdm.mavlink.codec import Codec
from aerosurv_fdm.mavlink.constants import Message
from aerosurv_fdm.mavlink.flight import Flight
from aerosurv_fdm.mavlink.mission_items import MissionLists
from aerosurv_fdm.mavlink.parser import Parser, count, frame_bytes
from aerosurv_fdm.mavlink.steering import Steering
from aerosurv_fdm.mavlink.streams import Streams, default_rates
from aerosurv_fdm.mavlink.telemetry import AircraftState, TargetReport
from aerosurv_fdm.mavlink.tlog import TlogWriter
from aerosurv_fdm.mavlink.transport import Transport, wait_any
from aerosurv_fdm.mavlink.vehicle import VehicleEndpoint
from aerosurv_fdm.world.base import Episodes, Outcome
from aerosurv_fdm.world.chance import wind_velocity_ms

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission

log = logging.getLogger("aerosurv.mavlink")

SENTINEL_ORBIT_KM = 5.0
SENTINEL_SPEED_MS = 60.0
BURST_REPEAT_S = 0.5
FINISH_REPEATS = 9  # more copies of the run's end to the pilot: 0.3 ** 12 = 5e-7 all lost at 30 % loss
RUNNING = int(Outcome.RUNNING)


@dataclass
class Port:
    """One link of the fleet: its own parser (signing streams, error counters) and telemetry schedule."""

    name: str
    transport: Transport
    parser: Parser
    streams: Streams
    heard: set[tuple[int, int]] = field(default_factory=set)


class Fleet:
    """Searchers 0..n-1 and the sentinel over a `Flight`; `fly_episode` runs one episode."""

    def __init__(
        self,
        mission: Mission,
        flight: Flight,
        key: bytes | None = None,
        tlog: TlogWriter | None = None,
        speed: float | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        cfg = mission.mavlink
        self.cfg, self.flight, self.n, self.weather = cfg, flight, mission.searchers.count, mission.weather
        self.key, self.tlog, self.speed, self.clock = key, tlog, speed, clock
        frame = flight.frame
        centre = (frame.ref_lat_deg, frame.ref_lon_deg)
        lat, lon = frame.to_geodetic(flight.home_xy[:, 0], flight.home_xy[:, 1])
        area_m = mission.area.radius_km * 1000.0

        def endpoint(sysid: int, link_id: int, home: tuple[float, float], table: params.Table, alt_m: float,
                     guidable: bool) -> VehicleEndpoint:
            """A vehicle whose home is where it starts: its own position, at the altitude it flies."""
            return VehicleEndpoint(Codec(sysid, 1, key, link_id=link_id), guidable,
                                   AircraftState(*home, alt_m, 0.0, 0.0), table,
                                   MissionLists(home, centre, area_m, alt_m), cfg.pilot_sysid)

        self.searchers = [
            endpoint(s, i, (float(lat[i]), float(lon[i])), params.searcher_table(mission, s), mission.jsbsim.altitude_m,
                     True)
            for i, s in enumerate(range(cfg.first_searcher_sysid, cfg.first_searcher_sysid + self.n))
        ]
        self.sentinel = endpoint(cfg.sentinel_sysid, self.n, centre, params.sentinel_table(mission, cfg.sentinel_sysid),
                                 cfg.sentinel_alt_m, False)
        self.vehicles = {v.sysid: v for v in [*self.searchers, self.sentinel]}
        self._index = {v.sysid: i for i, v in enumerate(self.searchers)}
        self.steering = Steering(flight, self.searchers)
        self.ports: list[Port] = []
        self.peers: list[Callable[[], None]] = []  # in-process clients polled while the fleet waits
        self.stats: Counter[str] = Counter()
        self.sim_s = 0.0
        self._wrap_ms = telemetry.boot_wrap_ms(flight.dt_s)
        self._expected: tuple[Port, int, str] | None = None
        self._wind = np.zeros(2)  # the episode's steady air velocity (east, north) m/s, reported as WIND
        self._open_tag: float | None = None  # the decision point whose commands are awaited (lockstep.py)
        self._last_end: list[bytes] = []  # the last episode's end, repeated with the next one's first bursts
        self.on_decision: Callable[[Flight], None] | None = None  # at every decision point, and at the end

    def add_link(self, name: str, transport: Transport) -> Port:
        rates = default_rates(self.cfg)
        reporters = set(self.vehicles) if self.cfg.adsb_from == "all" else {self.sentinel.sysid}
        only = {"ADSB_VEHICLE": reporters, "WIND": set(self._index)}  # the searchers feel the wind
        defaults = {s: {k: hz for k, hz in rates.items() if s in only.get(k, (s,))} for s in self.vehicles}
        port = Port(name, transport, Parser(self.key), Streams(defaults, self.clock()))
        self.ports.append(port)
        return port

    # --- output ---------------------------------------------------------------------------------

    def _send(self, frames: list[bytes], ports: list[Port] | None = None) -> None:
        """Frames as one datagram to each port (all by default); every frame into the tlog once."""
        if not frames:
            return
        if self.tlog is not None:
            for frame in frames:
                self.tlog.write(frame)
        datagram = b"".join(frames)
        for port in self.ports if ports is None else ports:
            port.transport.send(datagram)

    def _state(self, sysid: int) -> AircraftState:
        v = self.vehicles[sysid]
        if v is not self.sentinel:
            return self.flight.searcher(self._index[sysid])
        angle = self.sim_s * SENTINEL_SPEED_MS / (SENTINEL_ORBIT_KM * 1000.0)
        lat, lon = self.flight.frame.to_geodetic(
            np.array(SENTINEL_ORBIT_KM * math.cos(angle)), np.array(SENTINEL_ORBIT_KM * math.sin(angle))
        )
        heading = angle + math.pi / 2.0
        course = float(self.flight.frame.true_course_deg(heading, lat, lon))
        return AircraftState(float(lat), float(lon), self.cfg.sentinel_alt_m, course, SENTINEL_SPEED_MS)

    def _target(self) -> TargetReport:
        lat, lon, course, speed = self.flight.ufv()
        return TargetReport(lat, lon, self.cfg.ufv_alt_m, course, speed, self.cfg.ufv_icao)

    def _streamed(self, sysid: int, name: str, made: dict[tuple[int, str], bytes]) -> bytes:
        """One streamed message of one vehicle, built once per telemetry round (`made`)."""
        key = (sysid, name)
        if key in made:
            return made[key]
        v, time_ms = self.vehicles[sysid], int(self.sim_s * 1000.0) % self._wrap_ms
        if name == "HEARTBEAT":
            frame = telemetry.heartbeat(v.codec, v.mode)
        elif name == "SYS_STATUS":
            frame = telemetry.sys_status(v.codec)
        elif name == "EXTENDED_SYS_STATE":
            frame = telemetry.extended_sys_state(v.codec)
        elif name == "HOME_POSITION":
            frame = v.home_position()
        elif name == "ADSB_VEHICLE":
            if "target" not in made:
                made["target"] = self._target()
            frame = telemetry.adsb(v.codec, made["target"])
        elif name == "WIND":
            frame = telemetry.wind(v.codec, float(self._wind[0]), float(self._wind[1]))
        else:
            state_key = (sysid, "state")
            if state_key not in made:
                made[state_key] = self._state(sysid)
            st = made[state_key]
            if name == "GPS_RAW_INT":
                frame = telemetry.gps_raw(v.codec, st, time_ms)
            elif name == "GLOBAL_POSITION_INT":
                v.boot_ms = time_ms
                frame = telemetry.global_position(v.codec, st, time_ms, v.home.alt_m)
            elif name == "ATTITUDE":
                frame = telemetry.attitude(v.codec, st, time_ms)
            else:
                frame = telemetry.vfr_hud(v.codec, st)
        made[key] = frame
        return frame

    def telemetry(self, now: float) -> None:
        """Whatever is due on each link's schedule."""
        made: dict = {}
        for port in self.ports:
            due = port.streams.due(now)
            if due:
                frames = [self._streamed(sysid, name, made) for sysid, name in due]
                if port.name == "pilot" and self._starting():  # positions stamped at the first decision time
                    frames = [*self._last_end, *frames]
                port.transport.send(b"".join(frames))
        if self.tlog is not None:
            for frame in made.values():
                if isinstance(frame, bytes):
                    self.tlog.write(frame)

    def decision_burst(self) -> None:
        """Exact positions of the searchers at the decision time, then the sentinel's UFV report.

        Only what a pilot needs; everything else keeps its wall-clock rates. Nobody listening, nothing built.
        """
        if not self.ports and self.tlog is None:
            return
        time_ms = round(self.sim_s * 1000.0) % self._wrap_ms
        frames = [
            telemetry.global_position(v.codec, st, time_ms, v.home.alt_m)
            for v, st in zip(self.searchers, self.flight.searchers())
        ]
        frames.append(telemetry.adsb(self.sentinel.codec, self._target()))
        for v in self.searchers:
            v.boot_ms = time_ms
        if self._starting():
            self._send(frames, [p for p in self.ports if p.name != "pilot"])
            self._to_pilot([*self._last_end, *frames])
        else:
            self._send(frames)

    def _starting(self) -> bool:
        """True before the first leg of every episode but the first: what the pilot gets then starts with the
        last episode's end, so that a pilot that lost it learns it before deciding (with the right counters)."""
        return bool(self._last_end) and self.flight.truth.t[0] == 0

    def _to_pilot(self, frames: list[bytes]) -> None:
        """A datagram for the pilot's link only, not logged: a repeat of what the tlog has."""
        for port in self.ports:
            if port.name == "pilot":
                port.transport.send(b"".join(frames))

    def announce(self, text: str, everyone: bool = True) -> None:
        """A STATUSTEXT from every vehicle (a ground station shows the selected vehicle's), or the sentinel's."""
        if not self.ports and self.tlog is None:
            return
        senders = self.vehicles.values() if everyone else [self.sentinel]
        self._send([frame for v in senders for frame in telemetry.statustext(v.codec, text)])

    # --- input ----------------------------------------------------------------------------------

    def service(self, timeout: float = 0.0) -> None:
        """Receive and answer everything waiting on every link (waiting at most `timeout` s)."""
        if timeout > 0:
            wait_any([p.transport for p in self.ports], timeout)
        for port in self.ports:
            for datagram, peer in port.transport.recv_from(0.0):
                messages = port.parser.feed(datagram)
                if messages and peer is not None:
                    port.transport.add_peer(peer)  # only a sender of valid frames gets telemetry
                replies: list[bytes] = []
                news: list[bytes] = []
                for msg in messages:
                    if self.tlog is not None:
                        self.tlog.write(frame_bytes(msg))
                    try:
                        self._dispatch(port, msg, replies, news)
                    except Exception:  # noqa: BLE001 - one bad message must never stop the fleet
                        count(self.stats, "handler_exception")
                        log.exception(
                            "fleet: message %s from %s crashed its handler", msg.get_type(), port.name
                        )
                self._send(replies, [port])  # the answers to one datagram in one datagram
                self._send(news)

    def _dispatch(self, port: Port, msg: Message, replies: list[bytes], news: list[bytes]) -> None:
        """Route one message to its vehicle: its answers into `replies` (this link), news for every link."""
        target = getattr(msg, "target_system", None)
        if target is None and msg.get_type() == "HEARTBEAT":
            port.heard.add((msg.get_srcSystem(), msg.get_srcComponent()))
            return
        vehicle = self.vehicles.get(target)
        if vehicle is None or not vehicle.for_me(msg):
            count(self.stats, "not_for_me", f"{msg.get_type()} to {target} on {port.name}")
            return
        if lockstep.is_stale(msg, self.cfg.pilot_sysid, self._open_tag):
            self.stats["stale_commands"] += 1
            replies.append(lockstep.ack(vehicle.codec, msg))
            return
        reply = vehicle.handle(msg, self.clock(), port.streams)
        replies += reply.frames
        if reply.broadcast:
            news += reply.broadcast
        if reply.wanted:
            made: dict = {}
            replies += [self._streamed(vehicle.sysid, name, made) for name in reply.wanted]
        i = self._index.get(vehicle.sysid)
        if i is None:
            return
        if reply.guidance_changed:
            self.steering.apply_guidance(i)
        if reply.param:
            self.steering.apply_param(i, reply.param)

    # --- episodes -------------------------------------------------------------------------------

    def idle(self, seconds: float) -> None:
        """Serve links, in-process peers and telemetry for up to `seconds` of wall time."""
        for peer in self.peers:
            peer()
        self.service(seconds)
        self.telemetry(self.clock())

    def expect_client(self, port: Port, sysid: int, what: str) -> None:
        """The first episode starts only once `sysid` is heard on `port` (AerosurvError after connect_timeout_s)."""
        self._expected = (port, sysid, what)

    def _await_client(self) -> None:
        port, sysid, what = self._expected
        deadline = self.clock() + self.cfg.connect_timeout_s
        while not any(s == sysid for s, _ in port.heard):
            if self.clock() > deadline:
                raise AerosurvError(f"no {what} heard on {port.name} in {self.cfg.connect_timeout_s:g} s")
            self.idle(0.05)
        self._expected = None

    def _await_decisions(self, before: list[int]) -> None:
        """Wait for the pilot's guidance of every searcher it flies at this decision point.

        The set is fixed when the wait starts: one an operator takes meanwhile drops out, one handed
        back meanwhile holds its course until the next decision point.
        """
        start = burst = self.clock()
        flown = [(v.sysid, v.control, b) for v, b in zip(self.searchers, before) if v.control.held_by is None]
        time_ms, dt_ms = round(self.sim_s * 1000.0) % self._wrap_ms, round(self.flight.dt_s * 1000)
        self._open_tag = lockstep.decision_tag(time_ms, dt_ms)
        while True:
            missing = [s for s, c, b in flown if c.held_by is None and c.decisions == b]
            if not missing:
                self._open_tag = None
                return
            now = self.clock()
            if now - burst > BURST_REPEAT_S:  # a pilot that joined late or lost a datagram gets it again
                burst = now
                self._send([telemetry.heartbeat(v.codec, v.mode) for v in self.searchers])
                self.decision_burst()
            if now - start > self.cfg.lockstep_timeout_s:  # they hold their course for this leg
                self.stats["missed_decisions"] += len(missing)
                log.warning("fleet: no guidance for vehicles %s at t=%.0f s", missing, self.sim_s)
                self._open_tag = None
                return
            self.idle(0.002)

    def _fly_leg(self, epoch_s: float) -> None:
        """Fly to the next decision point, paced by `speed` (None = as fast as possible)."""
        dt = self.flight.dt_s
        last = self.clock()
        flown = 0.0
        while True:
            now = self.clock()
            step = dt if self.speed is None else (now - last) * self.speed
            last = now
            closed = self.flight.advance(step)
            flown += step
            self.sim_s = epoch_s + dt if closed else min(epoch_s + flown, epoch_s + dt - 0.002)
            if closed:
                return
            self.idle(0.0 if self.speed is None else min(0.02, dt / self.speed))

    def _restore(self) -> None:
        """After a reset: the bank limits set over MAVLink, and the guidance of every searcher not in AUTO."""
        for i, v in enumerate(self.searchers):
            self.flight.set_bank_limit(i, v.params["ROLL_LIMIT_DEG"])
            if v.mode != modes.AUTO:
                self.steering.apply_guidance(i)

    def fly_episode(
        self, episode: Episodes, index: int, act: Callable[[], np.ndarray] | None, deltas_rad: np.ndarray
    ) -> tuple[int, int]:
        """One episode: (outcome, decision steps); `act` = direct guidance, None = wait for MAVLink."""
        truth = self.flight.reset(episode)
        if self.weather.wind_speed_ms > 0:
            self._wind = wind_velocity_ms(self.weather, truth.seed, truth.episode_index)[0]
        self._restore()
        self.telemetry(self.clock())  # heartbeats first: a new client learns modes before deciding
        if self._expected is not None:
            self._await_client()
        if self.on_decision is not None:
            self.on_decision(self.flight)
        while truth.outcome[0] == RUNNING:
            self.decision_burst()
            before = [v.decisions for v in self.searchers]
            if act is not None:
                self.idle(0.0)  # a ground station is served at every decision point, however fast the flight
                actions = act()
                for i, v in enumerate(self.searchers):
                    if v.mode == modes.AUTO:  # the policy flies it
                        self.flight.steer_delta(i, float(deltas_rad[actions[0, i]]))
            else:
                self._await_decisions(before)
            self._fly_leg(self.sim_s)
            truth = self.flight.truth
            if self.on_decision is not None:
                self.on_decision(self.flight)
        outcome, steps = int(truth.outcome[0]), int(truth.t[0])
        end = protocol.encode(protocol.EpisodeEnd(index, Outcome(outcome).name, steps))
        self.announce(end)
        self._last_end = telemetry.statustext(self.sentinel.codec, end)
        return outcome, steps

    def finish(self) -> None:
        """Tell every client the run is over (three times: UDP may drop one).

        No telemetry after the last episode: positions stamped at its final decision time would look to a
        pilot like one more decision point.
        """
        for _ in range(FINISH_REPEATS):  # a lossy pilot link gets more copies
            self._to_pilot(telemetry.statustext(self.sentinel.codec, protocol.encode(protocol.RunComplete())))
        for _ in range(3):
            self.announce(protocol.encode(protocol.RunComplete()), everyone=False)
            for peer in self.peers:
                peer()
            self.service(0.0)

    def counters(self) -> dict[str, int]:
        """Every error and event counter of the fleet, its links and its vehicles."""
        out: Counter[str] = Counter(self.stats)
        for port in self.ports:
            out.update({f"{port.name}.{k}": v for k, v in port.parser.stats.items()})
        for v in self.vehicles.values():
            out.update({f"vehicle{v.sysid}.{k}": c for k, c in v.stats.items()})
        return dict(sorted(out.items()))
