"""RobotModel (Eq. 1): Jacobians by finite differences, chain consistency, and the hrp2like model
checked against Pinocchio's own Python bindings."""
import os
import shutil
import subprocess
import sysconfig
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml

import legmotion
from legmotion.robot_config import load_robot_config, models_dir

ROOT = Path(__file__).resolve().parents[2]
ROBOTS = ["hrp2like", "talos"]
SIDES = [legmotion.Side.Left, legmotion.Side.Right]
N_CONFIGS = 200

# Central differences with step h: the truncation error is h^2/6 |f'''| and the rounding error
# about eps |f| / h. Positions and rotations here are of order 1 (lengths < 1.5 m, unit rotation
# matrices) with derivatives of order 1 up to the third, so the error on a Jacobian entry is
# about 1e-12 / 6 + 2.2e-16 / 1e-6 ~ 2e-10. 1e-6 leaves a margin of several thousand while any
# wrong column, sign or frame gives errors of order 0.01 to 1.
FD_STEP = 1e-6
FD_TOL = 1e-6


@pytest.fixture(scope="module", params=ROBOTS)
def robot(request):
    cfg, info = load_robot_config(request.param)
    return request.param, cfg, info, legmotion.RobotModel(cfg)


def random_configs(model, n, seed):
    rng = np.random.default_rng(seed)
    lo, hi = np.asarray(model.lower_limits()), np.asarray(model.upper_limits())
    return lo + (hi - lo) * rng.random((n, 12))


def fd_jacobians(model, q, support, h=FD_STEP):
    """Finite-difference counterparts of LegKinematics' Jacobians, all relative to S and in S.

    Linear rows: d p / d q_k of the frame origin in S. Angular rows: the angular velocity of the
    frame relative to S in S coordinates, w^ = dR/dt R^T (R = rotation of the frame in S), whose
    central difference is log3(R(q + h e_k) R(q - h e_k)^T) / (2h).
    """
    n = model.n_spheres()
    Jw, Jf, Jc = np.zeros((6, 12)), np.zeros((6, 12)), np.zeros((3 * n, 12))
    for k in range(12):
        dq = np.zeros(12)
        dq[k] = h
        kp, km = model.compute(q + dq, support), model.compute(q - dq, support)
        for J, name in ((Jw, "waist_in_support"), (Jf, "swing_sole_in_support")):
            Tp, Tm = getattr(kp, name), getattr(km, name)
            J[:3, k] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
            J[3:, k] = pin.log3(Tp[:3, :3] @ Tm[:3, :3].T) / (2 * h)
        Jc[:, k] = (np.asarray(kp.sphere_centers) - np.asarray(km.sphere_centers)).T.reshape(-1) / (2 * h)
    return Jw, Jf, Jc


@pytest.mark.parametrize("support", SIDES, ids=["left_support", "right_support"])
def test_jacobians_match_finite_differences(robot, support):
    name, _, _, model = robot
    worst = {"waist": 0.0, "swing_sole": 0.0, "spheres": 0.0}
    for q in random_configs(model, N_CONFIGS, seed=10 * ROBOTS.index(name) + SIDES.index(support)):
        k = model.compute(q, support)
        Jw, Jf, Jc = fd_jacobians(model, q, support)
        assert np.asarray(k.waist_jacobian).shape == (6, 12)
        assert np.asarray(k.swing_sole_jacobian).shape == (6, 12)
        assert np.asarray(k.sphere_jacobians).shape == (3 * model.n_spheres(), 12)
        worst["waist"] = max(worst["waist"], np.abs(k.waist_jacobian - Jw).max())
        worst["swing_sole"] = max(worst["swing_sole"], np.abs(k.swing_sole_jacobian - Jf).max())
        worst["spheres"] = max(worst["spheres"], np.abs(k.sphere_jacobians - Jc).max())
    print(f"{name} {support}: max |J - J_fd| {worst}")
    for key, err in worst.items():
        assert err < FD_TOL, f"{name}, {support}: {key} Jacobian differs from finite differences by {err:.3e}"


def test_jacobian_columns_follow_q_order(robot):
    """With the left sole as support, the right leg's joints (q[0:6]) cannot move the waist."""
    _, _, _, model = robot
    for q in random_configs(model, 20, seed=7):
        kl = model.compute(q, legmotion.Side.Left)
        kr = model.compute(q, legmotion.Side.Right)
        assert np.abs(kl.waist_jacobian[:, :6]).max() == 0.0
        assert np.abs(kr.waist_jacobian[:, 6:]).max() == 0.0
        assert np.abs(kl.swing_sole_jacobian[:, :6]).max() > 1e-3


def random_pose(rng):
    T = np.eye(4)
    T[:3, :3] = pin.exp3(rng.normal(size=3))
    T[:3, 3] = rng.uniform(-2, 2, 3)
    return T


