"""LegQp (Eq. 7-9 and 12) from Python on the hrp2like robot: the assembled QP, solved by two
independent solvers (quadprog, daqp), gives the solution EiquadprogFast returned; KKT residuals;
the dampers' rows rebuilt here from the kinematics; typed statuses and the fallback."""
import numpy as np
import pytest
import daqp
import quadprog

import legmotion
from legmotion.robot_config import load_robot_config

N_PROBLEMS = 300
# The QPs are strictly convex (H >= I), so their minimiser is unique: two correct solvers agree
# up to their own tolerances (daqp's primal tolerance is 1e-6 on the constraint rows, quadprog and
# eiquadprog are exact up to rounding, ~1e-12 here); 1e-6 on x catches any wrong row or weight.
AGREEMENT = 1e-6
KKT_TOL = 1e-8


@pytest.fixture(scope="module")
def robot():
    cfg, _ = load_robot_config("hrp2like")
    return legmotion.RobotModel(cfg)


def small_rotation(rng, scale):
    w = rng.normal(0.0, scale, 3)
    a = np.linalg.norm(w)
    if a < 1e-15:
        return np.eye(3)
    k = w / a
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(a) * K + (1 - np.cos(a)) * K @ K


def perturbed(pose, rng, pos, rot):
    out = pose.copy()
    out[:3, :3] = small_rotation(rng, rot) @ pose[:3, :3]
    out[:3, 3] += rng.normal(0.0, pos, 3)
    return out


def random_cycle(robot, qp, rng, relaxed=None):
    """One solve at a random posture near half sitting (feet brought together or apart by the hip
    rolls so that pairs are inside d_i), with random waist and swing-sole references."""
    lo, hi = np.asarray(robot.lower_limits()), np.asarray(robot.upper_limits())
    q = np.asarray(robot.config.half_sitting) + rng.normal(0.0, 0.08, 12)
    q[[1, 7]] += rng.uniform(-0.1, 0.12) * np.array([1.0, -1.0])  # hip rolls: feet together or apart
    q = np.clip(q, lo + 0.03, hi - 0.03)
    support = legmotion.Side.Left if rng.random() < 0.5 else legmotion.Side.Right
    k = robot.compute(q, support)
    waist = legmotion.TaskReference(perturbed(k.waist_in_support, rng, 2e-3, 2e-3), rng.normal(0, 0.03, 6))
    swing = legmotion.TaskReference(perturbed(k.swing_sole_in_support, rng, 2e-3, 2e-3), rng.normal(0, 0.05, 6))
    if relaxed is None:
        relaxed = rng.random() < 0.7
    phase = rng.random()
    return k, q, qp.solve(k, q, waist, swing, relaxed, phase), (relaxed, phase)


def solve_quadprog(H, g, A, b, C, d):
    """min 1/2 x'Hx + g'x s.t. A x = b, C x >= d with quadprog (min 1/2 x'Gx - a'x, C'x >= b), in
    y = L'x (H = LL'): with H's entries spanning 1 to 1e5, quadprog's own tolerances lose about
    1e-5 on x (seen), while the rescaled problem, the same minimiser, is solved to rounding.
    Rows bounded by -INACTIVE_BOUND cannot be active and are left out."""
    L = np.linalg.cholesky(H)
    Linv_T = np.linalg.inv(L).T  # x = L^-T y
    keep = d > -0.5 * legmotion.INACTIVE_BOUND
    M = np.vstack([A, C[keep]]) @ Linv_T
    rhs = np.concatenate([b, d[keep]])
    y = quadprog.solve_qp(np.eye(H.shape[0]), -(Linv_T.T @ g), M.T, rhs, A.shape[0])[0]
    return Linv_T @ y


def solve_daqp(qp):
    """The same problem with daqp: blower <= [A; C] x <= bupper, equalities flagged (sense 5)."""
    M = np.vstack([qp.A, qp.C])
    lower = np.concatenate([qp.b, np.maximum(qp.d, -1e30)])
    upper = np.concatenate([qp.b, np.full(qp.C.shape[0], 1e30)])
    sense = np.concatenate([np.full(qp.A.shape[0], 5), np.zeros(qp.C.shape[0])]).astype(np.int32)
    x, _, exitflag, _ = daqp.solve(qp.H, qp.g, M, upper, lower, sense)
    assert exitflag == 1, f"daqp exitflag {exitflag}"
    return np.asarray(x)


