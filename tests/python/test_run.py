"""A run directory end to end: the fixed files and names of shared/spec/output-format.md, written
whole, parseable, with every required column; checked by shared/tools/check_run.py when the
compiled generator is there."""
import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fake_generator as fake
import legmotion
from legmotion.figures import FIGURE_NAMES, figures_from_run
from legmotion.run import run_scenario
from legmotion.scenario import ScenarioError, parse_scenario

REPO = Path(__file__).resolve().parents[2]
CHECK_RUN = (REPO / ".." / "shared" / "tools" / "check_run.py").resolve()
HAVE_GENERATOR = hasattr(legmotion, "PatternGenerator")

SHORT = """
name: short walk
robot: hrp2like
initial_double_support: 0.2
final_double_support: 0.2
timing: {single_support: 0.5, double_support: 0.1, step_height: 0.05}
footsteps:
  - {side: right, x: 0.12, y: -0.095}
  - {side: left, x: 0.24, y: 0.095, yaw_deg: 5}
events:
  - {time: 0.30, step: 0, x: 0.13, y: -0.10}       # early in step 0's swing: applied
  - {time: 0.68, step: 0, x: 0.14, y: -0.10}       # last 20 % of the swing: frozen
  - {time: 1.00, step: 0, x: 0.15, y: -0.10}       # step 0 has landed
"""


def spec_columns(joint_names):
    """The columns output-format.md requires (written out here, independently of run.py)."""
    cols = ["t", "support"] + [f"q_{j}" for j in joint_names]
    for p in ("waist", "lsole", "rsole"):
        cols += [f"{p}_{s}" for s in ("x", "y", "z", "qx", "qy", "qz", "qw")]
    return cols + ["cog_x", "cog_y", "cog_z", "zmp_ref_x", "zmp_ref_y", "zmp_plan_x", "zmp_plan_y",
                   "zmp_x", "zmp_y", "min_distance", "qp_status"]


@pytest.fixture(scope="module")
def test_robot(tmp_path_factory):
    return fake.make_test_robot(str(tmp_path_factory.mktemp("robot")))


