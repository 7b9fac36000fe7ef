"""The online pattern generator under ill-placed footsteps that change at any cycle.

Random footstep sequences (overlapping, crossed, turned, out of reach) with random mid-walk
changes: whatever happens, every cycle's output is finite, the legs never come closer than d_s
(minus the discretization tolerance of docs/solver.md), joint angles and velocities stay within
their limits, and the walk either completes with every sole on its realized footprint or stops
with a failure reason.
"""
import math

import numpy as np
import pytest

import legmotion as lm
from legmotion.robot_config import load_robot_config


@pytest.fixture(scope="module")
def robot():
    cfg, info = load_robot_config("hrp2like")
    return cfg, info, lm.RobotModel(cfg)


def footstep(side, x, y, yaw, ss=0.7, ds=0.1, h=0.05):
    f = lm.Footstep()
    f.side = side
    f.pose = lm.Pose2(x, y, yaw)
    f.single_support, f.double_support, f.step_height = ss, ds, h
    return f


SEEDS = range(12)


class SoleWatch:
    """The sole invariants of check_run.py over the cycle outputs of a walk: how far a standing
    sole moved from where it stood, the lowest sole corner, and the support field (in single
    support the foot that stays down)."""

    def __init__(self, cfg):
        self.corners = np.array([[x, y, 0.0, 1.0] for x, y in cfg.sole_polygon])
        self.anchor = [None, None]
        self.slide, self.lowest, self.support_mismatches = 0.0, math.inf, 0

    def see(self, gen, out):
        single = out.phase.kind == lm.PhaseKind.Single
        down = None
        if single:
            down = lm.Side.Left if gen.plan()[out.phase.step].side == lm.Side.Right else lm.Side.Right
            self.support_mismatches += int(out.support != down)
        for k, (side, M) in enumerate(((lm.Side.Left, out.left_sole), (lm.Side.Right, out.right_sole))):
            self.lowest = min(self.lowest, float((M @ self.corners.T)[2].min()))
            if single and side != down:
                self.anchor[k] = None
                continue
            if self.anchor[k] is None:
                self.anchor[k] = M.copy()
            self.slide = max(self.slide, float(np.linalg.norm(M[:3, 3] - self.anchor[k][:3, 3])))


def random_walk(cfg, model, seed, settings=None, keep=None):
    """One random walk; returns (completed, failure, dmin) after checking every cycle (``keep``:
    a list that receives the generator)."""
    rng = np.random.default_rng(seed)
    gen = lm.PatternGenerator(cfg, settings or lm.GeneratorSettings(), lm.Pose2(0.0, 0.095, 0.0),
                              lm.Pose2(0.0, -0.095, 0.0), 0.4, 0.6)
    if keep is not None:
        keep.append(gen)
    n = 5
    x = 0.0
    for i in range(n):
        side = lm.Side.Right if i % 2 == 0 else lm.Side.Left
        x += rng.uniform(-0.05, 0.25)
        nominal = -0.095 if side == lm.Side.Right else 0.095
        gen.add_footstep(footstep(side, x, nominal + rng.uniform(-0.2, 0.12) * (1 if nominal > 0 else -1),
                                  rng.uniform(-0.4, 0.4)))
    changes = sorted(rng.uniform(0.5, 3.5, size=3))
    vmax = model.velocity_limits()
    lo, hi = model.lower_limits(), model.upper_limits()
    dmin, prev_q = math.inf, gen.output().q.copy()
    soles = SoleWatch(cfg)
    while not gen.finished():
        if changes and gen.time() >= changes[0]:
            changes.pop(0)
            i = int(rng.integers(0, n))
            p = gen.footprints()[i].given
            status = gen.change_footstep(i, lm.Pose2(p.x + rng.uniform(-0.1, 0.1), p.y + rng.uniform(-0.1, 0.1),
                                                     p.yaw + rng.uniform(-0.3, 0.3)))
            assert status in (lm.ChangeStatus.Applied, lm.ChangeStatus.Frozen, lm.ChangeStatus.AlreadyLanded)
        out = gen.step()
        q = out.q
        assert np.all(np.isfinite(q)) and np.all(np.isfinite(out.waist)) and math.isfinite(out.min_distance)
        assert np.all(q >= lo - 1e-9) and np.all(q <= hi + 1e-9)
        assert np.all(np.abs(q - prev_q) <= vmax * 0.005 * (1 + 1e-9))
        prev_q = q.copy()
        dmin = min(dmin, out.min_distance)
        soles.see(gen, out)
    # Whatever the solver fell back to: standing soles stay put (check_run.py: 0.1 mm), no sole
    # below the ground (1 mm; the solver keeps the sole rows hard in every path).
    assert soles.slide < 1e-4, soles.slide
    assert soles.lowest > -2e-4, soles.lowest
    assert soles.support_mismatches == 0
    if not gen.failure():
        assert gen.steps_completed() == n
        for fp in gen.footprints():
            assert fp.landed
            moved = math.hypot(fp.given.x - fp.realized.x, fp.given.y - fp.realized.y) > 1e-9 or \
                abs(fp.given.yaw - fp.realized.yaw) > 1e-9
            assert moved == (fp.by_overlap or fp.by_reach)
    else:
        assert "stopped" in gen.failure()
    return not gen.failure(), gen.failure(), dmin


@pytest.fixture(scope="module")
def random_walks(robot):
    cfg, _, model = robot
    return {seed: random_walk(cfg, model, seed) for seed in SEEDS}


@pytest.mark.parametrize("seed", SEEDS)
def test_random_ill_placed_footsteps(random_walks, seed):
    completed, failure, dmin = random_walks[seed]
    # docs/solver.md: the per-cycle linearization error stays within a few millimetres even
    # with unreachable references at the velocity limits.
    assert dmin >= 0.03 - 0.007, dmin


