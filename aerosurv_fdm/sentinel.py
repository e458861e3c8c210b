"""The sentinel: the world's truth turned into each searcher's normalised state.

Why: it is the seam between worlds and learners. Condition 1 gives (d_s, theta_s, phi_s);
condition 2 adds (d_sj, theta_sj) of the other searchers in cyclic order i+1, i+2, ... so
the searchers are interchangeable and one network serves them all (the layout, entry by entry, is
`state_size`'s docstring). Distances are divided by a fixed scale (600 km, also in smaller areas, so a
small area's states are a subset of the large one's) and clipped to [0, 1]; angles are wrapped to
[-pi, pi) and mapped to [0, 1).

The UFV entries are the radar's picture (`radar.py`, from `mission.sensing`), relative to each searcher's
true position and heading; with the neutral sensing settings that picture is the truth itself, read
directly. A `Sentinel` keeps one radar track per batch row, so observe every step of an episode, in order.

`state.observation: rich` appends entries after the paper's (which stay entry for entry what they are): what
a team cannot rebuild from the paper's state although a real crew knows it (teammates' headings, where the
area's rim is, the time left, how stale the radar picture is). The default, `paper`, computes exactly the
paper's state, as before.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numba
import numpy as np

from aerosurv_fdm.geodesy import wrap_pi
from aerosurv_fdm.radar import CALM, Radar, Track, new_track, picture_age, radar_of, sense_into
from aerosurv_fdm.world.base import Truth

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission

UFV_DISTANCE = 0  # index of d_s in a searcher's state
UFV_BEARING = 1  # index of theta_s
UFV_HEADING = 2  # index of phi_s
OWN_SIZE = 3  # entries of the searcher's own view: the whole state under condition 1
LOST_DISTANCE, LOST_BEARING = 1.0, 0.5  # how a lost teammate reads: beyond the distance scale, dead ahead
LOST_HEADING = 0.5  # rich: a lost teammate's relative heading reads "the same heading" (no direction)
CENTRE_DISTANCE, CENTRE_BEARING, ELAPSED, TRACK_AGE = range(4)  # rich: offsets of the last RICH_GLOBAL entries
RICH_GLOBAL = 4
AGE_CAP = 10  # rich: steps of radar-track age at which TRACK_AGE saturates at 1


def paper_size(condition: int, n_searchers: int) -> int:
    """Entries of the paper's state: OWN_SIZE, or OWN_SIZE + 2 (n - 1) under condition 2."""
    return OWN_SIZE if condition == 1 else OWN_SIZE + 2 * (n_searchers - 1)


def state_size(condition: int, n_searchers: int, observation: str = "paper") -> int:
    """Entries of one searcher's state vector: `paper_size`, plus (n - 1 under condition 2, else 0) +
    RICH_GLOBAL with the rich observation.

    The state of searcher i, every entry in [0, 1] (a distance d as min(d / distance scale, 1), an angle a
    as (wrap_pi(a) + pi) / 2 pi, so 0.5 is "dead ahead" or "the same heading"):

    - UFV_DISTANCE (0), d_s: distance from searcher i to the UFV;
    - UFV_BEARING (1), theta_s: bearing of the UFV from searcher i, relative to i's heading;
    - UFV_HEADING (2), phi_s: the UFV's heading relative to i's heading;
    - condition 2 only, for k = 0 .. n - 2 and searcher j = (i + 1 + k) mod n: OWN_SIZE + 2k, d_sj, the
      distance from i to j; OWN_SIZE + 2k + 1, theta_sj, the bearing of j from i relative to i's heading.

    Lost searchers (`Truth.searcher_alive` False, attrition) keep the layout: a lost teammate j reads
    d_sj = LOST_DISTANCE (1.0, as far as the scale can tell: nobody to team up with) and theta_sj =
    LOST_BEARING (0.5, dead ahead, so the entry carries no direction), and a lost searcher's own state is
    all zeros (its actions are ignored; zeros are also what an ended episode reads).

    `observation: rich` appends, after these P = `paper_size` entries (J = n - 1 under condition 2, else 0):

    - for k = 0 .. J - 1 and j as above: P + k, the heading of j relative to i's heading (a lost j reads
      LOST_HEADING, 0.5);
    - P + J + CENTRE_DISTANCE, i's distance from the area centre over the area radius (clipped to 1);
    - P + J + CENTRE_BEARING, the bearing of the area centre from i, relative to i's heading;
    - P + J + ELAPSED, the decision steps taken over failures.t_max (clipped to 1);
    - P + J + TRACK_AGE, the radar picture's age (`radar.picture_age`: steps since the scan whose report it
      is, plus the latency) over AGE_CAP, clipped to 1; always 0 with the neutral sensing settings.
    """
    rich = observation == "rich"
    mates = n_searchers - 1 if condition == 2 else 0
    return paper_size(condition, n_searchers) + (mates + RICH_GLOBAL if rich else 0)


