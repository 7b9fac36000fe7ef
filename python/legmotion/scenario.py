"""Scenario files: a robot, an initial stance, footsteps and reactive changes to them.

The format is specified in ``shared/spec/scenario-format.md``; this module accepts every file
written to that page and refuses anything else *before anything runs*, with a one-line
:class:`ScenarioError` whose message starts with the path of the offending key::

    footsteps[3].y: must be a finite number, got .nan (line 14)

Timeline (seconds from the start of the walk)::

    initial_double_support | SS_0 DS_0 | SS_1 DS_1 | ... | SS_{n-1} DS_{n-1} | final_double_support

Footstep ``i`` swings during ``SS_i`` and lands at its end. Meaning of a repeated side: the page
lets the project define it; this project does not, so consecutive footsteps must alternate.
"""
from __future__ import annotations

import dataclasses
import difflib
import math
import os
import re
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Tuple

from legmotion._core import bounds as _bounds
from legmotion.yaml_io import (MAX_MESSAGE_CHARS, LineMap, YamlError, cut, load_yaml, load_yaml_file,
                               one_line as _one_line)

__all__ = [
    "ScenarioError",
    "Scenario",
    "StepSpec",
    "EventSpec",
    "StanceSpec",
    "TimingSpec",
    "GeneratorOptions",
    "load_scenario",
    "parse_scenario",
]

SIDES = ("left", "right")
SWING_PLANNERS = ("minkowski", "straight")

# Documented bounds (docs/scenario-format.md, "Bounds"): refused up front, so that every number
# the run computes and writes stays finite and a run's size stays bounded. The numbers are the
# C++ core's (include/legmotion/input_bounds.hpp, legmotion._core.bounds), which the API
# (Footstep, FootstepPlan, GeneratorSettings) refuses as well.
MAX_FOOTSTEPS = _bounds.MAX_FOOTSTEPS
MAX_COORDINATE = _bounds.MAX_COORDINATE  # |x|, |y| [m]
MAX_YAW_DEG = _bounds.MAX_YAW_DEG  # |yaw_deg| [deg]
CONTROL_PERIOD_RANGE = _bounds.CONTROL_PERIOD_RANGE  # [s]
SINGLE_SUPPORT_RANGE = _bounds.SINGLE_SUPPORT_RANGE  # [s]
MAX_PHASE = _bounds.MAX_PHASE  # double support, initial and final double support [s]
STEP_HEIGHT_RANGE = _bounds.STEP_HEIGHT_RANGE  # [m]
MAX_WALK = _bounds.MAX_WALK  # end of the walk [s]
MAX_NAME_CHARS = 200
# Generator keys: (low, high) inclusive [unit of the key].
GENERATOR_RANGES = {
    "safety_distance": (0.0, _bounds.MAX_SAFETY_DISTANCE),  # [m]
    "interaction_distance": (0.0, _bounds.MAX_INTERACTION_DISTANCE),  # [m]
    "damping": (0.0, _bounds.MAX_DAMPING),  # [m/s], > 0
    "foot_margin": (0.0, _bounds.MAX_FOOT_MARGIN),  # [m]
    "com_feedback": (0.0, _bounds.MAX_COM_FEEDBACK),
}
# Sums of durations are compared with event times; allow for their rounding.
_TIME_TOLERANCE = 1e-9
_ROBOT_FILE_SUFFIXES = (".yaml", ".yml", ".json")


class ScenarioError(ValueError):
    """An invalid scenario file.

    ``key_path`` is the path of the offending key (``footsteps[3].y``), ``None`` for errors that
    belong to no key (unreadable file, YAML syntax error); ``line`` is the 1-based line in the
    file when known. ``str(error)`` is the one-line message.
    """

    def __init__(self, key_path: Optional[str], reason: str, line: Optional[int] = None):
        self.key_path = key_path
        self.reason = reason
        self.line = line
        where = f" (line {line})" if line is not None and key_path is not None else ""
        head = f"{key_path}: " if key_path is not None else ""
        # One line of at most about 200 characters: the key path and the line survive a cut.
        room = max(40, MAX_MESSAGE_CHARS - len(head) - len(where))
        super().__init__(f"{head}{cut(reason, room)}{where}")

    @property
    def key(self) -> Optional[str]:
        return self.key_path


