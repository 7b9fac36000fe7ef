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


# ---- the model of any robot (issue 12 item 4): locked joints hold, each foot its own outline

def _traj_stub(polygons, stance):
    """The parts of a RunTrajectory robot_scaling reads: the soles' polygons and start stance."""
    from legmotion.simulate import RunTrajectory

    pose = lambda y: np.array([[0.0, y, 0.0, 0.0, 0.0, 0.0, 1.0]])  # noqa: E731
    z = np.zeros((1, 2))
    return RunTrajectory(t=np.zeros(1), q=np.zeros((1, 12)), qdot=np.zeros((1, 12)), waist=pose(0.0),
                         soles={"left": pose(stance / 2), "right": pose(-stance / 2)}, support=["double"],
                         zmp=z, zmp_ref=z, joint_names=[], urdf="", sole_frames={},
                         sole_polygon=np.asarray(polygons["left"]), root_link="",
                         sole_polygons={k: np.asarray(v) for k, v in polygons.items()})


def test_locked_joints_hold_their_config_values():
    """Every non-leg joint is removed from the MuJoCo model with its link turned to the config's
    locked value: Talos's 20 arm, torso, head and gripper joints (before, they swung free) sit
    where the generator's model (Pinocchio) puts them."""
    import pinocchio as pin

    from legmotion.robot_config import load_robot_config
    from legmotion.simulate import initial_state

    cfg, info = load_robot_config("talos")
    sim = build_model(info["urdf"], info["joint_names"], info["sole_frames"], info["sole_polygon"],
                      info["root_link"], sole_polygons=info["sole_polygons"], locked_joints=info["locked_joints"])
    m = sim.model
    assert m.njnt == 13 and m.nu == 12  # the free flyer and the 12 leg joints, nothing else
    d = mujoco.MjData(m)
    initial_state(sim, d, np.array([0, 0, 1.0, 0, 0, 0, 1.0]), np.asarray(cfg.half_sitting))
    model = pin.buildModelFromUrdf(info["urdf"], pin.JointModelFreeFlyer())
    data = model.createData()
    q = pin.neutral(model)
    q[2] = 1.0
    for n, v in list(info["locked_joints"].items()) + list(zip(info["joint_names"], cfg.half_sitting)):
        q[model.joints[model.getJointId(n)].idx_q] = v
    pin.framesForwardKinematics(model, data, q)
    assert abs(info["locked_joints"]["arm_left_4_joint"]) > 0.5  # a bent elbow: a real test
    for link in ("arm_left_7_link", "arm_right_4_link", "head_2_link", "torso_2_link"):
        b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, link)
        T = data.oMf[model.getFrameId(link)]
        np.testing.assert_allclose(d.xpos[b], T.translation, atol=1e-9)
        np.testing.assert_allclose(d.xmat[b].reshape(3, 3), T.rotation, atol=1e-9)


def test_each_foot_collides_through_its_own_outline():
    """G1's rounded soles (12-vertex outlines, one per foot) become extruded meshes whose bottom
    face is the foot's own outline; hrp2like's rectangle stays a box of the sole's size."""
    from legmotion.robot_config import load_robot_config

    _, info = load_robot_config("g1")
    sim = build_model(info["urdf"], info["joint_names"], info["sole_frames"], info["sole_polygon"],
                      info["root_link"], sole_polygons=info["sole_polygons"], locked_joints=info["locked_joints"])
    m = sim.model
    for side in ("left", "right"):
        g = sim.foot_geoms[side]
        assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH
        mid = m.geom_dataid[g]
        V = m.mesh_vert[m.mesh_vertadr[mid]:m.mesh_vertadr[mid] + m.mesh_vertnum[mid]]
        # mesh vertices are stored about the mesh's own frame: back to the sole frame
        R = np.empty(9)
        mujoco.mju_quat2Mat(R, m.geom_quat[g])
        W = V @ R.reshape(3, 3).T + m.geom_pos[g]
        bottom = W[np.abs(W[:, 2]) < 1e-6][:, :2]  # MuJoCo keeps mesh vertices in float32
        P = np.asarray(info["sole_polygons"][side])
        assert len(bottom) == len(P)
        for p in P:
            assert np.min(np.linalg.norm(bottom - p, axis=1)) < 1e-6
        np.testing.assert_allclose(np.asarray(sim.sole_polygons[side]), P)
    inter = np.asarray(info["sole_polygon"])  # the intersection of both feet: not what a foot stands on
    assert inter.shape != np.asarray(info["sole_polygons"]["left"]).shape


def test_hrp2like_feet_stay_boxes(sim):
    for side in ("left", "right"):
        g = sim.foot_geoms[side]
        assert sim.model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
        np.testing.assert_allclose(sim.model.geom_size[g][:2], [0.217 / 2, 0.138 / 2], atol=1e-12)


def test_settings_are_scaled_only_for_soles_narrow_for_their_stance():
    from legmotion.simulate import REFERENCE_SOLE_TO_STANCE, robot_scaling, settings_for_robot

    hrp2 = {"left": [[0.14, 0.069], [-0.077, 0.069], [-0.077, -0.069], [0.14, -0.069]]}
    hrp2["right"] = hrp2["left"]
    assert robot_scaling(_traj_stub(hrp2, 0.19)) == pytest.approx(1.0)
    assert robot_scaling(_traj_stub(hrp2, 0.15)) == 1.0  # wider soles for the stance: never softer
    s = settings_for_robot(_traj_stub(hrp2, 0.19))
    assert (s.kp, s.kd, s.contact_timeconst, s.robot_scaling) == pytest.approx((1e5, 1e3, 0.005, 1.0))
    narrow = {k: [[x, 0.5 * y] for x, y in v] for k, v in hrp2.items()}  # half as wide
    r = robot_scaling(_traj_stub(narrow, 0.19))
    assert r == pytest.approx(0.5) and r == pytest.approx((0.069 / 0.19) / REFERENCE_SOLE_TO_STANCE)
    s = settings_for_robot(_traj_stub(narrow, 0.19))
    assert (s.kp, s.kd, s.contact_timeconst, s.robot_scaling) == pytest.approx((2e5, 2e3, 0.0025, 0.5))
    assert settings_for_robot(_traj_stub(narrow, 0.19), s).kp == pytest.approx(2e5)  # not twice
    tiny = {k: [[x, 0.1 * y] for x, y in v] for k, v in hrp2.items()}
    assert settings_for_robot(_traj_stub(tiny, 0.19)).contact_timeconst == pytest.approx(0.002)  # 2 steps
