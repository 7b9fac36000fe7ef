"""The paper's experiments as shipped scenarios, run end to end (issue: the pipeline of Fig. 2).

Every invariant is recomputed here from the written files with Pinocchio's own Python bindings
and the URDF named in report.json, not from the generator's own numbers.
"""
import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from legmotion.run import run_scenario
from legmotion.scenario import load_scenario

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = sorted((REPO / "scenarios").glob("*.yaml"))
CHECK_RUN = (REPO / ".." / "shared" / "tools" / "check_run.py").resolve()
EXPECTED_FAILURE = {"deeply_cross_legged_conventional"}
BASELINES = {"cross_legged_conventional", "deeply_cross_legged_conventional", "g1_cross_legged_conventional",
             "talos_cross_legged_conventional"}
# baselines whose feet collide by design (check_run.py --expect-collision)
COLLIDING = {"cross_legged_conventional", "g1_cross_legged_conventional", "talos_cross_legged_conventional"}
# Open-loop playback in MuJoCo (issue 12 item 4: every shipped robot stays up on its walks): by
# default the walks of the robots beyond hrp2like that test_simulate.py does not play already
# (hrp2like: a two-step walk there; Talos straight walking there); LEGMOTION_LONG=1 plays every
# completed walk (docs/experiments.md lists the last result of each).
OPEN_LOOP = {"g1_straight_walking", "g1_cross_legged", "talos_cross_legged"}
LONG = os.environ.get("LEGMOTION_LONG") == "1"


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("experiments")
    out = {}
    for path in SCENARIOS:
        d = root / path.stem
        res = run_scenario(load_scenario(str(path)), str(d), progress=False,
                           figures=path.stem == "cross_legged")
        out[path.stem] = (res, d)
    return out


def read_run(d):
    rep = json.loads((d / "report.json").read_text())
    fps = json.loads((d / "footprints.json").read_text())
    with open(d / "trajectory.csv", newline="") as f:
        rows = list(csv.reader(f))
    head, body = rows[0], rows[1:]
    cols = {}
    for j, name in enumerate(head):
        vals = [r[j] for r in body]
        try:
            cols[name] = np.array([float(v) for v in vals])
        except ValueError:
            cols[name] = np.array(vals)
    return rep, fps, cols


def se3(cols, prefix, k):
    q = pin.Quaternion(*(cols[f"{prefix}_q{a}"][k] for a in "wxyz"))
    return pin.SE3(q.normalized().matrix(), np.array([cols[f"{prefix}_{a}"][k] for a in "xyz"]))


def poly_world(poly, M):
    return [M.translation[:2] + M.rotation[:2, :2] @ np.array(v) for v in poly]


def sat_gap(P, Q):
    """> 0 when the convex polygons are apart (a lower bound of the gap), < 0 when they overlap."""
    best = -math.inf
    for poly in (P, Q):
        for i in range(len(poly)):
            e = poly[(i + 1) % len(poly)] - poly[i]
            n = np.array([-e[1], e[0]]) / np.linalg.norm(e)
            p = [n @ v for v in P]
            q = [n @ v for v in Q]
            best = max(best, min(q) - max(p), min(p) - max(q))
    return best


@pytest.mark.parametrize("name", [p.stem for p in SCENARIOS])
def test_scenario_outcome(runs, name):
    res, d = runs[name]
    rep, fps, cols = read_run(d)
    if name in EXPECTED_FAILURE:
        # Fig. 10, dotted: straight swing paths, the swing leg is stopped against the support
        # leg and the walk fails cleanly: exit status 1, every file written, a reason given.
        assert res.exit_code == 1 and rep["success"] is False
        assert "stopped" in rep["failure"] and rep["steps_completed"] < len(fps)
        assert np.all(np.isfinite(cols["q_RLEG_KNEE"]))
        return
    if name in COLLIDING:
        # The conventional generator's legs collide (Fig. 4): what the baseline is for, and never a
        # success (output-format.md: legs at least d_s apart): exit 1, the collision named.
        assert res.exit_code == 1 and rep["success"] is False and rep["expectation_met"] is True
        assert "legs came" in rep["failure"] and rep["steps_completed"] == len(fps)
        return
    assert res.exit_code == 0, rep["failure"]
    assert rep["success"] is True and rep["steps_completed"] == len(fps)


