"""The parameter protocol: a real table that maps to the mission, with ArduPlane's names where one exists.

Why: ground stations download every parameter on connect and let the operator change some. Each
parameter here is a mission value the vehicle really uses; the writable ones take effect in flight
(ROLL_LIMIT_DEG is the autopilot's bank limit, WP_LOITER_RAD the orbit radius of LOITER, RTL and
GUIDED). A value out of bounds, not a number, or for a read-only parameter is refused: the vehicle
echoes the value it keeps and says why in a STATUSTEXT.
"""

from __future__ import annotations

import math
import struct
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from aerosurv_fdm.mavlink import constants as mav
from aerosurv_fdm.mavlink.codec import Codec
from aerosurv_fdm.mavlink.constants import Message
from aerosurv_fdm.turns import turn_radius_km

if TYPE_CHECKING:
    from aerosurv_fdm.mission import Mission

REAL32, INT16 = mav.PARAM_TYPE_REAL32, mav.PARAM_TYPE_INT16
LIST_INTERVAL_S = 0.2  # a repeated PARAM_REQUEST_LIST from the same requester within this is a flood


@dataclass(frozen=True)
class Spec:
    """One parameter: its default, the bounds a PARAM_SET may use (None: read-only, `fixed` says why)."""

    name: str
    value: float
    kind: int = REAL32
    lo: float | None = None
    hi: float | None = None
    fixed: str = ""


class Table:
    """The parameters of one vehicle, in index order (sorted by name), with their live values."""

    def __init__(self, specs: list[Spec], check: Callable[[Table, str, float], str] | None = None) -> None:
        self.specs = sorted(specs, key=lambda s: s.name)
        self.index = {s.name: i for i, s in enumerate(self.specs)}
        self.values = {s.name: _wire(s.value) for s in self.specs}
        self._check = check

    def __getitem__(self, name: str) -> float:
        return self.values[name]

    def __len__(self) -> int:
        return len(self.specs)

    def set(self, name: str, value: float) -> str:
        """Set a parameter; '' on success, else why it was refused (the value is then unchanged)."""
        spec = self.specs[self.index[name]]
        kept = f"kept {self.values[name]:g}"
        if spec.lo is None:
            return f"{name} is read-only: {spec.fixed}"
        if not math.isfinite(value):
            return f"{name}: not a number; {kept}"
        value = _wire(value) if spec.kind == REAL32 else float(round(value))
        if not spec.lo <= value <= spec.hi:
            return f"{name} {value:g} out of range {spec.lo:g}..{spec.hi:g}; {kept}"
        why = self._check(self, name, value) if self._check else ""
        if why:
            return f"{why}; {kept}"
        self.values[name] = value
        return ""


def _wire(value: float) -> float:
    """The value as PARAM_VALUE carries it (float32), so what a vehicle holds is what it reports."""
    return struct.unpack("<f", struct.pack("<f", value))[0]


def _orbit_feasible(speed_ms: float) -> Callable[[Table, str, float], str]:
    """WP_LOITER_RAD must be a circle the aircraft can fly at its bank limit (and the other way round)."""

    def check(table: Table, name: str, value: float) -> str:
        roll = value if name == "ROLL_LIMIT_DEG" else table["ROLL_LIMIT_DEG"]
        radius = value if name == "WP_LOITER_RAD" else table["WP_LOITER_RAD"]
        need_m = turn_radius_km(speed_ms, roll) * 1000.0
        if abs(radius) < need_m:
            return f"WP_LOITER_RAD {abs(radius):.0f} m is tighter than the {need_m:.0f} m turn at {roll:g} deg bank"
        return ""

    return check


def searcher_table(mission: Mission, sysid: int) -> Table:
    """A searcher's parameters."""
    speed_ms = mission.searchers.speed_kmh / 3.6
    return Table(
        [
            *_common(mission, sysid),
            Spec("ROLL_LIMIT_DEG", mission.jsbsim.bank_limit_deg, lo=5.0, hi=60.0),
            Spec("WP_LOITER_RAD", mission.mavlink.loiter_radius_m, INT16, lo=-32767.0, hi=32767.0),
            Spec(
                "AIRSPEED_CRUISE",
                speed_ms,
                fixed=f"the policy is trained for {mission.searchers.speed_kmh:g} km/h (searchers.speed_kmh)",
            ),
        ],
        _orbit_feasible(speed_ms),
    )


def sentinel_table(mission: Mission, sysid: int) -> Table:
    """The sentinel's parameters (all read-only: it orbits the centre whatever is asked)."""
    return Table(_common(mission, sysid))


def _common(mission: Mission, sysid: int) -> list[Spec]:
    cfg = mission.mavlink
    return [
        Spec("SYSID_THISMAV", sysid, INT16, fixed="set by the fleet's layout (mavlink.first_searcher_sysid)"),
        Spec("SYSID_MYGCS", cfg.pilot_sysid, INT16, fixed="the policy process's id (mavlink.pilot_sysid)"),
        Spec("FENCE_RADIUS", mission.area.radius_km * 1000.0, fixed="the surveillance area (area.radius_km)"),
        Spec("AS_DETECT_RAD", mission.detection.radius_km * 1000.0, fixed="the mission's detection.radius_km"),
        Spec("AS_DECISION_S", mission.dt_h * 3600.0, fixed="the policy decides every dt_h"),
    ]


def param_id(msg: Message) -> str:
    """A PARAM_* message's param_id as text (pymavlink gives str or bytes depending on the field)."""
    raw = msg.param_id
    return (raw.decode("ascii", errors="replace") if isinstance(raw, bytes) else str(raw)).split("\0", 1)[0]


def value_frame(codec: Codec, table: Table, name: str) -> bytes:
    """PARAM_VALUE of one parameter, with its index and the table's count."""
    i = table.index[name]
    return codec.encode(
        "PARAM_VALUE",
        param_id=name.encode(),
        param_value=table[name],
        param_type=table.specs[i].kind,
        param_count=len(table),
        param_index=i,
    )
