"""Sweep specifications: a base scenario and the points to run from it.

A sweep file (YAML) names a base scenario and either a grid (every combination of the listed
values) or random samples (uniform, from a seed) over scenario quantities::

    name: hrp2like feasible stepping
    base: ../scenarios/sweep_left_step.yaml   # a scenario file (relative to this file) or a mapping
    step: 0                  # the footstep whose landing the landing_* parameters place
    grid:                    # last axis varies fastest
      landing_yaw_deg: {from: -60, to: 60, step: 15}
      landing_x: {from: -0.3, to: 0.5, step: 0.01}
      landing_y: [0.15, 0.19, 0.25]
    run:
      cycle_budget: 2000     # control cycles per point (default: its timeline + 10)
      timeout_s: 120         # wall time per point before its worker is killed (local engine)
      batch: 16              # points per task

or, instead of ``grid``::

    random: {samples: 1000, seed: 7, ranges: {landing_x: {low: -0.3, high: 0.5},
                                              robot: [hrp2like, talos]}}

Parameters (:data:`PARAMETERS`): ``landing_x``, ``landing_y`` [m], ``landing_yaw_deg`` [deg] of
footstep ``step`` *relative to the standing sole* (the sole of the other foot at the start of
that step: its last footstep before ``step``, else its start pose, else the robot's nominal
stance); ``single_support``, ``double_support`` [s] and ``step_height`` [m] of every footstep
(``timing`` and any per-step value); ``initial_double_support``, ``final_double_support`` [s];
``robot`` (a bundled name or a robot config path, relative to the sweep file).

Pushes and controllers make a *closed-loop* sweep: ``push_impulse`` [N s] or ``push_force`` [N],
``push_direction`` (a name of :data:`legmotion.survival.DIRECTIONS`, inward = toward the leg
standing at the push time) or ``push_direction_deg`` [deg, world: 0 = +x, 90 = +y],
``push_time``, ``push_duration`` [s] set the base scenario's first push (``pushes[0]``; what is
not swept keeps its value there); ``controller`` (any name
:func:`legmotion.closed_loop.run_closed_loop` accepts). Each point of such a sweep runs as
``legmotion simulate POINT.yaml --closed-loop --controller C`` would, plus the survival test of
:func:`legmotion.survival.survival`; the spec's ``closed_loop:`` mapping gives the controller
when it is not swept (default ``pass_through``, as ``simulate``) and ``noise`` (default true;
false: ``--no-noise``). ``closed_loop: {}`` runs a sweep of other parameters closed loop.

Anything invalid is refused by :func:`load_sweep_spec` with a :class:`SweepSpecError` whose
message starts with the path of the offending field (``grid.landing_x.step: ...``,
``base.footsteps[0].side: ...``).
"""
from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import os
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

__all__ = ["SweepSpecError", "SweepSpec", "Parameter", "PARAMETERS", "load_sweep_spec",
           "parse_sweep_spec", "MAX_POINTS"]

MAX_POINTS = 50_000_000
_TOP_KEYS = ("name", "base", "step", "grid", "random", "run", "closed_loop")
_CLOSED_LOOP_KEYS = ("controller", "noise")
_RUN_KEYS = ("cycle_budget", "timeout_s", "batch")
_RANDOM_KEYS = ("samples", "seed", "ranges")


class SweepSpecError(ValueError):
    """An invalid sweep specification; ``str()`` is one line starting with the field path."""

    def __init__(self, path: str, reason: str):
        self.path = path
        self.reason = reason
        super().__init__(f"{path}: {reason}" if path else reason)


@dataclass(frozen=True)
class Parameter:
    """A scenario quantity a sweep may vary."""
    name: str
    unit: str
    kind: str  # "landing", "timing", "phase", "robot", "push", "controller"
    minimum: Optional[float] = None  # values must be > minimum (exclusive) when set
    non_negative: bool = False
    text: bool = False
    doc: str = ""


