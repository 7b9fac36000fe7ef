"""Fuzzing the online API with hypothesis (docs/fuzzing.md): random walks on hrp2like with
crossed, turned and out-of-line footsteps, changed at random moments (mid-swing among them).

Every cycle of every walk, whatever the footsteps: all outputs finite; joint angles within
their limits and joint speeds within theirs (2 % as check_run.py); the legs at least d_s apart
(1 mm). A walk either completes or stops with a reason.

Measured every cycle too, exactly as ``shared/tools/check_run.py`` measures them and with its
thresholds (``lm.CheckLimits()``, whose defaults are the checker's): a standing sole still
(0.1 mm, rotation counted as 0.1 m x rad; "standing" from the row's support label), no sole
corner below the ground (1 mm), each touch-down on the footprint the generator reports as
realized (1 mm, |z| 1 mm, yaw and tilt 0.5 deg). The generator does not hold these on every
random walk (docs/fuzzing.md), so they are not asserted walk by walk; instead the fuzzer and
the in-process verdict (``gen.checks().verdict``, what report.json's ``success`` is) must
agree: each measure equals the verdict's check of it and passes or fails with it, and a walk
the verdict calls a success is within every threshold.

At the end of some walks, the same walk goes through the run folder (``run_scenario``: the
footsteps and their changes as a scenario's events) and the independent checker
``shared/tools/check_run.py`` judges it: report.json's ``success`` agrees with it.
"""
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import example, given
from hypothesis import strategies as st

import legmotion as lm
from fuzzing import fuzz_settings
from legmotion.robot_config import load_robot_config

CHECKER = Path(os.environ.get("LEGMOTION_CHECK_RUN", Path(__file__).resolve().parents[2].parent
                               / "shared" / "tools" / "check_run.py"))
DT = 0.005
D_S = 0.03
WIDTH = 0.095  # half the nominal stance width [m]
LIMITS = lm.CheckLimits()  # the thresholds of shared/tools/check_run.py (verdict/check_limits.hpp)
# measure -> (threshold, the verdict's check of the same quantity, sign of the check's value)
MEASURES = {
    "slide": (LIMITS.slide, "support_slide", 1.0),
    "ground": (LIMITS.ground, "lowest_sole_corner", -1.0),  # the check's value: the lowest corner
    "landing": (LIMITS.landing_position, "landing_error", 1.0),
    "landing_height": (LIMITS.landing_height, "landing_height", 1.0),
    "landing_yaw_deg": (LIMITS.landing_angle_deg, "landing_yaw_deg", 1.0),
    "landing_tilt_deg": (LIMITS.landing_angle_deg, "landing_tilt_deg", 1.0),
}


@pytest.fixture(scope="module")
def robot():
    cfg, info = load_robot_config("hrp2like")
    return cfg, info, lm.RobotModel(cfg)


# A walk: footsteps relative to the previous one (forward, width, turn), timing, and changes.
steps = st.lists(st.tuples(
    st.floats(min_value=-0.10, max_value=0.30),      # forward [m]
    st.floats(min_value=-0.08, max_value=0.30),      # width from the other foot [m]; < 0 crossed
    st.floats(min_value=-30.0, max_value=30.0),      # turn [deg]
    st.sampled_from([0.6, 0.7, 0.8, 1.0]),           # single support [s]
    st.sampled_from([0.1, 0.15, 0.2]),               # double support [s]
    st.sampled_from([0.03, 0.05, 0.07]),             # step height [m]
), min_size=2, max_size=5)
changes = st.lists(st.tuples(
    st.integers(min_value=0, max_value=4),            # the step changed
    st.floats(min_value=-0.5, max_value=0.95),        # when, in its swing (< 0: before it)
    st.floats(min_value=-0.12, max_value=0.12),       # dx [m]
    st.floats(min_value=-0.12, max_value=0.12),       # dy [m]
    st.floats(min_value=-20.0, max_value=20.0),       # dyaw [deg]
), max_size=3)


def plan(walk):
    """World landing poses (side, x, y, yaw_deg, ss, ds, h) of a relative walk."""
    feet = {"left": (0.0, WIDTH, 0.0), "right": (0.0, -WIDTH, 0.0)}
    out = []
    for i, (fwd, width, turn, ss, ds, h) in enumerate(walk):
        side = "right" if i % 2 == 0 else "left"
        other = feet["left" if side == "right" else "right"]
        yaw = other[2] + turn
        c, s = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
        lateral = -width if side == "right" else width
        x = other[0] + c * fwd - s * lateral
        y = other[1] + s * fwd + c * lateral
        feet[side] = (x, y, yaw)
        out.append((side, x, y, yaw, ss, ds, h))
    return out


