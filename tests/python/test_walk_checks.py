"""WalkChecks, the in-process verdict (issue 10 item 1), against shared/tools/check_run.py.

Every shipped scenario (and a few random ill-placed walks with changes under way) is run as ``legmotion run`` runs it (``prepare_run`` + ``execute_run``) into
a temporary folder; check_run.py (``--expect-collision`` for the ``*_conventional`` baselines) then
checks the written files with Pinocchio's own Python bindings. The generator's own WalkChecks must
give the same figures and the same pass/fail for every check.
"""
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import legmotion as lm
from legmotion.run import execute_run, prepare_run
from legmotion.scenario import load_scenario

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((REPO / "scenarios").glob("*.yaml"))
CHECK_RUN = (REPO / ".." / "shared" / "tools" / "check_run.py").resolve()
if not CHECK_RUN.exists():  # a worktree beside main: /work/wt/<name>
    CHECK_RUN = (REPO / ".." / ".." / "shared" / "tools" / "check_run.py").resolve()

# check_run.py figure -> (WalkChecks check, tolerance). The checker prints figures rounded to 1e-6.
FIGURES = {
    "min_distance": ("min_distance", 2e-6),
    "support_slide": ("support_slide", 2e-6),
    "lowest_sole_corner": ("lowest_sole_corner", 2e-6),
    "landing_error": ("landing_error", 2e-6),
    "multibody_zmp_vs_ref_p995": ("multibody_zmp_vs_ref_p995", 2e-6),
    "zmp_outside_support_max": ("zmp_outside_support_max", 2e-6),
    "max_joint_velocity_ratio": ("max_joint_velocity_ratio", 2e-6),
    "joint_limit_violation_rad": ("joint_limit_violation_rad", 2e-6),
    "min_sole_gap": ("min_sole_gap", 2e-6),
    "kinematic_mismatch": ("kinematic_mismatch", 2e-6),
}

# check_run.py FAIL line -> the check that reports it (None: a check of the written report against
# itself, which the in-process verdict has no counterpart for).
FAIL_PATTERNS = [
    ("report success=", "stopped"),
    ("non-finite values", "finite"),
    ("joint limits violated", "joint_limit_violation_rad"),
    ("joint velocity ratio", "max_joint_velocity_ratio"),
    ("CSV sole poses differ", "kinematic_mismatch"),
    ("legs came to", "min_distance"),
    ("baseline expected to violate", "min_distance"),
    ("reported min_distance", None),
    ("a standing sole slid", "support_slide"),
    ("a sole corner went", "lowest_sole_corner"),
    ("landings in trajectory vs", "landings"),
    ("landed at z=", "landing_height"),
    ("landed tilted", "landing_tilt_deg"),
    ("modified_by=", "modified_by"),
    ("yaw off by", "landing_yaw_deg"),
    (" landed", "landing_side"),  # "step i side s but s' landed" (after the other "landed" lines)
    ("a sole landed", "landing_error"),
    ("realized footprints overlap", "min_sole_gap"),
    ("multi-body ZMP off", "multibody_zmp_vs_ref_p995"),
    ("ZMP leaves the support polygon", "zmp_outside_support_max"),
    ("reported zmp differs", None),
]


def fail_check(line):
    text = line[len("FAIL "):]
    if text.startswith("a sole landed"):
        return "landing_error"
    for pattern, name in FAIL_PATTERNS:
        if pattern in text:
            return name
    raise AssertionError(f"unknown check_run.py failure: {line}")


def expects_collision(stem):
    return stem.endswith("_conventional")


RANDOM_SEEDS = range(4)
RANDOM = [f"random_{seed}" for seed in RANDOM_SEEDS]


def random_scenario(seed, path):
    """An ill-placed walk with changes under way, as in test_pattern_generator.py's random walks
    (overlapping, crossed, turned, out of reach): some stop, some break a check."""
    import yaml
    rng = np.random.default_rng(1000 + seed)
    steps, x = [], 0.0
    for i in range(5):
        side = "right" if i % 2 == 0 else "left"
        x += rng.uniform(-0.05, 0.25)
        nominal = -0.095 if side == "right" else 0.095
        y = nominal + rng.uniform(-0.2, 0.12) * (1 if nominal > 0 else -1)
        steps.append({"side": side, "x": float(x), "y": float(y), "yaw_deg": float(np.degrees(rng.uniform(-0.4, 0.4)))})
    events = []
    for t in sorted(rng.uniform(0.5, 3.5, size=3)):
        i = int(rng.integers(0, 5))
        events.append({"time": round(float(t), 3), "step": i, "x": steps[i]["x"] + float(rng.uniform(-0.1, 0.1)),
                       "y": steps[i]["y"] + float(rng.uniform(-0.1, 0.1)),
                       "yaw_deg": steps[i]["yaw_deg"] + float(np.degrees(rng.uniform(-0.3, 0.3)))})
    doc = {"name": f"random ill-placed walk {seed}", "robot": "hrp2like",
           "timing": {"single_support": 0.7, "double_support": 0.1, "step_height": 0.05},
           "initial_double_support": 0.4, "final_double_support": 0.6, "footsteps": steps, "events": events}
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("walk_checks")
    out = {}
    paths = list(SCENARIOS) + [random_scenario(seed, root / f"random_{seed}.yaml") for seed in RANDOM_SEEDS]
    for path in paths:
        d = root / path.stem
        prep = prepare_run(load_scenario(str(path)))
        res = execute_run(prep, str(d), progress=False, figures=False)
        cmd = [sys.executable, str(CHECK_RUN), str(d)]
        if expects_collision(path.stem):
            cmd.append("--expect-collision")
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
        lines = p.stdout.strip().splitlines()
        assert lines, p.stderr
        figures = json.loads(lines[0])
        fails = [ln for ln in lines[1:] if ln.startswith("FAIL ") and not ln.startswith("FAIL (")]
        gen = prep.generator
        limits = lm.CheckLimits()
        limits.expect_collision = expects_collision(path.stem)
        verdict = gen.checks().verdict(gen.footprints(), res.failure or "", limits)
        out[path.stem] = dict(res=res, dir=d, figures=figures, fails=fails, code=p.returncode,
                              verdict=verdict, checks=gen.checks(), gen=gen, prep=prep)
    return out