PARAMETERS: Dict[str, Parameter] = {p.name: p for p in (
    Parameter("landing_x", "m", "landing", doc="landing x of the swept step in the standing sole's frame"),
    Parameter("landing_y", "m", "landing", doc="landing y of the swept step in the standing sole's frame"),
    Parameter("landing_yaw_deg", "deg", "landing", doc="landing yaw of the swept step relative to the standing sole"),
    Parameter("single_support", "s", "timing", minimum=0.0, doc="single support of every footstep"),
    Parameter("double_support", "s", "timing", minimum=0.0, doc="double support of every footstep"),
    Parameter("step_height", "m", "timing", non_negative=True, doc="swing height of every footstep"),
    Parameter("initial_double_support", "s", "phase", minimum=0.0, doc="standing before the first step"),
    Parameter("final_double_support", "s", "phase", minimum=0.0, doc="standing after the last step"),
    Parameter("robot", "", "robot", text=True, doc="bundled robot name or robot config path"),
    Parameter("push_impulse", "N s", "push", non_negative=True, doc="size of the first push (force = impulse / duration)"),
    Parameter("push_force", "N", "push", non_negative=True, doc="force of the first push"),
    Parameter("push_direction", "", "push", text=True,
              doc="direction of the first push by name (legmotion.survival.DIRECTIONS)"),
    Parameter("push_direction_deg", "deg", "push", doc="direction of the first push in the world (0 = +x, 90 = +y)"),
    Parameter("push_time", "s", "push", non_negative=True, doc="start of the first push"),
    Parameter("push_duration", "s", "push", minimum=0.0, doc="duration of the first push"),
    Parameter("controller", "", "controller", text=True,
              doc="controller between generator and servos (a name run_closed_loop accepts)"),
)}
#: Parameters that make a sweep closed loop.
CLOSED_LOOP_KINDS = ("push", "controller")
#: Pairs of parameters of which a sweep may vary one only.
EXCLUSIVE = (("push_impulse", "push_force"), ("push_direction", "push_direction_deg"))


def _show(value: Any) -> str:
    if isinstance(value, dict):
        return "a mapping"
    if isinstance(value, list):
        return "a list"
    if value is None:
        return "nothing (null)"
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _join(path: str, key: Any) -> str:
    if isinstance(key, int):
        return f"{path}[{key}]"
    return f"{path}.{key}" if path else str(key)


def _mapping(value: Any, path: str, allowed: Sequence[str], required: Sequence[str] = ()) -> dict:
    if not isinstance(value, dict):
        raise SweepSpecError(path or "spec", f"must be a mapping, got {_show(value)}")
    for key in value:
        if key not in allowed:
            raise SweepSpecError(_join(path, key), f"unknown key (expected one of {', '.join(allowed)})")
    for key in required:
        if value.get(key) is None:
            raise SweepSpecError(_join(path, key), "missing (required)")
    return value


def _number(value: Any, path: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SweepSpecError(path, f"must be a number, got {_show(value)}")
    value = float(value)
    if not math.isfinite(value):
        raise SweepSpecError(path, f"must be a finite number, got {value!r}")
    return value


def _integer(value: Any, path: str, minimum: int) -> int:
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, int):
        raise SweepSpecError(path, f"must be an integer, got {_show(value)}")
    if value < minimum:
        raise SweepSpecError(path, f"must be at least {minimum}, got {value}")
    return value


def _parameter(name: Any, path: str) -> Parameter:
    if name not in PARAMETERS:
        raise SweepSpecError(path, f"unknown parameter (expected one of {', '.join(PARAMETERS)})")
    return PARAMETERS[name]


def _check_value(p: Parameter, value: Any, path: str) -> Any:
    if p.text:
        what = {"robot": "a robot name or config path", "controller": "a controller name"}.get(
            p.name, "a direction name")
        if not isinstance(value, str) or not value:
            raise SweepSpecError(path, f"must be {what}, got {_show(value)}")
        if p.name == "push_direction":
            from legmotion.survival import DIRECTIONS
            if value not in DIRECTIONS:
                raise SweepSpecError(path, f"unknown direction {value!r} (expected one of "
                                           f"{', '.join(DIRECTIONS)})")
        return value
    v = _number(value, path)
    if p.minimum is not None and v <= p.minimum:
        raise SweepSpecError(path, f"must be positive, got {v!r} {p.unit}")
    if p.non_negative and v < 0.0:
        raise SweepSpecError(path, f"must be non-negative, got {v!r} {p.unit}")
    return v


