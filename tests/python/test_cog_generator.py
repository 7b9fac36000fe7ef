"""The COG pattern generator driven from Python through a walk (bindings of cog_generator.hpp)."""
import math

import numpy as np
import pytest

import legmotion as lm

DT = 0.005
Z_C = 0.81


def straight_walk(n=6, final_double_support=2.0):
    """0.2 m steps, 0.7 s single / 0.1 s double support, right foot first; the last step closes."""
    plan = lm.FootstepPlan(lm.Pose2(0.0, 0.095), lm.Pose2(0.0, -0.095), 1.0, final_double_support)
    for k in range(n):
        f = lm.Footstep()
        f.side = lm.Side.Right if k % 2 == 0 else lm.Side.Left
        x = 0.2 * (k + 1) if k + 1 < n else 0.2 * k
        f.pose = lm.Pose2(x, 0.095 if f.side == lm.Side.Left else -0.095)
        f.single_support = 0.7
        f.double_support = 0.1
        plan.push_back(f)
    return plan


def drive(plan, event=None):
    gen = lm.CogGenerator(plan, lm.CogSettings(), np.array([0.0, 0.0, Z_C]),
                          np.array([0.0, 0.0, 0.1]), 0.0)
    rows = []

    def record():
        s, w = gen.state(), gen.waist()
        rows.append(np.concatenate([[gen.time()], s.position, s.velocity, s.acceleration,
                                    s.zmp_ref, s.zmp_plan, w.position, [w.yaw]]))

    record()
    while gen.time() < plan.end_time() - 1e-9:
        if event is not None:
            event(gen)
        gen.update()
        record()
    a = np.array(rows)
    return gen, dict(t=a[:, 0], c=a[:, 1:4], v=a[:, 4:7], acc=a[:, 7:10], zmp_ref=a[:, 10:12],
                     zmp_plan=a[:, 12:14], waist=a[:, 14:17], yaw=a[:, 17])


def check_cart_table_continuity(r):
    """Consecutive cycles are one period of constant jerk u: the position difference differs from
    the trapezoid of the velocities by exactly -u dt^2/12, the velocity difference from the trapezoid
    of the accelerations by 0."""
    jerk = np.diff(r["acc"], axis=0) / DT
    dc = np.diff(r["c"], axis=0) / DT - 0.5 * (r["v"][1:] + r["v"][:-1])
    assert np.abs(dc + jerk * DT**2 / 12).max() < 1e-9
    dv = np.diff(r["v"], axis=0) / DT - 0.5 * (r["acc"][1:] + r["acc"][:-1])
    assert np.abs(dv).max() < 1e-9


def test_straight_walk_tracks_the_plan_and_ends_at_rest():
    plan = straight_walk()
    gen, r = drive(plan)
    t = r["t"]
    # zmp_ref is the cart-table ZMP of the generated COG.
    np.testing.assert_allclose(r["zmp_ref"], r["c"][:, :2] - Z_C / 9.81 * r["acc"][:, :2],
                               atol=1e-12)
    assert np.all(r["c"][:, 2] == Z_C)
    inside = (t >= 0.2) & (t <= plan.end_time() - 0.2)
    err = np.linalg.norm(r["zmp_ref"] - r["zmp_plan"], axis=1)
    assert err[inside].max() < 0.01
    check_cart_table_continuity(r)
    assert np.linalg.norm(r["v"][-1]) < 1e-3
    assert np.linalg.norm(r["c"][-1, :2] - gen.zmp_reference.final_center()) < 5e-3
    assert r["c"][0, 0] == 0.0 and np.all(r["v"][0] == 0.0)
    np.testing.assert_allclose(r["waist"], r["c"] + [0.0, 0.0, 0.1], atol=1e-15)


