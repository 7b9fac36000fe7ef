"""Multi-body ZMP: properties checked on every robot model (bundled hrp2like and a test biped
with a locked torso joint)."""
import math
import time

import numpy as np
import pinocchio as pin
import pytest

from robot_fixtures import make_test_robot
from legmotion.multibody_zmp import (GRAVITY, MultibodyModel, poses_to_configurations,
                                     quaternions_from_rotations, zmp_from_momentum)


@pytest.fixture(scope="module", params=["hrp2like", "testbiped"])
def robot(request, tmp_path_factory):
    if request.param == "hrp2like":
        from legmotion.robot_config import load_robot_config

        config, info = load_robot_config("hrp2like")
    else:
        config, info = make_test_robot(str(tmp_path_factory.mktemp("robot")))
    return MultibodyModel.from_robot_info(info), np.asarray(config.half_sitting, float), info


def pose(p, rpy):
    H = np.eye(4)
    H[:3, :3] = pin.rpy.rpyToMatrix(*rpy)
    H[:3, 3] = p
    return H


def test_model_keeps_only_the_leg_joints(robot):
    mb, _, info = robot
    assert mb.model.nq == 7 + 12 and mb.model.nv == 6 + 12
    assert mb.mass > 0
    assert np.all(mb.velocity_limits > 0) and np.all(np.isfinite(mb.velocity_limits))


def test_static_posture_gives_the_com_projection(robot):
    """Standing still, whatever the waist pose: the ZMP is the ground projection of the COM."""
    mb, hs, _ = robot
    n = 50
    t = np.arange(n) * 0.005
    W = np.tile(pose([0.3, -0.2, 0.65], [0.05, -0.1, 1.2]), (n, 1, 1))
    q = np.tile(hs + 0.1 * np.sin(np.arange(12)), (n, 1))
    r = mb.zmp(t, W, q)
    qs = mb.configurations(W, q)
    com = pin.centerOfMass(mb.model, mb.data, qs[0])
    np.testing.assert_allclose(r.com, np.tile(com, (n, 1)), atol=1e-12)
    np.testing.assert_allclose(r.zmp, np.tile(com[:2], (n, 1)), atol=1e-9)
    np.testing.assert_allclose(r.angular_momentum, 0.0, atol=1e-9)


@pytest.mark.parametrize("acc", [(0.8, -0.5, 0.0), (-0.3, 0.2, 1.5)])
def test_rigid_robot_with_constant_acceleration_follows_the_cart_table(robot, acc):
    """A rigid robot translating with constant acceleration a: no angular momentum about the COM,
    c'' = a, so p = c_xy - c_z a_xy / (g + a_z) exactly; the finite differences are exact for a
    quadratic trajectory, the ends included."""
    mb, hs, _ = robot
    a = np.array(acc)
    n = 200
    t = np.arange(n) * 0.005
    p0, v0 = np.array([0.0, 0.0, 0.65]), np.array([0.1, 0.05, 0.0])
    W = np.tile(pose(p0, [0.0, 0.0, 0.4]), (n, 1, 1))
    W[:, :3, 3] = p0 + np.outer(t, v0) + 0.5 * np.outer(t * t, a)
    q = np.tile(hs, (n, 1))
    r = mb.zmp(t, W, q)
    np.testing.assert_allclose(r.com_acceleration, np.tile(a, (n, 1)), atol=1e-7)
    expected = r.com[:, :2] - r.com[:, 2:3] * a[:2] / (GRAVITY + a[2])
    np.testing.assert_allclose(r.zmp, expected, atol=1e-8)


def _yaw_matrix(psi):
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_moving_joints_match_the_ground_wrench_of_inverse_dynamics(robot):
    """Independent check for a general motion (waist translating and turning, every joint
    moving): the ZMP of the ground reaction wrench that RNEA needs for the exact velocities and
    accelerations. The momentum route uses finite differences at 2 ms: the error is O(dt^2)."""
    mb, hs, _ = robot
    dt, n = 0.002, 600
    t = np.arange(n) * dt
    w = 2 * math.pi * np.array([0.7, 1.1, 0.5])
    amp = np.array([0.05, 0.04, 0.02])
    p = np.array([0.0, 0.0, 0.62]) + amp * np.sin(np.outer(t, w))
    pd = amp * w * np.cos(np.outer(t, w))
    pdd = -amp * w * w * np.sin(np.outer(t, w))
    psi, psid, psidd = 0.3 * np.sin(2.0 * t), 0.6 * np.cos(2.0 * t), -1.2 * np.sin(2.0 * t)
    jw = 2 * math.pi * np.linspace(0.4, 1.2, 12)
    ja = 0.08 * np.ones(12)
    q = hs + ja * np.sin(np.outer(t, jw))
    qd = ja * jw * np.cos(np.outer(t, jw))
    qdd = -ja * jw * jw * np.sin(np.outer(t, jw))
    W = np.tile(np.eye(4), (n, 1, 1))
    for k in range(n):
        W[k, :3, :3] = _yaw_matrix(psi[k])
        W[k, :3, 3] = p[k]
    r = mb.zmp(t, W, q)
    qs = mb.configurations(W, q)
    ez = np.array([0.0, 0.0, 1.0])
    ref = np.empty((n, 2))
    for k in range(n):
        R = W[k, :3, :3]
        om = psid[k] * ez  # local = world for a rotation about z
        v = np.zeros(mb.model.nv)
        a = np.zeros(mb.model.nv)
        v[:3] = R.T @ pd[k]
        v[3:6] = om
        a[:3] = R.T @ pdd[k] - np.cross(om, R.T @ pd[k])
        a[3:6] = psidd[k] * ez
        v[mb.v_index] = qd[k]
        a[mb.v_index] = qdd[k]
        tau = pin.rnea(mb.model, mb.data, qs[k], v, a)
        f = R @ tau[:3]
        mom = R @ tau[3:6] + np.cross(p[k], f)  # about the world origin
        ref[k] = [-mom[1] / f[2], mom[0] / f[2]]
    err = np.linalg.norm(r.zmp - ref, axis=1)
    assert np.max(err[2:-2]) < 2e-4, np.max(err[2:-2])
    assert np.max(err) < 2e-3  # second-order one-sided ends


