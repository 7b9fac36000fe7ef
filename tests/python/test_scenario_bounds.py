"""Bad input, as an adversarial user writes it (issue 11, items 1-4): every error of reading and
set-up is exit status 2 with one line that starts with the key the user wrote; the documented
bounds of docs/scenario-format.md are refused up front; an internal error is exit status 3 with
one line (a traceback only with --debug). The files under bad_inputs/ are regression cases (the
fuzzers' findings among them): each is refused with the key named in its first comment line."""
import math
import re
from pathlib import Path

import pytest

from legmotion import cli
from legmotion.scenario import (CONTROL_PERIOD_RANGE, MAX_COORDINATE, MAX_FOOTSTEPS, MAX_WALK,
                                ScenarioError, load_scenario, parse_scenario)
from legmotion.yaml_io import MAX_MESSAGE_CHARS

HERE = Path(__file__).resolve().parent
BAD_INPUTS = sorted((HERE / "bad_inputs").glob("*.yaml"))

BASE = """\
robot: hrp2like
footsteps:
  - {side: right, x: 0.1, y: -0.095}
  - {side: left, x: 0.2, y: 0.095}
"""


def refuse(text):
    with pytest.raises(ScenarioError) as e:
        parse_scenario(text)
    msg = str(e.value)
    assert "\n" not in msg and len(msg) <= MAX_MESSAGE_CHARS + 30, msg
    return e.value


def cli_refuses(tmp_path, capsys, text_or_path, key):
    path = text_or_path
    if not isinstance(text_or_path, Path):
        path = tmp_path / "bad.yaml"
        path.write_text(text_or_path)
    out = tmp_path / "out"
    code = cli.main(["run", str(path), "--out", str(out), "--quiet", "--no-figures"])
    err = capsys.readouterr().err
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and len(lines[0]) <= MAX_MESSAGE_CHARS + 60, err
    assert lines[0].startswith(key), (key, lines[0])
    assert not out.exists()
    return lines[0]


# ---------------------------------------------------------------------------------------------
# The documented bounds: the edge is accepted, just beyond it is refused naming the key.

EDGES = [
    # (key path, accepted, refused, text template with {v})
    ("footsteps[0].x", MAX_COORDINATE, MAX_COORDINATE * 1.0001,
     "footsteps:\n  - {{side: right, x: {v}, y: -0.095}}\n"),
    ("footsteps[0].y", -MAX_COORDINATE, -MAX_COORDINATE * 1.0001,
     "footsteps:\n  - {{side: right, x: 0.1, y: {v}}}\n"),
    ("footsteps[0].yaw_deg", -360, -360.5,
     "footsteps:\n  - {{side: right, x: 0.1, y: -0.1, yaw_deg: {v}}}\n"),
    ("start.left.x", 1e4, 1e5,
     "start: {{left: {{x: {v}, y: 0.1}}, right: {{x: 0, y: -0.1}}}}\n"
     "footsteps:\n  - {{side: right, x: 0.1, y: -0.1}}\n"),
    ("timing.single_support", 0.2, 0.19, "timing: {{single_support: {v}}}\n"),
    ("timing.single_support", 60, 60.01, "timing: {{single_support: {v}}}\n"),
    ("timing.double_support", 60, 61, "timing: {{double_support: {v}}}\n"),
    ("timing.step_height", 0.3, 0.31, "timing: {{step_height: {v}}}\n"),
    ("timing.step_height", 0, -0.01, "timing: {{step_height: {v}}}\n"),
    ("initial_double_support", 60, 60.5, "initial_double_support: {v}\n"),
    ("final_double_support", 60, 1e308, "final_double_support: {v}\n"),
    ("control_period", CONTROL_PERIOD_RANGE[0], 1e-6, "control_period: {v}\n"),
    ("control_period", CONTROL_PERIOD_RANGE[1], 0.051, "control_period: {v}\n"),
    ("generator.safety_distance", 0.1, 0.6, "generator: {{safety_distance: {v}}}\n"),
    ("generator.foot_margin", 0.5, 1e308, "generator: {{foot_margin: {v}}}\n"),
    ("generator.damping", 100, 101, "generator: {{damping: {v}, interaction_distance: 2}}\n"),
]


