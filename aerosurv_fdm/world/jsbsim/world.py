"""The JSBSim world: the kinematic world's episodes, with every searcher flown by a JSBSim aircraft.

Why: a policy trained on the kinematic plane must fly unchanged against real flight dynamics, so
this class implements the same `World` protocol (`reset`, `step`, `Truth` in km and math angles)
while each searcher is a trimmed JSBSim FDM steered by its own autopilot. All FDMs (B episodes x
n searchers) live in one process; several FDMs give bit-identical results to one flown alone.

Mapping: the plane is the ENU tangent plane at the mission's reference point (`geodesy`). A
searcher holds a *plane* heading, i.e. a straight plane line; its true-course command is
re-derived from that heading at every sample (north rotation, up to 2.7 deg at 300 km).

Decision step (0.1 h): action delta -> new plane heading = commanded heading + delta (the last
command, not the measured track, so small tracking errors do not accumulate); the autopilot
turns onto it and flies it straight for the rest of the step. Searcher positions are sampled at
`detection_hz` (1 Hz by default) and the guards run at every sample; the true-course commands
are re-derived every 10 s and whenever a heading changes.

UFV and detection: the kinematic world's kernel (`physics.step_flown`) closes every step from the
tracks the aircraft flew (positions sampled at `detection_hz`, 1 Hz by default, joined by straight
lines), so the UFV re-steers at the same instant as in the kinematic world and `detection.rule`
means the same in both: with `simultaneous` the UFV re-steers at the start of the step from the
searchers' positions then and a detection is the first instant the simultaneous distance falls to
the radius; with `paper` the UFV re-steers at the end of the step from the searchers' new positions
and the paper's point (or swept) checks apply to the JSBSim positions.

For callers that fly the aircraft in smaller pieces (MAVLink GUIDED mode, live display):
  * `advance(seconds)` flies every running episode for whole samples (1/detection_hz; raise
    detection_hz for finer pieces, e.g. 4 Hz telemetry); a decision step closes
    (UFV move, detection, outcome) whenever 0.1 h of flight has accumulated. `step` = apply the
    actions, then `advance` to the end of the step.
  * `set_course(b, i, course_true_deg)` hands a true course to searcher i of episode b; it is
    turned into the plane heading at the aircraft's present position and held from then on.
  * `flight_state(b, i)` returns lat/lon/alt, TAS, ground speed, true track, roll/pitch/yaw,
    climb rate, plane x/y and heading.
  * `on_sample`, if set, is called with the world after every sample (flight logs).
While a step is open, `truth` shows the searchers where they are and the UFV at its last
decision point (its next leg is known only when the step closes).

Operating conditions (mission sections weather, comms, attrition; draws from `world/chance`):
  * wind: each episode's steady wind (`wind_from: random` draws its direction per episode), ramped in
    over a pre-roll before time 0; the autopilot holds ground track, so the aircraft crab.
  * turbulence: JSBSim's MIL-F-8785C model at the severity of `fdm.MILSPEC`, on from the end of the trim;
    each aircraft's gusts come from its own generator, seeded by `turbulence_seed(seed, episode, searcher)`,
    so an episode flies the same gusts alone, in a batch or on another worker.
  * command loss: a lost command turns the searcher by 0 for the step (it holds its commanded heading).
  * attrition: at the first step start at or after its loss time a searcher is lost (`Truth.searcher_alive`
    False): its aircraft is no longer flown (its position and track freeze) and its actions are ignored.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from aerosurv_fdm.geodesy import LocalFrame, wrap_pi
from aerosurv_fdm.mission import MissionError
from aerosurv_fdm.world import chance, physics
from aerosurv_fdm.world.base import Episodes, Truth
from aerosurv_fdm.world.episodes import counter_uniform, initial_truth, searcher_start, stream_key
from aerosurv_fdm.world.jsbsim.autopilot import Autopilot
from aerosurv_fdm.world.jsbsim.fdm import MILSPEC, AircraftSpec, SearcherFdm
from aerosurv_fdm.world.params import command_ufv, episode_conditions, physics_params

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission


STEER_S = 10.0  # north-rotation update of the course commands: < 0.01 deg change in 10 s of flight
WIND_RAMP_S = 60  # a wind step of ~15 m/s upsets the aircraft; it is ramped in over this pre-roll
TURBULENCE = stream_key("turbulence")
SEED_SLOT = 1 << 40  # the "turbulence" stream's step slot for JSBSim seeds: beyond any step the kinematic draws use


def turbulence_seed(seed: int, index: int, i: int) -> int:
    """The JSBSim random seed of searcher i's aircraft in episode `index` of a run with root `seed`: a draw of
    the "turbulence" stream mapped onto 1 .. 2^31 - 2 (JSBSim's engine takes its seed mod 2^31 - 1, 0 as 1)."""
    u = counter_uniform(np.uint64(seed & 0xFFFFFFFFFFFFFFFF), TURBULENCE, index, SEED_SLOT, i)
    return 1 + int(u * (2**31 - 2))


def _ratio(num: float, den: float, what: str) -> int:
    """num/den as an integer, or a MissionError saying which jsbsim fields disagree."""
    k = round(num / den)
    if k < 1 or abs(k * den - num) > 1e-9 * num:
        raise MissionError(f"jsbsim: {what} must be a whole multiple ({num:g} / {den:g} is not)")
    return k


class JsbsimWorld:
    """B episodes x n JSBSim searchers against the kinematic UFV; see the module docstring."""

    def __init__(self, mission: Mission, radius_km: float | None = None) -> None:
        cfg = mission.jsbsim
        self.mission, self.cfg = mission, cfg
        self.params = physics_params(mission, radius_km)
        self.radius_km = self.params.radius
        self.deltas = np.radians(np.asarray(mission.actions.deltas_deg, dtype=float))
        self.start_xy, self.start_heading = searcher_start(mission)
        self.frame = LocalFrame(cfg.ref_lat_deg, cfg.ref_lon_deg)
        self.spec = AircraftSpec.load(cfg.aircraft)
        self.sample_s = 1.0 / cfg.detection_hz
        self.samples_per_step = _ratio(mission.dt_h * 3600.0, self.sample_s, "dt_h * detection_hz")
        self.ap_every = _ratio(cfg.rate_hz, cfg.autopilot_hz, "rate_hz / autopilot_hz")
        self.ap_per_sample = _ratio(cfg.autopilot_hz, cfg.detection_hz, "autopilot_hz / detection_hz")
        self.tas_ms = mission.searchers.speed_kmh / 3.6
        self.weather, self.command_loss = mission.weather, mission.comms.command_loss
        self.loss_rate_per_step = mission.attrition.rate_per_h * mission.dt_h
        self.steer_every = max(1, round(STEER_S / self.sample_s))
        self.wind_ramp_s = WIND_RAMP_S if self.weather.wind_speed_ms > 0.0 else 0.0
        self.truth: Truth | None = None
        self.on_sample: Callable[[JsbsimWorld], None] | None = None  # called after every sample (logging)

    # -- World protocol ---------------------------------------------------------------------------

    def reset(self, episodes: Episodes) -> Truth:
        """Build and trim B x n aircraft at the start layout; the UFVs at their rim entries."""
        b = len(episodes)
        n = len(self.start_heading)
        back_km = self.tas_ms * self.wind_ramp_s / 1000.0
        h = self.start_heading
        xy = self.start_xy - back_km * np.stack([np.cos(h), np.sin(h)], axis=1)
        lat, lon = self.frame.to_geodetic(xy[:, 0], xy[:, 1])
        course = self.frame.true_course_deg(self.start_heading, lat, lon)
        self.heading_cmd = np.repeat(self.start_heading[None], b, axis=0)
        self.wind_ne = self._winds(episodes)
        self.loss_t = (chance.loss_times(episodes.seed, episodes.index, n, self.loss_rate_per_step)
                       if self.loss_rate_per_step > 0.0 else None)
        self.fdms: list[list[SearcherFdm]] = []
        self.pilots: list[list[Autopilot]] = []
        for e in range(b):
            tag = (f"episode {e} (entry {math.degrees(episodes.entry_angle[e]):.3f} deg, "
                   f"dest {math.degrees(episodes.dest_angle[e]):.3f} deg)")
            row = [self._searcher(f"searcher {i} of {tag}", lat[i], lon[i], course[i]) for i in range(n)]
            if self.weather.turbulence != "none":
                severity, w20_fps = MILSPEC[self.weather.turbulence]
                for i, fdm in enumerate(row):
                    fdm.set_turbulence(severity, w20_fps, turbulence_seed(episodes.seed, int(episodes.index[e]), i))
            self.fdms.append(row)
            self.pilots.append([self._autopilot(f) for f in row])
        self.time_s = 0.0
        self.truth = initial_truth(episodes, self.start_xy, self.start_heading, self.radius_km)
        self.conditions = episode_conditions(self.mission, self.truth)
        self._sense()  # the searchers where their aircraft really are
        self._ramp_wind()
        self._open_step()
        return self.truth

    def step(self, actions: np.ndarray) -> Truth:
        """Turn every running, living searcher by its action's delta (0 if its command is lost), then fly to
        the end of the step."""
        tr = self.truth
        run = tr.running
        turn = np.zeros(tr.searcher_heading.shape)
        turn[run] = self.deltas[np.asarray(actions)[run]]
        if self.command_loss > 0.0:
            lost = chance.lost_commands(tr.seed, tr.episode_index, tr.t, turn.shape[1], self.command_loss)
            turn[lost] = 0.0
        move = run[:, None] & tr.searcher_alive
        self.heading_cmd[move] = wrap_pi(self.heading_cmd[move] + turn[move])
        self._sense()
        self.advance((self.samples_per_step - self.sample_k) * self.sample_s)
        return tr

    def command_ufv(self, headings: np.ndarray) -> None:
        """Each episode's UFV flies heading (B,) rad from the next step close on; NaN rows: the force law
        (`params.command_ufv`, as in the kinematic world)."""
        command_ufv(self.conditions, headings)

    # -- finer-grained control (MAVLink, live flying) ----------------------------------------------

    def advance(self, seconds: float) -> Truth:
        """Fly every running episode for `seconds` (whole samples), closing decision steps on the way."""
        samples = round(seconds / self.sample_s)
        if abs(samples * self.sample_s - seconds) > 1e-9:
            raise ValueError(f"advance({seconds:g} s): not a whole number of {self.sample_s:g} s samples "
                             "(raise jsbsim.detection_hz for finer steps)")
        for _ in range(samples):
            if not self.truth.running.any():
                break
            self._fly_sample()
            self.time_s += self.sample_s
            self.sample_k += 1
            self._sense(steer=self.sample_k % self.steer_every == 0 or self.sample_k == self.samples_per_step)
            self._record()
            if self.on_sample is not None:
                self.on_sample(self)
            if self.sample_k == self.samples_per_step:
                self._close_step()
                self._open_step()
        return self.truth

    def set_course(self, b: int, i: int, course_true_deg: float) -> None:
        """Command searcher i of episode b onto a true course, held as a straight plane line from here."""
        s = self.fdms[b][i].props
        lat, lon = s.lat.get_double_value(), s.lon.get_double_value()
        self.heading_cmd[b, i] = self.frame.plane_heading(course_true_deg, lat, lon)
        self._sense()

    def set_bank_limit(self, b: int, i: int, bank_deg: float) -> None:
        """The bank limit of searcher i's autopilot in episode b from now on (an operator's ROLL_LIMIT_DEG)."""
        self.pilots[b][i].bank_limit = math.radians(bank_deg)

    def flight_state(self, b: int, i: int) -> dict[str, float]:
        """The aircraft's state (SI, degrees) plus its plane position (km) and heading (rad)."""
        state = self.fdms[b][i].state()
        state["x_km"], state["y_km"] = (float(v) for v in self.truth.searcher_xy[b, i])
        state["heading_rad"] = float(self.truth.searcher_heading[b, i])
        state["heading_cmd_rad"] = float(self.heading_cmd[b, i])
        return state

    # -- internals ---------------------------------------------------------------------------------

    def _searcher(self, label: str, lat: float, lon: float, course_deg: float) -> SearcherFdm:
        cfg = self.cfg
        return SearcherFdm(self.spec, label, rate_hz=cfg.rate_hz, lat_deg=lat, lon_deg=lon,
                           alt_m=cfg.altitude_m, course_deg=course_deg, tas_ms=self.tas_ms)

    def _autopilot(self, fdm: SearcherFdm) -> Autopilot:
        cfg = self.cfg
        return Autopilot(fdm, dt=self.ap_every / cfg.rate_hz, alt_m=cfg.altitude_m, tas_ms=self.tas_ms,
                         bank_limit_deg=cfg.bank_limit_deg, bank_slew_deg_s=cfg.bank_slew_deg_s,
                         speed_priority=self.weather.turbulence != "none")

    def _sense(self, steer: bool = True) -> None:
        """Read every running aircraft's position into the truth (plane km); with `steer` also its track
        (math angle) and re-derive its true-course command from the plane heading (north rotation)."""
        tr = self.truth
        for e in np.flatnonzero(tr.running):
            ll = np.array([(f.props.lat.get_double_value(), f.props.lon.get_double_value(),
                            math.degrees(f.props.track.get_double_value())) for f in self.fdms[e]])
            x, y = self.frame.to_plane(ll[:, 0], ll[:, 1])
            tr.searcher_xy[e, :, 0], tr.searcher_xy[e, :, 1] = x, y
            if steer:
                tr.searcher_heading[e] = self.frame.plane_heading(ll[:, 2], ll[:, 0], ll[:, 1])
                course = np.radians(self.frame.true_course_deg(self.heading_cmd[e], ll[:, 0], ll[:, 1]))
                for pilot, c in zip(self.pilots[e], course):
                    pilot.set_course(float(c))

    def _winds(self, episodes: Episodes) -> list[tuple[float, float]]:
        """Each episode's steady wind (north, east) m/s: where it blows to, from the episode's direction."""
        speed = self.weather.wind_speed_ms
        wind_to = [float(f) + math.pi for f in chance.wind_from_rad(self.weather, episodes.seed, episodes.index)]
        return [(speed * math.cos(to), speed * math.sin(to)) for to in wind_to]

    def _ramp_wind(self) -> None:
        """Pre-roll: the aircraft start `wind_ramp_s` up-track of their start points and fly there while
        the wind ramps from zero, so that episode time 0 finds them at their start, settled in the wind."""
        steps = round(self.wind_ramp_s / self.sample_s)
        for k in range(1, steps + 1):
            for (north, east), row in zip(self.wind_ne, self.fdms):
                for fdm in row:
                    fdm.set_wind(north * k / steps, east * k / steps)
            self._fly_sample()
            self._sense()

    def _fly_sample(self) -> None:
        """One sample period of flight for every running aircraft, then the guards."""
        every, cycles = self.ap_every, self.ap_per_sample
        alive = self.truth.searcher_alive
        for e in np.flatnonzero(self.truth.running):
            for i, (fdm, pilot) in enumerate(zip(self.fdms[e], self.pilots[e])):
                if not alive[e, i]:
                    continue  # a lost searcher's aircraft is no longer flown: it stays where it was lost
                run, update = fdm.exec.run, pilot.update
                for _ in range(cycles):
                    update()
                    for _ in range(every):
                        run()
                fdm.check()

    def _open_step(self) -> None:
        """A new decision step: the searchers whose loss time has come are lost (attrition)."""
        if self.loss_t is not None:
            tr = self.truth
            tr.searcher_alive &= ~(tr.running[:, None] & (tr.t[:, None] >= self.loss_t))
        self.sample_k = 0
        self.track = [self.truth.searcher_xy.copy()]

    def _record(self) -> None:
        self.track.append(self.truth.searcher_xy.copy())

    def _close_step(self) -> None:
        """The UFV's leg, detection and the outcome of the step: the kinematic world's own kernel
        (`physics.step_flown`), given the tracks the aircraft flew, sampled at detection_hz."""
        tr = self.truth
        track_xy = np.ascontiguousarray(np.stack(self.track).transpose(1, 2, 0, 3))  # (B, n, S+1, 2)
        b, n, m = track_xy.shape[:3]
        track_t = np.broadcast_to(np.arange(m) / (m - 1), (b, n, m))
        physics.step_flown(np.ascontiguousarray(track_t), track_xy, np.full((b, n), m, dtype=np.int64),
                           np.ascontiguousarray(tr.searcher_heading), tr.searcher_xy, tr.searcher_heading,
                           tr.ufv_xy, tr.ufv_heading, tr.dest_xy, tr.t, tr.outcome, self.params, self.conditions)
