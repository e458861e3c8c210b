"""The fleet: every searcher and the sentinel as MAVLink vehicles over one flight, on one or more links.

Why: this is the simulator side of a real deployment. It streams telemetry at the configured
rates (wall clock, so a ground station sees the rates it expects whatever the speed), answers
and routes commands to the addressed vehicle, and holds each decision point until the pilot's
commands for it have arrived (lock-step), so no decision is lost at any speed.

Decision points: at each one every vehicle sends GLOBAL_POSITION_INT, ATTITUDE and VFR_HUD
stamped with the decision time (time_boot_ms = k * dt exactly) followed by ADSB_VEHICLE;
telemetry inside a leg is stamped strictly before the next decision time, and an episode's
final point is announced by STATUSTEXT instead, so a pilot can recognise a decision from the
traffic alone.
"""

from __future__ import annotations

import logging
import math
import select
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from aerosurv_fdm.mavlink import link
from aerosurv_fdm.mavlink.config import MavlinkConfig
from aerosurv_fdm.mavlink.flight import Flight
from aerosurv_fdm.mavlink.tlog import TlogWriter
from aerosurv_fdm.mavlink.vehicle import MODE_GUIDED, AircraftState, TargetReport, VehicleEndpoint
from aerosurv_fdm.world.base import Episodes, Outcome

log = logging.getLogger("aerosurv.mavlink")

SENTINEL_ORBIT_KM = 5.0
SENTINEL_SPEED_MS = 60.0
RUN_COMPLETE = "aerosurv: run complete"
BURST_REPEAT_S = 0.5


@dataclass
class Port:
    """One link of the fleet with its own parser (its own signing streams and error counters)."""

    name: str
    transport: link.Transport
    parser: link.Parser
    heard: set[tuple[int, int]] = field(default_factory=set)


class Rate:
    """A wall-clock schedule that keeps its average rate (next = previous due + period)."""

    def __init__(self, hz: float, now: float) -> None:
        self.period = 1.0 / hz
        self.next = now

    def due(self, now: float) -> bool:
        if now < self.next:
            return False
        self.next += self.period
        if self.next < now:  # fell more than a period behind: resynchronise rather than burst
            self.next = now + self.period
        return True


