"""A flight session: the fleet, its links, the pilot (in-process or external) and the tlog, wired once.

Why: `aerosurv fly` (both guidance modes), the tests and the benchmark must run exactly the
same episodes the same way; only the guidance path differs (direct: the policy turns the
searchers; mavlink: the pilot commands them over MAVLink and the fleet obeys what it ACKs).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from aerosurv_fdm.mavlink.config import turn_accel_ms2
from aerosurv_fdm.mavlink.fleet import Fleet
from aerosurv_fdm.mavlink.flight import Flight, make_flight
from aerosurv_fdm.mavlink.pilot import Pilot
from aerosurv_fdm.mavlink.tlog import TlogWriter
from aerosurv_fdm.mavlink.transport import LossyTransport, Transport, memory_pair, open_link
from aerosurv_fdm.policies import Policy, start_episodes
from aerosurv_fdm.sentinel import Sentinel
from aerosurv_fdm.world.base import ENDINGS, Outcome
from aerosurv_fdm.world.episodes import decision_uniforms, draw_episodes, rng

if TYPE_CHECKING:
    from aerosurv_fdm.geodesy import LocalFrame
    from aerosurv_fdm.mission import Mission


@dataclass
class FlyOptions:
    """How a MAVLink flight is wired."""

    guidance: str = "direct"  # direct: the policy turns the searchers; mavlink: the pilot commands them
    gcs: list[str] | None = None  # ground-station links
    speed: float | None = None  # factor of real time; None = as fast as possible (lock-stepped)
    tlog: Path | None = None
    key: bytes | None = None
    pilot_link: str | None = None  # None = in-process pilot over a memory link
    link_loss: float = 0.0  # probability that the pilot's link drops a datagram, each way (transport.LossyTransport)


def peer_url(url: str) -> str:
    """The connection string the other end uses (udpin:H:P <-> udpout:H:P)."""
    kind, _, rest = url.partition(":")
    return f"{'udpout' if kind == 'udpin' else 'udpin'}:{rest}"


def lossy(transport: Transport, loss: float, seed: int, end: int = 0) -> Transport:
    """The link itself, or (loss > 0) the link dropping datagrams both ways with probability `loss`."""
    return LossyTransport(transport, loss, seed, end) if loss > 0 else transport


def link_summary(fleet: Fleet, pilot: Pilot | None, loss: float) -> dict[str, Any]:
    """What the lossy pilot link did: datagrams dropped, commands resent and commands finally lost.

    `lost_commands` counts the searchers' decisions that never arrived (each held its course for that
    leg); the pilot's own counters (in-process only) say how often it resent and gave up.
    """
    port = next((p for p in fleet.ports if p.name == "pilot"), None)
    out: dict[str, Any] = {"loss": loss, "lost_commands": fleet.stats["missed_decisions"],
                           "stale_commands": fleet.stats["stale_commands"]}
    if port is not None and isinstance(port.transport, LossyTransport):
        out |= {"dropped": dict(port.transport.dropped), "passed": dict(port.transport.passed)}
    if pilot is not None:
        out |= {"resent": pilot.stats["resent"], "given_up": pilot.stats["no_ack"]}
    return out


def make_pilot(
    mission: Mission,
    policy: Policy,
    transport: Transport,
    seed: int,
    key: bytes | None,
    frame: LocalFrame,
    clock: Callable[[], float] = time.monotonic,
) -> Pilot:
    """A pilot for `mission` whose policy draws the same per-decision numbers as direct mode does."""
    return Pilot(
        mission.mavlink,
        policy,
        Sentinel.for_mission(mission),
        frame,
        mission.actions.deltas_deg,
        mission.dt_h * 3600.0,
        mission.searchers.count,
        transport,
        seed,
        key,
        clock,
        turn_accel_ms2=turn_accel_ms2(mission.mavlink, mission.jsbsim.bank_limit_deg),
        radius_km=mission.area.radius_km,
    )


def fly(
    mission: Mission,
    policy: Policy,
    opts: FlyOptions,
    episodes: int,
    seed: int,
    backend: str = "kinematic",
    on_episode: Callable[[int, int, int], None] | None = None,
    notify: Callable[[str], None] | None = None,
    on_flight: Callable[[Flight], None] | None = None,
    on_decision: Callable[[Flight], None] | None = None,
) -> dict[str, Any]:
    """Fly `episodes` seeded episodes one after another; a summary with outcomes and counters.

    `notify` gets status lines for a person (waiting for the pilot); `on_flight` sees the flight
    adapter before the first episode (to hook per-sample logging), `on_decision` every decision point.
    """
    flight = make_flight(mission, backend)
    if on_flight is not None:
        on_flight(flight)
    tlog = TlogWriter(opts.tlog) if opts.tlog else None
    fleet = Fleet(mission, flight, opts.key, tlog, opts.speed)
    fleet.on_decision = on_decision
    links: list[Transport] = []
    pilot = None
    try:
        for i, url in enumerate(opts.gcs or []):
            links.append(open_link(url))
            fleet.add_link(f"gcs{i}", links[-1])
        if opts.guidance == "mavlink":
            if opts.pilot_link:
                links.append(lossy(open_link(opts.pilot_link), opts.link_loss, seed))
                port = fleet.add_link("pilot", links[-1])
                if notify:
                    notify(f"waiting for the pilot on {opts.pilot_link} "
                           f"(aerosurv pilot MISSION --policy P --link {peer_url(opts.pilot_link)})")
                fleet.expect_client(port, mission.mavlink.pilot_sysid, f"pilot (sysid {mission.mavlink.pilot_sysid})")
            else:
                fleet_end, pilot_end = memory_pair()
                fleet.add_link("pilot", lossy(fleet_end, opts.link_loss, seed))
                pilot = make_pilot(mission, policy, pilot_end, seed, opts.key, flight.frame)
                fleet.peers.append(pilot.poll)
        sentinel = Sentinel.for_mission(mission)
        deltas = np.radians(np.asarray(mission.actions.deltas_deg, dtype=float))
        draws = draw_episodes(rng(seed, "episodes"), episodes, seed)

        def act() -> np.ndarray:
            tr = flight.truth
            uniforms = decision_uniforms(seed, np.array([e]), tr.t, tr.searcher_heading.shape[1])
            if tr.t[0] == 0:
                start_episodes(policy, np.ones(1, dtype=bool))
            return np.asarray(policy.act(sentinel.observe(tr), uniforms))

        outcomes, steps, final_xy = [], [], []
        start = time.perf_counter()
        for e in range(episodes):
            outcome, n_steps = fleet.fly_episode(
                draws.take(slice(e, e + 1)), e, act if opts.guidance == "direct" else None, deltas
            )
            outcomes.append(outcome)
            steps.append(n_steps)
            final_xy.append(flight.truth.searcher_xy[0].round(6).tolist())
            if on_episode:
                on_episode(e, outcome, n_steps)
        wall = time.perf_counter() - start
        fleet.finish()
    finally:
        for transport in links:
            transport.close()
        if tlog:
            tlog.close()
    counts = np.bincount(outcomes, minlength=len(Outcome)) / max(len(outcomes), 1)
    summary: dict[str, Any] = {
        "guidance": opts.guidance,
        "backend": backend,
        "episodes": episodes,
        "seed": seed,
        **{f"{o.label}_rate": float(counts[o]) for o in ENDINGS},
        "outcomes": [Outcome(o).name for o in outcomes],
        "steps": steps,
        "final_searcher_xy_km": final_xy,
        "wall_s": round(wall, 4),
        "sim_s": fleet.sim_s,
        "bytes_by_link": {p.name: p.transport.bytes_sent for p in fleet.ports},
        "counters": fleet.counters(),
    }
    if opts.link_loss:
        summary["link"] = link_summary(fleet, pilot, opts.link_loss)
    if pilot is not None:
        summary["pilot"] = dict(pilot.stats) | {f"parser.{k}": v for k, v in pilot.parser.stats.items()}
    if tlog:
        summary["tlog"] = str(opts.tlog)
        summary["tlog_frames"] = tlog.frames
    return summary
