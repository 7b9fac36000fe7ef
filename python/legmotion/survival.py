"""Surviving a push, defined once (issue 19 item 4; docs/simulation.md, "Pushes"), and the search
for the largest survivable impulse (item 5).

A closed-loop run survives a push at ``push_time`` when, on the simulated (ground-truth) robot:

1. it stays up: the waist stays above 0.8 of its initial height and tilts less than 10 deg;
2. nothing but the soles touches the ground: in the MuJoCo model only the foot boxes collide, so
   a body on the ground shows as criterion 1; a foot touching with more than its sole shows as
   a sole carrying load while tilted more than 10 deg from the ground;
3. it takes at least three steps after the push (F/T touch-downs of footsteps planned to land
   after ``push_time``);
4. it ends standing: over the last 1 s of the run it stays up and its DCM (whole-body COM from
   the simulated joint angles and waist pose, ``c + c'/omega``) stays inside the support polygon
   of the soles on the ground (their simulated poses);
5. its legs never come closer than d_s - 7 mm (the collision spheres on the simulated joint
   angles).

``survival(result, push_time)`` returns every criterion with its numbers and ``survived``.
"""
from __future__ import annotations

import math
from typing import Any, Callable, Dict, List, Optional, Sequence

import numpy as np

#: The thresholds of the definition above (one place).
SURVIVAL_LIMITS: Dict[str, float] = {
    "waist_height_ratio": 0.8, "max_tilt_deg": 10.0, "max_sole_tilt_deg": 10.0,
    "steps_after_push": 3, "final_standing_time": 1.0, "distance_margin": 0.007,
    "sole_load": 50.0}

#: Push directions in the walk's frame (x forward, y left), for a push while the right foot
#: swings (left standing): inward = +y (toward the standing leg), outward = -y, and the diagonals.
DIRECTIONS: Dict[str, Sequence[float]] = {
    "forward": (1.0, 0.0), "backward": (-1.0, 0.0), "inward": (0.0, 1.0), "outward": (0.0, -1.0),
    "forward_inward": (math.sqrt(0.5), math.sqrt(0.5)), "forward_outward": (math.sqrt(0.5), -math.sqrt(0.5)),
    "backward_inward": (-math.sqrt(0.5), math.sqrt(0.5)),
    "backward_outward": (-math.sqrt(0.5), -math.sqrt(0.5))}


def _quat_R(q) -> np.ndarray:
    from legmotion.closed_loop import _quat_xyzw_to_R
    return _quat_xyzw_to_R(np.asarray(q, dtype=float))


def _hull_contains(points: np.ndarray, p: np.ndarray) -> bool:
    from legmotion.hull import convex_hull_2d as _hull
    from legmotion.simulate import _signed_margin
    return _signed_margin(p, _hull(points)) >= 0.0