# ---------------------------------------------------------------------------------------------
# Result types


@dataclass(frozen=True)
class TimingSpec:
    single_support: float = 0.7  # [s]
    double_support: float = 0.1  # [s]
    step_height: float = 0.07  # [m]


@dataclass(frozen=True)
class StanceSpec:
    """A sole pose on the ground: position [m], yaw [deg]."""

    x: float
    y: float
    yaw_deg: float = 0.0

    @property
    def yaw(self) -> float:
        """Yaw [rad]."""
        return math.radians(self.yaw_deg)


@dataclass(frozen=True)
class StepSpec:
    """One footstep with its timing resolved (per-step override or ``timing`` default)."""

    index: int
    side: str  # "left" or "right": the foot that swings and lands
    x: float
    y: float
    yaw_deg: float
    single_support: float
    double_support: float
    step_height: float

    @property
    def yaw(self) -> float:
        """Yaw [rad]."""
        return math.radians(self.yaw_deg)


@dataclass(frozen=True)
class EventSpec:
    """A reactive change of footstep ``step``'s landing pose, applied at the first cycle whose
    time >= ``time``. ``order`` is its position in the file (ties in time keep file order)."""

    time: float
    step: int
    x: float
    y: float
    yaw_deg: float
    order: int

    @property
    def yaw(self) -> float:
        """Yaw [rad]."""
        return math.radians(self.yaw_deg)


@dataclass(frozen=True)
class PushSpec:
    """A horizontal force [N] (world axes) on the waist link's origin from ``time`` for
    ``duration`` [s], in the closed-loop simulation only (``pushes:``, docs/simulation.md).
    ``order`` is its position in the file."""

    time: float
    fx: float
    fy: float
    duration: float
    order: int

    @property
    def impulse(self) -> Tuple[float, float]:
        """The linear impulse [N s]."""
        return (self.fx * self.duration, self.fy * self.duration)


#: Bounds of a push (simulation): |force| at most MAX_PUSH_FORCE N, duration in (0, 5] s.
MAX_PUSH_FORCE = 5000.0
MAX_PUSH_DURATION = 5.0
DEFAULT_PUSH_DURATION = 0.1


@dataclass(frozen=True)
class GeneratorOptions:
    collision_avoidance: bool = True
    joint_limits: bool = True
    swing_planner: str = "minkowski"
    landing_modification: bool = True
    soft_waist_height: bool = False
    safety_distance: float = 0.03  # d_s [m]
    interaction_distance: float = 0.2  # d_i [m]
    damping: float = 1.5  # xi [m/s]
    foot_margin: float = 0.03  # [m]
    # Added by this project (scenario-format.md allows added keys): the COM feedback on the
    # waist reference, 0 = the paper's constant waist-COG offset (docs/pipeline.md).
    com_feedback: float = 0.5
    # Added by issue 13: predictive landing correction (GeneratorSettings::landing_prediction,
    # docs/pipeline.md); false = the paper's landing modification alone.
    landing_prediction: bool = True


