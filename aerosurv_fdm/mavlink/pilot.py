"""The policy as a MAVLink client: telemetry in, guidance commands out, nothing else.

Why: flown for real, the policy runs on a ground or companion computer and knows only what
the radio tells it. The pilot rebuilds the sentinel's picture from GLOBAL_POSITION_INT of each
searcher and the ADSB_VEHICLE report of the UFV, decides once per decision point (recognised
by time_boot_ms = k * dt, see fleet.py), and sends COMMAND_INT MAV_CMD_GUIDED_CHANGE_HEADING
with course over ground = reported course - action delta (a positive delta is a left turn).
A searcher in AUTO is first switched to GUIDED (the pilot's mode for its own commands).

Lost datagrams (a real radio, or `--link-loss`): a command not ACKed within ack_timeout_s is resent,
at most `retries` times (COMMAND_LONG's confirmation counts the resends, as the MAVLink command
protocol has it), and falls back to COMMAND_LONG on UNSUPPORTED. A command still not ACKed after
that is given up (counter `no_ack`): the searcher holds its course until the next decision point,
and the run goes on. Each heading command carries its decision point's tag (lockstep.py), so a
resend that arrives after the fleet flew on is not flown at the next point. An episode's end is
taken once, whichever copy arrives (the fleet repeats it until the next episode's first leg).

The operator's word wins: a searcher in a mode the pilot did not set (RTL, LOITER, CIRCLE, ...)
is left alone, and one that answers TEMPORARILY_REJECTED (an operator holds it) gets no more
commands, not even retries, until its HEARTBEAT shows AUTO again: the operator handed it back.
It stays in the picture as a teammate, wherever it flies.
"""

from __future__ import annotations

import logging
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.geodesy import LocalFrame, point_plane_heading
from aerosurv_fdm.mavlink import constants as mav
from aerosurv_fdm.mavlink import modes, protocol, telemetry
from aerosurv_fdm.mavlink.codec import Codec, layout
from aerosurv_fdm.mavlink.config import MavlinkConfig
from aerosurv_fdm.mavlink.constants import Message
from aerosurv_fdm.mavlink.lockstep import decision_tag
from aerosurv_fdm.mavlink.parser import Parser
from aerosurv_fdm.mavlink.transport import Transport
from aerosurv_fdm.policies import Policy, start_episodes
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.base import Outcome, Truth
from aerosurv_fdm.world.episodes import decision_uniforms

log = logging.getLogger("aerosurv.pilot")
# telemetry the decision does not need
NOT_READ = ("ATTITUDE", "VFR_HUD", "SYS_STATUS", "GPS_RAW_INT", "EXTENDED_SYS_STATE", "HOME_POSITION", "WIND")


class Fix(NamedTuple):
    """A searcher's last reported position and course."""

    time_ms: int
    lat_deg: float
    lon_deg: float
    course_deg: float


@dataclass(slots=True)
class Pending:
    """A command waiting for its ACK."""

    sysid: int
    command: int
    params: tuple[float, ...]
    as_int: bool
    sent_at: float
    tries: int = 1


_ACK_KEYS = {r: f"ack_{r}" for r in range(10)}  # the counter of each MAV_RESULT, named once

# the pilot's own messages, encoded positionally (`Codec.frame`) in the field order named here
COMMAND_INT = layout(
    "COMMAND_INT", "target_system target_component frame command current autocontinue param1 param2 param3 param4 x y z"
)
COMMAND_LONG = layout(
    "COMMAND_LONG",
    "target_system target_component command confirmation param1 param2 param3 param4 param5 param6 param7",
)
HEARTBEAT = layout("HEARTBEAT", "type autopilot base_mode custom_mode system_status mavlink_version")