def test_zmp_formula_moment_balance():
    """(c - p) x m (c'' + g e_z) + L' has no horizontal component at the returned p."""
    rng = np.random.default_rng(3)
    n = 20
    c = rng.uniform(-1, 1, (n, 3)) + [0, 0, 1.0]
    a = rng.uniform(-2, 2, (n, 3))
    ld = rng.uniform(-5, 5, (n, 3))
    m = 42.0
    z = zmp_from_momentum(c, a, ld, m)
    p = np.concatenate([z, np.zeros((n, 1))], axis=1)
    moment = np.cross(c - p, m * (a + [0, 0, GRAVITY])) + ld
    np.testing.assert_allclose(moment[:, :2], 0.0, atol=1e-9)


def test_quaternions_match_pinocchio_and_are_continuous():
    rng = np.random.default_rng(0)
    Rs = np.array([pin.rpy.rpyToMatrix(*rng.uniform(-math.pi, math.pi, 3)) for _ in range(200)])
    Q = quaternions_from_rotations(Rs, continuous=False)
    for R, qv in zip(Rs, Q):
        np.testing.assert_allclose(pin.Quaternion(qv[3], *qv[:3]).matrix(), R, atol=1e-12)
        assert qv[3] >= 0
    # a slow full turn about z: consecutive quaternions stay close (no sign flip at 180 deg)
    yaw = np.linspace(0, 4 * math.pi, 500)
    Qc = quaternions_from_rotations(np.array([_yaw_matrix(y) for y in yaw]))
    assert np.max(np.linalg.norm(np.diff(Qc, axis=0), axis=1)) < 0.03
    assert Qc[0, 3] > 0


def test_configurations_accept_csv_poses(robot):
    mb, hs, _ = robot
    W = np.array([pose([0.1, 0.2, 0.6], [0.1, 0.2, 0.3])])
    x7 = poses_to_configurations(W)
    np.testing.assert_allclose(mb.configurations(x7, hs[None]), mb.configurations(W, hs[None]))


def test_sphere_distances_match_forward_kinematics(robot):
    mb, hs, info = robot
    rng = np.random.default_rng(1)
    q = hs + rng.uniform(-0.2, 0.2, (3, 12))
    W = np.array([pose(rng.uniform(-1, 1, 3), rng.uniform(-0.3, 0.3, 3)) for _ in range(3)])
    qs = mb.configurations(W, q)
    d = mb.sphere_pair_distances(qs, info["collision_spheres"], info["collision_pairs"])
    spheres = {s["name"]: s for s in info["collision_spheres"]}
    for k in range(3):
        pin.framesForwardKinematics(mb.model, mb.data, qs[k])
        for j, (a, b) in enumerate(info["collision_pairs"]):
            ca = mb.data.oMf[mb.model.getFrameId(spheres[a]["link"])].act(np.array(spheres[a]["center"]))
            cb = mb.data.oMf[mb.model.getFrameId(spheres[b]["link"])].act(np.array(spheres[b]["center"]))
            expect = np.linalg.norm(ca - cb) - spheres[a]["radius"] - spheres[b]["radius"]
            assert d[k, j] == pytest.approx(expect, abs=1e-12)


def test_three_thousand_cycles_take_a_few_seconds(robot):
    mb, hs, _ = robot
    n = 3000
    t = np.arange(n) * 0.005
    W = np.tile(pose([0, 0, 0.65], [0, 0, 0]), (n, 1, 1))
    W[:, 0, 3] = 0.1 * t
    q = hs + 0.05 * np.sin(np.outer(t, np.arange(1, 13)))
    start = time.perf_counter()
    r = mb.zmp(t, W, q)
    elapsed = time.perf_counter() - start
    assert np.all(np.isfinite(r.zmp))
    assert elapsed < 5.0, elapsed