def survival(result, push_time: float) -> Dict[str, Any]:
    """The survival criteria of a :class:`~legmotion.closed_loop.ClosedLoopResult`."""
    from legmotion.multibody_zmp import MultibodyModel
    from legmotion.simulate import SIDES

    L = SURVIVAL_LIMITS
    c, rep = result.columns, result.report
    t = np.asarray(c["t"], dtype=float)
    n = len(t)
    robot = rep["robot"]
    z = np.asarray(c["gt_waist_z"], dtype=float)
    tilt = np.asarray(c["gt_tilt_deg"], dtype=float)
    ratio = float(np.min(z / z[0]))
    up = ratio >= L["waist_height_ratio"] and float(np.max(tilt)) < L["max_tilt_deg"]
    out: Dict[str, Any] = {"push_time": push_time, "limits": dict(L)}
    out["stays_up"] = {"ok": bool(up), "min_waist_height_ratio": ratio, "max_tilt_deg": float(np.max(tilt))}

    # 2. soles only: a loaded sole flat on the ground
    worst = 0.0
    for side, f, p in (("left", "lforce_z", "lsole"), ("right", "rforce_z", "rsole")):
        fz = np.asarray(c[f"gt_{f}"], dtype=float)
        for k in np.nonzero(fz > L["sole_load"])[0]:
            R = _quat_R([c[f"gt_{p}_{a}"][k] for a in ("qx", "qy", "qz", "qw")])
            worst = max(worst, math.degrees(math.acos(max(-1.0, min(1.0, R[2, 2])))))
    out["soles_only"] = {"ok": bool(up and worst <= L["max_sole_tilt_deg"]), "max_loaded_sole_tilt_deg": worst}

    # 3. steps after the push
    after = [s for s in rep["closed_loop"]["touchdown_timing"] if s["planned"] > push_time]
    taken = [s for s in after if s["detected"] is not None]
    out["steps_after_push"] = {"ok": len(taken) >= L["steps_after_push"], "planned": len(after),
                               "taken": len(taken)}

    # 4. ends standing with the DCM inside the support polygon, over the last second
    mb = MultibodyModel.from_robot_info(robot)
    names = list(robot["joint_names"])
    waist = np.column_stack([c[f"gt_waist_{a}"] for a in ("x", "y", "z", "qx", "qy", "qz", "qw")])
    q = np.column_stack([c[f"gt_q_{j}"] for j in names])
    k0 = int(np.searchsorted(t, t[-1] - L["final_standing_time"] - 1e-9))
    end_ok = bool(t[-1] - t[0] >= L["final_standing_time"] and up)
    mz = mb.zmp(t[k0:], waist[k0:], q[k0:])
    zc = float(np.mean(mz.com[:, 2]))
    omega = math.sqrt(9.81 / zc)
    dcm = mz.com[:, :2] + mz.com_velocity[:, :2] / omega
    poly = np.asarray(robot["sole_polygon"], dtype=float)
    worst_margin = math.inf
    from legmotion.hull import convex_hull_2d as _hull
    from legmotion.simulate import _signed_margin
    for j, k in enumerate(range(k0, n)):
        pts = []
        for side, f, p in (("left", "lforce_z", "lsole"), ("right", "rforce_z", "rsole")):
            if c[f"gt_{f}"][k] <= L["sole_load"]:
                continue
            R = _quat_R([c[f"gt_{p}_{a}"][k] for a in ("qx", "qy", "qz", "qw")])
            o = np.array([c[f"gt_{p}_{a}"][k] for a in ("x", "y", "z")])
            pts += [(R @ np.array([v[0], v[1], 0.0]) + o)[:2] for v in poly]
        if len(pts) < 3:
            worst_margin = -math.inf
            break
        worst_margin = min(worst_margin, _signed_margin(dcm[j], _hull(np.array(pts))))
    out["ends_standing"] = {"ok": bool(end_ok and worst_margin >= 0.0), "window_s": float(t[-1] - t[k0]),
                            "min_dcm_margin": worst_margin}

    # 5. legs apart
    qs = mb.configurations(waist, q)
    d = mb.sphere_pair_distances(qs, robot["collision_spheres"], robot["collision_pairs"])
    dmin = float(np.min(d)) if d.size else math.inf
    ds = float(robot["safety_distance"])
    out["legs_apart"] = {"ok": dmin >= ds - L["distance_margin"], "min_distance": dmin,
                         "bound": ds - L["distance_margin"]}
    out["survived"] = all(out[k]["ok"] for k in ("stays_up", "soles_only", "steps_after_push",
                                                 "ends_standing", "legs_apart"))
    return out


def push_direction(name: str, swinging: str = "right") -> np.ndarray:
    """The unit push direction ``name`` (DIRECTIONS) in the walk frame; for a push while the
    left foot swings, inward and outward are mirrored (inward = toward the standing leg)."""
    if name not in DIRECTIONS:
        raise ValueError(f"direction: unknown {name!r} ({', '.join(DIRECTIONS)})")
    d = np.array(DIRECTIONS[name], dtype=float)
    if swinging == "left":
        d[1] = -d[1]
    return d


def survivable_impulse(run: Callable[[float], Dict[str, Any]], step: float = 2.0,
                       resolution: float = 0.5, max_impulse: float = 60.0) -> Dict[str, Any]:
    """The largest impulse [N s] for which ``run(impulse)`` (a survival dict) survives: a scan in
    ``step`` increments from ``step`` until two failures in a row (or ``max_impulse``), then
    bisection between the last success below the first failure and that failure, down to
    ``resolution``. Every trial is kept; a success above a failure is flagged ``non_monotone``
    (the answer stays the bisection below the first failure; the later successes are listed)."""
    trials: List[Dict[str, Any]] = []

    def trial(j: float) -> bool:
        s = run(j)
        trials.append({"impulse": j, "survived": bool(s["survived"]),
                       "failed": [k for k in ("stays_up", "soles_only", "steps_after_push",
                                              "ends_standing", "legs_apart") if not s[k]["ok"]]})
        return bool(s["survived"])

    # scan: on until two failures in a row (or max_impulse), so that a success above a failure
    # is seen
    lo, hi = 0.0, None
    j, misses = step, 0
    while j <= max_impulse + 1e-9 and misses < 2:
        if trial(j):
            misses = 0
            if hi is None:
                lo = j
        else:
            misses += 1
            if hi is None:
                hi = j
        j += step
    if hi is not None:  # bisection between the last success before the first failure and it
        a, b = lo, hi
        while b - a > resolution + 1e-9:
            m = 0.5 * (a + b)
            if trial(m):
                a = m
            else:
                b = m
        lo = a
    # non-monotone: any success above the smallest failure
    fails = [x["impulse"] for x in trials if not x["survived"]]
    first_fail = min(fails) if fails else None
    above = [x["impulse"] for x in trials if x["survived"] and first_fail is not None and x["impulse"] > first_fail]
    return {"survivable_impulse": lo, "first_failure": hi, "resolution": resolution, "step": step,
            "max_impulse": max_impulse, "reached_max": hi is None, "non_monotone": bool(above),
            "successes_above_a_failure": above, "trials": sorted(trials, key=lambda x: x["impulse"])}


