"""`aerosurv export MISSION --plan FILE`: a QGroundControl plan whose items are the ones every vehicle hands out
over the mission protocol (downloaded here as a ground station does)."""

from __future__ import annotations

import json

import pytest
from support.mavlink import make_fleet
from test_mavlink_missions import _download

from aerosurv_fdm.cli import main
from aerosurv_fdm.mavlink import link


@pytest.mark.parametrize("overrides", [(), ("searchers.count=4",)])
def test_plan_items_are_what_the_vehicles_hand_out(tmp_path, capsys, overrides):
    mission, fleet, gcs = make_fleet(overrides=overrides)
    path = tmp_path / "m.plan"
    (tmp_path / "defaults.yaml").write_text("")  # every field at its default, as make_fleet's mission
    argv = ["export", str(tmp_path / "defaults.yaml"), "--plan", str(path)]
    sets = [a for o in overrides for a in ("--set", o)]
    assert main([*argv, *sets]) == 0 and "wrote" in capsys.readouterr().out
    plan = json.loads(path.read_text())
    assert (plan["fileType"], plan["version"], plan["groundStation"]) == ("Plan", 1, "QGroundControl")
    assert plan["mission"]["version"] == 2 and plan["mission"]["firmwareType"] == 3
    assert plan["mission"]["vehicleType"] == 1 and plan["geoFence"]["version"] == 2
    assert plan["rallyPoints"]["version"] == 2
    got = {"mission": [], "fence": set(), "rally": []}
    for v in fleet.searchers:
        for item in _download(fleet, gcs, v.sysid, link.MISSION_TYPE_MISSION):
            got["mission"].append((item.command, item.frame, item.param1, item.x / 1e7, item.y / 1e7, item.z))
        for item in _download(fleet, gcs, v.sysid, link.MISSION_TYPE_FENCE):
            got["fence"].add((item.x / 1e7, item.y / 1e7, item.param1, item.command))
        for item in _download(fleet, gcs, v.sysid, link.MISSION_TYPE_RALLY):
            got["rally"].append((item.x / 1e7, item.y / 1e7, item.z))
    items = plan["mission"]["items"]
    assert len(items) == len(got["mission"]) == mission.searchers.count
    for k, (item, (command, frame, p1, lat, lon, z)) in enumerate(zip(items, got["mission"])):
        assert item["type"] == "SimpleItem" and item["doJumpId"] == k + 1 and item["autoContinue"] is True
        assert (item["command"], item["frame"]) == (command, frame)
        assert item["params"][0] == pytest.approx(p1) and item["params"][6] == pytest.approx(z)
        assert item["params"][4:6] == pytest.approx([lat, lon], abs=1e-7)  # MISSION_ITEM_INT: degE7
    assert plan["mission"]["plannedHomePosition"][:2] == pytest.approx(items[0]["params"][4:6])
    (fence,) = got["fence"]
    (circle,) = plan["geoFence"]["circles"]
    assert circle["inclusion"] is True and circle["circle"]["radius"] == pytest.approx(fence[2])
    assert circle["circle"]["center"] == pytest.approx(list(fence[:2]), abs=1e-7)
    assert fence[2] == mission.area.radius_km * 1000.0 and plan["geoFence"]["polygons"] == []
    assert len(plan["rallyPoints"]["points"]) == len(got["rally"])
    for point, (lat, lon, z) in zip(plan["rallyPoints"]["points"], got["rally"]):
        assert point == pytest.approx([lat, lon, z], abs=1e-7)
