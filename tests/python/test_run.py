"""A run folder end to end: the fixed files and names of shared/spec/output-format.md, written
whole or not at all, with the verdict computed in-process and agreeing with the independent
checker shared/tools/check_run.py."""
import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import legmotion as lm
from legmotion.figures import FIGURE_NAMES, figures_from_run
from legmotion.recorder import RunRecorder
from legmotion.robot_config import load_robot_config
from legmotion.run import run_scenario
from legmotion.run_folder import RunFolderError, read_run
from legmotion.scenario import ScenarioError, parse_scenario

REPO = Path(__file__).resolve().parents[2]
CHECK_RUN = (REPO / ".." / "shared" / "tools" / "check_run.py").resolve()

SHORT = """
name: short walk
robot: hrp2like
initial_double_support: 0.4
final_double_support: 0.5
timing: {single_support: 0.7, double_support: 0.1, step_height: 0.05}
footsteps:
  - {side: right, x: 0.12, y: -0.095}
  - {side: left, x: 0.24, y: 0.095, yaw_deg: 5}
events:
  - {time: 0.45, step: 0, x: 0.13, y: -0.10}       # early in step 0's swing: applied
  - {time: 1.05, step: 0, x: 0.14, y: -0.10}       # last 20 % of the swing: frozen
  - {time: 1.30, step: 0, x: 0.15, y: -0.10}       # step 0 has landed
"""


def spec_columns(joint_names):
    """The columns output-format.md requires (written out here, independently of the recorder)."""
    cols = ["t", "support"] + [f"q_{j}" for j in joint_names]
    for p in ("waist", "lsole", "rsole"):
        cols += [f"{p}_{s}" for s in ("x", "y", "z", "qx", "qy", "qz", "qw")]
    return cols + ["cog_x", "cog_y", "cog_z", "zmp_ref_x", "zmp_ref_y", "zmp_plan_x", "zmp_plan_y",
                   "zmp_x", "zmp_y", "min_distance", "qp_status"]


def check_run(out, *extra):
    proc = subprocess.run([sys.executable, str(CHECK_RUN), str(out), *map(str, extra)],
                          capture_output=True, text=True, timeout=600)
    figures = json.loads(proc.stdout.splitlines()[0])
    return proc.returncode, figures, proc.stdout


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("run")
    (folder / "short.yaml").write_text(SHORT)
    out = folder / "out"
    from legmotion import figures

    real = figures.write_figures

    def spy(folder, cols, report, *args, **kwargs):  # what the figures were given to read
        _DRAWN.append((os.path.isfile(report["robot"]["urdf"]), figures._sphere_groups(report)))
        return real(folder, cols, report, *args, **kwargs)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(figures, "write_figures", spy)
        result = run_scenario(str(folder / "short.yaml"), str(out), progress=False)
    return result, out, folder / "short.yaml"


