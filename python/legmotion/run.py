"""Runs a scenario through the pattern generator into a run folder.

``run_scenario(scenario, out_dir)`` refuses bad input before anything runs
(:func:`prepare_run`: scenario, robot config, generator settings, start stance; a
:class:`~legmotion.scenario.ScenarioError` naming the key), then drives ``PatternGenerator`` one
control cycle at a time, applying the scenario's events at the first cycle whose time >= the
event time (``change_footstep``), and hands every cycle to a
:class:`~legmotion.recorder.RunRecorder`, which writes the run folder of
``shared/spec/output-format.md`` with its verdict. Files live in :mod:`legmotion.run_folder`.
"""
from __future__ import annotations

import math
import sys
import time as _time
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np
import pinocchio as pin

from legmotion.multibody_zmp import MultibodyModel
from legmotion.recorder import RunRecorder, RunResult, side_name, trajectory_columns
from legmotion.run_folder import RunFolderError
from legmotion.scenario import Scenario, ScenarioError, load_scenario

__all__ = ["RunResult", "PreparedRun", "LoadedRobot", "load_robot", "prepare_run", "run_scenario",
           "execute_run", "drive", "trajectory_columns", "CYCLE_BUDGET_FAILURE"]

_CHANGE_NAMES = {"Applied": "applied", "Frozen": "frozen", "AlreadyLanded": "already_landed"}
# Generator settings fields -> scenario keys, to name the key when the generator refuses one.
_SETTING_KEYS = {"control_period": "control_period", "minkowski_planner": "generator.swing_planner",
                 "start": "start"}
# Derived from control_period (no scenario key of their own): name the key the file holds.
_SETTING_KEYS.update(joint_damping="control_period", task_gain="control_period",
                     preview_horizon="control_period")


def _enum_name(value: Any) -> str:
    name = getattr(value, "name", None)
    return str(name) if name is not None else str(value)


def _refused(key: str, error: BaseException) -> ScenarioError:
    text = " ".join(str(error).split()) or type(error).__name__
    if text.startswith(f"{key}: "):
        return ScenarioError(key, text[len(key) + 2:])
    return ScenarioError(key, text)


def _core():
    from legmotion import _core as core
    return core


def default_generator_class():
    """The compiled pattern generator (tests may replace this function)."""
    return _core().PatternGenerator


# ---------------------------------------------------------------------------------------------
# Preparation: everything that can refuse the input


@dataclass
class LoadedRobot:
    """A robot ready for walks: its config and description (:func:`load_robot_config`), the
    multi-body model, and the compiled models every generator of it is built on
    (``RobotModels``: the URDF parsed once, not per walk). ``legmotion run`` loads one per walk;
    a sweep worker loads each robot once and reuses it for every point (the walk is the same
    either way: tests/cpp/model/test_robot_models.cpp, tests/python/test_sweep.py)."""
    config: Any
    info: Dict[str, Any]
    multibody: MultibodyModel
    models: Any  # legmotion._core.RobotModels
    _nominal: Optional[Dict[str, Tuple[float, float, float]]] = None

    @property
    def nominal(self) -> Dict[str, Tuple[float, float, float]]:
        """The half-sitting stance (:func:`nominal_stance`), computed once."""
        if self._nominal is None:
            self._nominal = nominal_stance(self.config, self.info, self.multibody)
        return self._nominal


def load_robot(name: str, robot=None) -> LoadedRobot:
    """Loads the robot ``name`` (or the ``(config, info)`` given as ``robot``) and builds its
    models; raises ScenarioError('robot', ...) for anything refused."""
    core = _core()
    if robot is None:
        try:
            from legmotion.robot_config import load_robot_config
            robot = load_robot_config(name)
        except ScenarioError:
            raise
        except Exception as e:  # any problem with the robot config refuses the scenario
            raise _refused("robot", e) from None
    config, info = robot
    try:
        multibody = MultibodyModel.from_robot_info(info)
    except Exception as e:
        raise _refused("robot", e) from None
    try:
        models = core.RobotModels(config)
    except Exception as e:
        raise _refused("robot", e) from None
    return LoadedRobot(config, info, multibody, models)


@dataclass
class PreparedRun:
    scenario: Scenario
    robot_config: Any
    robot_info: Dict[str, Any]
    settings: Any
    start: Dict[str, Any]  # {"left": Pose2, "right": Pose2}
    generator: Any
    multibody: MultibodyModel
    settings_used: Dict[str, Any]