class Pilot:
    """Flies n searchers with a policy over one MAVLink transport; call `poll` often.

    `clock` times ACK timeouts, heartbeats and the idle timeout of `run` (wall seconds; a test moves it by hand).
    """

    def __init__(
        self,
        cfg: MavlinkConfig,
        policy: Policy,
        sentinel: Sentinel,
        frame: LocalFrame,
        deltas_deg: tuple[float, ...],
        dt_s: float,
        n: int,
        transport: Transport,
        seed: int,
        key: bytes | None = None,
        clock: Callable[[], float] = time.monotonic,
        *,
        turn_accel_ms2: float,
        radius_km: float,
    ) -> None:
        self.cfg, self.policy, self.sentinel, self.frame = cfg, policy, sentinel, frame
        self.turn_accel_ms2 = turn_accel_ms2  # GUIDED_CHANGE_HEADING param3 (`config.turn_accel_ms2`)
        self.deltas_deg = [float(d) for d in deltas_deg]
        self.dt_ms = int(round(dt_s * 1000))
        self._wrap_ms = telemetry.boot_wrap_ms(dt_s)
        self.transport, self.seed, self.clock = transport, seed, clock
        self.codec = Codec(cfg.pilot_sysid, cfg.pilot_compid, key, link_id=200)
        self.parser = Parser(key, ignore=NOT_READ)
        self.ids = [cfg.first_searcher_sysid + i for i in range(n)]
        self._searcher_ids = frozenset(self.ids)
        self._handlers = {
            "GLOBAL_POSITION_INT": self._position,
            "ADSB_VEHICLE": self._traffic,
            "HEARTBEAT": self._mode,
            "COMMAND_ACK": self._answer,
            "STATUSTEXT": self._text,
        }
        self.fixes: dict[int, Fix] = {}
        self.modes: dict[int, int] = {}
        self.held: set[int] = set()  # searchers an operator holds (they answered TEMPORARILY_REJECTED)
        self.ufv: dict[int, tuple[float, float, float]] = {}  # decision time -> lat, lon, course
        self.latest_fix_ms = -1
        self.decided_ms = -1
        self.pending: dict[tuple[int, int], Pending] = {}
        self._after_mode: dict[int, tuple[float, ...]] = {}
        self._outbox: list[bytes] = []
        self.stats: Counter[str] = Counter()
        self.outcomes: list[str] = []
        self.episode, self.step = 0, 0  # which decision this is (the policy's random numbers)
        self.heard = False  # anything valid from the fleet yet
        self.done = False
        self._next_heartbeat = 0.0
        self._now = 0.0
        self._counters = np.zeros(2, dtype=np.int64)  # (episode, step) of a decision, as decision_uniforms takes them
        # the picture the sentinel observes: searchers then the UFV, rewritten at every decision point
        xy, heading = np.zeros((1, n + 1, 2)), np.zeros((1, n + 1))
        self._xy, self._heading = xy.reshape(-1), heading.reshape(-1)
        self._truth = Truth(
            searcher_xy=xy[:, :n],
            searcher_heading=heading[:, :n],
            ufv_xy=xy[:, n],
            ufv_heading=heading[0, n:],
            dest_xy=np.zeros((1, 2)),  # what the sentinel does not read
            entry_xy=np.zeros((1, 2)),
            t=np.zeros(1, dtype=np.int64),
            outcome=np.full(1, Outcome.RUNNING, dtype=np.int8),
            radius_km=float(radius_km),  # the area's: the rich observation's place in it
            searcher_alive=np.ones((1, n), dtype=np.bool_),
            episode_index=np.zeros(1, dtype=np.int64),  # the pilot's episode and step (`_picture`)
            seed=int(seed),  # with (episode, step) it keys the radar's draws, as in direct mode
        )

    # --- output ---------------------------------------------------------------------------------

    def _command(self, p: Pending) -> None:
        a = p.params
        if p.as_int:
            frame = self.codec.frame(COMMAND_INT, p.sysid, 1, mav.FRAME_GLOBAL, p.command, 0, 0, a[0], a[1], a[2], a[3],
                                     0, 0, 0.0)
        else:
            frame = self.codec.frame(COMMAND_LONG, p.sysid, 1, p.command, p.tries - 1, a[0], a[1], a[2], a[3], 0.0, 0.0,
                                     0.0)
        self._outbox.append(frame)
        p.sent_at = self._now

    def _issue(self, sysid: int, command: int, params: tuple[float, ...], as_int: bool = True) -> None:
        p = self.pending[(sysid, command)] = Pending(sysid, command, params, as_int, self._now)
        self.stats["commands"] += 1
        self._command(p)

    def _heartbeat(self, now: float) -> None:
        if now >= self._next_heartbeat:
            self._next_heartbeat = now + 1.0
            self._outbox.append(self.codec.frame(HEARTBEAT, mav.TYPE_ONBOARD_CONTROLLER, mav.AUTOPILOT_INVALID, 0, 0,
                                                 mav.STATE_ACTIVE, 3))

    def _resend(self, now: float) -> None:
        """Resend each command overdue for its ACK; give up on one resent `retries` times (it holds its course)."""
        for key, p in list(self.pending.items()):
            if now - p.sent_at < self.cfg.ack_timeout_s:
                continue
            if p.tries > self.cfg.retries:
                del self.pending[key]
                self.stats["no_ack"] += 1
                if p.command == mav.CMD_DO_SET_MODE and self._after_mode.pop(p.sysid, None) is not None:
                    self.stats["no_ack"] += 1  # the course that waited for GUIDED is given up with it
                log.warning("pilot: no ACK from %d for %s", p.sysid, mav.command_name(p.command))
                continue
            p.tries += 1
            self.stats["resent"] += 1
            self._command(p)

    # --- input ----------------------------------------------------------------------------------

    def poll(self, timeout: float = 0.0) -> int:
        """Handle what was received, resend overdue commands, decide if a decision point is complete.

        Returns the number of datagrams received.
        """
        datagrams = self.transport.recv(timeout)
        self._now = now = self.clock()  # one clock reading per round: what is sent now is stamped with it
        for datagram in datagrams:
            for msg in self.parser.feed(datagram):
                self.heard = True
                try:
                    self._handle(msg)
                except Exception:  # noqa: BLE001 - the pilot must outlive any message
                    self.stats["handler_exception"] += 1
                    log.exception("pilot: %s crashed its handler", msg.get_type())
        self._heartbeat(now)
        self._resend(now)
        self._maybe_decide()
        if self._outbox:  # everything of this round in one datagram
            self.transport.send(b"".join(self._outbox))
            self._outbox.clear()
        return len(datagrams)

    def _handle(self, msg: Message) -> None:
        handler = self._handlers.get(msg.get_type())
        if handler is not None:
            handler(msg, msg.get_srcSystem())

    def _position(self, msg: Message, src: int) -> None:
        if src not in self._searcher_ids:
            return
        lat, lon, hdg = msg.lat / 1e7, msg.lon / 1e7, msg.hdg / 100.0
        if not (-90 <= lat <= 90 and -180 <= lon <= 180 and 0 <= hdg < 360):
            self.stats["absurd_telemetry"] += 1
            return
        self.fixes[src] = Fix(msg.time_boot_ms, lat, lon, hdg)
        self.latest_fix_ms = msg.time_boot_ms

    def _traffic(self, msg: Message, src: int) -> None:
        if msg.ICAO_address == self.cfg.ufv_icao and self.latest_fix_ms >= 0:
            self.ufv[self.latest_fix_ms] = (msg.lat / 1e7, msg.lon / 1e7, msg.heading / 100.0)

    def _mode(self, msg: Message, src: int) -> None:
        if src in self._searcher_ids and msg.get_srcComponent() == 1:
            self.modes[src] = msg.custom_mode
            if msg.custom_mode == modes.GUIDED and (src, mav.CMD_DO_SET_MODE) in self.pending:
                self.stats["mode_seen_in_heartbeat"] += 1  # the switch's ACK was lost, the switch was not
                self._answered(self.pending[(src, mav.CMD_DO_SET_MODE)], mav.RESULT_ACCEPTED)
            if msg.custom_mode == modes.AUTO and src in self.held:
                self.held.discard(src)  # the operator handed it back
                log.info("pilot: %d is back in AUTO; flying it again", src)

    def _answer(self, msg: Message, src: int) -> None:
        if msg.target_system == self.cfg.pilot_sysid:
            self._ack(src, msg.command, msg.result)

    def _text(self, msg: Message, src: int) -> None:
        if src != self.cfg.sentinel_sysid:
            return
        said = protocol.decode(msg.text)
        if isinstance(said, protocol.RunComplete):
            self.done = True
        elif isinstance(said, protocol.EpisodeEnd) and said.episode >= self.episode:  # once, whichever copy
            self.outcomes.append(protocol.encode(said))
            self.episode = said.episode + 1
            self.step = 0

    def _ack(self, sysid: int, command: int, result: int) -> None:
        p = self.pending.get((sysid, command))
        if p is None:
            self.stats["stray_ack"] += 1
            return
        self.stats[_ACK_KEYS.get(result) or f"ack_{result}"] += 1
        if result == mav.RESULT_UNSUPPORTED and p.as_int:
            p.as_int, p.tries = False, 1  # older autopilots take it only as COMMAND_LONG
            self.stats["fallback_long"] += 1
            self._command(p)
            return
        self._answered(p, result)

    def _answered(self, p: Pending, result: int) -> None:
        """The command `p` is answered with `result`: no more resends; what follows from the answer."""
        sysid, command = p.sysid, p.command
        del self.pending[(sysid, command)]
        if result == mav.RESULT_TEMPORARILY_REJECTED:  # an operator holds it: back off, no retries
            self.held.add(sysid)
            self._after_mode.pop(sysid, None)
            self.stats["backed_off"] += 1
            log.info("pilot: an operator holds %d; leaving it alone until it is back in AUTO", sysid)
        elif command == mav.CMD_GUIDED_CHANGE_HEADING and result == mav.RESULT_FAILED:
            log.info("pilot: %d is not in GUIDED; switching it and sending the course again", sysid)
            self.modes[sysid] = -1
            self._guide(sysid, p.params)
        elif command == mav.CMD_DO_SET_MODE and result == mav.RESULT_ACCEPTED:
            self.modes[sysid] = modes.GUIDED
            if sysid in self._after_mode:
                self._issue(sysid, mav.CMD_GUIDED_CHANGE_HEADING, self._after_mode.pop(sysid))
        elif result != mav.RESULT_ACCEPTED:
            log.warning("pilot: %s refused by %d (result %d)", mav.command_name(command), sysid, result)

    def _flies(self, sysid: int) -> bool:
        """True if the policy flies this searcher: not held, and in AUTO or the pilot's GUIDED (or not yet seen)."""
        return sysid not in self.held and self.modes.get(sysid, modes.AUTO) in (modes.AUTO, modes.GUIDED, -1)

    def _guide(self, sysid: int, params: tuple[float, ...]) -> None:
        """Send a heading change, or hold it until the searcher has ACKed the switch to GUIDED."""
        if self.modes.get(sysid) == modes.GUIDED:
            self._issue(sysid, mav.CMD_GUIDED_CHANGE_HEADING, params)
            return
        self._after_mode[sysid] = params
        if (sysid, mav.CMD_DO_SET_MODE) not in self.pending:
            self._issue(sysid, mav.CMD_DO_SET_MODE, (1.0, float(modes.GUIDED), 0.0, 0.0), as_int=False)

    # --- deciding -------------------------------------------------------------------------------

    def _maybe_decide(self) -> None:
        latest = self.latest_fix_ms
        if latest % self.dt_ms != 0 or latest not in self.ufv or not self._after(latest, self.decided_ms):
            return
        fixes = [self.fixes.get(s) for s in self.ids]
        if any(f is None or f.time_ms != latest for f in fixes):
            return
        self.decided_ms = latest
        ufv = self.ufv[latest]
        for stale in [t for t in self.ufv if not self._after(t, latest)]:
            del self.ufv[stale]
        states = self.sentinel.observe(self._picture(fixes, ufv))
        self._counters[:] = self.episode, self.step
        uniforms = decision_uniforms(self.seed, self._counters[:1], self._counters[1:], len(self.ids))
        if self.step == 0:
            start_episodes(self.policy, np.ones(1, dtype=bool))
        actions = np.asarray(self.policy.act(states, uniforms))[0].tolist()
        self.step += 1
        self.stats["decisions"] += 1
        tag = decision_tag(latest, self.dt_ms)
        for sysid, fix, a in zip(self.ids, fixes, actions):
            if not self._flies(sysid):
                continue
            course = (fix.course_deg - self.deltas_deg[a]) % 360.0
            course = 0.0 if course >= 360.0 else course
            self._guide(sysid, (0.0, course, self.turn_accel_ms2, tag))

    def _after(self, time_ms: int, than_ms: int) -> bool:
        """True if fleet time `time_ms` is later than `than_ms` (-1: nothing yet), across time_boot_ms's wrap."""
        return than_ms < 0 or 0 < (time_ms - than_ms) % self._wrap_ms < self._wrap_ms // 2

    def _picture(self, fixes: list[Fix], ufv: tuple[float, float, float]) -> Truth:
        """The one-episode Truth of this decision point, from telemetry alone (written into the pilot's own)."""
        to_plane = self.frame.point_plane_rotation
        flat: list[float] = []
        heading: list[float] = []
        for lat, lon, course in [*((f.lat_deg, f.lon_deg, f.course_deg) for f in fixes), ufv]:
            x, y, rot = to_plane(lat, lon)
            flat += (x, y)
            heading.append(point_plane_heading(course, rot))
        self._xy[:] = flat
        self._heading[:] = heading
        self._truth.episode_index[0], self._truth.t[0] = self.episode, self.step  # the sensing draws' counters
        return self._truth

    def run(self, idle_timeout_s: float = 30.0, what: str = "the fleet") -> None:
        """Own-process loop: poll until the fleet announces the end; an AerosurvError after a silence."""
        last_traffic = self.clock()
        while not self.done:
            if self.poll(0.05):
                last_traffic = self.clock()
            elif self.clock() - last_traffic > idle_timeout_s:
                state = "went silent" if self.heard else "never answered"
                raise AerosurvError(f"{what} {state}: nothing received for {idle_timeout_s:g} s")
