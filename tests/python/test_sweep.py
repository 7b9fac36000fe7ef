"""Sweeps (issue 21): spec refusals with field paths, each point equal to `legmotion run`, the
local engine against a two-worker Ray cluster (inside a loopback-only network namespace), a
crashing point, a point over its cycle budget or its wall-time limit, resume after an
interruption, and the planners' map."""
import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import legmotion

pytest.importorskip("pyarrow")

from legmotion.sweep import SteppingMap, SweepSpecError, landing_outcome, parse_sweep_spec, run_sweep  # noqa: E402
from legmotion.sweep.point import PointRunner  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
BASE = REPO / "scenarios" / "sweeps" / "left_step.yaml"
HAVE_GENERATOR = hasattr(legmotion, "PatternGenerator")
pytestmark = pytest.mark.skipif(not HAVE_GENERATOR, reason="the compiled generator is not built")

SMALL = {
    "name": "small",
    "base": str(BASE),
    "grid": {"landing_yaw_deg": [0, 30], "landing_x": [0.0, 0.2], "landing_y": [0.0, 0.19]},
    "run": {"batch": 3},
}
COMPARED = None  # every column but wall time

# A push sweep (closed loop): push_walk.yaml cut to four footsteps, its push at 1.3 s (the right
# foot swings); a small and a large inward push, with the stabilizer and without (open loop).
PUSH_BASE = {
    "name": "push short", "robot": "hrp2like", "control_period": 0.005,
    "timing": {"single_support": 0.8, "double_support": 0.1, "step_height": 0.07},
    "initial_double_support": 1.0, "final_double_support": 1.0,
    "start": {"left": {"x": 0.0, "y": 0.095, "yaw_deg": 0}, "right": {"x": 0.0, "y": -0.095, "yaw_deg": 0}},
    "footsteps": [{"side": "right", "x": 0.2, "y": -0.095}, {"side": "left", "x": 0.4, "y": 0.095},
                  {"side": "right", "x": 0.6, "y": -0.095}, {"side": "left", "x": 0.8, "y": 0.095}],
    "pushes": [{"time": 1.3, "fx": 0.0, "fy": 20.0, "duration": 0.1}],
}
PUSHES = {
    "name": "pushes",
    "base": PUSH_BASE,
    "grid": {"controller": ["stabilizer", "pass_through"], "push_direction": ["inward"],
             "push_impulse": [3.0, 25.0]},
    "run": {"batch": 1},
}


def _spec(data=SMALL, **changes):
    d = json.loads(json.dumps(data))
    d.update(changes)
    return parse_sweep_spec(d, str(REPO))


def _rows(tbl):
    d = tbl.to_pydict()
    cols = [c for c in d if c != "wall_time_s"]
    return [tuple(d[c][k] for c in cols) for k in range(tbl.num_rows)]