def _axis_values(p: Parameter, value: Any, path: str) -> List[Any]:
    """A grid axis: a list of values, or {from, to, step} (both ends included when on the grid)."""
    if isinstance(value, list):
        if not value:
            raise SweepSpecError(path, "must list at least one value")
        out = [_check_value(p, v, _join(path, i)) for i, v in enumerate(value)]
        if len(set(out)) != len(out):
            raise SweepSpecError(path, "lists a value twice")
        return out
    if isinstance(value, dict) and not p.text:
        _mapping(value, path, ("from", "to", "step"), ("from", "to", "step"))
        lo = _number(value["from"], _join(path, "from"))
        hi = _number(value["to"], _join(path, "to"))
        st = _number(value["step"], _join(path, "step"))
        if st <= 0.0:
            raise SweepSpecError(_join(path, "step"), f"must be positive, got {st!r}")
        if hi < lo:
            raise SweepSpecError(_join(path, "to"), f"must be at least from ({lo!r}), got {hi!r}")
        n = int(math.floor((hi - lo) / st + 1e-9)) + 1
        if n > MAX_POINTS:
            raise SweepSpecError(path, f"has {n} values, more than {MAX_POINTS}")
        # Values computed as from + i*step, rounded to 12 decimals so that 0.1-style steps give
        # the numbers a user would write (and the same ones on every machine).
        out = [round(lo + i * st, 12) for i in range(n)]
        return [_check_value(p, v, _join(path, "from") if i == 0 else _join(path, "to"))
                for i, v in enumerate(out)]
    what = "a list of values" if p.text else "a list of values or {from, to, step}"
    raise SweepSpecError(path, f"must be {what}, got {_show(value)}")


@dataclass(frozen=True)
class RandomRange:
    name: str
    low: Optional[float] = None
    high: Optional[float] = None
    choices: Optional[Tuple[Any, ...]] = None


def _random_range(p: Parameter, value: Any, path: str) -> RandomRange:
    if isinstance(value, list):
        if not value:
            raise SweepSpecError(path, "must list at least one value")
        return RandomRange(p.name, choices=tuple(_check_value(p, v, _join(path, i))
                                                 for i, v in enumerate(value)))
    if isinstance(value, dict) and not p.text:
        _mapping(value, path, ("low", "high"), ("low", "high"))
        lo = _check_value(p, value["low"], _join(path, "low"))
        hi = _check_value(p, value["high"], _join(path, "high"))
        if hi < lo:
            raise SweepSpecError(_join(path, "high"), f"must be at least low ({lo!r}), got {hi!r}")
        return RandomRange(p.name, low=lo, high=hi)
    what = "a list of choices" if p.text else "{low, high} or a list of choices"
    raise SweepSpecError(path, f"must be {what}, got {_show(value)}")


@dataclass(frozen=True)
class RunSettings:
    cycle_budget: Optional[int] = None  # control cycles per point; None: the timeline + 10
    timeout_s: float = 600.0  # wall time of one point before its worker is killed
    batch: int = 16  # points per task


@dataclass(frozen=True)
class ClosedLoopOptions:
    """How the points of a closed-loop sweep run (``closed_loop:`` of the spec)."""
    controller: str = "pass_through"  # when ``controller`` is not swept (simulate's default)
    noise: bool = True  # False: exact sensor readings (simulate --no-noise)