@pytest.mark.parametrize("name", [p.stem for p in SCENARIOS if p.stem not in EXPECTED_FAILURE])
def test_walk_invariants(runs, name):
    _, d = runs[name]
    rep, fps, cols = read_run(d)
    robot = rep["robot"]
    model = pin.buildModelFromUrdf(robot["urdf"])
    data = model.createData()
    names = robot["joint_names"]
    idx = [model.joints[model.getJointId(j)].idx_q for j in names]
    Q = np.stack([cols[f"q_{j}"] for j in names], axis=1)
    lo = model.lowerPositionLimit[idx]
    hi = model.upperPositionLimit[idx]
    vmax = np.array([model.velocityLimit[model.joints[model.getJointId(j)].idx_v] for j in names])
    dt = float(np.median(np.diff(cols["t"])))
    assert np.all(Q >= lo - 1e-9) and np.all(Q <= hi + 1e-9), "joint angle limits"
    assert np.max(np.abs(np.diff(Q, axis=0)) / dt / vmax) <= 1.0 + 1e-6, "joint velocity limits"

    sole = {s: model.getFrameId(robot["sole_frames"][s]) for s in ("left", "right")}
    spheres = robot["collision_spheres"]
    sf = [model.getFrameId(s["link"]) for s in spheres]
    by = {s["name"]: i for i, s in enumerate(spheres)}
    pairs = [(by[a], by[b]) for a, b in robot["collision_pairs"]]
    dmin = math.inf
    soles = {"left": [], "right": []}
    n = len(cols["t"])
    qk = pin.neutral(model)
    for j, value in (robot.get("locked_joints") or {}).items():
        qk[model.joints[model.getJointId(j)].idx_q] = value
    for k in range(n):
        qk[idx] = Q[k]
        pin.framesForwardKinematics(model, data, qk)
        W = se3(cols, "waist", k)
        for s, pre in (("left", "lsole"), ("right", "rsole")):
            M = W * data.oMf[sole[s]]
            soles[s].append(M)
            # The CSV's sole poses are the URDF's forward kinematics from the CSV's waist and q.
            assert np.linalg.norm(M.translation - se3(cols, pre, k).translation) < 1e-6
        c = [(W * data.oMf[f]).act(np.array(s["center"])) for f, s in zip(sf, spheres)]
        for a, b in pairs:
            dmin = min(dmin, np.linalg.norm(c[a] - c[b]) - spheres[a]["radius"] - spheres[b]["radius"])
    ds = robot["safety_distance"]
    if name in COLLIDING:
        assert dmin < ds, "the conventional generator's feet should collide (Fig. 4)"
        return
    assert dmin >= ds - 1e-3, f"legs came to {dmin:.4f} m"
    assert abs(rep["metrics"]["min_distance"] - dmin) < 1e-6

    # Standing soles never slide; swing soles land on their realized footprints.
    sup = cols["support"]
    for s in ("left", "right"):
        anchor = None
        for k in range(n):
            if sup[k] in (s, "double"):
                anchor = anchor or soles[s][k]
                rel = anchor.inverse() * soles[s][k]
                assert np.linalg.norm(rel.translation) < 1e-4, f"{s} sole slid at t={cols['t'][k]}"
            else:
                anchor = None
    landings = [(k, "right" if sup[k - 1] == "left" else "left") for k in range(1, n)
                if sup[k - 1] in ("left", "right") and sup[k] == "double"]
    assert len(landings) == len(fps)
    for (k, side), fp in zip(landings, fps):
        M = soles[side][k]
        r = fp["realized"]
        assert math.hypot(M.translation[0] - r["x"], M.translation[1] - r["y"]) < 1e-3
        assert abs(M.translation[2]) < 1e-3
        other = "left" if side == "right" else "right"
        polys = robot.get("sole_polygons") or {"left": robot["sole_polygon"], "right": robot["sole_polygon"]}
        gap = sat_gap(poly_world(polys[side], M), poly_world(polys[other], soles[other][k]))
        assert gap > 0.0, f"step {fp['step']} overlaps the other sole"
        moved = math.hypot(fp["given"]["x"] - r["x"], fp["given"]["y"] - r["y"]) > 1e-6
        assert moved == bool(fp["modified_by"])


