"""The generator inside a MuJoCo control loop (legmotion.closed_loop, docs/simulation.md): the
pass-through controller reproduces the open-loop replay, the estimates agree with ground truth
with the noise on, corrections reach the command with the constraints held, a bump under a
landing is felt early by the F/T sensors, events run, a fall fails the run. Short walks only."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import legmotion

mujoco = pytest.importorskip("mujoco")
if not hasattr(legmotion, "ControlLoop"):
    pytest.skip("compiled control loop not built", allow_module_level=True)

from legmotion.closed_loop import (ClosedLoopSettings, bump_under_step,  # noqa: E402
                                   extra_columns, run_closed_loop)
from legmotion.run import run_scenario, trajectory_columns  # noqa: E402
from legmotion.scenario import load_scenario  # noqa: E402
from legmotion.simulate import SimulationSettings, simulate_run  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CHECKER = next((p for p in (os.path.join(os.path.dirname(ROOT), "shared", "tools", "check_run.py"),
                            os.path.join(os.path.dirname(os.path.dirname(ROOT)), "shared", "tools",
                                         "check_run.py")) if os.path.isfile(p)), "")

TWO_STEPS = """
name: two steps
robot: hrp2like
control_period: 0.005
timing: {single_support: 0.7, double_support: 0.1, step_height: 0.07}
initial_double_support: 0.6
final_double_support: 0.6
start:
  left:  {x: 0.0, y: 0.095, yaw_deg: 0}
  right: {x: 0.0, y: -0.095, yaw_deg: 0}
footsteps:
  - {side: right, x: 0.2, y: -0.095}
  - {side: left,  x: 0.4, y: 0.095}
  - {side: right, x: 0.4, y: -0.095}
"""

WITH_EVENT = TWO_STEPS.replace('name: two steps', 'name: two steps with an event') + """
events:
  - {time: 1.0, step: 1, x: 0.35, y: 0.11, yaw_deg: 5}