def kkt(qp):
    x, lam, mu = qp.solution, qp.equality_multipliers, qp.inequality_multipliers
    H, g, A, b, C, d = qp.H, qp.g, qp.A, qp.b, qp.C, qp.d
    terms = [H @ x, A.T @ lam, C.T @ mu]
    scale = 1.0 + max(np.abs(t).max() for t in terms)
    slack = C @ x - d
    active_rows = d > -0.5 * legmotion.INACTIVE_BOUND
    assert np.all(mu[~active_rows] == 0.0)
    return {
        "stationarity": np.abs(H @ x + g - A.T @ lam - C.T @ mu).max() / scale,
        "equality": np.abs(A @ x - b).max() / (1.0 + np.abs(b).max()),
        "inequality": max(0.0, -slack.min()),
        "dual": max(0.0, -mu.min()),
        "complementarity": np.max(np.abs(mu[active_rows] * slack[active_rows]) / (1.0 + np.abs(d[active_rows]))),
    }


@pytest.mark.parametrize("soft", [False, True])
def test_dimensions_of_the_papers_configuration(robot, soft):
    s = legmotion.LegQpSettings()
    s.soft_waist_height = soft
    qp = legmotion.LegQp(robot, s)
    n = 15 if soft else 14
    assert qp.n_variables() == n
    assert qp.n_equalities() == 12
    assert qp.n_joint_rows() == 24
    assert qp.n_collision_rows() == 25
    assert qp.n_inequalities() == 49
    rng = np.random.default_rng(0)
    random_cycle(robot, qp, rng)
    assert qp.H.shape == (n, n) and qp.g.shape == (n,)
    assert qp.A.shape == (12, n) and qp.b.shape == (12,)
    assert qp.C.shape == (49, n) and qp.d.shape == (49,)


@pytest.mark.parametrize("soft", [False, True])
def test_independent_solvers_agree_and_kkt_holds(robot, soft):
    s = legmotion.LegQpSettings()
    s.soft_waist_height = soft
    qp = legmotion.LegQp(robot, s)
    rng = np.random.default_rng(1 + soft)
    ok = active_pairs = 0
    worst = {"quadprog": 0.0, "daqp": 0.0, "kkt": 0.0}
    for _ in range(N_PROBLEMS):
        _, _, r, _ = random_cycle(robot, qp, rng)
        assert np.all(np.isfinite(r.qdot))
        if r.status != legmotion.QpStatus.Ok:
            continue
        ok += 1
        active_pairs += int(np.sum(qp.inequality_multipliers[24:] > 0))
        x = qp.solution
        worst["quadprog"] = max(worst["quadprog"], np.abs(solve_quadprog(qp.H, qp.g, qp.A, qp.b, qp.C, qp.d) - x).max())
        worst["daqp"] = max(worst["daqp"], np.abs(solve_daqp(qp) - x).max())
        worst["kkt"] = max(worst["kkt"], max(kkt(qp).values()))
    print(f"soft={soft}: {ok}/{N_PROBLEMS} ok, {active_pairs} active pair rows, worst {worst}")
    assert ok > 0.8 * N_PROBLEMS
    assert active_pairs > 20  # the collision rows matter in these problems
    assert worst["quadprog"] < AGREEMENT
    assert worst["daqp"] < AGREEMENT
    assert worst["kkt"] < KKT_TOL


