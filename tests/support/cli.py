"""Reading what a command wrote: its --json line, a run folder's metrics."""

from __future__ import annotations

import csv
import json
from pathlib import Path


def json_tail(out: str) -> dict:
    """The JSON object that --json prints as the last line of stdout."""
    return json.loads(out.strip().splitlines()[-1])


def metrics_rows(run: Path) -> list[dict[str, str]]:
    """A run folder's metrics.csv without its wall-clock column (the part a resumed run must repeat)."""
    with open(run / "metrics.csv", newline="") as fh:
        return [{k: v for k, v in row.items() if k != "wall_s"} for row in csv.DictReader(fh)]