@dataclass
class SweepSpec:
    """A validated sweep: the base scenario (as its YAML mapping) and the points to run."""
    name: str
    base: Dict[str, Any]
    base_dir: str  # relative paths in the base scenario and robot values resolve against this
    step: int
    mode: str  # "grid" or "random"
    axes: List[Tuple[str, List[Any]]]  # grid axes in spec order (random: empty)
    ranges: List[RandomRange] = field(default_factory=list)
    samples: int = 0
    seed: int = 0
    run: RunSettings = field(default_factory=RunSettings)
    source: Optional[str] = None
    #: Closed-loop sweeps (pushes, controllers): how the points run; None: open loop.
    closed_loop: Optional[ClosedLoopOptions] = None
    _columns: Optional[Dict[str, np.ndarray]] = field(default=None, repr=False)

    # -- points ------------------------------------------------------------------------------

    @property
    def parameters(self) -> List[str]:
        """Names of the varied parameters, in table order."""
        if self.mode == "grid":
            return [name for name, _ in self.axes]
        return [r.name for r in self.ranges]

    def __len__(self) -> int:
        if self.mode == "grid":
            return int(np.prod([len(v) for _, v in self.axes], dtype=np.int64))
        return self.samples

    def columns(self) -> Dict[str, np.ndarray]:
        """The parameter values of every point (point i is row i)."""
        if self._columns is None:
            self._columns = self._expand()
        return self._columns

    def _expand(self) -> Dict[str, np.ndarray]:
        n = len(self)
        cols: Dict[str, np.ndarray] = {}
        if self.mode == "grid":
            sizes = [len(v) for _, v in self.axes]
            idx = np.indices(sizes).reshape(len(sizes), -1) if sizes else np.zeros((0, 1), int)
            for k, (name, values) in enumerate(self.axes):
                arr = np.array(values, dtype=object if PARAMETERS[name].text else float)
                cols[name] = arr[idx[k]]
            return cols
        # Random: one generator, parameters drawn in spec order, so the points depend on the
        # seed and the spec alone (never on the engine or the number of workers).
        rng = np.random.default_rng(self.seed)
        for r in self.ranges:
            if r.choices is not None:
                pick = rng.integers(0, len(r.choices), size=n)
                arr = np.array(r.choices, dtype=object if PARAMETERS[r.name].text else float)
                cols[r.name] = arr[pick]
            else:
                cols[r.name] = rng.uniform(r.low, r.high, size=n)
        return cols

    def point(self, i: int) -> Dict[str, Any]:
        """Parameter values of point i."""
        cols = self.columns()
        out = {}
        for name, arr in cols.items():
            v = arr[i]
            out[name] = v if isinstance(v, str) else float(v)
        return out

    # -- identity ----------------------------------------------------------------------------

    def definition(self) -> Dict[str, Any]:
        """Everything that decides the points and their results (not how they are scheduled)."""
        return {"name": self.name, "base": self.base, "base_dir": self.base_dir, "step": self.step,
                "mode": self.mode, "axes": [[n, list(v)] for n, v in self.axes],
                "ranges": [[r.name, r.low, r.high, list(r.choices) if r.choices else None]
                           for r in self.ranges],
                "samples": self.samples, "seed": self.seed,
                "cycle_budget": self.run.cycle_budget,
                **({"closed_loop": {"controller": self.closed_loop.controller,
                                    "noise": self.closed_loop.noise}}
                   if self.closed_loop is not None else {})}

    def digest(self) -> str:
        text = json.dumps(self.definition(), sort_keys=True, default=str)
        return hashlib.sha256(text.encode("utf-8")).hexdigest()

    @property
    def is_closed_loop(self) -> bool:
        return self.closed_loop is not None

    def is_push_sweep(self) -> bool:
        return any(PARAMETERS[n].kind == "push" for n in self.parameters)

    def is_landing_grid(self) -> bool:
        names = self.parameters
        return self.mode == "grid" and "landing_x" in names and "landing_y" in names

    # -- scenarios of points -----------------------------------------------------------------

    def scenario_mapping(self, params: Dict[str, Any], standing: Optional[Tuple[float, float, float]] = None
                         ) -> Dict[str, Any]:
        """The scenario (as a YAML mapping) of a point with these parameter values.

        ``standing`` is the world pose (x, y, yaw [rad]) of the standing sole of the swept step
        when the base scenario does not give it (no ``start``: the robot's nominal stance).
        """
        return apply_parameters(self.base, self.step, params, self.base_dir, standing)


def standing_sole(base: Dict[str, Any], step: int) -> Tuple[str, Optional[Tuple[float, float, float]]]:
    """(side of the standing foot, its given world pose (x, y, yaw [rad]) or None when it stands
    where the robot's nominal stance puts it)."""
    steps = base["footsteps"]
    side = steps[step]["side"]
    other = "right" if side == "left" else "left"
    for s in reversed(steps[:step]):
        if s.get("side") == other:
            return other, (float(s.get("x", 0.0)), float(s.get("y", 0.0)),
                           math.radians(float(s.get("yaw_deg", 0.0))))
    start = base.get("start")
    if start:
        p = start[other]
        return other, (float(p.get("x", 0.0)), float(p.get("y", 0.0)),
                       math.radians(float(p.get("yaw_deg", 0.0))))
    return other, None