def timeline(footsteps, initial=0.4):
    """Start of each footstep's swing [s]."""
    t, starts = initial, []
    for f in footsteps:
        starts.append(t)
        t += f[4] + f[5]
    return starts


def events_of(footsteps, edits):
    starts = timeline(footsteps)
    out = []
    for k, frac, dx, dy, dyaw in edits:
        if k >= len(footsteps):
            continue
        f = footsteps[k]
        out.append(dict(time=round(max(0.0, starts[k] + frac * f[4]), 3), step=k,
                        x=f[1] + dx, y=f[2] + dy, yaw_deg=f[3] + dyaw))
    return sorted(out, key=lambda e: e["time"])


def sole_corners(cfg):
    return {side: [np.array([float(v[0]), float(v[1]), 0.0, 1.0]) for v in cfg.sole_polygon_of(s)]
            for side, s in (("left", lm.Side.Left), ("right", lm.Side.Right))}


def walk_online(robot, footsteps, events):
    """Drives the online API cycle by cycle, checking every cycle; returns the generator and
    the worst value of each of ``MEASURES`` (measured as check_run.py does)."""
    cfg, info, model = robot
    gen = lm.PatternGenerator(cfg, lm.GeneratorSettings(), lm.Pose2(0.0, WIDTH, 0.0),
                              lm.Pose2(0.0, -WIDTH, 0.0), 0.4, 0.6)
    for side, x, y, yaw, ss, ds, h in footsteps:
        gen.add_footstep(lm.Footstep(side=lm.Side.Left if side == "left" else lm.Side.Right,
                                     pose=lm.Pose2(x=x, y=y, yaw=math.radians(yaw)),
                                     single_support=ss, double_support=ds, step_height=h))
    lo, hi, vmax = model.lower_limits(), model.upper_limits(), model.velocity_limits()
    corners = sole_corners(cfg)
    pending = list(events)
    anchors = {"left": None, "right": None}
    worst = dict.fromkeys(MEASURES, 0.0)
    landings = 0
    prev_q = prev_label = None
    out = gen.output()  # row 0: the initial state (trajectory.csv's first row)
    cycles = 0
    while True:
        t = out.t
        # finite
        for name in ("q", "qdot", "waist", "left_sole", "right_sole", "cog", "zmp_ref", "zmp_plan"):
            assert np.all(np.isfinite(np.asarray(getattr(out, name)))), (name, t)
        assert math.isfinite(out.min_distance), t
        # limits
        q = out.q
        assert np.all(q >= lo - 1e-9) and np.all(q <= hi + 1e-9), t
        if prev_q is not None:
            assert np.all(np.abs(q - prev_q) <= vmax * DT * 1.02 + 1e-12), t
        prev_q = q.copy()
        # distance
        assert out.min_distance >= D_S - 1e-3, (out.min_distance, t)
        # stance and ground, as check_run.py: standing = the support label is the foot or double
        label = lm.support_label(out, gen.plan()).word
        soles = {"left": out.left_sole, "right": out.right_sole}
        for side, M in soles.items():
            lowest = min(float((M @ c)[2]) for c in corners[side])
            worst["ground"] = max(worst["ground"], -lowest)
            if label in (side, "double"):
                if anchors[side] is None:
                    anchors[side] = M.copy()
                rel = np.linalg.inv(anchors[side]) @ M
                turn = math.acos(max(-1.0, min(1.0, (np.trace(rel[:3, :3]) - 1.0) / 2.0)))
                worst["slide"] = max(worst["slide"], float(np.linalg.norm(rel[:3, 3])), 0.1 * turn)
            else:
                anchors[side] = None
        # landing: a single support ending (label left/right -> double) is a touch-down on the
        # realized footprint of the next step landed
        if prev_label in ("left", "right") and label == "double":
            fp = gen.footprints()[landings]
            landings += 1
            M = soles["right" if prev_label == "left" else "left"]
            err = math.hypot(M[0, 3] - fp.realized.x, M[1, 3] - fp.realized.y)
            dyaw = (math.atan2(M[1, 0], M[0, 0]) - fp.realized.yaw + math.pi) % (2 * math.pi) - math.pi
            tilt = math.degrees(math.acos(max(-1.0, min(1.0, float(M[2, 2])))))
            worst["landing"] = max(worst["landing"], err)
            worst["landing_height"] = max(worst["landing_height"], abs(float(M[2, 3])))
            worst["landing_yaw_deg"] = max(worst["landing_yaw_deg"], abs(math.degrees(dyaw)))
            worst["landing_tilt_deg"] = max(worst["landing_tilt_deg"], tilt)
        prev_label = label
        if gen.finished():
            break
        while pending and gen.time() + 1e-9 >= pending[0]["time"]:
            e = pending.pop(0)
            status = gen.change_footstep(e["step"], lm.Pose2(e["x"], e["y"], math.radians(e["yaw_deg"])))
            assert status in (lm.ChangeStatus.Applied, lm.ChangeStatus.Frozen,
                              lm.ChangeStatus.AlreadyLanded)
        out = gen.step()
        cycles += 1
        assert cycles < 100_000
    if gen.failure():
        assert gen.steps_completed() < len(footsteps) and isinstance(gen.failure(), str)
    else:
        assert gen.steps_completed() == len(footsteps)
        assert all(fp.landed for fp in gen.footprints())
    return gen, worst


