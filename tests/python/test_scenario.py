"""Scenario files (shared/spec/scenario-format.md): every key of the page is accepted, everything
else is refused with one line that starts with the offending key's path."""
import copy
import math
from pathlib import Path

import pytest
import yaml

from legmotion.scenario import (GeneratorOptions, Scenario, ScenarioError, load_scenario,
                                parse_scenario)

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((REPO / "scenarios").glob("*.yaml"))

# The example of the format page, verbatim: every key it documents.
PAGE_EXAMPLE = """\
name: cross-legged walking          # free text
robot: hrp2like                     # a bundled robot name, or a path to a robot config file
control_period: 0.005               # [s], default 0.005
timing:                             # defaults for every step, each may be overridden per step
  single_support: 0.7               # [s]
  double_support: 0.1               # [s]
  step_height: 0.07                 # [m]
initial_double_support: 1.0         # [s] standing before the first step, default 1.0
final_double_support: 1.0           # [s] standing after the last step, default 1.0
start:                              # optional; default: the robot's nominal stance at the origin
  left:  {x: 0.0, y: 0.095, yaw_deg: 0}
  right: {x: 0.0, y: -0.095, yaw_deg: 0}
footsteps:                          # where each swing foot should land, in order
  - {side: right, x: 0.10, y: -0.02, yaw_deg: 0}
  - {side: left,  x: 0.20, y: 0.02,  yaw_deg: 0, single_support: 0.8}
events:                             # optional reactive changes, applied at the first cycle whose time >= time
  - {time: 1.35, step: 1, x: 0.22, y: 0.05, yaw_deg: 10}   # step: 0-based index into footsteps
generator:                          # optional; every key has the default shown
  collision_avoidance: true         # velocity dampers between collision spheres
  joint_limits: true                # velocity dampers on joint angles and velocities
  swing_planner: minkowski          # minkowski (the paper's) or straight (the conventional generator)
  landing_modification: true        # overlap removal and reachability feedback
  soft_waist_height: false          # relax the waist height with weight 1.0 (wide-step turning)
  safety_distance: 0.03             # d_s [m]
  interaction_distance: 0.2         # d_i [m]
  damping: 1.5                      # xi [m/s]
  foot_margin: 0.03                 # [m] kept between soles
"""


def base_doc():
    return yaml.safe_load(PAGE_EXAMPLE)


def refuse(doc_or_text, **kw):
    text = doc_or_text if isinstance(doc_or_text, str) else yaml.safe_dump(doc_or_text, sort_keys=False)
    with pytest.raises(ScenarioError) as e:
        parse_scenario(text, **kw)
    msg = str(e.value)
    assert "\n" not in msg, msg
    return e.value


def test_page_example_loads_with_every_value(tmp_path):
    f = tmp_path / "page.yaml"
    f.write_text(PAGE_EXAMPLE)
    sc = load_scenario(f)
    assert isinstance(sc, Scenario)
    assert sc.name == "cross-legged walking"
    assert sc.robot == "hrp2like" and sc.robot_given == "hrp2like"
    assert sc.source == str(f.resolve())
    assert sc.control_period == 0.005
    assert (sc.timing.single_support, sc.timing.double_support, sc.timing.step_height) == (0.7, 0.1, 0.07)
    assert sc.initial_double_support == 1.0 and sc.final_double_support == 1.0
    assert (sc.start["left"].x, sc.start["left"].y, sc.start["left"].yaw_deg) == (0.0, 0.095, 0.0)
    assert (sc.start["right"].x, sc.start["right"].y) == (0.0, -0.095)
    s0, s1 = sc.footsteps
    assert (s0.index, s0.side, s0.x, s0.y, s0.yaw_deg) == (0, "right", 0.10, -0.02, 0.0)
    assert (s1.index, s1.side, s1.x, s1.y) == (1, "left", 0.20, 0.02)
    # per-step override resolved, the others from timing
    assert (s0.single_support, s1.single_support) == (0.7, 0.8)
    assert s1.double_support == 0.1 and s1.step_height == 0.07
    (ev,) = sc.events
    assert (ev.time, ev.step, ev.x, ev.y, ev.yaw_deg) == (1.35, 1, 0.22, 0.05, 10.0)
    assert ev.yaw == pytest.approx(math.radians(10.0))
    assert sc.generator == GeneratorOptions()  # the page's values are the defaults