def test_both_feet_placed_from_one_configuration(robot):
    """Left sole at a random world pose -> waist through the left-support chain -> right sole
    through the waist; the waist through the right-support chain must land on the same pose."""
    _, _, _, model = robot
    rng = np.random.default_rng(3)
    worst = 0.0
    for q in random_configs(model, 50, seed=11):
        T_wl = random_pose(rng)
        kl = model.compute(q, legmotion.Side.Left)
        kr = model.compute(q, legmotion.Side.Right)
        waist = T_wl @ kl.waist_in_support
        T_wr = waist @ model.sole_in_waist(q, legmotion.Side.Right)
        waist_r = T_wr @ kr.waist_in_support
        worst = max(worst, np.abs(waist_r - waist).max())
        # The swing sole of the left-support chain is the right sole placed above.
        assert np.abs(T_wl @ kl.swing_sole_in_support - T_wr).max() < 1e-12
        # The support sole in the waist is the inverse of the waist in the support sole.
        assert np.abs(kl.waist_in_support @ model.sole_in_waist(q, legmotion.Side.Left) - np.eye(4)).max() < 1e-12
    assert worst < 1e-12, worst


def pin_q(pmodel, names, q, q_base=None):
    """q in our order (names) -> Pinocchio's configuration vector, base first if any."""
    out = pin.neutral(pmodel)
    for n, v in zip(names, q):
        out[pmodel.joints[pmodel.getJointId(n)].idx_q] = v
    return out


def hrp2like_urdf():
    return str(models_dir() / "hrp2like" / "hrp2like.urdf")


def test_hrp2like_urdf_loads_in_pinocchio():
    pm = pin.buildModelFromUrdf(hrp2like_urdf())
    assert pm.nq == 12 and pm.nv == 12 and pm.njoints == 13  # universe + 12 revolute joints
    assert all(pm.joints[j].nq == 1 and pm.joints[j].nv == 1 for j in range(1, pm.njoints))
    assert np.all(np.isfinite(pm.velocityLimit)) and np.all(pm.velocityLimit > 0)
    assert np.all(np.isfinite(pm.lowerPositionLimit)) and np.all(pm.lowerPositionLimit < pm.upperPositionLimit)
    ff = pin.buildModelFromUrdf(hrp2like_urdf(), pin.JointModelFreeFlyer())
    assert pin.computeTotalMass(ff) == pytest.approx(58.0, abs=0.5)


def test_hrp2like_half_sitting_hip_height():
    cfg, _ = load_robot_config("hrp2like")
    pm = pin.buildModelFromUrdf(hrp2like_urdf())
    pd = pm.createData()
    pin.framesForwardKinematics(pm, pd, pin_q(pm, cfg.joint_names(), cfg.half_sitting))
    for hip, sole in (("RLEG_HIP_R", "r_sole"), ("LLEG_HIP_R", "l_sole")):
        z_hip = pd.oMi[pm.getJointId(hip)].translation[2]
        z_sole = pd.oMf[pm.getFrameId(sole)].translation[2]
        # 0.3 cos 26 deg + 0.3 cos 24 deg + 0.105 (models/hrp2like/README.md).
        assert z_hip - z_sole == pytest.approx(0.6487, abs=1e-3)


@pytest.mark.parametrize("name", ROBOTS)
def test_com_matches_pinocchio_free_flyer(name):
    """LegKinematics.com against Pinocchio's centerOfMass of the whole URDF with a free flyer at
    the identity (so Pinocchio's world is the waist frame): this counts the root link's mass,
    which a fixed-base model attaches to the universe."""
    cfg, _ = load_robot_config(name)
    model = legmotion.RobotModel(cfg)
    ff = pin.buildModelFromUrdf(cfg.urdf_path, pin.JointModelFreeFlyer())
    fd = ff.createData()
    assert model.total_mass() == pytest.approx(pin.computeTotalMass(ff), rel=1e-12)
    configs = np.vstack([np.asarray(cfg.half_sitting)[None], random_configs(model, 50, seed=5)])
    worst = 0.0
    for q in configs:
        qf = pin_q(ff, cfg.joint_names(), q)
        for j, v in cfg.locked_joints.items():
            qf[ff.joints[ff.getJointId(j)].idx_q] = v
        c_waist = pin.centerOfMass(ff, fd, qf)
        worst = max(worst, np.abs(model.com_in_waist(q) - c_waist).max())
        for s in SIDES:
            k = model.compute(q, s)
            c_s = k.waist_in_support[:3, :3] @ c_waist + k.waist_in_support[:3, 3]
            worst = max(worst, np.abs(k.com - c_s).max())
    assert worst < 1e-9, worst


def test_hrp2like_half_sitting_com_above_ankles():
    """README: whole-body CoM 0.810 m above the soles, horizontally at the ankle projection."""
    cfg, _ = load_robot_config("hrp2like")
    model = legmotion.RobotModel(cfg)
    k = model.compute(cfg.half_sitting, legmotion.Side.Left)
    assert k.com[2] == pytest.approx(0.81, abs=1e-3)
    assert k.com[0] == pytest.approx(0.0, abs=1e-3)
    assert k.com[1] == pytest.approx(-0.095, abs=1e-3)  # midway between the soles, 0.19 m apart