@pytest.mark.parametrize("name", [p.stem for p in SCENARIOS] + RANDOM)
def test_figures_agree_with_check_run(runs, name):
    r = runs[name]
    v = r["verdict"]
    for fig, (check, tol) in FIGURES.items():
        theirs = r["figures"][fig]
        mine = v.check(check).value
        if isinstance(theirs, float) and math.isinf(theirs) or theirs is None:
            assert math.isinf(mine), (fig, mine, theirs)
            continue
        assert mine == pytest.approx(theirs, abs=tol), (fig, mine, theirs)


@pytest.mark.parametrize("name", [p.stem for p in SCENARIOS] + RANDOM)
def test_pass_fail_agrees_with_check_run(runs, name):
    r = runs[name]
    v = r["verdict"]
    theirs = {fail_check(f) for f in r["fails"]} - {None}
    mine = {c.name for c in v.checks if c.enforced and not c.passed}
    if not v.completed:
        mine.add("stopped")
    assert mine == theirs, (r["fails"], [c.as_dict() for c in v.checks])
    # The checker passes exactly when the run is what it should be (a walk within every check, or
    # a conventional baseline that collides), unless the written report disagrees with its own
    # files (e.g. the zmp columns written by run.py's replay, not WalkChecks.zmp()).
    report_only = [f for f in r["fails"] if fail_check(f) is None]
    assert (r["code"] == 0) == (v.expectation_met and not report_only)
    # A completed walk that fails names its first failed check in check_run.py's words.
    theirs_first = [f[len("FAIL "):] for f in r["fails"] if fail_check(f) not in (None, "stopped")]
    if v.completed and theirs_first:
        assert v.failure == theirs_first[0]
    assert v.success == (v.expectation_met and not expects_collision(name))
    if expects_collision(name):
        assert not v.success and v.failure


@pytest.mark.parametrize("name", ["cross_legged", "wide_step_turning"])
def test_zmp_of_every_row_is_the_checkers(runs, name):
    """The per-row multi-body ZMP, recomputed here line by line as check_run.py does."""
    r = runs[name]
    info = r["prep"].robot_info
    cols = np.genfromtxt(r["dir"] / "trajectory.csv", delimiter=",", names=True, dtype=None, encoding=None)
    names = info["joint_names"]
    ff = pin.buildModelFromUrdf(info["urdf"], pin.JointModelFreeFlyer())
    q_ref = pin.neutral(ff)
    for jn, val in (info.get("locked_joints") or {}).items():
        q_ref[ff.joints[ff.getJointId(jn)].idx_q] = val
    lock = [ff.getJointId(j) for j in ff.names[2:] if j not in names]
    model = pin.buildReducedModel(ff, lock, q_ref) if lock else ff
    data = model.createData()
    fidx = [model.joints[model.getJointId(j)].idx_q for j in names]
    mass = sum(i.mass for i in model.inertias)
    t = cols["t"]
    dt = float(np.median(np.diff(t)))
    n = len(t)
    qs = []
    for k in range(n):
        quat = pin.Quaternion(*(float(cols[f"waist_q{a}"][k]) for a in "wxyz"))
        quat.normalize()
        q = np.zeros(model.nq)
        q[:3] = [cols[f"waist_{a}"][k] for a in "xyz"]
        q[3:7] = pin.Quaternion(quat.matrix()).coeffs()
        q[fidx] = [cols[f"q_{j}"][k] for j in names]
        qs.append(q)
    com, ang = [], []
    for k in range(1, n - 1):
        v = pin.difference(model, qs[k - 1], qs[k + 1]) / (2 * dt)
        pin.computeCentroidalMomentum(model, data, qs[k], v)
        com.append(data.com[0].copy())
        ang.append(data.hg.angular.copy())
    com, ang = np.array(com), np.array(ang)
    cdd = np.gradient(np.gradient(com, dt, axis=0), dt, axis=0)
    ld = np.gradient(ang, dt, axis=0)
    zx = com[:, 0] - (mass * com[:, 2] * cdd[:, 0] + ld[:, 1]) / (mass * (9.81 + cdd[:, 2]))
    zy = com[:, 1] - (mass * com[:, 2] * cdd[:, 1] - ld[:, 0]) / (mass * (9.81 + cdd[:, 2]))
    mine = r["checks"].zmp()
    assert mine.shape == (n, 2)
    err = np.linalg.norm(mine[1:-1] - np.stack([zx, zy], axis=1), axis=1)
    assert err.max() < 1e-6, (err.max(), int(err.argmax()) + 1)
    assert np.all(np.isfinite(mine))