def test_defaults_of_a_minimal_file():
    sc = parse_scenario("robot: hrp2like\nfootsteps:\n  - {side: left, x: 0.1, y: 0.1}\n",
                        default_name="minimal")
    assert sc.name == "minimal"
    assert sc.control_period == 0.005
    assert (sc.timing.single_support, sc.timing.double_support, sc.timing.step_height) == (0.7, 0.1, 0.07)
    assert sc.initial_double_support == 1.0 and sc.final_double_support == 1.0
    assert sc.start is None and sc.events == ()
    assert sc.footsteps[0].yaw_deg == 0.0
    g = sc.generator
    assert (g.collision_avoidance, g.joint_limits, g.swing_planner, g.landing_modification,
            g.soft_waist_height) == (True, True, "minkowski", True, False)
    assert (g.safety_distance, g.interaction_distance, g.damping, g.foot_margin) == (0.03, 0.2, 1.5, 0.03)


def test_null_sections_take_their_defaults():
    sc = parse_scenario("robot: hrp2like\ntiming:\nstart:\nevents:\ngenerator:\n"
                        "footsteps: [{side: left, x: 0.1, y: 0.1}]\n")
    assert sc.start is None and sc.events == () and sc.generator == GeneratorOptions()


def test_timeline_is_the_sum_of_the_phases():
    doc = base_doc()
    sc = parse_scenario(yaml.safe_dump(doc))
    assert sc.step_start(0) == 1.0
    assert sc.landing_time(0) == pytest.approx(1.7)
    assert sc.step_start(1) == pytest.approx(1.8)
    assert sc.landing_time(1) == pytest.approx(2.6)
    assert sc.end_time == pytest.approx(1.0 + 0.8 + 0.9 + 1.0)


def test_events_sorted_by_time_keeping_file_order_for_ties():
    doc = base_doc()
    doc["events"] = [{"time": 2.0, "step": 1, "x": 0.3, "y": 0.0},
                     {"time": 1.2, "step": 1, "x": 0.1, "y": 0.0},
                     {"time": 2.0, "step": 1, "x": 0.4, "y": 0.0}]
    sc = parse_scenario(yaml.safe_dump(doc))
    assert [(e.time, e.x) for e in sc.events] == [(1.2, 0.1), (2.0, 0.3), (2.0, 0.4)]
    assert [e.order for e in sc.events] == [1, 0, 2]


def test_event_at_the_very_end_is_accepted_and_after_it_refused():
    doc = base_doc()
    end = parse_scenario(yaml.safe_dump(doc)).end_time
    doc["events"][0]["time"] = end
    assert parse_scenario(yaml.safe_dump(doc)).events[0].time == end
    doc["events"][0]["time"] = end + 1e-3
    assert refuse(doc).key_path == "events[0].time"


def test_exponent_floats_without_a_dot_are_numbers():
    sc = parse_scenario("robot: hrp2like\ncontrol_period: 5e-3\n"
                        "footsteps: [{side: left, x: 1e-1, y: 2E-2}]\n")
    assert sc.control_period == 0.005 and sc.footsteps[0].x == 0.1 and sc.footsteps[0].y == 0.02


def test_integer_values_are_numbers():
    sc = parse_scenario("robot: hrp2like\ninitial_double_support: 2\n"
                        "footsteps: [{side: left, x: 1, y: 0, yaw_deg: 90}]\n")
    assert sc.initial_double_support == 2.0 and isinstance(sc.footsteps[0].x, float)
    assert sc.footsteps[0].yaw == pytest.approx(math.pi / 2)


def _set(doc, path, value):
    """Sets (or with value=DELETE removes) a key given as a list of keys/indices."""
    node = doc
    for k in path[:-1]:
        node = node[k]
    if value is DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value


DELETE = object()
NAN, INF = float("nan"), float("inf")

