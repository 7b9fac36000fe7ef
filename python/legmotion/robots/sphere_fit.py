"""A few spheres that cover a link's mesh, and the measured quality of any such set.

Fit. The link's surface is sampled (``sample_spacing``); the samples are cut into ``spheres``
slabs along the link's long axis (the foot's: the sole's x axis). Each slab gets the smallest
sphere that holds its samples once inflated by ``slack`` (the minimum enclosing ball of the
slab, radius reduced by ``slack``); the slab boundaries are moved (Nelder-Mead) to minimise the
summed sphere volumes. On a foot the spheres must not stick out of the sole: seen from above,
each sphere stays inside the sole polygon (``footprint``), so that two soles placed the
generator's foot margin apart keep their spheres as far apart as the soles. A sphere clipped by
that rule is centred to minimise the uncovered depth instead (the sole edges are then covered
less; :func:`sphere_quality` reports how much).

Quality (``sphere_quality``), for a link's surface samples S and spheres (c_i, r_i):

.. math::

    e = \\max_{p \\in S} \\min_i (\\lVert p - c_i \\rVert - r_i)

is the inflation that makes the spheres contain every sample (``coverage_error``); the union
volume of the spheres (Monte-Carlo, seeded) is compared with the link's convex hull volume; on a
foot, ``protrusion`` is how far a sphere reaches beyond the sole polygon seen from above, and
``sole_edge_uncovered`` the fraction of the samples within ``edge_band`` of the sole outline
that lie outside every (not inflated) sphere.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np
from scipy.optimize import minimize

from legmotion.robots.sole_fit import convex_hull_2d, inside_distance

__all__ = ["SphereFitSettings", "Sphere", "Footprint", "surface_samples", "fit_spheres",
           "sphere_quality", "union_volume", "QUALITY_INFLATION", "QUALITY_VOLUME_RATIO"]

#: The stated quality bounds: every surface sample inside the spheres inflated by this [m]...
QUALITY_INFLATION = 0.010
#: ...and the spheres' union volume at most this times the link's convex hull volume.
QUALITY_VOLUME_RATIO = 2.0


@dataclass
class SphereFitSettings:
    spheres: int = 4  # per link, at most 4
    sample_spacing: float = 0.005  # [m] mean distance between surface samples is half of it
    slack: float = 0.008  # [m] inflation the fit allows (the stated bound is QUALITY_INFLATION)
    min_radius: float = 0.01  # [m]
    seed: int = 0

    def validate(self) -> None:
        if not isinstance(self.spheres, int) or not (1 <= self.spheres <= 4):
            raise ValueError(f"spheres: must be an integer in [1, 4], got {self.spheres!r}")
        if not (0.0 < self.sample_spacing <= 0.005):
            raise ValueError(f"sample_spacing: must be in (0, 0.005] m, got {self.sample_spacing}")
        if not (0.0 <= self.slack <= QUALITY_INFLATION):
            raise ValueError(f"slack: must be in [0, {QUALITY_INFLATION}] m, got {self.slack}")
        if not (0.0 < self.min_radius < 0.2):
            raise ValueError(f"min_radius: must be in (0, 0.2) m, got {self.min_radius}")


@dataclass
class Sphere:
    center: np.ndarray  # in the link frame [m]
    radius: float  # [m]


@dataclass
class Footprint:
    """A foot's sole seen from above: spheres must stay inside ``polygon`` (sole frame)."""

    sole_in_link: np.ndarray  # [4x4]
    polygon: List[List[float]]
    clearance: float = 0.0  # [m] kept between a sphere's outline and the sole's

    def to_sole(self, p: np.ndarray) -> np.ndarray:
        R, o = self.sole_in_link[:3, :3], self.sole_in_link[:3, 3]
        return (np.atleast_2d(p) - o) @ R

    def bound(self, c: np.ndarray) -> float:
        """The largest radius a sphere centred at ``c`` (link frame) may have."""
        xy = self.to_sole(c)[:, :2]
        return float(inside_distance(self.polygon, xy)[0]) - self.clearance


def surface_samples(mesh, spacing: float, seed: int = 0) -> np.ndarray:
    """Points on the mesh surface, four per ``spacing`` square on average, plus the mesh's
    vertices (its corners and edges, where a covering is worst)."""
    import trimesh

    n = int(math.ceil(4.0 * float(mesh.area) / spacing ** 2))
    pts, _ = trimesh.sample.sample_surface(mesh, n, seed=seed)
    return np.vstack([np.asarray(pts), np.asarray(mesh.vertices)])


def _hull_points(P: np.ndarray) -> np.ndarray:
    if len(P) <= 64:
        return P
    try:
        from scipy.spatial import ConvexHull

        return P[ConvexHull(P).vertices]
    except Exception:  # noqa: BLE001 - flat or degenerate point sets
        return P


def _max_dist(P: np.ndarray, c: np.ndarray) -> float:
    d = P - c
    return float(np.sqrt(np.max(np.einsum("ij,ij->i", d, d))))