# ---- the C++ fixture restates models/hrp2like/config.yaml

_FIXTURE_DUMP = r"""
#include <cstdio>
#include "fixtures/hrp2like.hpp"
int main() {
  using namespace legmotion;
  const RobotConfig c = testing::hrp2like_config();
  std::printf("name: '%s'\nurdf: '%s'\nroot_link: '%s'\n", c.name.c_str(), c.urdf_path.c_str(), c.root_link.c_str());
  const char* sides[2] = {"left", "right"};
  std::printf("legs:\n");
  for (int s = 0; s < 2; ++s) {
    std::printf("  %s:\n    sole_frame: '%s'\n    joints:\n", sides[s], c.sole_frames[s].c_str());
    for (const auto& j : c.leg_joints[s]) std::printf("      - '%s'\n", j.c_str());
  }
  std::printf("locked_joints:\n");
  for (const auto& kv : c.locked_joints) std::printf("  '%s': %.17g\n", kv.first.c_str(), kv.second);
  std::printf("sole_polygon:\n");
  for (const auto& p : c.sole_polygon) std::printf("  - [%.17g, %.17g]\n", p.x(), p.y());
  std::printf("half_sitting:\n");
  for (int k = 0; k < c.half_sitting.size(); ++k) std::printf("  - %.17g\n", c.half_sitting[k]);
  std::printf("collision_spheres:\n");
  for (const auto& s : c.collision_spheres)
    std::printf("  - {name: '%s', link: '%s', center: [%.17g, %.17g, %.17g], radius: %.17g}\n", s.name.c_str(),
                s.link.c_str(), s.center.x(), s.center.y(), s.center.z(), s.radius);
  std::printf("collision_pairs:\n");
  for (const auto& p : c.collision_pairs) std::printf("  - ['%s', '%s']\n", p.first.c_str(), p.second.c_str());
}
"""


@pytest.fixture(scope="module")
def fixture_config(tmp_path_factory):
    """The fixture's RobotConfig, compiled and printed as YAML (no regex re-implementation of its
    loops, so any restatement of the header is checked as the C++ tests see it)."""
    cxx = shutil.which(os.environ.get("CXX", "g++"))
    eigen = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "include" / "eigen3"
    if cxx is None or not eigen.is_dir():
        pytest.skip("needs a C++ compiler and the cmeel Eigen headers")
    d = tmp_path_factory.mktemp("fixture")
    (d / "dump.cpp").write_text(_FIXTURE_DUMP)
    exe = d / "dump"
    subprocess.run([cxx, "-std=c++17", "-O0", f"-I{ROOT / 'include'}", f"-I{ROOT / 'tests' / 'cpp'}", f"-I{eigen}",
                    f'-DLEGMOTION_SOURCE_DIR="{ROOT}"', str(d / "dump.cpp"), "-o", str(exe)],
                   check=True, capture_output=True, text=True)
    return yaml.safe_load(subprocess.run([str(exe)], check=True, capture_output=True, text=True).stdout)


def test_cpp_fixture_matches_hrp2like_yaml(fixture_config):
    cfg, info = load_robot_config("hrp2like")
    fx = fixture_config
    assert fx["name"] == info["name"]
    assert Path(fx["urdf"]).resolve() == (ROOT / "models" / "hrp2like" / "hrp2like.urdf").resolve()
    assert fx["root_link"] == info["root_link"]
    for side in ("left", "right"):
        assert fx["legs"][side]["joints"] == list(getattr(cfg, f"{side}_leg_joints"))
        assert fx["legs"][side]["sole_frame"] == info["sole_frames"][side]
    assert (fx["locked_joints"] or {}) == info["locked_joints"]
    np.testing.assert_allclose(fx["sole_polygon"], info["sole_polygon"], rtol=0, atol=1e-15)
    np.testing.assert_allclose(fx["half_sitting"], cfg.half_sitting, rtol=0, atol=1e-15)
    assert fx["collision_pairs"] == info["collision_pairs"]


def test_cpp_fixture_spheres_match_hrp2like_yaml(fixture_config):
    """Same spheres in the same order: sphere k is column k of LegKinematics.sphere_centers."""
    _, info = load_robot_config("hrp2like")
    fx = fixture_config["collision_spheres"]
    by_name = {s["name"]: s for s in fx}
    assert set(by_name) == {s["name"] for s in info["collision_spheres"]}
    for s in info["collision_spheres"]:
        f = by_name[s["name"]]
        assert f["link"] == s["link"], s["name"]
        np.testing.assert_allclose(f["center"], s["center"], rtol=0, atol=1e-15, err_msg=s["name"])
        assert f["radius"] == pytest.approx(s["radius"], abs=1e-15), s["name"]
    assert [s["name"] for s in fx] == [s["name"] for s in info["collision_spheres"]], "sphere order differs"
