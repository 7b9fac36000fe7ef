"""Pushes in the closed-loop simulation and the survival test (issue 19 items 1, 4, 5, 6;
docs/simulation.md "Pushes"): a push changes the simulated momentum by its impulse, bad push
specifications are refused with a clear error, the survival test calls a fall a fall, and the
survivable-impulse search scans, bisects and flags non-monotone results."""
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import legmotion

mujoco = pytest.importorskip("mujoco")
if not hasattr(legmotion, "Stabilizer"):
    pytest.skip("compiled control loop not built", allow_module_level=True)

from legmotion.closed_loop import ClosedLoopSettings, run_closed_loop  # noqa: E402
from legmotion.multibody_zmp import MultibodyModel  # noqa: E402
from legmotion.scenario import PushSpec, ScenarioError, load_scenario, parse_push, parse_scenario  # noqa: E402
from legmotion.survival import push_trial, survivable_impulse, survival  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PUSH_WALK = os.path.join(ROOT, "scenarios", "push_walk.yaml")

STAND = """
name: stand
robot: hrp2like
initial_double_support: 0.8
final_double_support: 0.4
footsteps:
  - {side: right, x: 0.0, y: -0.095}
"""


def test_push_changes_the_momentum_by_its_impulse(tmp_path):
    # Standing in double support, a 60 N push along +y for 0.1 s at t = 0.3 s: the robot's
    # horizontal momentum change equals the push impulse plus the ground's horizontal impulse.
    sc = parse_scenario(STAND)
    st = ClosedLoopSettings(pushes=[PushSpec(0.3, 0.0, 60.0, 0.1, 0)], duration=0.6)
    res = run_closed_loop(sc, None, settings=st)
    entry = res.report["closed_loop"]["pushes"][0]
    assert entry["physics_steps"] == 100
    np.testing.assert_allclose(entry["applied_impulse"], [0.0, 6.0], atol=1e-9)
    c = res.columns
    t = np.asarray(c["t"], dtype=float)
    robot = res.report["robot"]
    mb = MultibodyModel.from_robot_info(robot)
    waist = np.column_stack([c[f"gt_waist_{a}"] for a in ("x", "y", "z", "qx", "qy", "qz", "qw")])
    q = np.column_stack([c[f"gt_q_{j}"] for j in robot["joint_names"]])
    mz = mb.zmp(t, waist, q)
    i0, i1 = int(np.searchsorted(t, 0.25)), int(np.searchsorted(t, 0.45))
    dp = mb.mass * (mz.com_velocity[i1, :2] - mz.com_velocity[i0, :2])
    ground = np.zeros(2)
    for k in range(i0 + 1, i1 + 1):  # gt forces: averaged over the cycle ending at row k
        ground += 0.005 * np.array([c["gt_lforce_x"][k] + c["gt_rforce_x"][k],
                                    c["gt_lforce_y"][k] + c["gt_rforce_y"][k]])
    push = dp - ground
    assert push[1] == pytest.approx(6.0, rel=0.1), (dp, ground)
    assert abs(push[0]) < 0.6
    # the angular impulse about the COM: (waist origin - COM) x F over the push
    L = np.asarray(entry["angular_impulse_about_com"])
    ip = int(np.searchsorted(t, 0.3))
    r = waist[ip, :3] - mz.com[ip]  # the waist origin relative to the COM (below it on hrp2like)
    expected = np.cross(r, [0.0, 60.0, 0.0]) * 0.1
    np.testing.assert_allclose(L, expected, atol=0.05 * np.linalg.norm(expected) + 1e-3)


@pytest.mark.parametrize("text,what", [("1,2", "TIME,FX,FY"), ("1,2,x", "numbers"),
                                       ("nan,1,1", "finite"), ("-1,10,0", "time"),
                                       ("1,10,0,0", "duration"), ("1,9000,0", "fx")])
def test_bad_push_specifications_are_refused(text, what):
    with pytest.raises(ScenarioError) as e:
        parse_push(text, end=10.0)
    assert str(e.value).startswith("--push: ") and what in str(e.value)


def test_bad_scenario_pushes_are_refused():
    base = STAND + "pushes:\n  - {time: 0.5, fx: 1, fy: 2, duration: 0}\n"
    with pytest.raises(ScenarioError, match=r"pushes\[0\]\.duration"):
        parse_scenario(base)
    with pytest.raises(ScenarioError, match=r"pushes\[0\]\.fy"):
        parse_scenario(STAND + "pushes:\n  - {time: 0.5, fx: 1}\n")
    with pytest.raises(ScenarioError, match=r"pushes\[0\]\.time"):
        parse_scenario(STAND + "pushes:\n  - {time: 99, fx: 1, fy: 0}\n")
    ok = parse_scenario(STAND + "pushes:\n  - {time: 0.5, fx: 1, fy: 2}\n")
    assert ok.pushes[0].duration == pytest.approx(0.1)
    assert load_scenario(PUSH_WALK).pushes[0].fy == pytest.approx(20.0)


def test_cli_refuses_a_bad_push(tmp_path):
    exe = os.path.join(os.path.dirname(sys.executable), "legmotion")
    r = subprocess.run([exe, "simulate", PUSH_WALK, "--closed-loop", "--out", str(tmp_path / "o"),
                        "--push", "1,2"], capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.startswith("--push:"), r.stderr
    r = subprocess.run([exe, "simulate", str(tmp_path), "--push", "1,2,3"], capture_output=True, text=True)
    assert r.returncode == 2 and "only with --closed-loop" in r.stderr


def test_survival_calls_a_fall_a_fall():
    # A large inward push (40 N s while the right foot swings) with no stepping and no
    # stabilizer: the robot falls, and the survival test says so.
    sc = load_scenario(PUSH_WALK)
    s = push_trial(sc, "inward", 3.0, 40.0, controller="pass_through")
    assert not s["survived"]
    assert not s["stays_up"]["ok"]


def test_the_push_walk_survives_its_own_small_push():
    sc = load_scenario(PUSH_WALK)
    st = ClosedLoopSettings()
    res = run_closed_loop(sc, None, controller="stabilizer", settings=st)
    s = survival(res, sc.pushes[0].time)
    assert s["survived"], s


def test_survivable_impulse_search_scans_bisects_and_flags():
    def fake(threshold, holes=()):
        def run(j):
            ok = j <= threshold or any(abs(j - h) < 1e-9 for h in holes)
            return {"survived": ok, **{k: {"ok": ok} for k in ("stays_up", "soles_only", "steps_after_push",
                                                               "ends_standing", "legs_apart")}}
        return run
    r = survivable_impulse(fake(7.3))
    assert 6.8 <= r["survivable_impulse"] <= 7.3 and r["first_failure"] == pytest.approx(8.0)
    assert not r["non_monotone"]
    scanned = sorted(t["impulse"] for t in r["trials"])
    assert {2.0, 4.0, 6.0, 8.0, 10.0} <= set(scanned)  # the scan, two failures in a row
    # a success above a failure (a scan that goes on) is flagged, not hidden
    r = survivable_impulse(fake(5.0, holes=(8.0,)), max_impulse=10.0)
    assert r["non_monotone"] and r["successes_above_a_failure"] == [8.0]
    assert r["survivable_impulse"] == pytest.approx(5.0) and r["first_failure"] == pytest.approx(6.0)
    r2 = survivable_impulse(fake(60.0), max_impulse=6.0)
    assert r2["reached_max"] and r2["survivable_impulse"] == pytest.approx(6.0)
