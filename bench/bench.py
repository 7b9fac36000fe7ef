"""Benchmarks of legmotion's control cycle and of peers on the same per-cycle problems.

Run through ``bench/run`` (which builds first). Steps:

1. every scenarios/*.yaml is loaded (``legmotion.scenario.load_scenario`` and
   ``legmotion.run.prepare_run``) and written as a plain-text file for the C++ bench (robot
   config, generator settings, start stance, footsteps, events);
2. ``bench_pattern_generator`` (C++) times ``PatternGenerator::step`` over the walks (per stage),
   the batch throughput, counts heap allocations per cycle, and records one walk's per-cycle
   problems, which it replays through ``RobotModel::compute`` + ``LegQp::solve`` and ProxQP;
3. the same walks from Python: the time of ``gen.step()`` seen through the binding;
4. the peers (bench/peers.py) on the recorded problems: pink with and without its
   self-collision barrier, the same QP in numpy + Pinocchio solved by quadprog and by daqp;
5. a table on stdout and ``bench/results.json``.
"""
from __future__ import annotations

import argparse
import datetime
import glob
import json
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from typing import Dict, List

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

import peers  # noqa: E402

# The walk that is meant to fail (shared/spec: straight swing paths cannot clear the support
# leg): timed and labelled, but kept out of the aggregate numbers.
EXPECTED_FAILURES = {"deeply_cross_legged_conventional"}
REPLAY_SCENARIO = "cross_legged"
STAGES = ("cog", "swing", "kinematics", "qp", "landing", "lookahead")
#: A walk whose swinging landing is re-commanded every 20 ms for the whole swing (issue 13: the
#: landing look-ahead runs after every change): C++ only, kept out of the totals.
RECOMMANDED = "straight_walking_recommanded_20ms"


def load_average() -> List[float]:
    return [round(x, 2) for x in os.getloadavg()]


def machine() -> str:
    cpu = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    mem = ""
    try:
        with open("/proc/meminfo") as f:
            kb = int(f.readline().split()[1])
            mem = f", {kb / 2**20:.0f} GiB"
    except (OSError, ValueError, IndexError):
        pass
    return f"{cpu}, {os.cpu_count()} cores{mem}, {platform.system()} {platform.release()}, " \
           f"Python {platform.python_version()}"


def find_bench_binary() -> str:
    cands = sorted(glob.glob(os.path.join(ROOT, "build", "*", "bench_pattern_generator")),
                   key=os.path.getmtime, reverse=True)
    if not cands:
        sys.exit("bench: build/*/bench_pattern_generator not found (scripts/setup builds it with "
                 "LEGMOTION_BUILD_BENCH=ON)")
    return cands[0]


# ---------------------------------------------------------------------------------------------
# Scenario files for the C++ bench


def _defaults(core) -> Dict[str, float]:
    return _plain_fields(core.GeneratorSettings())


def _plain_fields(obj) -> Dict[str, float]:
    out = {}
    for name in dir(obj):
        if name.startswith("_"):
            continue
        v = getattr(obj, name)
        if isinstance(v, (bool, int, float)):
            out[name] = float(v)
    return out


