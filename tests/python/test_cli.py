"""The legmotion command: help, exit status 0/1/2/3, refused input writes nothing and says one line."""
import json
import os
import subprocess
import sys

import pytest

import legmotion
from legmotion import cli

HAVE_GENERATOR = hasattr(legmotion, "PatternGenerator")

ONE_STEP = """\
name: one step
robot: hrp2like
initial_double_support: 0.3
final_double_support: 0.3
timing: {single_support: 0.5, double_support: 0.1}
footsteps:
  - {side: right, x: 0.1, y: -0.095}
  - {side: left, x: 0.1, y: 0.095}
"""


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "legmotion.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=300)


def test_help_explains_the_commands():
    top = run_cli("--help")
    assert top.returncode == 0
    assert "run" in top.stdout and "usage: legmotion" in top.stdout
    sub = run_cli("run", "--help")
    assert sub.returncode == 0
    for word in ("SCENARIO", "--out", "--no-figures", "--quiet", "trajectory.csv",
                 "footprints.json", "report.json", "exit status"):
        assert word in sub.stdout, word


def test_no_command_and_bad_usage_exit_2(capsys, tmp_path):
    assert cli.main([]) == 2
    with pytest.raises(SystemExit) as e:
        cli.main(["run", str(tmp_path / "x.yaml")])  # --out missing
    assert e.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("legmotion run: error:") and "--out" in err[-1]


REFUSED = [
    # (scenario text, key the message starts with)
    (ONE_STEP.replace("x: 0.1, y: -0.095", "x: 0.1, y: .nan"), "footsteps[0].y: "),
    (ONE_STEP + "speed: 3\n", "speed: "),
    (ONE_STEP.replace("side: left", "side: right"), "footsteps[1].side: "),
    (ONE_STEP + "events:\n  - {time: 99, step: 0, x: 0, y: 0}\n", "events[0].time: "),
    (ONE_STEP + "events:\n  - {time: 1, step: 7, x: 0, y: 0}\n", "events[0].step: "),
    (ONE_STEP.replace("robot: hrp2like", "robot: no_such_robot"), "robot: "),
    (ONE_STEP.replace("robot: hrp2like", "robot: broken_robot.yaml"), "robot: "),
    (ONE_STEP.replace("timing: {single_support: 0.5,", "timing: {single_support: 0.5"), "line "),
]


@pytest.mark.parametrize("text,key", REFUSED, ids=[k.strip(": ") + str(i) for i, (_, k) in enumerate(REFUSED)])
def test_refused_input_says_one_line_and_writes_nothing(tmp_path, capsys, text, key):
    (tmp_path / "broken_robot.yaml").write_text("name: broken\nurdf: nowhere.urdf\n")
    scenario = tmp_path / "walk.yaml"
    scenario.write_text(text)
    out = tmp_path / "out"
    assert cli.main(["run", str(scenario), "--out", str(out)]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(key), captured.err
    assert not out.exists()


def test_out_that_is_a_file_is_refused(tmp_path, capsys):
    scenario = tmp_path / "walk.yaml"
    scenario.write_text(ONE_STEP)
    target = tmp_path / "taken"
    target.write_text("not a directory")
    assert cli.main(["run", str(scenario), "--out", str(target)]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("--out: ")
    assert target.read_text() == "not a directory"


def test_missing_scenario_file_exits_2(tmp_path):
    proc = run_cli("run", tmp_path / "absent.yaml", "--out", tmp_path / "out")
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and "absent.yaml" in proc.stderr
    assert not (tmp_path / "out").exists()


def test_an_internal_error_exits_3_in_one_line(tmp_path, capsys, monkeypatch):
    import legmotion.run as run

    def broken(*a, **k):
        raise ZeroDivisionError("a defect of the project")

    monkeypatch.setattr(run, "execute_run", broken)
    scenario = tmp_path / "walk.yaml"
    scenario.write_text(ONE_STEP)
    out = tmp_path / "out"
    assert cli.main(["run", str(scenario), "--out", str(out)]) == 3
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "internal error" in lines[0] and "ZeroDivisionError" in lines[0]
    assert "Traceback" not in err and not out.exists()
    assert cli.main(["run", str(scenario), "--out", str(out), "--debug"]) == 3
    assert "Traceback" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["", " "])
def test_an_empty_out_is_refused(tmp_path, capsys, name):
    scenario = tmp_path / "walk.yaml"
    scenario.write_text(ONE_STEP)
    assert cli.main(["run", str(scenario), "--out", name]) == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("--out: ")


@pytest.mark.skipif(not HAVE_GENERATOR, reason="compiled PatternGenerator not built")
def test_a_completed_walk_exits_0(tmp_path):
    scenario = tmp_path / "walk.yaml"
    scenario.write_text(ONE_STEP)
    out = tmp_path / "out"
    proc = run_cli("run", scenario, "--out", out, "--no-figures")
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.startswith("success: ")
    rep = json.loads((out / "report.json").read_text())
    assert rep["success"] is True and rep["steps_completed"] == 2
    assert sorted(os.listdir(out)) == ["footprints.json", "report.json", "robot.urdf", "trajectory.csv"]


@pytest.mark.skipif(not HAVE_GENERATOR, reason="compiled PatternGenerator not built")
def test_crossed_step_with_straight_swing_exits_1(tmp_path):
    """Sec. V, Fig. 10: with straight swing paths the right foot tries to pass the wrong side of
    the left leg to land on its left, the collision constraints stop it and, without the landing
    modification that would move the landing where the foot can reach, the walk fails."""
    scenario = tmp_path / "crossed.yaml"
    scenario.write_text("""\
name: crossed step, straight swing
robot: hrp2like
initial_double_support: 0.4
final_double_support: 0.2
timing: {single_support: 0.8, double_support: 0.1}
footsteps:
  - {side: left,  x: 0.30, y: 0.03}
  - {side: right, x: 0.60, y: 0.07}
generator: {swing_planner: straight, landing_modification: false}
""")
    out = tmp_path / "out"
    proc = run_cli("run", scenario, "--out", out, "--no-figures", "--quiet")
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr.startswith("not a success: ")
    rep = json.loads((out / "report.json").read_text())
    assert rep["success"] is False and rep["failure"]
    assert sorted(os.listdir(out)) == ["footprints.json", "report.json", "robot.urdf", "trajectory.csv"]


def test_simulate_refuses_a_folder_without_a_run(tmp_path):
    proc = run_cli("simulate", tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.strip().startswith("RUN_DIR:") and len(proc.stderr.strip().splitlines()) == 1


def test_simulate_help_explains_itself():
    proc = run_cli("simulate", "--help")
    assert proc.returncode == 0 and "MuJoCo" in proc.stdout and "RUN_DIR" in proc.stdout
