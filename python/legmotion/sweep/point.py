"""One sweep point: its scenario through the in-process generator and verdict, as a table row.

A :class:`PointRunner` lives in a worker for the whole sweep: it loads each robot once
(:func:`legmotion.run.load_robot`: config, multi-body model, the compiled ``RobotModels`` every
generator of it is built on, nominal stance) and builds one generator per point; nothing is
written to disk per point. ``run(i)`` never raises: an input the scenario rules refuse is a row
with outcome ``refused``, a Python error inside the walk a row with outcome ``error``.

The walk *is* ``legmotion run``'s, by construction: the same preparation
(:func:`legmotion.run.prepare_run`), the same loop (:func:`legmotion.run.drive`: events, cycle
limit, failure messages), the same verdict (the in-process checks, as
:class:`legmotion.recorder.RunRecorder` decides them) and the same footprint rule (a realized
pose equal to the given one to 1e-9 m / 1e-7 deg is unmodified). Only the recorder differs: this
one keeps the few numbers of a row instead of writing a run folder.
"""
from __future__ import annotations

import math
import time
from collections import Counter
from typing import Any, Dict, Optional, Tuple

import numpy as np

from legmotion.sweep.spec import SweepSpec, relative_pose, standing_sole

__all__ = ["PointRunner", "RESULT_COLUMNS", "OUTCOMES", "failed_row", "walk_verdict", "zmp_margin"]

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

_EMPTY = {"str": "", "bool": False, "int": 0, "float": math.nan}


def _nan_row() -> Dict[str, Any]:
    return {name: _EMPTY[kind] for name, kind in RESULT_COLUMNS.items()}


def failed_row(outcome: str, failure: str, given: Tuple[float, float, float] = (math.nan,) * 3
               ) -> Dict[str, Any]:
    """The result row of a point that produced no walk (crashed, timed out, refused)."""
    row = _nan_row()
    row.update(outcome=outcome, failure=failure, failed_check=outcome,
               given_x=given[0], given_y=given[1], given_yaw_deg=given[2])
    return row


class _RowRecorder:
    """What a row needs of the cycles :func:`legmotion.run.drive` hands it, kept as
    :class:`~legmotion.recorder.RunRecorder` keeps them for report.json (row 0 the initial
    state; a row that does not advance in time is not recorded; the QP status of every row but
    row 0; the smallest sphere-pair distance of every row)."""

    __slots__ = ("rows", "t_last", "min_distance", "qp_status")

    def __init__(self, generator):
        self.rows = 0
        self.t_last = -math.inf
        self.min_distance = math.inf
        self.qp_status: Counter = Counter()
        self.record(generator.output())

    def record(self, out) -> None:
        t = out.t
        if not t > self.t_last:
            return
        self.t_last = t
        md = out.min_distance
        if md < self.min_distance:
            self.min_distance = md
        if self.rows > 0:
            self.qp_status[out.qp_status] += 1
        self.rows += 1


def zmp_margin(checks) -> float:
    """Smallest signed distance of the multi-body ZMP inside the support polygon [m] (negative:
    outside) over the rows the check ``zmp_outside_support_max`` takes (1 + e .. n - 2 - e, e the
    edge samples), so that ``min(zmp_margin, 0) == -zmp_outside_support_max``; NaN without such rows."""
    d = np.asarray(checks.zmp_outside())
    e = int(checks.limits.zmp_edge_samples)
    seg = d[1 + e:len(d) - 1 - e]
    return 0.0 - float(seg.max()) if seg.size else math.nan


def walk_verdict(gen, failure: Optional[str], expect_collision: bool = False) -> Dict[str, Any]:
    """Outcome, success, failed check, message and ZMP margin of a finished walk: the verdict
    ``legmotion run`` writes into report.json (:func:`legmotion.recorder._verdict`, the
    generator's in-process checks)."""
    from legmotion.recorder import _verdict
    checks = gen.checks()
    v = _verdict(checks, gen, failure, expect_collision)
    out: Dict[str, Any] = {"zmp_margin": zmp_margin(checks)}
    if v["success"]:
        out.update(outcome="success", success=True, failed_check="", failure="")
        return out
    failed = "" if v["completed"] else "completed"
    if not failed:
        failed = next((c["name"] for c in v["checks"] if not c["passed"] and c.get("enforced", True)),
                      "expect_collision" if expect_collision else "")
    out.update(outcome="failed", success=False, failed_check=failed, failure=v["failure"] or "")
    return out


