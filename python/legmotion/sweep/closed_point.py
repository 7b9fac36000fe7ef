"""One closed-loop sweep point (pushes, controllers): ``legmotion simulate --closed-loop`` and the
survival test of "Pushes, part 1", as a table row.

The walk *is* ``legmotion simulate POINT.yaml --closed-loop --controller C`` (``--no-noise`` when
the spec says ``closed_loop: {noise: false}``) by construction: the same function
(:func:`legmotion.closed_loop.run_closed_loop`) on the same scenario (the point's mapping, its
push in ``pushes:``) with the settings the command line builds, only without a run folder. The
survival test is :func:`legmotion.survival.survival` at the time of the swept push (the base
scenario's first push; 0 when the scenario has none), as ``push_trial`` applies it.

What a worker keeps between points: the imports (MuJoCo, the compiled core, the robot
description parsers), which are most of a fresh process's start. ``run_closed_loop`` builds the
MuJoCo model and the generator per point, as ``simulate`` does (measured on push_walk.yaml: the
model 9 ms, the generator and its robot 21 ms, of a 2.5 s point; docs/sweeps.md).
"""
from __future__ import annotations

import math
from typing import Any, Dict, Optional

__all__ = ["CLOSED_LOOP_COLUMNS", "SURVIVAL_CRITERIA", "run_point", "closed_loop_verdict"]

#: Columns of closed-loop sweeps after :data:`legmotion.sweep.point.RESULT_COLUMNS`.
CLOSED_LOOP_COLUMNS: Dict[str, str] = {
    "controller_name": "str",  # the controller that ran (ControlLoop's name of it)
    "survived": "bool",  # legmotion.survival.survival(...)["survived"]
    "survival_failed": "str",  # its first failed criterion ("" when it survived)
    "stayed_up": "bool",  # the simulation's fall test (a fall fails the closed-loop verdict)
    "fall_time": "float",  # [s], NaN when it stayed up
    "min_waist_height_ratio": "float",
    "max_tilt_deg": "float",
    "steps_after_push": "int",  # footsteps planned after the push time that touched down
    "min_dcm_margin": "float",  # over the last second [m] (<0: DCM outside the support polygon)
    "applied_fx": "float", "applied_fy": "float",  # the swept push as run [N, world axes]
    "applied_time": "float", "applied_duration": "float",  # [s]
    "applied_impulse": "float",  # |impulse| the simulation applied [N s]
    "applied_direction_deg": "float",  # direction of the force in the world [deg]
    "push_swing_foot": "str",  # the foot swinging at the push time ("" in double support)
}

#: The survival criteria in the order of legmotion.survival's definition.
SURVIVAL_CRITERIA = ("stays_up", "soles_only", "steps_after_push", "ends_standing", "legs_apart")

_EMPTY = {"str": "", "bool": False, "int": 0, "float": math.nan}


def empty_columns() -> Dict[str, Any]:
    return {name: _EMPTY[kind] for name, kind in CLOSED_LOOP_COLUMNS.items()}


def closed_loop_verdict(report: Dict[str, Any]) -> Dict[str, Any]:
    """outcome, success, failed check and message of a closed-loop run from its report (as
    report.json of ``simulate --closed-loop`` has it): a fall is the check ``fell``; else the
    first enforced check that failed; else ``completed`` (the walk stopped short)."""
    if report["success"]:
        return {"outcome": "success", "success": True, "failed_check": "", "failure": ""}
    if not report["simulation"]["stayed_up"]:
        failed = "fell"
    else:
        failed = next((n for n, c in report["checks"].items()
                       if not c["passed"] and c.get("enforced", True)), "completed")
    return {"outcome": "failed", "success": False, "failed_check": failed,
            "failure": " ".join(str(report["failure"] or "").split())}


def swept_push(scenario):
    """The push the sweep sets (the first one written in the scenario), or None."""
    return next((p for p in scenario.pushes if p.order == 0), None)


def run_point(scenario, controller: str, noise: bool, row: Dict[str, Any]):
    """Runs ``scenario`` closed loop and fills ``row`` (a result row with every column but the
    landing's) in place; returns the run (``ClosedLoopResult``: its ``footprints`` give the
    landing). Raises what ``run_closed_loop`` raises (the caller records it)."""
    from legmotion.closed_loop import ClosedLoopSettings, run_closed_loop
    from legmotion.survival import _swinging, survival

    settings = ClosedLoopSettings(noise={} if noise else {"enabled": False})
    res = run_closed_loop(scenario, None, controller=controller, settings=settings)
    rep = res.report
    row.update(closed_loop_verdict(rep))
    m = rep["metrics"]
    qp = m.get("qp_status") or {}
    row["steps_completed"] = int(rep["steps_completed"])
    row["cycles"] = int(m["cycles"])
    row["relaxed_cycles"] = int(qp.get("relaxed", 0))
    row["hold_cycles"] = int(qp.get("hold", 0) + qp.get("invalid", 0))
    row["min_distance"] = float(m["min_distance"])
    # min(margin, 0): the report keeps the largest distance outside, not the per-row distances
    row["zmp_margin"] = 0.0 - float(rep["checks"]["zmp_outside_support_max"]["value"])
    row["controller_name"] = str(rep["closed_loop"]["controller"])
    sim = rep["simulation"]
    row["stayed_up"] = bool(sim["stayed_up"])
    row["fall_time"] = math.nan if sim["fall_time"] is None else float(sim["fall_time"])

    p = swept_push(scenario)
    s = survival(res, p.time if p is not None else 0.0)
    row["survived"] = bool(s["survived"])
    row["survival_failed"] = next((k for k in SURVIVAL_CRITERIA if not s[k]["ok"]), "")
    row["min_waist_height_ratio"] = float(s["stays_up"]["min_waist_height_ratio"])
    row["max_tilt_deg"] = float(s["stays_up"]["max_tilt_deg"])
    row["steps_after_push"] = int(s["steps_after_push"]["taken"])
    row["min_dcm_margin"] = float(s["ends_standing"]["min_dcm_margin"])
    if p is not None:
        entry = _push_entry(rep["closed_loop"]["pushes"], p)
        row["applied_fx"], row["applied_fy"] = float(p.fx), float(p.fy)
        row["applied_time"], row["applied_duration"] = float(p.time), float(p.duration)
        row["applied_direction_deg"] = math.degrees(math.atan2(p.fy, p.fx))
        if entry is not None:
            row["applied_impulse"] = math.hypot(*entry["applied_impulse"])
        row["push_swing_foot"] = _swinging(scenario, p.time) or ""
    return res


def _push_entry(log, p) -> Optional[Dict[str, Any]]:
    for e in log:
        if e["time"] == p.time and e["fx"] == p.fx and e["fy"] == p.fy and e["duration"] == p.duration:
            return e
    return None
