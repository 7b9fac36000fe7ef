"""Step timing that changes during a walk (PatternGenerator.change_timing / change_remaining_swing).

A re-timing mid-swing keeps the swing reference and the COG continuous (position, velocity and
acceleration: no step larger than what the motion itself makes in one period), the foot touches
down at the new time on its footprint, later steps move with it, and the in-process verdict
passes. Changes inside the freeze window, too short, or of landed steps are refused as such.
"""
import math

import numpy as np
import pytest

import legmotion as lm
from legmotion.robot_config import load_robot_config

DT = 0.005
SS, DS = 0.8, 0.1


@pytest.fixture(scope="module")
def robot():
    cfg, _ = load_robot_config("hrp2like")
    return cfg


def footstep(side, x, y, ss=SS, ds=DS, h=0.05):
    f = lm.Footstep()
    f.side = side
    f.pose = lm.Pose2(x, y, 0.0)
    f.single_support, f.double_support, f.step_height = ss, ds, h
    return f


def straight(cfg, n=4):
    gen = lm.PatternGenerator(cfg, lm.GeneratorSettings(), lm.Pose2(0, 0.095, 0), lm.Pose2(0, -0.095, 0), 0.6, 0.8)
    for i in range(n):
        side = lm.Side.Right if i % 2 == 0 else lm.Side.Left
        gen.add_footstep(footstep(side, 0.15 * (i + 1), -0.095 if side == lm.Side.Right else 0.095))
    return gen


def walk(gen, at_cycle=None, action=None):
    """Steps the walk to its end; `action(gen)` runs once before cycle `at_cycle`. Returns the
    per-cycle swing reference, COG, phase kind and step, and the action's result."""
    rows, result, k = [], None, 0
    while not gen.finished():
        if k == at_cycle:
            result = action(gen)
        out = gen.step()
        rows.append((out.t, *out.swing_reference, *out.cog, int(out.phase.kind == lm.PhaseKind.Single),
                     out.phase.step))
        k += 1
    return np.array(rows), result


def second_differences(x):
    return np.abs(np.diff(x, n=2, axis=0)).max(axis=0), np.abs(np.diff(x, n=3, axis=0)).max(axis=0)


def touchdowns(rows):
    """(time, step) of each single -> double transition."""
    single = rows[:, 7]
    idx = np.nonzero((single[:-1] == 1) & (single[1:] == 0))[0] + 1
    return [(rows[i, 0], int(rows[i - 1, 8])) for i in idx]


@pytest.mark.parametrize("remaining", [0.4, 0.7])
def test_retiming_mid_swing_is_continuous_and_lands_on_time(robot, remaining):
    base_rows, _ = walk(straight(robot))
    gen = straight(robot)
    start1 = gen.plan().step_start(1)
    at = int(round((start1 + 0.3) / DT))  # 0.3 s into step 1's 0.8 s swing (before its freeze window)
    rows, status = walk(gen, at, lambda g: g.change_remaining_swing(remaining))
    assert status == lm.ChangeStatus.Applied
    assert not gen.failure() and gen.steps_completed() == 4
    # Step 1 touches down at the new time, every later step moves by the same shift.
    shift = (0.3 + remaining) - SS
    base_td, td = touchdowns(base_rows), touchdowns(rows)
    assert [s for _, s in td] == [0, 1, 2, 3]
    assert td[0][0] == pytest.approx(base_td[0][0])
    for (t, _), (t0, _) in zip(td[1:], base_td[1:]):
        assert t == pytest.approx(t0 + shift, abs=1e-9)
    fp = gen.footprints()
    assert fp[1].landing_time == pytest.approx(start1 + 0.3 + remaining)
    assert fp[3].landing_time == pytest.approx(gen.plan().landing_time(3))
    # Continuity: within step 1's swing, the second and third differences of the swing reference
    # (acceleration and jerk times dt^2, dt^3), and over the whole walk those of the COG, stay of
    # the size the walk without a re-timing has (a shorter swing moves faster: scaled).
    def swing1(r):
        return r[(r[:, 7] == 1) & (r[:, 8] == 1), 1:4]
    scale = max(1.0, (SS - 0.3) / remaining)
    for cols, cols0, p in ((swing1(rows), swing1(base_rows), 1), (rows[:, 4:7], base_rows[:, 4:7], 2)):
        acc, jerk = second_differences(cols)
        acc0, jerk0 = second_differences(cols0)
        assert np.all(acc <= 1.5 * scale ** 2 * acc0 + 1e-9), (acc, acc0)
        assert np.all(jerk <= 2.0 * scale ** 3 * jerk0 + 1e-9), (jerk, jerk0)
    # The foot is on the ground exactly at each touch-down, and lifted in between.
    for t, _ in td:
        k = int(round(t / DT)) - 1
        assert abs(rows[k, 3]) < 1e-12
    # The verdict of the whole walk (every check of check_run.py) passes.
    v = gen.checks().verdict(gen.footprints())
    assert v.success, v.failure