def _settings_from(scenario: Scenario, core) -> Any:
    s = core.GeneratorSettings()
    g = scenario.generator
    s.control_period = scenario.control_period
    s.collision_avoidance = g.collision_avoidance
    s.joint_limits = g.joint_limits
    s.minkowski_planner = g.swing_planner == "minkowski"
    s.landing_modification = g.landing_modification
    s.soft_waist_height = g.soft_waist_height
    s.safety_distance = g.safety_distance
    s.interaction_distance = g.interaction_distance
    s.damping = g.damping
    s.foot_margin = g.foot_margin
    s.com_feedback = g.com_feedback
    s.landing_prediction = g.landing_prediction
    return s


def _settings_dict(settings) -> Dict[str, Any]:
    """Every plain field of the generator settings, as used."""
    out = {}
    for name in sorted(dir(settings)):
        if name.startswith("_"):
            continue
        value = getattr(settings, name)
        if isinstance(value, bool):
            out[name] = value
        elif isinstance(value, (int, float)):
            out[name] = float(value)
    return out


def _settings_error(error: BaseException) -> ScenarioError:
    text = " ".join(str(error).split())
    fld, sep, what = text.partition(": ")
    if sep and fld in _SETTING_KEYS:
        return ScenarioError(_SETTING_KEYS[fld], what)
    if sep and fld.isidentifier():
        return ScenarioError(f"generator.{fld}", what)
    return ScenarioError("generator", text)


def nominal_stance(robot_config, info: Dict[str, Any], multibody: MultibodyModel):
    """Sole poses (x, y, yaw) of the half-sitting posture, centred on the origin."""
    names = info["joint_names"]
    q = np.asarray(getattr(robot_config, "half_sitting", np.zeros(len(names))), dtype=float)
    if q.shape != (len(names),):
        q = np.zeros(len(names))
    qs = multibody.configurations(np.eye(4)[None], q[None])
    soles = info["sole_frames"]
    pin.framesForwardKinematics(multibody.model, multibody.data, qs[0])
    poses = {}
    for side in ("left", "right"):
        M = multibody.data.oMf[multibody.model.getFrameId(soles[side])]
        poses[side] = (float(M.translation[0]), float(M.translation[1]),
                       math.atan2(M.rotation[1, 0], M.rotation[0, 0]))
    mx = (poses["left"][0] + poses["right"][0]) / 2.0
    my = (poses["left"][1] + poses["right"][1]) / 2.0
    return {s: (p[0] - mx, p[1] - my, p[2]) for s, p in poses.items()}


def prepare_run(scenario: Scenario, robot=None, generator_class: Optional[Callable] = None,
                loaded: Optional[LoadedRobot] = None) -> PreparedRun:
    """Loads the robot, builds the settings and the generator and adds the footsteps.

    Raises ScenarioError naming the scenario key for anything refused. ``robot`` overrides the
    robot config as ``(config, info)``; ``loaded`` gives the robot already loaded
    (:func:`load_robot`, reused by many walks); ``generator_class`` the generator (tests).
    """
    core = _core()
    if loaded is None:
        loaded = load_robot(scenario.robot, robot)
    config, info, multibody = loaded.config, loaded.info, loaded.multibody

    try:
        settings = _settings_from(scenario, core)
        if hasattr(settings, "validate"):
            settings.validate()
    except ValueError as e:
        raise _settings_error(e) from None

    if scenario.start is not None:
        start = {s: core.Pose2(p.x, p.y, p.yaw) for s, p in scenario.start.items()}
    else:
        start = {s: core.Pose2(*p) for s, p in loaded.nominal.items()}

    cls = generator_class or default_generator_class()
    try:
        gen = cls(loaded.models, settings, start["left"], start["right"],
                  scenario.initial_double_support, scenario.final_double_support)
    except ValueError as e:
        raise _settings_error(e) from None
    for step in scenario.footsteps:
        fs = core.Footstep()
        fs.side = core.Side.Left if step.side == "left" else core.Side.Right
        fs.pose = core.Pose2(step.x, step.y, step.yaw)
        fs.single_support = step.single_support
        fs.double_support = step.double_support
        fs.step_height = step.step_height
        try:
            gen.add_footstep(fs)
        except ValueError as e:
            text = " ".join(str(e).split())
            fld, sep, what = text.partition(": ")
            key = f"footsteps[{step.index}]" + (f".{fld}" if sep and fld.isidentifier() else "")
            raise ScenarioError(key, what if sep and fld.isidentifier() else text) from None
    return PreparedRun(scenario, config, info, settings, start, gen, multibody,
                       _settings_dict(settings))


