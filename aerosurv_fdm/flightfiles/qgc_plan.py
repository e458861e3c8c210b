"""A QGroundControl .plan file of a mission: the surveillance circle as the fence, every searcher's mission
items and rally point, exactly what the vehicles hand out over the mission protocol.

Why: planners open missions in QGroundControl. The items are taken from the vehicles' own lists
(`mavlink.mission_items.MissionLists`, built as the fleet builds them), so the file cannot drift from what a
ground station downloads. One plan holds the whole team: the mission items are searcher 1's, then searcher
2's, ... (each searcher's list is its home waypoint), the planned home is searcher 1's, a rally point per
searcher, and one circular inclusion fence (every vehicle hands out the same one).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pymavlink.dialects.v20 import common as mav

if TYPE_CHECKING:
    from aerosurv_fdm.mavlink.mission_items import Item
    from aerosurv_fdm.mission import Mission

FIRMWARE_ARDUPILOT, VEHICLE_FIXED_WING = 3, 1


def vehicle_lists(mission: Mission) -> list[dict[int, list[Item]]]:
    """Per searcher, its mission, fence and rally lists (keyed by MAV_MISSION_TYPE), as the fleet gives them."""
    from aerosurv_fdm.flightfiles.build import frame_of
    from aerosurv_fdm.mavlink.mission_items import MissionLists
    from aerosurv_fdm.world.episodes import searcher_start

    frame = frame_of(mission)
    xy, _ = searcher_start(mission)
    lat, lon = frame.to_geodetic(xy[:, 0], xy[:, 1])
    centre = (frame.ref_lat_deg, frame.ref_lon_deg)
    return [MissionLists((float(a), float(o)), centre, mission.area.radius_km * 1000.0,
                         mission.jsbsim.altitude_m).lists for a, o in zip(lat, lon)]


def _simple(item: Item, jump: int) -> dict[str, Any]:
    return {"type": "SimpleItem", "command": item.command, "frame": item.frame, "autoContinue": True,
            "doJumpId": jump, "params": [item.param1, 0, 0, 0, item.lat_deg, item.lon_deg, item.z_m]}


def plan(mission: Mission) -> dict[str, Any]:
    """The .plan document (JSON-ready)."""
    lists = vehicle_lists(mission)
    items = [item for v in lists for item in v[mav.MAV_MISSION_TYPE_MISSION]]
    fences = {(f.lat_deg, f.lon_deg, f.param1, f.command) for v in lists for f in v[mav.MAV_MISSION_TYPE_FENCE]}
    home = items[0]
    return {
        "fileType": "Plan",
        "version": 1,
        "groundStation": "QGroundControl",
        "mission": {"version": 2, "firmwareType": FIRMWARE_ARDUPILOT, "vehicleType": VEHICLE_FIXED_WING,
                    "cruiseSpeed": round(mission.searchers.speed_kmh / 3.6, 3), "hoverSpeed": 0,
                    "plannedHomePosition": [home.lat_deg, home.lon_deg, home.z_m],
                    "items": [_simple(item, k + 1) for k, item in enumerate(items)]},
        "geoFence": {"version": 2, "polygons": [],
                     "circles": [{"circle": {"center": [lat, lon], "radius": radius},
                                  "inclusion": cmd == mav.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION, "version": 1}
                                 for lat, lon, radius, cmd in sorted(fences)]},
        "rallyPoints": {"version": 2, "points": [[r.lat_deg, r.lon_deg, r.z_m] for v in lists
                                                 for r in v[mav.MAV_MISSION_TYPE_RALLY]]},
    }


def write_plan(path: str | Path, mission: Mission) -> Path:
    path = Path(path)
    path.write_text(json.dumps(plan(mission), indent=2) + "\n", encoding="utf-8")
    return path
