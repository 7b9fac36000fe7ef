"""One sweep point: its scenario through the in-process generator and verdict, as a table row.

A :class:`PointRunner` lives in a worker for the whole sweep: it loads each robot (config,
multi-body model, nominal stance) once and builds one generator per point; nothing is written
to disk per point. ``run(i)`` never raises: an input the scenario rules refuse is a row with
outcome ``refused``, a Python error inside the walk a row with outcome ``error``.

The walk follows ``legmotion run`` (:mod:`legmotion.run`): the same preparation (settings,
stance, footsteps), the same loop (events, cycle limit, failure messages), the same footprint
rules (a realized pose equal to the given one to 1e-9 m / 1e-7 deg is unmodified), so that a
point's outcome equals that of ``legmotion run`` on the point's scenario (tested).
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from legmotion.sweep.spec import SweepSpec, relative_pose, standing_sole

__all__ = ["PointRunner", "RESULT_COLUMNS", "OUTCOMES", "failed_row"]

#: Outcome of a point: the walk passed its verdict, failed it, was refused as input, ran out
#: of its cycle budget, killed its worker (crashed), outlived its wall-time limit, or raised.
OUTCOMES = ("success", "failed", "refused", "cycle_budget", "crashed", "timeout", "error")

#: Result columns of the table (after ``point`` and the parameter columns): name -> kind.
RESULT_COLUMNS: Dict[str, str] = {
    "outcome": "str",
    "success": "bool",
    "failed_check": "str",  # the verdict's first failed check ("" on success)
    "failure": "str",  # its message
    "steps_completed": "int",
    "given_x": "float", "given_y": "float", "given_yaw_deg": "float",  # swept step, standing-sole frame
    "realized_x": "float", "realized_y": "float", "realized_yaw_deg": "float",
    "modified_by": "str",  # "", "overlap", "reach", "overlap+reach"
    "min_distance": "float",  # smallest leg sphere-pair distance [m]
    "zmp_margin": "float",  # smallest distance of the multi-body ZMP inside the support polygon [m] (<0: outside)
    "relaxed_cycles": "int",  # cycles whose QP fell back to relaxed tasks
    "hold_cycles": "int",  # cycles whose QP held still (hold/invalid)
    "cycles": "int",
    "wall_time_s": "float",
}

_SAME_POSITION = 1e-9  # [m], as legmotion.run
_SAME_YAW_DEG = 1e-7
_ZMP_EDGE = 3  # finite-difference edge rows left out, as shared/tools/check_run.py
_PHASE_NAMES = {"InitialDouble": "initial_double", "Single": "single", "Double": "double",
                "FinalDouble": "final_double"}
_CHANGE_NAMES = {"Applied": "applied", "Frozen": "frozen", "AlreadyLanded": "already_landed"}


def _nan_row() -> Dict[str, Any]:
    row: Dict[str, Any] = {}
    for name, kind in RESULT_COLUMNS.items():
        row[name] = {"str": "", "bool": False, "int": 0, "float": math.nan}[kind]
    return row


def failed_row(outcome: str, failure: str, given: Tuple[float, float, float] = (math.nan,) * 3
               ) -> Dict[str, Any]:
    """The result row of a point that produced no walk (crashed, timed out, refused)."""
    row = _nan_row()
    row.update(outcome=outcome, failure=failure, failed_check=outcome,
               given_x=given[0], given_y=given[1], given_yaw_deg=given[2])
    return row


def _name(value: Any) -> str:
    n = getattr(value, "name", None)
    return str(n) if n is not None else str(value)


@dataclass
class _Robot:
    config: Any
    info: Dict[str, Any]
    multibody: Any
    nominal: Dict[str, Tuple[float, float, float]]
    polygons: Dict[str, np.ndarray]


class PointRunner:
    """Runs points of one sweep; build one per worker."""

    def __init__(self, spec: SweepSpec):
        from legmotion import _core
        self.spec = spec
        self.core = _core
        self._robots: Dict[str, _Robot] = {}
        self._side, self._standing_given = standing_sole(spec.base, spec.step)

    # -- robots, once per worker ------------------------------------------------------------

    def robot(self, name: str) -> _Robot:
        r = self._robots.get(name)
        if r is None:
            from legmotion.multibody_zmp import MultibodyModel
            from legmotion.robot_config import load_robot_config
            from legmotion.run import nominal_stance
            config, info = load_robot_config(name)
            mb = MultibodyModel.from_robot_info(info)
            polys = {s: np.asarray((info.get("sole_polygons") or {}).get(s, info["sole_polygon"]), float)
                     for s in ("left", "right")}
            r = _Robot(config, info, mb, nominal_stance(config, info, mb), polys)
            self._robots[name] = r
        return r

    def _robot_of(self, params: Dict[str, Any]) -> str:
        from legmotion.sweep.spec import resolve_robot
        if "robot" in params:
            return resolve_robot(params["robot"], self.spec.base_dir)
        return resolve_robot(str(self.spec.base.get("robot", "")), self.spec.base_dir)

    def standing_pose(self, params: Dict[str, Any]) -> Tuple[float, float, float]:
        """World pose of the swept step's standing sole as given (before the walk)."""
        if self._standing_given is not None:
            return self._standing_given
        return self.robot(self._robot_of(params)).nominal[self._side]

    def scenario_mapping(self, i: int) -> Dict[str, Any]:
        """The scenario of point i as a YAML mapping (what ``legmotion run`` would be given)."""
        params = self.spec.point(i)
        standing = None
        if self._standing_given is None and any(k.startswith("landing_") for k in params):
            standing = self.standing_pose(params)
        return self.spec.scenario_mapping(params, standing)

    # -- one point --------------------------------------------------------------------------

    def run(self, i: int) -> Dict[str, Any]:
        """The result row of point i (without ``point`` and the parameter columns)."""
        wall = time.perf_counter()
        from legmotion.scenario import ScenarioError, parse_scenario
        try:
            mapping = self.scenario_mapping(i)
            scenario = parse_scenario(mapping, base_dir=self.spec.base_dir)
            robot = self.robot(scenario.robot)
            prep = self._prepare(scenario, robot)
        except ScenarioError as e:
            row = failed_row("refused", " ".join(str(e).split()))
            row["wall_time_s"] = time.perf_counter() - wall
            return row
        except Exception as e:  # noqa: BLE001 - the sweep goes on; the row says what happened
            row = failed_row("error", f"{type(e).__name__}: {' '.join(str(e).split())}")
            row["wall_time_s"] = time.perf_counter() - wall
            return row
        try:
            row = self._walk(scenario, robot, prep)
        except Exception as e:  # noqa: BLE001
            row = failed_row("error", f"{type(e).__name__}: {' '.join(str(e).split())}")
        row["wall_time_s"] = time.perf_counter() - wall
        return row

    def _prepare(self, scenario, robot: _Robot):
        """As legmotion.run.prepare_run, with the robot's models reused."""
        from legmotion.run import _settings_error, _settings_from
        from legmotion.scenario import ScenarioError
        core = self.core
        try:
            settings = _settings_from(scenario, core)
            if hasattr(settings, "validate"):
                settings.validate()
        except ValueError as e:
            raise _settings_error(e) from None
        if scenario.start is not None:
            start = {s: core.Pose2(p.x, p.y, p.yaw) for s, p in scenario.start.items()}
        else:
            start = {s: core.Pose2(*p) for s, p in robot.nominal.items()}
        from legmotion.run import default_generator_class
        try:
            gen = default_generator_class()(robot.config, settings, start["left"], start["right"],
                                            scenario.initial_double_support,
                                            scenario.final_double_support)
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
        return gen, start

    def _walk(self, sc, robot: _Robot, prep) -> Dict[str, Any]:
        gen, start = prep
        core = self.core
        dt = sc.control_period
        budget = self.spec.run.cycle_budget
        max_cycles = int(math.ceil(sc.end_time / dt)) + 10
        swing_sides = [f.side for f in sc.footsteps]
        in_process = has_checks(gen)
        # Per row (row 0 is the initial state): distance and QP status; without the in-process
        # checks also what the Python ZMP replay needs (t, waist, q, support, sole poses).
        T: List[float] = []
        W: List[np.ndarray] = []
        Q: List[np.ndarray] = []
        SUP: List[str] = []
        LS: List[np.ndarray] = []
        RS: List[np.ndarray] = []
        dist: List[float] = []
        status: List[str] = []

        def record(out) -> None:
            T.append(float(out.t))
            dist.append(float(out.min_distance))
            status.append(str(out.qp_status))
            if in_process:
                return
            W.append(out.waist)
            Q.append(np.array(out.q))
            phase = _PHASE_NAMES.get(_name(out.phase.kind), _name(out.phase.kind))
            step = int(out.phase.step)
            if phase == "single" and 0 <= step < len(swing_sides):
                SUP.append("right" if swing_sides[step] == "left" else "left")
            elif phase == "single":
                SUP.append("double" if bool(out.double_support) else _name(out.support).lower())
            else:
                SUP.append("double")
            LS.append(out.left_sole)
            RS.append(out.right_sole)

        record(gen.output())
        pending = list(sc.events)
        failure: Optional[str] = None
        outcome = None
        k = 0
        try:
            while not gen.finished():
                if gen.failure():
                    break
                if budget is not None and k >= budget:
                    outcome = "cycle_budget"
                    failure = f"exceeded its cycle budget of {budget} cycles at t = {T[-1]:.3f} s"
                    break
                if k >= max_cycles:
                    failure = f"the walk did not finish by t = {T[-1]:.3f} s " \
                              f"(end of the timeline {sc.end_time:.3f} s)"
                    break
                t_next = (k + 1) * dt
                while pending and pending[0].time <= t_next + 1e-9:
                    ev = pending.pop(0)
                    gen.change_footstep(ev.step, core.Pose2(ev.x, ev.y, ev.yaw))
                t_before = T[-1]
                out = gen.step()
                k += 1
                if float(out.t) > t_before + 1e-12:
                    record(out)
                elif not gen.failure():
                    failure = f"the generator did not advance past t = {t_before:.3f} s"
                    break
        except Exception as e:  # the generator raised inside a cycle: a failed walk (as run)
            failure = f"generator error after t = {T[-1]:.3f} s: " \
                      f"{' '.join(str(e).split()) or type(e).__name__}"

        row = _nan_row()
        row.update(walk_verdict(gen, failure))
        if outcome is not None:
            row["outcome"] = outcome
            row["failed_check"] = outcome
        row["steps_completed"] = int(gen.steps_completed())
        row["cycles"] = k
        row["relaxed_cycles"] = sum(1 for s in status[1:] if s == "relaxed")
        row["hold_cycles"] = sum(1 for s in status[1:] if s in ("hold", "invalid"))
        d = np.asarray(dist)
        d = d[np.isfinite(d)]
        row["min_distance"] = float(d.min()) if d.size else math.nan
        self._landing(row, gen, sc, start)
        if not in_process:
            row["zmp_margin"] = self._zmp_margin(robot, np.array(T), np.array(W), np.array(Q), SUP,
                                                 np.array(LS), np.array(RS))
        return row

    def _landing(self, row: Dict[str, Any], gen, sc, start) -> None:
        """Given and realized landing of the swept step, in the standing sole's frame."""
        step = self.spec.step
        fs = sc.footsteps[step]
        other = "right" if fs.side == "left" else "left"
        fps = {int(getattr(fp, "step", i)): fp for i, fp in enumerate(gen.footprints())}
        stand_given = stand_real = None
        stand_yaw_deg = 0.0
        for j in range(step - 1, -1, -1):
            if sc.footsteps[j].side == other:
                prev = sc.footsteps[j]
                stand_given, stand_yaw_deg = (prev.x, prev.y, prev.yaw), prev.yaw_deg
                fp = fps.get(j)
                stand_real = _pose3(fp.realized) if fp is not None else None
                break
        if stand_given is None:
            p = start[other]
            stand_given = stand_real = (float(p.x), float(p.y), float(p.yaw))
            stand_yaw_deg = sc.start[other].yaw_deg if sc.start is not None else math.degrees(p.yaw)
        g = relative_pose(stand_given, (fs.x, fs.y, fs.yaw))
        # yaw from the degrees as written, so that a grid value comes back exactly
        row["given_x"], row["given_y"] = g[0], g[1]
        row["given_yaw_deg"] = (fs.yaw_deg - stand_yaw_deg + 180.0) % 360.0 - 180.0
        fp = fps.get(step)
        if fp is None or stand_real is None:
            return
        given, real = _pose3(fp.given), _pose3(fp.realized)
        same = (abs(given[0] - real[0]) <= _SAME_POSITION and abs(given[1] - real[1]) <= _SAME_POSITION
                and abs(math.degrees(math.atan2(math.sin(given[2] - real[2]), math.cos(given[2] - real[2]))))
                <= _SAME_YAW_DEG)
        if same:
            row["realized_x"], row["realized_y"], row["realized_yaw_deg"] = \
                row["given_x"], row["given_y"], row["given_yaw_deg"]
            row["modified_by"] = ""
        else:
            r = relative_pose(stand_real, real)
            row["realized_x"], row["realized_y"], row["realized_yaw_deg"] = r[0], r[1], math.degrees(r[2])
            row["modified_by"] = "+".join(n for n, f in (("overlap", getattr(fp, "by_overlap", False)),
                                                         ("reach", getattr(fp, "by_reach", False))) if f)

    def _zmp_margin(self, robot: _Robot, t, waist, q, support, lsole, rsole) -> float:
        """Smallest signed distance of the multi-body ZMP inside the support polygon [m]."""
        n = len(t)
        if n < 2 * _ZMP_EDGE + 3:
            return math.nan
        z = robot.multibody.zmp(t, waist, q.reshape(n, -1)).zmp
        worst = -math.inf
        k = _ZMP_EDGE + 1
        last = n - 1 - _ZMP_EDGE
        while k < last:
            j = k
            while j < last and support[j] == support[k]:
                j += 1
            pts = []
            for side, soles in (("left", lsole), ("right", rsole)):
                if support[k] in (side, "double"):
                    M = soles[k]
                    poly = robot.polygons[side]
                    pts.append(poly @ M[:2, :2].T + M[:2, 3])
            hull = _convex_hull(np.concatenate(pts))
            worst = max(worst, float(np.max(_signed_outside(z[k:j], hull))))
            k = j
        return -worst


