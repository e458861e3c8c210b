"""The km plane <-> WGS-84 mapping: round trips, scale, and the north rotation of headings."""

from __future__ import annotations

import numpy as np
import pytest

from aerosurv_fdm.geodesy import LocalFrame

FRAME = LocalFrame(45.0, 10.0)
ANGLES = np.linspace(0.0, 2.0 * np.pi, 16, endpoint=False)


def ring(radius_km: float) -> tuple[np.ndarray, np.ndarray]:
    return radius_km * np.cos(ANGLES), radius_km * np.sin(ANGLES)


def test_reference_point_is_the_origin() -> None:
    x, y = FRAME.to_plane(45.0, 10.0)
    assert abs(x) < 1e-9 and abs(y) < 1e-9
    lat, lon = FRAME.to_geodetic(0.0, 0.0)
    assert lat == pytest.approx(45.0, abs=1e-12) and lon == pytest.approx(10.0, abs=1e-12)


@pytest.mark.parametrize("radius_km", [1.0, 100.0, 300.0, 600.0])
def test_plane_round_trip(radius_km: float) -> None:
    x, y = ring(radius_km)
    lat, lon = FRAME.to_geodetic(x, y)
    x2, y2 = FRAME.to_plane(lat, lon)
    assert np.max(np.hypot(x2 - x, y2 - y)) < 1e-8  # km, i.e. 10 micrometres


def test_geodetic_round_trip() -> None:
    lat = np.array([42.0, 45.0, 47.5, 44.1])
    lon = np.array([6.0, 13.9, 10.0, 9.2])
    lat2, lon2 = FRAME.to_geodetic(*FRAME.to_plane(lat, lon))
    np.testing.assert_allclose(lat2, lat, atol=1e-10)
    np.testing.assert_allclose(lon2, lon, atol=1e-10)


def test_scale_matches_the_ellipsoid_radii() -> None:
    """1 km north / east near the origin spans the WGS-84 meridian / prime-vertical arc."""
    a, e2, lat = 6378.137, 0.00669437999014, np.radians(45.0)
    meridian_km = a * (1 - e2) / (1 - e2 * np.sin(lat) ** 2) ** 1.5
    normal_km = a / np.sqrt(1 - e2 * np.sin(lat) ** 2)
    lat_n, lon_n = FRAME.to_geodetic(0.0, 1.0)
    _, lon_e = FRAME.to_geodetic(1.0, 0.0)
    assert np.radians(lat_n - 45.0) * meridian_km == pytest.approx(1.0, rel=1e-6)
    assert np.radians(lon_e - 10.0) * normal_km * np.cos(lat) == pytest.approx(1.0, rel=1e-6)
    assert lon_n == pytest.approx(10.0, abs=1e-12)


def test_north_rotation_follows_meridian_convergence() -> None:
    """Zero on the reference meridian; east of it true north leans west (negative), by ~dlon*sin(lat)."""
    lat, lon = FRAME.to_geodetic(np.array([0.0, 0.0, 300.0, -300.0]), np.array([-200.0, 200.0, 0.0, 0.0]))
    rot = np.degrees(FRAME.north_rotation(lat, lon))
    assert np.all(np.abs(rot[:2]) < 1e-9)
    assert rot[2] == pytest.approx(-(lon[2] - 10.0) * np.sin(np.radians(45.0)), rel=0.02)
    assert -2.8 < rot[2] < -2.5 and rot[3] == pytest.approx(-rot[2], rel=1e-6)


def test_heading_conversions() -> None:
    """At the centre math heading 0 (east) is course 090; round trips hold anywhere in the area."""
    assert FRAME.true_course_deg(0.0, 45.0, 10.0) == pytest.approx(90.0)
    assert FRAME.true_course_deg(np.pi / 2, 45.0, 10.0) == pytest.approx(0.0, abs=1e-9)
    assert FRAME.true_course_deg(np.pi, 45.0, 10.0) == pytest.approx(270.0)
    lat, lon = FRAME.to_geodetic(*ring(300.0))
    heading = np.linspace(-np.pi, np.pi, 16, endpoint=False)
    course = FRAME.true_course_deg(heading, lat, lon)
    np.testing.assert_allclose(FRAME.plane_heading(course, lat, lon), heading, atol=1e-12)


def test_north_rotation_keeps_a_plane_straight_line_straight() -> None:
    """Flying the converted true course at each point along a plane line stays on that line."""
    heading = 0.3
    x, y = np.array([250.0]), np.array([-100.0])
    step_km = 0.5
    for _ in range(60):
        lat, lon = FRAME.to_geodetic(x, y)
        course = np.radians(FRAME.true_course_deg(heading, lat, lon))
        # Move along the true course on the ellipsoid using local metric radii (small step).
        a, e2, phi = 6378.137, 0.00669437999014, np.radians(lat)
        m = a * (1 - e2) / (1 - e2 * np.sin(phi) ** 2) ** 1.5
        n = a / np.sqrt(1 - e2 * np.sin(phi) ** 2)
        lat = lat + np.degrees(step_km * np.cos(course) / m)
        lon = lon + np.degrees(step_km * np.sin(course) / (n * np.cos(phi)))
        x, y = FRAME.to_plane(lat, lon)
    cross = -(x[0] - 250.0) * np.sin(heading) + (y[0] + 100.0) * np.cos(heading)
    assert abs(cross) < 0.05  # km over a 30 km leg; without the rotation it is ~1.3 km


def test_one_point_methods_agree_with_the_array_methods() -> None:
    frame = LocalFrame(45.0, 10.0)
    gen = np.random.default_rng(4)
    x, y = gen.uniform(-350.0, 350.0, 200), gen.uniform(-350.0, 350.0, 200)
    lat, lon = frame.to_geodetic(x, y)
    px, py = frame.to_plane(lat, lon)
    rot = frame.north_rotation(lat, lon)
    for k in range(200):
        assert frame.point_geodetic_rotation(x[k], y[k]) == pytest.approx((lat[k], lon[k], rot[k]), abs=1e-11)
        assert frame.point_plane_rotation(lat[k], lon[k]) == pytest.approx((px[k], py[k], rot[k]), abs=1e-9)