@dataclass(frozen=True)
class Scenario:
    name: str
    #: What to pass to ``robot_config.load_robot_config``: a bundled robot name, or the absolute
    #: path of a robot config file (the file's ``robot`` resolved against the scenario's folder).
    robot: str
    control_period: float
    timing: TimingSpec
    initial_double_support: float
    final_double_support: float
    #: ``{"left": StanceSpec, "right": StanceSpec}``, or ``None`` for the robot's nominal stance.
    start: Optional[Dict[str, StanceSpec]]
    footsteps: Tuple[StepSpec, ...]
    #: Sorted by time (stable: equal times keep file order).
    events: Tuple[EventSpec, ...]
    generator: GeneratorOptions
    #: The file the scenario was read from (absolute), ``None`` when parsed from memory.
    source: Optional[str] = None
    #: ``robot`` exactly as written in the file.
    robot_given: str = ""
    #: A baseline that is expected to bring the legs closer than d_s (the conventional
    #: generator of the paper's Fig. 4): its verdict checks that they do, as
    #: ``check_run.py --expect-collision`` (project-added key ``expect_collision``).
    expect_collision: bool = False
    #: Pushes on the simulated robot (closed loop only; project-added key ``pushes``), by time.
    pushes: Tuple[PushSpec, ...] = ()

    def step_start(self, i: int) -> float:
        """Start of footstep i's single support [s]."""
        t = self.initial_double_support
        for s in self.footsteps[:i]:
            t += s.single_support + s.double_support
        return t

    def landing_time(self, i: int) -> float:
        """End of footstep i's single support [s]."""
        return self.step_start(i) + self.footsteps[i].single_support

    @property
    def end_time(self) -> float:
        """End of the whole walk (end of the final double support) [s]."""
        return self.step_start(len(self.footsteps)) + self.final_double_support

    def to_dict(self) -> Dict[str, Any]:
        """Plain data (JSON-serialisable), for reports."""
        return dataclasses.asdict(self)


# ---------------------------------------------------------------------------------------------
# YAML loading: the project's one loader (legmotion.yaml_io), errors as ScenarioError


def _load_yaml(text: str) -> Any:
    try:
        return load_yaml(text)
    except YamlError as e:
        raise _yaml_refusal(e) from None


def _yaml_refusal(e: YamlError) -> "ScenarioError":
    if e.line is not None:
        return ScenarioError(None, f"line {e.line}, {e.problem}" if e.problem.startswith("column")
                             else f"line {e.line}: {e.problem}", e.line)
    return ScenarioError(None, e.problem)


# ---------------------------------------------------------------------------------------------
# Validation helpers


_PLAIN_KEY = re.compile(r"^[A-Za-z0-9_+-]+$")


def _join(path: str, key: Any) -> str:
    if key is None or isinstance(key, bool):  # a key written as null, ~, an empty anchor, true
        key = {None: "null", True: "true", False: "false"}[key]
    key = str(key)
    if not _PLAIN_KEY.match(key):  # spaces, tabs, dots, brackets, colons: quoted, unambiguous
        key = repr(key)
    key = key if len(key) <= 40 else key[:37] + "..."
    return f"{path}.{key}" if path else key


def _show(value: Any) -> str:
    if isinstance(value, float):
        if math.isnan(value):
            return ".nan"
        if math.isinf(value):
            return ".inf" if value > 0 else "-.inf"
    if isinstance(value, (dict, list)):
        return "a mapping" if isinstance(value, dict) else "a list"
    if value is None:
        return "nothing (null)"
    text = _one_line(repr(value))
    return text if len(text) <= 40 else text[:37] + "..."


