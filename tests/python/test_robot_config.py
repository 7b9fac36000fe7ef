"""Robot config files: every error names its field; the bundled configs load and agree with their URDF."""
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yaml

import legmotion
from legmotion.robot_config import RobotConfigError, bundled_robots, load_robot_config, models_dir

HRP2LIKE = models_dir() / "hrp2like" / "config.yaml"


def hrp2like_doc():
    doc = yaml.safe_load(HRP2LIKE.read_text())
    doc["urdf"] = str((HRP2LIKE.parent / doc["urdf"]).resolve())
    return doc


def write(tmp_path, doc, name="config.yaml"):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    return p


def expect_error(path, field):
    with pytest.raises(RobotConfigError) as e:
        load_robot_config(path)
    assert e.value.field == field, str(e.value)
    assert f"{field}: " in str(e.value)
    assert str(path) in str(e.value)  # the file is named too
    return e.value


def test_unmodified_copy_loads(tmp_path):
    """The edits below are the only reason the copies fail."""
    cfg, info = load_robot_config(write(tmp_path, hrp2like_doc()))
    ref, ref_info = load_robot_config("hrp2like")
    assert info["joint_names"] == ref_info["joint_names"]
    assert info["collision_pairs"] == ref_info["collision_pairs"]
    np.testing.assert_array_equal(cfg.half_sitting, ref.half_sitting)


def test_leg_with_a_missing_joint(tmp_path):
    doc = hrp2like_doc()
    doc["legs"]["left"]["joints"].remove("LLEG_KNEE")
    expect_error(write(tmp_path, doc), "legs.left.joints")


def test_leg_joint_not_in_the_urdf(tmp_path):
    doc = hrp2like_doc()
    doc["legs"]["right"]["joints"][3] = "RLEG_KNEE_X"
    doc["half_sitting_deg"]["RLEG_KNEE_X"] = doc["half_sitting_deg"].pop("RLEG_KNEE")
    e = expect_error(write(tmp_path, doc), "legs.right.joints")
    assert "RLEG_KNEE_X" in str(e)


def test_half_sitting_missing_a_joint(tmp_path):
    doc = hrp2like_doc()
    del doc["half_sitting_deg"]["LLEG_ANKLE_P"]
    expect_error(write(tmp_path, doc), "half_sitting_deg.LLEG_ANKLE_P")


def test_half_sitting_outside_the_limits(tmp_path):
    doc = hrp2like_doc()
    doc["half_sitting_deg"]["RLEG_KNEE"] = 170.0  # knee range -2..150 deg
    expect_error(write(tmp_path, doc), "half_sitting_deg.RLEG_KNEE")


def test_unknown_sole_frame(tmp_path):
    doc = hrp2like_doc()
    doc["legs"]["left"]["sole_frame"] = "l_sole_typo"
    e = expect_error(write(tmp_path, doc), "legs.left.sole_frame")
    assert "l_sole_typo" in str(e)


def test_unknown_sphere_link(tmp_path):
    doc = hrp2like_doc()
    doc["collision_spheres"][3]["link"] = "RLEG_LINK9"
    e = expect_error(write(tmp_path, doc), "collision_spheres[3].link")
    assert "RLEG_LINK9" in str(e)


def test_negative_radius(tmp_path):
    doc = hrp2like_doc()
    doc["collision_spheres"][7]["radius"] = -0.05
    expect_error(write(tmp_path, doc), "collision_spheres[7].radius")


@pytest.mark.parametrize("where, field", [
    ((), "colour"),
    (("legs", "left"), "legs.left.colour"),
    (("collision_spheres", 2), "collision_spheres[2].colour"),
])
def test_unknown_key(tmp_path, where, field):
    doc = hrp2like_doc()
    d = doc
    for k in where:
        d = d[k]
    d["colour"] = "red"
    expect_error(write(tmp_path, doc), field)


def test_unknown_sphere_in_a_pair(tmp_path):
    doc = hrp2like_doc()
    doc["collision_pairs"] = [["l_shank_0", "r_shank_0"], ["l_shank_0", "r_knee"]]
    expect_error(write(tmp_path, doc), "collision_pairs[1][1]")


