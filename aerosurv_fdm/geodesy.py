"""The mission's km plane <-> WGS-84 latitude/longitude, and plane headings <-> true courses.

Why: the kinematic model, the policy and the sentinel live on a flat plane (x = east, y = north,
km, centred on the area centre); JSBSim and MAVLink live on the WGS-84 ellipsoid. This module is
the one place where the two meet, so both backends and the ground stations agree on where a
searcher is and where it is going.

The plane is the ENU tangent plane at the reference point (orthographic projection): a point on
the ellipsoid surface maps to the east/north components of its offset from the reference, and a
plane point maps back to the ellipsoid point straight below or above it. Altitude is not part of
the plane; take it from the flight model.

Headings: local true north turns inside a fixed tangent plane (about dlon * sin(lat); 2.7 deg at
300 km east or west of a 45 deg N centre). `north_rotation` is the plane bearing of local true
north, clockwise from the plane's +y axis, so that true course = plane course - rotation. A plane
heading here is the project's math angle: rad counter-clockwise from +x (east).
"""

from __future__ import annotations

import math

import numba
import numpy as np

WGS84_A = 6378137.0  # semi-major axis, m
WGS84_F = 1.0 / 298.257223563
WGS84_B = WGS84_A * (1.0 - WGS84_F)
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)  # first eccentricity squared

ArrayLike = float | np.ndarray


def _ecef(lat_rad: ArrayLike, lon_rad: ArrayLike, h_m: ArrayLike = 0.0) -> np.ndarray:
    """Geodetic -> ECEF (m), stacked on the last axis."""
    sin_lat = np.sin(lat_rad)
    n = WGS84_A / np.sqrt(1.0 - WGS84_E2 * sin_lat**2)
    cos_lat = np.cos(lat_rad)
    return np.stack(
        np.broadcast_arrays(
            (n + h_m) * cos_lat * np.cos(lon_rad),
            (n + h_m) * cos_lat * np.sin(lon_rad),
            (n * (1.0 - WGS84_E2) + h_m) * sin_lat,
        ),
        axis=-1,
    )