def test_later_steps_retimed_before_they_start(robot):
    gen = straight(robot)
    rows, status = walk(gen, 10, lambda g: g.change_timing(2, 1.1, 0.3))
    assert status == lm.ChangeStatus.Applied and not gen.failure()
    plan = gen.plan()
    assert plan[2].single_support == pytest.approx(1.1) and plan[2].double_support == pytest.approx(0.3)
    assert plan.step_start(3) == pytest.approx(plan.landing_time(2) + 0.3)
    td = touchdowns(rows)
    assert td[2][0] == pytest.approx(plan.landing_time(2))
    assert gen.checks().verdict(gen.footprints()).success


def test_refused_changes(robot):
    gen = straight(robot)
    start0 = gen.plan().step_start(0)
    with pytest.raises(ValueError, match="remaining"):
        gen.change_remaining_swing(0.3)  # nothing swings yet
    while gen.time() < start0 + 0.1:
        gen.step()
    with pytest.raises(ValueError, match=r"footsteps\[0\].single_support"):
        gen.change_timing(0, float("nan"), DS)
    with pytest.raises(ValueError, match=r"footsteps\[0\].double_support"):
        gen.change_timing(0, SS, -1.0)
    with pytest.raises(ValueError, match=r"footsteps\[9\]"):
        gen.change_timing(9, SS, DS)
    # Less than the freeze window (0.25 x the new single support) plus min_remaining_swing left.
    landing = gen.plan().landing_time(0)
    assert gen.change_remaining_swing(0.05) == lm.ChangeStatus.TooShort
    assert gen.plan().landing_time(0) == landing  # nothing changed
    while gen.time() < landing - 0.1:  # inside the freeze window
        gen.step()
    assert gen.change_remaining_swing(0.5) == lm.ChangeStatus.Frozen
    while gen.steps_completed() < 1:
        gen.step()
    assert gen.change_timing(0, SS, DS) == lm.ChangeStatus.AlreadyLanded
    while not gen.finished():
        gen.step()
    assert gen.checks().verdict(gen.footprints()).success


def test_reference_shift_moves_the_plan_smoothly_toward_a_measured_state(robot):
    """The reference shift (unused by default): fed every cycle with a COM 3 cm beside the
    generator's, the generator's COG converges toward it with the time constant, moving by at
    most about dt / tau of the error per cycle; fed with its own state it changes nothing."""
    tau = 0.5
    base = straight(robot)
    same = straight(robot)
    moved = straight(robot)
    offset = np.array([0.0, 0.03])
    cog0, cog1, cog2 = [], [], []
    prev = same.output().cog[:2].copy()
    while not base.finished():
        now = same.output().cog[:2].copy()
        same.shift_reference_toward(now, (now - prev) / DT, tau)  # velocity by backward difference
        prev = now
        if moved.output().t < 1.5:
            moved.shift_reference_toward(base.output().cog[:2] + offset, np.zeros(2), tau)
        cog0.append(base.step().cog.copy())
        cog1.append(same.step().cog.copy())
        cog2.append(moved.step().cog.copy())
    cog0, cog1, cog2 = map(np.array, (cog0, cog1, cog2))
    assert np.abs(cog1 - cog0).max() < 2e-4  # its own state (velocity by differences): ~no change
    gap = cog2[:, 1] - cog0[:, 1]
    k = int(round(1.5 / DT)) - 1
    assert 0.3 * 0.03 < gap[k] < 0.03  # pulled a good part of the way (the controller pulls back)
    steps = np.abs(np.diff(cog2[:, :2] - cog0[:, :2], axis=0)).max()
    assert steps < 1.2 * (1 - math.exp(-DT / tau)) * 0.03 + 1e-5  # at most ~1 % of the error per cycle
    assert not moved.failure()
    with pytest.raises(ValueError, match="time_constant"):
        moved.shift_reference_toward(np.zeros(2), np.zeros(2), 0.1)
