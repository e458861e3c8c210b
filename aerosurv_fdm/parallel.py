"""Running independent pieces of work (episode chunks, training runs) in this process or on Ray workers.

Why: one JSBSim episode costs about a second of CPU, so large evaluations and multi-seed sweeps
outgrow one process and then one machine. Ray is the standard engine for that. It is imported only
when more than one worker is asked for, so every other command starts as fast as before.

A task is a picklable callable `task(item, progress) -> result` whose result depends on the item
alone (the task carries its root seed, docs/seeds.md; episodes carry their index and draw their random
numbers from both), never on the worker that runs it: the results are the same for any worker
count, any cluster, and after any retry. The driver resolves every file (mission, policy,
checkpoint) before it starts; workers receive objects, never paths, so a cluster node needs the
same aerosurv_fdm installed and nothing else.
"""

from __future__ import annotations

import hashlib
import logging
import math
import os
import socket
import time
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any, Protocol, TypeVar

from aerosurv_fdm.errors import AerosurvError, require

MAX_RETRIES = 3  # a task whose worker dies (OOM, kill -9, lost node) runs again, up to this often
# Ray's cost per task with tasks queued ahead, per worker: 3.5-4.5 ms measured by tools/bench_ray.py on
# the 2-core machine, quiet and loaded. It sets the fewest items per task that keep it under OVERHEAD_BUDGET.
TASK_OVERHEAD_S = 0.004
OVERHEAD_BUDGET = 0.05
WAIT_S = 0.2  # longest wait for a result in one call: Python runs its Ctrl-C handler between calls, not inside

Item = TypeVar("Item")
Result = TypeVar("Result")


class Ticker(Protocol):
    """Anything counting finished units of work: a `progress.Progress` bar or a shifted view of one."""

    def update(self, done: int, note: str = "") -> None: ...


class Task(Protocol[Item, Result]):
    """One piece of work; `progress` (in-process runs only) may be told how much of it is done."""

    def __call__(self, item: Item, progress: Ticker | None) -> Result: ...


class ClusterError(AerosurvError):
    """Ray missing, a cluster that cannot be reached, or workers that cannot run this code."""


@dataclass(frozen=True)
class Workers:
    """How many tasks run at once, and where: in-process (1), an embedded local Ray, or a cluster."""

    count: int = 1
    address: str | None = None  # None: start a local Ray instance; "auto" / HOST:PORT / ray://HOST:PORT: join one

    def __post_init__(self) -> None:
        if self.count < 1:
            raise ClusterError(f"--workers must be at least 1, got {self.count}")
        if self.address is not None and self.count == 1:
            raise ClusterError("--ray-address needs --workers N > 1 (N = tasks at once on the cluster)")

    @property
    def uses_ray(self) -> bool:
        return self.count > 1


def chunk_size(items: int, workers: int, item_s: float, overhead_s: float = TASK_OVERHEAD_S,
               budget: float = OVERHEAD_BUDGET) -> int:
    """Items per task: the fewest that keep Ray's per-task overhead under `budget` of the work,
    but no more than an even share per worker (so that every worker has something to do)."""
    if workers <= 1:
        return max(items, 1)
    least = math.ceil(overhead_s / (budget * item_s))
    return max(1, min(least, math.ceil(items / workers)))


def spans(total: int, size: int) -> list[tuple[int, int]]:
    """[lo, hi) ranges of `size` covering 0..total."""
    return [(lo, min(lo + size, total)) for lo in range(0, total, size)]


@cache
def code_fingerprint() -> str:
    """A digest of this installation's aerosurv_fdm sources: a cluster node running other code would
    give other numbers, so workers compare it with the driver's before they run anything."""
    root = Path(__file__).resolve().parent
    digest = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:16]


@dataclass
class Placement:
    """Where the tasks of a run went and how long each took inside its worker: for the summary, to check
    that a cluster was really used, and for the benchmark (a worker's first task also loads the code)."""

    tasks: int = 0
    task_s: dict[tuple[str, int], list[float]] = field(default_factory=dict)  # (node, pid) -> seconds per task

    def add(self, node: str, pid: int, seconds: float) -> None:
        self.task_s.setdefault((node, pid), []).append(seconds)

    @property
    def busy_s(self) -> float:
        return sum(map(sum, self.task_s.values()))

    def summary(self) -> dict[str, Any]:
        return {"tasks": self.tasks, "nodes": len({node for node, _ in self.task_s}),
                "worker_processes": len(self.task_s), "worker_busy_s": round(self.busy_s, 3)}


def run_task(task: Task, item: Any, fingerprint: str) -> tuple[Any, str, int, float]:
    """The body of every Ray task: check the code, run, say where it ran and for how long."""
    import ray

    node = ray.get_runtime_context().get_node_id()
    if fingerprint != code_fingerprint():
        ip = ray.util.get_node_ip_address()
        raise ClusterError(f"the Ray node at {ip} runs other aerosurv_fdm code than this machine "
                           f"({code_fingerprint()} vs {fingerprint}); install the same version on every node")
    start = time.perf_counter()
    result = task(item, None)
    return result, node, os.getpid(), time.perf_counter() - start