def apply_parameters(base: Dict[str, Any], step: int, params: Dict[str, Any], base_dir: str,
                     standing: Optional[Tuple[float, float, float]] = None) -> Dict[str, Any]:
    """A copy of the base scenario mapping with the parameter values applied."""
    sc = copy.deepcopy(base)
    steps = sc["footsteps"]
    for name, value in params.items():
        p = PARAMETERS[name]
        if p.kind == "timing":
            timing = dict(sc.get("timing") or {})
            timing[name] = value
            sc["timing"] = timing
            for s in steps:
                s.pop(name, None)
        elif p.kind == "phase":
            sc[name] = value
        elif p.kind == "robot":
            sc["robot"] = resolve_robot(value, base_dir)
    if any(PARAMETERS[n].kind == "push" for n in params):
        _apply_push(sc, params, base_dir)
    if any(PARAMETERS[n].kind == "landing" for n in params):
        _, pose = standing_sole(sc, step)
        pose = pose if pose is not None else standing
        if pose is None:
            raise ValueError("the standing sole's pose is needed (the base scenario has no start)")
        target = steps[step]
        rel = relative_pose(pose, (float(target.get("x", 0.0)), float(target.get("y", 0.0)),
                                   math.radians(float(target.get("yaw_deg", 0.0)))))
        rx = params.get("landing_x", rel[0])
        ry = params.get("landing_y", rel[1])
        ryaw = math.radians(params["landing_yaw_deg"]) if "landing_yaw_deg" in params else rel[2]
        wx, wy, wyaw = compose_pose(pose, (rx, ry, ryaw))
        target["x"], target["y"] = wx, wy
        target["yaw_deg"] = math.degrees(wyaw) if "landing_yaw_deg" not in params else \
            math.degrees(pose[2]) + params["landing_yaw_deg"]
    return sc


def _apply_push(sc: Dict[str, Any], params: Dict[str, Any], base_dir: str) -> None:
    """Sets the first push of ``sc`` (a scenario mapping, the other parameters applied) from the
    push parameters; what is not swept keeps the base push's value. A named direction is
    resolved as :func:`legmotion.survival.push_trial` does (inward = toward the leg standing at
    the push time), the force as impulse / duration, its components as ``f * d``."""
    from legmotion.scenario import DEFAULT_PUSH_DURATION
    pushes = list(sc.get("pushes") or [])
    first = dict(pushes[0]) if pushes else {}
    t = float(params.get("push_time", first.get("time", math.nan)))
    dur = float(params.get("push_duration", first.get("duration", DEFAULT_PUSH_DURATION)))
    bfx, bfy = float(first.get("fx", 0.0)), float(first.get("fy", 0.0))
    if "push_force" in params:
        f = float(params["push_force"])
    elif "push_impulse" in params:
        f = float(params["push_impulse"]) / dur
    else:
        f = math.hypot(bfx, bfy)
    if "push_direction" in params:
        from legmotion.survival import push_direction
        d = push_direction(params["push_direction"], swinging_at(sc, t, base_dir) or "right")
    elif "push_direction_deg" in params:
        a = math.radians(float(params["push_direction_deg"]))
        d = (math.cos(a), math.sin(a))
    else:
        n = math.hypot(bfx, bfy)
        d = (bfx / n, bfy / n) if n > 0.0 else (1.0, 0.0)
    push = {"time": t, "fx": float(f * d[0]), "fy": float(f * d[1]), "duration": dur}
    sc["pushes"] = [push] + pushes[1:]


def swinging_at(sc: Dict[str, Any], t: float, base_dir: str) -> Optional[str]:
    """The foot that swings at time ``t`` in the scenario mapping ``sc`` (None: double support)."""
    from legmotion.scenario import parse_scenario
    m = {k: v for k, v in sc.items() if k != "pushes"}
    s = parse_scenario(copy.deepcopy(m), base_dir=base_dir)
    for i, f in enumerate(s.footsteps):
        t0 = s.step_start(i)
        if t0 <= t < t0 + f.single_support:
            return f.side
    return None