class _Node:
    """A mapping being validated: knows its key path and the lines of its keys."""

    def __init__(self, data: Any, path: str, line: Optional[int], allowed: Tuple[str, ...],
                 what: str = "a mapping"):
        if data is None:
            data = LineMap()
        if not isinstance(data, dict):
            raise ScenarioError(path or "scenario", f"must be {what}, got {_show(data)}", line)
        self.data = data
        self.path = path
        self.line = getattr(data, "line", None) or line
        for key in getattr(data, "duplicates", []):
            raise ScenarioError(_join(path, key), "duplicate key", self.key_line(key))
        for key in data:
            if key not in allowed:
                hint = difflib.get_close_matches(str(key)[:100], allowed, n=1)
                more = (f"; did you mean {hint[0]}?" if hint
                        else f" (expected one of {', '.join(allowed)})")
                raise self.err(key, f"unknown key{more}")

    def key_line(self, key: Any) -> Optional[int]:
        lines = getattr(self.data, "key_lines", {})
        return lines.get(key, self.line)

    def has(self, key: str) -> bool:
        return key in self.data and self.data[key] is not None

    def err(self, key: str, reason: str) -> ScenarioError:
        return ScenarioError(_join(self.path, key), reason, self.key_line(key))

    def raw(self, key: str, default: Any = None, required: bool = False) -> Any:
        if key not in self.data or self.data[key] is None:
            if required:
                raise ScenarioError(_join(self.path, key), "missing (required)", self.line)
            return default
        return self.data[key]

    def number(self, key: str, default: Optional[float] = None, required: bool = False) -> float:
        value = self.raw(key, default, required)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.err(key, f"must be a number, got {_show(value)}")
        number = float(value)  # a HugeInt (400 digits) is infinite, never an OverflowError
        if not math.isfinite(number):
            raise self.err(key, f"must be a finite number, got {_show(value)}")
        return number

    def bounded(self, key: str, low: float, high: float, unit: str,
                default: Optional[float] = None, required: bool = False,
                low_open: bool = False) -> float:
        """A finite number in [low, high] (or (low, high] with ``low_open``)."""
        value = self.number(key, default, required)
        if value < low or (low_open and value == low) or value > high:
            if low_open:
                rule = f"must be positive and at most {high:g}{unit}"
            elif low == -high:
                rule = f"must be within +-{high:g}{unit}"
            else:
                rule = f"must be between {low:g} and {high:g}{unit}"
            raise self.err(key, f"{rule}, got {value:.6g}{unit}")
        return value

    def integer(self, key: str, required: bool = False) -> int:
        value = self.raw(key, None, required)
        if isinstance(value, bool) or not isinstance(value, int):
            if isinstance(value, float) and math.isfinite(value) and value.is_integer():
                return int(value)
            raise self.err(key, f"must be an integer, got {_show(value)}")
        return int(value)

    def boolean(self, key: str, default: bool) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise self.err(key, f"must be true or false, got {_show(value)}")
        return value

    def choice(self, key: str, choices: Tuple[str, ...], default: Optional[str] = None,
               required: bool = False) -> str:
        value = self.raw(key, default, required)
        if not isinstance(value, str) or value not in choices:
            raise self.err(key, f"must be {' or '.join(choices)}, got {_show(value)}")
        return value

    def text(self, key: str, default: Optional[str] = None, required: bool = False) -> str:
        value = self.raw(key, default, required)
        if isinstance(value, bool) or not isinstance(value, (str, int, float)):
            raise self.err(key, f"must be text, got {_show(value)}")
        value = str(value)
        if len(value) > MAX_NAME_CHARS:
            raise self.err(key, f"at most {MAX_NAME_CHARS} characters, got {len(value)}")
        return value

    def child(self, key: str, allowed: Tuple[str, ...], required: bool = False) -> "_Node":
        value = self.raw(key, None, required)
        return _Node(value, _join(self.path, key), self.key_line(key), allowed)

    def items(self, key: str, required: bool = False) -> List[Tuple[Any, str, Optional[int]]]:
        """The items of a list value with their key paths and lines."""
        value = self.raw(key, None, required)
        if value is None:
            return []
        if not isinstance(value, list):
            raise self.err(key, f"must be a list, got {_show(value)}")
        lines = getattr(value, "item_lines", [])
        base = _join(self.path, key)
        return [(item, f"{base}[{i}]", lines[i] if i < len(lines) else self.key_line(key))
                for i, item in enumerate(value)]


def _duration(node: _Node, key: str, default: float, control_period: float,
              low: float, high: float) -> float:
    """A phase duration: at least ``low`` and one control period, at most ``high`` [s]."""
    value = node.number(key, default)
    if value <= 0.0:
        raise node.err(key, f"must be positive, got {value:.6g} s")
    if value < control_period:
        raise node.err(key, f"must be at least one control period ({control_period:g} s), "
                            f"got {value:.6g} s")
    if value < low or value > high:
        raise node.err(key, f"must be between {low:g} and {high:g} s, got {value:.6g} s")
    return value


def _height(node: _Node, key: str, default: float) -> float:
    value = node.number(key, default)
    if value < 0.0:
        raise node.err(key, f"must be non-negative, got {value:.6g} m")
    return node.bounded(key, *STEP_HEIGHT_RANGE, " m", default)