@numba.njit(cache=True)
def _angle01(a: float) -> float:
    return (wrap_pi(a) + math.pi) / (2.0 * math.pi)


@numba.njit(cache=True)
def _dist01(d: float, scale: float) -> float:
    return min(d / scale, 1.0)


@numba.njit(cache=True)
def _observe_one(sxy: np.ndarray, sh: np.ndarray, alive: np.ndarray, ux: float, uy: float, uh: float,
                 scale: float, out: np.ndarray) -> None:
    """One episode: sxy (n, 2), sh (n,), alive (n,) -> out (n, k)."""
    n = sxy.shape[0]
    others = (out.shape[1] - OWN_SIZE) // 2
    for i in range(n):
        if not alive[i]:
            out[i, :] = 0.0
            continue
        x, y, h = sxy[i, 0], sxy[i, 1], sh[i]
        dx, dy = ux - x, uy - y
        out[i, UFV_DISTANCE] = _dist01(math.hypot(dx, dy), scale)
        out[i, UFV_BEARING] = _angle01(math.atan2(dy, dx) - h)
        out[i, UFV_HEADING] = _angle01(uh - h)
        for j in range(others):
            o = (i + 1 + j) % n
            if not alive[o]:
                out[i, OWN_SIZE + 2 * j], out[i, OWN_SIZE + 2 * j + 1] = LOST_DISTANCE, LOST_BEARING
                continue
            ox, oy = sxy[o, 0] - x, sxy[o, 1] - y
            out[i, OWN_SIZE + 2 * j] = _dist01(math.hypot(ox, oy), scale)
            out[i, OWN_SIZE + 2 * j + 1] = _angle01(math.atan2(oy, ox) - h)


@numba.njit(cache=True)
def observe_into(sxy: np.ndarray, sh: np.ndarray, alive: np.ndarray, uxy: np.ndarray, uh: np.ndarray,
                 outcome: np.ndarray, ended: bool, scale: float, out: np.ndarray) -> None:
    """Fill out (B, n, k) with every searcher's state; k = OWN_SIZE gives condition 1 (`state_size`).

    Episodes that have ended are skipped (a large batch is mostly finished late on) unless `ended`.
    """
    for b in range(sxy.shape[0]):
        if ended or outcome[b] == 0:
            _observe_one(sxy[b], sh[b], alive[b], uxy[b, 0], uxy[b, 1], uh[b], scale, out[b])


@numba.njit(cache=True)
def observe_sensed_into(radar: Radar, track: Track, seed: np.uint64, index: np.ndarray, t: np.ndarray,
                        sxy: np.ndarray, sh: np.ndarray, alive: np.ndarray, uxy: np.ndarray, uh: np.ndarray,
                        outcome: np.ndarray, ended: bool, scale: float, out: np.ndarray) -> None:
    """As `observe_into`, with the UFV as the radar sees it: `track` advances to each row's step t[b]
    (every row of `track` is an episode of the batch; a neutral `radar` reads the truth)."""
    if radar.active:
        sense_into(radar, track, seed, index, t, uxy, uh, outcome, ended)
        observe_into(sxy, sh, alive, track.xy, track.h, outcome, ended, scale, out)
    else:
        observe_into(sxy, sh, alive, uxy, uh, outcome, ended, scale, out)