def assert_agrees_with_the_verdict(gen, worst):
    """The fuzzer's measures and the in-process verdict (report.json's success) agree: the same
    values, passed or failed alike; a success is within every threshold of check_run.py."""
    verdict = gen.checks().verdict(gen.footprints(), gen.failure() or "")
    for k, (limit, name, sign) in MEASURES.items():
        check = verdict.check(name)
        value = sign * float(check.value)
        if not math.isfinite(value):  # no landing yet: the check has nothing to measure
            value = 0.0
        # The same measure (to 0.1 % of its threshold: rounding, e.g. a tilt through acos);
        # on the same side of the threshold, unless within that of it.
        tol = 1e-3 * limit
        assert abs(value - worst[k]) <= tol, (k, worst[k], check)
        if abs(worst[k] - limit) > tol:
            assert check.passed == (worst[k] < limit), (k, worst[k], check)
    if verdict.success:
        past = {k: v for k, v in worst.items() if not v < MEASURES[k][0]}
        assert not past, past
    return verdict


STRAIGHT = [(0.2, 0.19, 0.0, 0.7, 0.1, 0.05)] * 3
CROSSED = [(0.1, -0.05, 0.0, 0.8, 0.1, 0.05), (0.1, 0.19, 0.0, 0.8, 0.1, 0.05)]
TURNING = [(0.05, 0.2, 30.0, 0.8, 0.15, 0.05), (0.05, 0.2, 30.0, 0.8, 0.15, 0.05),
           (0.05, 0.2, 30.0, 0.8, 0.15, 0.05)]


@fuzz_settings(examples=40, shrink=False)
@given(steps, changes)
@example(STRAIGHT, [(1, 0.5, 0.05, -0.1, 10.0)])
@example(CROSSED, [(0, 0.3, 0.0, 0.1, 0.0)])
@example(TURNING, [(2, 0.6, -0.1, 0.1, -20.0)])
def test_random_online_walks_hold_every_invariant_every_cycle(robot, walk, edits):
    footsteps = plan(walk)
    gen, worst = walk_online(robot, footsteps, events_of(footsteps, edits))
    assert_agrees_with_the_verdict(gen, worst)


def scenario_text(footsteps, events):
    doc = {"name": "fuzzed walk", "robot": "hrp2like", "initial_double_support": 0.4,
           "final_double_support": 0.6,
           "start": {"left": {"x": 0.0, "y": WIDTH}, "right": {"x": 0.0, "y": -WIDTH}},
           "footsteps": [dict(side=s, x=x, y=y, yaw_deg=yaw, single_support=ss, double_support=ds,
                              step_height=h) for s, x, y, yaw, ss, ds, h in footsteps]}
    if events:
        doc["events"] = events
    return yaml.safe_dump(doc, sort_keys=False)


@pytest.mark.skipif(not CHECKER.is_file(), reason="shared/tools/check_run.py not available")
@fuzz_settings(examples=6, shrink=False)
@given(steps, changes)
@example(STRAIGHT, [(1, 0.5, 0.05, -0.1, 10.0)])
def test_the_verdict_of_a_random_walk_agrees_with_check_run(robot, tmp_path_factory, walk, edits):
    from legmotion.run import run_scenario
    from legmotion.scenario import ScenarioError, parse_scenario

    footsteps = plan(walk)
    events = events_of(footsteps, edits)
    try:
        sc = parse_scenario(scenario_text(footsteps, events))
    except ScenarioError:  # e.g. an event after the end of the walk: refused input, no run
        return
    out = tmp_path_factory.mktemp("run")
    result = run_scenario(sc, str(out / "run"), progress=False, figures=False)
    report = result.report
    proc = subprocess.run([sys.executable, str(CHECKER), str(out / "run")], capture_output=True,
                          text=True, timeout=600)
    fails = [line for line in proc.stdout.splitlines() if line.startswith("FAIL ")]
    assert "checks" in report  # the in-process verdict: exactly the checker's
    assert report["success"] == (proc.returncode == 0), (report.get("failure"), fails)
