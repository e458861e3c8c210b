"""What a flight leaves behind besides its outcome, collected by evaluate()'s per-step hook, and its CSV logs.

Why: `aerosurv fly` logs every sample of every aircraft (JSBSim) or every decision point (kinematic) and
the backend comparison needs every decision (where a searcher was, what it was told, where it ended).
They are step hooks that run wherever the episode runs (in-process or on a Ray worker) and hand back one
item per episode, so the episode loop stays evaluate()'s own. `FlightRecorder` collects the same rows
from a MAVLink flight, through the fleet's hooks.
"""

from __future__ import annotations

import csv
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from aerosurv_fdm.world.base import Outcome

if TYPE_CHECKING:
    from aerosurv_fdm.mavlink.flight import Flight
    from aerosurv_fdm.world.base import Truth
    from aerosurv_fdm.world.jsbsim.world import JsbsimWorld

CSV_FIELDS = ("t_s", "lat_deg", "lon_deg", "alt_m", "tas_ms", "track_true_deg", "roll_deg", "x_km", "y_km")


def write_csv(path: Path, rows: list[dict]) -> None:
    """One searcher's log: a row per sample (JSBSim) or decision point (kinematic)."""
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CSV_FIELDS)
        for r in rows:
            w.writerow([f"{r[k]:.7f}" if k in ("lat_deg", "lon_deg") else f"{r[k]:.3f}" for k in CSV_FIELDS])


class FlightLog:
    """Per episode: for each searcher the list of `flight_state` rows (with `t_s`) at every sample."""

    def __init__(self) -> None:
        self._done: list[list[list[dict[str, float]]]] = []
        self._batch: list[list[list[dict[str, float]]]] = []

    def __call__(self, lo: int, world: JsbsimWorld, truth: Truth, actions: np.ndarray | None) -> None:
        if actions is None:  # a new batch: log its start, then every sample the world flies
            self._done += self._batch
            self._batch = [[[] for _ in range(truth.searcher_xy.shape[1])] for _ in range(len(truth.t))]
            self._sample(world)
            world.on_sample = self._sample

    def _sample(self, world: JsbsimWorld) -> None:
        for b in np.flatnonzero(world.truth.running):
            for i, rows in enumerate(self._batch[b]):
                state = world.flight_state(b, i)
                state["t_s"] = world.time_s
                rows.append(state)

    def episodes(self) -> list[list[list[dict[str, float]]]]:
        return self._done + self._batch


class DecisionLog:
    """Per episode: every decision flown for a whole step as {xy0, h0 (commanded heading before it), a,
    xy1} per-searcher arrays, and the simulated seconds flown (`sim_s`). A step a detection ended is left
    out: its truth holds the searchers where they were at the detection's instant, not at the step's end."""

    def __init__(self) -> None:
        self._done: list[dict[str, Any]] = []
        self._batch: list[dict[str, Any]] = []
        self._before: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def __call__(self, lo: int, world: JsbsimWorld, truth: Truth, actions: np.ndarray | None) -> None:
        if actions is None:
            self._done += self._batch
            self._batch = [{"decisions": [], "sim_s": 0.0} for _ in range(len(truth.t))]
        else:
            xy0, h0, running = self._before
            for b in np.flatnonzero(running):
                if truth.outcome[b] != Outcome.SUCCESS:
                    self._batch[b]["decisions"].append({"xy0": xy0[b], "h0": h0[b], "a": actions[b].copy(),
                                                        "xy1": truth.searcher_xy[b].copy()})
                self._batch[b]["sim_s"] = world.time_s
        self._before = (truth.searcher_xy.copy(), world.heading_cmd.copy(), truth.running.copy())

    def episodes(self) -> list[dict[str, Any]]:
        return self._done + self._batch


class DecisionTrack:
    """Per episode: searcher positions (T+1, n, 2) and headings (T+1, n), UFV positions (T+1, 2) at every
    decision point (the kinematic world's whole flight; `flightfiles.build` re-flies the legs between)."""

    def __init__(self) -> None:
        self._done: list[dict[str, np.ndarray]] = []
        self._batch: list[dict[str, list]] = []

    def __call__(self, lo: int, world: Any, truth: Truth, actions: np.ndarray | None) -> None:
        if actions is None:
            self._done += [self._pack(e) for e in self._batch]
            self._batch = [{"searcher_xy": [], "searcher_heading": [], "ufv_xy": []} for _ in range(len(truth.t))]
            running = np.ones(len(truth.t), bool)
        else:
            running = self._running
        for b in np.flatnonzero(running):
            ep = self._batch[b]
            ep["searcher_xy"].append(truth.searcher_xy[b].copy())
            ep["searcher_heading"].append(truth.searcher_heading[b].copy())
            ep["ufv_xy"].append(truth.ufv_xy[b].copy())
        self._running = truth.running.copy()

    @staticmethod
    def _pack(ep: dict[str, list]) -> dict[str, np.ndarray]:
        return {k: np.array(v) for k, v in ep.items()}

    def episodes(self) -> list[dict[str, np.ndarray]]:
        return self._done + [self._pack(e) for e in self._batch]


class FlightRecorder:
    """A MAVLink flight's episode as plain `fly` logs it: every searcher's rows (every JSBSim sample, or every
    kinematic decision point), and the searchers' headings and the UFV at each decision point."""

    def __init__(self, backend: str) -> None:
        self.backend = backend
        self.rows: list[list[dict[str, float]]] = []
        self.ufv: list[np.ndarray] = []
        self.headings: list[np.ndarray] = []
        self.xy: list[np.ndarray] = []
        self.entry_dest: tuple[np.ndarray, np.ndarray] | None = None

    def attach(self, flight: Flight) -> None:
        if self.backend == "jsbsim":
            flight.world.on_sample = self._sample

    def _sample(self, world: JsbsimWorld) -> None:
        for i, rows in enumerate(self.rows):
            rows.append(world.flight_state(0, i) | {"t_s": world.time_s})

    def decision(self, flight: Flight) -> None:
        tr = flight.truth
        t = int(tr.t[0])
        if t == 0:
            self.rows = [[] for _ in range(tr.searcher_xy.shape[1])]
            self.ufv, self.headings, self.xy = [], [], []
            self.entry_dest = (tr.entry_xy[0].copy(), tr.dest_xy[0].copy())
            if self.backend == "jsbsim":
                self._sample(flight.world)
        self.ufv.append(tr.ufv_xy[0].copy())
        self.xy.append(tr.searcher_xy[0].copy())
        self.headings.append(tr.searcher_heading[0].copy())
        if self.backend != "jsbsim":
            for i, st in enumerate(flight.searchers()):
                x, y = tr.searcher_xy[0, i]
                self.rows[i].append(dict(t_s=t * flight.dt_s, lat_deg=st.lat_deg, lon_deg=st.lon_deg, alt_m=st.alt_m,
                                         tas_ms=st.groundspeed_ms, track_true_deg=st.course_deg, roll_deg=0.0,
                                         x_km=float(x), y_km=float(y)))
