"""Who flies a searcher: its ArduPlane mode, the operator who holds it, and the guidance it follows.

Why a module of its own: "the operator's word wins" is a small state machine that every command
path (DO_SET_MODE, SET_MODE, heading change, reposition, guided go-to, RTL) must go through the
same way. The rules:

* AUTO: the policy flies it (the fleet's in-process policy, or the pilot, which uses GUIDED for
  its own commands). GUIDED: it follows the last guidance command (entering GUIDED, it loiters
  where it is until told otherwise, as ArduPlane). RTL: home, then loiter there. LOITER: orbit
  the present position. CIRCLE: ArduPlane's gentle right turn.
* Once any system other than the pilot changes the mode (to anything but AUTO) or sends guidance,
  the operator holds the searcher: the pilot's commands are answered TEMPORARILY_REJECTED until
  an operator sets AUTO again.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from aerosurv_fdm.mavlink import constants as mav
from aerosurv_fdm.mavlink import modes

ENTRY = {  # the guidance a mode starts with
    modes.AUTO: "none",
    modes.GUIDED: "loiter",
    modes.RTL: "home",
    modes.LOITER: "loiter",
    modes.CIRCLE: "circle",
}


class Guidance(NamedTuple):
    """What a searcher not flown by the policy flies; the fleet turns it into a course or an orbit.

    Immutable like the decision it records; a tuple because the pilot's every command makes one.
    """

    kind: str = "none"  # none (hold the course; in AUTO the policy steers) | course | point | loiter | home | circle
    course_deg: float | None = None  # course: true course over ground
    point: tuple[float, float] | None = None  # point: lat, lon deg
    radius_m: float | None = None  # point: orbit radius asked for; None = WP_LOITER_RAD
    serial: int = 0  # increments on every change


class Verdict(NamedTuple):
    """A MAV_RESULT and, when it is not ACCEPTED, why."""

    result: int
    reason: str = ""

    @property
    def accepted(self) -> bool:
        return self.result == mav.RESULT_ACCEPTED


ACCEPTED = Verdict(mav.RESULT_ACCEPTED)


class Control:
    """The control state of one vehicle (the sentinel has one too: nothing is ever accepted)."""

    def __init__(self, guidable: bool, pilot_sysid: int) -> None:
        self.guidable, self.pilot = guidable, pilot_sysid
        self.mode = modes.AUTO if guidable else modes.LOITER
        self.held_by: int | None = None
        self.guidance = Guidance()
        self.decisions = 0  # guidance commands accepted (the fleet's lock-step counts them)

    def _refuse_first(self, src: int) -> Verdict | None:
        if not self.guidable:
            return Verdict(mav.RESULT_FAILED, "the sentinel is not commandable: it orbits the area centre")
        if src == self.pilot and self.held_by is not None:
            return Verdict(mav.RESULT_TEMPORARILY_REJECTED, f"held by operator {self.held_by}")
        return None

    def set_mode(self, mode: float, src: int) -> Verdict:
        """A mode change asked by system `src`."""
        if refusal := self._refuse_first(src):
            return refusal
        if not math.isfinite(mode) or mode != int(mode) or int(mode) not in modes.NAMES:
            return Verdict(mav.RESULT_DENIED, f"no ArduPlane mode {mode:g}")
        m = int(mode)
        if m not in modes.SUPPORTED:
            return Verdict(mav.RESULT_FAILED, f"{modes.name(m)} refused: {modes.REFUSED[m]}")
        if m != self.mode:
            self.mode = m
            self.guidance = Guidance(ENTRY[m], serial=self.guidance.serial + 1)
        if src != self.pilot:
            self.held_by = None if m == modes.AUTO else src
        return ACCEPTED

    def guide(self, guidance: Guidance, src: int, switch_mode: bool = False) -> Verdict:
        """A guidance command (course or point) from `src`; `switch_mode` enters GUIDED first if needed."""
        if refusal := self._refuse_first(src):
            return refusal
        if self.mode != modes.GUIDED:
            if not switch_mode:
                return Verdict(mav.RESULT_FAILED, f"guidance needs GUIDED, the mode is {modes.name(self.mode)}")
            self.mode = modes.GUIDED
        g = guidance
        self.guidance = Guidance(g.kind, g.course_deg, g.point, g.radius_m, self.guidance.serial + 1)
        self.decisions += 1
        if src != self.pilot:
            self.held_by = src
        return ACCEPTED