def _geodetic(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """ECEF (m, last axis) -> geodetic latitude and longitude (rad); Bowring's method, sub-mm at h ~ 0."""
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    r = np.hypot(x, y)
    ep2 = (WGS84_A**2 - WGS84_B**2) / WGS84_B**2
    beta = np.arctan2(WGS84_A * z, WGS84_B * r)
    lat = np.arctan2(z + ep2 * WGS84_B * np.sin(beta) ** 3, r - WGS84_E2 * WGS84_A * np.cos(beta) ** 3)
    return lat, np.arctan2(y, x)


def _local_north(lat_rad: ArrayLike, lon_rad: ArrayLike) -> np.ndarray:
    """Unit vector of local true north in ECEF."""
    return np.stack(
        np.broadcast_arrays(
            -np.sin(lat_rad) * np.cos(lon_rad), -np.sin(lat_rad) * np.sin(lon_rad), np.cos(lat_rad)
        ),
        axis=-1,
    )


def point_true_course(heading_rad: float, rot: float) -> float:
    """One plane heading -> true course (deg, [0, 360)), given the north rotation at the point."""
    course = math.degrees(math.pi / 2.0 - heading_rad - rot) % 360.0
    return 0.0 if course >= 360.0 else course  # -1e-15 % 360 rounds to 360


@numba.njit(cache=True)
def wrap_pi(angle: ArrayLike) -> ArrayLike:
    """Angle (a float or an array) wrapped into [-pi, pi); the one angle wrap of the project.

    Why this formula: it returns an angle already in [-pi, pi) unchanged, bit for bit (the form
    `(a + pi) % (2 pi) - pi` moves it by rounding). Compiled, so the kernels call it too.
    """
    return angle - 2.0 * math.pi * np.floor((angle + math.pi) / (2.0 * math.pi))


def point_plane_heading(course_deg: float, rot: float) -> float:
    """One true course (deg) -> plane heading (rad, [-pi, pi)), given the north rotation at the point."""
    return wrap_pi(math.pi / 2.0 - (math.radians(course_deg) + rot))


class LocalFrame:
    """ENU tangent plane at a reference point; every method is vectorised over numpy arrays."""

    def __init__(self, ref_lat_deg: float, ref_lon_deg: float) -> None:
        self.ref_lat_deg = float(ref_lat_deg)
        self.ref_lon_deg = float(ref_lon_deg)
        lat, lon = np.radians(self.ref_lat_deg), np.radians(self.ref_lon_deg)
        self._origin = _ecef(lat, lon)
        self._east = np.array([-np.sin(lon), np.cos(lon), 0.0])
        self._north = _local_north(lat, lon)
        self._up = np.cross(self._east, self._north)
        self._basis = tuple(tuple(float(c) for c in v) for v in (self._origin, self._east, self._north, self._up))
        ux, uy, uz = self._basis[3]
        self._qa = _WA * (ux * ux + uy * uy) + _WB * uz * uz

    def to_plane(self, lat_deg: ArrayLike, lon_deg: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Geodetic latitude/longitude (deg) of a surface point -> plane (x_km east, y_km north)."""
        d = _ecef(np.radians(lat_deg), np.radians(lon_deg)) - self._origin
        return d @ self._east / 1000.0, d @ self._north / 1000.0

    def to_geodetic(self, x_km: ArrayLike, y_km: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Plane point (km) -> latitude/longitude (deg) of the ellipsoid point on its plane normal."""
        x_m, y_m = np.asarray(x_km, dtype=float) * 1000.0, np.asarray(y_km, dtype=float) * 1000.0
        p = self._origin + x_m[..., None] * self._east + y_m[..., None] * self._north
        # Solve |p + u*up|_ellipsoid = 1 for the root nearest the plane (u <= 0 for |x, y| > 0).
        w = np.array([1.0 / WGS84_A**2, 1.0 / WGS84_A**2, 1.0 / WGS84_B**2])
        qa = np.sum(w * self._up**2)
        qb = 2.0 * np.sum(w * p * self._up, axis=-1)
        qc = np.sum(w * p**2, axis=-1) - 1.0
        u = (-qb + np.sqrt(qb**2 - 4.0 * qa * qc)) / (2.0 * qa)
        lat, lon = _geodetic(p + u[..., None] * self._up)
        return np.degrees(lat), np.degrees(lon)

    def north_rotation(self, lat_deg: ArrayLike, lon_deg: ArrayLike) -> np.ndarray:
        """Plane bearing (rad, clockwise from +y) of local true north at a point; true = plane - this."""
        north = _local_north(np.radians(lat_deg), np.radians(lon_deg))
        return np.arctan2(north @ self._east, north @ self._north)

    def true_course_deg(self, heading_rad: ArrayLike, lat_deg: ArrayLike, lon_deg: ArrayLike) -> np.ndarray:
        """Plane math heading (rad CCW from east) at a point -> true course (deg from north, [0, 360))."""
        plane_course = np.pi / 2.0 - np.asarray(heading_rad)
        course = np.degrees(plane_course - self.north_rotation(lat_deg, lon_deg)) % 360.0
        return np.where(course >= 360.0, 0.0, course)  # -1e-15 % 360 rounds to 360

    def plane_heading(self, course_deg: ArrayLike, lat_deg: ArrayLike, lon_deg: ArrayLike) -> np.ndarray:
        """True course (deg) at a point -> plane math heading (rad CCW from east, [-pi, pi))."""
        plane_course = np.radians(course_deg) + self.north_rotation(lat_deg, lon_deg)
        return wrap_pi(np.pi / 2.0 - plane_course)

    # One point in plain floats: the same formulas as above, for callers that convert a handful of points
    # per step (the MAVLink fleet and pilot), where numpy's per-call cost is 10-20x the arithmetic.

    def point_plane_rotation(self, lat_deg: float, lon_deg: float) -> tuple[float, float, float]:
        """(x km, y km, north rotation rad) of one point: `to_plane` and `north_rotation` for one point."""
        (ox, oy, oz), (ex, ey, ez), (nx, ny, nz), _ = self._basis
        lat, lon = math.radians(lat_deg), math.radians(lon_deg)
        s_lat, c_lat, s_lon, c_lon = math.sin(lat), math.cos(lat), math.sin(lon), math.cos(lon)
        n = WGS84_A / math.sqrt(1.0 - WGS84_E2 * s_lat * s_lat)
        dx, dy, dz = n * c_lat * c_lon - ox, n * c_lat * s_lon - oy, n * (1.0 - WGS84_E2) * s_lat - oz
        tx, ty = -s_lat * c_lon, -s_lat * s_lon  # local true north, (tx, ty, c_lat)
        return (
            (dx * ex + dy * ey + dz * ez) / 1000.0,
            (dx * nx + dy * ny + dz * nz) / 1000.0,
            math.atan2(tx * ex + ty * ey + c_lat * ez, tx * nx + ty * ny + c_lat * nz),
        )

    def point_geodetic_rotation(self, x_km: float, y_km: float) -> tuple[float, float, float]:
        """(lat deg, lon deg, north rotation rad) of one plane point: `to_geodetic` and the rotation there."""
        (ox, oy, oz), (ex, ey, ez), (nx, ny, nz), (ux, uy, uz) = self._basis
        xm, ym = x_km * 1000.0, y_km * 1000.0
        px, py, pz = ox + xm * ex + ym * nx, oy + xm * ey + ym * ny, oz + xm * ez + ym * nz
        qb = 2.0 * (_WA * (px * ux + py * uy) + _WB * pz * uz)
        qc = _WA * (px * px + py * py) + _WB * pz * pz - 1.0
        u = (-qb + math.sqrt(qb * qb - 4.0 * self._qa * qc)) / (2.0 * self._qa)
        x, y, z = px + u * ux, py + u * uy, pz + u * uz
        r = math.hypot(x, y)
        beta = math.atan2(WGS84_A * z, WGS84_B * r)
        num = z + _EP2_B * math.sin(beta) ** 3
        den = r - _E2_A * math.cos(beta) ** 3
        h = math.hypot(num, den)
        s_lat, c_lat, c_lon, s_lon = num / h, den / h, x / r, y / r
        tx, ty = -s_lat * c_lon, -s_lat * s_lon  # local true north, (tx, ty, c_lat)
        rot = math.atan2(tx * ex + ty * ey + c_lat * ez, tx * nx + ty * ny + c_lat * nz)
        return math.degrees(math.atan2(num, den)), math.degrees(math.atan2(y, x)), rot


_WA, _WB = 1.0 / WGS84_A**2, 1.0 / WGS84_B**2  # the ellipsoid's quadratic form
_EP2_B = (WGS84_A**2 - WGS84_B**2) / WGS84_B  # Bowring's e'^2 * b
_E2_A = WGS84_E2 * WGS84_A
