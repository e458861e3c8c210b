"""The bench's files from its rows: bench.csv and bench.json (one row per cell), report.md and the README table.

Why everything from the rows alone: the rows hold no timings and no machine, so two benches of the same cells
write the same bytes, whatever the worker count or how often they were interrupted; and the README's
leaderboard is a pure function of a committed bench.json, which a test recomputes.
"""

from __future__ import annotations

import csv
import io
import json
import math
from pathlib import Path
from typing import Any

from aerosurv_fdm.bench.cells import RATES, pooled
from aerosurv_fdm.storage import atomic_write_text

Z95 = 1.959964  # the normal quantile of a two-sided 95 % interval
COLUMNS = ("scenario", "mission", "policy", "seed", "root_seed", "backend", "episodes", "applicable", "reason",
           *RATES, "successes", "mean_detection_steps", "mean_detection_h", "commit", "mission_hash")
REPORT = "report.md"


def wilson(successes: int, n: int) -> tuple[float, float]:
    """The 95 % Wilson score interval of `successes` out of `n` (the whole [0, 1] without episodes)."""
    if n <= 0:
        return 0.0, 1.0
    p, z2 = successes / n, Z95 * Z95
    middle = (p + z2 / (2 * n)) / (1 + z2 / n)
    spread = Z95 / (1 + z2 / n) * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n))
    return max(0.0, middle - spread), min(1.0, middle + spread)