def write_scenario_file(path: str, stem: str, prep, core) -> None:
    sc, c = prep.scenario, prep.robot_config
    defaults = _defaults(core)
    lines = [f"# {sc.source}", f"name {stem}", f"expect_failure {int(stem in EXPECTED_FAILURES)}",
             f"replay {int(stem == REPLAY_SCENARIO)}", f"robot_name {c.name}", f"urdf_path {c.urdf_path}",
             f"root_link {c.root_link}",
             "leg_joints left " + " ".join(c.left_leg_joints), "leg_joints right " + " ".join(c.right_leg_joints),
             f"sole_frame left {c.left_sole_frame}", f"sole_frame right {c.right_sole_frame}"]
    for j, v in dict(c.locked_joints).items():
        lines.append(f"locked_joint {j} {v!r}")
    for p in c.sole_polygon:
        lines.append(f"sole_point {float(p[0])!r} {float(p[1])!r}")
    for side in ("left", "right"):
        for p in getattr(c, f"{side}_sole_polygon"):
            lines.append(f"sole_point_of {side} {float(p[0])!r} {float(p[1])!r}")
        o = getattr(c, f"{side}_sole_offset")
        if o.parent_link:
            lines.append(f"sole_offset {side} {o.parent_link} " + " ".join(repr(float(v)) for v in list(o.xyz) + list(o.rpy)))
    for j, o in dict(c.joint_limits).items():
        for field in ("lower", "upper", "velocity"):
            v = float(getattr(o, field))
            if not math.isnan(v):
                lines.append(f"joint_limit {j} {field} {v!r}")
    zmp = str(c.zmp_point).split(".")[-1]
    if zmp == "SoleFrame":
        lines.append("zmp_point sole_frame")
    elif zmp == "Custom":
        lines.append("zmp_point custom " + " ".join(repr(float(v)) for v in list(c.left_zmp_point) + list(c.right_zmp_point)))
    for s in c.collision_spheres:
        cx, cy, cz = (float(x) for x in s.center)
        lines.append(f"sphere {s.name} {s.link} {cx!r} {cy!r} {cz!r} {float(s.radius)!r}")
    for a, b in c.collision_pairs:
        lines.append(f"pair {a} {b}")
    lines.append("half_sitting " + " ".join(repr(float(x)) for x in c.half_sitting))
    for name, v in sorted(_plain_fields(prep.settings).items()):
        if defaults.get(name) != v:
            lines.append(f"setting {name} {v!r}")
    for side in ("left", "right"):
        p = prep.start[side]
        lines.append(f"start {side} {p.x!r} {p.y!r} {p.yaw!r}")
    lines.append(f"initial_double_support {sc.initial_double_support!r}")
    lines.append(f"final_double_support {sc.final_double_support!r}")
    for f in sc.footsteps:
        lines.append(f"footstep {f.side} {f.x!r} {f.y!r} {math.radians(f.yaw_deg)!r} {f.single_support!r} "
                     f"{f.double_support!r} {f.step_height!r}")
    for e in sc.events:
        lines.append(f"event {e.time!r} {e.step} {e.x!r} {e.y!r} {math.radians(e.yaw_deg)!r}")
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")


# ---------------------------------------------------------------------------------------------
# Python: gen.step() through the binding


def python_walk(prep, core) -> Dict:
    """One walk from Python, events as legmotion.run applies them; per-cycle time of gen.step()
    and the generator's own total of the same cycle [us]."""
    sc, gen = prep.scenario, prep.generator
    dt = sc.control_period
    pending = list(sc.events)
    outer, inner = [], []
    max_cycles = int(math.ceil((gen.plan().end_time() + 10.0) / dt))
    k = 0
    while not gen.finished() and not gen.failure() and k < max_cycles:
        t_next = (k + 1) * dt
        while pending and pending[0].time <= t_next + 1e-9:
            ev = pending.pop(0)
            gen.change_footstep(ev.step, core.Pose2(ev.x, ev.y, math.radians(ev.yaw_deg)))
        t0 = time.perf_counter_ns()
        out = gen.step()
        t1 = time.perf_counter_ns()
        outer.append((t1 - t0) / 1e3)
        inner.append(out.time_us.total)
        k += 1
    return {"outer": outer, "inner": inner}


# ---------------------------------------------------------------------------------------------