# ---------------------------------------------------------------------------------------------
# The format


def _parse_timing(node: _Node, control_period: float, defaults: TimingSpec) -> TimingSpec:
    return TimingSpec(
        single_support=_duration(node, "single_support", defaults.single_support, control_period,
                                 *SINGLE_SUPPORT_RANGE),
        double_support=_duration(node, "double_support", defaults.double_support, control_period,
                                 0.0, MAX_PHASE),
        step_height=_height(node, "step_height", defaults.step_height),
    )


def _parse_pose(node: _Node) -> Tuple[float, float, float]:
    return (node.bounded("x", -MAX_COORDINATE, MAX_COORDINATE, " m", required=True),
            node.bounded("y", -MAX_COORDINATE, MAX_COORDINATE, " m", required=True),
            node.bounded("yaw_deg", -MAX_YAW_DEG, MAX_YAW_DEG, " deg", 0.0))


def _parse_generator(node: _Node, control_period: float, period_line: Optional[int]
                     ) -> GeneratorOptions:
    d = GeneratorOptions()
    for key, (low, high) in GENERATOR_RANGES.items():
        unit = "" if key == "com_feedback" else (" m/s" if key == "damping" else " m")
        node.bounded(key, low, high, unit, getattr(d, key), low_open=key == "damping")
    opts = GeneratorOptions(
        collision_avoidance=node.boolean("collision_avoidance", d.collision_avoidance),
        joint_limits=node.boolean("joint_limits", d.joint_limits),
        swing_planner=node.choice("swing_planner", SWING_PLANNERS, d.swing_planner),
        landing_modification=node.boolean("landing_modification", d.landing_modification),
        soft_waist_height=node.boolean("soft_waist_height", d.soft_waist_height),
        safety_distance=node.number("safety_distance", d.safety_distance),
        interaction_distance=node.number("interaction_distance", d.interaction_distance),
        damping=node.number("damping", d.damping),
        foot_margin=node.number("foot_margin", d.foot_margin),
        com_feedback=node.number("com_feedback", d.com_feedback),
        landing_prediction=node.boolean("landing_prediction", d.landing_prediction),
    )
    if opts.safety_distance < 0.0:
        raise node.err("safety_distance", f"must be non-negative, got {opts.safety_distance!r} m")
    if opts.interaction_distance <= opts.safety_distance:
        raise node.err("interaction_distance",
                       f"must be greater than safety_distance ({opts.safety_distance!r} m), "
                       f"got {opts.interaction_distance!r} m")
    if opts.damping <= 0.0:
        raise node.err("damping", f"must be positive, got {opts.damping!r} m/s")
    if opts.foot_margin < 0.0:
        raise node.err("foot_margin", f"must be non-negative, got {opts.foot_margin!r} m")
    if not 0.0 <= opts.com_feedback <= 2.0:
        raise node.err("com_feedback", f"must be between 0 and 2, got {opts.com_feedback!r}")
    # The discrete sphere damper must not overshoot d_s in one cycle (solver/leg_qp.hpp): name
    # the key the user wrote (damping, the distances, or else the control period).
    room = opts.interaction_distance - opts.safety_distance
    if control_period * opts.damping > room:
        rule = (f"control_period * damping ({control_period:g} s * {opts.damping:g} m/s) must not "
                f"exceed interaction_distance - safety_distance ({room:g} m)")
        for key in ("damping", "interaction_distance", "safety_distance"):
            if node.has(key):
                raise node.err(key, rule)
        raise ScenarioError("control_period", rule, period_line)
    return opts