def _same_rows(a, b):
    ra, rb = _rows(a), _rows(b)
    assert len(ra) == len(rb)
    for x, y in zip(ra, rb):
        assert len(x) == len(y)
        for u, v in zip(x, y):
            assert u == v or (isinstance(u, float) and math.isnan(u) and math.isnan(v)), (x, y)


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The small sweep on the local engine with two workers."""
    out = tmp_path_factory.mktemp("sweep") / "local"
    result = run_sweep(_spec(), str(out), workers=2)
    return out, result


def _have_simulation():
    try:
        import mujoco  # noqa: F401
    except ImportError:
        return False
    return hasattr(legmotion, "Stabilizer")


needs_simulation = pytest.mark.skipif(not _have_simulation(), reason="needs mujoco (the [sim] extra)")


@pytest.fixture(scope="module")
def push_reference(tmp_path_factory):
    """The push sweep on the local engine with two workers."""
    out = tmp_path_factory.mktemp("sweep") / "pushes"
    result = run_sweep(_spec(PUSHES), str(out), workers=2)
    return out, result


def _write(path: Path, data) -> Path:
    import yaml
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


# ---------------------------------------------------------------------------------------------
# Specs


@pytest.mark.parametrize("changes, path", [
    ({"grid": {"landing_x": {"from": 0.0, "to": 0.1, "step": 0.0}}}, "grid.landing_x.step"),
    ({"grid": {"landing_x": {"from": 0.3, "to": 0.1, "step": 0.1}}}, "grid.landing_x.to"),
    ({"grid": {"landing_z": [0.1]}}, "grid.landing_z"),
    ({"grid": {"single_support": [0.7, -0.1]}}, "grid.single_support[1]"),
    ({"grid": {"landing_x": []}}, "grid.landing_x"),
    ({"grid": {"landing_x": [0.1, "a"]}}, "grid.landing_x[1]"),
    ({"grid": {"push_force": [10.0]}}, "grid.push_time"),  # the base has no push to size
    ({"grid": {"push_force": [10.0], "push_impulse": [1.0], "push_time": [0.5],
               "push_direction": ["inward"]}}, "grid.push_force"),
    ({"grid": {"push_direction": ["up"], "push_impulse": [1.0], "push_time": [0.5]}}, "grid.push_direction[0]"),
    ({"grid": {"push_direction_deg": [0.0], "push_impulse": [1.0], "push_time": [99.0]}}, "grid.push_time"),
    ({"grid": {"push_direction_deg": [0.0], "push_impulse": [-1.0], "push_time": [0.5]}}, "grid.push_impulse[0]"),
    ({"grid": {"controller": ["pass_through", "no_such_controller"]}}, "grid.controller[1]"),
    ({"closed_loop": {"controller": "no_such_controller"}}, "closed_loop.controller"),
    ({"closed_loop": {"noise": "yes"}}, "closed_loop.noise"),
    ({"closed_loop": {"seed": 3}}, "closed_loop.seed"),
    ({"grid": {"robot": ["no_such_robot"]}}, "grid.robot[0]"),
    ({"random": {"samples": 3, "ranges": {"landing_x": {"low": 0.0, "high": 0.1}}}}, "grid"),
    ({"grid": None, "random": {"samples": 0, "ranges": {"landing_x": [0.1]}}}, "random.samples"),
    ({"grid": None, "random": {"samples": 3, "ranges": {"landing_x": {"low": 0.2, "high": 0.1}}}},
     "random.ranges.landing_x.high"),
    ({"step": 3}, "step"),
    ({"run": {"batch": 0}}, "run.batch"),
    ({"run": {"cycle_budget": 1.5}}, "run.cycle_budget"),
    ({"run": {"timeout": 3}}, "run.timeout"),
    ({"colour": "red"}, "colour"),
    ({"base": {"robot": "hrp2like", "footsteps": [{"side": "up", "x": 0.1}]}}, "base.footsteps[0].side"),
    ({"base": str(REPO / "no_such_file.yaml")}, "base"),
])
def test_bad_specs_are_refused_with_the_field_path(changes, path):
    d = json.loads(json.dumps(SMALL))
    d.update(changes)
    d = {k: v for k, v in d.items() if v is not None}
    with pytest.raises(SweepSpecError) as e:
        parse_sweep_spec(d, str(REPO))
    assert str(e.value).startswith(f"{path}: "), str(e.value)


def test_the_command_refuses_a_bad_spec_in_one_line(tmp_path):
    spec = _write(tmp_path / "bad.yaml", {"base": str(BASE), "grid": {"landing_x": {"from": 0, "to": 1}}})
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "legmotion.cli", "sweep", str(spec), "--out", str(out)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    assert r.stderr.strip() == "grid.landing_x.step: missing (required)"
    assert not out.exists()


def test_grid_and_random_points_are_fixed_by_the_spec():
    g = _spec()
    assert len(g) == 8
    assert g.point(5) == {"landing_yaw_deg": 30.0, "landing_x": 0.0, "landing_y": 0.19}
    assert _spec(grid={"landing_x": {"from": -0.3, "to": 0.5, "step": 0.01}}).columns()["landing_x"][-1] == 0.5
    r1 = _spec(grid=None, random={"samples": 5, "seed": 3, "ranges": {"landing_x": {"low": 0, "high": 0.2},
                                                                      "robot": ["hrp2like"]}})
    r2 = _spec(grid=None, random={"samples": 5, "seed": 3, "ranges": {"landing_x": {"low": 0, "high": 0.2},
                                                                      "robot": ["hrp2like"]}})
    assert [r1.point(i) for i in range(5)] == [r2.point(i) for i in range(5)]
    assert all(0.0 <= r1.point(i)["landing_x"] <= 0.2 for i in range(5))


# ---------------------------------------------------------------------------------------------
# Points equal legmotion run


def test_each_point_equals_legmotion_run(tmp_path, reference):
    from legmotion.run import run_scenario
    from legmotion.scenario import parse_scenario
    _, result = reference
    spec = _spec()
    runner = PointRunner(spec)
    tbl = result.table.to_pydict()
    for i in (0, 3, 5, 6):
        mapping = runner.scenario_mapping(i)
        if i == 3:  # through the command line, from a file
            import yaml
            path = tmp_path / f"point{i}.yaml"
            path.write_text(yaml.safe_dump(mapping))
            r = subprocess.run([sys.executable, "-m", "legmotion.cli", "run", str(path), "--out",
                                str(tmp_path / f"run{i}"), "--quiet", "--no-figures"],
                               capture_output=True, text=True, timeout=300)
            report = json.loads((tmp_path / f"run{i}" / "report.json").read_text())
            assert r.returncode == (0 if report["success"] else 1)
        else:
            res = run_scenario(parse_scenario(mapping, base_dir=spec.base_dir), str(tmp_path / f"run{i}"),
                               progress=False, figures=False)
            report = res.report
        fps = json.loads((tmp_path / f"run{i}" / "footprints.json").read_text())
        assert tbl["success"][i] == report["success"], i
        assert tbl["failure"][i] == (report["failure"] or ""), i
        assert tbl["steps_completed"][i] == report["steps_completed"]
        fp = fps[spec.step]
        assert tbl["modified_by"][i] == "+".join(fp["modified_by"]), i
        stand = (0.0, -0.095)  # the standing right sole of the base scenario
        assert tbl["realized_x"][i] == pytest.approx(fp["realized"]["x"] - stand[0], abs=1e-9)
        assert tbl["realized_y"][i] == pytest.approx(fp["realized"]["y"] - stand[1], abs=1e-9)
        assert tbl["realized_yaw_deg"][i] == pytest.approx(fp["realized"]["yaw_deg"], abs=1e-9)
        assert tbl["min_distance"][i] == report["metrics"]["min_distance"], i
        # the verdict's numbers, exactly as report.json has them
        checks = report["checks"]
        assert min(tbl["zmp_margin"][i], 0.0) == -checks["zmp_outside_support_max"]["value"], i
        failed = [n for n, c in checks.items() if not c["passed"] and c.get("enforced", True)]
        assert tbl["failed_check"][i] == ("" if report["success"] else (failed[0] if failed else "completed")), i
        assert tbl["outcome"][i] == ("success" if report["success"] else "failed"), i
        qp = report["metrics"]["qp_status"]
        assert tbl["cycles"][i] == report["metrics"]["cycles"], i
        assert tbl["relaxed_cycles"][i] == qp.get("relaxed", 0), i
        assert tbl["hold_cycles"][i] == qp.get("hold", 0) + qp.get("invalid", 0), i


def _trajectory(folder: Path):
    """trajectory.csv without its wall-time columns (time_us_*), as text rows."""
    lines = (folder / "trajectory.csv").read_text().splitlines()
    keep = [k for k, c in enumerate(lines[0].split(",")) if not c.startswith("time_us_")]
    return [[r.split(",")[k] for k in keep] for r in lines]


def test_a_walk_on_a_workers_reused_models_equals_a_fresh_legmotion_run_row_for_row(tmp_path):
    """A sweep worker builds each robot's models once (RobotModels) and every point's generator
    on them: after other walks on the same models, a point's walk is a fresh `legmotion run`'s,
    trajectory row for row and verdict for verdict."""
    from legmotion.run import execute_run, prepare_run, run_scenario
    from legmotion.scenario import parse_scenario
    spec = _spec()
    runner = PointRunner(spec)
    for i in (7, 2, 4):  # other walks first, on the same models
        runner.run(i)
    loaded = runner.robot("hrp2like")
    for i in (6, 1):
        sc = parse_scenario(runner.scenario_mapping(i), base_dir=spec.base_dir)
        prep = prepare_run(sc, loaded=loaded)
        reused = execute_run(prep, str(tmp_path / f"reused{i}"), progress=False, figures=False)
        fresh = run_scenario(sc, str(tmp_path / f"fresh{i}"), progress=False, figures=False)
        a, b = _trajectory(tmp_path / f"reused{i}"), _trajectory(tmp_path / f"fresh{i}")
        assert len(a) == len(b) == 242  # header + 241 rows (row 0 and 240 cycles)
        for k, (x, y) in enumerate(zip(a, b)):
            assert x == y, f"point {i}, row {k}"
        assert reused.report["checks"] == fresh.report["checks"]
        assert (reused.success, reused.failure) == (fresh.success, fresh.failure)
        for f in ("footprints.json",):
            assert (tmp_path / f"reused{i}" / f).read_text() == (tmp_path / f"fresh{i}" / f).read_text()


def test_the_table_holds_every_point_with_its_results(reference):
    out, result = reference
    assert result["status"] == "complete"
    t = result.table.to_pydict()
    assert t["point"] == list(range(8))
    assert set(t["outcome"]) <= {"success", "failed"}
    assert t["given_x"] == t["landing_x"] and t["given_y"] == t["landing_y"]
    assert t["given_yaw_deg"] == t["landing_yaw_deg"]
    # landing on the standing sole (y = 0) is moved off it
    assert all(m for m, y in zip(t["modified_by"], t["landing_y"]) if y == 0.0)
    assert all(c == 240 for c in t["cycles"])
    assert all(math.isfinite(z) for z in t["zmp_margin"])
    assert t["zmp_margin"][t["point"].index(3)] > 0.0  # the nominal step (x 0.2, y 0.19): ZMP inside
    assert (out / "map.npz").exists()
    assert sorted(os.listdir(out / "figures")) == ["map.png"]
    assert not (out / "parts").exists()


# ---------------------------------------------------------------------------------------------
# Push points equal legmotion simulate --closed-loop


@needs_simulation
def test_each_push_point_equals_simulate_closed_loop(tmp_path, push_reference):
    """A push point's row is `legmotion simulate POINT --closed-loop --controller C` on the
    point's scenario (its verdict, failing check, numbers) plus the survival test on that run
    (computed here from the run folder), and its push is push_trial's."""
    import yaml
    from types import SimpleNamespace

    from legmotion.run_folder import read_run
    from legmotion.sweep.closed_point import SURVIVAL_CRITERIA, closed_loop_verdict
    from legmotion.survival import survival
    _, result = push_reference
    t = result.table.to_pydict()
    assert t["point"] == [0, 1, 2, 3]
    assert t["controller"] == ["stabilizer", "stabilizer", "pass_through", "pass_through"]
    assert t["controller_name"] == t["controller"]
    assert t["survived"][0] and not t["survived"][1]  # 3 N s survived, 25 N s not (stabilizer)
    assert result["survivable_impulse"][0]["survivable_impulse"] == 3.0
    spec = _spec(PUSHES)
    runner = PointRunner(spec)
    exe = os.path.join(os.path.dirname(sys.executable), "legmotion")
    for i in (0, 3):
        mapping = runner.scenario_mapping(i)
        assert mapping["pushes"] == [{"time": 1.3, "fx": 0.0, "fy": t["push_impulse"][i] / 0.1, "duration": 0.1}]
        path = tmp_path / f"point{i}.yaml"
        path.write_text(yaml.safe_dump(mapping))
        folder = tmp_path / f"sim{i}"
        r = subprocess.run([exe, "simulate", str(path), "--closed-loop", "--controller", t["controller"][i],
                            "--out", str(folder), "--quiet"], capture_output=True, text=True, timeout=300)
        run = read_run(str(folder))
        rep = run.report
        assert r.returncode == (0 if rep["success"] else 1), r.stderr
        v = closed_loop_verdict(rep)
        for k in ("outcome", "success", "failed_check", "failure"):
            assert t[k][i] == v[k], (i, k)
        assert t["steps_completed"][i] == rep["steps_completed"]
        assert t["cycles"][i] == rep["metrics"]["cycles"]
        assert t["min_distance"][i] == rep["metrics"]["min_distance"]
        assert t["zmp_margin"][i] == -rep["checks"]["zmp_outside_support_max"]["value"]
        assert t["stayed_up"][i] == rep["simulation"]["stayed_up"]
        # the swept step's realized landing as the run's footprints.json has it (step 0, the
        # right foot, relative to the standing left sole's start pose)
        fp = run.footprints[spec.step]
        assert t["modified_by"][i] == "+".join(fp["modified_by"]), i
        assert t["realized_x"][i] == pytest.approx(fp["realized"]["x"] - 0.0, abs=1e-9)
        assert t["realized_y"][i] == pytest.approx(fp["realized"]["y"] - 0.095, abs=1e-9)
        assert t["realized_yaw_deg"][i] == pytest.approx(fp["realized"]["yaw_deg"], abs=1e-9)
        push = rep["closed_loop"]["pushes"][0]
        assert (t["applied_fx"][i], t["applied_fy"][i], t["applied_time"][i]) == (push["fx"], push["fy"], push["time"])
        s = survival(SimpleNamespace(columns=run.columns, report=rep), 1.3)
        assert t["survived"][i] == s["survived"], i
        assert t["survival_failed"][i] == next((k for k in SURVIVAL_CRITERIA if not s[k]["ok"]), "")
        assert t["steps_after_push"][i] == s["steps_after_push"]["taken"]
        assert t["min_dcm_margin"][i] == s["ends_standing"]["min_dcm_margin"]
        assert t["max_tilt_deg"][i] == s["stays_up"]["max_tilt_deg"]
    assert (t["outcome"][0], t["failed_check"][3]) == ("success", "fell")
    # the push of a named direction is push_trial's (inward while the right foot swings: +y)
    from legmotion.survival import push_direction
    assert t["applied_fy"][1] == 25.0 / 0.1 * push_direction("inward", "right")[1]


