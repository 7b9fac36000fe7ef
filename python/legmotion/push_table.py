"""The survivable-impulse table of push recovery (issue 20 item 3; docs/push_recovery.md):
``python -m legmotion.push_table`` measures, on scenarios/push_walk.yaml, the largest survivable
impulse of a 0.1 s push centred on mid single support of the third step (right foot swinging)
in eight directions for every configuration below, in one run, and writes the table (JSON and
Markdown), the polar plot and the figure of one inward recovery.

Configurations: open loop (pass_through); the stabilizer without stepping; the stepper with
crossing forbidden; the stepper with crossing allowed; the two steppers again with step timing
fixed (``adapt_timing = False``). Search per (configuration, direction): trials at ``start``,
doubling until the first failure (or ``max_impulse``), then bisection between the last success
and that failure down to ``resolution`` N s (survival: legmotion.survival)."""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple

#: (name, controller, stepper overrides); the order of the table's columns.
CONFIGS: List[Tuple[str, str, Optional[Dict[str, Any]]]] = [
    ("open_loop", "pass_through", None),
    ("stabilizer", "stabilizer", None),
    ("stepping_forbidden", "stepper", {"forbid_crossing": True}),
    ("stepping_allowed", "stepper", {}),
    ("stepping_forbidden_fixed_timing", "stepper", {"forbid_crossing": True, "adapt_timing": False}),
    ("stepping_allowed_fixed_timing", "stepper", {"adapt_timing": False}),
]

#: The push: 0.1 s centred on mid single support of the third step (2.8-3.6 s): 3.15-3.25 s.
PUSH_TIME = 3.15
DURATION = 0.1


def _scenario_path() -> str:
    here = os.path.dirname(os.path.abspath(__file__))
    for root in (os.getcwd(), os.path.dirname(os.path.dirname(here))):
        p = os.path.join(root, "scenarios", "push_walk.yaml")
        if os.path.exists(p):
            return p
    raise FileNotFoundError("scenarios/push_walk.yaml (run from the repository, or pass --scenario)")


def trial(args) -> Dict[str, Any]:
    """One push trial (in a worker): (scenario file, config name, direction, impulse)."""
    path, cfg, direction, impulse = args
    from legmotion.scenario import load_scenario
    from legmotion.survival import push_trial
    name, controller, stepper = next(c for c in CONFIGS if c[0] == cfg)
    t0 = time.process_time()
    r = push_trial(load_scenario(path), direction, PUSH_TIME, float(impulse), DURATION,
                   controller=controller, stepper=stepper)
    st = r.get("stepper") or {}
    return {"config": cfg, "direction": direction, "impulse": float(impulse), "survived": bool(r["survived"]),
            "failed": [k for k in ("stays_up", "soles_only", "steps_after_push", "ends_standing", "legs_apart")
                       if not r[k]["ok"]],
            "checks_ok": r.get("checks_ok"), "min_distance": r["legs_apart"]["min_distance"],
            "crossing_steps": [c["step"] for c in st.get("realized_crossing_steps", [])],
            "refused": (st.get("stats") or {}).get("refused"),
            "cpu_s": time.process_time() - t0}


def _search_state(start: float, max_impulse: float, resolution: float):
    return {"lo": 0.0, "hi": None, "next": start, "done": False, "trials": []}


def _advance(s, res, max_impulse: float, resolution: float) -> None:
    """After trial ``res`` at s["next"]: the next impulse to try, or done."""
    j = res["impulse"]
    s["trials"].append(res)
    if s["hi"] is None:  # doubling
        if res["survived"]:
            s["lo"] = j
            if j >= max_impulse - 1e-9:
                s["done"] = True
                return
            s["next"] = min(2.0 * j, max_impulse)
            return
        s["hi"] = j
    else:
        if res["survived"]:
            s["lo"] = j
        else:
            s["hi"] = j
    if s["hi"] - s["lo"] <= resolution + 1e-9:
        s["done"] = True
        return
    s["next"] = round(0.5 * (s["lo"] + s["hi"]) * 4.0) / 4.0  # quarter N s grid


