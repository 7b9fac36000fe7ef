"""Physics playback of a generated walk (legmotion.simulate): the MuJoCo model matches the URDF and
the run, the robot stands in half-sitting, and a short straight walk played open loop stays up
with small drift, tilt and slip."""
import math

import numpy as np
import pytest

import legmotion

mujoco = pytest.importorskip("mujoco")
if not hasattr(legmotion, "PatternGenerator"):
    pytest.skip("compiled pattern generator not built", allow_module_level=True)

from legmotion.run import run_scenario  # noqa: E402
from legmotion.scenario import load_scenario  # noqa: E402
from legmotion.simulate import (SimulationSettings, build_model, hold_first_sample,  # noqa: E402
                                load_run_trajectory, simulate_run, simulate_trajectory)

TWO_STEPS = """
name: two steps
robot: hrp2like
control_period: 0.005
timing: {single_support: 0.7, double_support: 0.1, step_height: 0.07}
initial_double_support: 1.0
final_double_support: 0.8
start:
  left:  {x: 0.0, y: 0.095, yaw_deg: 0}
  right: {x: 0.0, y: -0.095, yaw_deg: 0}
footsteps:
  - {side: right, x: 0.2, y: -0.095}
  - {side: left,  x: 0.2, y: 0.095}
"""
ROBOT_MASS = 58.0  # [kg], models/hrp2like/README.md
INITIAL_DOUBLE_SUPPORT = 1.0


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    base = tmp_path_factory.mktemp("sim")
    path = base / "two_steps.yaml"
    path.write_text(TWO_STEPS)
    out = base / "run"
    result = run_scenario(load_scenario(str(path)), str(out), progress=False, figures=False)
    assert result.success, result.failure
    return str(out)


@pytest.fixture(scope="module")
def traj(run_dir):
    return load_run_trajectory(run_dir)


@pytest.fixture(scope="module")
def sim(traj):
    return build_model(traj.urdf, traj.joint_names, traj.sole_frames, traj.sole_polygon,
                       traj.root_link, SimulationSettings())


@pytest.fixture(scope="module")
def walk(run_dir):
    return simulate_run(run_dir)


def test_model_has_free_base_and_twelve_servos(sim):
    m = sim.model
    assert m.nu == 12
    assert m.njnt == 13 and m.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    assert m.nq == 7 + 12 and m.nv == 6 + 12
    assert sorted(m.actuator_trnid[:, 0]) == sorted(
        mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in sim.joint_names)
    assert abs(sim.mass - ROBOT_MASS) < 0.01 * ROBOT_MASS


def test_initial_sole_frames_match_the_run(sim, traj):
    # The MuJoCo kinematics at the run's first waist pose and q put the sole sites where the
    # generator's model puts the soles (on the ground): same URDF, so agreement to rounding.
    d = mujoco.MjData(sim.model)
    w = traj.waist[0]
    d.qpos[0:3] = w[0:3]
    d.qpos[3:7] = [w[6], w[3], w[4], w[5]]
    d.qpos[sim.qpos_index] = traj.q[0]
    mujoco.mj_kinematics(sim.model, d)
    for side in ("left", "right"):
        np.testing.assert_allclose(d.site_xpos[sim.sole_sites[side]], traj.soles[side][0, 0:3],
                                   atol=1e-6)


def test_standing_in_half_sitting_stays_up(sim, traj):
    res = simulate_trajectory(sim, hold_first_sample(traj, 1.0))
    assert res.stayed_up
    m = res.metrics
    assert m["max_tilt_deg"] < 1.0
    # Standing still: the base settles into the soft contact and the servo deflection under
    # gravity, both below a few millimetres; the feet do not move.
    assert m["max_waist_drift"] < 0.005
    assert m["max_slip"] < 0.001
    # All the weight on the ground and the ZMP at rest on the planned static ZMP (the COM
    # projection), once the initial settling is over (last half second).
    late = res.time > res.time[-1] - 0.5
    total = res.foot_force["left"][late, 2] + res.foot_force["right"][late, 2]
    np.testing.assert_allclose(np.mean(total), ROBOT_MASS * 9.81, rtol=0.01)
    late_ctrl = res.control_time > res.control_time[-1] - 0.5
    err = np.linalg.norm(res.control_zmp_filtered[late_ctrl] - traj.zmp[0], axis=1)
    assert np.max(err) < 0.01