def test_a_landing_the_controller_moved_is_named_so():
    """Closed-loop rows: a landing whose footprint's given pose is not the scenario's (the stepper
    changed it) is `controller` in modified_by, realized relative to the standing sole; one the
    controller left alone and landing modification did not move copies the given landing."""
    import math

    from legmotion.scenario import parse_scenario
    spec = _spec(PUSHES)
    runner = PointRunner(spec)
    sc = parse_scenario(runner.scenario_mapping(0), base_dir=spec.base_dir)
    params = spec.point(0)
    row = {}
    moved = {0: ((0.25, -0.12, 0.0), (0.26, -0.12, math.radians(5.0)), ["reach"])}
    runner._closed_landing(row, sc, params, [
        {"step": 0, "given": {"x": 0.25, "y": -0.12, "yaw_deg": 0.0},
         "realized": {"x": 0.26, "y": -0.12, "yaw_deg": 5.0}, "modified_by": ["reach"]}])
    assert row["modified_by"] == "controller+reach"
    assert (row["given_x"], row["given_y"]) == pytest.approx((0.2, -0.19))  # the scenario's step
    assert (row["realized_x"], row["realized_y"], row["realized_yaw_deg"]) == pytest.approx((0.26, -0.215, 5.0))
    row = {}
    runner._fill_landing(row, sc, {0: ((0.2, -0.095, 0.0), (0.2, -0.095, 0.0), [])}, (0.0, 0.095, 0.0), 0.0)
    assert row["modified_by"] == ""
    assert (row["realized_x"], row["realized_y"]) == (row["given_x"], row["given_y"])
    row = {}
    runner._fill_landing(row, sc, moved, (0.0, 0.095, 0.0), 0.0)
    assert row["modified_by"] == "controller+reach"


