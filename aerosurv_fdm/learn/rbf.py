"""The RBF network of Eq. 3-4 on a regular grid, evaluated only where the kernel is not negligible.

Why: with K = 10^7 units a dense sum per state is ~10^7 exps; the kernel exp(-||s - mu|| / sigma^2)
falls below `eps` beyond r_cut = sigma^2 ln(1/eps), so only the ~10^3 grid centres inside that ball
matter. They are enumerated exactly, breadth-first over the inputs with branch-free compaction (a
depth-first walk with early exits mispredicts branches and was measured 2.6x slower).

Grid: `centres` per input at (j + 0.5) / centres, j = 0..centres-1; unit index k is row-major with
input 0 most significant. The same index names the nearest-centre cell of a state (for E(s)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numba as nb
import numpy as np

from aerosurv_fdm.errors import AerosurvError
from aerosurv_fdm.learn.prefetch import AHEAD, prefetch_row
from aerosurv_fdm.mission import Mission, MissionError
from aerosurv_fdm.sentinel import state_size

ETA_SAMPLES = 4001  # uniform random states for the automatic learning rate (odd: a true median)
ETA_SEED = 20240601  # fixed so eta depends on the grid only, never on the run seed


class GridError(AerosurvError):
    """An RBF grid that cannot be built (too many units for memory or the enumeration buffers)."""


class RbfShape(NamedTuple):
    """What a compiled kernel needs to know of the grid (a record, not five loose values)."""

    inputs: int
    centres: int
    r_cut: float
    sigma: float
    box: int


class Scratch(NamedTuple):
    """Work buffers of `neighbours` (a tuple: `*scratch` passes them on in this order)."""

    idx_a: np.ndarray
    d2_a: np.ndarray
    idx_b: np.ndarray
    d2_b: np.ndarray
    diffs: np.ndarray


@dataclass(frozen=True)
class RbfGrid:
    """Shape of the network: inputs, centres per input, kernel width, cut-off and outputs."""

    inputs: int
    centres: int
    sigma: float
    eps: float
    n_actions: int

    @classmethod
    def from_mission(cls, mission: Mission) -> RbfGrid:
        """The grid of the mission's paper state; a MissionError for the rich observation, whose extra inputs
        would multiply the units by centres_per_input per entry (10^13 and more for three searchers)."""
        if mission.state.observation != "paper":
            raise MissionError(f"{mission.name}: field 'state.observation': PSw/EV reads the paper's state only "
                               "(its RBF grid is sized to it); use state.observation: paper, or MAPPO or a rule "
                               "with the rich one")
        n = mission.searchers.count
        inputs = state_size(mission.state.condition, n)
        lr = mission.learner
        return cls(inputs, lr.centres_per_input, lr.sigma, lr.eps, len(mission.actions.deltas_deg))

    @property
    def units(self) -> int:
        return self.centres**self.inputs

    @property
    def r_cut(self) -> float:
        """Distance beyond which phi < eps."""
        return self.sigma**2 * math.log(1.0 / self.eps)

    @property
    def box(self) -> int:
        """Upper bound of candidates per state: (centres per input within [s - r, s + r]) ** inputs.

        One centre more per input than the exact floor(2 r c) + 1, so float rounding at an interval end
        can never overrun the buffers (compiled code does not check bounds).
        """
        per_input = min(self.centres, int(math.floor(2.0 * self.r_cut * self.centres)) + 2)
        return min(per_input**self.inputs, self.units)

    @property
    def table_bytes(self) -> int:
        """Dense learner tables: float32 weights (K x N) plus the float32 sum and int32 count of E."""
        return self.units * (4 * self.n_actions + 8)

    def require_memory(self) -> None:
        """Refuse a grid whose tables exceed half the available memory (written rows become resident)."""
        budget = _available_bytes() // 2
        if self.table_bytes > budget:
            raise GridError(
                f"{self.inputs} inputs x {self.centres} centres give {self.units:.3g} RBF units, "
                f"{self.table_bytes / 1e9:.1f} GB of tables (limit {budget / 1e9:.1f} GB, half the available "
                f"memory); lower learner.centres_per_input (e.g. {_fitting_centres(self, budget)}) or use "
                f"state.condition 1"
            )

    def shape(self) -> RbfShape:
        return RbfShape(self.inputs, self.centres, self.r_cut, self.sigma, self.box)

    def scratch(self) -> Scratch:
        """Work buffers of `neighbours`: two (index, squared distance) pairs and one input's offsets."""
        if self.box > 50_000_000:
            raise GridError(
                f"{self.box:.3g} candidate centres per state (r_cut {self.r_cut:.3f} with {self.centres} "
                f"centres per input over {self.inputs} inputs); raise learner.eps or lower learner.sigma"
            )
        n = self.box
        return Scratch(np.empty(n, np.int64), np.empty(n), np.empty(n, np.int64), np.empty(n), np.empty(self.centres))


