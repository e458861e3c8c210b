"""What ties a pilot's command to its decision point.

Why a decision tag: over a lossy link the pilot resends a command whose ACK it did not get, as the
MAVLink command protocol expects, but the fleet may already have flown on (only the ACK was lost).
A resend arriving at the next decision point would then pass for that point's decision. The pilot
therefore writes the decision number into GUIDED_CHANGE_HEADING's param4 (empty in the command's
definition, so an autopilot ignores it), and the fleet answers a command of another point with an
ACK but does not fly it. A tag of 0 (a pilot that does not tag) is always taken.
"""

from __future__ import annotations

import math

from aerosurv_fdm.mavlink import constants as mav
from aerosurv_fdm.mavlink.codec import Codec
from aerosurv_fdm.mavlink.constants import Message

TAG_MODULO = 2**24 - 1  # tags stay exact in a float32 param


def decision_tag(time_ms: int, dt_ms: int) -> float:
    """The tag of the decision point stamped `time_ms` (1 .. 2**24, never 0)."""
    return float((time_ms // dt_ms) % TAG_MODULO + 1)


def is_stale(msg: Message, pilot_sysid: int, open_tag: float | None) -> bool:
    """True for the pilot's heading command of a decision point other than the one the fleet holds now."""
    if msg.get_type() not in ("COMMAND_INT", "COMMAND_LONG") or msg.command != mav.CMD_GUIDED_CHANGE_HEADING:
        return False
    tag = msg.param4
    return msg.get_srcSystem() == pilot_sysid and math.isfinite(tag) and tag != 0 and tag != open_tag


def ack(codec: Codec, msg: Message) -> bytes:
    """ACCEPTED for `msg`: its decision point is over, so the pilot can stop resending it."""
    return codec.encode("COMMAND_ACK", command=msg.command, result=mav.RESULT_ACCEPTED, progress=0, result_param2=0,
                        target_system=msg.get_srcSystem(), target_component=msg.get_srcComponent())