def _edge_rows(fp: Footprint):
    """Rows (A, b) of r <= A c + b: the sphere's outline seen from above inside each sole edge."""
    R, o = fp.sole_in_link[:3, :3], fp.sole_in_link[:3, 3]
    P = np.asarray(fp.polygon, dtype=float)
    A, b = [], []
    for i in range(len(P)):
        a0, a1 = P[i], P[(i + 1) % len(P)]
        t = (a1 - a0) / np.linalg.norm(a1 - a0)
        n2 = np.array([-t[1], t[0]])  # inward normal in the sole plane
        n3 = R[:, :2] @ n2  # the same direction in the link frame
        # distance inside this edge of the centre c: n2 . (R^T (c - o))_xy - n2 . a0
        A.append(n3)
        b.append(-float(n3 @ o) - float(n2 @ a0) - fp.clearance)
    return np.array(A), np.array(b)


def _rows(fp: Optional[Footprint], half_spaces) -> Tuple[np.ndarray, np.ndarray]:
    A, b = [np.zeros((0, 3))], [np.zeros(0)]
    if fp is not None:
        a, bb = _edge_rows(fp)
        A.append(a)
        b.append(bb)
    for n, o in half_spaces or []:
        A.append(np.atleast_2d(np.asarray(n, dtype=float)))
        b.append(np.atleast_1d(float(o)))
    return np.vstack(A), np.concatenate(b)


def _sphere_of(P: np.ndarray, s: SphereFitSettings, fp: Optional[Footprint], c0=None,
               half_spaces=None, hull=None) -> Sphere:
    """The smallest sphere holding P once inflated by ``slack``; on a foot, inside the sole from
    above, centred to minimise the depth e by which samples stay outside:

    min  1e3 e + r   s.t.  r <= r_free (the radius without the rows),  |p - c| <= r + slack + e  (p in P),  r <= A c + b (sole edges),
    e >= 0, r >= min_radius; each half-space (n, o) adds the row r <= n . c + o.
    """
    H = _hull_points(P) if hull is None else hull
    if c0 is None:
        c0 = 0.5 * (H.min(axis=0) + H.max(axis=0))
    A, b = _rows(fp, half_spaces)
    r_cap = None
    if len(A):  # never larger than the sphere without the rows (a far centre and a huge radius
        # would also hold every sample)
        r_cap = max(_sphere_of(P, s, None, c0=c0, hull=H).radius, s.min_radius)
    bounds = [(None, None)] * 3 + [(s.min_radius, r_cap), (0.0, None)]
    # active set: the samples farthest from the current centre, grown by the violated ones
    d0 = np.linalg.norm(H - c0, axis=1)
    active = np.argsort(-d0)[:40]
    c = np.asarray(c0, dtype=float)
    for _ in range(8):
        Ha = H[active]
        r0 = max(_max_dist(H, c) - s.slack, s.min_radius)
        if len(A):
            r0 = min(r0, r_cap, max(float(np.min(A @ c + b)), s.min_radius))
        x0 = np.concatenate([c, [r0, max(_max_dist(H, c) - r0 - s.slack, 0.0)]])
        cons = [{"type": "ineq",
                 "fun": lambda x, Ha=Ha: (x[3] + s.slack + x[4]) ** 2 - np.einsum("ij,ij->i", Ha - x[:3], Ha - x[:3]),
                 "jac": lambda x, Ha=Ha: np.column_stack([2.0 * (Ha - x[:3]),
                                                          np.full(len(Ha), 2.0 * (x[3] + s.slack + x[4])),
                                                          np.full(len(Ha), 2.0 * (x[3] + s.slack + x[4]))])}]
        if len(A):
            cons.append({"type": "ineq", "fun": lambda x: A @ x[:3] + b - x[3],
                         "jac": lambda x: np.column_stack([A, -np.ones(len(A)), np.zeros(len(A))])})
        res = minimize(lambda x: 1e3 * x[4] + x[3], x0, jac=lambda x: np.array([0, 0, 0, 1.0, 1e3]),
                       method="SLSQP", bounds=bounds, constraints=cons,
                       options={"maxiter": 100, "ftol": 1e-10})
        x = res.x
        c = np.asarray(x[:3])
        d = np.linalg.norm(H - c, axis=1)
        viol = np.where(d > x[3] + s.slack + x[4] + 1e-5)[0]
        if len(viol) == 0:
            break
        active = np.union1d(active, viol[np.argsort(-d[viol])[:40]])
    r = max(_max_dist(H, c) - s.slack, s.min_radius)
    if len(A):
        r = min(r, r_cap, float(np.min(A @ c + b)))
    return Sphere(c, float(max(r, 1e-4)))


def _gap(points: np.ndarray, spheres: Sequence[Sphere]) -> np.ndarray:
    """min_i (|p - c_i| - r_i) per point: > 0 outside every sphere."""
    g = np.full(len(points), np.inf)
    for s in spheres:
        g = np.minimum(g, np.linalg.norm(points - s.center, axis=1) - s.radius)
    return g


def _score(P, spheres):
    g = _gap(P, spheres)
    return (round(float(g.max()), 4), sum(sp.radius ** 3 for sp in spheres))