def test_walk_stays_up_with_small_drift(walk, traj):
    # Measured on the current code with the default settings: max tilt 0.20 deg, final drift
    # 1.3 mm, slip 0.8 mm, filtered steady ZMP error rms 3.9 cm (docs/simulation.md). The bounds
    # leave room for a factor of 3 or more, except the ZMP one (1.5).
    assert walk.stayed_up, walk.fall_reason
    m = walk.metrics
    assert walk.simulated_time == pytest.approx(traj.t[-1] - traj.t[0], abs=2e-3)
    assert m["min_waist_height_ratio"] > 0.98
    assert m["max_tilt_deg"] < 1.0
    assert m["final_waist_drift"] < 0.015
    assert m["max_slip"] < 0.005
    # The measured ZMP follows the planned one in the mean (the rocking of the compliant robot
    # and the early touch-down spread it, see docs/simulation.md).
    assert m["zmp_error_filtered_steady"]["rms"] < 0.06


def test_walk_stays_up_in_initial_double_support(walk, traj):
    # Before the first lift-off nothing moves quickly: the measured ZMP is on the planned one.
    k = walk.control_time < INITIAL_DOUBLE_SUPPORT - 0.05
    k &= walk.control_time > 0.3  # after the initial settling into the contact
    err = np.linalg.norm(walk.control_zmp_filtered[k] - traj.zmp[: len(k)][k], axis=1)
    assert np.max(err) < 0.01
    assert np.max(walk.tilt_deg[walk.time < INITIAL_DOUBLE_SUPPORT]) < 0.5


def test_servo_gains_are_used(run_dir):
    res = simulate_run(run_dir, duration=0.2, kp=2.0e4, kd=50.0)
    assert res.settings["kp"] == 2.0e4 and res.settings["kd"] == 50.0
    assert res.simulated_time == pytest.approx(0.2, abs=2e-3)


def test_settings_are_validated():
    with pytest.raises(ValueError, match="contact_timeconst"):
        SimulationSettings(timestep=0.004, contact_timeconst=0.005).validate()
    with pytest.raises(ValueError, match="kp"):
        SimulationSettings(kp=0.0).validate()
    assert math.isfinite(SimulationSettings().kp)


# ---- every shipped robot (issue 12): Talos's URDF names its meshes by package:// URIs

def test_package_meshes_resolve_to_files():
    from pathlib import Path
    import xml.etree.ElementTree as ET

    from legmotion.robot_config import load_robot_config, urdf_with_resolved_meshes

    _, info = load_robot_config("talos")
    src = ET.parse(info["urdf"]).getroot()
    assert any(m.get("filename", "").startswith("package://") for m in src.iter("mesh"))
    resolved = ET.parse(urdf_with_resolved_meshes(info["urdf"])).getroot()
    names = [m.get("filename") for m in resolved.iter("mesh")]
    assert names and all(Path(n).is_file() for n in names)


def test_talos_walk_stays_up(tmp_path):
    """The shipped Talos scenario, played open loop (the URDF's collision meshes do not collide;
    the feet touch the ground through the sole boxes)."""
    from pathlib import Path

    sc = Path(__file__).resolve().parents[2] / "scenarios" / "talos_straight_walking.yaml"
    out = tmp_path / "talos"
    result = run_scenario(load_scenario(str(sc)), str(out), progress=False, figures=False)
    assert result.success, result.failure
    res = simulate_run(str(out))
    assert res.stayed_up, res.summary()


def test_mesh_uris_of_every_kind_resolve(tmp_path):
    from legmotion.robot_config import _cmeel_share, resolve_mesh_uri

    rel = "example-robot-data/robots/talos_data/meshes/torso/torso_2.STL"
    target = str((_cmeel_share() / rel).resolve())
    for uri in (f"package://{rel}", f"cmeel://{rel}", f"/elsewhere/lib/python3.11/site-packages/cmeel.prefix/share/{rel}",
                "package://talos_data/meshes/torso/torso_2.STL"):
        assert resolve_mesh_uri(uri, tmp_path) == target, uri
    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "foot.stl").write_text("solid x\nendsolid x\n")
    assert resolve_mesh_uri("m/foot.stl", tmp_path) == str(tmp_path / "m" / "foot.stl")
    assert resolve_mesh_uri("file://m/foot.stl", tmp_path) == str(tmp_path / "m" / "foot.stl")
    assert resolve_mesh_uri("package://nowhere/x.stl", tmp_path) == "package://nowhere/x.stl"