def test_malformed_yaml(tmp_path):
    lines = HRP2LIKE.read_text().splitlines()
    i = next(n for n, l in enumerate(lines) if l.startswith("sole_polygon:"))
    lines[i] = lines[i].rstrip("]")  # unclosed flow sequence
    p = tmp_path / "config.yaml"
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(RobotConfigError) as e:
        load_robot_config(p)
    assert e.value.field.startswith("line "), str(e.value)
    assert "malformed YAML" in str(e.value)


def test_unknown_robot_name():
    with pytest.raises(RobotConfigError) as e:
        load_robot_config("no_such_robot")
    assert e.value.field == "robot"
    assert "hrp2like" in str(e.value)  # lists the bundled robots


def test_both_bundled_robots_are_there():
    assert {"hrp2like", "talos"} <= set(bundled_robots())


@pytest.mark.parametrize("name", ["hrp2like", "talos"])
def test_bundled_config_report_fields_match_the_urdf(name):
    cfg, info = load_robot_config(name)
    assert info["name"] == name
    assert Path(info["urdf"]).is_file()
    full = pin.buildModelFromUrdf(info["urdf"])
    # The root link is the root of the URDF tree (frame 1, right after the universe).
    assert full.frames[1].name == info["root_link"]
    assert len(info["joint_names"]) == 12 and len(set(info["joint_names"])) == 12
    assert info["joint_names"] == list(cfg.right_leg_joints) + list(cfg.left_leg_joints)
    for j in info["joint_names"]:
        assert full.existJointName(j), j
        assert full.joints[full.getJointId(j)].nq == 1, j
    for j, v in info["locked_joints"].items():
        assert full.existJointName(j), j
        jm = full.joints[full.getJointId(j)]
        assert full.lowerPositionLimit[jm.idx_q] <= v <= full.upperPositionLimit[jm.idx_q], j
    # Every joint is either a leg joint or locked explicitly (or held at zero).
    assert not set(info["locked_joints"]) & set(info["joint_names"])
    for side in ("left", "right"):
        assert full.existFrame(info["sole_frames"][side])
    # Each leg's sole frame hangs below that leg's ankle-roll joint.
    for side, joints in (("left", cfg.left_leg_joints), ("right", cfg.right_leg_joints)):
        sole = full.frames[full.getFrameId(info["sole_frames"][side])]
        assert full.names[sole.parentJoint] == joints[-1]
    # Half-sitting inside the URDF limits.
    for j, v in zip(info["joint_names"], cfg.half_sitting):
        jm = full.joints[full.getJointId(j)]
        assert full.lowerPositionLimit[jm.idx_q] <= v <= full.upperPositionLimit[jm.idx_q], j
    # Spheres on links of the URDF, left_vs_right pairs: one left-leg and one right-leg sphere each.
    left_ids = {full.getJointId(j) for j in cfg.left_leg_joints}
    right_ids = {full.getJointId(j) for j in cfg.right_leg_joints}
    side_of = {}
    for s in info["collision_spheres"]:
        assert full.existBodyName(s["link"]), s["link"]
        assert s["radius"] > 0
        parent = full.frames[full.getFrameId(s["link"])].parentJoint
        side_of[s["name"]] = "left" if parent in left_ids else "right" if parent in right_ids else None
        assert side_of[s["name"]] is not None, s["name"]
    n_left = sum(v == "left" for v in side_of.values())
    n_right = sum(v == "right" for v in side_of.values())
    assert len(info["collision_pairs"]) == n_left * n_right == 25
    for a, b in info["collision_pairs"]:
        assert (side_of[a], side_of[b]) == ("left", "right")
    # The sole polygon is counter-clockwise around the sole frame origin (the ankle projection).
    P = np.asarray(info["sole_polygon"])
    area2 = np.sum(P[:, 0] * np.roll(P[:, 1], -1) - np.roll(P[:, 0], -1) * P[:, 1])
    assert area2 > 0
    # The loaded config builds a model with the URDF's limits.
    model = legmotion.RobotModel(cfg)
    for k, j in enumerate(info["joint_names"]):
        jm = full.joints[full.getJointId(j)]
        assert model.lower_limits()[k] == full.lowerPositionLimit[jm.idx_q]
        assert model.upper_limits()[k] == full.upperPositionLimit[jm.idx_q]
        assert model.velocity_limits()[k] == full.velocityLimit[jm.idx_v]