def _available_bytes() -> int:
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return 8 * 2**30


def _fitting_centres(grid: RbfGrid, budget: int) -> int:
    c = grid.centres
    while c > 1 and c**grid.inputs * (4 * grid.n_actions + 8) > budget:
        c -= 1
    return c


@nb.njit(inline="always")
def _expand(src_i: np.ndarray, src_d: np.ndarray, n: int, dst_i: np.ndarray, dst_d: np.ndarray, diffs: np.ndarray,
            m: int, lo: int, centres: int, r2: float) -> int:
    """One input of the breadth-first walk: every kept prefix times the m candidate centres, compacted.

    src_i/dst_i int64 unit-index prefixes, src_d/dst_d float64 squared distances, diffs float64 (m,).
    """
    count = 0
    for p in range(n):
        base = src_i[p] * centres + lo
        dp = src_d[p]
        for j in range(m):
            v = dp + diffs[j]
            dst_i[count] = base + j
            dst_d[count] = v
            count += v <= r2
    return count


@nb.njit(cache=True)
def neighbours(s: np.ndarray, centres: int, r_cut: float, sigma: float, idx_a: np.ndarray, d2_a: np.ndarray,
               idx_b: np.ndarray, d2_b: np.ndarray, diffs: np.ndarray, idx_out: np.ndarray, phi_out: np.ndarray,
               at: int) -> int:
    """Write the units with ||s - mu_k|| <= r_cut (index, phi) into idx_out/phi_out from `at`; return count.

    Exact: the squared distance only grows input by input, so pruning a prefix loses nothing. The
    (a, b) buffers alternate as source and destination; `diffs` holds one input's squared offsets.
    s float64 (k,); idx_* int64 and d2_*, phi_out float64 of at least `box` (from `at`), as RbfGrid.scratch.
    """
    r2 = r_cut * r_cut
    lo_off = r_cut * centres + 0.5
    n = 1
    idx_a[0] = 0
    d2_a[0] = 0.0
    d = s.shape[0]
    for dim in range(d):
        x = s[dim]
        lo = max(0, int(math.ceil(x * centres - lo_off)))
        hi = min(centres - 1, int(math.floor(x * centres + lo_off - 1.0)))
        m = hi - lo + 1
        for j in range(m):
            diff = x - (lo + j + 0.5) / centres
            diffs[j] = diff * diff
        if dim % 2 == 0:
            n = _expand(idx_a, d2_a, n, idx_b, d2_b, diffs, m, lo, centres, r2)
        else:
            n = _expand(idx_b, d2_b, n, idx_a, d2_a, diffs, m, lo, centres, r2)
    src_i, src_d = (idx_b, d2_b) if d % 2 == 1 else (idx_a, d2_a)
    inv = 1.0 / (sigma * sigma)
    if r_cut * inv <= 16.0 * EXP_POLY_RANGE:
        for p in range(n):
            idx_out[at + p] = src_i[p]
            phi_out[at + p] = _exp_neg(math.sqrt(src_d[p]) * inv)
    else:
        for p in range(n):
            idx_out[at + p] = src_i[p]
            phi_out[at + p] = math.exp(-math.sqrt(src_d[p]) * inv)
    return n


EXP_POLY_RANGE = 0.75  # |x| / 16 up to which the polynomial below is exact to ~1e-14 relative
_INV_FACT = tuple(1.0 / math.factorial(k) for k in range(15, -1, -1))


@nb.njit(inline="always", fastmath={"contract"})
def _exp_neg(x: float) -> float:
    """exp(-x) for 0 <= x <= 12: exp(-x / 16) by a degree-15 Taylor polynomial, squared four times.

    Why: only multiplies and adds, so the compiler vectorises the kernel loop; libm's exp does not
    vectorise without SVML and was half of the per-state enumeration time.
    """
    z = -x * 0.0625
    y = 0.0
    for c in _INV_FACT:
        y = y * z + c
    y = y * y
    y = y * y
    y = y * y
    return y * y


