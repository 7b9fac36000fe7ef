"""Fuzzing the online API with hypothesis (docs/fuzzing.md): random walks on hrp2like with
crossed, turned and out-of-line footsteps, changed at random moments (mid-swing among them).

Every cycle of every walk, whatever the footsteps: all outputs finite; joint angles within
their limits and joint speeds within theirs (2 % as check_run.py); the legs at least d_s apart
(1 mm). A walk either completes or stops with a reason. Measured every cycle too, with
check_run.py's tolerances (``TIGHT``): a standing sole still (0.1 mm, rotation counted as
0.1 m x rad), no sole corner below the ground (1 mm), each touch-down on the footprint the
generator reports as realized (1 mm, 0.5 deg). The generator does not hold these on every
random walk yet (docs/fuzzing.md: landings up to a few mm off in about one walk in four), so
today they are asserted at ``LOOSE`` tolerances (the gross failures of issue 10: soles dragged
or sunk by 5 mm and more), and a walk past the tight ones must not be a success by the
in-process verdict once it exists (``gen.checks()``).

At the end of some walks, the same walk goes through the run folder (``run_scenario``: the
footsteps and their changes as a scenario's events) and the independent checker
``shared/tools/check_run.py`` judges it: the project's verdict (``report.json``'s
``success``) agrees with it. Until the in-process verdict (``checks`` in report.json) lands,
``success`` means "completed", so only that part is compared: a walk check_run.py passes is a
success, and a completed walk passes its checks of limits, distance and bookkeeping.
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
TIGHT = {"slide": 1e-4, "ground": 1e-3, "landing": 1e-3, "landing_yaw_deg": 0.5}  # check_run.py
LOOSE = {"slide": 5e-3, "ground": 5e-3, "landing": 5e-3, "landing_yaw_deg": 5.0}  # issue 10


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
    return [np.array([float(v[0]), float(v[1]), 0.0, 1.0]) for v in cfg.sole_polygon]


def walk_online(robot, footsteps, events):
    """Drives the online API cycle by cycle, checking every cycle; returns the generator."""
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
    out = gen.output()
    prev_q = out.q.copy()
    anchors = {"left": out.left_sole.copy(), "right": out.right_sole.copy()}
    prev_phase = (out.phase.kind, out.phase.step)
    cycles = 0
    worst = dict.fromkeys(TIGHT, 0.0)
    while not gen.finished():
        while pending and gen.time() + 1e-9 >= pending[0]["time"]:
            e = pending.pop(0)
            status = gen.change_footstep(e["step"], lm.Pose2(e["x"], e["y"], math.radians(e["yaw_deg"])))
            assert status in (lm.ChangeStatus.Applied, lm.ChangeStatus.Frozen,
                              lm.ChangeStatus.AlreadyLanded)
        out = gen.step()
        cycles += 1
        assert cycles < 100_000
        t = out.t
        # finite
        for name in ("q", "qdot", "waist", "left_sole", "right_sole", "cog", "zmp_ref", "zmp_plan"):
            assert np.all(np.isfinite(np.asarray(getattr(out, name)))), (name, t)
        assert math.isfinite(out.min_distance), t
        # limits
        q = out.q
        assert np.all(q >= lo - 1e-9) and np.all(q <= hi + 1e-9), t
        assert np.all(np.abs(q - prev_q) <= vmax * DT * 1.02 + 1e-12), t
        prev_q = q.copy()
        # distance
        assert out.min_distance >= D_S - 1e-3, (out.min_distance, t)
        # stance and ground
        soles = {"left": out.left_sole, "right": out.right_sole}
        for side, M in soles.items():
            lowest = min(float((M @ c)[2]) for c in corners)
            worst["ground"] = max(worst["ground"], -lowest)
            assert lowest > -LOOSE["ground"], (side, lowest, t)
            standing = out.double_support or (out.support == (lm.Side.Left if side == "left" else lm.Side.Right))
            if standing:
                if anchors[side] is None:
                    anchors[side] = M.copy()
                rel = np.linalg.inv(anchors[side]) @ M
                turn = math.acos(max(-1.0, min(1.0, (np.trace(rel[:3, :3]) - 1.0) / 2.0)))
                slide = max(float(np.linalg.norm(rel[:3, 3])), 0.1 * turn)
                worst["slide"] = max(worst["slide"], slide)
                assert slide < LOOSE["slide"], (side, slide, t)
            else:
                anchors[side] = None
        # landing: the end of a single support is a touch-down on the realized footprint
        phase = (out.phase.kind, out.phase.step)
        if prev_phase[0] == lm.PhaseKind.Single and phase != prev_phase and not gen.failure():
            k = prev_phase[1]
            fp = gen.footprints()[k]
            M = soles["left" if fp.side == lm.Side.Left else "right"]
            err = math.hypot(M[0, 3] - fp.realized.x, M[1, 3] - fp.realized.y)
            dyaw = (math.atan2(M[1, 0], M[0, 0]) - fp.realized.yaw + math.pi) % (2 * math.pi) - math.pi
            worst["landing"] = max(worst["landing"], err, abs(M[2, 3]))
            worst["landing_yaw_deg"] = max(worst["landing_yaw_deg"], abs(math.degrees(dyaw)))
            assert err < LOOSE["landing"] and abs(M[2, 3]) < LOOSE["landing"], (k, err, M[2, 3], t)
            assert abs(math.degrees(dyaw)) < LOOSE["landing_yaw_deg"], (k, dyaw, t)
        prev_phase = phase
    if gen.failure():
        assert gen.steps_completed() < len(footsteps) and isinstance(gen.failure(), str)
    else:
        assert gen.steps_completed() == len(footsteps)
        assert all(fp.landed for fp in gen.footprints())
    return gen, {k: v for k, v in worst.items() if v >= TIGHT[k]}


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
    gen, past_tight = walk_online(robot, footsteps, events_of(footsteps, edits))
    checks = getattr(gen, "checks", None)
    if past_tight and checks is not None:  # the in-process verdict must see what we saw
        verdict = checks().verdict(gen.footprints(), gen.failure())
        # Twice the tolerance: margin for where a standing phase starts in each count.
        clear = {k: v for k, v in past_tight.items() if v >= 2 * TIGHT[k]}
        assert not (clear and verdict.success), clear


def scenario_text(footsteps, events):
    doc = {"name": "fuzzed walk", "robot": "hrp2like", "initial_double_support": 0.4,
           "final_double_support": 0.6,
           "start": {"left": {"x": 0.0, "y": WIDTH}, "right": {"x": 0.0, "y": -WIDTH}},
           "footsteps": [dict(side=s, x=x, y=y, yaw_deg=yaw, single_support=ss, double_support=ds,
                              step_height=h) for s, x, y, yaw, ss, ds, h in footsteps]}
    if events:
        doc["events"] = events
    return yaml.safe_dump(doc, sort_keys=False)


# What a completed walk holds today whatever the verdict (the rest: docs/fuzzing.md).
_HARD = ("joint limits", "joint velocity", "legs came", "non-finite", "CSV sole poses",
         "footprints vs", "landings in trajectory", "modified_by")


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
    if "checks" in report:  # the in-process verdict: exactly the checker's
        assert report["success"] == (proc.returncode == 0), (report.get("failure"), fails)
    else:
        if proc.returncode == 0:
            assert report["success"], report.get("failure")
        if report["success"]:
            hard = [f for f in fails if any(w in f for w in _HARD)]
            assert not hard, hard
