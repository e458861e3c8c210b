"""The sentinel's radar: the UFV track every policy observes, built from the truth by `mission.sensing`.

Why: the truth decides detections and outcomes, but a real sentinel reports the target late, noisily and
not at every scan. The track is one picture per episode (batch row), the same for every searcher, and a pure
function of the episode's truth history and its seeded draws, so evaluate, the env, the learners' loops and
the MAVLink pilot see the same picture of the same episode however it is batched.

How a track evolves (one row, decision step t):

- a scan happens at every step with t % radar_period_steps == 0 and succeeds with probability radar_pd
  (`counter_uniform` on the "radar" stream, keyed by the run's root seed, the episode number and t, item 0);
- a successful scan reports the TRUE UFV position and heading of step max(t - radar_latency_steps, 0), plus
  Gaussian errors of radar_sigma_km per axis and radar_heading_sigma_deg (Box-Muller from items 1, 2 for the
  position, 3, 4 for the heading);
- the first report, at t = 0, always arrives: the episode starts from the cue that the UFV entered the area;
- between successful reports the track is PROPAGATED: the last reported position moved on along the last
  reported heading at the UFV's published speed, (t - t_report) steps. Held (the last report left where it
  was) is the alternative rejected here: a UFV flies on at a known speed, so a held track lags it by a step
  length (45 km at 450 km/h, close to the detection radius) per missed scan, a bias any tracker removes by
  dead reckoning; propagation leaves only the error of the turns the UFV made since.

Latency delays the reports only; it is not compensated (the picture is that many steps old, as the mission
says). The history of true positions is a ring of radar_latency_steps + 1 steps per row; a row starts again
wherever t == 0, and observing twice at the same t gives the same picture. A step that was never observed
(a decision a MAVLink pilot missed) is filled with the last truth the radar saw.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numba
import numpy as np

from aerosurv_fdm.geodesy import wrap_pi
from aerosurv_fdm.world.episodes import counter_uniform, stream_key

if TYPE_CHECKING:
    from aerosurv_fdm.conditions import SensingConfig

RADAR = stream_key("radar")
SCAN, NOISE_X, NOISE_Y, NOISE_H1, NOISE_H2 = 0, 1, 2, 3, 4  # item numbers of a step's draws


class Radar(NamedTuple):
    """`mission.sensing` as compiled kernels read it (angles in rad, distances in km, times in steps)."""

    active: bool  # any radar knob off its neutral value; else the sentinel reads the truth itself
    pd: float  # probability that a scan updates the track
    sigma: float  # 1-sigma position error per axis, km
    heading_sigma: float  # 1-sigma heading error, rad
    period: int  # a scan every `period` steps
    latency: int  # a report is the truth of this many steps earlier
    speed: float  # km per step the track is propagated: the UFV's published speed


def radar_of(sensing: SensingConfig, ufv_step_km: float) -> Radar:
    """The record of a mission's sensing section; `ufv_step_km` is the UFV's km per decision step."""
    s = sensing
    active = (s.radar_pd < 1.0 or s.radar_sigma_km > 0.0 or s.radar_heading_sigma_deg > 0.0
              or s.radar_period_steps > 1 or s.radar_latency_steps > 0)
    return Radar(bool(active), float(s.radar_pd), float(s.radar_sigma_km), math.radians(s.radar_heading_sigma_deg),
                 int(s.radar_period_steps), int(s.radar_latency_steps), float(ufv_step_km))


CALM = Radar(False, 1.0, 0.0, 0.0, 1, 0, 0.0)  # the perfect, instant sentinel


class Track(NamedTuple):
    """Every row's radar memory and its current picture (B rows, H = latency + 1 history slots)."""

    hist_xy: np.ndarray  # (B, H, 2) true UFV positions, slot t % H holds step t
    hist_h: np.ndarray  # (B, H) true UFV headings
    seen: np.ndarray  # (B,) int64 last step recorded in the history
    report_xy: np.ndarray  # (B, 2) last successful report
    report_h: np.ndarray  # (B,)
    report_t: np.ndarray  # (B,) int64 the step it arrived
    xy: np.ndarray  # (B, 2) the picture at the row's current step
    h: np.ndarray  # (B,)