class _Shifted:
    """A ticker that reports `base + done` to another: one task's progress inside the whole run's."""

    def __init__(self, ticker: Ticker, base: int) -> None:
        self.ticker, self.base = ticker, base

    def update(self, done: int, note: str = "") -> None:
        self.ticker.update(self.base + done, note)


class Runner:
    """Maps a task over items, results in item order: in-process for one worker, else on Ray.

    Use as a context manager: entering starts (or joins) Ray if needed, leaving shuts down what it
    started. A Ray session already open in this process (a test, a notebook) is used and left open.
    """

    def __init__(self, workers: Workers) -> None:
        self.workers = workers
        self.placement = Placement()
        self.startup_s = 0.0
        self._ray: Any = None
        self._owns = False
        self._remote: Any = None

    def __enter__(self) -> Runner:
        if self.workers.uses_ray:
            start = time.perf_counter()
            self._ray, self._owns = _connect(self.workers)
            self._remote = self._ray.remote(max_retries=MAX_RETRIES)(run_task)
            self.startup_s = time.perf_counter() - start
        return self

    def __exit__(self, *exc: object) -> None:
        if self._ray is not None and self._owns:
            self._ray.shutdown()
        self._ray = None

    def map(self, task: Task[Item, Result], items: Sequence[Item], sizes: Iterable[int] | None = None,
            progress: Ticker | None = None) -> Iterator[Result]:
        """Yield `task(item)` for every item, in order; `sizes` (units per item, default 1) feed `progress`."""
        sizes = list(sizes) if sizes is not None else [1] * len(items)
        if self._ray is None:
            done = 0
            for item, size in zip(items, sizes):
                result = task(item, _Shifted(progress, done) if progress else None)
                done += size
                if progress:
                    progress.update(done)
                self.placement.tasks += 1
                yield result
            return
        yield from self._map_ray(task, items, sizes, progress)

    def _map_ray(self, task: Task, items: Sequence, sizes: list[int], progress: Ticker | None) -> Iterator:
        ray = self._ray
        task_ref = ray.put(task)  # once: a trained policy's weights go to the object store, not into every call
        fingerprint = code_fingerprint()
        window = 2 * self.workers.count  # tasks in flight: a queued one starts the moment a worker frees up
        pending: dict[Any, int] = {}
        finished: dict[int, Any] = {}
        submitted = yielded = done = 0
        while yielded < len(items):  # tasks still running when this stops end with the session (__exit__)
            while submitted < len(items) and len(pending) < window:
                pending[self._remote.remote(task_ref, items[submitted], fingerprint)] = submitted
                submitted += 1
            ready, _ = ray.wait(list(pending), num_returns=1, timeout=WAIT_S)
            for ref in ready:
                position = pending.pop(ref)
                finished[position] = self._get(ref, f"task {position + 1} of {len(items)}")
                done += sizes[position]
                if progress:
                    progress.update(done)
            while yielded in finished:
                yield finished.pop(yielded)
                yielded += 1

    def _get(self, ref: Any, what: str) -> Any:
        """The task's result; a user error raised in a worker comes back as itself (one line, rc 2)."""
        ray = self._ray
        try:
            result, node, pid, busy = ray.get(ref)
        except ray.exceptions.RayTaskError as exc:
            if isinstance(exc.cause, AerosurvError):
                raise exc.cause from None
            raise
        except ray.exceptions.RayError as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise ClusterError(f"Ray could not run {what}, not in {MAX_RETRIES + 1} attempts: {first}") from exc
        self.placement.tasks += 1
        self.placement.add(node, pid, busy)
        return result


def _connect(workers: Workers) -> tuple[Any, bool]:
    """The ray module, connected; True if this call started the session (and must shut it down)."""
    ray = require("ray", f"--workers {workers.count}")
    if workers.address is not None:
        _reachable(workers.address)
    if ray.is_initialized():
        return ray, False
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # no usage report over the network
    quiet: dict[str, Any] = {"logging_level": logging.ERROR, "log_to_driver": False}
    try:
        if workers.address is None:  # "local": a new instance even when `ray start` left one running here
            ray.init(address="local", num_cpus=workers.count, include_dashboard=False, **quiet)
        else:
            ray.init(address=workers.address, **quiet)
    except (ConnectionError, RuntimeError, ValueError, TimeoutError) as exc:
        first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        where = f"--ray-address {workers.address}" if workers.address else "a local Ray instance"
        raise ClusterError(f"{where}: {first}") from None
    return ray, True


def _reachable(address: str, timeout_s: float = 5.0) -> None:
    """Fail at once, in one line, when nothing listens at HOST:PORT (Ray itself would retry for a minute)."""
    if address == "auto":
        return
    host, _, port = address.removeprefix("ray://").rpartition(":")
    try:
        socket.create_connection((host, int(port)), timeout=timeout_s).close()
    except OSError as exc:
        raise ClusterError(f"--ray-address {address}: no Ray cluster answers there "
                           f"({exc.strerror or type(exc).__name__})") from None