def _resolve_robot(node: _Node, base_dir: Optional[str]) -> Tuple[str, str]:
    given = node.raw("robot", required=True)
    if not isinstance(given, str) or not given.strip():
        raise node.err("robot", f"must name a bundled robot or a robot config file, got {_show(given)}")
    given = given.strip()
    looks_like_path = ("/" in given or os.sep in given or given.lower().endswith(_ROBOT_FILE_SUFFIXES))
    if not looks_like_path:
        return given, given
    path = os.path.expanduser(given)
    if not os.path.isabs(path):
        path = os.path.join(base_dir or os.getcwd(), path)
    path = os.path.abspath(path)
    if not os.path.isfile(path):
        what = "is not a regular file" if os.path.exists(path) else "does not exist"
        raise node.err("robot", f"the robot config file {path} {what}")
    return path, given


_TOP_KEYS = ("name", "robot", "control_period", "timing", "initial_double_support",
             "final_double_support", "start", "footsteps", "events", "generator", "expect_collision",
             "pushes")
_TIMING_KEYS = ("single_support", "double_support", "step_height")
_POSE_KEYS = ("x", "y", "yaw_deg")
_STEP_KEYS = ("side",) + _POSE_KEYS + _TIMING_KEYS
_EVENT_KEYS = ("time", "step") + _POSE_KEYS
_PUSH_KEYS = ("time", "fx", "fy", "duration")
_GENERATOR_KEYS = tuple(f.name for f in dataclasses.fields(GeneratorOptions))


def parse_scenario(data: Any, base_dir: Optional[str] = None, source: Optional[str] = None,
                   default_name: str = "scenario") -> Scenario:
    """Validates already-loaded YAML data (or the text of a file) and returns the Scenario.

    ``base_dir`` is the folder a relative ``robot`` path is resolved against (default: the
    current directory). Raises :class:`ScenarioError`.
    """
    if isinstance(data, str):
        data = _load_yaml(data)
    if data is None:
        raise ScenarioError("scenario", "the file is empty; expected keys robot and footsteps at least", 1)
    root = _Node(data, "", 1, _TOP_KEYS, "a mapping of scenario keys")

    name = root.text("name", default_name)
    robot, robot_given = _resolve_robot(root, base_dir)

    control_period = root.number("control_period", 0.005)
    if control_period <= 0.0:
        raise root.err("control_period", f"must be positive, got {control_period:.6g} s")
    root.bounded("control_period", *CONTROL_PERIOD_RANGE, " s", 0.005)

    timing = _parse_timing(root.child("timing", _TIMING_KEYS), control_period, TimingSpec())
    initial_ds = _duration(root, "initial_double_support", 1.0, control_period, 0.0, MAX_PHASE)
    final_ds = _duration(root, "final_double_support", 1.0, control_period, 0.0, MAX_PHASE)

    start = None
    if root.has("start"):
        start_node = root.child("start", SIDES)
        start = {}
        for side in SIDES:
            foot = start_node.child(side, _POSE_KEYS, required=True)
            start[side] = StanceSpec(*_parse_pose(foot))

    steps: List[StepSpec] = []
    items = root.items("footsteps", required=True)
    if not items:
        raise root.err("footsteps", "must list at least one footstep")
    if len(items) > MAX_FOOTSTEPS:
        raise root.err("footsteps", f"at most {MAX_FOOTSTEPS} footsteps, got {len(items)}")
    for i, (item, path, line) in enumerate(items):
        node = _Node(item, path, line, _STEP_KEYS)
        side = node.choice("side", SIDES, required=True)
        x, y, yaw_deg = _parse_pose(node)
        own = _parse_timing(node, control_period, timing)
        if steps and side == steps[-1].side:
            raise node.err("side", f"repeats the side of footsteps[{i - 1}] ({side}); "
                                   "consecutive footsteps must alternate sides")
        steps.append(StepSpec(i, side, x, y, yaw_deg, own.single_support, own.double_support,
                              own.step_height))

    generator = _parse_generator(root.child("generator", _GENERATOR_KEYS), control_period,
                                 root.key_line("control_period"))
    expect_collision = root.boolean("expect_collision", False)

    scenario = Scenario(expect_collision=expect_collision, name=name, robot=robot, control_period=control_period, timing=timing,
                        initial_double_support=initial_ds, final_double_support=final_ds,
                        start=start, footsteps=tuple(steps), events=(), generator=generator,
                        source=source, robot_given=robot_given)

    events: List[EventSpec] = []
    end = scenario.end_time
    if end > MAX_WALK:
        raise root.err("footsteps", f"the walk lasts {end:.6g} s; at most {MAX_WALK:g} s "
                                    "(1 hour) from the start to the end of the final double support")
    for k, (item, path, line) in enumerate(root.items("events")):
        node = _Node(item, path, line, _EVENT_KEYS)
        time = _time_in_walk(node, end)
        step = node.integer("step", required=True)
        if not 0 <= step < len(steps):
            raise node.err("step", f"no footstep {step}: footsteps has indices 0..{len(steps) - 1}")
        x, y, yaw_deg = _parse_pose(node)
        events.append(EventSpec(time, step, x, y, yaw_deg, k))
    events.sort(key=lambda e: (e.time, e.order))

    pushes: List[PushSpec] = []
    for k, (item, path, line) in enumerate(root.items("pushes")):
        node = _Node(item, path, line, _PUSH_KEYS)
        pushes.append(_parse_push(node, end, k))
    pushes.sort(key=lambda p: (p.time, p.order))

    return dataclasses.replace(scenario, events=tuple(events), pushes=tuple(pushes))