class PointRunner:
    """Runs points of one sweep; build one per worker."""

    def __init__(self, spec: SweepSpec):
        self.spec = spec
        self._robots: Dict[str, Any] = {}  # name -> legmotion.run.LoadedRobot
        self._side, self._standing_given = standing_sole(spec.base, spec.step)

    # -- robots, once per worker ------------------------------------------------------------

    def robot(self, name: str):
        """The robot ``name`` loaded once (:class:`legmotion.run.LoadedRobot`)."""
        r = self._robots.get(name)
        if r is None:
            from legmotion.run import load_robot
            r = self._robots[name] = load_robot(name)
        return r

    def warm(self) -> None:
        """Loads the base scenario's robot now (a worker does before its first batch); a robot
        that cannot load is left to the points, whose rows say so."""
        try:
            self.robot(self._robot_of({}))
            if self.spec.is_closed_loop:
                import legmotion.closed_loop  # noqa: F401 - MuJoCo and the simulation, once
                import legmotion.survival  # noqa: F401
        except Exception:  # noqa: BLE001
            pass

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
        if self.spec.is_closed_loop:
            return self._run_closed_loop(i)
        wall = time.perf_counter()
        from legmotion.run import prepare_run
        from legmotion.scenario import ScenarioError, parse_scenario
        try:
            mapping = self.scenario_mapping(i)
            scenario = parse_scenario(mapping, base_dir=self.spec.base_dir)
            prep = prepare_run(scenario, loaded=self.robot(scenario.robot))
        except ScenarioError as e:
            row = failed_row("refused", " ".join(str(e).split()))
            row["wall_time_s"] = time.perf_counter() - wall
            return row
        except Exception as e:  # noqa: BLE001 - the sweep goes on; the row says what happened
            row = failed_row("error", f"{type(e).__name__}: {' '.join(str(e).split())}")
            row["wall_time_s"] = time.perf_counter() - wall
            return row
        try:
            row = self._walk(prep)
        except Exception as e:  # noqa: BLE001
            row = failed_row("error", f"{type(e).__name__}: {' '.join(str(e).split())}")
        row["wall_time_s"] = time.perf_counter() - wall
        return row

    def _run_closed_loop(self, i: int) -> Dict[str, Any]:
        """A closed-loop point (legmotion.sweep.closed_point): simulate --closed-loop and the
        survival test; the row has the closed-loop columns too."""
        from legmotion.scenario import ScenarioError, parse_scenario
        from legmotion.sweep import closed_point
        wall = time.perf_counter()
        row = _nan_row()
        row.update(closed_point.empty_columns())
        try:
            params = self.spec.point(i)
            scenario = parse_scenario(self.scenario_mapping(i), base_dir=self.spec.base_dir)
            controller = params.get("controller", self.spec.closed_loop.controller)
            self._given(row, scenario, params)
        except ScenarioError as e:
            row.update(failed_row("refused", " ".join(str(e).split())))
            row["wall_time_s"] = time.perf_counter() - wall
            return row
        except Exception as e:  # noqa: BLE001
            row.update(failed_row("error", f"{type(e).__name__}: {' '.join(str(e).split())}"))
            row["wall_time_s"] = time.perf_counter() - wall
            return row
        given = (row["given_x"], row["given_y"], row["given_yaw_deg"])
        try:
            res = closed_point.run_point(scenario, controller, self.spec.closed_loop.noise, row)
            self._closed_landing(row, scenario, params, res.footprints)
        except (ScenarioError, ValueError) as e:  # refused by run_closed_loop (a controller name)
            row.update(failed_row("refused", " ".join(str(e).split()), given))
        except Exception as e:  # noqa: BLE001
            row.update(failed_row("error", f"{type(e).__name__}: {' '.join(str(e).split())}", given))
        row["wall_time_s"] = time.perf_counter() - wall
        return row

    def _given(self, row: Dict[str, Any], sc, params: Dict[str, Any]) -> None:
        """The given landing of the swept step in the standing sole's frame (closed-loop rows,
        before the run; :meth:`_closed_landing` completes them from the run's footprints)."""
        fs = sc.footsteps[self.spec.step]
        stand = self.standing_pose(params)
        g = relative_pose(stand, (fs.x, fs.y, fs.yaw))
        row["given_x"], row["given_y"] = g[0], g[1]
        row["given_yaw_deg"] = math.degrees(g[2])

    def _walk(self, prep) -> Dict[str, Any]:
        from legmotion.run import drive
        sc, gen = prep.scenario, prep.generator
        rec = _RowRecorder(gen)
        budget = self.spec.run.cycle_budget
        failure, _ = drive(prep, rec, progress=False, cycle_budget=budget)
        row = _nan_row()
        row.update(walk_verdict(gen, failure, sc.expect_collision))
        cycles = max(rec.rows - 1, 0)
        if budget is not None and cycles >= budget and not gen.finished():
            row.update(outcome="cycle_budget", failed_check="cycle_budget")
        row["steps_completed"] = int(gen.steps_completed())
        row["cycles"] = cycles
        row["relaxed_cycles"] = rec.qp_status.get("relaxed", 0)
        row["hold_cycles"] = rec.qp_status.get("hold", 0) + rec.qp_status.get("invalid", 0)
        row["min_distance"] = float(rec.min_distance) if math.isfinite(rec.min_distance) else math.nan
        self._landing(row, gen, sc, prep.start)
        return row

    def _landing(self, row: Dict[str, Any], gen, sc, start) -> None:
        """Given and realized landing of the swept step, in the standing sole's frame."""
        fps = {}
        for i, fp in enumerate(gen.footprints()):
            reasons = [n for n, f in (("overlap", getattr(fp, "by_overlap", False)),
                                      ("reach", getattr(fp, "by_reach", False))) if f]
            fps[int(getattr(fp, "step", i))] = (_pose3(fp.given), _pose3(fp.realized), reasons)
        other = "right" if sc.footsteps[self.spec.step].side == "left" else "left"
        p = start[other]
        start_yaw_deg = sc.start[other].yaw_deg if sc.start is not None else math.degrees(p.yaw)
        self._fill_landing(row, sc, fps, (float(p.x), float(p.y), float(p.yaw)), start_yaw_deg)

    def _closed_landing(self, row: Dict[str, Any], sc, params: Dict[str, Any], footprints) -> None:
        """Realized landing of the swept step of a closed-loop point from its run's
        ``footprints.json`` entries (``ClosedLoopResult.footprints``), as :meth:`_landing`."""
        fps = {int(e["step"]): (_pose3d(e["given"]), _pose3d(e["realized"]), list(e["modified_by"]))
               for e in footprints}
        stand = self.standing_pose(params)
        self._fill_landing(row, sc, fps, stand, math.degrees(stand[2]))

    def _fill_landing(self, row, sc, fps, start_pose, start_yaw_deg) -> None:
        """The landing columns from the footprints ``fps`` (step -> given pose, realized pose,
        reasons; poses (x, y, yaw [rad]) in the world) and the standing sole's start pose. The
        realized landing is relative to the standing sole as realized. A footprint whose given
        pose is not the scenario's (moved by the closed loop's controller, e.g. the stepper) has
        ``controller`` in ``modified_by``."""
        step = self.spec.step
        fs = sc.footsteps[step]
        other = "right" if fs.side == "left" else "left"
        stand_given = stand_real = None
        stand_yaw_deg = 0.0
        for j in range(step - 1, -1, -1):
            if sc.footsteps[j].side == other:
                prev = sc.footsteps[j]
                stand_given, stand_yaw_deg = (prev.x, prev.y, prev.yaw), prev.yaw_deg
                fp = fps.get(j)
                stand_real = fp[1] if fp is not None else None
                break
        if stand_given is None:
            stand_given = stand_real = start_pose
            stand_yaw_deg = start_yaw_deg
        g = relative_pose(stand_given, (fs.x, fs.y, fs.yaw))
        # yaw from the degrees as written, so that a grid value comes back exactly
        row["given_x"], row["given_y"] = g[0], g[1]
        row["given_yaw_deg"] = (fs.yaw_deg - stand_yaw_deg + 180.0) % 360.0 - 180.0
        fp = fps.get(step)
        if fp is None or stand_real is None:
            return
        from legmotion.recorder import _same_pose
        given, real, reasons = fp
        if _same_pose(_yaw_deg(given), _yaw_deg(real)):  # as footprints.json
            if _same_pose(_yaw_deg(given), {"x": fs.x, "y": fs.y, "yaw_deg": fs.yaw_deg}):
                row["realized_x"], row["realized_y"], row["realized_yaw_deg"] = \
                    row["given_x"], row["given_y"], row["given_yaw_deg"]
                row["modified_by"] = ""
                return
        r = relative_pose(stand_real, real)
        row["realized_x"], row["realized_y"], row["realized_yaw_deg"] = r[0], r[1], math.degrees(r[2])
        moved = not _same_pose(_yaw_deg(given), {"x": fs.x, "y": fs.y, "yaw_deg": fs.yaw_deg})
        row["modified_by"] = "+".join((["controller"] if moved else []) + reasons)


def _pose3d(d: Dict[str, float]) -> Tuple[float, float, float]:
    """(x, y, yaw [rad]) of a footprints.json pose."""
    return (float(d["x"]), float(d["y"]), math.radians(float(d["yaw_deg"])))


def _yaw_deg(p: Tuple[float, float, float]) -> Dict[str, float]:
    return {"x": p[0], "y": p[1], "yaw_deg": math.degrees(p[2])}


def _pose3(p) -> Tuple[float, float, float]:
    return (float(p.x), float(p.y), float(p.yaw))