def has_checks(gen) -> bool:
    """Whether the generator has the in-process checks (PatternGenerator.checks())."""
    if not hasattr(gen, "checks"):
        return False
    has = getattr(gen, "has_checks", None)
    return bool(has()) if callable(has) else True


def run_uses_checks() -> bool:
    """Whether ``legmotion run`` decides with the in-process checks (its RunRecorder); until it
    does, its verdict is the walk's completion and so is a sweep point's."""
    import importlib.util
    return importlib.util.find_spec("legmotion.recorder") is not None


def walk_verdict(gen, failure: Optional[str]) -> Dict[str, Any]:
    """The verdict adapter: outcome, success, failed check, message (and the ZMP margin when the
    checks give it) of a finished walk, as ``legmotion run`` decides them.

    With the in-process checks (``PatternGenerator.checks()``: every check of
    shared/tools/check_run.py) the ZMP margin is theirs, and so is the verdict once
    ``legmotion run`` uses them; otherwise the verdict is the walk's completion (and without the
    checks the caller replays the ZMP margin in Python).
    """
    stop = failure or " ".join(str(gen.failure() or "").split())
    if not stop and not gen.finished():
        stop = "the walk stopped before the end of its timeline"
    n = len(gen.footprints())
    if not stop and gen.steps_completed() != n:
        stop = f"only {gen.steps_completed()} of {n} footsteps were completed"
    out: Dict[str, Any] = {}
    v = None
    if has_checks(gen):
        v = gen.checks().verdict(gen.footprints(), stop)
        for c in v.checks:
            if c.name == "zmp_outside_support_max":
                out["zmp_margin"] = -float(c.value)
    if v is None or not run_uses_checks():
        if not stop:
            out.update(outcome="success", success=True, failed_check="", failure="")
        else:
            out.update(outcome="failed", success=False, failed_check="completed", failure=stop)
        return out
    if bool(v.success):
        out.update(outcome="success", success=True, failed_check="", failure="")
        return out
    failed = "" if v.completed else "completed"
    if not failed:
        failed = next((c.name for c in v.checks if not c.passed and c.enforced), "")
    out.update(outcome="failed", success=False, failed_check=failed,
               failure=" ".join(str(v.failure or stop or "a check failed").split()))
    return out


def _pose3(p) -> Tuple[float, float, float]:
    return (float(p.x), float(p.y), float(p.yaw))


def _convex_hull(pts: np.ndarray) -> np.ndarray:
    """Counter-clockwise convex hull (monotone chain)."""
    pts = sorted(map(tuple, pts))
    if len(pts) < 3:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lo: list = []
    hi: list = []
    for p in pts:
        while len(lo) >= 2 and cross(lo[-2], lo[-1], p) <= 0:
            lo.pop()
        lo.append(p)
    for p in reversed(pts):
        while len(hi) >= 2 and cross(hi[-2], hi[-1], p) <= 0:
            hi.pop()
        hi.append(p)
    return np.array(lo[:-1] + hi[:-1])


def _signed_outside(points: np.ndarray, hull: np.ndarray) -> np.ndarray:
    """Per point: > 0 distance outside the CCW convex hull (by its worst edge), <= 0 inside."""
    a = hull
    e = np.roll(hull, -1, axis=0) - a
    nrm = np.stack([e[:, 1], -e[:, 0]], axis=1) / (np.linalg.norm(e, axis=1)[:, None] + 1e-15)
    d = np.einsum("ej,pej->pe", nrm, points[:, None, :] - a[None, :, :])
    return d.max(axis=1)