def _time_in_walk(node: "_Node", end: float) -> float:
    """The required ``time`` of an event or a push: from 0 to the end of the walk [s]."""
    time = node.number("time", required=True)
    if time < 0.0:
        raise node.err("time", f"must be non-negative, got {time:.6g} s")
    if time > end + _TIME_TOLERANCE:
        raise node.err("time", f"is after the end of the walk ({end:.6g} s), got {time:.6g} s")
    return time


def _parse_push(node: "_Node", end: float, order: int) -> PushSpec:
    time = _time_in_walk(node, end)
    fx = node.number("fx", required=True)
    fy = node.number("fy", required=True)
    if math.hypot(fx, fy) > MAX_PUSH_FORCE:
        raise node.err("fx", f"the force is at most {MAX_PUSH_FORCE:g} N, got {math.hypot(fx, fy):.6g} N")
    duration = node.number("duration", DEFAULT_PUSH_DURATION)
    if not 0.0 < duration <= MAX_PUSH_DURATION:
        raise node.err("duration", f"must be in (0, {MAX_PUSH_DURATION:g}] s, got {duration:.6g} s")
    return PushSpec(time, fx, fy, duration, order)


def parse_push(text: str, end: float = math.inf, order: int = 0) -> PushSpec:
    """A push from the CLI form ``TIME,FX,FY[,DURATION]`` (s, N, N, s; default duration 0.1 s),
    validated as the scenario's ``pushes:`` entries. Raises :class:`ScenarioError` naming --push."""
    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) not in (3, 4):
        raise ScenarioError("--push", f"expected TIME,FX,FY[,DURATION], got {text!r}")
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        raise ScenarioError("--push", f"expected numbers TIME,FX,FY[,DURATION], got {text!r}") from None
    if not all(math.isfinite(v) for v in vals):
        raise ScenarioError("--push", f"every value must be finite, got {text!r}")
    doc = dict(zip(_PUSH_KEYS, vals))
    try:
        return _parse_push(_Node(doc, "--push", None, _PUSH_KEYS), end, order)
    except ScenarioError as e:
        key = (e.key_path or "").rsplit(".", 1)[-1]
        raise ScenarioError("--push", f"{key}: {e.reason}" if key else e.reason) from None


def load_scenario(path: str) -> Scenario:
    """Reads and validates a scenario file. Raises :class:`ScenarioError` (one-line message)."""
    path = os.path.abspath(os.fspath(path))
    try:
        data = load_yaml_file(path)
    except YamlError as e:
        if e.line is None:
            raise ScenarioError(None, f"{cut(path, 100)}: {e.problem}") from None
        raise _yaml_refusal(e) from None
    stem = os.path.splitext(os.path.basename(path))[0]
    return parse_scenario(data, base_dir=os.path.dirname(path), source=path,
                          default_name=stem)
