"""Recording a walk into a run folder: the same files and the same verdict for any control loop.

``legmotion run`` drives the pattern generator from a scenario file; a user's own control loop
drives it from anything else. Both hand every cycle's output to a :class:`RunRecorder`, which
streams ``trajectory.csv``, and at the end writes ``footprints.json``, the figures and
``report.json`` with the verdict of ``shared/spec/output-format.md`` (computed in-process by the
generator's own checks, the same ones ``shared/tools/check_run.py`` recomputes from the files)::

    import legmotion as lm
    from legmotion.recorder import RunRecorder
    from legmotion.robot_config import load_robot_config

    robot, info = load_robot_config("hrp2like")
    gen = lm.PatternGenerator(robot, lm.GeneratorSettings(), lm.Pose2(0, 0.095, 0), lm.Pose2(0, -0.095, 0))
    ...add footsteps...
    rec = RunRecorder(gen, "runs/mine", info)      # records the initial state (row 0)
    while not gen.finished():
        rec.record(gen.step())                     # change_footstep() etc. at any cycle
    result = rec.finish()                          # result.success, result.failure, result.exit_code

The folder appears only when :meth:`RunRecorder.finish` returns (it is written under a temporary
name beside it); an exception in the loop leaves no partial folder (use the recorder as a
context manager, or call :meth:`RunRecorder.abort`).
"""
from __future__ import annotations

import math
import os
import time as _time
from array import array
from collections import Counter, deque
from dataclasses import dataclass, field
from typing import Any, Callable, Deque, Dict, List, Optional, Sequence

import numpy as np

from legmotion.run_folder import (FOOTPRINTS_FILE, REPORT_FILE, ROBOT_URDF_FILE, TRAJECTORY_FILE,
                                  RunFolderWriter, read_trajectory)

__all__ = ["RunRecorder", "RunResult", "trajectory_columns", "POSE_SUFFIXES", "STAGES"]

POSE_SUFFIXES = ("x", "y", "z", "qx", "qy", "qz", "qw")
STAGES = ("cog", "swing", "kinematics", "qp", "landing", "checks", "total")
_PHASE_NAMES = {"InitialDouble": "initial_double", "Single": "single", "Double": "double",
                "FinalDouble": "final_double"}
_SAME_POSITION = 1e-9  # [m]
_SAME_YAW_DEG = 1e-7
# Figures of very long walks are drawn from every k-th row (at most this many rows).
_FIGURE_ROWS = 60000


@dataclass
class RunResult:
    success: bool
    failure: Optional[str]
    exit_code: int  # 0 success, 1 the walk stopped or a check failed
    out_dir: str
    report: Dict[str, Any]
    files: List[str] = field(default_factory=list)  # absolute paths written
    cycles: int = 0  # rows of trajectory.csv


def _enum_name(value: Any) -> str:
    name = getattr(value, "name", None)
    return str(name) if name is not None else str(value)


def side_name(side: Any) -> str:
    return _enum_name(side).lower()


def trajectory_columns(joint_names: Sequence[str], extra_columns: Sequence[str] = ()) -> List[str]:
    """Header of trajectory.csv: the columns of output-format.md, then the project's own."""
    cols = ["t", "support"] + [f"q_{j}" for j in joint_names]
    for prefix in ("waist", "lsole", "rsole"):
        cols += [f"{prefix}_{s}" for s in POSE_SUFFIXES]
    cols += ["cog_x", "cog_y", "cog_z", "zmp_ref_x", "zmp_ref_y", "zmp_plan_x", "zmp_plan_y",
             "zmp_x", "zmp_y", "min_distance", "qp_status"]
    cols += ["phase", "step", "generator_support"] + [f"qdot_{j}" for j in joint_names]
    cols += ["waist_ref_x", "waist_ref_y", "waist_ref_z", "swing_ref_x", "swing_ref_y",
             "swing_ref_z", "relaxation_0", "relaxation_1", "relaxation_2", "footprints_changed"]
    cols += [f"time_us_{s}" for s in STAGES]
    return cols + list(extra_columns)


