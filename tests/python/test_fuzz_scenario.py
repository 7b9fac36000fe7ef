"""Structure-aware fuzzing of the scenario loader (hypothesis; docs/fuzzing.md).

Valid documents (every shipped scenario and the format page's example) are mutated: a value
replaced by an awkward one (huge, tiny, infinite, NaN, 400 digits, text, lists, mappings), a key
deleted, an unknown or a valid key added, a list item duplicated, and the YAML text itself cut,
spliced or given stray characters. Whatever comes out:

- it is refused with a :class:`ScenarioError` of one line of at most about 200 characters that
  starts with the key path of a key the document contains (or a YAML line/column), or
- it is accepted, every number in it is finite and within the documented bounds, and setting up
  the run (robot, settings, generator, footsteps) either succeeds or is refused the same way:
  no other exception, ever.
"""
import copy
import math
import re
from pathlib import Path

import yaml
from hypothesis import example, given
from hypothesis import strategies as st

from fuzzing import fuzz_settings
from legmotion import scenario as scn
from legmotion.run import prepare_run
from legmotion.scenario import ScenarioError, parse_scenario
from legmotion.yaml_io import load_yaml

REPO = Path(__file__).resolve().parents[2]
SCENARIO_DIR = REPO / "scenarios"
SEEDS = [p.read_text() for p in sorted(SCENARIO_DIR.glob("*.yaml"))]
SEED_DOCS = [load_yaml(t) for t in SEEDS]

KEYS = list(scn._TOP_KEYS) + list(scn._TIMING_KEYS) + list(scn._EVENT_KEYS) + ["side"] + \
    list(scn._GENERATOR_KEYS) + ["left", "right", "unknown_key", "", "<<"]
AWKWARD_NUMBERS = [0, -0.0, 1e-300, 1e-6, 5e-4, 0.001, 0.0011, 0.005, 0.05, 0.0501, 0.1999, 0.2,
                   0.3, 0.30001, 59.999, 60, 60.001, 360, 360.1, -360.1, 1e4, 10000.001, -1e4,
                   3600, 4096, 4097, -1, 1e6, 1e155, -1e155, 1e308, -1e308, math.inf, -math.inf,
                   math.nan, 2 ** 63, -(2 ** 63), 10 ** 400, -(10 ** 400)]
AWKWARD_TEXT = ["", " ", "yes", "no", "on", "~", "null", "55e-3", "1e3", "0x10", "012", "1:20",
                ".nan", "left", "right", "double", "minkowski", "straight", "hrp2like", "talos",
                "robot.yaml", "/dev/zero", "../../etc/passwd", "x" * 300, "\u00e9\u4e2d", "\t"]

scalars = st.one_of(
    st.sampled_from(AWKWARD_NUMBERS),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-2.0, max_value=2.0),
    st.integers(min_value=-10, max_value=5000),
    st.sampled_from(AWKWARD_TEXT),
    st.text(max_size=12),
    st.booleans(),
    st.none(),
)
values = st.recursive(scalars, lambda inner: st.one_of(
    st.lists(inner, max_size=3),
    st.dictionaries(st.sampled_from(KEYS), inner, max_size=3)), max_leaves=6)


def _paths(node, prefix=()):
    """Every (path, value) of a plain YAML tree, the root first."""
    yield prefix, node
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


def _plain(node):
    if isinstance(node, dict):
        return {k: _plain(v) for k, v in node.items()}
    if isinstance(node, list):
        return [_plain(v) for v in node]
    return int(node) if isinstance(node, int) and not isinstance(node, bool) else node


def _parent(doc, path):
    node = doc
    for p in path[:-1]:
        node = node[p]
    return node