def _refine(P, labels, n, s, fp, hs, iterations=6):
    spheres = None
    best = None
    for _ in range(iterations):
        spheres = [_sphere_of(P[labels == k], s, fp, half_spaces=hs) for k in range(n) if np.any(labels == k)]
        sc = _score(P, spheres)
        if best is None or sc < best[0]:
            best = (sc, spheres)
        G = np.stack([np.linalg.norm(P - sp.center, axis=1) - sp.radius for sp in spheres], axis=1)
        new = np.argmin(G, axis=1)
        if np.array_equal(new, labels):
            break
        labels = new
        n = len(spheres)
    return best


def fit_spheres(points: np.ndarray, settings: SphereFitSettings = SphereFitSettings(),
                axis: Optional[np.ndarray] = None, footprint: Optional[Footprint] = None,
                half_spaces=None) -> List[Sphere]:
    """At most ``settings.spheres`` spheres covering ``points`` (link frame), see the module doc.

    ``half_spaces``: rows (n, o) that keep each sphere on one side of a plane (r <= n . c + o,
    n a unit vector): the fit keeps the shanks of a standing robot ``d_s`` + 1 cm apart with one.
    """
    settings.validate()
    P = np.asarray(points, dtype=float)
    if axis is None:
        c = P.mean(axis=0)
        axis = np.linalg.svd(P - c, full_matrices=False)[2][0]
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    n = settings.spheres
    # a subsample for the clustering (the final quality is measured on every sample)
    rng = np.random.default_rng(settings.seed)
    Q = P if len(P) <= 3000 else P[rng.choice(len(P), 3000, replace=False)]
    t = Q @ axis
    starts = [np.minimum((n * (t - t.min()) / (np.ptp(t) + 1e-12)).astype(int), n - 1)]
    try:
        from scipy.cluster.vq import kmeans2

        for seed in range(3):
            _, lab = kmeans2(Q, n, seed=settings.seed + seed, minit="++")
            starts.append(lab)
    except Exception:  # noqa: BLE001
        pass
    best = None
    for lab in starts:
        r = _refine(Q, lab, n, settings, footprint, half_spaces)
        if r is not None and (best is None or r[0] < best[0]):
            best = r
    spheres = best[1]
    # grow to the full sample set: each sphere keeps its centre, radius to cover its points
    G = np.stack([np.linalg.norm(P - sp.center, axis=1) - sp.radius for sp in spheres], axis=1)
    lab = np.argmin(G, axis=1)
    return [_sphere_of(P[lab == k], settings, footprint, c0=sp.center, half_spaces=half_spaces) for k, sp in enumerate(spheres)
            if np.any(lab == k)]


def union_volume(spheres: Sequence[Sphere], samples: int = 200_000, seed: int = 0) -> float:
    """Volume of the union of spheres [m^3], Monte-Carlo in their bounding box (seeded)."""
    C = np.array([s.center for s in spheres])
    r = np.array([s.radius for s in spheres])
    lo, hi = (C - r[:, None]).min(axis=0), (C + r[:, None]).max(axis=0)
    X = np.random.default_rng(seed).uniform(lo, hi, size=(samples, 3))
    inside = np.zeros(samples, dtype=bool)
    for c, rr in zip(C, r):
        inside |= np.einsum("ij,ij->i", X - c, X - c) <= rr * rr
    return float(np.prod(hi - lo) * inside.mean())


def sphere_quality(points: np.ndarray, spheres: Sequence[Sphere], hull_volume: float,
                   footprint: Optional[Footprint] = None, edge_band: float = 0.01) -> dict:
    """Coverage, volume and (on a foot) sole facts of a set of spheres on one link."""
    g = _gap(np.asarray(points, dtype=float), spheres)
    vol = union_volume(spheres)
    q = {
        "spheres": len(spheres),
        "samples": int(len(points)),
        "coverage_error": float(g.max()),  # the inflation that contains every sample [m]
        "coverage_error_p99": float(np.percentile(g, 99)),
        "outside_inflated_fraction": float(np.mean(g > QUALITY_INFLATION)),
        "union_volume": vol,
        "hull_volume": float(hull_volume),
        "volume_ratio": vol / hull_volume if hull_volume > 0 else math.inf,
    }
    if footprint is not None:
        q["protrusion"] = max(s.radius - footprint.bound(s.center) - footprint.clearance for s in spheres)
        local = footprint.to_sole(np.asarray(points, dtype=float))
        d = inside_distance(footprint.polygon, local[:, :2])
        band = np.abs(d) <= edge_band
        q["sole_edge_samples"] = int(band.sum())
        # away from the sole's outline (seen from above), where the no-protrusion rule does not bind
        q["coverage_error_inside_edges"] = float(g[~band].max()) if (~band).any() else 0.0
        q["sole_edge_uncovered"] = float(np.mean(g[band] > 0.0)) if band.any() else 0.0
        q["sole_edge_uncovered_inflated"] = float(np.mean(g[band] > QUALITY_INFLATION)) if band.any() else 0.0
    return q
