"""Bindings of the swing generator, the polygons and Section V-A against numpy brute force, and
the Fig. 9 example."""
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import legmotion as lm

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SOLE = np.array([[0.14, 0.069], [-0.077, 0.069], [-0.077, -0.069], [0.14, -0.069]])
MARGIN = 0.03


def rot(yaw):
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s], [s, c]])


def place(points, pose):
    return points @ rot(pose.yaw).T + np.array([pose.x, pose.y])


def normals(poly):
    d = np.roll(poly, -1, axis=0) - poly
    n = np.stack([d[:, 1], -d[:, 0]], axis=1)
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def sat_intersect(a, b):
    """Closed convex polygons (CCW vertex arrays) intersect: no separating edge normal."""
    for p, q in ((a, b), (b, a)):
        for n, v in zip(normals(p), p):
            if (q @ n).min() > n @ v:
                return False
    return True


def random_convex(rng, scale):
    while True:
        pts = rng.uniform(-scale, scale, size=(rng.integers(3, 10), 2))
        try:
            poly = lm.ConvexPolygon.from_points(pts)
        except ValueError:
            continue
        if poly.area() > 0.05 * scale**2:
            return pts, poly


@pytest.fixture
def sole():
    return lm.ConvexPolygon.from_points(SOLE)


def test_polygon_hull_and_membership_match_numpy(sole):
    rng = np.random.default_rng(0)
    assert sole.vertices.shape == (4, 2)
    assert sole.area() == pytest.approx(0.217 * 0.138, abs=1e-12)
    for _ in range(50):
        pts, poly = random_convex(rng, 1.0)
        v = poly.vertices
        # Hull vertices are input points; every input point is inside; CCW strictly convex.
        assert all(np.min(np.linalg.norm(pts - x, axis=1)) == 0.0 for x in v)
        e = np.roll(v, -1, axis=0) - v
        assert np.all(e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0] > 0)
        for p in pts:
            assert poly.signed_distance(p) <= 1e-12
        for q in rng.uniform(-1.5, 1.5, size=(50, 2)):
            inside = np.all(np.sum((q - v) * normals(v), axis=1) <= 0.0)
            if abs(poly.signed_distance(q)) > 1e-9:
                assert poly.contains(q) == inside


def test_minkowski_sum_is_the_sole_overlap_set(sole):
    rng = np.random.default_rng(1)
    for trial in range(40):
        a_pts, a = random_convex(rng, 0.3)
        b_pts, b = random_convex(rng, 0.2)
        yaw = rng.uniform(-np.pi, np.pi)
        region = lm.minkowski_sum(a, b.transformed(lm.Pose2(0.0, 0.0, yaw)).inverted())
        for o in rng.uniform(-0.6, 0.6, size=(100, 2)):
            if abs(region.signed_distance(o)) < 1e-9:
                continue
            hit = sat_intersect(a.vertices, place(b.vertices, lm.Pose2(o[0], o[1], yaw)))
            assert region.contains(o) == hit
    region = lm.forbidden_region(lm.Pose2(0, 0, 0), 0.0, sole, MARGIN)
    assert region.area() == pytest.approx((0.217 * 2 + 0.06) * (0.138 * 2 + 0.06), abs=1e-12)


def test_resolve_overlap_matches_the_support_function_depth(sole):
    # Penetration depth of the origin in F = min over directions u of h_F(u) (support function,
    # h_F = h_support + h_-swing): brute force over 20000 directions, then 20000 more around the
    # best one (h has kinks, so a single grid is only accurate to ~depth * grid step).
    rng = np.random.default_rng(2)

    def directions(center, width):
        u = np.linspace(center - width, center + width, 20000)
        return u, np.stack([np.cos(u), np.sin(u)], axis=1)
    modified = 0
    for _ in range(200):
        support = lm.Pose2(*rng.uniform(-0.2, 0.2, 2), rng.uniform(-np.pi, np.pi))
        landing = lm.Pose2(support.x + rng.uniform(-0.3, 0.3), support.y + rng.uniform(-0.3, 0.3),
                           rng.uniform(-np.pi, np.pi))
        r = lm.resolve_overlap(support, landing, sole, MARGIN)
        grown = sole.grown(MARGIN).transformed(support).vertices
        swing = place(SOLE, landing)
        assert r.modified == sat_intersect(grown, swing)
        if not r.modified:
            continue
        modified += 1
        o = np.array([landing.x, landing.y])

        def depth_over(center, width):
            u, dirs = directions(center, width)
            h = (grown @ dirs.T).max(axis=0) + (-(swing - o) @ dirs.T).max(axis=0) - dirs @ o
            return u[h.argmin()], dirs[h.argmin()], h.min()

        best, _, _ = depth_over(np.pi, np.pi)
        _, best_dir, depth = depth_over(best, 4 * np.pi / 20000)
        assert np.linalg.norm(r.translation) == pytest.approx(depth + lm.kOverlapEpsilon, abs=1e-6)
        assert np.dot(r.translation / np.linalg.norm(r.translation), best_dir) > 0.999
        assert not sat_intersect(grown, place(SOLE, r.landing))
        assert r.landing.yaw == landing.yaw
    assert modified > 30


def test_relaxation_feedback_is_eq10_11():
    out = lm.apply_relaxation_feedback(lm.Pose2(1.0, 2.0, 0.3), np.pi / 2, np.array([0.2, 0.1]), 0.005)
    np.testing.assert_allclose([out.x, out.y], np.array([1.0, 2.0]) - rot(np.pi / 2) @ [0.2, 0.1] * 0.005,
                               atol=1e-15)
    assert out.yaw == 0.3