# ---------------------------------------------------------------------------------------------
# Engines


def _ray_available():
    try:
        import ray  # noqa: F401
    except ImportError:
        return False
    return shutil.which("unshare") is not None and shutil.which("ip") is not None


@pytest.mark.skipif(not _ray_available(), reason="needs ray (the [sweep] extra) and unshare")
def test_a_ray_cluster_of_two_workers_gives_the_same_table(tmp_path, reference, push_reference):
    """The small landing sweep and the push sweep on a Ray cluster of two workers give the local
    engine's tables, row for row (every column but wall time)."""
    ref_out, ref = reference
    spec = _write(tmp_path / "small.yaml", SMALL)
    push_spec = _write(tmp_path / "pushes.yaml", PUSHES)
    out, push_out = tmp_path / "ray", tmp_path / "ray_pushes"
    bindir = os.path.dirname(sys.executable)
    ray = os.path.join(bindir, "ray")
    temp = f"/tmp/lm-ray-{os.getpid()}"
    # The cluster runs in namespaces of its own: a network namespace with only the loopback
    # interface (Ray binds 127.0.0.1 there and nothing leaves the machine) and a PID namespace
    # (with its own /proc). `ray stop --force` stops every Ray process it can see by name: in
    # the machine's PID namespace that includes the clusters of any other test run at the same
    # time (another work tree's, CI's), which made this test fail on a busy machine; here it
    # sees this cluster only, and the kernel ends whatever is left when the namespace's first
    # process exits. Started here, stopped at the end.
    sweep = f"{sys.executable} -m legmotion.cli sweep"
    script = (f"set -e; ip link set lo up; "
              f"{ray} start --head --num-cpus 2 --port 6379 --disable-usage-stats "
              f"--include-dashboard=false --temp-dir {temp} >/dev/null; "
              f"rc=0; {sweep} {spec} --out {out} --ray 127.0.0.1:6379 -q --debug || rc=$?; "
              f"[ $rc -ne 0 ] || {sweep} {push_spec} --out {push_out} --ray 127.0.0.1:6379 -q --debug || rc=$?; "
              f"{ray} stop --force >/dev/null 2>&1 || true; exit $rc")
    env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0", PATH=bindir + os.pathsep + os.environ["PATH"])
    r = subprocess.run(["unshare", "--net", "--pid", "--fork", "--mount-proc", "bash", "-c", script],
                       capture_output=True, text=True, timeout=600, env=env)
    shutil.rmtree(temp, ignore_errors=True)
    if r.returncode != 0 and "unshare" in r.stderr and "Operation not permitted" in r.stderr:
        pytest.skip("unshare --net --pid is not permitted here")
    assert r.returncode == 0, r.stderr[-3000:]
    from legmotion.sweep.table import read_table
    _same_rows(read_table(str(out)), ref.table)
    doc = json.loads((out / "sweep.json").read_text())
    assert doc["engine"] == "ray" and doc["run"]["workers"] == 2
    _same_rows(read_table(str(push_out)), push_reference[1].table)