def fmt(x: float, width: int = 9) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return " " * (width - 3) + "n/a"
    if x >= 1000:
        return f"{x:{width},.0f}"
    return f"{x:{width}.2f}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="fewer passes (a smoke run, not a measurement)")
    ap.add_argument("--results", default=os.path.join(HERE, "results.json"), help="where to write the json")
    ap.add_argument("--work", default=None,
                    help="folder for the intermediate files, kept (default: a temporary folder, removed)")
    ap.add_argument("--no-rt", action="store_true", help="skip the extra C++ run under SCHED_FIFO (chrt)")
    args = ap.parse_args(argv)

    from legmotion import _core as core
    from legmotion.run import prepare_run
    from legmotion.scenario import load_scenario

    passes = dict(cpp=2, batch=2, replay=2, python=1, numpy=1, pink=1) if args.quick else \
        dict(cpp=10, batch=5, replay=10, python=3, numpy=3, pink=2)
    work = args.work or tempfile.mkdtemp(prefix="legmotion-bench-")
    os.makedirs(work, exist_ok=True)
    started = time.time()
    load_before = load_average()
    print(f"bench: {machine()}; load average {load_before}; work files in {work}", file=sys.stderr)

    # 1. scenarios
    os.makedirs(os.path.join(work, "scenarios"), exist_ok=True)
    files, stems = [], []
    for path in sorted(glob.glob(os.path.join(ROOT, "scenarios", "*.yaml"))):
        stem = os.path.splitext(os.path.basename(path))[0]
        prep = prepare_run(load_scenario(path))
        out = os.path.join(work, "scenarios", stem + ".txt")
        write_scenario_file(out, stem, prep, core)
        files.append(out)
        stems.append(stem)
    # The look-ahead's cost under a stream of changes: straight walking, the landing of the
    # swinging step re-commanded every 20 ms from its lift-off to its touch-down (alternately
    # 1 cm left and right of its footstep; the changes inside the freeze window come back Frozen).
    prep = prepare_run(load_scenario(os.path.join(ROOT, "scenarios", "straight_walking.yaml")))
    out = os.path.join(work, "scenarios", RECOMMANDED + ".txt")
    write_scenario_file(out, RECOMMANDED, prep, core)
    plan = prep.generator.plan()
    with open(out, "a") as fh:
        fh.write(f"# {RECOMMANDED}: re-commanded every 20 ms\n")
        for i, f in enumerate(prep.scenario.footsteps):
            t, k = float(plan.step_start(i)), 0
            while t < float(plan.landing_time(i)) - 1e-9:
                dy = 0.01 if k % 2 == 0 else -0.01
                fh.write(f"event {t!r} {i} {f.x!r} {f.y + dy!r} {math.radians(f.yaw_deg)!r}\n")
                t += 0.02
                k += 1
    files.append(out)

    # 2. C++, under the default scheduler (the headline numbers), then once more under SCHED_FIFO
    # when allowed (as a control loop would run; on this kind of shared virtual machine it does
    # not remove the tail, see bench/README.md).
    exe = find_bench_binary()
    rt = [] if args.no_rt else ["chrt", "-f", "10"]
    if rt and subprocess.run(rt + ["true"], capture_output=True).returncode != 0:
        rt = []
    cmd = [exe, "--passes", str(passes["cpp"]), "--batch-passes", str(passes["batch"]),
           "--replay-passes", str(passes["replay"])] + files
    runs = [("default", [])] + ([("sched_fifo", rt)] if rt else [])
    cpp_runs = {}
    for label, prefix in runs:
        out_dir = os.path.join(work, label)
        os.makedirs(out_dir, exist_ok=True)
        print(f"bench: C++ walks, batch and replay, {label} scheduling ({exe})", file=sys.stderr)
        subprocess.run(prefix + [exe, "--out", out_dir] + cmd[1:], check=True)
        with open(os.path.join(out_dir, "cpp.json")) as fh:
            cpp_runs[label] = json.load(fh)
    cpp = cpp_runs["default"]

    # 3. Python binding
    print("bench: the same walks from Python (gen.step())", file=sys.stderr)
    py_outer, py_inner, py_per = [], [], {}
    for path, stem in zip(sorted(glob.glob(os.path.join(ROOT, "scenarios", "*.yaml"))), stems):
        o, i = [], []
        for _ in range(passes["python"]):
            prep = prepare_run(load_scenario(path))
            r = python_walk(prep, core)
            o += r["outer"]
            i += r["inner"]
        py_per[stem] = {"step_us": peers.summarize(o), "inner_total_us": peers.summarize(i)}
        if stem not in EXPECTED_FAILURES:
            py_outer += o
            py_inner += i
    overhead = np.asarray(py_outer) - np.asarray(py_inner)

    # 4. peers on the recorded problems
    replay = cpp.get("replay")
    peer_results: Dict[str, Dict] = {}
    if replay:
        rp = peers.Replay.load(replay["file"])
        prep = prepare_run(load_scenario(os.path.join(ROOT, "scenarios", REPLAY_SCENARIO + ".yaml")))
        params = peers.QpParameters.from_generator(prep.settings, core)
        cfg = prep.robot_config
        for solver in ("quadprog", "daqp"):
            print(f"bench: numpy + Pinocchio QP, {solver} ({rp.n} cycles)", file=sys.stderr)
            peer_results[f"python_{solver}"] = peers.run_numpy_peer(cfg, params, rp, solver, passes["numpy"])
        for barrier in (True, False):
            name = "pink" if barrier else "pink_no_barrier"
            print(f"bench: {name} ({rp.n} cycles)", file=sys.stderr)
            peer_results[name] = peers.run_pink_peer(cfg, params, rp, barrier, "daqp", passes["pink"])
        placo_py = peers.placo_python(ROOT)
        if placo_py:
            print(f"bench: placo with and without its self-collision constraint ({rp.n} cycles, {placo_py})",
                  file=sys.stderr)
            peer_results.update(peers.run_placo_peer(placo_py, cfg, params, replay["file"], passes["pink"], work))
        else:
            print("bench: placo skipped (no .venv-placo; see bench/README.md)", file=sys.stderr)

    # 5. results
    allc = cpp["all"]
    lm_cycle = allc["stages_us"]["total"]
    base = replay["cycle_us"]["median"] if replay else math.nan
    includes = {
        "legmotion": "PatternGenerator::step(), the generator's own clock (CycleOutput::time_us.total): support "
                     "switch, COG generator (preview control), swing-leg generator (Algorithm 1-2, and the "
                     "reachability look-ahead's solver iterations when enabled), QP (sphere distances, dampers, "
                     "assembly, eiquadprog, checks), landing modification, kinematics of the new state "
                     "(Pinocchio) and the min distance",
        "legmotion_replay": "RobotModel::compute (Pinocchio kinematics, 10 sphere Jacobians) + LegQp::solve "
                            "(distances, dampers, assembly, equality elimination, eiquadprog, checks): the "
                            "like-for-like baseline of every ratio",
        "pink": "Configuration.update (Pinocchio kinematics + coal distances of the 25 pairs) + targets + "
                "pink.solve_ik (tasks, limits, SelfCollisionBarrier, qpsolvers -> daqp), 18 variables "
                "(free flyer + 12 joints), all in Python",
        "pink_no_barrier": "as pink without the collision model and barrier (no collision avoidance at all)",
        "placo": "PlaCo 0.10.2 KinematicsSolver (own venv, Pinocchio 3.8): update_kinematics + targets + "
                 "solve: support sole hard, waist hard, swing sole z and orientation hard and x, y soft at "
                 "W_e(phase), regularization 1, joint and velocity limits, AvoidSelfCollisionsKinematicsConstraint "
                 "(coal spheres at the config's placements, the same 25 pairs, margin d_s, trigger d_i), "
                 "18 variables (free flyer + 12 joints), its C++ solver called from Python",
        "placo_no_collisions": "as placo without the self-collision constraint (no collision avoidance at all)",
        "python_quadprog": "Pinocchio Python kinematics + numpy dampers and assembly of the same 14-variable QP "
                           "as LegQp + quadprog.solve_qp",
        "python_daqp": "as python_quadprog, solved by daqp.solve",
        "proxsuite": "RobotModel::compute + ProxQP dense init + solve (cold) of the QP that LegQp assembled "
                     "(the assembly itself is not counted), C++",
        "proxsuite_warm": "as proxsuite with QP::update + solve warm-started from the previous cycle",
    }
    peers_out: Dict[str, Dict] = {}
    for name, r in peer_results.items():
        peers_out[name] = dict(r, ratio=r["cycle_us"]["median"] / base, includes=includes[name])
    if replay and "proxsuite" in replay:
        for name in ("proxsuite", "proxsuite_warm"):
            r = replay[name]
            peers_out[name] = {"cycle_us": r["cycle_us"], "qp_us": r["qp_us"], "solved": r["solved"],
                               "agreement": {"compared": r["compared"], "max_x_diff": r["max_x_diff"]},
                               "ratio": r["cycle_us"]["median"] / base, "includes": includes[name]}
    results = {
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "machine": machine(),
        "load_average_before": load_before,
        "load_average_after": load_average(),
        "quick": bool(args.quick),
        "passes": passes,
        "scheduling": "default scheduler (SCHED_OTHER); the C++ walks once more under SCHED_FIFO priority 10 "
                      "(cycle_us_sched_fifo)" if "sched_fifo" in cpp_runs else "default scheduler (SCHED_OTHER)",
        "legmotion": {
            "cycle_us": {k: lm_cycle[k] for k in ("median", "p99", "p999", "max", "mean", "n")},
            "cycle_us_sched_fifo": (cpp_runs["sched_fifo"]["all"]["stages_us"]["total"]
                                    if "sched_fifo" in cpp_runs else None),
            "cycle_us_fastest_pass_sched_fifo": (cpp_runs["sched_fifo"]["all"]["total_us_fastest_pass"]
                                                 if "sched_fifo" in cpp_runs else None),
            "cycle_us_after_20_cycles": allc["stages_us_after_20_cycles"]["total"],
            "cycle_us_fastest_pass": allc["total_us_fastest_pass"],
            "cycle_us_fastest_pass_lookahead_cycles": allc.get("total_us_fastest_pass_lookahead_cycles"),
            "lookahead_us_lookahead_cycles": allc.get("lookahead_us_lookahead_cycles"),
            "stages_us": {s: allc["stages_us"][s] for s in STAGES},
            "external_us": allc["stages_us"]["external"],
            "cycles_per_s": allc["cycles_per_s"],
            "cycles_per_s_best": allc["cycles_per_s_best"],
            "cycles": allc["cycles"],
            "includes": includes["legmotion"],
            "scenarios": {s["name"]: {"expect_failure": s["expect_failure"], "success": s["success"],
                                      "failure": s["failure"], "steps_completed": s["steps_completed"],
                                      "cycles_per_walk": s["cycles_per_walk"], "cycles_per_s": s["cycles_per_s"],
                                      "cycle_us": s["stages_us"]["total"], "qp": s["qp"],
                                      "allocations": s["allocations"],
                                      "lookahead_us": s["stages_us"].get("lookahead"),
                                      "lookahead_cycles_per_walk": s.get("lookahead_cycles_per_walk"),
                                      "lookahead_us_lookahead_cycles": s.get("lookahead_us_lookahead_cycles"),
                                      "cycle_us_fastest_pass_lookahead_cycles":
                                          s.get("total_us_fastest_pass_lookahead_cycles"),
                                      "python_step_us": py_per.get(s["name"], {}).get("step_us")}
                          for s in cpp["scenarios"]},
            "python_step_us": peers.summarize(py_outer),
            "python_binding_overhead_us": peers.summarize(overhead) if overhead.size else None,
            "replay": ({"scenario": replay["scenario"], "cycles": replay["cycles"], "cycle_us": replay["cycle_us"],
                        "kinematics_us": replay["kinematics_us"], "qp_us": replay["qp_us"],
                        "status": replay["status"], "iterations_median": replay["iterations_median"],
                        "iterations_max": replay["iterations_max"],
                        "max_qdot_diff_to_walk": replay["max_qdot_diff_to_walk"],
                        "repeat_one_cycle": replay["repeat_one_cycle"],
                        "includes": includes["legmotion_replay"]} if replay else None),
        },
        "peers": peers_out,
        "ratio": "peer cycle median / legmotion replay (RobotModel::compute + LegQp::solve) median on the "
                 "same recorded problems",
        "allocations_per_cycle": allc["allocations_per_cycle"],
        "allocations": {"in_step": allc["allocations"], "cycles": allc["cycles"],
                        "after_first_20_cycles": allc["allocations_after_20_cycles"],
                        "in_change_footstep": allc["event_allocations"]},
        "wall_time_s": None,
    }
    # 6. the closed loop's per-cycle controller path (bench_control_loop, docs/simulation.md)
    results["control_loop"] = control_loop_bench(5 if not args.quick else 1)
    pink_ratio = peers_out.get("pink", {}).get("ratio", math.nan)
    results["goals"] = {
        "median_cycle_le_10us": lm_cycle["median"] <= 10.0,
        "p999_cycle_le_30us": lm_cycle["p999"] <= 30.0,
        "p999_cycle_fastest_pass_le_30us": allc["total_us_fastest_pass"]["p999"] <= 30.0,
        "ge_100x_faster_than_pink_with_barrier": bool(pink_ratio >= 100.0),
        "zero_allocations": allc["allocations"] == 0,
    }
    results["wall_time_s"] = round(time.time() - started, 1)
    with open(args.results, "w") as fh:
        json.dump(results, fh, indent=2)
        fh.write("\n")
    print_table(results)
    if not args.work:
        shutil.rmtree(work, ignore_errors=True)
    print(f"\nwritten {os.path.relpath(args.results, os.getcwd())} in {results['wall_time_s']} s", file=sys.stderr)
    return 0