def push_trial(scenario, direction: str, push_time: float, impulse: float, duration: float = 0.1,
               controller: Any = "stabilizer", settings=None, stepper: Optional[Dict[str, Any]] = None,
               keep_result: bool = False) -> Dict[str, Any]:
    """One closed-loop run of ``scenario`` with one push (``impulse`` N s over ``duration`` s in
    ``direction``, at ``push_time``); its survival dict (plus ``impulse`` and ``direction``).
    ``controller``: as run_closed_loop takes it ("pass_through", "stabilizer", "stepper", a
    controller or a callable gen -> controller); ``stepper``: StepperSettings overrides for
    "stepper" (``{"forbid_crossing": True}``, ``{"adapt_timing": False}``). ``keep_result``: the
    ClosedLoopResult under ``result``."""
    import dataclasses

    from legmotion.closed_loop import ClosedLoopSettings, run_closed_loop
    from legmotion.scenario import PushSpec

    sw = _swinging(scenario, push_time)
    d = push_direction(direction, sw or "right")
    f = impulse / duration
    st = dataclasses.replace(settings) if settings is not None else ClosedLoopSettings()
    st.pushes = list(st.pushes) + [PushSpec(push_time, float(f * d[0]), float(f * d[1]), duration, 0)]
    if stepper:
        st.stepper = {**st.stepper, **stepper}
    sc = dataclasses.replace(scenario, pushes=())
    res = run_closed_loop(sc, None, controller=controller, settings=st)
    out = survival(res, push_time)
    out.update({"impulse": impulse, "direction": direction, "swinging": sw,
                "angular_impulse_about_com": res.report["closed_loop"]["pushes"][0]["angular_impulse_about_com"]})
    out["checks_ok"] = _checks_ok(res)
    out["stepper"] = res.report["closed_loop"].get("stepper")
    if keep_result:
        out["result"] = res
    return out


def _checks_ok(res) -> Optional[bool]:
    """Every in-process check of the closed-loop run true (report "checks"), None when absent."""
    ch = res.report.get("checks")
    if not isinstance(ch, dict):
        return None
    return all(bool(v.get("passed", False)) if isinstance(v, dict) else bool(v) for v in ch.values())


def _swinging(scenario, t: float) -> Optional[str]:
    for i, s in enumerate(scenario.footsteps):
        t0 = scenario.step_start(i)
        if t0 <= t < t0 + s.single_support:
            return s.side
    return None


def main(argv: Optional[List[str]] = None) -> int:
    """``python -m legmotion.survival [--scenario FILE] [--time T] [--controller C] DIRECTION...``:
    the survivable impulse for each direction (one JSON line each)."""
    import argparse
    import json
    import os

    from legmotion.scenario import load_scenario

    ap = argparse.ArgumentParser(prog="python -m legmotion.survival", description=main.__doc__.split("\n")[0])
    ap.add_argument("directions", nargs="*", default=list(DIRECTIONS), help=", ".join(DIRECTIONS))
    ap.add_argument("--scenario", default=os.path.join(os.getcwd(), "scenarios", "push_walk.yaml"))
    ap.add_argument("--time", type=float, default=3.0, help="push time [s] (default 3.0: the right foot swings)")
    ap.add_argument("--duration", type=float, default=0.1)
    ap.add_argument("--controller", default="stabilizer", choices=("stabilizer", "pass_through"))
    ap.add_argument("--max-impulse", type=float, default=40.0)
    args = ap.parse_args(argv)
    sc = load_scenario(args.scenario)
    for d in args.directions:
        r = survivable_impulse(lambda j: push_trial(sc, d, args.time, j, args.duration, args.controller),
                               max_impulse=args.max_impulse)
        print(json.dumps({"direction": d, "controller": args.controller, "push_time": args.time,
                          **{k: r[k] for k in ("survivable_impulse", "first_failure", "non_monotone",
                                               "successes_above_a_failure", "reached_max")},
                          "trials": [(x["impulse"], x["survived"]) for x in r["trials"]]}), flush=True)
    return 0


if __name__ == "__main__":
    import sys
    sys.exit(main())