"""


def _read_csv(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
        rows = [line.rstrip("\n").split(",") for line in f]
    return header, rows


@pytest.fixture(scope="module")
def scenario_file(tmp_path_factory):
    base = tmp_path_factory.mktemp("closed")
    path = base / "two_steps.yaml"
    path.write_text(TWO_STEPS)
    return str(path)


@pytest.fixture(scope="module")
def open_loop(scenario_file, tmp_path_factory):
    out = str(tmp_path_factory.mktemp("open") / "run")
    res = run_scenario(load_scenario(scenario_file), out, progress=False, figures=False)
    assert res.success, res.failure
    return out, simulate_run(out)


@pytest.fixture(scope="module")
def closed(scenario_file, tmp_path_factory):
    out = str(tmp_path_factory.mktemp("closed_run") / "run")
    return out, run_closed_loop(scenario_file, out)


def test_pass_through_reproduces_open_loop(open_loop, closed):
    _, ol = open_loop
    _, cl = closed
    assert cl.success, cl.failure
    a, b = ol.metrics, cl.report["simulation"]["metrics"]
    for key in ("max_tilt_deg", "final_waist_drift", "max_slip", "min_waist_height_ratio",
                "zmp_on_sole_edge_time"):
        assert b[key] == pytest.approx(a[key], rel=1e-6, abs=1e-9), key
    for key in ("zmp_error", "zmp_ref_error", "zmp_error_filtered_steady"):
        assert b[key]["rms"] == pytest.approx(a[key]["rms"], rel=1e-6), key
        assert b[key]["p99"] == pytest.approx(a[key]["p99"], rel=1e-6), key
    assert cl.report["closed_loop"]["max_command_deviation_rad"] <= 1e-12


def test_standard_columns_are_the_generators_output(open_loop, closed):
    ol_dir, _ = open_loop
    cl_dir, cl = closed
    h1, r1 = _read_csv(os.path.join(ol_dir, "trajectory.csv"))
    h2, r2 = _read_csv(os.path.join(cl_dir, "trajectory.csv"))
    names = cl.report["robot"]["joint_names"]
    assert h2 == trajectory_columns(names) + extra_columns(names)
    assert h2[:len(h1)] == h1
    assert len(r1) == len(r2)
    standard = [h1.index(c) for c in h1 if not c.startswith("time_us")]
    for a, b in zip(r1, r2):
        assert [a[i] for i in standard] == [b[i] for i in standard]
    for name in ("report.json", "footprints.json"):
        assert os.path.isfile(os.path.join(cl_dir, name))
    with open(os.path.join(cl_dir, "report.json")) as f:
        report = json.load(f)
    assert report["success"] is True and report["mode"] == "closed_loop"
    assert report["simulation"]["stayed_up"] is True


@pytest.mark.skipif(not os.path.isfile(CHECKER), reason="shared checker not available")
def test_independent_checker_accepts_the_folder(closed, scenario_file):
    cl_dir, _ = closed
    r = subprocess.run([sys.executable, CHECKER, cl_dir, "--scenario", scenario_file],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_estimates_agree_with_ground_truth_with_noise_on(closed):
    _, cl = closed
    c = cl.report["closed_loop"]
    assert c["noise"]["gyro_noise"] >= 0.005 and c["noise"]["force_noise"] >= 0.5
    assert c["estimator_tilt_error_deg"]["max"] <= 0.2
    assert c["ft_zmp_error_m"]["max"] <= 0.005
    # The readings are noisy (not ground truth in disguise).
    cols = cl.columns
    names = cl.report["robot"]["joint_names"]
    dq = cols[f"meas_q_{names[3]}"] - cols[f"gt_q_{names[3]}"]
    assert 0 < np.max(np.abs(dq)) <= math.pi / 65536 + 1e-12
    assert np.std(cols["meas_gyro_x"][:100]) > 0.003


def test_contact_events_from_force_sensing(closed):
    _, cl = closed
    timing = cl.report["closed_loop"]["touchdown_timing"]
    assert len(timing) == 3
    for t in timing:
        assert t["detected"] is not None, t
        assert -0.02 <= t["early_by"] <= 0.1, t  # the open-loop replay lands 40-50 ms early


def test_bump_under_a_landing_is_felt_early(closed, scenario_file, tmp_path):
    _, flat = closed
    sc = load_scenario(scenario_file)
    sim = SimulationSettings(bumps=[bump_under_step(sc, 1, 0.005)])
    res = run_closed_loop(sc, str(tmp_path / "bump"), settings=ClosedLoopSettings(simulation=sim))
    assert res.report["simulation"]["stayed_up"], res.failure
    flat_t = flat.report["closed_loop"]["touchdown_timing"][1]["detected"]
    bump_t = res.report["closed_loop"]["touchdown_timing"][1]["detected"]
    assert bump_t < flat_t - 0.005
    # The generator's output keeps its timeline: the standard columns do not change.
    for key in ("q_RLEG_KNEE", "lsole_z", "waist_x"):
        np.testing.assert_array_equal(res.columns[key], flat.columns[key])
    assert np.max(res.columns["gt_lsole_z"]) > 0.004  # the left sole stood on the bump


class ShiftWaist(legmotion.Controller):
    def compute(self, inp, out):
        out.waist_offset = np.array([0.0, 0.01, 0.0])
        out.support_tilt = np.array([0.0, 0.0])
        out.other_sole_offset = np.zeros(3)
        out.other_sole_tilt = np.zeros(2)


def test_python_controller_corrections_move_the_commanded_waist(scenario_file):
    res = run_closed_loop(scenario_file, None, controller=ShiftWaist(),
                          settings=ClosedLoopSettings(duration=1.0))
    cols = res.columns
    dy = cols["cmd_waist_y"] - cols["waist_y"]
    assert np.all(np.abs(dy[40:] - 0.01) < 1.5e-3)
    assert np.all(cols["cmd_waist_offset_y"][1:] > 0)
    assert np.min(cols["cmd_min_distance"]) >= 0.03 - 1e-3
    assert res.report["closed_loop"]["controller"] == "python"


def test_scenario_with_events_runs_closed_loop(tmp_path):
    path = tmp_path / "event.yaml"
    path.write_text(WITH_EVENT)
    res = run_closed_loop(str(path), str(tmp_path / "run"))
    assert res.success, res.failure
    assert res.report["events"][0]["status"] == "applied"
    fp = json.loads((tmp_path / "run" / "footprints.json").read_text())
    assert fp[1]["given"]["x"] == pytest.approx(0.35)


def test_fall_fails_the_run_with_exit_1(scenario_file, tmp_path):
    out = tmp_path / "fall"
    r = subprocess.run([sys.executable, "-m", "legmotion.cli", "simulate", scenario_file,
                        "--closed-loop", "--out", str(out), "--kp", "300", "--kd", "3", "-q"],
                       capture_output=True, text=True)
    assert r.returncode == 1, r.stdout + r.stderr
    report = json.loads((out / "report.json").read_text())
    assert report["success"] is False and "fell" in report["failure"]
    assert report["simulation"]["stayed_up"] is False


def test_cli_closed_loop_refuses_without_out(scenario_file):
    r = subprocess.run([sys.executable, "-m", "legmotion.cli", "simulate", scenario_file,
                        "--closed-loop"], capture_output=True, text=True)
    assert r.returncode == 2 and "--out" in r.stderr