INVALID = [
    # (path to edit, new value, expected key path)
    (["name"], [1, 2], "name"),
    (["robot"], DELETE, "robot"),
    (["robot"], "", "robot"),
    (["robot"], "no/such/robot.yaml", "robot"),
    (["robot"], 3.5, "robot"),
    (["control_period"], 0.0, "control_period"),
    (["control_period"], -0.005, "control_period"),
    (["control_period"], NAN, "control_period"),
    (["control_period"], "fast", "control_period"),
    (["control_period"], True, "control_period"),
    (["timing"], [0.7], "timing"),
    (["timing", "single_support"], 0.0, "timing.single_support"),
    (["timing", "single_support"], 0.004, "timing.single_support"),
    (["timing", "double_support"], -0.1, "timing.double_support"),
    (["timing", "double_support"], INF, "timing.double_support"),
    (["timing", "step_height"], -0.01, "timing.step_height"),
    (["timing", "step_height"], NAN, "timing.step_height"),
    (["timing", "swing"], 0.7, "timing.swing"),
    (["initial_double_support"], 0.0, "initial_double_support"),
    (["initial_double_support"], 0.001, "initial_double_support"),
    (["final_double_support"], -1.0, "final_double_support"),
    (["final_double_support"], INF, "final_double_support"),
    (["start"], "origin", "start"),
    (["start", "left"], DELETE, "start.left"),
    (["start", "left", "x"], DELETE, "start.left.x"),
    (["start", "right", "y"], NAN, "start.right.y"),
    (["start", "right", "yaw_deg"], INF, "start.right.yaw_deg"),
    (["start", "right", "yaw"], 0.0, "start.right.yaw"),
    (["start", "middle"], {"x": 0, "y": 0}, "start.middle"),
    (["footsteps"], DELETE, "footsteps"),
    (["footsteps"], [], "footsteps"),
    (["footsteps"], {"side": "left"}, "footsteps"),
    (["footsteps", 0], "right", "footsteps[0]"),
    (["footsteps", 1, "side"], "up", "footsteps[1].side"),
    (["footsteps", 1, "side"], "Left", "footsteps[1].side"),
    (["footsteps", 1, "side"], DELETE, "footsteps[1].side"),
    (["footsteps", 1, "side"], "right", "footsteps[1].side"),  # repeats footsteps[0]'s side
    (["footsteps", 0, "x"], DELETE, "footsteps[0].x"),
    (["footsteps", 1, "y"], NAN, "footsteps[1].y"),
    (["footsteps", 1, "y"], "0.1", "footsteps[1].y"),
    (["footsteps", 0, "yaw_deg"], -INF, "footsteps[0].yaw_deg"),
    (["footsteps", 1, "single_support"], 0.0, "footsteps[1].single_support"),
    (["footsteps", 1, "single_support"], 0.002, "footsteps[1].single_support"),
    (["footsteps", 0, "double_support"], -0.1, "footsteps[0].double_support"),
    (["footsteps", 0, "step_height"], -0.07, "footsteps[0].step_height"),
    (["footsteps", 0, "yaw"], 10, "footsteps[0].yaw"),
    (["events"], {"time": 1.0}, "events"),
    (["events", 0], 3, "events[0]"),
    (["events", 0, "time"], DELETE, "events[0].time"),
    (["events", 0, "time"], -0.1, "events[0].time"),
    (["events", 0, "time"], 100.0, "events[0].time"),
    (["events", 0, "time"], NAN, "events[0].time"),
    (["events", 0, "step"], DELETE, "events[0].step"),
    (["events", 0, "step"], 2, "events[0].step"),
    (["events", 0, "step"], -1, "events[0].step"),
    (["events", 0, "step"], 0.5, "events[0].step"),
    (["events", 0, "step"], "one", "events[0].step"),
    (["events", 0, "x"], DELETE, "events[0].x"),
    (["events", 0, "y"], INF, "events[0].y"),
    (["events", 0, "yaw_deg"], NAN, "events[0].yaw_deg"),
    (["events", 0, "side"], "left", "events[0].side"),
    (["generator"], "defaults", "generator"),
    (["generator", "collision_avoidance"], 1, "generator.collision_avoidance"),
    (["generator", "joint_limits"], "yes please", "generator.joint_limits"),
    (["generator", "swing_planner"], "curvy", "generator.swing_planner"),
    (["generator", "landing_modification"], None, None),  # null = default: valid
    (["generator", "soft_waist_height"], 0.0, "generator.soft_waist_height"),
    (["generator", "safety_distance"], -0.01, "generator.safety_distance"),
    (["generator", "safety_distance"], NAN, "generator.safety_distance"),
    (["generator", "interaction_distance"], 0.03, "generator.interaction_distance"),
    (["generator", "damping"], 0.0, "generator.damping"),
    (["generator", "foot_margin"], -0.01, "generator.foot_margin"),
    (["generator", "qp_solver"], "eiquadprog", "generator.qp_solver"),
    (["footstep"], [], "footstep"),
]


@pytest.mark.parametrize("path,value,key", INVALID,
                         ids=[f"{'.'.join(map(str, p))}={v!r}" for p, v, _ in INVALID])
