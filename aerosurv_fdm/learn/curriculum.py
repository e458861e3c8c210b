"""Transfer learning as curriculum stages, cut into the chunks the compiled loop runs.

Why: a stage changes the area (and so the world's radius and the reward's D) and restarts E while
keeping W; metrics and checkpoints are per block. Cutting the episode range at both kinds of
boundary gives chunks that never straddle either, so a run resumed at any block end replays the
same chunks as an uninterrupted one.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from aerosurv_fdm.mission import Mission, StageConfig


@dataclass(frozen=True)
class Chunk:
    """Episodes start..stop-1, all in one stage and one metrics block."""

    start: int
    stop: int
    stage: int
    radius_km: float
    block: int
    new_stage: bool  # the first chunk of a stage after the first: E restarts here
    ends_block: bool  # a metrics row and a checkpoint follow this chunk


def stages(mission: Mission, episodes: int | None = None) -> tuple[StageConfig, ...]:
    """The mission's stages, cut or extended (the last stage) so they total `episodes`."""
    planned = mission.stages
    if episodes is None:
        return planned
    out: list[StageConfig] = []
    left = episodes
    for i, stage in enumerate(planned):
        take = left if i == len(planned) - 1 else min(stage.episodes, left)
        if take <= 0:
            break
        out.append(dataclasses.replace(stage, episodes=take))
        left -= take
    return tuple(out)


def chunks(plan: tuple[StageConfig, ...], block: int, first: int = 0) -> list[Chunk]:
    """The chunks of episodes first..end of the plan."""
    out: list[Chunk] = []
    total = sum(s.episodes for s in plan)
    begin = 0
    for index, stage in enumerate(plan):
        end = begin + stage.episodes
        e = begin
        while e < end:
            stop = min(end, (e // block + 1) * block)
            if stop > first:
                start = max(e, first)
                out.append(Chunk(start, stop, index, stage.radius_km, e // block,
                                 new_stage=index > 0 and start == begin,
                                 ends_block=stop % block == 0 or stop == total))
            e = stop
        begin = end
    return out
