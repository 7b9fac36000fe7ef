"""Runs a scenario through the pattern generator and writes a run directory.

``run_scenario(scenario, out_dir)`` drives ``PatternGenerator`` one control cycle at a time,
applies the scenario's events (at the first cycle whose time >= the event time, through
``change_footstep``), replays the generated trajectory on the multi-body model (ZMP, sphere
distances) and writes, per ``shared/spec/output-format.md``:

- ``trajectory.csv``: one row per cycle, the first the initial state at t = 0;
- ``footprints.json``: given and realized footprints with the reasons they differ;
- ``report.json`` (written last): success, failure, robot, QP size, metrics, events, settings;
- ``figures/*.png`` (see :mod:`legmotion.figures`).

Every file is written whole or not at all (a temporary name in the same folder, then
``os.replace``). Input problems (scenario, robot config, generator settings) are refused with a
:class:`~legmotion.scenario.ScenarioError` by :func:`prepare_run`, before the output folder is
created.
"""
from __future__ import annotations

import json
import math
import os
import sys
import tempfile
import time as _time
from collections import Counter
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Sequence

import numpy as np
import pinocchio as pin

from legmotion.multibody_zmp import MultibodyModel, quaternions_from_rotations
from legmotion.scenario import Scenario, ScenarioError, load_scenario

__all__ = ["RunResult", "PreparedRun", "prepare_run", "run_scenario", "execute_run",
           "write_file_atomic", "TRAJECTORY_FILE", "FOOTPRINTS_FILE", "REPORT_FILE", "FIGURES_DIR",
           "trajectory_columns"]

TRAJECTORY_FILE = "trajectory.csv"
FOOTPRINTS_FILE = "footprints.json"
REPORT_FILE = "report.json"
FIGURES_DIR = "figures"

POSE_SUFFIXES = ("x", "y", "z", "qx", "qy", "qz", "qw")
STAGES = ("cog", "swing", "kinematics", "qp", "landing", "total")
_PHASE_NAMES = {"InitialDouble": "initial_double", "Single": "single", "Double": "double",
                "FinalDouble": "final_double"}
_CHANGE_NAMES = {"Applied": "applied", "Frozen": "frozen", "AlreadyLanded": "already_landed"}
# Generator settings fields -> scenario keys, to name the key when the generator refuses one.
_SETTING_KEYS = {"control_period": "control_period", "minkowski_planner": "generator.swing_planner"}
# Edge samples of the finite differences left out of the ZMP error (as shared/tools/check_run.py).
_ZMP_EDGE = 3
_SAME_POSITION = 1e-9  # [m]
_SAME_YAW_DEG = 1e-7


@dataclass
class RunResult:
    success: bool
    failure: Optional[str]
    exit_code: int  # 0 completed, 1 ran but could not complete
    out_dir: str
    report: Dict[str, Any]
    files: List[str] = field(default_factory=list)  # absolute paths written
    cycles: int = 0  # rows of trajectory.csv


def _enum_name(value: Any) -> str:
    name = getattr(value, "name", None)
    return str(name) if name is not None else str(value)


def _side_name(side: Any) -> str:
    return _enum_name(side).lower()


def _status_word(status: Any) -> str:
    if isinstance(status, str):
        return status
    return _enum_name(status).lower()


def _is_left(side: Any) -> bool:
    return _side_name(side) == "left"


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