_DRAWN = []  # short_run's figures: (robot.urdf found, sphere groups by role)


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def test_writes_exactly_the_fixed_files(short_run):
    result, out, _ = short_run
    assert result.exit_code == 0 and result.success and result.failure is None, result.failure
    assert sorted(os.listdir(out)) == ["figures", "footprints.json", "report.json", "robot.urdf", "trajectory.csv"]
    assert sorted(os.listdir(out / "figures")) == sorted(FIGURE_NAMES)
    for name in FIGURE_NAMES:
        data = (out / "figures" / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000
    # nothing of the temporary folder is left beside it
    assert sorted(p.name for p in out.parent.iterdir() if p.name.startswith(".")) == []


def test_report_has_the_fields_and_the_checks(short_run):
    result, out, _ = short_run
    rep = json.loads((out / "report.json").read_text())
    assert rep == json.loads(json.dumps(result.report))  # what was returned is what was written
    assert rep["scenario"] == "short walk" and rep["success"] is True and rep["failure"] is None
    assert rep["steps_completed"] == 2
    robot = rep["robot"]
    for key in ("name", "urdf", "root_link", "joint_names", "locked_joints", "sole_frames",
                "sole_polygon", "collision_spheres", "collision_pairs", "safety_distance"):
        assert key in robot, key
    assert robot["urdf"] == str(out / "robot.urdf") and os.path.isfile(robot["urdf"])
    checks = rep["checks"]
    assert len(checks) >= 8
    for name, c in checks.items():
        assert set(c) >= {"value", "limit", "passed"}, name
        assert isinstance(c["passed"], bool)
    assert all(c["passed"] for c in checks.values())
    m = rep["metrics"]
    for key in ("min_distance", "max_joint_velocity_ratio", "max_zmp_error", "landing_modifications"):
        assert isinstance(m[key], (int, float)) and math.isfinite(m[key]), key
    assert m["cycle_time_us"]["median"] <= m["cycle_time_us"]["p99"] <= m["cycle_time_us"]["max"]
    assert sum(m["qp_status"].values()) == result.cycles - 1


def test_trajectory_rows_columns_and_precision(short_run):
    result, out, path = short_run
    head, rows = read_csv(out / "trajectory.csv")
    names = result.report["robot"]["joint_names"]
    assert not [c for c in spec_columns(names) if c not in head]
    assert len(set(head)) == len(head)
    assert len(rows) == result.cycles and all(len(r) == len(head) for r in rows)
    t = np.array([float(r[head.index("t")]) for r in rows])
    np.testing.assert_allclose(t, np.arange(len(rows)) * 0.005, atol=1e-9)  # t is the row's time
    assert t[-1] == pytest.approx(parse_scenario(SHORT).end_time, abs=1e-9)
    assert {r[head.index("support")] for r in rows} == {"left", "right", "double"}
    text = ("support", "qp_status", "phase", "generator_support")
    numeric = [i for i, c in enumerate(head) if c not in text]
    for r in rows:
        for i in numeric:
            assert math.isfinite(float(r[i])), head[i]
    for r in rows[::17]:
        for i in numeric:
            assert repr(float(r[i])) == r[i] or r[i].lstrip("-").isdigit()


def test_first_row_is_the_initial_state(short_run):
    _, out, _ = short_run
    head, rows = read_csv(out / "trajectory.csv")
    config, info = load_robot_config("hrp2like")
    gen = lm.PatternGenerator(config, lm.GeneratorSettings(), lm.Pose2(0, 0.095, 0),
                              lm.Pose2(0, -0.095, 0), 0.4, 0.5)
    q0 = np.array([float(rows[0][head.index(f"q_{j}")]) for j in info["joint_names"]])
    np.testing.assert_array_equal(q0, gen.output().q)
    assert float(rows[0][head.index("t")]) == 0.0


def test_footprints_and_events(short_run):
    result, out, _ = short_run
    fps = json.loads((out / "footprints.json").read_text())
    assert [f["step"] for f in fps] == [0, 1] and [f["side"] for f in fps] == ["right", "left"]
    assert fps[0]["given"] == {"x": 0.13, "y": -0.10, "yaw_deg": 0.0}  # the first event only
    assert fps[1]["given"] == {"x": 0.24, "y": 0.095, "yaw_deg": 5.0}
    for f in fps:
        assert (f["given"] == f["realized"]) == (f["modified_by"] == [])
    events = result.report["events"]
    assert [e["status"] for e in events] == ["applied", "frozen", "already_landed"]
    for e in events:
        assert e["applied_at"] >= e["time"] - 1e-9 and e["applied_at"] - e["time"] < 0.005 + 1e-9


def test_the_verdict_agrees_with_the_independent_checker(short_run):
    result, out, path = short_run
    code, figures, text = check_run(out, "--scenario", path)
    assert code == 0, text
    checks = result.report["checks"]
    # the in-process values are the checker's (same formulas, same model)
    assert checks["min_distance"]["value"] == pytest.approx(figures["min_distance"], abs=1e-6)
    assert checks["multibody_zmp_vs_ref_p995"]["value"] == pytest.approx(
        figures["multibody_zmp_vs_ref_p995"], abs=1e-3)


def test_figures_can_be_redrawn_from_the_files(short_run, tmp_path):
    _, out, _ = short_run
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(out, copy)
    shutil.rmtree(copy / "figures")
    paths, errors = figures_from_run(str(copy))
    assert not errors and sorted(os.listdir(copy / "figures")) == sorted(FIGURE_NAMES)
    run = read_run(str(copy))
    assert run.rows == len(read_csv(out / "trajectory.csv")[1]) and run.pose("waist").shape[1] == 7


def test_the_figures_read_the_robot_of_the_run_being_written(short_run):
    """The figures group the spheres by joint role from the run's robot.urdf, drawn before the
    folder is moved to --out: they read the copy being written (they used to read --out's, absent
    or left by an earlier run: no groups, and urdfdom's error on stderr of a successful run)."""
    result, out, _ = short_run
    [(urdf_found, (knee_pairs, foot_pairs))] = _DRAWN
    assert urdf_found and knee_pairs and foot_pairs
    assert result.report["robot"]["urdf"] == str(out / "robot.urdf")


def test_a_walk_that_cannot_complete_still_writes_every_file(tmp_path):
    # a crossing step swung along a straight line (the conventional generator) is blocked by
    # the collision dampers and stops short of its landing (the paper's late landing correction:
    # with landing prediction, issue 13, the landing is moved where the straight swing reaches)
    text = SHORT.replace("events:", "generator: {swing_planner: straight, landing_prediction: false}\nevents:")
    text = text.replace("x: 0.24, y: 0.095, yaw_deg: 5", "x: 0.30, y: -0.15")
    out = tmp_path / "out"
    result = run_scenario(parse_scenario(text), str(out), progress=False, figures=True)
    assert result.exit_code == 1 and not result.success and result.failure
    assert sorted(os.listdir(out)) == ["figures", "footprints.json", "report.json", "robot.urdf", "trajectory.csv"]
    rep = json.loads((out / "report.json").read_text())
    assert rep["success"] is False and rep["failure"] == result.failure
    head, rows = read_csv(out / "trajectory.csv")
    t = [float(r[0]) for r in rows]
    assert all(b > a for a, b in zip(t, t[1:]))  # no repeated row at the failure
    code, _, _ = check_run(out)
    assert code == 1  # the checker agrees: not a success


def test_refused_robot_writes_nothing(tmp_path):
    sc = parse_scenario(SHORT.replace("robot: hrp2like", "robot: no_such_robot"))
    out = tmp_path / "out"
    with pytest.raises(ScenarioError) as e:
        run_scenario(sc, str(out), progress=False)
    assert e.value.key_path == "robot" and str(e.value).startswith("robot: ")
    assert not out.exists()


def test_an_earlier_run_is_replaced_whole(tmp_path):
    sc = parse_scenario(SHORT.split("events:")[0])
    out = tmp_path / "out"
    run_scenario(sc, str(out), progress=False, figures=True)
    assert (out / "figures").is_dir()
    (out / "stale.txt").write_text("from an earlier run")
    result = run_scenario(sc, str(out), progress=False, figures=False)
    assert result.success
    assert sorted(os.listdir(out)) == ["footprints.json", "report.json", "robot.urdf", "trajectory.csv"]


@pytest.mark.parametrize("name", ["", "   "])
def test_an_empty_out_name_is_refused(name):
    with pytest.raises(RunFolderError):
        run_scenario(parse_scenario(SHORT), name, progress=False)


def test_a_folder_that_holds_something_else_is_never_replaced(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep me")
    with pytest.raises(RunFolderError):
        run_scenario(parse_scenario(SHORT), str(out), progress=False)
    assert os.listdir(out) == ["notes.txt"]


def _generator(info_config, n_steps=2):
    config, _ = info_config
    gen = lm.PatternGenerator(config, lm.GeneratorSettings(), lm.Pose2(0, 0.095, 0),
                              lm.Pose2(0, -0.095, 0), 0.4, 0.5)
    for i in range(n_steps):
        fs = lm.Footstep()
        fs.side = lm.Side.Right if i % 2 == 0 else lm.Side.Left
        fs.pose = lm.Pose2(0.1 * (i + 1), -0.095 if i % 2 == 0 else 0.095, 0.0)
        gen.add_footstep(fs)
    return gen


def test_a_users_loop_records_the_same_files_and_verdict(tmp_path):
    robot = load_robot_config("hrp2like")
    gen = _generator(robot, 3)
    out = tmp_path / "mine"
    with RunRecorder(gen, str(out), robot[1], name="my loop") as rec:
        while not gen.finished():
            if abs(gen.time() - 0.5) < 1e-9:
                gen.change_footstep(1, lm.Pose2(0.22, 0.11, 0.0))  # a change at any cycle
            rec.record(gen.step())
        result = rec.finish()
    assert result.success, result.failure
    code, figures, text = check_run(out)
    assert code == 0, text
    assert result.report["checks"]["support_slide"]["value"] == pytest.approx(figures["support_slide"], abs=1e-6)


def test_an_interrupted_recording_leaves_nothing_and_keeps_the_earlier_run(tmp_path):
    robot = load_robot_config("hrp2like")
    out = tmp_path / "run"
    gen = _generator(robot)
    with RunRecorder(gen, str(out), robot[1], figures=False) as rec:
        while not gen.finished():
            rec.record(gen.step())
        rec.finish()
    before = (out / "trajectory.csv").read_bytes()
    gen = _generator(robot)
    with pytest.raises(KeyboardInterrupt):
        with RunRecorder(gen, str(out), robot[1], figures=False) as rec:
            for _ in range(50):
                rec.record(gen.step())
            raise KeyboardInterrupt
    assert (out / "trajectory.csv").read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
