"""What a learned evader (the UFV as an agent) sees, and what it may do.

Why these: the issue asks for the information the paper's force law has, so the evader observes its
destination, its own place in the area (the force law never leaves by choice; the learner must see the
rim to avoid it) and the live searchers within the repulsion range (`PhysicsParams.dth2`, Eq. 7's range:
200 km in the paper missions), each as a position relative to the UFV. Everything is in a
destination-aligned frame (x along the bearing to the destination, y to its left), so one geometry reads
the same wherever in the area it happens. The searchers also carry their heading in that frame: the
force law of the paper rule re-steers after the searchers' move of the step, which a learner deciding
at the step's start cannot see, and their headings are the nearest memoryless stand-in for it.

Layout of one observation (`SIZE` floats): [distance to the destination / area diameter, the UFV's
position from the area centre / radius (x, y in the frame), 1 - |UFV| / radius (margin to the rim),
t / t_max], then `SLOTS` searcher slots sorted by range, nearest first, each [dx / dth2, dy / dth2,
range / dth2, cos, sin of its heading in the frame, 1]; an empty slot (nobody else in range, a lost
searcher, a team smaller than SLOTS) is all zeros. Teams larger than SLOTS: the nearest SLOTS are seen.

Action: one of `OFFSETS_DEG` relative to the bearing of the destination, flown at the UFV's speed. The
force-law UFV turns instantly (it may reverse in one step), so the evader has no turn limit either: any
offset, any step. The rule "destination within one step: straight onto it, arrived" stays the world's.
"""

from __future__ import annotations

import numpy as np

from aerosurv_fdm.geodesy import wrap_pi
from aerosurv_fdm.world.base import Truth
from aerosurv_fdm.world.params import PhysicsParams

OFFSETS_DEG = (0.0, 30.0, -30.0, 60.0, -60.0, 90.0, -90.0, 120.0, -120.0, 150.0, -150.0)
SLOTS = 8  # searchers seen at most (the paper teams have 3)
HEAD = 5  # destination distance, position x, y, rim margin, time
SLOT = 6  # dx, dy, range, cos, sin heading, present
SIZE = HEAD + SLOTS * SLOT
VERSION = 1  # of this layout and action set: recorded in checkpoints (`interface`)


def interface() -> dict:
    """What an evader's inputs and outputs mean: a checkpoint must match it to be flown."""
    return {"view_version": VERSION, "slots": SLOTS, "offsets_deg": list(OFFSETS_DEG)}


def bearing(truth: Truth) -> np.ndarray:
    """(B,) bearing of each UFV's destination from the UFV, rad (its heading if it stands on it)."""
    d = truth.dest_xy - truth.ufv_xy
    on = (d == 0.0).all(axis=1)
    return np.where(on, truth.ufv_heading, np.arctan2(d[:, 1], d[:, 0]))


def headings(truth: Truth, actions: np.ndarray) -> np.ndarray:
    """(B,) the headings (rad) that action indices (B,) choose."""
    return wrap_pi(bearing(truth) + np.radians(np.asarray(OFFSETS_DEG))[actions])


def observe(truth: Truth, p: PhysicsParams) -> np.ndarray:
    """(B, SIZE) float64 observations of every episode's UFV (see the module docstring)."""
    b = truth.ufv_xy.shape[0]
    h = bearing(truth)
    c, s = np.cos(h), np.sin(h)

    def frame(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        cc, ss = c.reshape(c.shape + (1,) * (x.ndim - 1)), s.reshape(s.shape + (1,) * (x.ndim - 1))
        return x * cc + y * ss, -x * ss + y * cc

    out = np.zeros((b, SIZE))
    u = truth.ufv_xy
    out[:, 0] = np.linalg.norm(truth.dest_xy - u, axis=1) / p.diameter
    out[:, 1], out[:, 2] = frame(u[:, 0] / p.radius, u[:, 1] / p.radius)
    out[:, 3] = 1.0 - np.linalg.norm(u, axis=1) / p.radius
    out[:, 4] = truth.t / p.t_max
    rel = truth.searcher_xy - u[:, None, :]
    rng = np.linalg.norm(rel, axis=2)
    seen = truth.searcher_alive & (rng < p.dth2)
    order = np.argsort(np.where(seen, rng, np.inf), axis=1, kind="stable")[:, :SLOTS]
    take = np.take_along_axis
    seen, rng = take(seen, order, 1), take(rng, order, 1)
    dx, dy = frame(take(rel[..., 0], order, 1) / p.dth2, take(rel[..., 1], order, 1) / p.dth2)
    rh = take(truth.searcher_heading, order, 1) - h[:, None]
    slots = np.stack([dx, dy, rng / p.dth2, np.cos(rh), np.sin(rh), np.ones_like(dx)], axis=2) * seen[..., None]
    out[:, HEAD:HEAD + slots.shape[1] * SLOT] = slots.reshape(b, -1)
    return out