def test_moved_footstep_is_seen_at_once_without_a_jump():
    plan = straight_walk()
    t_event = plan.step_start(3) + 0.35
    done = []

    def event(gen):
        if not done and gen.time() >= t_event:
            p = plan[3].pose
            plan.set_landing(3, lm.Pose2(p.x, p.y + 0.05, p.yaw))  # the generator reads this plan
            gen.notify_plan_changed()
            done.append(gen.cycle())

    gen, r = drive(plan, event)
    ev = done[0] + 1  # row of the first state computed with the moved footstep
    step_c = np.linalg.norm(np.diff(r["c"], axis=0), axis=1)
    step_v = np.linalg.norm(np.diff(r["v"], axis=0), axis=1)
    ordinary = np.ones(len(step_c), bool)
    ordinary[ev - 1] = False
    assert step_c[ev - 1] <= step_c[ordinary].max()
    assert step_v[ev - 1] <= step_v[ordinary].max()
    check_cart_table_continuity(r)
    t = r["t"]
    err = np.linalg.norm(r["zmp_ref"] - r["zmp_plan"], axis=1)
    assert err[(t > t_event + 0.3) & (t < plan.end_time() - 0.2)].max() < 0.01
    on_new = np.searchsorted(t, plan.step_start(4) + 0.3)
    np.testing.assert_allclose(r["zmp_plan"][on_new], [plan[3].pose.x, plan[3].pose.y], atol=1e-12)
    assert np.linalg.norm(r["v"][-1]) < 1e-3


def test_preview_gains_solve_the_riccati_equation():
    pc = lm.PreviewControl(lm.CogSettings())
    A, B, Q, P = pc.augmented_A, pc.augmented_B.reshape(4, 1), pc.augmented_Q, pc.riccati_solution
    R = pc.settings.weight_input
    rhs = A.T @ P @ A - A.T @ P @ B @ np.linalg.inv(R + B.T @ P @ B) @ B.T @ P @ A + Q
    assert np.linalg.norm(rhs - P) < 1e-10 * np.linalg.norm(P)
    assert np.abs(np.linalg.eigvals(pc.closed_loop)).max() < 1.0
    assert pc.preview_length == round(1.6 / DT)
    assert pc.preview_gains[0] == pytest.approx(-pc.integral_gain)


def test_waist_yaw_is_the_mean_sole_yaw_after_each_landing():
    turn = math.radians(20)
    plan = lm.FootstepPlan(lm.Pose2(0.0, 0.095), lm.Pose2(0.0, -0.095), 1.0, 1.0)
    for k in range(4):
        f = lm.Footstep()
        f.side = lm.Side.Right if k % 2 == 0 else lm.Side.Left
        y = turn * (k + 1)
        lat = 0.095 if f.side == lm.Side.Left else -0.095
        f.pose = lm.Pose2(-math.sin(y) * lat, math.cos(y) * lat, y)
        plan.push_back(f)
    _, r = drive(plan)
    for i in range(4):
        row = np.searchsorted(r["t"], plan.landing_time(i) + 0.05)
        left = plan.foot_before_step(i + 1, lm.Side.Left).yaw
        right = plan.foot_before_step(i + 1, lm.Side.Right).yaw
        assert r["yaw"][row] == pytest.approx(0.5 * (left + right), abs=1e-12)
    assert np.abs(np.diff(r["yaw"])).max() < 1.875 * turn / 0.7 * DT * 1.01


@pytest.mark.parametrize("field, value", [("control_period", 0.0), ("com_height", -1.0),
                                          ("preview_horizon", 0.001), ("weight_input", math.nan)])
def test_bad_settings_name_the_field(field, value):
    s = lm.CogSettings(**{field: value})
    with pytest.raises(ValueError, match=f"^{field}:"):
        s.validate()
    with pytest.raises(ValueError, match=f"^{field}:"):
        lm.CogGenerator(straight_walk(), s, np.array([0.0, 0.0, Z_C]), np.zeros(3), 0.0)


def test_bad_initial_com_names_the_field():
    with pytest.raises(ValueError, match="^initial_com.z:"):
        lm.CogGenerator(straight_walk(), lm.CogSettings(), np.array([0.0, 0.0, 0.7]),
                        np.zeros(3), 0.0)
    with pytest.raises(ValueError, match="^initial_com:"):
        lm.CogGenerator(straight_walk(), lm.CogSettings(), np.array([math.nan, 0.0, Z_C]),
                        np.zeros(3), 0.0)