class CrashingRunner(PointRunner):
    """Kills its own process on point 2 (as a crash in the C++ core would)."""

    def run(self, i):
        if i == 2:
            os.abort()
        return super().run(i)


class HangingRunner(PointRunner):
    def run(self, i):
        if i == 1:
            time.sleep(3600)
        return super().run(i)


def test_a_crashing_point_is_recorded_and_the_sweep_goes_on(tmp_path, reference):
    _, ref = reference
    result = run_sweep(_spec(), str(tmp_path / "crash"), workers=2, runner=f"{__name__}:CrashingRunner")
    t = result.table.to_pydict()
    assert t["point"] == list(range(8))
    assert t["outcome"][2] == "crashed" and not t["success"][2]
    assert t["failure"][2] == "the worker process died while running this point"
    assert result["run"]["restarts"] >= 1
    r = ref.table.to_pydict()
    for i in range(8):
        if i != 2:
            assert t["outcome"][i] == r["outcome"][i] and t["realized_x"][i] == r["realized_x"][i]


def test_a_point_over_its_time_or_cycle_budget_is_recorded(tmp_path):
    spec = _spec(run={"batch": 4, "timeout_s": 2.0})
    result = run_sweep(spec, str(tmp_path / "hang"), workers=1, runner=f"{__name__}:HangingRunner",
                       figures=False)
    t = result.table.to_pydict()
    assert t["outcome"][1] == "timeout"
    assert t["outcome"].count("timeout") == 1 and len(t["point"]) == 8
    budget = run_sweep(_spec(run={"cycle_budget": 50}, grid={"landing_x": [0.1]}), str(tmp_path / "budget"),
                       workers=1, figures=False).table.to_pydict()
    assert budget["outcome"] == ["cycle_budget"] and budget["cycles"] == [50]
    assert budget["failure"][0].startswith("exceeded its cycle budget of 50 cycles")


