"""What a learned evader is paid for each way an episode can end.

Why a module of its own (no torch): the command line offers the tie-breaks as choices, and the
learner pays them; one table serves both. The evader is paid 1 for reaching its destination
undetected and nothing for leaving the area or running out of time, so flying straight out is
no way to win. Where it cannot get through it is then indifferent between being detected and
leaving; `if_blocked` breaks that tie when asked: "leave" costs it 1 when it is detected (it then
minimises the team's success), "stay" costs it 1 when it leaves (it stays in and tries).
"""

from __future__ import annotations

import numpy as np

from aerosurv_fdm.world.base import Outcome

# if_blocked -> (reward when the team detects the UFV, reward when the UFV leaves the area)
IF_BLOCKED = {"either": (0.0, 0.0), "leave": (-1.0, 0.0), "stay": (0.0, -1.0)}


def ending_reward(outcome: np.ndarray, if_blocked: str) -> np.ndarray:
    """(B,) the evader's reward for the endings `outcome` (Outcome codes; RUNNING and TIMEOUT earn 0)."""
    detected, escaped = IF_BLOCKED[if_blocked]
    return np.select([outcome == Outcome.REACHED, outcome == Outcome.SUCCESS, outcome == Outcome.ESCAPED],
                     [1.0, detected, escaped], 0.0)