@pytest.mark.parametrize("key, ok, bad, template", EDGES)
def test_documented_bounds(key, ok, bad, template):
    text = template.format(v=ok)
    doc = text if "footsteps" in text else text + BASE
    if "footsteps" in text:
        doc = "robot: hrp2like\n" + text
    parse_scenario(doc)
    bad_text = template.format(v=bad)
    bad_doc = ("robot: hrp2like\n" + bad_text) if "footsteps" in bad_text else bad_text + BASE
    e = refuse(bad_doc)
    assert e.key_path == key, str(e)


def test_durations_below_a_control_period_are_refused():
    e = refuse("control_period: 0.01\ntiming: {double_support: 0.005}\n" + BASE)
    assert e.key_path == "timing.double_support" and "control period" in e.reason


def test_a_walk_longer_than_an_hour_is_refused():
    steps = "".join(f"  - {{side: {'right' if i % 2 == 0 else 'left'}, x: 0, "
                    f"y: {-0.095 if i % 2 == 0 else 0.095}, single_support: 60, double_support: 60}}\n"
                    for i in range(31))
    e = refuse("robot: hrp2like\nfootsteps:\n" + steps)
    assert e.key_path == "footsteps" and f"{MAX_WALK:g}" in e.reason


def test_more_footsteps_than_the_documented_maximum_are_refused():
    steps = "".join(f"  - {{side: {'right' if i % 2 == 0 else 'left'}, x: 0, y: 0, "
                    f"single_support: 0.2, double_support: 0.005}}\n" for i in range(MAX_FOOTSTEPS + 1))
    e = refuse("robot: hrp2like\ninitial_double_support: 0.005\nfootsteps:\n" + steps)
    assert e.key_path == "footsteps" and str(MAX_FOOTSTEPS) in e.reason


@pytest.mark.parametrize("gen, key", [
    ("generator: {damping: 4.0}\n", "generator.damping"),
    ("generator: {interaction_distance: 0.08}\n", "generator.interaction_distance"),
    ("generator: {safety_distance: 0.13}\n", "generator.safety_distance"),
])
def test_a_control_period_conflict_names_the_key_written(gen, key):
    # control_period * damping must not exceed d_i - d_s: the key the user changed is named.
    e = refuse("control_period: 0.05\n" + gen + BASE)
    assert e.key_path == key and "control_period * damping" in e.reason, str(e)


def test_a_control_period_conflict_without_generator_keys_names_control_period(monkeypatch):
    import legmotion.scenario as sc

    # Only control_period written (the range widened here to reach the conflict with the
    # defaults): named control_period, not generator.damping, a key the user never wrote.
    monkeypatch.setattr(sc, "CONTROL_PERIOD_RANGE", (0.001, 0.2))
    e = refuse("control_period: 0.12\ntiming: {double_support: 0.2}\n" + BASE)
    assert e.key_path == "control_period" and "damping" in e.reason


def test_huge_numbers_name_their_field():
    e = refuse(BASE.replace("x: 0.1", "x: " + "9" * 400))
    assert e.key_path == "footsteps[0].x" and "400 digits" in e.reason
    e = refuse("timing: {single_support: 1e308}\n" + BASE)
    assert e.key_path == "timing.single_support"
    e = refuse(BASE.replace("x: 0.1", "x: 1e155"))
    assert e.key_path == "footsteps[0].x" and len(str(e)) < 120


def test_yaml_12_numbers_are_accepted():
    sc = parse_scenario("timing: {step_height: 55e-3}\ncontrol_period: 5e-3\n" + BASE)
    assert sc.timing.step_height == 0.055 and sc.control_period == 0.005


def test_long_keys_and_values_are_cut():
    e = refuse(BASE + "x" * 5000 + ": 1\n")
    assert len(str(e)) <= MAX_MESSAGE_CHARS
    e = refuse(f"name: {'n' * 5000}\n" + BASE)
    assert e.key_path == "name"


# ---------------------------------------------------------------------------------------------
# Through the command line: exit 2, one line, the key first, nothing written.