def test_last_follows_the_walk_and_row_zero_is_the_initial_state(runs):
    r = runs["straight_walking"]
    checks = r["checks"]
    assert checks.rows() == r["res"].cycles
    last = checks.last()
    assert last.row == checks.rows() - 1
    assert last.zmp_row == last.row - 3
    assert last.support == lm.SupportLabel.Double
    assert last.slide == pytest.approx(r["verdict"].check("support_slide").value)
    d = r["verdict"].as_dict()
    assert d["success"] is True and d["failure"] is None
    assert [c["name"] for c in d["checks"]][:3] == ["finite", "joint_limit_violation_rad",
                                                     "max_joint_velocity_ratio"]


def test_online_values_per_cycle():
    """Driven cycle by cycle: last() describes each new row; the lag of the ZMP is three rows."""
    from legmotion.robot_config import load_robot_config
    robot, _ = load_robot_config("hrp2like")
    gen = lm.PatternGenerator(robot, lm.GeneratorSettings(), lm.Pose2(0.0, 0.095, 0.0),
                              lm.Pose2(0.0, -0.095, 0.0), 0.5, 0.5)
    step = lm.Footstep()
    step.side = lm.Side.Right
    step.pose = lm.Pose2(0.15, -0.095, 0.0)
    gen.add_footstep(step)
    assert gen.checks().rows() == 1
    landed = 0
    while not gen.finished():
        out = gen.step()
        last = gen.checks().last()
        assert last.t == out.t
        assert last.min_distance == pytest.approx(out.min_distance, abs=1e-9)
        assert out.time_us.checks > 0.0
        if last.row >= 4:
            assert last.zmp_row == last.row - 3
            assert gen.checks().zmp()[last.zmp_row] == pytest.approx(last.zmp)
        landed += last.landed
    assert landed == 1
    v = gen.checks().verdict(gen.footprints())
    assert v.success, v.failure


def test_checks_can_be_switched_off():
    from legmotion.robot_config import load_robot_config
    robot, _ = load_robot_config("hrp2like")
    s = lm.GeneratorSettings()
    s.checks = False
    gen = lm.PatternGenerator(robot, s, lm.Pose2(0.0, 0.095, 0.0), lm.Pose2(0.0, -0.095, 0.0))
    assert not gen.has_checks()
    with pytest.raises(ValueError, match="checks"):
        gen.checks()
    assert gen.step().time_us.checks == 0.0


def test_replaying_a_run_folder_gives_the_same_verdict(runs):
    """WalkChecks.add_row fed from trajectory.csv (a run folder, e.g. one written by another loop)."""
    r = runs["cross_legged"]
    prep = r["prep"]
    cols = np.genfromtxt(r["dir"] / "trajectory.csv", delimiter=",", names=True, dtype=None, encoding=None)
    w = lm.WalkChecks(prep.robot_config, prep.settings.control_period, prep.settings.safety_distance)
    labels = {"left": lm.SupportLabel.Left, "right": lm.SupportLabel.Right, "double": lm.SupportLabel.Double}

    def pose(prefix, k):
        quat = pin.Quaternion(*(float(cols[f"{prefix}_q{a}"][k]) for a in "wxyz"))
        quat.normalize()
        M = np.eye(4)
        M[:3, :3] = quat.matrix()
        M[:3, 3] = [cols[f"{prefix}_{a}"][k] for a in "xyz"]
        return M

    names = prep.robot_info["joint_names"]
    for k in range(len(cols)):
        w.add_row(float(cols["t"][k]), labels[str(cols["support"][k])],
                  np.array([cols[f"q_{j}"][k] for j in names]), pose("waist", k), pose("lsole", k),
                  pose("rsole", k), np.array([cols["zmp_ref_x"][k], cols["zmp_ref_y"][k]]))
    mine = w.verdict(r["gen"].footprints())
    theirs = r["verdict"]
    assert mine.success == theirs.success
    for a, b in zip(mine.checks, theirs.checks):
        assert a.name == b.name and a.passed == b.passed
        assert a.value == pytest.approx(b.value, abs=1e-9, rel=1e-9) or (math.isinf(a.value) and math.isinf(b.value))
    assert np.abs(w.zmp() - r["checks"].zmp()).max() < 1e-9


def test_limits_are_validated():
    limits = lm.CheckLimits()
    limits.zmp_edge_samples = 0
    with pytest.raises(ValueError, match="zmp_edge_samples"):
        limits.validate()