def test_damper_rows_rebuilt_from_the_kinematics(robot):
    s = legmotion.LegQpSettings()
    qp = legmotion.LegQp(robot, s)
    cfg = robot.config
    radii = np.array([sph.radius for sph in cfg.collision_spheres])
    lo, hi, vmax = (np.asarray(v) for v in (robot.lower_limits(), robot.upper_limits(), robot.velocity_limits()))
    rng = np.random.default_rng(3)
    seen_active = seen_inactive = 0
    for _ in range(50):
        k, q, _, _ = random_cycle(robot, qp, rng)
        # Eq. (2)-(3)
        for p, (a, b) in enumerate(robot.collision_pairs()):
            delta = k.sphere_centers[:, a] - k.sphere_centers[:, b]
            dist = np.linalg.norm(delta) - radii[a] - radii[b]
            n = delta / np.linalg.norm(delta)
            row = n @ (k.sphere_jacobians[3 * a:3 * a + 3] - k.sphere_jacobians[3 * b:3 * b + 3])
            assert qp.pair_distances[p] == pytest.approx(dist, abs=1e-12)
            np.testing.assert_allclose(qp.pair_normals[:, p], n, atol=1e-12)
            np.testing.assert_allclose(qp.C[24 + p, :12], row, atol=1e-12)
            assert np.all(qp.C[24 + p, 12:] == 0.0)
            if dist < s.interaction_distance:
                seen_active += 1
                assert qp.pair_active[p]
                bound = -s.damping * (dist - s.safety_distance) / (s.interaction_distance - s.safety_distance)
                assert qp.d[24 + p] == pytest.approx(bound, abs=1e-12)
            else:
                seen_inactive += 1
                assert not qp.pair_active[p]
                assert qp.d[24 + p] == -legmotion.INACTIVE_BOUND
        # Eq. (4)-(6), continuous form
        rate = s.joint_damping / (s.joint_influence - s.joint_safety)
        upper = np.minimum(vmax, rate * ((hi - q) - s.joint_safety))
        lower = np.maximum(-vmax, -rate * ((q - lo) - s.joint_safety))
        np.testing.assert_allclose(qp.joint_upper_bounds, upper, atol=1e-12)
        np.testing.assert_allclose(qp.joint_lower_bounds, lower, atol=1e-12)
        np.testing.assert_array_equal(qp.C[:12, :12], np.eye(12))
        np.testing.assert_array_equal(qp.C[12:24, :12], -np.eye(12))
        np.testing.assert_allclose(qp.d[:12], lower, atol=0)
        np.testing.assert_allclose(qp.d[12:24], -upper, atol=0)
        assert qp.result.min_distance == pytest.approx(qp.pair_distances.min(), abs=1e-15)
    assert seen_active > 50 and seen_inactive > 50


def test_objective_and_selection_follow_eq_8_9_12(robot):
    s = legmotion.LegQpSettings()
    s.soft_waist_height = True
    qp = legmotion.LegQp(robot, s)
    rng = np.random.default_rng(4)
    for relaxed in (True, False):
        k, _, r, (_, phase) = random_cycle(robot, qp, rng, relaxed)
        np.testing.assert_array_equal(qp.A[:6, :12], k.waist_jacobian)
        np.testing.assert_array_equal(qp.A[6:, :12], k.swing_sole_jacobian)
        S = np.zeros((12, 3))
        S[2, 2] = 1.0  # S_waist picks the waist z (Eq. 12)
        if relaxed:
            S[6, 0] = S[7, 1] = 1.0  # S_foot picks the swing sole x, y (Eq. 9)
        np.testing.assert_array_equal(qp.A[:, 12:], S)
        w = qp.stiffness_schedule.weight(phase) if relaxed else s.stiffness_high
        np.testing.assert_array_equal(qp.H, np.diag([1.0] * 12 + [w, w, s.waist_height_weight]))
        assert r.stiffness == w
        assert np.all(qp.g == 0.0)
        if r.status == legmotion.QpStatus.Ok:
            e = qp.b - qp.A[:, :12] @ r.qdot
            np.testing.assert_allclose(r.e, [e[6] if relaxed else 0.0, e[7] if relaxed else 0.0, e[2]], atol=1e-9)


def test_stiffness_schedule_values():
    sch = legmotion.StiffnessSchedule()
    assert sch.weight(0.0) == 1e5 and sch.weight(1.0) == 1e5 and sch.weight(0.5) == 1e3
    ws = np.array([sch.weight(p) for p in np.linspace(0, 0.5, 501)])
    assert np.all(np.diff(ws) <= 0.0)


def test_invalid_input_holds_still(robot):
    qp = legmotion.LegQp(robot)
    rng = np.random.default_rng(5)
    k, q, _, _ = random_cycle(robot, qp, rng)
    waist = legmotion.TaskReference(k.waist_in_support)
    swing = legmotion.TaskReference(k.swing_sole_in_support, np.array([0, np.nan, 0, 0, 0, 0]))
    r = qp.solve(k, q, waist, swing, True, 0.5)
    assert r.status == legmotion.QpStatus.InvalidInput
    assert r.status_name == "invalid" and legmotion.to_string(r.status) == "invalid"
    assert np.all(r.qdot == 0.0) and np.all(r.e == 0.0)
    q_bad = q.copy()
    q_bad[4] = np.inf
    assert qp.solve(k, q_bad, waist, legmotion.TaskReference(k.swing_sole_in_support)).status_name == "invalid"
    # and the next valid cycle is solved normally
    assert qp.solve(k, q, waist, legmotion.TaskReference(k.swing_sole_in_support)).status_name == "ok"