ISSUE_CASES = [
    (BASE.replace("x: 0.1", "x: " + "1" * 400), "footsteps[0].x"),
    ("timing: {single_support: 1e308}\n" + BASE, "timing.single_support"),
    ("timing: {single_support: 1e6}\n" + BASE, "timing.single_support"),
    ("control_period: 1e-6\n" + BASE, "control_period"),
    ("name: " + "[" * 100_000 + "]" * 100_000 + "\n" + BASE, "line 1"),
    (BASE.replace("x: 0.1", "x: 1e308"), "footsteps[0].x"),
]


@pytest.mark.parametrize("text, key", ISSUE_CASES, ids=lambda v: v if len(v) < 30 else None)
def test_the_issues_bad_inputs_exit_2(tmp_path, capsys, text, key):
    cli_refuses(tmp_path, capsys, text, key)


def test_dev_zero_exits_2(tmp_path, capsys):
    cli_refuses(tmp_path, capsys, Path("/dev/zero"), "/dev/zero: the file is larger than 1 MB")


@pytest.mark.parametrize("path", BAD_INPUTS, ids=lambda p: p.stem)
def test_regression_files_are_refused(tmp_path, capsys, path):
    first = path.read_text(encoding="utf-8", errors="replace").splitlines()[0]
    m = re.match(r"#\s*refused:\s*(\S+)", first)
    assert m, f"{path.name}: first line must be '# refused: <key>'"
    cli_refuses(tmp_path, capsys, path, m.group(1))


def test_a_bad_robot_config_names_its_field(tmp_path, capsys):
    src = HERE.parents[1] / "models" / "hrp2like"
    (tmp_path / "hrp2like.urdf").write_text((src / "hrp2like.urdf").read_text())
    cfg = (src / "config.yaml").read_text()
    cfg = re.sub(r"radius: [0-9.]+", "radius: 55e-3", cfg, count=1)  # YAML 1.2 float: accepted
    cfg = re.sub(r"radius: 0\.[0-9]+", "radius: " + "9" * 400, cfg, count=1)
    (tmp_path / "robot.yaml").write_text(cfg)
    line = cli_refuses(tmp_path, capsys, "robot: robot.yaml\n" + BASE.split("\n", 1)[1], "robot")
    assert "collision_spheres[1].radius" in line and "400 digits" in line


# ---------------------------------------------------------------------------------------------
# Exit status 3: an unexpected error is one line; --debug adds the traceback.

