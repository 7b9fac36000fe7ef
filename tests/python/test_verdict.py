"""One verdict: the run's own (computed in-process by the generator's checks) and the independent
checker's (shared/tools/check_run.py, which reloads the URDF with Pinocchio's Python bindings)
agree on random ill-placed walks with changes at any cycle, on walks built to fail a check, and
their figures agree value by value."""
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import legmotion as lm
from legmotion.recorder import RunRecorder
from legmotion.robot_config import load_robot_config
from legmotion.run import run_scenario
from legmotion.scenario import parse_scenario

REPO = Path(__file__).resolve().parents[2]
CHECK_RUN = (REPO / ".." / "shared" / "tools" / "check_run.py").resolve()
# check_run.py's figure -> the tolerance within which the in-process check's value must equal it
SAME_FIGURES = {"min_distance": 1e-6, "support_slide": 1e-6, "lowest_sole_corner": 1e-6,
                "landing_error": 1e-6, "max_joint_velocity_ratio": 1e-6,
                "multibody_zmp_vs_ref_p995": 5e-4, "zmp_outside_support_max": 5e-4}


def check_run(out, *extra):
    proc = subprocess.run([sys.executable, str(CHECK_RUN), str(out), *map(str, extra)],
                          capture_output=True, text=True, timeout=600)
    lines = proc.stdout.splitlines()
    return proc.returncode, json.loads(lines[0]), [l[5:] for l in lines if l.startswith("FAIL ")]


def assert_agree(report, out, *extra):
    code, figures, fails = check_run(out, *extra)
    assert (code == 0) == report["success"], (report["failure"], fails)
    checks = report["checks"]
    for name, tol in SAME_FIGURES.items():
        if name in checks and figures.get(name) is not None and math.isfinite(figures[name]):
            assert checks[name]["value"] == pytest.approx(figures[name], abs=tol), name
    return code, figures, fails


@pytest.fixture(scope="module")
def robot():
    return load_robot_config("hrp2like")


def random_walk(robot, seed, out):
    """A random ill-placed walk with random changes, recorded into ``out``."""
    cfg, info = robot
    rng = np.random.default_rng(1000 + seed)
    gen = lm.PatternGenerator(cfg, lm.GeneratorSettings(), lm.Pose2(0.0, 0.095, 0.0),
                              lm.Pose2(0.0, -0.095, 0.0), 0.4, 0.6)
    x, n = 0.0, 4
    for i in range(n):
        f = lm.Footstep()
        f.side = lm.Side.Right if i % 2 == 0 else lm.Side.Left
        x += rng.uniform(-0.05, 0.25)
        nominal = -0.095 if f.side == lm.Side.Right else 0.095
        f.pose = lm.Pose2(x, nominal + rng.uniform(-0.2, 0.12) * math.copysign(1, nominal),
                          rng.uniform(-0.4, 0.4))
        f.single_support, f.double_support, f.step_height = rng.uniform(0.6, 0.9), 0.1, 0.05
        gen.add_footstep(f)
    changes = sorted(rng.uniform(0.5, 3.0, size=2))
    with RunRecorder(gen, str(out), info, name=f"random {seed}", figures=False) as rec:
        while not gen.finished():
            if changes and gen.time() >= changes[0]:
                changes.pop(0)
                i = int(rng.integers(0, n))
                p = gen.footprints()[i].given
                gen.change_footstep(i, lm.Pose2(p.x + rng.uniform(-0.1, 0.1), p.y + rng.uniform(-0.1, 0.1),
                                                p.yaw + rng.uniform(-0.3, 0.3)))
            rec.record(gen.step())
        return rec.finish()


@pytest.mark.parametrize("seed", range(6))
def test_random_walks_get_the_checkers_verdict(robot, tmp_path, seed):
    result = random_walk(robot, seed, tmp_path / "run")
    assert_agree(result.report, tmp_path / "run")
    if not result.success:
        assert result.failure  # a reason, always


DEEPLY_CROSSED_FAST = """
name: deeply crossed at 0.8 s
robot: hrp2like
timing: {single_support: 0.8, double_support: 0.1, step_height: 0.07}
initial_double_support: 1.0
final_double_support: 1.0
start:
  left:  {x: 0.0, y: 0.095, yaw_deg: 0}
  right: {x: 0.0, y: -0.095, yaw_deg: 0}
footsteps:
  - {side: left,  x: 0.30, y: 0.03}
  - {side: right, x: 0.60, y: 0.07}
  - {side: left,  x: 0.90, y: -0.02}
  - {side: right, x: 1.20, y: -0.10}
  - {side: left,  x: 1.20, y: 0.09}
"""


def test_a_completed_walk_that_would_tip_is_not_a_success(tmp_path):
    """Landings beyond reach, corrected late (the paper's landing modification alone, without
    the prediction of issue 13): the multi-body ZMP leaves the support polygon. The walk
    completes, but it is not a success, and the checker agrees."""
    out = tmp_path / "run"
    text = DEEPLY_CROSSED_FAST.replace("robot: hrp2like", "robot: hrp2like\ngenerator: {landing_prediction: false}")
    result = run_scenario(parse_scenario(text), str(out), progress=False, figures=False)
    code, figures, fails = assert_agree(result.report, out)
    assert result.report["steps_completed"] == 5
    assert not result.success and result.exit_code == 1 and code == 1
    assert figures["zmp_outside_support_max"] > 0.005
    failed = [n for n, c in result.report["checks"].items() if not c["passed"]]
    assert "zmp_outside_support_max" in failed
    assert "ZMP" in result.failure  # the first failed check, in the checker's words


def test_the_same_walk_with_landing_prediction_is_a_success(tmp_path):
    """The same landings, predicted a swing ahead (issue 13): a success, and the checker agrees."""
    out = tmp_path / "run"
    result = run_scenario(parse_scenario(DEEPLY_CROSSED_FAST), str(out), progress=False, figures=False)
    code, figures, fails = assert_agree(result.report, out)
    assert result.success and result.exit_code == 0 and code == 0, fails
    assert figures["zmp_outside_support_max"] <= 0.005


def test_a_start_stance_that_violates_the_safety_distance_is_refused(tmp_path):
    from legmotion.scenario import ScenarioError

    text = DEEPLY_CROSSED_FAST.replace("robot: hrp2like", "robot: hrp2like\ngenerator: {safety_distance: 0.15}")
    with pytest.raises(ScenarioError) as e:
        run_scenario(parse_scenario(text), str(tmp_path / "run"), progress=False)
    assert e.value.key_path == "start"
    assert not (tmp_path / "run").exists()