def measure(path: str, configs: Sequence[str], directions: Sequence[str], start: float, max_impulse: float,
            resolution: float, workers: int, log=sys.stderr,
            fixed_timing_directions: Optional[Sequence[str]] = None) -> Dict[str, Any]:
    """Every (configuration, direction) search, interleaved over ``workers`` processes."""
    import multiprocessing as mp

    searches = {(c, d): _search_state(start, max_impulse, resolution) for c in configs for d in directions
                if not (c.endswith("fixed_timing") and fixed_timing_directions is not None
                        and d not in fixed_timing_directions)}
    wall = time.perf_counter()
    ctx = mp.get_context("fork")
    with ctx.Pool(workers) as pool:
        pending = {}
        def submit():
            for key, s in searches.items():
                if not s["done"] and key not in pending.values():
                    pending[pool.apply_async(trial, ((path, key[0], key[1], s["next"]),))] = key
        submit()
        while pending:
            time.sleep(0.05)
            for a in [a for a in pending if a.ready()]:
                key = pending.pop(a)
                res = a.get()
                _advance(searches[key], res, max_impulse, resolution)
                log.write(f"  {key[0]:34s} {key[1]:17s} {res['impulse']:5.2f} N s "
                          f"{'survived' if res['survived'] else 'fell: ' + ','.join(res['failed'])}\n")
                log.flush()
            submit()
    wall = time.perf_counter() - wall
    table: Dict[str, Dict[str, Any]] = {}
    for (c, d), s in searches.items():
        fails = [t["impulse"] for t in s["trials"] if not t["survived"]]
        first_fail = min(fails) if fails else None
        above = sorted(t["impulse"] for t in s["trials"] if t["survived"] and first_fail is not None
                       and t["impulse"] > first_fail)
        ok = [t for t in s["trials"] if t["survived"] and abs(t["impulse"] - s["lo"]) < 1e-9]
        table.setdefault(c, {})[d] = {
            "survivable_impulse": s["lo"], "first_failure": s["hi"], "reached_max": s["hi"] is None,
            "non_monotone": bool(above), "successes_above_a_failure": above,
            "crossing_steps_at_max": ok[0]["crossing_steps"] if ok else [],
            "min_distance_at_max": ok[0]["min_distance"] if ok else None,
            "checks_ok_at_max": ok[0]["checks_ok"] if ok else None,
            "trials": [(t["impulse"], t["survived"]) for t in sorted(s["trials"], key=lambda t: t["impulse"])]}
    n = sum(len(s["trials"]) for s in searches.values())
    cpu = sum(t["cpu_s"] for s in searches.values() for t in s["trials"])
    return {"scenario": os.path.basename(path), "push_time": PUSH_TIME, "duration": DURATION,
            "resolution": resolution, "start": start, "max_impulse": max_impulse, "workers": workers,
            "trials": n, "wall_time_s": wall, "cpu_time_s": cpu, "table": table}