def test_each_broken_rule_names_its_key(path, value, key):
    doc = base_doc()
    _set(doc, path, value)
    if key is None:
        parse_scenario(yaml.safe_dump(doc))
        return
    e = refuse(doc)
    assert e.key_path == key
    assert e.key == key
    assert str(e).startswith(f"{key}: "), str(e)
    assert len(str(e)) > len(key) + 10  # says what is wrong


def test_unknown_key_suggests_the_close_one():
    doc = base_doc()
    doc["footsteps"][0]["yaw"] = doc["footsteps"][0].pop("yaw_deg")
    assert "yaw_deg" in str(refuse(doc))


def test_error_names_the_line_of_the_key():
    text = PAGE_EXAMPLE.replace("{side: left,  x: 0.20, y: 0.02,", "{side: left,  x: 0.20, y: .nan,")
    e = refuse(text)
    assert e.key_path == "footsteps[1].y"
    line = next(i for i, l in enumerate(text.splitlines(), 1) if ".nan" in l)
    assert e.line == line and f"(line {line})" in str(e)


def test_duplicate_key_is_refused():
    e = refuse(PAGE_EXAMPLE + "control_period: 0.004\n")
    assert e.key_path == "control_period" and "duplicate" in str(e)


@pytest.mark.parametrize("broken,line", [
    ("footsteps:\n  - {side: right, x: 0.1, y: 0\n", 3),          # unclosed flow mapping
    ("footsteps:\n  - side: right\n   x: 0.1\n", 3),               # bad indentation
    ("timing: {single_support: 0.7]\n", 1),
])
def test_yaml_syntax_error_names_its_line(broken, line):
    text = "robot: hrp2like\n" + broken
    e = refuse(text)
    assert e.key_path is None
    assert e.line is not None and e.line >= 2
    assert str(e).startswith(f"line {e.line}")
    assert "YAML" in str(e)
    assert abs(e.line - (line + 1)) <= 1


def test_empty_and_non_mapping_files_are_refused():
    assert refuse("").key_path == "scenario"
    assert refuse("- 1\n- 2\n").key_path == "scenario"
    assert refuse("just text\n").key_path == "scenario"


def test_missing_file_is_refused_in_one_line(tmp_path):
    with pytest.raises(ScenarioError) as e:
        load_scenario(tmp_path / "nope.yaml")
    assert "nope.yaml" in str(e.value) and "\n" not in str(e.value)


def test_robot_path_is_relative_to_the_scenario_file(tmp_path):
    (tmp_path / "robots").mkdir()
    cfg = tmp_path / "robots" / "mybot.yaml"
    cfg.write_text("name: mybot\n")
    (tmp_path / "scen").mkdir()
    f = tmp_path / "scen" / "walk.yaml"
    f.write_text("robot: ../robots/mybot.yaml\nfootsteps: [{side: left, x: 0.1, y: 0.1}]\n")
    sc = load_scenario(f)
    assert sc.robot == str(cfg.resolve()) and sc.robot_given == "../robots/mybot.yaml"
    f.write_text("robot: ../robots/other.yaml\nfootsteps: [{side: left, x: 0.1, y: 0.1}]\n")
    with pytest.raises(ScenarioError) as e:
        load_scenario(f)
    assert e.value.key_path == "robot"


def test_parse_does_not_modify_its_input():
    doc = base_doc()
    before = copy.deepcopy(doc)
    parse_scenario(doc)
    assert doc == before


@pytest.mark.skipif(not SCENARIOS, reason="no shipped scenarios")
@pytest.mark.parametrize("path", SCENARIOS, ids=[p.name for p in SCENARIOS])
def test_every_shipped_scenario_loads(path):
    from legmotion.robot_config import load_robot_config

    sc = load_scenario(path)
    assert sc.footsteps and sc.name
    load_robot_config(sc.robot)
    for ev in sc.events:
        assert ev.time <= sc.end_time


def test_com_feedback_key():
    """The project's added generator key: default 0.5, 0 allowed (the paper's constant offset),
    out-of-range values refused with the key named."""
    from legmotion.scenario import ScenarioError, parse_scenario
    base = "name: x\nrobot: hrp2like\nfootsteps:\n  - {side: right, x: 0.1, y: -0.095}\n"
    assert parse_scenario(base).generator.com_feedback == 0.5
    assert parse_scenario(base + "generator: {com_feedback: 0}\n").generator.com_feedback == 0.0
    with pytest.raises(ScenarioError) as e:
        parse_scenario(base + "generator: {com_feedback: -1}\n")
    assert str(e.value).startswith("generator.com_feedback")
