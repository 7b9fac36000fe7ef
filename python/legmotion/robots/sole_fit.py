"""A sole frame and a sole polygon from the lowest flat face of a foot's mesh.

The foot touches flat ground with the face of its convex hull that points down. The points of the
hull within ``plane_tolerance`` of the lowest point (along the link's "down" direction in the
fitting posture) are that face; a plane fitted to them (least squares) gives the sole's normal
when it is within ``max_tilt`` of "down". The sole frame has its origin where the foot link's
origin projects onto that plane, z up out of the sole, x along the robot's forward direction
projected onto the plane. The polygon is the 2-D convex hull of the face's points in that frame,
reduced to at most ``max_vertices`` by dropping the vertex whose removal loses the least area
(every reduction stays inside the contact face), then moved ``inset`` inward.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Sequence

import numpy as np

from legmotion.hull import convex_hull_2d

__all__ = ["SoleFitSettings", "SoleFit", "fit_sole", "convex_hull_2d", "polygon_area",
           "inset_polygon", "inside_distance"]


@dataclass
class SoleFitSettings:
    plane_tolerance: float = 0.002  # [m] hull points this close to the lowest plane form the face
    max_tilt_deg: float = 10.0  # a fitted normal further from "down" is not trusted
    snap_tilt_deg: float = 0.5  # a fitted normal closer than this to "down" is taken as "down"
    max_vertices: int = 12
    inset: float = 0.0  # [m]

    def validate(self) -> None:
        if not (0.0 < self.plane_tolerance < 0.05):
            raise ValueError(f"plane_tolerance: must be in (0, 0.05) m, got {self.plane_tolerance}")
        if not (0.0 <= self.max_tilt_deg < 45.0):
            raise ValueError(f"max_tilt_deg: must be in [0, 45), got {self.max_tilt_deg}")
        if self.max_vertices < 3 or self.max_vertices > 16:
            raise ValueError(f"max_vertices: must be in [3, 16], got {self.max_vertices}")
        if not (0.0 <= self.inset < 0.02):
            raise ValueError(f"inset: must be in [0, 0.02) m, got {self.inset}")


@dataclass
class SoleFit:
    sole_in_link: np.ndarray  # [4x4] the sole frame in the foot link
    polygon: List[List[float]]  # counter-clockwise, sole frame [m]
    face_area: float  # [m^2] area of the contact face's convex hull
    face_points: int
    tilt_deg: float  # angle between the fitted normal and "down"


def polygon_area(poly: Sequence[Sequence[float]]) -> float:
    P = np.asarray(poly, dtype=float)
    return 0.5 * float(np.sum(P[:, 0] * np.roll(P[:, 1], -1) - P[:, 1] * np.roll(P[:, 0], -1)))


def _reduce(poly: np.ndarray, n: int) -> np.ndarray:
    P = [p for p in poly]
    while len(P) > n:
        areas = []
        for i in range(len(P)):
            a, b, c = P[i - 1], P[i], P[(i + 1) % len(P)]
            areas.append(abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])))
        P.pop(int(np.argmin(areas)))
    return np.array(P)


def inset_polygon(poly: np.ndarray, d: float) -> np.ndarray:
    """The convex CCW polygon with every edge moved ``d`` inward (edge lines intersected)."""
    P = np.asarray(poly, dtype=float)
    n = len(P)
    if d == 0.0:
        return P.copy()
    lines = []
    for i in range(n):
        a, b = P[i], P[(i + 1) % n]
        t = (b - a) / np.linalg.norm(b - a)
        nrm = np.array([-t[1], t[0]])  # inward for CCW
        lines.append((a + d * nrm, t))
    out = []
    for i in range(n):
        (p1, t1), (p2, t2) = lines[i - 1], lines[i]
        A = np.array([t1, -t2]).T
        s = np.linalg.solve(A, p2 - p1)
        out.append(p1 + s[0] * t1)
    return np.array(out)


def inside_distance(poly: Sequence[Sequence[float]], xy: np.ndarray) -> np.ndarray:
    """Distance from points to the outline of a convex CCW polygon, positive inside, negative
    outside (the largest edge-line violation outside: exact near the edges, a bound at corners)."""
    P = np.asarray(poly, dtype=float)
    X = np.atleast_2d(np.asarray(xy, dtype=float))
    d = np.full(len(X), np.inf)
    for i in range(len(P)):
        a, b = P[i], P[(i + 1) % len(P)]
        t = (b - a) / np.linalg.norm(b - a)
        nrm = np.array([-t[1], t[0]])
        d = np.minimum(d, (X - a) @ nrm)
    return d


def fit_sole(vertices: np.ndarray, down: np.ndarray, forward: np.ndarray,
             settings: SoleFitSettings = SoleFitSettings()) -> SoleFit:
    """Sole frame and polygon of a foot whose mesh vertices are given in the foot link frame.

    ``down`` and ``forward`` are the world's -z and x axes in the link frame in the fitting posture.
    """
    settings.validate()
    V = np.asarray(vertices, dtype=float)
    down = np.asarray(down, dtype=float) / np.linalg.norm(down)
    h = V @ down
    face = V[h >= h.max() - settings.plane_tolerance]
    normal, tilt = down, 0.0
    if len(face) >= 3:
        c = face.mean(axis=0)
        _, s, vt = np.linalg.svd(face - c)
        n = vt[2] * (1.0 if vt[2] @ down > 0 else -1.0)
        ang = math.degrees(math.acos(min(1.0, float(n @ down))))
        if s[1] > 1e-4 and ang <= settings.max_tilt_deg:
            tilt = ang
            if ang > settings.snap_tilt_deg:  # a nearly level face is taken as level
                normal = n
    hn = V @ normal
    depth = float(hn.max())  # the lowest plane: {p : p . normal = depth}
    face = V[hn >= depth - settings.plane_tolerance]
    z = -normal
    x = np.asarray(forward, dtype=float) - (np.asarray(forward, dtype=float) @ z) * z
    if np.linalg.norm(x) < 1e-6:
        raise ValueError("the sole's normal is parallel to the forward direction")
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    R = np.column_stack([x, y, z])
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = np.round(depth * normal, 4)  # the link origin projected onto the plane [0.1 mm]
    local = (face - T[:3, 3]) @ R
    hull = convex_hull_2d(local[:, :2])
    if len(hull) < 3:
        raise ValueError("the lowest face of the foot is not a polygon (fewer than 3 points)")
    area = polygon_area(hull)
    poly = inset_polygon(_reduce(hull, settings.max_vertices), settings.inset)
    poly = np.round(poly, 4)
    return SoleFit(T, [[float(a), float(b)] for a, b in poly], area, len(face), tilt)