def markdown(result: Dict[str, Any]) -> str:
    """The table: rows directions, columns configurations, impulses in N s."""
    table = result["table"]
    cfgs = [c for c, _, _ in CONFIGS if c in table]
    dirs = list(table[cfgs[0]].keys())
    head = "| direction | " + " | ".join(c.replace("_", " ") for c in cfgs) + " |"
    lines = [head, "|---" * (len(cfgs) + 1) + "|"]
    for d in dirs:
        cells = []
        for c in cfgs:
            e = table[c].get(d)
            if e is None:
                cells.append("-")
                continue
            v = f"{e['survivable_impulse']:.1f}" + ("+" if e["reached_max"] else "")
            if e["non_monotone"]:
                v += "*"
            if e["crossing_steps_at_max"]:
                v += " (x)"
            cells.append(v)
        lines.append(f"| {d.replace('_', ' ')} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def polar_plot(result: Dict[str, Any], path: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from legmotion.survival import DIRECTIONS
    table = result["table"]
    dirs = list(next(iter(table.values())).keys())
    ang = [math.atan2(DIRECTIONS[d][1], DIRECTIONS[d][0]) for d in dirs]
    order = np.argsort(ang)
    fig = plt.figure(figsize=(6.4, 5.6))
    ax = fig.add_subplot(111, projection="polar")
    for c, _, _ in CONFIGS:
        if c not in table:
            continue
        ks = [k for k in order if dirs[k] in table[c]]
        r = [table[c][dirs[k]]["survivable_impulse"] for k in ks]
        a = [ang[k] for k in ks]
        ls = "--" if c.endswith("fixed_timing") else "-"
        ax.plot(a + a[:1], r + r[:1], ls, marker="o", ms=3, label=c.replace("_", " "))
    ax.set_title("survivable impulse [N s], push_walk, right foot swinging\n(0 deg forward, 90 deg inward = +y)",
                 fontsize=9)
    ax.legend(loc="lower left", bbox_to_anchor=(-0.25, -0.2), fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def recovery_figure(scenario, result, push, path: str, title: str = "", t_range=(2.4, 6.0)) -> Dict[str, Any]:
    """One push recovery: the ground plane (footsteps planned and realized, DCM and ZMP paths),
    the lateral DCM and ZMP over time, and the legs' distance (the simulated robot)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from legmotion.closed_loop import POSE
    from legmotion.multibody_zmp import MultibodyModel

    c, rep = result.columns, result.report
    robot = rep["robot"]
    t = np.asarray(c["t"], dtype=float)
    names = list(robot["joint_names"])
    mb = MultibodyModel.from_robot_info(robot)
    waist = np.column_stack([c[f"gt_waist_{a}"] for a in POSE])
    q = np.column_stack([c[f"gt_q_{j}"] for j in names])
    mz = mb.zmp(t, waist, q)
    omega = math.sqrt(9.81 / float(np.mean(mz.com[:, 2])))
    dcm = mz.com[:, :2] + mz.com_velocity[:, :2] / omega
    zmp = np.column_stack([c["gt_zmp_x"], c["gt_zmp_y"]]).astype(float)
    dist = mb.sphere_pair_distances(mb.configurations(waist, q), robot["collision_spheres"],
                                    robot["collision_pairs"])
    dmin = dist.min(axis=1) if dist.ndim == 2 else np.asarray(dist)
    ds = float(robot["safety_distance"])
    k = (t >= t_range[0]) & (t <= t_range[1])
    poly = np.asarray(robot["sole_polygon"], dtype=float)
    landings = {L["step"]: L for L in ((rep["closed_loop"].get("stepper") or {}).get("landings") or [])}

    fig = plt.figure(figsize=(10, 6.2))
    gs = fig.add_gridspec(2, 2, width_ratios=[1.1, 1])
    ax = fig.add_subplot(gs[:, 0])

    def outline(p, **kw):
        yaw = math.radians(p.get("yaw_deg", 0.0))
        R = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
        pts = np.array([R @ v + np.array([p["x"], p["y"]]) for v in poly] + [R @ poly[0] + np.array([p["x"], p["y"]])])
        ax.plot(pts[:, 0], pts[:, 1], **kw)

    for j, f in enumerate(scenario.footsteps):
        outline({"x": f.x, "y": f.y, "yaw_deg": f.yaw_deg}, color="0.6", lw=1, ls="--",
                label="planned" if j == 0 else None)
        L = landings.get(j)
        if L and L.get("realized"):
            outline(L["realized"], color="C0" if f.side == "right" else "C1", lw=1.6,
                    label=("realized (right)" if f.side == "right" else "realized (left)") if j in (0, 1) else None)
            ax.annotate(str(j), (L["realized"]["x"], L["realized"]["y"]), fontsize=7, ha="center", va="center")
    ax.plot(dcm[k, 0], dcm[k, 1], "k-", lw=1.2, label="DCM (simulated)")
    ax.plot(zmp[k, 0], zmp[k, 1], "r-", lw=0.6, alpha=0.7, label="ZMP (contact forces)")
    kp = (t >= push.time) & (t <= push.time + push.duration)
    ax.plot(dcm[kp, 0], dcm[kp, 1], "m-", lw=3, label="during the push")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title(title, fontsize=9)
    a2 = fig.add_subplot(gs[0, 1])
    a2.plot(t[k], dcm[k, 1], "k-", label="DCM y")
    a2.plot(t[k], zmp[k, 1], "r-", lw=0.6, label="ZMP y")
    a2.axvspan(push.time, push.time + push.duration, color="m", alpha=0.2, label="push")
    a2.set_ylabel("y [m]")
    a2.legend(fontsize=7)
    a3 = fig.add_subplot(gs[1, 1], sharex=a2)
    a3.plot(t[k], dmin[k], "k-", label="legs: smallest sphere distance")
    a3.axhline(ds, color="g", ls="--", lw=0.8, label="d_s")
    a3.axhline(ds - 0.007, color="r", ls=":", lw=0.8, label="d_s - 7 mm")
    a3.axvspan(push.time, push.time + push.duration, color="m", alpha=0.2)
    a3.set_xlabel("t [s]")
    a3.set_ylabel("[m]")
    a3.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=80)
    plt.close(fig)
    return {"min_distance": float(np.min(dmin)), "max_dcm_y": float(np.max(dcm[k, 1]))}


def main(argv: Optional[List[str]] = None) -> int:
    """``python -m legmotion.push_table [--out DIR] [--workers N] [--configs ...] [--directions ...]``"""
    from legmotion.survival import DIRECTIONS
    ap = argparse.ArgumentParser(prog="python -m legmotion.push_table", description=__doc__.split("\n")[0])
    ap.add_argument("--scenario", default=None)
    ap.add_argument("--out", default="docs", help="where push_table.json/.md go (figures under OUT/figures)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--configs", nargs="*", default=[c for c, _, _ in CONFIGS])
    ap.add_argument("--directions", nargs="*", default=list(DIRECTIONS))
    ap.add_argument("--start", type=float, default=10.0, help="first impulse [N s] (doubled until a failure)")
    ap.add_argument("--max-impulse", type=float, default=40.0)
    ap.add_argument("--resolution", type=float, default=2.0)
    ap.add_argument("--fixed-timing-directions", nargs="*", default=["forward", "backward", "inward", "outward"],
                    help="the fixed-timing configurations only in these directions (compute)")
    args = ap.parse_args(argv)
    path = args.scenario or _scenario_path()
    res = measure(path, args.configs, args.directions, args.start, args.max_impulse, args.resolution, args.workers,
                  fixed_timing_directions=args.fixed_timing_directions)
    os.makedirs(os.path.join(args.out, "figures"), exist_ok=True)
    with open(os.path.join(args.out, "push_table.json"), "w") as f:
        json.dump(res, f, indent=1)
    md = markdown(res)
    with open(os.path.join(args.out, "push_table.md"), "w") as f:
        f.write(md + "\n")
    polar_plot(res, os.path.join(args.out, "figures", "push_recovery_polar.png"))
    print(md)
    print(f"{res['trials']} trials, wall {res['wall_time_s']:.0f} s, CPU {res['cpu_time_s']:.0f} s "
          f"({args.workers} workers)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