def test_cross_legged_zmp_error_is_small(runs):
    """Fig. 16: the multi-body ZMP stays within 3 cm of the COG generator's (paper: ~2 cm)."""
    rep, _, cols = read_run(runs["cross_legged"][1])
    err = np.hypot(cols["zmp_x"] - cols["zmp_ref_x"], cols["zmp_y"] - cols["zmp_ref_y"])[3:-3]
    assert np.percentile(err, 99.5) <= 0.03
    assert rep["metrics"]["max_zmp_error"] is not None


def test_deeply_cross_legged_needs_and_gets_landing_modification(runs):
    """Fig. 10: unreachable crossed landings are moved toward the robot's own side by the
    reachability feedback (Eq. 10-11), and the walk completes."""
    _, fps, _ = read_run(runs["deeply_cross_legged"][1])
    step1 = fps[1]
    assert "reach" in step1["modified_by"]
    assert step1["realized"]["y"] < step1["given"]["y"] - 0.01  # moved right, toward its side


def test_wide_step_turning_removes_overlaps_and_raises_the_waist(runs):
    """Fig. 11-12: overlapping footprints moved by the minimum translation; the relaxed waist
    height lets the waist rise when the knees come close."""
    rep, fps, cols = read_run(runs["wide_step_turning"][1])
    assert any("overlap" in f["modified_by"] for f in fps)
    assert rep["qp"]["variables"] == 15 + 2  # + e_psi, e_yaw (docs/solver.md: used only where needed)
    z0 = cols["waist_z"][0]
    assert np.max(cols["waist_z"]) > z0 + 0.005


def test_qp_size_of_the_paper_configuration(runs):
    """14 variables (12 joints + e_x, e_y), 12 equalities, 24 joint rows + one row per pair; plus
    the two yaw relaxations (e_psi, e_yaw), which stay 0 unless the paper's problem has no
    solution (WaistYawRelaxation::WhenInfeasible, docs/solver.md)."""
    rep, _, _ = read_run(runs["cross_legged"][1])
    assert rep["qp"]["variables"] == 14 + 2
    assert rep["qp"]["equality_constraints"] == 12
    assert rep["qp"]["inequality_constraints"] == 24 + len(rep["robot"]["collision_pairs"]) == 49


def test_events_mid_swing_stay_continuous(runs):
    """A footstep changed mid-swing: no jump in swing-foot or COG velocity beyond an ordinary
    cycle's (the largest per-cycle velocity change of a walk without the event)."""
    _, _, ev = read_run(runs["events_midswing"][1])
    _, _, base = read_run(runs["straight_walking"][1])

    def max_dv(cols, prefix):
        p = np.stack([cols[f"{prefix}_{a}"] for a in "xy"], axis=1)
        v = np.diff(p, axis=0) / 0.005
        return np.max(np.linalg.norm(np.diff(v, axis=0), axis=1))

    for prefix in ("lsole", "rsole", "cog"):
        assert max_dv(ev, prefix) <= 1.5 * max_dv(base, prefix), prefix


def test_figures_written(runs):
    d = runs["cross_legged"][1] / "figures"
    names = sorted(p.name for p in d.glob("*.png"))
    for must in ("foot_trajectories.png", "knee_velocity_ratio.png", "distances.png", "waist_height.png",
                 "cycle_time.png", "zmp_lateral.png", "zmp_plan.png"):
        assert must in names
        assert (d / must).stat().st_size > 10_000