def control_loop_bench(passes: int) -> Dict:
    """bench_control_loop: estimation, controller, corrected command and the whole ControlLoop
    cycle on a straight hrp2like walk with synthetic noisy readings, and allocations."""
    cands = sorted(glob.glob(os.path.join(ROOT, "build", "*", "bench_control_loop")), key=os.path.getmtime)
    if not cands:
        return {"error": "build/*/bench_control_loop not found"}
    print(f"bench: closed-loop control path ({cands[-1]})", file=sys.stderr)
    r = subprocess.run([cands[-1], "--passes", str(passes)], capture_output=True, text=True)
    out = json.loads(r.stdout)
    out["zero_allocations"] = r.returncode == 0 and out.get("allocations") == 0
    return out


def print_table(r: Dict) -> None:
    lm = r["legmotion"]
    print(f"legmotion benchmarks, {r['date']}; {r['machine']}")
    print(f"load average before/after: {r['load_average_before']} / {r['load_average_after']}; {r['scheduling']}"
          + ("  (QUICK run: too few samples for p99.9)" if r["quick"] else ""))
    print()
    print("Full control cycle, PatternGenerator::step (C++, generator clock), "
          f"{lm['cycles']} cycles over {sum(not s['expect_failure'] for s in lm['scenarios'].values())} walks")
    head = f"| {'[us]':<40} | {'median':>9} | {'p99':>9} | {'p99.9':>9} | {'max':>9} |"
    print(head)
    print("|" + "-" * 42 + ("|" + "-" * 11) * 4 + "|")

    def row(name, s):
        print(f"| {name:<40} | {fmt(s['median'])} | {fmt(s['p99'])} | {fmt(s['p999'])} | {fmt(s['max'])} |")

    row("total", lm["cycle_us"])
    for s in STAGES:
        row(f"  {s}", lm["stages_us"][s])
    row("total, clock around step() (C++)", lm["external_us"])
    if lm["cycle_us_sched_fifo"]:
        row("total, under SCHED_FIFO (C++)", lm["cycle_us_sched_fifo"])
    row(f"total, fastest of {r['passes']['cpp']} passes per cycle", lm["cycle_us_fastest_pass"])
    if lm.get("cycle_us_fastest_pass_lookahead_cycles"):
        row("  cycles running a look-ahead: total", lm["cycle_us_fastest_pass_lookahead_cycles"])
        row("    their lookahead stage (all passes)", lm["lookahead_us_lookahead_cycles"])
    row("gen.step() from Python", lm["python_step_us"])
    if lm["python_binding_overhead_us"]:
        row("  binding overhead (Python - generator)", lm["python_binding_overhead_us"])
    print(f"\nbatch throughput (whole walks, C++): {lm['cycles_per_s']:,.0f} cycles/s "
          f"(best pass {lm['cycles_per_s_best']:,.0f}); real time needs {1 / 0.005:.0f} cycles/s")
    a = r["allocations"]
    print(f"heap allocations in step(): {a['in_step']} over {a['cycles']} cycles "
          f"({r['allocations_per_cycle']:.3g} per cycle; after the first 20 cycles of each walk: "
          f"{a['after_first_20_cycles']}); in change_footstep(): {a['in_change_footstep']}")
    print("\nper scenario [us]                    walk ok  cycles  median     p99.9       max  cycles/s  Python median")
    for name, s in lm["scenarios"].items():
        ok = ("yes" if s["success"] else "no") + (" (expected failure, not in the totals)" if s["expect_failure"] else "")
        py = s["python_step_us"]["median"] if s["python_step_us"] else math.nan
        print(f"  {name:<34} {ok[:3]:>4} {s['cycles_per_walk']:>8} {fmt(s['cycle_us']['median'], 7)} "
              f"{fmt(s['cycle_us']['p999'])} {fmt(s['cycle_us']['max'])} {s['cycles_per_s']:>9,.0f} {fmt(py, 9)}"
              + ("   expected failure, not in the totals" if s["expect_failure"] else ""))
    print("\nlanding look-ahead per scenario [us]  cycles running one   their total, fastest pass: median    max"
          "   their lookahead stage: median      max")
    for name, s in lm["scenarios"].items():
        n = s.get("lookahead_cycles_per_walk")
        if not n:
            continue
        b, la = s["cycle_us_fastest_pass_lookahead_cycles"], s["lookahead_us_lookahead_cycles"]
        print(f"  {name:<34} {n:>8}                 {fmt(b['median'])} {fmt(b['max'])}"
              f"                  {fmt(la['median'])} {fmt(la['max'])}")
    rp = lm["replay"]
    if rp:
        print(f"\nSame per-cycle problems ({rp['scenario']}, {rp['cycles']} recorded cycles, open-loop replay); "
              "ratio = peer median / legmotion kinematics + QP median")
        print(f"| {'[us]':<40} | {'median':>9} | {'p99':>9} | {'p99.9':>9} | {'max':>9} | {'ratio':>7} |")
        print("|" + "-" * 42 + ("|" + "-" * 11) * 4 + "|" + "-" * 9 + "|")

        def prow(name, s, ratio):
            rs = f"{ratio:7.1f}" if ratio is not None and not math.isnan(ratio) else "       "
            print(f"| {name:<40} | {fmt(s['median'])} | {fmt(s['p99'])} | {fmt(s['p999'])} | {fmt(s['max'])} | {rs} |")

        prow("legmotion kinematics + LegQp::solve", rp["cycle_us"], 1.0)
        prow("  RobotModel::compute", rp["kinematics_us"], None)
        prow("  LegQp::solve", rp["qp_us"], None)
        prow(f"  one cycle (#{rp['repeat_one_cycle']['cycle']}) repeated: noise", rp["repeat_one_cycle"]["cycle_us"], None)
        labels = {"proxsuite": "ProxQP dense cold (C++) + kinematics", "proxsuite_warm": "ProxQP dense warm (C++) + kinematics",
                  "python_quadprog": "numpy+Pinocchio QP, quadprog", "python_daqp": "numpy+Pinocchio QP, daqp",
                  "pink": "pink + SelfCollisionBarrier (daqp)", "pink_no_barrier": "pink, no barrier (daqp)",
                  "placo": "PlaCo + self-collision constraint", "placo_no_collisions": "PlaCo, no collision constraint"}
        for name in ("proxsuite", "proxsuite_warm", "python_quadprog", "python_daqp", "pink", "pink_no_barrier",
                     "placo", "placo_no_collisions"):
            if name in r["peers"]:
                p = r["peers"][name]
                prow(labels[name], p["cycle_us"], p["ratio"])
                for part, label in (("kinematics_us", "kinematics (Pinocchio Python)"), ("assembly_us", "dampers + assembly (numpy)"),
                                    ("solve_us", "solver call"), ("update_us", "Configuration.update"),
                                    ("solve_ik_us", "pink.solve_ik"), ("qp_us", "QP init/update + solve"),
                                    ("update_kinematics_us", "RobotWrapper.update_kinematics"),
                                    ("kinematics_solver_us", "KinematicsSolver.solve")):
                    if part in p:
                        prow("  " + label, p[part], None)
        print("\nwhat each row includes:")
        print(f"  legmotion (ratio baseline): {lm['replay']['includes']}")
        for name in ("proxsuite", "proxsuite_warm", "python_quadprog", "python_daqp", "pink", "pink_no_barrier",
                     "placo", "placo_no_collisions"):
            if name in r["peers"]:
                print(f"  {name}: {r['peers'][name]['includes']}")
        print("\nagreement with legmotion's solution on the replayed cycles (max |x - x_legmotion|):")
        for name, p in r["peers"].items():
            ag = p.get("agreement", {})
            val = ag.get("max_x_diff", ag.get("max_qdot_diff"))
            med = ag.get("median_x_diff", ag.get("median_qdot_diff"))
            extra = f", median {med:.2g}" if med is not None else ""
            fails = f", {p['failures']} cycles without a solution" if p.get("failures") else ""
            print(f"  {name:<18} {val:.2g}{extra} over {ag.get('compared')} cycles{fails}")
    g = r["goals"]
    print("\ngoals: median <= 10 us: {}; p99.9 <= 30 us: {} (fastest pass per cycle: {}); >= 100x faster than "
          "pink with barrier: {}; zero allocations: {}".format(*("met" if g[k] else "MISSED" for k in
                                                               ("median_cycle_le_10us", "p999_cycle_le_30us",
                                                                "p999_cycle_fastest_pass_le_30us",
                                                                "ge_100x_faster_than_pink_with_barrier",
                                                                "zero_allocations"))))
    cl = r.get("control_loop")
    if cl and "cycle_us" in cl:
        print("closed-loop control path per cycle [us] (median / p99 / max): "
              + "; ".join(f"{k[:-3]} {cl[k]['median']:.2f} / {cl[k]['p99']:.2f} / {cl[k]['max']:.1f}"
                          for k in ("estimation_us", "controller_us", "corrected_command_us",
                                    "generator_step_us", "cycle_us"))
              + f"; allocations {cl['allocations']} over {cl['allocation_cycles']} cycles")
        st = cl.get("stabilizer")
        if st:
            print("  with the stabilizer (docs/stabilizer.md) [us] (median / p99 / max): "
                  + "; ".join(f"{k[:-3]} {st[k]['median']:.2f} / {st[k]['p99']:.2f} / {st[k]['max']:.1f}"
                              for k in ("controller_us", "corrected_command_us", "cycle_us"))
                  + f"; allocations {st['allocations']} over {st['allocation_cycles']} cycles")


if __name__ == "__main__":
    sys.exit(main())
