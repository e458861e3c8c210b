"""Killing a training run with SIGKILL part-way and resuming it: what every learner's resume test does."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from collections.abc import Callable


def wait_until(done: Callable[[], int], least: int, proc: subprocess.Popen) -> None:
    """Poll until `done()` reaches `least`, the process ends, or two minutes pass (a hung run fails later)."""
    deadline = time.monotonic() + 120
    while done() < least and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)


def kill_and_resume(train: Callable[..., subprocess.Popen], done: Callable[[], int], least: int, total: int) -> int:
    """Start `train()`, SIGKILL it once `done()` (episodes checkpointed) reaches `least`, check that it stopped
    part-way, then run `train("--resume")` to its end; returns the episodes it was killed at."""
    proc = train()
    wait_until(done, least, proc)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    killed_at = done()
    assert 0 < killed_at < total, f"killed at {killed_at}: the run was not interrupted mid-way"
    resumed = train("--resume")
    err = resumed.communicate(timeout=300)[1]
    assert resumed.returncode == 0, err.decode() if isinstance(err, bytes) else err
    return killed_at