def test_hoff_arbib_step_follows_the_quintic():
    # Rest-to-rest minimum jerk: x = e (10 s^3 - 15 s^4 + 6 s^5); re-planning stays on it.
    dt, n, goal = 0.005, 40, 0.3
    s = lm.HoffArbibState(0.0)
    for k in range(1, n + 1):
        s = lm.hoff_arbib_step((n - k + 1) * dt, goal, dt, s)
        t = k / n
        assert s.x == pytest.approx(goal * (10 * t**3 - 15 * t**4 + 6 * t**5), abs=1e-12)
    assert (s.x, s.v, s.a) == (goal, 0.0, 0.0)
    # Algorithm 2 as printed diverges for a late change.
    e = lm.HoffArbibState(0.0)
    for k in (3, 2, 1):
        e = lm.hoff_arbib_euler_step(k * dt, 0.001, dt, e)
    assert abs(e.x - 0.001) > 0.01


def test_swing_lands_exactly_and_avoids_the_half_line(sole):
    traj = lm.SwingTrajectory(sole, lm.SwingSettings())
    support, start = lm.Pose2(0, 0, 0), lm.Pose2(-0.25, -0.19, 0)
    landing = lm.resolve_overlap(support, lm.Pose2(0.28, 0.08, 0.2), sole, MARGIN).landing
    traj.start(lm.Side.Right, support, start, landing, 0.7, 0.07)
    assert traj.t_offset() == pytest.approx(0.14) and traj.freeze_window() >= traj.t_offset()
    xy = [np.array([start.x, start.y])]
    z = []
    while not traj.finished():
        path = traj.chosen_path()
        assert not path.crosses_half_line(traj.half_line_origin(), traj.half_line_direction())
        r = traj.update()
        xy.append(r.position[:2])
        z.append(r.position[2])
    r = traj.reference()
    assert (r.position[0], r.position[1], r.position[2]) == (landing.x, landing.y, 0.0)
    assert np.all(r.velocity == 0.0) and np.all(r.acceleration == 0.0) and r.yaw == landing.yaw
    assert max(z) == pytest.approx(0.07, abs=1e-12)
    assert not traj.set_landing(landing)
    # The trajectory never reaches x = 0 on the outside (+y) of the support origin.
    xy = np.array(xy)
    crossing = (np.sign(xy[:-1, 0]) != np.sign(xy[1:, 0])) & (np.maximum(xy[:-1, 1], xy[1:, 1]) > 0)
    assert not crossing.any()


def test_settings_validation_names_the_field(sole):
    s = lm.SwingSettings()
    s.freeze_window_ratio = 0.01
    with pytest.raises(ValueError, match="freeze_window_ratio"):
        s.validate()
    with pytest.raises(ValueError, match="freeze_window_ratio"):
        lm.SwingTrajectory(sole, s)


def test_fig9_example_writes_the_figure(tmp_path):
    out = tmp_path / "fig9.png"
    subprocess.run([sys.executable, os.path.join(ROOT, "examples", "fig9_swing_paths.py"), str(out)],
                   check=True, cwd=tmp_path, timeout=300)
    assert out.exists()
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out.stat().st_size > 30_000
    import matplotlib.image as mpimg

    img = mpimg.imread(out)
    assert img.shape[0] > 500 and img.shape[1] > 500
    assert np.std(img[..., :3]) > 0.05  # not a blank canvas


def test_sided_overlap_removal_does_not_cross_the_legs():
    """A left footstep placed on top of the right sole, slightly to its right, is moved to the
    left (its own side), not across the right leg; the move still removes the overlap and is
    never shorter than the unsided minimum translation."""
    sole = lm.ConvexPolygon.from_points(np.array([[0.14, 0.069], [-0.077, 0.069], [-0.077, -0.069], [0.14, -0.069]]))
    support = lm.Pose2(0.3, -0.1, 0.2)
    rng = np.random.default_rng(3)
    for _ in range(200):
        landing = lm.Pose2(support.x + rng.uniform(-0.15, 0.15), support.y + rng.uniform(-0.15, 0.15),
                           rng.uniform(-0.5, 0.5))
        free = lm.resolve_overlap(support, landing, sole, 0.03)
        sided = lm.resolve_overlap(support, landing, sole, 0.03, lm.Side.Left)
        assert sided.modified == free.modified
        if not sided.modified:
            continue
        assert np.linalg.norm(sided.translation) >= np.linalg.norm(free.translation) - 1e-9
        # Outside the forbidden region afterwards: no overlap left.
        again = lm.resolve_overlap(support, sided.landing, sole, 0.03)
        assert not again.modified
        # Never pushed toward the right (the support leg's far side).
        own = np.array([-math.sin(support.yaw), math.cos(support.yaw)])
        t = np.asarray(sided.translation)
        assert t @ own >= -0.5 * np.linalg.norm(t) - 1e-9
    landing = lm.Pose2(0.3 + 0.01 * math.sin(0.2), -0.1 - 0.01 * math.cos(0.2), 0.2)  # 1 cm right of its centre
    sided = lm.resolve_overlap(support, landing, sole, 0.03, lm.Side.Left)
    own = np.array([-math.sin(0.2), math.cos(0.2)])
    assert np.asarray(sided.translation) @ own > 0.1
