"""The mission protocol, download only: home as the mission, the area as a fence, home as the rally point.

Why: ground stations download mission, fence and rally lists on connect (QGroundControl's initial
connect waits for all three). A searcher has no route to give: in AUTO the policy flies it, so an
upload is refused with MAV_MISSION_UNSUPPORTED and a STATUSTEXT saying so. What there is to
download is true: seq 0 of the mission is home (as on ArduPilot), the fence is the surveillance
circle as one circular inclusion fence, the rally point is home. Home is where the vehicle starts, at
the altitude it flies (HOME_POSITION says the same), so both carry it as an altitude above mean sea level.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from aerosurv_fdm.mavlink import constants as mav
from aerosurv_fdm.mavlink.codec import Codec
from aerosurv_fdm.mavlink.constants import Message

UPLOAD_REFUSED = "mission upload refused: in AUTO the policy flies, there is no route to load"
TYPE_NAMES = {mav.MISSION_TYPE_MISSION: "mission", mav.MISSION_TYPE_FENCE: "fence", mav.MISSION_TYPE_RALLY: "rally"}


@dataclass(frozen=True)
class Item:
    """One mission item as MISSION_ITEM_INT carries it (lat/lon deg, z m in `frame`)."""

    command: int
    frame: int
    lat_deg: float
    lon_deg: float
    z_m: float
    param1: float = 0.0


@dataclass
class Answer:
    """Frames for the requester, and if it was refused, the counter to bump and why."""

    frames: list[bytes]
    refused: str = ""
    reason: str = ""


class MissionLists:
    """The three lists of one vehicle."""

    def __init__(
        self, home: tuple[float, float], centre: tuple[float, float], area_radius_m: float, home_alt_m: float
    ) -> None:
        self.lists = {
            mav.MISSION_TYPE_MISSION: [Item(mav.CMD_NAV_WAYPOINT, mav.FRAME_GLOBAL, *home, home_alt_m)],
            mav.MISSION_TYPE_FENCE: [
                Item(mav.CMD_NAV_FENCE_CIRCLE_INCLUSION, mav.FRAME_GLOBAL, *centre, 0.0, param1=area_radius_m)
            ],
            mav.MISSION_TYPE_RALLY: [
                Item(mav.CMD_NAV_RALLY_POINT, mav.FRAME_GLOBAL, *home, home_alt_m)
            ],
        }

    def handle(self, codec: Codec, msg: Message) -> Answer:
        kind = msg.get_type()
        mission_type = getattr(msg, "mission_type", 0)
        to = dict(target_system=msg.get_srcSystem(), target_component=msg.get_srcComponent())
        if kind == "MISSION_ACK":  # the end of a download
            return Answer([])
        items = self.lists.get(mission_type)
        if kind in ("MISSION_COUNT", "MISSION_ITEM", "MISSION_ITEM_INT", "MISSION_CLEAR_ALL"):
            ack = _ack(codec, to, mav.MISSION_UNSUPPORTED, mission_type)
            return Answer([ack], "mission_upload_refused", UPLOAD_REFUSED)
        if items is None:
            ack = _ack(codec, to, mav.MISSION_UNSUPPORTED, mission_type)
            return Answer([ack], "mission_bad_type", f"no mission type {mission_type} (0 mission, 1 fence, 2 rally)")
        if kind == "MISSION_REQUEST_LIST":
            return Answer([codec.encode("MISSION_COUNT", **to, count=len(items), mission_type=mission_type)])
        if kind in ("MISSION_REQUEST_INT", "MISSION_REQUEST"):
            if not 0 <= msg.seq < len(items):
                ack = _ack(codec, to, mav.MISSION_INVALID_SEQUENCE, mission_type)
                return Answer([ack], "mission_bad_seq", f"{TYPE_NAMES[mission_type]} has no item {msg.seq}")
            return Answer([_item(codec, to, items[msg.seq], msg.seq, mission_type, kind == "MISSION_REQUEST_INT")])
        return Answer([], "ignored", kind)


def _ack(codec: Codec, to: dict[str, int], result: int, mission_type: int) -> bytes:
    return codec.encode("MISSION_ACK", **to, type=result, mission_type=mission_type if 0 <= mission_type < 256 else 0)


def _item(codec: Codec, to: dict[str, int], item: Item, seq: int, mission_type: int, as_int: bool) -> bytes:
    fields = dict(
        **to,
        seq=seq,
        frame=item.frame,
        command=item.command,
        current=0,
        autocontinue=1,
        param1=item.param1,
        param2=0.0,
        param3=0.0,
        param4=0.0,
        z=item.z_m,
        mission_type=mission_type,
    )
    if as_int:
        return codec.encode("MISSION_ITEM_INT", **fields, x=round(item.lat_deg * 1e7), y=round(item.lon_deg * 1e7))
    return codec.encode("MISSION_ITEM", **fields, x=item.lat_deg, y=item.lon_deg)


def is_guided_goto(msg: Message) -> bool:
    """ArduPlane's legacy "guided go-to": a MISSION_ITEM(_INT) with current = 2 (not an upload)."""
    return msg.get_type() in ("MISSION_ITEM", "MISSION_ITEM_INT") and msg.current == 2


def goto_position(msg: Message) -> tuple[float, float]:
    """(lat, lon) deg of a guided go-to item (NaN if the message cannot say)."""
    if msg.get_type() == "MISSION_ITEM_INT":
        return msg.x / 1e7, msg.y / 1e7
    return (float(msg.x), float(msg.y)) if math.isfinite(msg.x) and math.isfinite(msg.y) else (math.nan, math.nan)