@numba.njit(cache=True)
def new_track(rows: int, latency: int) -> Track:
    """A track for `rows` episodes, each initialised at its first step t == 0."""
    h = latency + 1
    return Track(np.zeros((rows, h, 2)), np.zeros((rows, h)), np.zeros(rows, np.int64), np.zeros((rows, 2)),
                 np.zeros(rows), np.zeros(rows, np.int64), np.zeros((rows, 2)), np.zeros(rows))


@numba.njit(cache=True)
def _gauss(seed: np.uint64, index: int, t: int, item: int) -> tuple[float, float]:
    """Two independent standard normals from items `item`, `item` + 1 of step t (Box-Muller)."""
    r = math.sqrt(-2.0 * math.log1p(-counter_uniform(seed, RADAR, index, t, item)))
    a = 2.0 * math.pi * counter_uniform(seed, RADAR, index, t, item + 1)
    return r * math.cos(a), r * math.sin(a)


@numba.njit(cache=True)
def _report(radar: Radar, tr: Track, b: int, seed: np.uint64, index: int, t: int) -> None:
    src = max(t - radar.latency, 0) % tr.hist_h.shape[1]
    x, y, h = tr.hist_xy[b, src, 0], tr.hist_xy[b, src, 1], tr.hist_h[b, src]
    if radar.sigma > 0.0:
        zx, zy = _gauss(seed, index, t, NOISE_X)
        x, y = x + radar.sigma * zx, y + radar.sigma * zy
    if radar.heading_sigma > 0.0:
        h = wrap_pi(h + radar.heading_sigma * _gauss(seed, index, t, NOISE_H1)[0])
    tr.report_xy[b, 0], tr.report_xy[b, 1], tr.report_h[b], tr.report_t[b] = x, y, h, t


@numba.njit(cache=True)
def _sense_row(radar: Radar, tr: Track, b: int, seed: np.uint64, index: int, t: int, ux: float, uy: float,
               uh: float) -> None:
    slots = tr.hist_h.shape[1]
    if t == 0:
        for k in range(slots):
            tr.hist_xy[b, k, 0], tr.hist_xy[b, k, 1], tr.hist_h[b, k] = ux, uy, uh
    else:
        last = tr.seen[b] % slots
        for s in range(max(tr.seen[b] + 1, t - slots + 1), t):  # steps never observed: the last truth seen
            tr.hist_xy[b, s % slots, 0], tr.hist_xy[b, s % slots, 1] = tr.hist_xy[b, last, 0], tr.hist_xy[b, last, 1]
            tr.hist_h[b, s % slots] = tr.hist_h[b, last]
        k = t % slots
        tr.hist_xy[b, k, 0], tr.hist_xy[b, k, 1], tr.hist_h[b, k] = ux, uy, uh
    tr.seen[b] = t
    if t == 0 or (t % radar.period == 0 and (radar.pd >= 1.0 or counter_uniform(seed, RADAR, index, t, SCAN)
                                             < radar.pd)):
        _report(radar, tr, b, seed, index, t)
    age = t - tr.report_t[b]
    h = tr.report_h[b]
    tr.xy[b, 0], tr.xy[b, 1], tr.h[b] = tr.report_xy[b, 0], tr.report_xy[b, 1], h
    if age > 0:
        tr.xy[b, 0] += age * radar.speed * math.cos(h)
        tr.xy[b, 1] += age * radar.speed * math.sin(h)


@numba.njit(cache=True)
def picture_age(radar: Radar, tr: Track, b: int, t: int) -> int:
    """Steps between row b's step t and the true step its picture shows: the steps since the last successful
    scan plus the latency (a report before step `latency` shows step 0); 0 for the neutral radar, whose
    picture is the truth of step t. Read after `sense_into` has advanced the row to t."""
    if not radar.active:
        return 0
    return t - max(tr.report_t[b] - radar.latency, 0)


@numba.njit(cache=True)
def sense_into(radar: Radar, tr: Track, seed: np.uint64, index: np.ndarray, t: np.ndarray, uxy: np.ndarray,
               uh: np.ndarray, outcome: np.ndarray, ended: bool) -> None:
    """Advance every row to its step t[b] and write its picture into tr.xy, tr.h; rows whose episode has
    ended are skipped unless `ended` (the env's last observation)."""
    for b in range(uh.shape[0]):
        if ended or outcome[b] == 0:
            _sense_row(radar, tr, b, seed, index[b], t[b], uxy[b, 0], uxy[b, 1], uh[b])
