#!/usr/bin/env python3
"""Throughput of sweeps (docs/sweeps.md): one core in-process, the local engine on 1 and 2
workers, a local two-worker Ray cluster (started inside a loopback-only network namespace).

usage: .venv/bin/python bench/sweep_throughput.py [--points N] [--ray]

Runs the first N points of a shuffled hrp2like feasible-stepping map (so that every kind of
landing is in the sample) and prints one JSON document: points per second, the mean wall time
of a point inside its worker, and the overhead per point of each engine (its wall time times its
workers, less the points' own wall time, per point).
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def sample_spec(points: int, folder: Path) -> Path:
    """A random-sample sweep over the map's ranges (same seed every time)."""
    import yaml
    spec = {"name": f"throughput sample of {points}", "base": str(REPO / "scenarios/sweeps/left_step.yaml"),
            "random": {"samples": points, "seed": 21, "ranges": {
                "landing_yaw_deg": [-60, -45, -30, -15, 0, 15, 30, 45, 60],
                "landing_x": {"low": -0.3, "high": 0.5}, "landing_y": {"low": -0.3, "high": 0.5}}},
            "run": {"batch": 32}}
    path = folder / "spec.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def in_process(spec_path: Path, points: int):
    from legmotion.sweep import load_sweep_spec
    from legmotion.sweep.point import PointRunner
    spec = load_sweep_spec(str(spec_path))
    t0 = time.perf_counter()
    r = PointRunner(spec)
    r.run(0)
    setup = time.perf_counter() - t0
    t0 = time.perf_counter()
    c0 = time.process_time()
    walls = [r.run(i)["wall_time_s"] for i in range(points)]
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    return {"points": points, "wall_s": wall, "points_per_s": points / wall,
            "cpu_per_point_s": cpu / points, "points_per_cpu_s": points / cpu,
            "mean_point_s": sum(walls) / points, "runner_setup_s": setup}


def engine(spec_path: Path, out: Path, args):
    cmd = [sys.executable, "-m", "legmotion.cli", "sweep", str(spec_path), "--out", str(out), "-q",
           "--no-figures"] + args
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True)
    total = time.perf_counter() - t0
    doc = json.loads((out / "sweep.json").read_text())
    run = doc["run"]
    n, w = run["points_run"], run["workers"]
    start = run.get("start_s") or 0.0
    own = n * run["mean_point_wall_time_s"]  # the points' own wall time, inside their workers
    return {"points": n, "workers": w, "command_wall_s": total, "engine_wall_s": run["wall_time_s"],
            "points_per_s": n / run["wall_time_s"], "mean_point_s": run["mean_point_wall_time_s"],
            "worker_start_s": run.get("start_s"),
            # wall time x workers not spent in a point, per point: with and without the start
            "overhead_per_point_s": (run["wall_time_s"] * w - own) / n,
            "overhead_per_point_after_start_s": ((run["wall_time_s"] - start) * w - own) / n,
            "points_per_s_after_start": n / (run["wall_time_s"] - start) if run.get("start_s") else None,
            # the sweep process and its local workers (Ray's workers are not its children)
            "cpu_per_point_s": run["cpu_time_s"] / n if doc["engine"] == "local" else None,
            "supervisor_cpu_per_point_s": run.get("cpu_time_supervisor_s", 0.0) / n,
            "workers_cpu_per_point_s": run["cpu_time_workers_s"] / n if doc["engine"] == "local" else None,
            "load_average": run.get("load_average")}


def ray_engine(spec_path: Path, out: Path):
    bindir = os.path.dirname(sys.executable)
    ray = os.path.join(bindir, "ray")
    temp = f"/tmp/lm-ray-bench-{os.getpid()}"
    inner = (f"set -e; ip link set lo up; {ray} start --head --num-cpus 2 --port 6379 "
             f"--disable-usage-stats --include-dashboard=false --temp-dir {temp} >/dev/null; "
             f"rc=0; {sys.executable} {__file__} --engine-only ray --spec {spec_path} --out {out} || rc=$?; "
             f"{ray} stop --force >/dev/null 2>&1 || true; exit $rc")
    r = subprocess.run(["unshare", "--net", "bash", "-c", inner], capture_output=True, text=True,
                       env=dict(os.environ, RAY_USAGE_STATS_ENABLED="0"))
    shutil.rmtree(temp, ignore_errors=True)
    if r.returncode != 0:
        return {"error": r.stderr[-1500:]}
    return json.loads(r.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=3000)
    ap.add_argument("--ray", action="store_true")
    ap.add_argument("--engine-only", default=None)
    ap.add_argument("--spec", default=None)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    if a.engine_only == "ray":
        print(json.dumps(engine(Path(a.spec), Path(a.out), ["--ray", "127.0.0.1:6379"])))
        return
    folder = Path(tempfile.mkdtemp(prefix="lm-sweep-bench-"))
    try:
        spec = sample_spec(a.points, folder)
        res = {"load_average_before": os.getloadavg()}
        res["in_process_one_core"] = in_process(spec, a.points)
        print(json.dumps(res), file=sys.stderr)
        res["local_1_worker"] = engine(spec, folder / "local1", ["-j", "1"])
        print(json.dumps(res), file=sys.stderr)
        res["local_2_workers"] = engine(spec, folder / "local2", ["-j", "2"])
        print(json.dumps(res), file=sys.stderr)
        if a.ray:
            res["ray_2_workers"] = ray_engine(spec, folder / "ray")
        one = res["in_process_one_core"]["points_per_s"]
        res["speedup_local_2_over_1"] = (res["local_2_workers"]["points_per_s"]
                                         / res["local_1_worker"]["points_per_s"])
        res["speedup_local_2_over_one_core"] = res["local_2_workers"]["points_per_s"] / one
        if res["local_2_workers"].get("points_per_s_after_start"):
            res["speedup_local_2_over_one_core_after_start"] = \
                res["local_2_workers"]["points_per_s_after_start"] / one
        if a.ray and "points_per_s" in res.get("ray_2_workers", {}):
            res["speedup_ray_2_over_one_core"] = res["ray_2_workers"]["points_per_s"] / one
        res["load_average_after"] = os.getloadavg()
        print(json.dumps(res, indent=2))
    finally:
        shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