@pytest.fixture(scope="module")
def fake_run(tmp_path_factory, test_robot):
    out = tmp_path_factory.mktemp("run") / "out"
    result = run_scenario(parse_scenario(SHORT), str(out), progress=False, robot=test_robot,
                          generator_class=fake.PatternGenerator)
    return result, out


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def test_writes_exactly_the_fixed_files(fake_run):
    result, out = fake_run
    assert result.exit_code == 0 and result.success and result.failure is None
    assert sorted(os.listdir(out)) == ["figures", "footprints.json", "report.json", "trajectory.csv"]
    assert sorted(os.listdir(out / "figures")) == sorted(FIGURE_NAMES)
    for name in FIGURE_NAMES:
        data = (out / "figures" / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000


def test_report_has_the_fields_of_the_format(fake_run, test_robot):
    result, out = fake_run
    rep = json.loads((out / "report.json").read_text())
    assert rep == json.loads(json.dumps(result.report))  # what was returned is what was written
    assert rep["scenario"] == "short walk" and rep["success"] is True and rep["failure"] is None
    assert rep["steps_completed"] == 2
    robot = rep["robot"]
    info = test_robot[1]
    for key in ("name", "urdf", "root_link", "joint_names", "locked_joints", "sole_frames",
                "sole_polygon", "collision_spheres", "collision_pairs"):
        assert robot[key] == info[key], key
    assert os.path.isabs(robot["urdf"]) and os.path.isfile(robot["urdf"])
    assert robot["safety_distance"] == 0.03
    assert set(rep["qp"]) >= {"variables", "equality_constraints", "inequality_constraints"}
    m = rep["metrics"]
    for key in ("min_distance", "max_joint_velocity_ratio", "max_zmp_error", "landing_modifications"):
        assert isinstance(m[key], (int, float)) and math.isfinite(m[key]), key
    assert set(m["cycle_time_us"]) >= {"median", "p99", "max"}
    assert m["cycle_time_us"]["median"] <= m["cycle_time_us"]["p99"] <= m["cycle_time_us"]["max"]
    assert sum(m["qp_status"].values()) == result.cycles - 1


def test_trajectory_rows_columns_and_precision(fake_run, test_robot):
    result, out = fake_run
    head, rows = read_csv(out / "trajectory.csv")
    names = test_robot[1]["joint_names"]
    missing = [c for c in spec_columns(names) if c not in head]
    assert not missing
    assert len(set(head)) == len(head)
    assert len(rows) == result.cycles and all(len(r) == len(head) for r in rows)
    ti = head.index("t")
    t = np.array([float(r[ti]) for r in rows])
    dt = 0.005
    np.testing.assert_allclose(t, np.arange(len(rows)) * dt, atol=1e-9)  # t is the row's time
    assert t[-1] == pytest.approx(parse_scenario(SHORT).end_time, abs=1e-9)
    assert {r[head.index("support")] for r in rows} <= {"left", "right", "double"}
    assert {r[head.index("qp_status")] for r in rows} == {"ok"}
    numeric = [i for i, c in enumerate(head) if c not in ("support", "qp_status", "phase",
                                                          "generator_support")]
    for r in rows[::17]:
        for i in numeric:
            assert repr(float(r[i])) == r[i] or r[i] in ("nan", "inf", "-inf") or r[i].lstrip("-").isdigit()


def test_first_row_is_the_initial_state(fake_run, test_robot):
    _, out = fake_run
    head, rows = read_csv(out / "trajectory.csv")
    config, info = test_robot
    gen = fake.PatternGenerator(config, fake.GeneratorSettings(), fake.Pose2(0, 0.095, 0),
                                fake.Pose2(0, -0.095, 0), 0.2, 0.2)
    first = gen.output()
    q0 = np.array([float(rows[0][head.index(f"q_{j}")]) for j in info["joint_names"]])
    np.testing.assert_array_equal(q0, first.q)
    assert float(rows[0][head.index("t")]) == 0.0


def test_footprints_and_events(fake_run):
    result, out = fake_run
    fps = json.loads((out / "footprints.json").read_text())
    assert [f["step"] for f in fps] == [0, 1] and [f["side"] for f in fps] == ["right", "left"]
    # step 0 followed the first event only (the later ones were frozen / too late)
    assert fps[0]["given"] == {"x": 0.13, "y": -0.10, "yaw_deg": 0.0}
    assert fps[1]["given"] == {"x": 0.24, "y": 0.095, "yaw_deg": 5.0}
    for f in fps:
        same = f["given"] == f["realized"]
        assert same == (f["modified_by"] == [])
        assert set(f["modified_by"]) <= {"overlap", "reach"}
    events = result.report["events"]
    assert [e["status"] for e in events] == ["applied", "frozen", "already_landed"]
    for e in events:
        assert e["applied_at"] >= e["time"] - 1e-9 and e["applied_at"] - e["time"] < 0.005 + 1e-9


def test_figures_can_be_redrawn_from_the_files(fake_run, tmp_path):
    _, out = fake_run
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    shutil.rmtree(copy / "figures")
    paths, errors = figures_from_run(str(copy))
    assert not errors and sorted(os.listdir(copy / "figures")) == sorted(FIGURE_NAMES)


class _Failing(fake.PatternGenerator):
    fail_at_step = 1


class _Raising(fake.PatternGenerator):
    def step(self):
        if self._k == 60:
            raise RuntimeError("solver exploded")
        return super().step()


@pytest.mark.parametrize("cls,words", [(_Failing, "stopped short"), (_Raising, "solver exploded")])
def test_a_walk_that_cannot_complete_still_writes_every_file(tmp_path, test_robot, cls, words):
    out = tmp_path / "out"
    result = run_scenario(parse_scenario(SHORT), str(out), progress=False, figures=True,
                          robot=test_robot, generator_class=cls)
    assert result.exit_code == 1 and not result.success
    assert words in result.failure
    assert sorted(os.listdir(out)) == ["figures", "footprints.json", "report.json", "trajectory.csv"]
    assert sorted(os.listdir(out / "figures")) == sorted(FIGURE_NAMES)
    rep = json.loads((out / "report.json").read_text())
    assert rep["success"] is False and words in rep["failure"] and rep["steps_completed"] < 2
    head, rows = read_csv(out / "trajectory.csv")
    t = [float(r[0]) for r in rows]
    assert all(b > a for a, b in zip(t, t[1:]))  # no repeated row at the failure
    assert rep["events"][-1]["status"] in ("not_reached", "already_landed", "frozen", "applied")


def test_refused_robot_writes_nothing(tmp_path):
    sc = parse_scenario(SHORT.replace("robot: hrp2like", "robot: no_such_robot"))
    out = tmp_path / "out"
    with pytest.raises(ScenarioError) as e:
        run_scenario(sc, str(out), progress=False)
    assert e.value.key_path == "robot" and str(e.value).startswith("robot: ")
    assert not out.exists()


@pytest.mark.skipif(not HAVE_GENERATOR, reason="compiled PatternGenerator not built")
@pytest.mark.skipif(not CHECK_RUN.is_file(), reason="shared/tools/check_run.py not found")
def test_real_generator_run_passes_the_independent_checker(tmp_path):
    scenario = tmp_path / "walk.yaml"
    scenario.write_text("""
name: two steps
robot: hrp2like
initial_double_support: 0.4
final_double_support: 0.4
footsteps:
  - {side: right, x: 0.15, y: -0.095}
  - {side: left, x: 0.15, y: 0.095}
""")
    out = tmp_path / "out"
    result = run_scenario(str(scenario), str(out), progress=False, figures=False)
    assert result.exit_code == 0, result.failure
    head, _ = read_csv(out / "trajectory.csv")
    assert not [c for c in spec_columns(result.report["robot"]["joint_names"]) if c not in head]
    proc = subprocess.run([sys.executable, str(CHECK_RUN), str(out), "--scenario", str(scenario)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