@nb.njit(cache=True)
def cell_index(s: np.ndarray, centres: int) -> int:
    """Index of the nearest-centre cell of `s` (= the unit whose centre is nearest)."""
    k = 0
    for dim in range(s.shape[0]):
        j = int(s[dim] * centres)
        j = min(max(j, 0), centres - 1)
        k = k * centres + j
    return k


@nb.njit(cache=True)
def cells_of(states: np.ndarray, centres: int) -> np.ndarray:
    """cell_index of every row of states (M, k): int64 (M,)."""
    out = np.empty(states.shape[0], np.int64)
    for m in range(states.shape[0]):
        out[m] = cell_index(states[m], centres)
    return out


@nb.njit(cache=True)
def action_weights(w: np.ndarray, idx: np.ndarray, phi: np.ndarray, start: int, count: int, out: np.ndarray) -> None:
    """out[a] = sum over the listed units of w[k, a] * phi_k (Eq. 3), accumulated in float64 in list order.

    w float32 (K, N); idx int64 / phi float64 lists, entries start..start+count-1; out float64 (N,).

    The paper's five actions get scalar accumulators (kept in registers; through `out` every term would
    be a store and a reload, ~25 % slower); the sums are the same either way.
    """
    end = start + count
    if w.shape[1] == 5:
        a0 = a1 = a2 = a3 = a4 = 0.0
        for p in range(start, end):
            if p + AHEAD < end:
                prefetch_row(w, idx[p + AHEAD])
            k = idx[p]
            f = phi[p]
            a0 += w[k, 0] * f
            a1 += w[k, 1] * f
            a2 += w[k, 2] * f
            a3 += w[k, 3] * f
            a4 += w[k, 4] * f
        out[0], out[1], out[2], out[3], out[4] = a0, a1, a2, a3, a4
        return
    out[:] = 0.0
    for p in range(start, end):
        if p + AHEAD < end:
            prefetch_row(w, idx[p + AHEAD])
        k = idx[p]
        f = phi[p]
        for a in range(w.shape[1]):
            out[a] += w[k, a] * f


@nb.njit(cache=True)
def _median_phi2(states: np.ndarray, grid: RbfShape, scratch: Scratch, idx_out: np.ndarray,
                 phi_out: np.ndarray) -> float:
    idx_a, d2_a, idx_b, d2_b, diffs = scratch
    sums = np.empty(states.shape[0])
    for i in range(states.shape[0]):
        n = neighbours(states[i], grid.centres, grid.r_cut, grid.sigma, idx_a, d2_a, idx_b, d2_b, diffs, idx_out,
                       phi_out, 0)
        acc = 0.0
        for p in range(n):
            acc += phi_out[p] * phi_out[p]
        sums[i] = acc
    return np.median(sums)


def auto_eta(grid: RbfGrid) -> float:
    """eta = 1 / median over uniform random states of sum_k phi_k(s)^2 (one update moves W by ~delta)."""
    states = np.random.default_rng(ETA_SEED).random((ETA_SAMPLES, grid.inputs))
    idx_out, phi_out = np.empty(grid.box, np.int64), np.empty(grid.box)
    median = _median_phi2(states, grid.shape(), grid.scratch(), idx_out, phi_out)
    if median <= 0.0:
        raise GridError(
            f"with {grid.centres} centres per input over {grid.inputs} inputs most states have no unit "
            f"within r_cut = {grid.r_cut:.3f} (sigma {grid.sigma}, eps {grid.eps}): they could never learn; "
            f"raise learner.centres_per_input or learner.sigma, or lower learner.eps"
        )
    return 1.0 / median


def learning_rate(mission: Mission, grid: RbfGrid) -> float:
    """The mission's eta, or the automatic one when learner.eta is 0."""
    return mission.learner.eta if mission.learner.eta > 0 else auto_eta(grid)


def dense_phi(s: np.ndarray, grid: RbfGrid) -> np.ndarray:
    """phi_k(s) for every unit (reference for tests and the truncation measurement; K floats of memory)."""
    axis = (np.arange(grid.centres) + 0.5) / grid.centres
    d2 = np.zeros(1)
    for x in s:
        d2 = (d2[:, None] + (x - axis)[None, :] ** 2).reshape(-1)
    return np.exp(-np.sqrt(d2) / grid.sigma**2)