def test_an_internal_error_exits_3_with_one_line(tmp_path, capsys, monkeypatch):
    def broken(args):
        raise RuntimeError("something inside broke\nacross lines " + "x" * 500)

    monkeypatch.setitem(cli._COMMANDS, "run", broken)
    (tmp_path / "s.yaml").write_text(BASE)
    code = cli.main(["run", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 3
    assert len(err.strip().splitlines()) == 1 and len(err.strip()) <= 400, err
    assert "internal error: RuntimeError: something inside broke across lines" in err
    assert "--debug" in err and "Traceback" not in err

    for argv in (["--debug", "run", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "o")],
                 ["run", str(tmp_path / "s.yaml"), "--out", str(tmp_path / "o"), "--debug"]):
        assert cli.main(argv) == 3
        err = capsys.readouterr().err
        assert "Traceback" in err and "internal error" in err.strip().splitlines()[-1]


def test_recursion_and_memory_errors_are_internal_errors(tmp_path, capsys, monkeypatch):
    for exc in (RecursionError("deep"), MemoryError()):
        def broken(args, exc=exc):
            raise exc

        monkeypatch.setitem(cli._COMMANDS, "run", broken)
        assert cli.main(["run", "x.yaml", "--out", str(tmp_path / "o")]) == 3
        assert "internal error" in capsys.readouterr().err


def test_every_number_of_an_accepted_scenario_is_finite():
    sc = parse_scenario("timing: {single_support: 60, double_support: 60}\n" + BASE
                        .replace("x: 0.1", "x: 10000").replace("y: 0.095", "y: -10000"))
    values = [sc.control_period, sc.initial_double_support, sc.final_double_support, sc.end_time]
    for s in sc.footsteps:
        values += [s.x, s.y, s.yaw_deg, s.single_support, s.double_support, s.step_height]
    assert all(math.isfinite(v) for v in values)


# ---------------------------------------------------------------------------------------------
# Robot configs that cannot work, or whose numbers are out of bounds: exit 2, one line, the
# robot config's own key named (after `robot: <file>:`).

HRP2 = (HERE.parents[1] / "models" / "hrp2like" / "config.yaml").read_text()
SOLE = "sole_polygon: [[0.14, 0.069], [-0.077, 0.069], [-0.077, -0.069], [0.14, -0.069]]"
RIGHT_LEG = "[RLEG_HIP_Y, RLEG_HIP_R, RLEG_HIP_P, RLEG_KNEE, RLEG_ANKLE_P, RLEG_ANKLE_R]"


def _swap_legs(c):
    return (c.replace("  right: {joints: [RLEG", "  TMP: {joints: [RLEG").replace("  left:  {joints: [LLEG", "  right: {joints: [LLEG")
            .replace("  TMP: {joints: [RLEG", "  left: {joints: [RLEG"))


ROBOT_CASES = [
    # (id, edit of config.yaml, key named)
    ("swapped legs", _swap_legs, "legs"),
    ("leg joint locked", lambda c: c.replace("locked_joints: {}", "locked_joints: {RLEG_KNEE: 0.5}"),
     "locked_joints.RLEG_KNEE"),
    ("non-convex sole", lambda c: c.replace(SOLE, "sole_polygon: [[0.14, 0.069], [0.0, 0.0], [-0.077, 0.069], "
                                               "[-0.077, -0.069], [0.14, -0.069]]"), "sole_polygon[1]"),
    ("clockwise sole", lambda c: c.replace(SOLE, "sole_polygon: [[0.14, -0.069], [-0.077, -0.069], "
                                              "[-0.077, 0.069], [0.14, 0.069]]"), "sole_polygon"),
    ("sole of 2 nm", lambda c: c.replace(SOLE, "sole_polygon: [[1e-9, 1e-9], [-1e-9, 1e-9], [-1e-9, -1e-9], "
                                            "[1e-9, -1e-9]]"), "sole_polygon"),
    ("sole of 20 m", lambda c: c.replace(SOLE, "sole_polygon: [[10, 10], [-10, 10], [-10, -10], [10, -10]]"),
     "sole_polygon[0][0]"),
    ("sole vertex 1e308", lambda c: c.replace("[0.14, 0.069], [-0.077", "[1e308, 0.069], [-0.077", 1),
     "sole_polygon[0][0]"),
    ("pair within one leg", lambda c: c.replace("collision_pairs: left_vs_right",
                                                "collision_pairs: [[r_shank_0, r_foot_toe]]"), "collision_pairs[0]"),
    ("no pairs", lambda c: c.replace("collision_pairs: left_vs_right", "collision_pairs: []"), "collision_pairs"),
    ("no spheres", lambda c: re.sub(r"collision_spheres:.*?\ncollision_pairs", "collision_spheres: []\ncollision_pairs",
                                    c, flags=re.S), "collision_spheres"),
    ("radius 1e308", lambda c: c.replace("radius: 0.055}", "radius: 1e308}", 1), "collision_spheres[0].radius"),
    ("centre 1e308", lambda c: c.replace("center: [0.0, 0.0, -0.05]", "center: [1e308, 0.0, -0.05]", 1),
     "collision_spheres[0].center[0]"),
    ("joint limit 1e308", lambda c: c + "joint_limits: {RLEG_KNEE: {upper: 1e308}}\n", "joint_limits.RLEG_KNEE.upper"),
    ("joint speed 1e308", lambda c: c + "joint_limits: {RLEG_KNEE: {velocity: 1e308}}\n",
     "joint_limits.RLEG_KNEE.velocity"),
    ("half-sitting 400 digits", lambda c: c.replace("RLEG_KNEE: 50,", "RLEG_KNEE: " + "5" * 400 + ",", 1),
     "half_sitting_deg.RLEG_KNEE"),
    ("YAML 1.1 boolean as a number", lambda c: c.replace("RLEG_KNEE: 50,", "RLEG_KNEE: yes,", 1),
     "half_sitting_deg.RLEG_KNEE"),
    ("joint not in the URDF", lambda c: c.replace("RLEG_KNEE, RLEG_ANKLE_P", "RLEG_KNEEX, RLEG_ANKLE_P", 1),
     "legs.right.joints[3]"),
    ("URDF is /dev/zero", lambda c: c.replace("urdf: hrp2like.urdf ", "urdf: /dev/zero "), "urdf"),
    ("alias bomb", lambda c: "a: &a [x,x,x,x,x,x,x,x,x,x]\n" + "".join(
        f"{k}: &{k} [{', '.join(['*' + p] * 10)}]\n" for p, k in zip("abcd", "bcde")) + c, "line 3"),
    ("10^5 nested brackets", lambda c: "name: " + "[" * 100_000 + "]" * 100_000 + "\n" + c, "line 1"),
    ("duplicate key", lambda c: c + "name: again\n", "name"),
]


@pytest.mark.parametrize("edit, key", [c[1:] for c in ROBOT_CASES], ids=[c[0] for c in ROBOT_CASES])
def test_a_robot_config_that_cannot_work_is_refused(tmp_path, capsys, edit, key):
    src = HERE.parents[1] / "models" / "hrp2like"
    (tmp_path / "hrp2like.urdf").write_text((src / "hrp2like.urdf").read_text())
    cfg = edit(HRP2)
    assert cfg != HRP2
    (tmp_path / "robot.yaml").write_text(cfg)
    line = cli_refuses(tmp_path, capsys, "robot: robot.yaml\n" + BASE.split("\n", 1)[1], "robot")
    assert f"robot.yaml: {key}: " in line, line


def test_a_robot_config_in_yaml_12_is_accepted(tmp_path):
    from legmotion.robot_config import load_robot_config

    src = HERE.parents[1] / "models" / "hrp2like"
    (tmp_path / "hrp2like.urdf").write_text((src / "hrp2like.urdf").read_text())
    (tmp_path / "robot.yaml").write_text(HRP2.replace("radius: 0.055}", "radius: 55e-3}", 1))
    cfg, _ = load_robot_config(tmp_path / "robot.yaml")
    assert cfg.collision_spheres[0].radius == 0.055


# ---------------------------------------------------------------------------------------------
# The other places a user names a file: --out, the robot, a sweep file.

def test_an_out_folder_that_cannot_be_created_exits_2(tmp_path, capsys):
    (tmp_path / "s.yaml").write_text(BASE)
    # /proc passes the permission check (root) but no folder can be made in it
    code = cli.main(["run", str(tmp_path / "s.yaml"), "--out", "/proc/legmotion-run", "--quiet", "--no-figures"])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1, err
    assert err.startswith("--out: /proc/legmotion-run cannot be created"), err


@pytest.mark.parametrize("robot, what", [("/dev/zero", "is not a regular file"),
                                         ("/nonexistent/robot.yaml", "does not exist")])
def test_a_robot_file_that_is_no_file_is_named(tmp_path, capsys, robot, what):
    line = cli_refuses(tmp_path, capsys, f"robot: {robot}\n" + BASE.split("\n", 1)[1], "robot")
    assert what in line, line


@pytest.mark.parametrize("text, words", [
    ("name: " + "[" * 100_000 + "]" * 100_000 + "\n", "nesting depth"),
    ("a: &a [x,x,x,x,x,x,x,x,x,x]\n" + "".join(f"{k}: &{k} [{', '.join(['*' + p] * 10)}]\n"
                                               for p, k in zip("abcd", "bcde")), "alias bomb"),
    ("name: a\nname: b\n", "name: duplicate key (line 2)"),
])
def test_a_sweep_file_is_read_by_the_same_loader(tmp_path, capsys, text, words):
    (tmp_path / "sweep.yaml").write_text(text)
    code = cli.main(["sweep", str(tmp_path / "sweep.yaml"), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1, err
    assert words in err and len(err) <= MAX_MESSAGE_CHARS + 60, err
