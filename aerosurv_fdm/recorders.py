"""What a JSBSim flight leaves behind besides its outcome, collected by evaluate()'s per-step hook.

Why: `aerosurv fly` logs every sample of every aircraft and the backend comparison needs every
decision (where a searcher was, what it was told, where it ended). Both are step hooks that run
wherever the episode runs (in-process or on a Ray worker) and hand back one item per episode, so
the episode loop stays evaluate()'s own.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from aerosurv_fdm.world.base import Outcome

if TYPE_CHECKING:
    from aerosurv_fdm.world.base import Truth
    from aerosurv_fdm.world.jsbsim.world import JsbsimWorld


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