def test_out_of_reach_falls_back_under_the_constraints(robot):
    """Fallback 1 relaxes the waist only: the rows of the other sole (held in double support)
    stay equalities, with the sole's required velocity (stage 1) or, when that is infeasible,
    zero velocity (stage 2). Each stage solved by quadprog gives the same x."""
    qp = legmotion.LegQp(robot)
    q = np.asarray(robot.config.half_sitting)
    k = robot.compute(q, legmotion.Side.Left)
    vmax = np.asarray(robot.velocity_limits())
    # The waist out of reach: stage 1, the held sole as asked.
    far_waist = k.waist_in_support.copy()
    far_waist[:3, 3] += [1.0, 0.5, 0.3]
    r = qp.solve(k, q, legmotion.TaskReference(far_waist), legmotion.TaskReference(k.swing_sole_in_support), False, 0.0)
    assert r.status_name == "relaxed" and r.fallback_stage == 1
    assert r.solver_status != 0 and r.fallback_solver_status == 0
    assert np.all(qp.C @ qp.solution - qp.d >= -1e-9)
    assert np.all(np.abs(r.qdot) <= vmax + 1e-9)
    res = qp.A @ qp.solution - qp.b
    np.testing.assert_allclose(qp.fallback_sole_target, qp.b[6:])
    assert np.abs(res[6:]).max() < 1e-9 and np.linalg.norm(res[:6]) < np.linalg.norm(qp.b[:6])
    x = solve_quadprog(qp.fallback_H, qp.fallback_g, qp.A[6:], qp.fallback_sole_target, qp.C, qp.d)
    np.testing.assert_allclose(x, qp.solution, atol=AGREEMENT)
    # The held sole's own target out of reach: stage 2 never trades it for the waist, it stays
    # where it is.
    far = k.swing_sole_in_support.copy()
    far[:3, 3] += [1.0, 0.5, 0.3]
    r = qp.solve(k, q, legmotion.TaskReference(far_waist), legmotion.TaskReference(far), False, 0.0)
    assert r.status_name == "relaxed" and r.fallback_stage == 2
    assert np.all(qp.fallback_sole_target == 0.0)
    assert np.abs(qp.A[6:] @ qp.solution).max() < 1e-9
    assert np.all(np.abs(r.qdot) <= vmax + 1e-9)
    x = solve_quadprog(qp.fallback_H, qp.fallback_g, qp.A[6:], qp.fallback_sole_target, qp.C, qp.d)
    np.testing.assert_allclose(x, qp.solution, atol=AGREEMENT)


def test_settings_validation_names_the_field(robot):
    s = legmotion.LegQpSettings()
    s.joint_damping = 100.0
    with pytest.raises(ValueError, match="joint_damping"):
        s.validate()
    with pytest.raises(ValueError, match="joint_damping"):
        legmotion.LegQp(robot, s)
    s = legmotion.LegQpSettings()
    s.stiffness_low = 1e6
    with pytest.raises(ValueError, match="stiffness_high"):
        s.validate()


def test_synthetic_model_and_dampers_from_python():
    m = legmotion.LegQpModel()
    m.sphere_radii = [0.05, 0.05]
    m.collision_pairs = [(0, 1)]
    qp = legmotion.LegQp(m)
    assert qp.n_collision_rows() == 1 and qp.n_inequalities() == 25
    J = np.zeros((3, 12))
    dmp = legmotion.sphere_pair_damper(np.array([0, 0.2, 0.0]), 0.05, J, np.zeros(3), 0.05, J)
    assert dmp.active and dmp.distance == pytest.approx(0.1)
    assert dmp.bound == pytest.approx(-1.5 * (0.1 - 0.03) / 0.17)
    b = legmotion.joint_velocity_bounds(0.95, -1.0, 1.0, 5.0)
    assert b.upper == pytest.approx(2.0 * (0.05 - 0.02) / 0.18) and b.lower == -5.0