def summary(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One entry per (scenario, policy), in row order: the pooled success with its interval, or its reason."""
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["scenario"], r["policy"]), []).append(r)
    out = []
    for (scenario, policy), group in groups.items():
        k, n = pooled(group)
        reasons = sorted({r["reason"] for r in group if not r["applicable"]})
        entry: dict[str, Any] = {"scenario": scenario, "policy": policy, "seeds": [r["seed"] for r in group],
                                 "episodes": n, "successes": k, "applicable": n > 0, "reason": "; ".join(reasons)}
        if n:
            low, high = wilson(k, n)
            entry |= {"success_rate": k / n, "low": low, "high": high}
        out.append(entry)
    return out


def best(entries: list[dict[str, Any]]) -> str | None:
    """The policy of a scenario that wins clearly: its interval lies wholly above the runner-up's."""
    ranked = sorted((e for e in entries if e["applicable"]), key=lambda e: e["success_rate"], reverse=True)
    if len(ranked) == 1:
        return ranked[0]["policy"]
    if len(ranked) >= 2 and ranked[0]["low"] > ranked[1]["high"]:
        return ranked[0]["policy"]
    return None


def success_table(bench: dict[str, Any]) -> str:
    """Markdown: a row per scenario, a column per policy, success % [95 % interval], the clear winner in bold."""
    policies = bench["policies"]
    by_scenario: dict[str, list[dict[str, Any]]] = {}
    for e in bench["summary"]:
        by_scenario.setdefault(e["scenario"], []).append(e)
    lines = ["| scenario | " + " | ".join(f"`{p}`" for p in policies) + " |",
             "|---|" + "---|" * len(policies)]
    for scenario, entries in by_scenario.items():
        winner = best(entries)
        of = {e["policy"]: e for e in entries}
        cells = []
        for p in policies:
            e = of[p]
            text = ("n/a" if not e["applicable"] else
                    f"{100 * e['success_rate']:.2f} [{100 * e['low']:.2f}, {100 * e['high']:.2f}]")
            cells.append(f"**{text}**" if p == winner else text)
        lines.append(f"| `{scenario}` | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def command(bench: dict[str, Any]) -> str:
    """The `aerosurv bench` line that makes these rows (any --workers, any --out)."""
    seeds = ",".join(map(str, bench["seeds"]))
    evader = f" --ufv-policy {bench['ufv_policy']}" if bench.get("ufv_policy") else ""
    return (f"aerosurv bench {bench['suite']} --policies {','.join(bench['policies'])} --seeds {seeds} "
            f"--episodes {bench['episodes']} --backend {bench['backend']}{evader}")


def markdown(bench: dict[str, Any]) -> str:
    """report.md: the suite's success table, the reasons of the n/a cells, and every rate per row."""
    n, seeds = bench["episodes"], bench["seeds"]
    lines = [f"# Bench: suite `{bench['suite']}`", "", bench["description"], "",
             f"Command: `{command(bench)}`", "",
             f"Success (UFV detected), % of {len(seeds) * n:,} episodes per cell ({n:,} for each of the seeds "
             f"{', '.join(map(str, seeds))}), with the 95 % Wilson interval of the pooled episodes; in bold the "
             "best policy of a scenario when its interval lies above the next one's. Every policy meets the same "
             f"episodes. {bench['backend']} world.", "", success_table(bench)]
    if not bench["summary"]:
        lines += ["", "No scenarios: the suite matched no mission (not applicable here)."]
    missing = [e for e in bench["summary"] if not e["applicable"]]
    if missing:
        lines += ["", "Not applicable:", ""] + [f"- `{e['policy']}` on `{e['scenario']}`: {e['reason']}"
                                                for e in missing]
    if not bench["rows"]:
        return "\n".join(lines) + "\n"
    lines += ["", "Every rate per seed (%; detection time among the successes, in hours):", "",
              "| scenario | policy | seed | success | reached | escaped | timeout | flight error | detection h |",
              "|---|---|---|---|---|---|---|---|---|"]
    for r in bench["rows"]:
        if not r["applicable"]:
            lines.append(f"| `{r['scenario']}` | `{r['policy']}` | {r['seed']} | n/a | n/a | n/a | n/a | n/a | n/a |")
            continue
        rates = " | ".join(f"{100 * r[k]:.2f}" for k in RATES)
        hours = "–" if r["mean_detection_h"] is None else f"{r['mean_detection_h']:.2f}"
        lines.append(f"| `{r['scenario']}` | `{r['policy']}` | {r['seed']} | {rates} | {hours} |")
    return "\n".join(lines) + "\n"


def document(suite: Any, policies: list[str], seeds: list[int], episodes: int, backend: str,
             rows: list[dict[str, Any]]) -> dict[str, Any]:
    """bench.json: the plan, every row and the pooled summary."""
    return {"suite": suite.name, "description": suite.description, "backend": backend, "episodes": episodes,
            "seeds": seeds, "policies": policies,
            "scenarios": [{"name": s.name, "mission": s.source, "set": list(s.overrides)} for s in suite.scenarios],
            "rows": rows, "summary": summary(rows)}


def write(out: Path, bench: dict[str, Any]) -> list[Path]:
    """bench.csv, bench.json, report.md and heatmap.png in `out`, each atomically."""
    from aerosurv_fdm.bench.heatmap import draw

    buf = io.StringIO(newline="")
    table = csv.DictWriter(buf, COLUMNS, lineterminator="\n")
    table.writeheader()
    table.writerows({k: "" if r[k] is None else r[k] for k in COLUMNS} for r in bench["rows"])
    paths = [out / "bench.csv", out / "bench.json", out / REPORT, out / "heatmap.png"]
    atomic_write_text(paths[0], buf.getvalue())
    atomic_write_text(paths[1], json.dumps(bench, indent=1) + "\n")
    atomic_write_text(paths[2], markdown(bench))
    draw(paths[3], bench)
    return paths


def readme_block(bench: dict[str, Any]) -> str:
    """The README's leaderboard: the success table of a committed bench and the command that made it."""
    n, seeds = bench["episodes"], bench["seeds"]
    return "\n".join([
        f"Success (UFV detected), % of {len(seeds) * n:,} unseen episodes per cell (seeds "
        f"{', '.join(map(str, seeds))} x {n:,}, the same for every policy), 95 % Wilson interval; bold: the "
        "scenario's clear winner.", "", success_table(bench), "",
        f"Command: `.venv/bin/python tools/leaderboard.py --suite {bench['suite']} --policies "
        f"{','.join(bench['policies'])} --seeds {','.join(map(str, seeds))} --episodes {n}` "
        f"({bench['backend']} world; every rate per seed: [docs/results/report.md](docs/results/report.md))."])