def resolve_robot(value: str, base_dir: str) -> str:
    """A robot value: bundled names stay, file paths become absolute (against base_dir)."""
    if os.sep in value or value.endswith((".yaml", ".yml", ".json")):
        return os.path.normpath(os.path.join(base_dir, value))
    return value


def relative_pose(frame: Tuple[float, float, float], pose: Tuple[float, float, float]
                  ) -> Tuple[float, float, float]:
    """pose expressed in frame (both (x, y, yaw [rad]) in the world)."""
    c, s = math.cos(frame[2]), math.sin(frame[2])
    dx, dy = pose[0] - frame[0], pose[1] - frame[1]
    dyaw = math.atan2(math.sin(pose[2] - frame[2]), math.cos(pose[2] - frame[2]))
    return (c * dx + s * dy, -s * dx + c * dy, dyaw)


def compose_pose(frame: Tuple[float, float, float], rel: Tuple[float, float, float]
                 ) -> Tuple[float, float, float]:
    """rel (in frame) expressed in the world."""
    c, s = math.cos(frame[2]), math.sin(frame[2])
    return (frame[0] + c * rel[0] - s * rel[1], frame[1] + s * rel[0] + c * rel[1], frame[2] + rel[2])


# ---------------------------------------------------------------------------------------------
# Loading


def _read_yaml(path: str, field: str, what: str) -> Any:
    """A YAML file through the loader of scenarios and robot configs (legmotion.yaml_io: at
    most 1 MB, bounded nesting and aliases, YAML 1.2, duplicate keys refused)."""
    from legmotion import yaml_io

    try:
        data = yaml_io.load_yaml_file(path)
    except yaml_io.YamlError as e:
        raise SweepSpecError(field, yaml_io.cut(f"{what}: {e}")) from None
    dup = yaml_io.first_duplicate(data)
    if dup:
        raise SweepSpecError(field, yaml_io.cut(f"{what}: {dup[0]}: duplicate key (line {dup[1]})"))
    return data


def _load_base(value: Any, spec_dir: str) -> Tuple[Dict[str, Any], str, str]:
    """(scenario mapping, folder its relative paths resolve against, its name)."""
    if isinstance(value, str):
        path = os.path.normpath(os.path.join(spec_dir, value))
        data = _read_yaml(path, "base", f"the scenario {path}")
        if not isinstance(data, dict):
            raise SweepSpecError("base", f"{path} must hold a scenario mapping")
        return data, os.path.dirname(path), os.path.splitext(os.path.basename(path))[0]
    if isinstance(value, dict):
        return copy.deepcopy(value), spec_dir, "sweep point"
    raise SweepSpecError("base", f"must be a scenario file path or a scenario mapping, got {_show(value)}")


def _validate_scenario(mapping: Dict[str, Any], base_dir: str, path: str) -> Any:
    from legmotion.scenario import ScenarioError, parse_scenario
    try:
        return parse_scenario(copy.deepcopy(mapping), base_dir=base_dir)
    except ScenarioError as e:
        key = getattr(e, "key_path", None)
        reason = getattr(e, "reason", str(e))
        raise SweepSpecError(_join(path, key) if key else path, reason) from None