@numba.njit(cache=True)
def rich_into(radar: Radar, track: Track, t: np.ndarray, sxy: np.ndarray, sh: np.ndarray, alive: np.ndarray,
              outcome: np.ndarray, ended: bool, radius: float, t_max: int, out: np.ndarray) -> None:
    """Fill out (B, n, J + RICH_GLOBAL) with the rich entries after the paper's (`state_size`); `track` is the
    radar's after this step's `observe_sensed_into`. Rows skipped as there; lost searchers read zeros."""
    n, mates = sxy.shape[1], out.shape[2] - RICH_GLOBAL
    for b in range(sxy.shape[0]):
        if not (ended or outcome[b] == 0):
            continue
        age = min(picture_age(radar, track, b, t[b]) / AGE_CAP, 1.0)
        for i in range(n):
            if not alive[b, i]:
                continue
            x, y, h = sxy[b, i, 0], sxy[b, i, 1], sh[b, i]
            for k in range(mates):
                o = (i + 1 + k) % n
                out[b, i, k] = _angle01(sh[b, o] - h) if alive[b, o] else LOST_HEADING
            out[b, i, mates + CENTRE_DISTANCE] = _dist01(math.hypot(x, y), radius)
            out[b, i, mates + CENTRE_BEARING] = _angle01(math.atan2(-y, -x) - h)
            out[b, i, mates + ELAPSED] = min(t[b] / t_max, 1.0)
            out[b, i, mates + TRACK_AGE] = age


class Sentinel:
    """Observes a batch of truths for one state condition, through one radar track per batch row.

    The track of a row starts again wherever truth.t is 0, so one sentinel serves batch after batch
    (a new track is made when the batch size changes); observing twice at the same step gives the same states.
    """

    def __init__(self, condition: int, n_searchers: int, distance_scale_km: float, radar: Radar = CALM,
                 observation: str = "paper", t_max: int = 50) -> None:
        self.size = state_size(condition, n_searchers, observation)
        self.paper = paper_size(condition, n_searchers)
        self.scale = distance_scale_km
        self.radar = radar
        self.t_max = t_max  # the ELAPSED entry's scale (rich only)
        self.track = new_track(0, radar.latency)  # the radar's memory and picture of the last observation

    def observe(self, truth: Truth, ended: bool = False) -> np.ndarray:
        """States (B, n, k) in [0, 1]; zeros for episodes that have ended, unless `ended` (the env's last
        observation of an episode)."""
        b, n = truth.searcher_heading.shape
        out = np.zeros((b, n, self.paper))
        if self.track.h.shape[0] != b:
            self.track = new_track(b, self.radar.latency)
        observe_sensed_into(self.radar, self.track, np.uint64(truth.seed & 0xFFFFFFFFFFFFFFFF), truth.episode_index,
                            truth.t, truth.searcher_xy, truth.searcher_heading, truth.searcher_alive, truth.ufv_xy,
                            truth.ufv_heading, truth.outcome, ended, self.scale, out)
        if self.size == self.paper:
            return out
        extra = np.zeros((b, n, self.size - self.paper))
        rich_into(self.radar, self.track, truth.t, truth.searcher_xy, truth.searcher_heading, truth.searcher_alive,
                  truth.outcome, ended, float(truth.radius_km), int(self.t_max), extra)
        return np.concatenate((out, extra), axis=2)

    def geometry(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(d_s km, theta_s rad, phi_s rad) back from states: what a baseline policy may know."""
        return (states[..., UFV_DISTANCE] * self.scale, states[..., UFV_BEARING] * 2 * np.pi - np.pi,
                states[..., UFV_HEADING] * 2 * np.pi - np.pi)

    @classmethod
    def for_mission(cls, mission: Mission, ufv_step_km: float | None = None) -> Sentinel:
        """The mission's sentinel; `ufv_step_km` overrides the UFV speed the radar propagates at (km per step,
        a curriculum stage's), else the mission's ufv.speed_kmh * dt_h."""
        step = mission.ufv.speed_kmh * mission.dt_h if ufv_step_km is None else ufv_step_km
        return cls(mission.state.condition, mission.searchers.count, mission.state.distance_scale_km,
                   radar_of(mission.sensing, step), mission.state.observation, mission.failures.t_max)