@pytest.mark.skipif(not CHECK_RUN.is_file(), reason="shared/tools/check_run.py not beside the repo")
@pytest.mark.parametrize("name", [p.stem for p in SCENARIOS])
def test_independent_checker_agrees(runs, name):
    """The run's own verdict is the checker's, on every shipped scenario (a baseline that
    declares expect_collision is checked as such)."""
    res, d = runs[name]
    sc = load_scenario(str(REPO / "scenarios" / f"{name}.yaml"))
    args = [sys.executable, str(CHECK_RUN), str(d), "--scenario", str(REPO / "scenarios" / f"{name}.yaml")]
    if sc.expect_collision:
        args.append("--expect-collision")
    proc = subprocess.run(args, capture_output=True, text=True)
    rep = json.loads((d / "report.json").read_text())
    if sc.expect_collision:
        # --expect-collision asks "did the baseline collide, every other check holding"; the
        # checker also wants the report to say success, which a baseline never does
        # (output-format.md: legs at least d_s apart), so that is its only complaint when the
        # baseline did what it is for.
        fails = [ln for ln in proc.stdout.splitlines() if ln.startswith("FAIL ") and not ln.startswith("FAIL (")]
        others = [f for f in fails if not f.startswith("FAIL report success=False")]
        assert rep["success"] is False and (not others) == rep["expectation_met"], proc.stdout
        if name not in EXPECTED_FAILURE:
            assert not others, proc.stdout
    else:
        assert (proc.returncode == 0) == res.success, proc.stdout + proc.stderr
        if name not in EXPECTED_FAILURE:
            assert proc.returncode == 0, proc.stdout + proc.stderr
    # Without it, the checker's plain verdict is the report's success, baselines included.
    plain = subprocess.run(args[:3], capture_output=True, text=True)
    assert (plain.returncode == 0) == res.success, plain.stdout + plain.stderr


@pytest.mark.parametrize("name", [p.stem for p in SCENARIOS
                                  if p.stem not in BASELINES and (LONG or p.stem in OPEN_LOOP)])
def test_shipped_walk_stays_up_open_loop(runs, name):
    """Played open loop on stiff servos (legmotion simulate, default settings scaled to the robot):
    measured max tilt 0.10 deg (G1 straight), 0.07 deg (G1 cross-legged), 0.20 deg (Talos
    cross-legged), stance slip at most 2.4 mm; before the locked joints were held and G1's settings
    scaled, G1 straight walking fell at 1.69 s."""
    pytest.importorskip("mujoco")
    from legmotion.simulate import simulate_run

    res = simulate_run(str(runs[name][1]))
    assert res.stayed_up, res.summary()
    assert res.metrics["max_tilt_deg"] < 1.0, res.summary()
    assert res.metrics["max_slip"] < 0.01, res.summary()


def test_g1_stands_still_in_half_sitting(runs):
    """G1's 17 locked joints (waist, arms) hold in the simulation: standing 2 s in the walk's first
    posture (before they were held, the arms and torso swung free and G1 fell at 1.47 s)."""
    pytest.importorskip("mujoco")
    from legmotion.simulate import (build_model, hold_first_sample, load_run_trajectory, settings_for_robot,
                                    simulate_trajectory)

    traj = load_run_trajectory(str(runs["g1_straight_walking"][1]))
    assert len(traj.locked_joints) == 17
    sim = build_model(traj.urdf, traj.joint_names, traj.sole_frames, traj.sole_polygon, traj.root_link,
                      settings_for_robot(traj), sole_polygons=traj.sole_polygons, locked_joints=traj.locked_joints)
    assert sim.model.njnt == 13
    res = simulate_trajectory(sim, hold_first_sample(traj, 2.0))
    assert res.stayed_up and res.metrics["max_tilt_deg"] < 0.1 and res.metrics["max_slip"] < 1e-3