def prepare_run(scenario: Scenario, robot=None, generator_class: Optional[Callable] = None
                ) -> PreparedRun:
    """Loads the robot, builds the settings and the generator and adds the footsteps.

    Raises ScenarioError naming the scenario key for anything refused. ``robot`` overrides the
    robot config as ``(config, info)``; ``generator_class`` the generator (tests).
    """
    core = _core()
    if robot is None:
        try:
            from legmotion.robot_config import load_robot_config
            robot = load_robot_config(scenario.robot)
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
        settings = _settings_from(scenario, core)
        if hasattr(settings, "validate"):
            settings.validate()
    except ValueError as e:
        raise _settings_error(e) from None

    if scenario.start is not None:
        start = {s: core.Pose2(p.x, p.y, p.yaw) for s, p in scenario.start.items()}
    else:
        start = {s: core.Pose2(*p) for s, p in nominal_stance(config, info, multibody).items()}

    cls = generator_class or default_generator_class()
    try:
        gen = cls(config, settings, start["left"], start["right"],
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
# Recording


class _Recorder:
    """Copies each cycle's output (the generator reuses its output object)."""

    def __init__(self, swing_sides: Sequence[str]):
        self.swing_sides = list(swing_sides)
        self.rows: Dict[str, list] = {k: [] for k in (
            "t", "support", "generator_support", "phase", "step", "q", "qdot", "waist", "lsole", "rsole", "cog",
            "zmp_ref", "zmp_plan", "waist_reference", "swing_reference", "relaxation",
            "min_distance", "qp_status", "footprints_changed", "time_us")}

    def add(self, out) -> None:
        r = self.rows
        r["t"].append(float(out.t))
        phase = _PHASE_NAMES.get(_enum_name(out.phase.kind), _enum_name(out.phase.kind))
        step = int(out.phase.step)
        own = "double" if bool(out.double_support) else _side_name(out.support)
        # The support column follows the phase of the row's time: in single support the foot
        # that does not swing. The generator's own field (the frame of the cycle's QP) is kept
        # in generator_support.
        if phase == "single" and 0 <= step < len(self.swing_sides):
            support = "right" if self.swing_sides[step] == "left" else "left"
        elif phase == "single":
            support = own
        else:
            support = "double"
        r["support"].append(support)
        r["generator_support"].append(_side_name(out.support))
        r["phase"].append(phase)
        r["step"].append(step)
        for key, attr in (("q", "q"), ("qdot", "qdot"), ("waist", "waist"), ("lsole", "left_sole"),
                          ("rsole", "right_sole"), ("cog", "cog"), ("zmp_ref", "zmp_ref"),
                          ("zmp_plan", "zmp_plan"), ("waist_reference", "waist_reference"),
                          ("swing_reference", "swing_reference"), ("relaxation", "relaxation")):
            r[key].append(np.array(getattr(out, attr), dtype=float))
        r["min_distance"].append(float(out.min_distance))
        r["qp_status"].append(_status_word(out.qp_status))
        r["footprints_changed"].append(bool(out.footprints_changed))
        tu = out.time_us
        r["time_us"].append([float(getattr(tu, s, math.nan)) for s in STAGES])

    def __len__(self):
        return len(self.rows["t"])

    def arrays(self) -> Dict[str, np.ndarray]:
        out = {}
        for k, v in self.rows.items():
            if k in ("support", "generator_support", "phase", "qp_status"):
                out[k] = np.array(v, dtype=object)
            else:
                out[k] = np.array(v)
        return out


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
        width = 30
        fill = int(round(frac * width))
        sys.stderr.write(f"\r[{'#' * fill}{'.' * (width - fill)}] {100 * frac:5.1f}%  "
                         f"t = {t:.2f} / {self.total:.2f} s")
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            self.update(self.total if self.last >= 0 else 0.0, force=True)
            sys.stderr.write("\n")
            sys.stderr.flush()


def _simulate(prep: PreparedRun, progress: bool):
    """Runs the walk; returns (recorded arrays, failure or None, event log)."""
    sc = prep.scenario
    gen = prep.generator
    core = _core()
    dt = sc.control_period
    rec = _Recorder([f.side for f in sc.footsteps])
    rec.add(gen.output())
    pending = list(sc.events)
    event_log: List[Dict[str, Any]] = []
    failure: Optional[str] = None
    max_cycles = int(math.ceil(sc.end_time / dt)) + 10
    bar = _Progress(sc.end_time, progress)
    k = 0
    try:
        while not gen.finished():
            if gen.failure():
                break
            if k >= max_cycles:
                failure = f"the walk did not finish by t = {rec.rows['t'][-1]:.3f} s " \
                          f"(end of the timeline {sc.end_time:.3f} s)"
                break
            # Events apply in the cycle that produces the first row at or after their time.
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
            t_before = rec.rows["t"][-1]
            out = gen.step()
            k += 1
            for entry in this_cycle:
                entry["applied_at"] = float(out.t)  # the time of the row this cycle wrote
            if float(out.t) > t_before + 1e-12:
                rec.add(out)
            elif not gen.failure():
                failure = f"the generator did not advance past t = {t_before:.3f} s"
                break
            bar.update(float(out.t))
    except Exception as e:  # the generator raised inside a cycle: a failed walk, still recorded
        t_fail = rec.rows["t"][-1]
        failure = f"generator error after t = {t_fail:.3f} s: {' '.join(str(e).split()) or type(e).__name__}"
    finally:
        bar.close()
    for ev in pending:  # never reached (the walk stopped first)
        event_log.append({"time": ev.time, "step": ev.step, "x": ev.x, "y": ev.y,
                          "yaw_deg": ev.yaw_deg, "applied_at": None, "status": "not_reached"})
    if failure is None and gen.failure():
        failure = " ".join(str(gen.failure()).split())
    if failure is None and not gen.finished():
        failure = "the walk stopped before the end of its timeline"
    if failure is None:
        done = int(gen.steps_completed())
        if done != len(sc.footsteps):
            failure = f"only {done} of {len(sc.footsteps)} footsteps were completed"
    return rec.arrays(), failure, event_log


# ---------------------------------------------------------------------------------------------
# Files


def _file_mode() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def write_file_atomic(path: str, data) -> None:
    """Writes ``data`` (str or bytes) to ``path`` whole or not at all: a temporary file in the
    same folder, renamed over ``path``."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data.encode("utf-8") if isinstance(data, str) else data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, _file_mode())  # mkstemp creates 0600
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def _json_safe(value):
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, np.generic):
        return _json_safe(value.item())
    if isinstance(value, np.ndarray):
        return _json_safe(value.tolist())
    return value


def _dump_json(value) -> str:
    return json.dumps(_json_safe(value), indent=2, allow_nan=False) + "\n"


def trajectory_columns(joint_names: Sequence[str]) -> List[str]:
    """Header of trajectory.csv: the columns of output-format.md, then extra ones."""
    cols = ["t", "support"] + [f"q_{j}" for j in joint_names]
    for prefix in ("waist", "lsole", "rsole"):
        cols += [f"{prefix}_{s}" for s in POSE_SUFFIXES]
    cols += ["cog_x", "cog_y", "cog_z", "zmp_ref_x", "zmp_ref_y", "zmp_plan_x", "zmp_plan_y",
             "zmp_x", "zmp_y", "min_distance", "qp_status"]
    # extra columns
    cols += ["phase", "step", "generator_support"] + [f"qdot_{j}" for j in joint_names]
    cols += ["waist_ref_x", "waist_ref_y", "waist_ref_z", "swing_ref_x", "swing_ref_y",
             "swing_ref_z", "relaxation_0", "relaxation_1", "relaxation_2", "footprints_changed"]
    cols += [f"time_us_{s}" for s in STAGES]
    return cols


def _pose_columns(h: np.ndarray) -> np.ndarray:
    """(N, 4, 4) -> (N, 7): x, y, z, qx, qy, qz, qw."""
    h = h.reshape(-1, 4, 4)
    return np.concatenate([h[:, :3, 3], quaternions_from_rotations(h[:, :3, :3])], axis=1)


def _build_columns(data: Dict[str, np.ndarray], zmp: np.ndarray, joint_names) -> Dict[str, np.ndarray]:
    n = len(data["t"])
    cols: Dict[str, np.ndarray] = {"t": data["t"], "support": data["support"]}
    q = data["q"].reshape(n, -1)
    qd = data["qdot"].reshape(n, -1)
    for j, name in enumerate(joint_names):
        cols[f"q_{name}"] = q[:, j]
    for prefix in ("waist", "lsole", "rsole"):
        pose = _pose_columns(data[prefix]) if n else np.zeros((0, 7))
        for i, s in enumerate(POSE_SUFFIXES):
            cols[f"{prefix}_{s}"] = pose[:, i]
    for i, a in enumerate("xyz"):
        cols[f"cog_{a}"] = data["cog"].reshape(n, 3)[:, i]
    for i, a in enumerate("xy"):
        cols[f"zmp_ref_{a}"] = data["zmp_ref"].reshape(n, 2)[:, i]
        cols[f"zmp_plan_{a}"] = data["zmp_plan"].reshape(n, 2)[:, i]
        cols[f"zmp_{a}"] = zmp[:, i]
    cols["min_distance"] = data["min_distance"]
    cols["qp_status"] = data["qp_status"]
    cols["phase"] = data["phase"]
    cols["step"] = data["step"]
    cols["generator_support"] = data["generator_support"]
    for j, name in enumerate(joint_names):
        cols[f"qdot_{name}"] = qd[:, j]
    for i, a in enumerate("xyz"):
        cols[f"waist_ref_{a}"] = data["waist_reference"].reshape(n, 3)[:, i]
        cols[f"swing_ref_{a}"] = data["swing_reference"].reshape(n, 3)[:, i]
    for i in range(3):
        cols[f"relaxation_{i}"] = data["relaxation"].reshape(n, 3)[:, i]
    cols["footprints_changed"] = data["footprints_changed"].astype(int)
    tu = data["time_us"].reshape(n, len(STAGES))
    for i, s in enumerate(STAGES):
        cols[f"time_us_{s}"] = tu[:, i]
    return cols


def _format_csv(cols: Dict[str, np.ndarray], header: List[str]) -> str:
    n = len(cols["t"])
    as_text = []
    for name in header:
        v = cols[name]
        if v.dtype == object or v.dtype.kind in "USb":
            as_text.append([str(x) for x in v.tolist()])
        elif v.dtype.kind in "iu":
            as_text.append([str(int(x)) for x in v.tolist()])
        else:
            as_text.append([repr(float(x)) for x in v.tolist()])  # shortest exact round trip
    lines = [",".join(header)]
    lines += [",".join(row) for row in zip(*as_text)] if n else []
    return "\n".join(lines) + "\n"


def _pose_dict(p) -> Dict[str, float]:
    return {"x": float(p.x), "y": float(p.y), "yaw_deg": math.degrees(float(p.yaw))}


def _same_pose(a: Dict[str, float], b: Dict[str, float]) -> bool:
    dyaw = (a["yaw_deg"] - b["yaw_deg"] + 180.0) % 360.0 - 180.0
    return (abs(a["x"] - b["x"]) <= _SAME_POSITION and abs(a["y"] - b["y"]) <= _SAME_POSITION
            and abs(dyaw) <= _SAME_YAW_DEG)


def _footprints(prep: PreparedRun, event_log) -> tuple:
    """footprints.json entries and warnings. A given pose equal (to rounding) to the footstep or
    one of its applied events is written with that request's exact values."""
    sc = prep.scenario
    entries, warnings = [], []
    fps = list(prep.generator.footprints())
    for i, fp in enumerate(fps):
        step = int(getattr(fp, "step", i))
        given = _pose_dict(fp.given)
        realized = _pose_dict(fp.realized)
        if 0 <= step < len(sc.footsteps):
            fs = sc.footsteps[step]
            asks = [{"x": fs.x, "y": fs.y, "yaw_deg": fs.yaw_deg}]
            asks += [{"x": e["x"], "y": e["y"], "yaw_deg": e["yaw_deg"]} for e in event_log
                     if e["step"] == step and e["status"] == "applied"]
            for ask in reversed(asks):
                if _same_pose(given, ask):
                    given = dict(ask)
                    break
        if _same_pose(given, realized):
            realized = dict(given)
            reasons = []
        else:
            reasons = [r for r, flag in (("overlap", getattr(fp, "by_overlap", False)),
                                         ("reach", getattr(fp, "by_reach", False))) if flag]
            if not reasons:
                warnings.append(f"footprint {step}: realized differs from given but the generator "
                                "gave no reason")
        entries.append({"step": step, "side": _side_name(fp.side), "given": given,
                        "realized": realized, "modified_by": reasons,
                        "landed": bool(getattr(fp, "landed", False))})
    return entries, warnings


# ---------------------------------------------------------------------------------------------
# Metrics


def _percentiles(x: np.ndarray) -> Dict[str, Optional[float]]:
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return {"median": None, "p99": None, "max": None, "mean": None}
    return {"median": float(np.median(x)), "p99": float(np.percentile(x, 99)),
            "max": float(np.max(x)), "mean": float(np.mean(x))}


def _metrics(data, cols, vmax, pair_dist, zmp, footprints, joint_names) -> Dict[str, Any]:
    t = data["t"]
    n = len(t)
    m: Dict[str, Any] = {}
    md = np.asarray(data["min_distance"], dtype=float)
    finite = np.isfinite(md)
    if finite.any():
        k = int(np.argmin(np.where(finite, md, np.inf)))
        m["min_distance"] = float(md[k])
        m["min_distance_time"] = float(t[k])
    else:
        m["min_distance"] = None
    if pair_dist is not None and pair_dist.size:
        pmin = np.min(pair_dist, axis=1)
        m["min_distance_multibody"] = float(np.nanmin(pmin))

    if n >= 2:
        q = data["q"].reshape(n, -1)
        qd = np.diff(q, axis=0) / np.diff(t)[:, None]
        ratio = np.abs(qd) / vmax[None, :]
        r, j = np.unravel_index(int(np.nanargmax(ratio)), ratio.shape)
        m["max_joint_velocity_ratio"] = float(ratio[r, j])
        m["max_joint_velocity_ratio_joint"] = joint_names[j]
        m["max_joint_velocity_ratio_time"] = float(t[r + 1])
    else:
        m["max_joint_velocity_ratio"] = 0.0

    ref = np.stack([cols["zmp_ref_x"], cols["zmp_ref_y"]], axis=1)
    err = np.linalg.norm(zmp - ref, axis=1)
    inner = err[_ZMP_EDGE:n - _ZMP_EDGE] if n > 4 * _ZMP_EDGE else err
    inner = inner[np.isfinite(inner)]
    if inner.size:
        m["max_zmp_error"] = float(np.max(inner))
        m["zmp_error"] = {"p995": float(np.percentile(inner, 99.5)), "max": float(np.max(inner)),
                          "rms": float(np.sqrt(np.mean(inner ** 2))),
                          "edge_samples_excluded": _ZMP_EDGE if n > 4 * _ZMP_EDGE else 0}
    else:
        m["max_zmp_error"] = None
    plan = np.stack([cols["zmp_plan_x"], cols["zmp_plan_y"]], axis=1)
    dev = np.linalg.norm(ref - plan, axis=1)
    m["max_zmp_ref_vs_plan"] = float(np.nanmax(dev)) if n else None

    m["landing_modifications"] = sum(1 for f in footprints if f["modified_by"])
    m["landing_modified_by"] = dict(Counter(r for f in footprints for r in f["modified_by"]))
    tu = data["time_us"].reshape(n, len(STAGES))
    # Row 0 is the initial state, produced by no cycle.
    m["cycle_time_us"] = _percentiles(tu[1:, STAGES.index("total")])
    m["stage_time_us"] = {s: _percentiles(tu[1:, i])["median"] for i, s in enumerate(STAGES)}
    m["qp_status"] = dict(Counter(data["qp_status"][1:].tolist()))
    m["cycles"] = max(n - 1, 0)
    return m


# ---------------------------------------------------------------------------------------------
# Top level


def execute_run(prep: PreparedRun, out_dir: str, progress: bool = True,
                figures: bool = True) -> RunResult:
    """Runs a prepared walk and writes the run directory."""
    sc = prep.scenario
    info = prep.robot_info
    gen = prep.generator
    joint_names = list(info["joint_names"])
    wall = _time.perf_counter()
    data, failure, event_log = _simulate(prep, progress)
    sim_seconds = _time.perf_counter() - wall
    n = len(data["t"])
    warnings: List[str] = []

    mb = prep.multibody
    try:
        zres = mb.zmp(data["t"], data["waist"], data["q"].reshape(n, -1))
        zmp = zres.zmp
        configurations = mb.configurations(data["waist"], data["q"].reshape(n, -1))
        pair_dist = mb.sphere_pair_distances(configurations, info["collision_spheres"],
                                             info["collision_pairs"])
    except Exception as e:  # noqa: BLE001 - a broken replay must not lose the run
        warnings.append(f"multi-body replay failed: {e}")
        zmp = np.full((n, 2), math.nan)
        pair_dist = None
    cols = _build_columns(data, zmp, joint_names)
    footprints, fp_warnings = _footprints(prep, event_log)
    warnings += fp_warnings
    lag = int(sum(1 for p, a, b in zip(data["phase"], data["support"], data["generator_support"])
                  if p == "single" and a != b))
    if lag:
        warnings.append(f"{lag} single-support rows where the generator's support field is not the "
                        "foot that stays down (support column written from the phase)")

    metrics = _metrics(data, cols, mb.velocity_limits, pair_dist, zmp, footprints, joint_names)
    robot = {k: info[k] for k in ("name", "urdf", "root_link", "joint_names", "locked_joints",
                                  "sole_frames", "sole_polygon", "sole_polygons", "zmp_points",
                                  "joint_roles", "joint_limits", "collision_spheres",
                                  "collision_pairs") if k in info}
    robot["safety_distance"] = float(sc.generator.safety_distance)
    if "config_path" in info:
        robot["config"] = info["config_path"]
    robot["mass"] = mb.mass
    report: Dict[str, Any] = {
        "scenario": sc.name,
        "success": failure is None,
        "failure": failure,
        "steps_completed": int(gen.steps_completed()),
        "steps": len(sc.footsteps),
        "robot": robot,
        "qp": {"variables": int(gen.qp_variables()),
               "equality_constraints": int(gen.qp_equalities()),
               "inequality_constraints": int(gen.qp_inequalities())},
        "metrics": metrics,
        "events": event_log,
        "timeline": {"control_period": sc.control_period, "end_time": sc.end_time,
                     "duration": float(data["t"][-1]) if n else 0.0, "rows": n},
        "settings": prep.settings_used,
        "start": {s: _pose_dict(p) for s, p in prep.start.items()},
        "scenario_file": sc.source,
        "input": sc.to_dict(),
        "wall_time_s": {"generator": sim_seconds},
    }

    out_dir = os.path.abspath(out_dir)
    os.makedirs(out_dir, exist_ok=True)
    written = []
    header = trajectory_columns(joint_names)
    path = os.path.join(out_dir, TRAJECTORY_FILE)
    write_file_atomic(path, _format_csv(cols, header))
    written.append(path)
    path = os.path.join(out_dir, FOOTPRINTS_FILE)
    write_file_atomic(path, _dump_json(footprints))
    written.append(path)

    if figures:
        from legmotion import figures as figs
        try:
            fig_paths, fig_errors = figs.write_figures(
                out_dir, cols, report, footprints, pair_distances=pair_dist,
                velocity_limits=mb.velocity_limits)
        except Exception as e:  # noqa: BLE001
            fig_paths, fig_errors = [], [f"figures: {e}"]
        written += fig_paths
        report["figures"] = [os.path.relpath(p, out_dir) for p in fig_paths]
        warnings += fig_errors
    report["wall_time_s"]["total"] = _time.perf_counter() - wall
    report["warnings"] = warnings
    path = os.path.join(out_dir, REPORT_FILE)
    write_file_atomic(path, _dump_json(report))
    written.append(path)
    return RunResult(success=failure is None, failure=failure, exit_code=0 if failure is None else 1,
                     out_dir=out_dir, report=report, files=written, cycles=n)


def run_scenario(scenario, out_dir: str, progress: bool = True, figures: bool = True,
                 robot=None, generator_class: Optional[Callable] = None) -> RunResult:
    """Runs a scenario (a :class:`Scenario` or the path of a scenario file) into ``out_dir``.

    Raises ScenarioError (nothing written) when the input is refused; otherwise returns the
    RunResult, ``exit_code`` 0 when the walk completed and 1 when it could not complete (the
    files are written either way, with ``success: false`` and the reason in ``failure``).
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    prep = prepare_run(scenario, robot=robot, generator_class=generator_class)
    return execute_run(prep, out_dir, progress=progress, figures=figures)