def test_most_ill_placed_walks_complete(random_walks):
    """Landing modification (overlap without crossing the legs, reachability feedback) turns
    most ill-placed footsteps into a walk that completes: measured 11 of these 12."""
    done = [s for s, (ok, _, _) in random_walks.items() if ok]
    assert len(done) >= 10, {s: f for s, (ok, f, _) in random_walks.items() if not ok}


def test_bad_inputs_are_refused_with_the_field_named(robot):
    cfg, _, _ = robot
    s = lm.GeneratorSettings()
    s.control_period = -1.0
    with pytest.raises(ValueError, match="control_period"):
        lm.PatternGenerator(cfg, s, lm.Pose2(0, 0.095, 0), lm.Pose2(0, -0.095, 0))
    gen = lm.PatternGenerator(cfg, lm.GeneratorSettings(), lm.Pose2(0, 0.095, 0), lm.Pose2(0, -0.095, 0))
    with pytest.raises(ValueError, match=r"footsteps\[0\]\.x"):
        gen.add_footstep(footstep(lm.Side.Right, float("nan"), -0.095, 0.0))
    with pytest.raises(ValueError, match=r"footsteps\[0\]\.single_support"):
        gen.add_footstep(footstep(lm.Side.Right, 0.1, -0.095, 0.0, ss=0.0))
    gen.add_footstep(footstep(lm.Side.Right, 0.1, -0.095, 0.0))
    with pytest.raises(ValueError, match=r"footsteps\[1\]\.side"):
        gen.add_footstep(footstep(lm.Side.Right, 0.2, -0.095, 0.0))
    with pytest.raises(ValueError, match=r"footsteps\[7\]"):
        gen.change_footstep(7, lm.Pose2(0, 0, 0))
    with pytest.raises(ValueError, match=r"footsteps\[0\]"):
        gen.change_footstep(0, lm.Pose2(float("inf"), 0, 0))
    # Nothing of the refused input was kept: the one valid footstep walks.
    while not gen.finished():
        gen.step()
    assert gen.steps_completed() == 1 and not gen.failure()


def test_start_stance_out_of_reach_is_refused(robot):
    cfg, _, _ = robot
    with pytest.raises(ValueError, match="start"):
        lm.PatternGenerator(cfg, lm.GeneratorSettings(), lm.Pose2(0, 0.095, 0), lm.Pose2(0.0, -1.5, 0))


def test_appended_footsteps_walk_on(robot):
    """Footsteps appended while walking (a joystick) are followed without a pause."""
    cfg, _, _ = robot
    gen = lm.PatternGenerator(cfg, lm.GeneratorSettings(), lm.Pose2(0, 0.095, 0), lm.Pose2(0, -0.095, 0), 0.4, 0.6)
    gen.add_footstep(footstep(lm.Side.Right, 0.1, -0.095, 0.0))
    added = 1
    while not gen.finished():
        if added < 6 and gen.steps_completed() >= added - 1:
            side = lm.Side.Right if added % 2 == 0 else lm.Side.Left
            gen.add_footstep(footstep(side, 0.1 * (added + 1), -0.095 if side == lm.Side.Right else 0.095, 0.0))
            added += 1
        gen.step()
    assert gen.steps_completed() == 6 and not gen.failure()


@pytest.mark.parametrize("period", [0.002, 0.006, 0.0075, 0.009, 0.01])
def test_durations_are_rounded_to_whole_periods_and_reported(robot, period):
    """Durations that are no multiple of the control period: the plan uses whole periods
    (reported as requested vs used), every step touches down on its footprint, no sole slides."""
    cfg, _, _ = robot
    s = lm.GeneratorSettings()
    s.control_period = period
    gen = lm.PatternGenerator(cfg, s, lm.Pose2(0, 0.095, 0), lm.Pose2(0, -0.095, 0), 0.5013, 0.7004)
    for i in range(3):
        side = lm.Side.Right if i % 2 == 0 else lm.Side.Left
        gen.add_footstep(footstep(side, 0.2 * (i + 1), -0.095 if side == lm.Side.Right else 0.095, 0.0,
                                  ss=0.701, ds=0.1033))
    plan = gen.plan()
    tm = plan.timing(0)
    assert tm.single_support.requested == 0.701
    assert tm.single_support.periods == round(0.701 / period)
    assert tm.single_support.used == tm.single_support.periods * period
    assert plan[0].single_support == tm.single_support.used
    assert plan.initial_timing().requested == 0.5013
    assert plan.final_timing().used == plan.final_timing().periods * period
    soles = SoleWatch(cfg)
    landed = {}
    while not gen.finished():
        out = gen.step()
        soles.see(gen, out)
        if out.phase.kind == lm.PhaseKind.Double and out.phase.step not in landed:
            landed[out.phase.step] = out.left_sole if plan[out.phase.step].side == lm.Side.Left else out.right_sole
    assert not gen.failure() and gen.steps_completed() == 3
    assert gen.time() == pytest.approx(plan.end_time())
    for i, M in landed.items():
        r = gen.footprints()[i].realized
        assert math.hypot(M[0, 3] - r.x, M[1, 3] - r.y) < 1e-3 and abs(M[2, 3]) < 1e-4
    assert soles.slide < 1e-4 and soles.lowest > -2e-4 and soles.support_mismatches == 0


def test_start_stance_closer_than_the_safety_distance_is_refused(robot):
    cfg, _, _ = robot
    s = lm.GeneratorSettings()
    s.safety_distance = 0.15
    with pytest.raises(ValueError, match="start"):
        lm.PatternGenerator(cfg, s, lm.Pose2(0, 0.095, 0), lm.Pose2(0, -0.095, 0))