# ---------------------------------------------------------------------------------------------
# Driving


class _Progress:
    """A one-line progress bar on stderr, only when stderr is a terminal."""

    def __init__(self, total: float, enabled: bool):
        self.total = max(total, 1e-9)
        self.enabled = bool(enabled) and hasattr(sys.stderr, "isatty") and sys.stderr.isatty()
        self.last = -1.0

    def update(self, t: float, force: bool = False) -> None:
        if not self.enabled:
            return
        now = _time.monotonic()
        if not force and now - self.last < 0.1:
            return
        self.last = now
        frac = min(max(t / self.total, 0.0), 1.0)
        fill = int(round(frac * 30))
        sys.stderr.write(f"\r[{'#' * fill}{'.' * (30 - fill)}] {100 * frac:5.1f}%  "
                         f"t = {t:.2f} / {self.total:.2f} s")
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            self.update(self.total if self.last >= 0 else 0.0, force=True)
            sys.stderr.write("\n")
            sys.stderr.flush()


#: The stop reason of a walk stopped by ``drive(..., cycle_budget=N)`` (a sweep's run.cycle_budget).
CYCLE_BUDGET_FAILURE = "exceeded its cycle budget of {budget} cycles at t = {t:.3f} s"


def drive(prep: PreparedRun, recorder, progress: bool = False, cycle_budget: Optional[int] = None):
    """Runs the walk cycle by cycle into ``recorder`` (anything with ``record(output)``: a
    :class:`RunRecorder` for ``legmotion run``, a sweep point's row recorder); returns (stop
    reason or None, event log). The one loop of every open-loop walk: ``legmotion run`` and
    every sweep point (:mod:`legmotion.sweep.point`).

    Events apply in the cycle that produces the first row at or after their time. With
    ``cycle_budget`` the walk stops after that many cycles (reason :data:`CYCLE_BUDGET_FAILURE`).
    """
    sc = prep.scenario
    gen = prep.generator
    core = _core()
    dt = sc.control_period
    pending = list(sc.events)
    event_log: List[Dict[str, Any]] = []
    failure: Optional[str] = None
    end = max(float(gen.plan().end_time()), sc.end_time)  # the plan's: durations in whole periods
    max_cycles = int(math.ceil(end / dt)) + 10
    bar = _Progress(end, progress)
    k = 0
    try:
        while not gen.finished():
            if cycle_budget is not None and k >= cycle_budget:
                failure = CYCLE_BUDGET_FAILURE.format(budget=cycle_budget, t=gen.time())
                break
            if k >= max_cycles:
                failure = (f"the walk did not finish by t = {gen.time():.3f} s "
                           f"(end of the timeline {end:.3f} s)")
                break
            t_next = (k + 1) * dt
            this_cycle = []
            while pending and pending[0].time <= t_next + 1e-9:
                ev = pending.pop(0)
                status = gen.change_footstep(ev.step, core.Pose2(ev.x, ev.y, ev.yaw))
                entry = {"time": ev.time, "step": ev.step, "x": ev.x, "y": ev.y,
                         "yaw_deg": ev.yaw_deg, "applied_at": t_next,
                         "status": _CHANGE_NAMES.get(_enum_name(status), _enum_name(status).lower())}
                event_log.append(entry)
                this_cycle.append(entry)
            t_before = gen.time()
            out = gen.step()
            k += 1
            for entry in this_cycle:
                entry["applied_at"] = float(out.t)  # the time of the row this cycle wrote
            if not float(out.t) > t_before and not gen.failure():
                failure = f"the generator did not advance past t = {t_before:.3f} s"
                break
            recorder.record(out)
            bar.update(float(out.t))
    except (ValueError, RuntimeError) as e:  # the generator refused something inside a cycle
        failure = f"generator error after t = {gen.time():.3f} s: {' '.join(str(e).split())}"
    finally:
        bar.close()
    for ev in pending:  # never reached (the walk stopped first)
        event_log.append({"time": ev.time, "step": ev.step, "x": ev.x, "y": ev.y,
                          "yaw_deg": ev.yaw_deg, "applied_at": None, "status": "not_reached"})
    if failure is None and gen.failure():
        failure = " ".join(str(gen.failure()).split())
    if failure is None and gen.steps_completed() != len(sc.footsteps):
        failure = f"only {gen.steps_completed()} of {len(sc.footsteps)} footsteps were completed"
    return failure, event_log