@st.composite
def mutated_documents(draw):
    doc = _plain(copy.deepcopy(draw(st.sampled_from(SEED_DOCS))))
    for _ in range(draw(st.integers(min_value=1, max_value=3))):
        paths = list(_paths(doc))
        path, node = paths[draw(st.integers(min_value=0, max_value=len(paths) - 1))]
        op = draw(st.sampled_from(["set", "set", "set", "delete", "add", "dup", "nudge"]))
        if op == "set" and path:
            _parent(doc, path)[path[-1]] = draw(values)
        elif op == "nudge" and path and isinstance(node, (int, float)) and not isinstance(node, bool):
            factor = draw(st.sampled_from([-1, 0, 0.5, 2, 10, 1e3, 1e6, 1e300]))
            _parent(doc, path)[path[-1]] = node * factor
        elif op == "delete" and path:
            del _parent(doc, path)[path[-1]]
        elif op == "add" and isinstance(node, dict):
            node[draw(st.sampled_from(KEYS))] = draw(values)
        elif op == "dup" and isinstance(node, list) and node:
            i = draw(st.integers(min_value=0, max_value=len(node) - 1))
            node.insert(i, copy.deepcopy(node[i]))
    text = yaml.safe_dump(doc, sort_keys=False, allow_unicode=True, width=10 ** 6)
    if draw(st.integers(min_value=0, max_value=5)) == 0:  # a text-level mutation
        kind = draw(st.sampled_from(["cut", "insert", "dupline", "dropline"]))
        pos = draw(st.integers(min_value=0, max_value=len(text)))
        lines = text.splitlines(keepends=True)
        line = draw(st.integers(min_value=0, max_value=max(len(lines) - 1, 0)))
        if kind == "cut":
            text = text[:pos]
        elif kind == "insert":
            text = text[:pos] + draw(st.sampled_from(["[", "]", "{", ":", "&a", "*a", "!", "%",
                                                      "\t", "'", '"', "- ", "\n  ", "#"])) + text[pos:]
        elif kind == "dupline" and lines:
            text = "".join(lines[:line + 1] + lines[line:])
        elif kind == "dropline" and lines:
            text = "".join(lines[:line] + lines[line + 1:])
    return text


_ROBOTS = {}
_KEY_START = re.compile(r"^([^.\[:]*)")


def _check_refusal(e: ScenarioError, text: str):
    msg = str(e)
    assert "\n" not in msg and len(msg) <= 260, msg
    if e.key_path is None:
        assert msg.startswith("line ") or "YAML" in msg or "file" in msg, msg
        return
    assert msg.startswith(e.key_path + ": "), msg
    head = _KEY_START.match(e.key_path).group(1)
    written = head in ("scenario", "robot", "control_period", "null", "true", "false") or \
        head in text or head.startswith(("'", '"')) or "missing (required)" in msg
    assert written, f"{msg!r} names {head!r}, which the document does not contain"


def _check_accepted(sc):
    lo, hi = scn.CONTROL_PERIOD_RANGE
    assert lo <= sc.control_period <= hi
    assert 1 <= len(sc.footsteps) <= scn.MAX_FOOTSTEPS and sc.end_time <= scn.MAX_WALK
    poses = [(s.x, s.y, s.yaw_deg) for s in sc.footsteps] + [(e.x, e.y, e.yaw_deg) for e in sc.events]
    if sc.start:
        poses += [(p.x, p.y, p.yaw_deg) for p in sc.start.values()]
    for x, y, yaw in poses:
        assert abs(x) <= scn.MAX_COORDINATE and abs(y) <= scn.MAX_COORDINATE and abs(yaw) <= 360
    for s in sc.footsteps:
        assert 0.2 <= s.single_support <= 60 and sc.control_period <= s.double_support <= 60
        assert 0 <= s.step_height <= 0.3
    for v in (sc.initial_double_support, sc.final_double_support):
        assert sc.control_period <= v <= 60
    for k, v in sc.generator.__dict__.items():
        if isinstance(v, float):
            assert math.isfinite(v), k


@fuzz_settings(examples=250)
@given(mutated_documents())
@example("robot: hrp2like\ncontrol_period: 0.05\ngenerator: {damping: 100, interaction_distance: 2}\n"
         "footsteps:\n  - {side: right, x: 0.1, y: -0.095}\n")
@example("robot: hrp2like\nstart: {left: {x: 0, y: 5}, right: {x: 0, y: -5}}\n"
         "footsteps:\n  - {side: right, x: 0.1, y: -0.095}\n")
@example("n\tame: walk\nrobot: hrp2like\nfootsteps:\n- {side: right, x: 0.1, y: -0.1}\n")  # found
@example("&aname: walk\nrobot: hrp2like\nfootsteps:\n- {side: right, x: 0.1, y: -0.1}\n")  # found: key null
def test_mutated_scenarios_are_accepted_within_bounds_or_refused_in_one_line(text):
    try:
        sc = parse_scenario(text, base_dir=str(SCENARIO_DIR))
    except ScenarioError as e:
        _check_refusal(e, text)
        return
    _check_accepted(sc)
    if sc.robot not in _ROBOTS:
        from legmotion.robot_config import load_robot_config
        try:
            _ROBOTS[sc.robot] = load_robot_config(sc.robot)
        except Exception as e:  # noqa: BLE001 - prepare_run names it 'robot'
            _ROBOTS[sc.robot] = e
    robot = _ROBOTS[sc.robot]
    try:
        if isinstance(robot, Exception):
            prepare_run(sc)
        else:
            prepare_run(sc, robot=robot)
    except ScenarioError as e:
        _check_refusal(e, text)
