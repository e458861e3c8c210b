"""heatmap.png: success per policy (rows) and scenario (columns), pooled over seeds; a blank square is n/a."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np


def grid(bench: dict[str, Any]) -> tuple[list[str], list[str], np.ndarray]:
    """(policies, scenarios, success % with NaN where the policy cannot fly the scenario)."""
    policies = list(bench["policies"])
    scenarios = list(dict.fromkeys(e["scenario"] for e in bench["summary"]))
    values = np.full((len(policies), len(scenarios)), np.nan)
    for e in bench["summary"]:
        if e["applicable"]:
            values[policies.index(e["policy"]), scenarios.index(e["scenario"])] = 100.0 * e["success_rate"]
    return policies, scenarios, values


def draw(path: Path, bench: dict[str, Any]) -> None:
    """Write the picture atomically (a file, never half of one) with fixed metadata (the same bytes each run)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from aerosurv_fdm.storage import atomic_write

    policies, scenarios, values = grid(bench)
    fig, ax = plt.subplots(figsize=(max(4.0, 1.1 * len(scenarios) + 2.5), max(2.5, 0.5 * len(policies) + 1.8)))
    if not scenarios:
        ax.text(0.5, 0.5, "no scenarios", ha="center", va="center")
        values = np.empty((0, 0))
    image = ax.imshow(np.ma.masked_invalid(values if values.size else np.full((1, 1), np.nan)), cmap="viridis",
                      vmin=0.0, vmax=100.0, aspect="auto")
    for (i, j), v in np.ndenumerate(values):
        if not np.isnan(v):
            ax.text(j, i, f"{v:.1f}", ha="center", va="center", fontsize=8, color="white" if v < 60 else "black")
    ax.set_xticks(range(len(scenarios)), scenarios, rotation=35, ha="right", fontsize=8)
    ax.set_yticks(range(len(policies)), policies, fontsize=8)
    ax.set_title(f"suite {bench['suite']}: success % ({bench['backend']}, seeds "
                 f"{', '.join(map(str, bench['seeds']))} x {bench['episodes']:,} episodes)", fontsize=9)
    fig.colorbar(image, ax=ax, label="success %")
    fig.tight_layout()
    atomic_write(path, lambda fh: fig.savefig(fh, format="png", dpi=100, metadata={"Software": None}))
    plt.close(fig)