def parse_sweep_spec(data: Any, spec_dir: str = ".", source: Optional[str] = None,
                     default_name: str = "sweep") -> SweepSpec:
    """Validates loaded YAML data; raises SweepSpecError naming the field."""
    if data is None:
        raise SweepSpecError("spec", "is empty; expected keys base and grid (or random)")
    _mapping(data, "", _TOP_KEYS, ("base",))
    name = data.get("name", default_name)
    if not isinstance(name, (str, int, float)) or isinstance(name, bool):
        raise SweepSpecError("name", f"must be text, got {_show(name)}")
    spec_dir = os.path.abspath(spec_dir)
    base, base_dir, _ = _load_base(data["base"], spec_dir)
    scenario = _validate_scenario(base, base_dir, "base")

    step = _integer(data.get("step", 0), "step", 0)
    if step >= len(scenario.footsteps):
        raise SweepSpecError("step", f"no footstep {step}: the base scenario has footsteps "
                                     f"0..{len(scenario.footsteps) - 1}")

    has_grid, has_random = data.get("grid") is not None, data.get("random") is not None
    if has_grid == has_random:
        raise SweepSpecError("grid", "give exactly one of grid and random" if has_grid
                             else "missing: give a grid or random samples")
    axes: List[Tuple[str, List[Any]]] = []
    ranges: List[RandomRange] = []
    samples = seed = 0
    if has_grid:
        grid = _mapping(data["grid"], "grid", tuple(data["grid"]) if isinstance(data["grid"], dict) else ())
        if not grid:
            raise SweepSpecError("grid", "must name at least one parameter")
        total = 1
        for key, value in grid.items():
            p = _parameter(key, _join("grid", key))
            axes.append((p.name, _axis_values(p, value, _join("grid", key))))
            total *= len(axes[-1][1])
        if total > MAX_POINTS:
            raise SweepSpecError("grid", f"has {total} points, more than {MAX_POINTS}")
    else:
        rnd = _mapping(data["random"], "random", _RANDOM_KEYS, ("samples", "ranges"))
        samples = _integer(rnd["samples"], "random.samples", 1)
        if samples > MAX_POINTS:
            raise SweepSpecError("random.samples", f"at most {MAX_POINTS}, got {samples}")
        seed = _integer(rnd.get("seed", 0), "random.seed", 0)
        rr = rnd["ranges"]
        _mapping(rr, "random.ranges", tuple(rr) if isinstance(rr, dict) else ())
        if not rr:
            raise SweepSpecError("random.ranges", "must name at least one parameter")
        for key, value in rr.items():
            p = _parameter(key, _join("random.ranges", key))
            ranges.append(_random_range(p, value, _join("random.ranges", key)))

    names = [n for n, _ in axes] + [r.name for r in ranges]
    section = "grid" if has_grid else "random.ranges"
    for a, b in EXCLUSIVE:
        if a in names and b in names:
            raise SweepSpecError(_join(section, b), f"give {a} or {b}, not both")
    closed = None
    if data.get("closed_loop") is not None or any(PARAMETERS[n].kind in CLOSED_LOOP_KINDS for n in names):
        cl = _mapping(data.get("closed_loop") or {}, "closed_loop", _CLOSED_LOOP_KEYS)
        ctrl = cl.get("controller", ClosedLoopOptions.controller)
        if not isinstance(ctrl, str) or not ctrl:
            raise SweepSpecError("closed_loop.controller", f"must be a controller name, got {_show(ctrl)}")
        noise = cl.get("noise", True)
        if not isinstance(noise, bool):
            raise SweepSpecError("closed_loop.noise", f"must be true or false, got {_show(noise)}")
        closed = ClosedLoopOptions(controller=ctrl, noise=noise)
    if any(PARAMETERS[n].kind == "push" for n in names) and not scenario.pushes:
        missing = [g for g in (("push_time",), ("push_impulse", "push_force"),
                               ("push_direction", "push_direction_deg")) if not set(g) & set(names)]
        if missing:
            raise SweepSpecError(_join(section, missing[0][0]),
                                 "missing: the base scenario has no pushes, so the sweep gives the "
                                 "push's time, size (push_impulse or push_force) and direction "
                                 "(push_direction or push_direction_deg)")

    run_map = _mapping(data.get("run") or {}, "run", _RUN_KEYS)
    budget = run_map.get("cycle_budget")
    run = RunSettings(
        cycle_budget=None if budget is None else _integer(budget, "run.cycle_budget", 1),
        timeout_s=_number(run_map.get("timeout_s", RunSettings.timeout_s), "run.timeout_s"),
        batch=_integer(run_map.get("batch", RunSettings.batch), "run.batch", 1))
    if run.timeout_s <= 0.0:
        raise SweepSpecError("run.timeout_s", f"must be positive, got {run.timeout_s!r} s")

    spec = SweepSpec(name=str(name), base=base, base_dir=base_dir, step=step,
                     mode="grid" if has_grid else "random", axes=axes, ranges=ranges,
                     samples=samples, seed=seed, run=run, source=source, closed_loop=closed)
    _validate_values(spec)
    _validate_closed_loop(spec)
    return spec