def _quaternion(R, previous) -> List[float]:
    """(x, y, z, w) of a rotation matrix, the sign closest to ``previous`` (continuous in time)."""
    m00, m01, m02 = R[0][0], R[0][1], R[0][2]
    m10, m11, m12 = R[1][0], R[1][1], R[1][2]
    m20, m21, m22 = R[2][0], R[2][1], R[2][2]
    tr = m00 + m11 + m22
    if tr > 0.0:
        s = math.sqrt(tr + 1.0) * 2.0
        q = [(m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s, 0.25 * s]
    elif m00 > m11 and m00 > m22:
        s = math.sqrt(1.0 + m00 - m11 - m22) * 2.0
        q = [0.25 * s, (m01 + m10) / s, (m02 + m20) / s, (m21 - m12) / s]
    elif m11 > m22:
        s = math.sqrt(1.0 + m11 - m00 - m22) * 2.0
        q = [(m01 + m10) / s, 0.25 * s, (m12 + m21) / s, (m02 - m20) / s]
    else:
        s = math.sqrt(1.0 + m22 - m00 - m11) * 2.0
        q = [(m02 + m20) / s, (m12 + m21) / s, 0.25 * s, (m10 - m01) / s]
    n = math.sqrt(sum(c * c for c in q))
    q = [c / n for c in q]
    if previous is None:
        if q[3] < 0.0:
            q = [-c for c in q]
    elif sum(a * b for a, b in zip(q, previous)) < 0.0:
        q = [-c for c in q]
    return q


def _pose_dict(p) -> Dict[str, float]:
    return {"x": float(p.x), "y": float(p.y), "yaw_deg": math.degrees(float(p.yaw))}


def _same_pose(a: Dict[str, float], b: Dict[str, float]) -> bool:
    dyaw = (a["yaw_deg"] - b["yaw_deg"] + 180.0) % 360.0 - 180.0
    return (abs(a["x"] - b["x"]) <= _SAME_POSITION and abs(a["y"] - b["y"]) <= _SAME_POSITION
            and abs(dyaw) <= _SAME_YAW_DEG)


def _percentiles(x) -> Dict[str, Optional[float]]:
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return {"median": None, "p99": None, "max": None, "mean": None}
    return {"median": float(np.median(x)), "p99": float(np.percentile(x, 99)),
            "max": float(np.max(x)), "mean": float(np.mean(x))}


def _verdict(checks, generator, failure: Optional[str], expect_collision: bool) -> Dict[str, Any]:
    """The in-process verdict of the walk (C++ WalkChecks) as plain data."""
    from legmotion import _core

    stop = failure or str(generator.failure() or "")
    if not stop and generator.steps_completed() != len(generator.footprints()):
        stop = (f"only {generator.steps_completed()} of {len(generator.footprints())} footsteps "
                "were completed")
    # A conventional baseline (expect_collision) is never a success: its legs come closer than
    # d_s, which output-format.md's verdict forbids; `expectation_met` says whether it did what
    # the baseline is for (completed, the collision happened, every other enforced check held).
    limits = _core.CheckLimits()
    limits.expect_collision = bool(expect_collision)
    v = checks.verdict(generator.footprints(), stop, limits)
    ok = bool(v.success)
    out = []
    for c in v.checks:
        entry = {"name": c.name, "value": float(c.value), "limit": float(c.limit),
                 "passed": bool(c.passed)}
        if not c.enforced:
            entry["enforced"] = False
        if c.message and not c.passed:
            entry["message"] = c.message
        out.append(entry)
    verdict = {"checks": out, "success": ok, "failure": None if ok else (v.failure or stop or "a check failed"),
               "completed": bool(v.completed), "zmp_error_max": float(v.zmp_error_max),
               "min_distance_time": float(v.min_distance_time)}
    if expect_collision:
        verdict["expectation_met"] = bool(v.expectation_met)
    return verdict


def footprint_entries(generator, requests: Optional[Callable[[int], List[Dict[str, float]]]] = None) -> tuple:
    """footprints.json's entries of ``generator``'s footprints and the warnings about them. A
    given pose equal (to rounding) to one of the poses ``requests(step)`` asked for that step (its
    footstep, then its applied events) is written with that request's exact values. The one
    writer of footprints for open-loop runs (RunRecorder) and closed-loop runs."""
    entries, warnings = [], []
    for i, fp in enumerate(generator.footprints()):
        step = int(getattr(fp, "step", i))
        given = _pose_dict(fp.given)
        realized = _pose_dict(fp.realized)
        for ask in reversed(requests(step) if requests else []):
            if _same_pose(given, ask):
                given = dict(ask)
                break
        if _same_pose(given, realized):
            realized = dict(given)
            reasons = []
        else:
            reasons = [r for r, flag in (("overlap", fp.by_overlap), ("reach", fp.by_reach)) if flag]
            if not reasons:
                warnings.append(f"footprint {step}: realized differs from given but the generator "
                                "gave no reason")
        entries.append({"step": step, "side": side_name(fp.side), "given": given,
                        "realized": realized, "modified_by": reasons, "landed": bool(fp.landed),
                        "landing_time": float(fp.landing_time)})
        if getattr(fp, "by_prediction", False):
            entries[-1]["predicted"] = True
    # Every change of a commanded landing (issue 13, figures/landing_corrections.png).
    changes = getattr(generator, "landing_changes", None)
    if changes is not None:
        for e in entries:
            e["corrections"] = []
        for c in changes():
            if 0 <= c.step < len(entries):
                entries[c.step]["corrections"].append({
                    "cause": c.cause, "t_first": float(c.t_first), "t_last": float(c.t_last),
                    "cycles": int(c.cycles), "touch_down": float(c.touch_down),
                    "from": _pose_dict(c.from_pose), "to": _pose_dict(c.to_pose)})
    return entries, warnings


class RunRecorder:
    """Streams a walk's cycles into a run folder and writes its verdict.

    ``robot_info`` is the robot description of :func:`legmotion.robot_config.load_robot_config`
    (it becomes report.json's ``robot``). ``requests(step)`` may return the poses asked for a
    step (its footstep and applied changes) so that ``given`` is written with the request's
    exact values; ``extra_columns`` are appended to trajectory.csv, their values passed to
    :meth:`record` as ``extra``.
    """

    def __init__(self, generator, out_dir: str, robot_info: Dict[str, Any], *,
                 name: str = "", figures: bool = True, extra_columns: Sequence[str] = (),
                 requests: Optional[Callable[[int], List[Dict[str, float]]]] = None):
        self.generator = generator
        self.info = robot_info
        self.name = name
        self.figures = figures
        self.requests = requests
        self.joint_names = list(robot_info["joint_names"])
        self.extra_columns = list(extra_columns)
        self._checks = generator.checks()
        self._folder = RunFolderWriter(out_dir)
        self.out_dir = self._folder.target
        self._traj = self._folder.trajectory(trajectory_columns(self.joint_names, self.extra_columns))
        self._zmp_col = self._traj.header.index("zmp_x")
        self._pending: Deque[list] = deque()
        self._rows = 0
        self._prev_quat: Dict[str, Optional[List[float]]] = {"waist": None, "lsole": None, "rsole": None}
        # running metrics (the trajectory itself is not held)
        self._t_last = -math.inf
        self._min_distance = (math.inf, None)
        self._qp_status: Counter = Counter()
        self._times = array("d")  # stage times of every cycle, flattened
        self._finished = False
        self._wall = _time.perf_counter()
        self.record(generator.output())

    # -- per cycle ---------------------------------------------------------------------------
    def _support(self, out) -> str:
        """``left``/``right`` in single support (the foot that stays down), else ``double``:
        from the phase of the row's time and the side of the step that swings in it."""
        if _enum_name(out.phase.kind) != "Single":
            return "double"
        plan = self.generator.plan()
        step = int(out.phase.step)
        if 0 <= step < len(plan):
            return "right" if side_name(plan[step].side) == "left" else "left"
        return side_name(out.support)

    def record(self, out, extra: Optional[Sequence[float]] = None) -> None:
        """Records one cycle's output (the generator reuses its output object: call this before
        the next ``step()``)."""
        if self._finished:
            raise RuntimeError("RunRecorder: record() after finish()")
        t = float(out.t)
        if not t > self._t_last:
            return  # the generator did not advance (it stopped): nothing new to record
        if len(self.extra_columns) != (0 if extra is None else len(extra)):
            raise ValueError(f"record(): {len(self.extra_columns)} extra values expected")
        self._t_last = t
        row: List[Any] = [t, self._support(out)]
        q = out.q
        row += [float(v) for v in q]
        for prefix, attr in (("waist", "waist"), ("lsole", "left_sole"), ("rsole", "right_sole")):
            T = np.asarray(getattr(out, attr)).tolist()
            quat = _quaternion(T, self._prev_quat[prefix])
            self._prev_quat[prefix] = quat
            row += [T[0][3], T[1][3], T[2][3]] + quat
        row += [float(v) for v in out.cog] + [float(v) for v in out.zmp_ref]
        row += [float(v) for v in out.zmp_plan]
        row += [math.nan, math.nan]  # zmp_x, zmp_y: the multi-body ZMP, filled when known
        md = float(out.min_distance)
        status = str(out.qp_status)
        row += [md, status]
        phase = _PHASE_NAMES.get(_enum_name(out.phase.kind), _enum_name(out.phase.kind))
        row += [phase, int(out.phase.step), side_name(out.support)]
        row += [float(v) for v in out.qdot]
        row += [float(v) for v in out.waist_reference] + [float(v) for v in out.swing_reference]
        row += [float(v) for v in out.relaxation] + [bool(out.footprints_changed)]
        tu = out.time_us
        times = [float(getattr(tu, s, math.nan)) for s in STAGES]
        row += times
        if extra is not None:
            row += [float(v) for v in extra]
        if self._rows > 0:  # row 0 is the initial state, produced by no cycle
            self._qp_status[status] += 1
            self._times.extend(times)
        if md < self._min_distance[0]:
            self._min_distance = (md, t)
        self._pending.append(row)
        self._rows += 1
        self._flush(final=False)

    def _flush(self, final: bool) -> None:
        """Writes the pending rows whose multi-body ZMP is final (the checks complete row r - 3
        when row r is added; at the end, every row)."""
        first = self._rows - len(self._pending)
        if final:
            zmp = np.asarray(self._checks.zmp())
            while self._pending:
                self._write(self._pending.popleft(), zmp[first])
                first += 1
            return
        last = self._checks.last()
        if last.zmp_row >= first and self._pending:
            while self._pending and first < last.zmp_row:  # (not expected: rows are fed one by one)
                self._write(self._pending.popleft(), np.asarray(self._checks.zmp())[first])
                first += 1
            self._write(self._pending.popleft(), last.zmp)

    def _write(self, row: list, zmp) -> None:
        row[self._zmp_col] = float(zmp[0])
        row[self._zmp_col + 1] = float(zmp[1])
        self._traj.write_row(row)

    # -- the end -----------------------------------------------------------------------------
    def _footprints(self) -> tuple:
        return footprint_entries(self.generator, self.requests)

    def _metrics(self, footprints, verdict) -> Dict[str, Any]:
        m: Dict[str, Any] = {}
        md, mt = self._min_distance
        m["min_distance"] = md if math.isfinite(md) else None
        m["min_distance_time"] = mt
        by = {c["name"]: c["value"] for c in verdict["checks"]}
        m["max_joint_velocity_ratio"] = by.get("max_joint_velocity_ratio")
        m["zmp_error_p995"] = by.get("multibody_zmp_vs_ref_p995")
        m["max_zmp_error"] = verdict.get("zmp_error_max")
        m["zmp_outside_support_max"] = by.get("zmp_outside_support_max")
        m["landing_modifications"] = sum(1 for f in footprints if f["modified_by"])
        m["landing_modified_by"] = dict(Counter(r for f in footprints for r in f["modified_by"]))
        tu = np.asarray(self._times, dtype=float).reshape(-1, len(STAGES))
        m["cycle_time_us"] = _percentiles(tu[:, STAGES.index("total")])
        m["stage_time_us"] = {s: _percentiles(tu[:, i])["median"] for i, s in enumerate(STAGES)}
        m["qp_status"] = dict(self._qp_status)
        m["cycles"] = max(self._rows - 1, 0)
        return m

    def finish(self, failure: Optional[str] = None, report: Optional[Dict[str, Any]] = None,
               expect_collision: bool = False) -> RunResult:
        """Ends the recording: the verdict, footprints.json, figures, report.json; moves the folder
        into place. ``failure`` is a reason the caller stopped the walk for (else the
        generator's own); ``report`` adds keys to report.json; ``expect_collision`` marks a
        baseline that must bring the legs closer than d_s (as ``check_run.py
        --expect-collision``): its success is that it did."""
        if self._finished:
            raise RuntimeError("RunRecorder: finish() called twice")
        gen = self.generator
        try:
            self._flush(final=True)
            self._traj.close()
            footprints, warnings = self._footprints()
            verdict = _verdict(self._checks, gen, failure, expect_collision)
            checks = [dict(c) for c in verdict["checks"]]
            ok = bool(verdict["success"])
            reason = verdict["failure"]
            robot = {k: self.info[k] for k in ("name", "urdf", "root_link", "joint_names",
                                               "locked_joints", "sole_frames", "sole_polygon",
                                               "sole_polygons", "zmp_points", "joint_roles",
                                               "joint_limits", "collision_spheres",
                                               "collision_pairs") if k in self.info}
            robot["mass"] = float(self._checks.model.total_mass())
            # the robot as used (sole frames added, limit overrides applied), beside the files
            from legmotion.robot_config import robot_urdf_text

            self._folder.write(ROBOT_URDF_FILE, robot_urdf_text(self.info))
            robot["urdf"] = os.path.join(self.out_dir, ROBOT_URDF_FILE)
            robot["safety_distance"] = float(gen.settings.safety_distance)
            if "config_path" in self.info:
                robot["config"] = self.info["config_path"]
            doc: Dict[str, Any] = {
                "scenario": self.name,
                "success": ok,
                "failure": reason,
                "steps_completed": int(gen.steps_completed()),
                "steps": len(footprints),
                "robot": robot,
                "qp": {"variables": int(gen.qp_variables()),
                       "equality_constraints": int(gen.qp_equalities()),
                       "inequality_constraints": int(gen.qp_inequalities())},
                "checks": {c.pop("name"): c for c in checks},
                "expect_collision": bool(expect_collision),
                "metrics": self._metrics(footprints, verdict),
            }
            if expect_collision:  # a baseline: never a success; did it do what it is for?
                doc["expectation_met"] = bool(verdict["expectation_met"])
            doc.update(report or {})
            doc["success"], doc["failure"] = ok, reason
            self._folder.write_json(FOOTPRINTS_FILE, footprints)
            if self.figures:
                warnings += self._draw(doc, footprints)
            doc.setdefault("wall_time_s", {})["recording"] = _time.perf_counter() - self._wall
            doc["warnings"] = list(doc.get("warnings", [])) + warnings
            self._folder.write_json(REPORT_FILE, doc)
            path = self._folder.commit()
        except BaseException:
            self.abort()
            raise
        self._finished = True
        files = [os.path.join(path, f) for f in self._folder.files]
        return RunResult(success=ok, failure=reason, exit_code=0 if ok else 1, out_dir=path,
                         report=doc, files=files, cycles=self._rows)

    def _draw(self, report, footprints) -> List[str]:
        from legmotion import figures as figs
        from legmotion.multibody_zmp import MultibodyModel

        try:
            every = max(1, int(math.ceil(self._rows / _FIGURE_ROWS)))
            cols = read_trajectory(os.path.join(self._folder.path, TRAJECTORY_FILE),
                                   figs.needed_columns(self.joint_names), every=every)
            mb = MultibodyModel.from_robot_info(self.info)
            waist = np.stack([cols[f"waist_{s}"] for s in POSE_SUFFIXES], axis=1)
            q = np.stack([cols[f"q_{j}"] for j in self.joint_names], axis=1)
            pair = mb.sphere_pair_distances(mb.configurations(waist, q), self.info["collision_spheres"],
                                            self.info["collision_pairs"])
            # The figures read the robot's URDF (knee and foot spheres by joint role) before the
            # folder is moved to out_dir: point them at the copy being written.
            drawn = dict(report, robot=dict(report.get("robot") or {},
                                            urdf=os.path.join(self._folder.path, ROBOT_URDF_FILE)))
            paths, errors = figs.write_figures(self._folder.path, cols, drawn, footprints,
                                               pair_distances=pair, velocity_limits=mb.velocity_limits)
        except Exception as e:  # noqa: BLE001 - the figures never cost the run
            return [f"figures: {type(e).__name__}: {e}"]
        report["figures"] = [os.path.relpath(p, self._folder.path) for p in paths]
        self._folder.files += report["figures"]
        return errors

    def abort(self) -> None:
        """Drops the recording: no folder appears, an earlier run in the target stays."""
        self._finished = True
        self._folder.abort()

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if not self._finished:
            self.abort()
        return False