class Fleet:
    """Searchers 0..n-1 and the sentinel over a `Flight`; `fly_episode` runs one episode."""

    def __init__(
        self,
        cfg: MavlinkConfig,
        flight: Flight,
        n: int,
        key: bytes | None = None,
        tlog: TlogWriter | None = None,
        speed: float | None = None,
    ) -> None:
        self.cfg, self.flight, self.n = cfg, flight, n
        self.key, self.tlog, self.speed = key, tlog, speed
        centre_lat, centre_lon = flight.frame.ref_lat_deg, flight.frame.ref_lon_deg
        home = AircraftState(centre_lat, centre_lon, 0.0, 0.0, 0.0)
        self.searchers = [
            VehicleEndpoint(
                link.Codec(cfg.first_searcher_sysid + i, 1, key, link_id=i),
                True,
                home,
                {"SYSID_THISMAV": cfg.first_searcher_sysid + i, "SYSID_MYGCS": cfg.pilot_sysid},
            )
            for i in range(n)
        ]
        self.sentinel = VehicleEndpoint(
            link.Codec(cfg.sentinel_sysid, 1, key, link_id=n),
            False,
            home,
            {"SYSID_THISMAV": cfg.sentinel_sysid},
        )
        self.vehicles = {v.sysid: v for v in [*self.searchers, self.sentinel]}
        self.ports: list[Port] = []
        self.peers: list[Callable[[], None]] = []  # in-process clients polled while the fleet waits
        self.stats: Counter[str] = Counter()
        now = time.monotonic()
        self.rates = {
            "status": Rate(cfg.status_hz, now),
            "gps": Rate(cfg.gps_hz, now),
            "position": Rate(cfg.position_hz, now),
        }
        self.sim_s = 0.0

    def add_link(self, name: str, transport: link.Transport) -> Port:
        port = Port(name, transport, link.Parser(self.key))
        self.ports.append(port)
        return port

    # --- output ---------------------------------------------------------------------------------

    def _send(self, frames: list[bytes], ports: list[Port] | None = None) -> None:
        for frame in frames:
            for port in self.ports if ports is None else ports:
                port.transport.send(frame)
            if self.tlog is not None:
                self.tlog.write(frame)

    def _state(self, sysid: int) -> AircraftState:
        v = self.vehicles[sysid]
        if v is not self.sentinel:
            return self.flight.searcher(self.searchers.index(v))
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

    def _reporters(self) -> list[VehicleEndpoint]:
        return list(self.vehicles.values()) if self.cfg.adsb_from == "all" else [self.sentinel]

    def telemetry(self, now: float) -> None:
        """Whatever is due on the wall-clock schedules."""
        time_ms = int(self.sim_s * 1000.0)
        frames: list[bytes] = []
        status, gps, position = (self.rates[k].due(now) for k in ("status", "gps", "position"))
        if status:
            target = self._target()
            for v in self.vehicles.values():
                frames += [v.heartbeat(), v.sys_status()]
            frames += [v.adsb(target) for v in self._reporters()]
        if gps or position:
            for sysid, v in self.vehicles.items():
                st = self._state(sysid)
                if gps:
                    frames.append(v.gps_raw(st, time_ms))
                if position:
                    frames += v.position(st, time_ms)
        if frames:
            self._send(frames)

    def decision_burst(self) -> None:
        """Exact positions at the decision time from every vehicle, then the sentinel's UFV report.

        Only what a pilot needs; ATTITUDE, VFR_HUD and the other ADSB reports keep their wall-clock rates.
        """
        time_ms = int(round(self.sim_s * 1000.0))
        frames = []
        for sysid, v in self.vehicles.items():
            frames.append(v.global_position(self._state(sysid), time_ms))
        frames.append(self.sentinel.adsb(self._target()))
        self._send(frames)

    def announce(self, text: str) -> None:
        self._send([self.sentinel.statustext(text)])

    # --- input ----------------------------------------------------------------------------------

    def service(self, timeout: float = 0.0) -> None:
        """Receive and answer everything waiting on every link (waiting at most `timeout` s)."""
        waiting = any(isinstance(p.transport, link.MemoryLink) and p.transport.waiting() for p in self.ports)
        if timeout > 0 and not waiting:
            fds = [p.transport for p in self.ports if isinstance(p.transport, link.UdpLink)]
            if fds:
                select.select(fds, [], [], timeout)
            else:
                time.sleep(timeout)
        for port in self.ports:
            for datagram, peer in self._receive(port.transport):
                messages = port.parser.feed(datagram)
                if messages and peer is not None:
                    port.transport.add_peer(peer)  # only a sender of valid frames gets telemetry
                for msg in messages:
                    if self.tlog is not None:
                        self.tlog.write(link.frame_bytes(msg))
                    try:
                        self._dispatch(port, msg)
                    except Exception:  # noqa: BLE001 - one bad message must never stop the fleet
                        link.count(self.stats, "handler_exception")
                        log.exception(
                            "fleet: message %s from %s crashed its handler", msg.get_type(), port.name
                        )

    @staticmethod
    def _receive(transport: link.Transport) -> list[tuple[bytes, tuple[str, int] | None]]:
        if isinstance(transport, link.UdpLink):
            return transport.recv_from(0.0)
        return [(d, None) for d in transport.recv(0.0)]

    def _dispatch(self, port: Port, msg: link.Message) -> None:
        if msg.get_type() == "HEARTBEAT":
            port.heard.add((msg.get_srcSystem(), msg.get_srcComponent()))
            return
        target = getattr(msg, "target_system", None)
        vehicle = self.vehicles.get(target)
        if vehicle is None or not vehicle.for_me(msg):
            link.count(self.stats, "not_for_me", f"{msg.get_type()} to {target} on {port.name}")
            return
        reply = vehicle.handle(msg)
        self._send(reply.frames, [port])
        if reply.guidance_changed and vehicle is not self.sentinel:
            self._apply_guidance(self.searchers.index(vehicle))

    def _apply_guidance(self, i: int) -> None:
        """Hand a GUIDED searcher's course (or the bearing to its point) to its autopilot."""
        v = self.searchers[i]
        if v.mode != MODE_GUIDED:
            return
        g = v.guidance
        if g.course_deg is not None:
            self.flight.steer_course(i, g.course_deg)
        elif g.point is not None:
            st = self.flight.searcher(i)
            frame = self.flight.frame
            x0, y0 = frame.to_plane(st.lat_deg, st.lon_deg)
            x1, y1 = frame.to_plane(*g.point)
            if math.hypot(x1 - x0, y1 - y0) > 1e-3:
                heading = math.atan2(y1 - y0, x1 - x0)
                self.flight.steer_course(i, float(frame.true_course_deg(heading, st.lat_deg, st.lon_deg)))

    def idle(self, seconds: float) -> None:
        """Serve links, in-process peers and telemetry for up to `seconds` of wall time."""
        for peer in self.peers:
            peer()
        self.service(seconds)
        self.telemetry(time.monotonic())

    # --- episodes -------------------------------------------------------------------------------

    def _await_decisions(self, before: list[int]) -> None:
        start = burst = time.monotonic()
        while True:
            missing = [i for i, v in enumerate(self.searchers) if v.decisions == before[i]]
            if not missing:
                return
            now = time.monotonic()
            if now - burst > BURST_REPEAT_S:  # a pilot that joined late or lost a datagram gets it again
                burst = now
                self.decision_burst()
            if now - start > self.cfg.lockstep_timeout_s:
                self.stats["missed_decisions"] += len(missing)
                log.warning("fleet: no guidance for searchers %s at t=%.0f s", missing, self.sim_s)
                return
            self.idle(0.002)

    def _fly_leg(self, epoch_s: float) -> None:
        """Fly to the next decision point, paced by `speed` (None = as fast as possible)."""
        dt = self.flight.dt_s
        last = time.monotonic()
        flown = 0.0
        while True:
            now = time.monotonic()
            step = dt if self.speed is None else (now - last) * self.speed
            last = now
            closed = self.flight.advance(step)
            flown += step
            self.sim_s = epoch_s + dt if closed else min(epoch_s + flown, epoch_s + dt - 0.002)
            if closed:
                return
            self.idle(0.0 if self.speed is None else min(0.02, dt / self.speed))

    def fly_episode(
        self, episode: Episodes, index: int, act: Callable[[], np.ndarray] | None, deltas_rad: np.ndarray
    ) -> tuple[int, int]:
        """One episode: (outcome, decision steps); `act` = direct guidance, None = wait for MAVLink."""
        truth = self.flight.reset(episode)
        self.telemetry(time.monotonic())  # heartbeats first: a new client learns modes before deciding
        while truth.running[0]:
            self.decision_burst()
            before = [v.decisions for v in self.searchers]
            actions = act() if act is not None else None
            if act is None:
                self._await_decisions(before)
            for i, v in enumerate(self.searchers):
                if v.mode == MODE_GUIDED:
                    if v.guidance.point is not None or int(truth.t[0]) == 0:  # re-aim; or a held course
                        self._apply_guidance(i)  # after a reset (the rest were applied when received)
                elif actions is not None:
                    self.flight.steer_delta(i, float(deltas_rad[actions[0, i]]))
            self._fly_leg(self.sim_s)
            truth = self.flight.truth
        outcome, steps = int(truth.outcome[0]), int(truth.t[0])
        self.announce(f"episode {index}: {Outcome(outcome).name} after {steps} steps")
        return outcome, steps

    def finish(self) -> None:
        """Tell every client the run is over (three times: UDP may drop one)."""
        for _ in range(3):
            self.announce(RUN_COMPLETE)
            self.idle(0.0)

    def counters(self) -> dict[str, int]:
        """Every error and event counter of the fleet, its links and its vehicles."""
        out: Counter[str] = Counter(self.stats)
        for port in self.ports:
            out.update({f"{port.name}.{k}": v for k, v in port.parser.stats.items()})
        for v in self.vehicles.values():
            out.update({f"vehicle{v.sysid}.{k}": c for k, c in v.stats.items()})
        return dict(sorted(out.items()))