def _validate_values(spec: SweepSpec) -> None:
    """Each value of each parameter applied alone to the base scenario must be a valid scenario
    (a refused point is recorded as such at run time, but a refused axis value is a spec error)."""
    if spec.mode == "grid":
        per_param = [(name, values, f"grid.{name}") for name, values in spec.axes]
    else:
        per_param = [(r.name, list(r.choices) if r.choices else [r.low, r.high], f"random.ranges.{r.name}")
                     for r in spec.ranges]
    for name, values, path in per_param:
        p = PARAMETERS[name]
        if p.kind == "landing":
            continue  # any landing is a valid request (what the generator makes of it is the result)
        if p.kind == "controller":
            for i, v in enumerate(values):
                _check_controller(spec, v, _join(path, i))
            continue
        if p.kind == "robot":
            from legmotion.robot_config import load_robot_config
            for i, v in enumerate(values):
                try:
                    load_robot_config(resolve_robot(v, spec.base_dir))
                except Exception as e:  # noqa: BLE001 - any problem refuses the value
                    raise SweepSpecError(_join(path, i), f"cannot load robot {v!r}: "
                                                         f"{' '.join(str(e).split())}") from None
            continue
        # a push value is applied with the first value of every other push parameter (a push
        # of a base without pushes needs them all)
        others = {n: vs[0] for n, vs, _ in per_param if n != name and PARAMETERS[n].kind == "push"} \
            if p.kind == "push" else {}
        for i, v in enumerate(values[:1] + values[-1:] if len(values) > 2 else values):
            try:
                mapping = apply_parameters(spec.base, spec.step, {**others, name: v}, spec.base_dir)
            except Exception as e:  # noqa: BLE001 - e.g. the timing of the swing refused
                raise SweepSpecError(path, f"value {v!r} makes the scenario invalid "
                                           f"({' '.join(str(e).split())})") from None
            try:
                _validate_scenario(mapping, spec.base_dir, "base")
            except SweepSpecError as e:
                blame = _push_blame(e.path, [n for n, _, _ in per_param]) if p.kind == "push" else None
                if blame is not None and blame != name:
                    bpath = next(bp for n, _, bp in per_param if n == blame)
                    raise SweepSpecError(bpath, f"value {others[blame]!r} makes the scenario "
                                                f"invalid ({e})") from None
                raise SweepSpecError(path, f"value {v!r} makes the scenario invalid ({e})") from None


def _push_blame(key: str, swept: List[str]) -> Optional[str]:
    """The swept push parameter that sets the push field ``key`` names (base.pushes[0].time...)."""
    if not key.startswith("base.pushes[0]."):
        return None
    field = key.rsplit(".", 1)[-1]
    names = {"time": ("push_time",), "duration": ("push_duration",),
             "fx": ("push_impulse", "push_force"), "fy": ("push_impulse", "push_force")}.get(field, ())
    return next((n for n in names if n in swept), None)


def _validate_closed_loop(spec: SweepSpec) -> None:
    if spec.closed_loop is not None and "controller" not in spec.parameters:
        _check_controller(spec, spec.closed_loop.controller, "closed_loop.controller")


def _check_controller(spec: SweepSpec, name: str, path: str) -> None:
    """Refuses a controller name :func:`legmotion.closed_loop.run_closed_loop` does not accept:
    it is asked to run the base scenario (without pushes) for one control cycle (about 40 ms),
    so that any name it takes (a controller added later too) passes."""
    from legmotion.closed_loop import ClosedLoopSettings, run_closed_loop
    from legmotion.scenario import parse_scenario
    m = {k: v for k, v in copy.deepcopy(spec.base).items() if k != "pushes"}
    sc = parse_scenario(m, base_dir=spec.base_dir)
    try:
        run_closed_loop(sc, None, controller=name,
                        settings=ClosedLoopSettings(duration=sc.control_period, calibration_time=0.0))
    except ValueError as e:
        raise SweepSpecError(path, " ".join(str(e).split())) from None


def load_sweep_spec(path: str) -> SweepSpec:
    """Reads and validates a sweep file. Raises SweepSpecError (one line naming the field)."""
    path = os.path.abspath(os.fspath(path))
    data = _read_yaml(path, "", f"{path}")
    stem = os.path.splitext(os.path.basename(path))[0]
    return parse_sweep_spec(data, os.path.dirname(path), source=path, default_name=stem)