def _requests(scenario: Scenario, event_log):
    """The poses asked for each step: its footstep, then its applied events."""
    def asks(step: int):
        if not 0 <= step < len(scenario.footsteps):
            return []
        fs = scenario.footsteps[step]
        out = [{"x": fs.x, "y": fs.y, "yaw_deg": fs.yaw_deg}]
        out += [{"x": e["x"], "y": e["y"], "yaw_deg": e["yaw_deg"]} for e in event_log
                if e["step"] == step and e["status"] == "applied"]
        return out
    return asks


def _pose_dict(p) -> Dict[str, float]:
    return {"x": float(p.x), "y": float(p.y), "yaw_deg": math.degrees(float(p.yaw))}


def _timeline(prep: PreparedRun) -> Dict[str, Any]:
    """The timeline as run: control period, end, and every duration the generator rounded to a
    whole number of control periods (requested vs used)."""
    sc = prep.scenario
    gen = prep.generator
    plan = gen.plan()
    doc: Dict[str, Any] = {"control_period": sc.control_period, "end_time": float(plan.end_time())}
    if not hasattr(plan, "timing"):
        return doc
    rounding: List[Dict[str, Any]] = []

    def note(key: str, d) -> None:
        if d.rounded:
            rounding.append({"key": key, "requested": float(d.requested), "used": float(d.used)})

    note("initial_double_support", plan.initial_timing())
    for i in range(len(plan)):
        tm = plan.timing(i)
        note(f"footsteps[{i}].single_support", tm.single_support)
        note(f"footsteps[{i}].double_support", tm.double_support)
    note("final_double_support", plan.final_timing())
    doc["rounded_to_control_periods"] = rounding
    return doc


def execute_run(prep: PreparedRun, out_dir: str, progress: bool = True,
                figures: bool = True) -> RunResult:
    """Runs a prepared walk and writes its run folder (see :class:`RunRecorder`)."""
    sc = prep.scenario
    wall = _time.perf_counter()
    events: List[Dict[str, Any]] = []
    recorder = RunRecorder(prep.generator, out_dir, prep.robot_info, name=sc.name,
                           figures=figures, requests=lambda i: _requests(sc, events)(i))
    with recorder:
        failure, log = drive(prep, recorder, progress)
        events.extend(log)
        sim_seconds = _time.perf_counter() - wall
        extra = {
            "events": events,
            "timeline": _timeline(prep),
            "settings": prep.settings_used,
            "start": {s: _pose_dict(p) for s, p in prep.start.items()},
            "scenario_file": sc.source,
            "input": sc.to_dict(),
            "wall_time_s": {"generator": sim_seconds},
        }
        return recorder.finish(failure, extra, expect_collision=sc.expect_collision)


def run_scenario(scenario, out_dir: str, progress: bool = True, figures: bool = True,
                 robot=None, generator_class: Optional[Callable] = None) -> RunResult:
    """Runs a scenario (a :class:`Scenario` or the path of a scenario file) into ``out_dir``.

    Raises ScenarioError (nothing written) when the input is refused, RunFolderError when
    ``out_dir`` cannot receive a run; otherwise returns the RunResult: ``exit_code`` 0 when the
    run is a success (completed, every check passed), 1 otherwise (the folder is written either
    way, with ``success: false`` and the reason in ``failure``).
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    prep = prepare_run(scenario, robot=robot, generator_class=generator_class)
    return execute_run(prep, out_dir, progress=progress, figures=figures)


# The closed loop's whole-walk arrays (transitional: legmotion._run_arrays).
from legmotion._run_arrays import (_Recorder, _build_columns, _dump_json, _footprints,  # noqa: E402,F401
                                   _format_csv, _metrics)
from legmotion.run_folder import FOOTPRINTS_FILE, REPORT_FILE, TRAJECTORY_FILE  # noqa: E402,F401