class SlowRunner(PointRunner):
    def run(self, i):
        time.sleep(0.4)
        return super().run(i)


def test_an_interrupted_sweep_resumes_from_what_was_written(tmp_path, reference):
    _, ref = reference
    spec = _write(tmp_path / "small.yaml", dict(SMALL, run={"batch": 1}))
    out = tmp_path / "resumed"
    first = (f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); "
             f"from legmotion.sweep import load_sweep_spec, run_sweep; "
             f"run_sweep(load_sweep_spec({str(spec)!r}), {str(out)!r}, workers=1, "
             f"runner='test_sweep:SlowRunner', figures=False)")
    env = dict(os.environ, LEGMOTION_SWEEP_FLUSH_ROWS="1")
    p = subprocess.Popen([sys.executable, "-c", first], env=env, start_new_session=True)

    def parts():
        return list((out / "parts").glob("part-*.parquet")) if (out / "parts").exists() else []
    try:
        deadline = time.monotonic() + 120
        while not parts():
            assert time.monotonic() < deadline and p.poll() is None
            time.sleep(0.05)
    finally:
        os.killpg(p.pid, signal.SIGKILL)  # the sweep and its worker, mid-sweep
        p.wait()
    cmd = [sys.executable, "-m", "legmotion.cli", "sweep", str(spec), "--out", str(out), "-j", "1",
           "-q", "--no-figures"]
    assert not (out / "points.parquet").exists()
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    doc = json.loads((out / "sweep.json").read_text())
    assert doc["status"] == "complete" and 1 <= doc["resumed_with_points_done"] < 8
    from legmotion.sweep.table import read_table
    _same_rows(read_table(str(out)), ref.table)
    # another spec in the same folder is refused
    other = _write(tmp_path / "other.yaml", dict(SMALL, grid={"landing_x": [0.1]}))
    r = subprocess.run(cmd[:4] + [str(other)] + cmd[5:], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and r.stderr.startswith("--out: ")


# ---------------------------------------------------------------------------------------------
# The map for planners


def test_the_map_answers_from_its_cells_or_by_running_the_point(reference):
    out, result = reference
    m = SteppingMap.load(str(out))
    t = result.table.to_pydict()
    i = 6  # yaw 30, x 0.2, y 0.0: moved off the standing sole
    a = m.query(0.2, 0.0, 30.0)
    assert a.source == "map" and a.success == t["success"][i]
    assert a.realized == pytest.approx((t["realized_x"][i], t["realized_y"][i], t["realized_yaw_deg"][i]), abs=1e-6)
    assert "+".join(a.modified_by) == t["modified_by"][i]
    ran = m.query(0.2, 0.0, 30.0, run="always")
    assert ran.source == "run" and ran.realized == pytest.approx(a.realized, abs=1e-6)
    off = m.query(0.21, 0.19, 0.0)
    assert off.source == "run" and off.given == pytest.approx((0.21, 0.19, 0.0), abs=1e-12)
    near = m.query(0.21, 0.19, 0.0, run="never")
    assert near.source == "map" and near.cell == {"landing_yaw_deg": 0.0, "landing_x": 0.2, "landing_y": 0.19}
    direct = landing_outcome(str(BASE), 0.2, 0.0, 30.0)
    assert direct.realized == pytest.approx(ran.realized, abs=1e-12)
    assert m.meta["standing_side"] == "right" and m.meta["swing_side"] == "left"
