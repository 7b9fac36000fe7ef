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
    e = expect_error(write(tmp_path, doc), "legs.right.joints[3]")  # the entry written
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


# ---------------------------------------------------------------------------------------------
# Issue 12: sole frames by offset, a polygon per foot, the ZMP point, limit overrides, joint roles

import json  # noqa: E402
import math  # noqa: E402
import re  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import xml.etree.ElementTree as ET  # noqa: E402

from legmotion.robot_config import (LEG_ROLES, mirror_polygon, polygon_intersection,  # noqa: E402
                                    write_robot_urdf)

HRP2_URDF = HRP2LIKE.parent / "hrp2like.urdf"
CHECK_RUN = (Path(__file__).resolve().parents[2] / ".." / "shared" / "tools" / "check_run.py").resolve()
# Romeo-like asymmetric left sole (outer edge 7.1 cm, inner 5.6 cm from the ankle).
LEFT_SOLE = [[0.14, 0.071], [-0.077, 0.071], [-0.077, -0.056], [0.14, -0.056]]


def stripped_urdf(tmp_path, edit_origin=None):
    """hrp2like's URDF without its sole links (edit_origin=None), or with the sole joints' origins
    replaced by edit_origin = (xyz, rpy) (the hand-edited version)."""
    root = ET.parse(HRP2_URDF).getroot()
    for j in list(root.findall("joint")):
        if j.get("name") in ("r_sole_joint", "l_sole_joint"):
            if edit_origin is None:
                root.remove(j)
            else:
                o = j.find("origin")
                o.set("xyz", " ".join(repr(v) for v in edit_origin[0]))
                o.set("rpy", " ".join(repr(v) for v in edit_origin[1]))
    if edit_origin is None:
        for l in list(root.findall("link")):
            if l.get("name") in ("r_sole", "l_sole"):
                root.remove(l)
    name = "stripped.urdf" if edit_origin is None else "edited.urdf"
    p = tmp_path / name
    p.write_text(ET.tostring(root, encoding="unicode"))
    return p


def offset_doc(tmp_path, xyz=(0.0, 0.0, -0.105), rpy=(0.0, 0.0, 0.0)):
    doc = hrp2like_doc()
    doc["urdf"] = str(stripped_urdf(tmp_path))
    for side, link in (("left", "LLEG_LINK5"), ("right", "RLEG_LINK5")):
        doc["legs"][side]["sole_offset"] = {"parent": link, "xyz": list(xyz), "rpy": list(rpy)}
    return doc


def random_qs(cfg, n=20, seed=1):
    rng = np.random.default_rng(seed)
    m = legmotion.RobotModel(cfg)
    lo, hi = m.lower_limits(), m.upper_limits()
    return [lo + (hi - lo) * rng.random(12) for _ in range(n)]


@pytest.mark.parametrize("xyz, rpy", [((0.0, 0.0, -0.105), (0.0, 0.0, 0.0)),
                                      ((0.031, -0.012, -0.1), (0.05, -0.1, 0.3))])
def test_sole_frames_from_offsets_equal_the_urdf_edited_version(tmp_path, xyz, rpy):
    """A sole frame added by parent link + (xyz, rpy) is the frame a fixed joint with that origin
    gives in the URDF: forward kinematics agree to 1e-12, in the C++ model and in the written URDF."""
    cfg, info = load_robot_config(write(tmp_path, offset_doc(tmp_path, xyz, rpy)))
    edited = hrp2like_doc()
    edited["urdf"] = str(stripped_urdf(tmp_path, (xyz, rpy)))
    cfg_e, _ = load_robot_config(write(tmp_path, edited, "edited.yaml"))
    m, me = legmotion.RobotModel(cfg), legmotion.RobotModel(cfg_e)
    written = pin.buildModelFromUrdf(write_robot_urdf(info, tmp_path / "robot.urdf"))
    wd = written.createData()
    for q in random_qs(cfg):
        qw = pin.neutral(written)
        for k, j in enumerate(info["joint_names"]):
            qw[written.joints[written.getJointId(j)].idx_q] = q[k]
        pin.framesForwardKinematics(written, wd, qw)
        for side in (legmotion.Side.Left, legmotion.Side.Right):
            a, b = m.sole_in_waist(q, side), me.sole_in_waist(q, side)
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)
            frame = info["sole_frames"]["left" if side == legmotion.Side.Left else "right"]
            np.testing.assert_allclose(a, wd.oMf[written.getFrameId(frame)].homogeneous, rtol=0, atol=1e-12)
    # The run's tools read the edited robot: info["urdf"] has the sole links.
    assert pin.buildModelFromUrdf(info["urdf"]).existFrame("r_sole")
    assert info["source_urdf"] != info["urdf"]


def test_sole_offset_errors_name_the_field(tmp_path):
    doc = offset_doc(tmp_path)
    doc["legs"]["left"]["sole_offset"]["parent"] = "LLEG_LINK9"
    expect_error(write(tmp_path, doc), "legs.left.sole_offset.parent")
    doc = hrp2like_doc()  # l_sole exists in the URDF: adding it again is refused
    doc["legs"]["left"]["sole_offset"] = {"parent": "LLEG_LINK5", "xyz": [0, 0, -0.105]}
    expect_error(write(tmp_path, doc), "legs.left.sole_frame")
    doc = offset_doc(tmp_path)
    doc["legs"]["right"]["sole_offset"]["rpy"] = [0, 0]
    expect_error(write(tmp_path, doc), "legs.right.sole_offset.rpy")
    doc = offset_doc(tmp_path)
    del doc["legs"]["right"]["sole_offset"]
    e = expect_error(write(tmp_path, doc), "legs.right.sole_frame")
    assert "sole_offset" in str(e)


def test_per_foot_polygons_mirror_and_intersection(tmp_path):
    doc = hrp2like_doc()
    doc["sole_polygon"] = {"left": LEFT_SOLE, "right": "mirror"}
    cfg, info = load_robot_config(write(tmp_path, doc))
    right = mirror_polygon(LEFT_SOLE)
    assert info["sole_polygons"] == {"left": LEFT_SOLE, "right": right}
    assert [list(v) for v in cfg.sole_polygon_of(legmotion.Side.Left)] == LEFT_SOLE
    assert [list(v) for v in cfg.sole_polygon_of(legmotion.Side.Right)] == right
    # the intersection: the narrower inner and outer edges of both
    inter = np.asarray(info["sole_polygon"])
    assert inter[:, 1].max() == pytest.approx(0.056) and inter[:, 1].min() == pytest.approx(-0.056)
    # default ZMP point: each foot's centroid, mirrored
    zl, zr = info["zmp_points"]["left"], info["zmp_points"]["right"]
    assert zl == pytest.approx([(0.14 - 0.077) / 2, (0.071 - 0.056) / 2])
    assert zr == pytest.approx([zl[0], -zl[1]])


@pytest.mark.parametrize("polygon, field", [
    ([[0.1, 0.05], [-0.1, 0.05], [0.0, 0.0], [-0.1, -0.05], [0.1, -0.05]], "sole_polygon[2]"),  # dent
    ([[0.1, 0.0], [-0.08, 0.06], [0.03, -0.09], [0.03, 0.09], [-0.08, -0.06]], "sole_polygon"),  # star
    ([[0.1, -0.05], [-0.1, -0.05], [-0.1, 0.05], [0.1, 0.05]], "sole_polygon"),  # clockwise
])
def test_non_convex_sole_polygon_is_refused(tmp_path, polygon, field):
    doc = hrp2like_doc()
    doc["sole_polygon"] = polygon
    expect_error(write(tmp_path, doc), field)
    doc["sole_polygon"] = {"left": LEFT_SOLE, "right": polygon}
    expect_error(write(tmp_path, doc), field.replace("sole_polygon", "sole_polygon.right"))


def swapped_sides(doc):
    doc["legs"]["left"], doc["legs"]["right"] = doc["legs"]["right"], doc["legs"]["left"]
    return doc


@pytest.mark.parametrize("edit, field", [
    (lambda d: d.update(collision_spheres=[]), "collision_spheres"),
    (lambda d: d.update(collision_spheres=[s for s in d["collision_spheres"] if s["name"][0] == "r"]),
     "collision_spheres"),
    (lambda d: d.update(collision_pairs=[]), "collision_pairs"),
    (lambda d: d.update(collision_pairs=[["l_shank_0", "r_shank_0"], ["l_shank_0", "l_foot_toe"]]),
     "collision_pairs[1]"),
    (swapped_sides, "legs"),
    (lambda d: d["legs"]["left"].update(sole_frame="r_sole"), "legs.left.joints"),
    (lambda d: d.update(locked_joints={"LLEG_KNEE": 0.5}), "locked_joints.LLEG_KNEE"),
    (lambda d: d.update(joint_limits={"NO_SUCH": {"velocity": 1.0}}), "joint_limits.NO_SUCH"),
    (lambda d: d.update(joint_limits={"LLEG_KNEE": {"velocity": 0.0}}), "joint_limits.LLEG_KNEE.velocity"),
    (lambda d: d.update(joint_limits={"LLEG_KNEE": {"lower": 1.0, "upper": 0.5}}), "joint_limits.LLEG_KNEE"),
    (lambda d: d.update(joint_limits={"LLEG_KNEE": {"speed": 1.0}}), "joint_limits.LLEG_KNEE.speed"),
    (lambda d: d.update(joint_limits={"LLEG_KNEE": {"velocity": 10 ** 400}}), "joint_limits.LLEG_KNEE.velocity"),
    (lambda d: d.update(zmp_point={"left": [0.5, 0.0], "right": "mirror"}), "zmp_point.left"),
    (lambda d: d.update(zmp_point="ankle"), "zmp_point"),
    (lambda d: d["legs"]["left"].update(joints={**{r: j for r, j in zip(LEG_ROLES, d["legs"]["left"]["joints"])},
                                                "toe": "X"}), "legs.left.joints.toe"),
])
def test_configs_that_cannot_work_are_refused(tmp_path, edit, field):
    """Issue 11 item 5: refused with the field path, before anything runs."""
    doc = hrp2like_doc()
    edit(doc)
    expect_error(write(tmp_path, doc), field)


def test_yaml_1_2_numbers_are_numbers(tmp_path):
    text = HRP2LIKE.read_text().replace("radius: 0.055}", "radius: 55e-3}")
    p = tmp_path / "config.yaml"
    p.write_text(text.replace("urdf: hrp2like.urdf", f"urdf: {HRP2_URDF}"))
    cfg, info = load_robot_config(p)
    assert info["collision_spheres"][0]["radius"] == 0.055


def test_spheres_know_their_leg():
    _, info = load_robot_config("hrp2like")
    for s in info["collision_spheres"]:
        assert s["leg"] == ("right" if s["name"].startswith("r_") else "left")
    assert info["joint_roles"]["LLEG_KNEE"] == {"leg": "left", "role": "knee"}


def test_leg_joints_by_role_in_any_key_order(tmp_path):
    doc = hrp2like_doc()
    for side in ("left", "right"):
        roles = dict(zip(LEG_ROLES, doc["legs"][side]["joints"]))
        doc["legs"][side]["joints"] = {r: roles[r] for r in reversed(LEG_ROLES)}
    cfg, info = load_robot_config(write(tmp_path, doc))
    ref, ref_info = load_robot_config("hrp2like")
    assert info["joint_names"] == ref_info["joint_names"]


def test_limit_overrides_reach_the_model_and_the_written_urdf(tmp_path):
    doc = hrp2like_doc()
    doc["joint_limits"] = {"RLEG_KNEE": {"velocity": 1.25, "upper": 2.0}, "LLEG_HIP_P": {"lower": -1.5}}
    cfg, info = load_robot_config(write(tmp_path, doc))
    m = legmotion.RobotModel(cfg)
    names = info["joint_names"]
    k = names.index("RLEG_KNEE")
    assert m.velocity_limits()[k] == 1.25 and m.upper_limits()[k] == 2.0
    assert m.lower_limits()[names.index("LLEG_HIP_P")] == -1.5
    assert info["joint_limits"]["RLEG_KNEE"] == {"lower": m.lower_limits()[k], "upper": 2.0, "velocity": 1.25}
    for urdf in (info["urdf"], write_robot_urdf(info, tmp_path / "run" / "robot.urdf")):
        full = pin.buildModelFromUrdf(urdf)
        jm = full.joints[full.getJointId("RLEG_KNEE")]
        assert full.velocityLimit[jm.idx_v] == 1.25 and full.upperPositionLimit[jm.idx_q] == 2.0
        assert full.lowerPositionLimit[full.joints[full.getJointId("LLEG_HIP_P")].idx_q] == -1.5
        for j in names:  # the other limits are the URDF's
            if j not in ("RLEG_KNEE", "LLEG_HIP_P"):
                jm = full.joints[full.getJointId(j)]
                assert full.velocityLimit[jm.idx_v] == m.velocity_limits()[names.index(j)]


# ---- walks (short: two steps, about 400 cycles each)

def walk(cfg, steps=((legmotion.Side.Right, 0.2, -0.095, 0.0), (legmotion.Side.Left, 0.2, 0.095, 0.0)),
         start=((0.0, 0.095), (0.0, -0.095))):
    gen = legmotion.PatternGenerator(cfg, legmotion.GeneratorSettings(), legmotion.Pose2(*start[0], 0.0),
                                     legmotion.Pose2(*start[1], 0.0))
    for side, x, y, yaw in steps:
        st = legmotion.Footstep()
        st.side = side
        st.pose = legmotion.Pose2(x, y, yaw)
        gen.add_footstep(st)
    outs = [snapshot(gen.output())]
    while not gen.finished():
        outs.append(snapshot(gen.step()))
    return gen, outs


def snapshot(o):
    """step() returns the generator's own output object: copy what the tests read."""
    from types import SimpleNamespace
    return SimpleNamespace(q=np.array(o.q), qdot=np.array(o.qdot), zmp_ref=np.array(o.zmp_ref),
                           zmp_plan=np.array(o.zmp_plan), cog=np.array(o.cog), support=o.support,
                           double_support=o.double_support, left_sole=np.array(o.left_sole),
                           right_sole=np.array(o.right_sole))


def test_the_same_robot_with_its_joints_in_another_order_walks_identically(tmp_path):
    """A URDF whose elements are listed in reverse (Pinocchio then numbers the left leg first and
    every joint differently) walks the same: q, poses and ZMP agree to 1e-9."""
    root = ET.parse(HRP2_URDF).getroot()
    kids = list(root)
    for k in kids:
        root.remove(k)
    for k in reversed(kids):
        root.append(k)
    # Pinocchio numbers the joints by name: with the right leg's joints renamed A_*, the right leg
    # comes first (joints 1-6 instead of 7-12).
    for j in root.findall("joint"):
        if j.get("name").startswith("RLEG_"):
            j.set("name", "A_" + j.get("name"))
    p = tmp_path / "reversed.urdf"
    p.write_text(ET.tostring(root, encoding="unicode"))
    doc = hrp2like_doc()
    doc["urdf"] = str(p)
    doc["legs"]["right"]["joints"] = {r: "A_" + j for r, j in reversed(list(zip(LEG_ROLES, doc["legs"]["right"]["joints"])))}
    doc["half_sitting_deg"] = {("A_" + k if k.startswith("RLEG_") else k): v for k, v in doc["half_sitting_deg"].items()}
    cfg_r, _ = load_robot_config(write(tmp_path, doc))
    cfg, _ = load_robot_config("hrp2like")
    assert list(pin.buildModelFromUrdf(str(p)).names) != list(pin.buildModelFromUrdf(str(HRP2_URDF)).names)
    _, a = walk(cfg)
    _, b = walk(cfg_r)
    assert len(a) == len(b)
    for x, y in zip(a, b):
        np.testing.assert_allclose(x.q, y.q, rtol=0, atol=1e-9)
        np.testing.assert_allclose(x.zmp_ref, y.zmp_ref, rtol=0, atol=1e-9)
        np.testing.assert_allclose(x.left_sole, y.left_sole, rtol=0, atol=1e-9)


def sole_xy_yaw(M):
    return M[0, 3], M[1, 3], math.atan2(M[1, 0], M[0, 0])


def test_zmp_reference_stands_on_each_foots_own_centre(tmp_path):
    """Single support: the planned ZMP is the support foot's polygon centroid (its own polygon),
    and the start stance's COM stands above the midpoint of the two centroids."""
    doc = hrp2like_doc()
    doc["sole_polygon"] = {"left": LEFT_SOLE, "right": "mirror"}
    cfg, info = load_robot_config(write(tmp_path, doc))
    gen, outs = walk(cfg)
    z = info["zmp_points"]
    assert z["left"][1] > 0 > z["right"][1]  # centroids off the sole origin, outward on each foot
    single = [o for o in outs if not o.double_support]
    assert single
    for o in single:
        sup = "left" if o.support == legmotion.Side.Left else "right"
        x, y, yaw = sole_xy_yaw(o.left_sole if sup == "left" else o.right_sole)
        zx, zy = z[sup]
        expect = [x + math.cos(yaw) * zx - math.sin(yaw) * zy, y + math.sin(yaw) * zx + math.cos(yaw) * zy]
        # (the plan's landing pose; the sole lands within 0.1 mm of it)
        np.testing.assert_allclose(o.zmp_plan, expect, rtol=0, atol=1e-4)
    first = outs[0]
    mid = np.mean([[first.left_sole[0, 3] + z["left"][0], first.left_sole[1, 3] + z["left"][1]],
                   [first.right_sole[0, 3] + z["right"][0], first.right_sole[1, 3] + z["right"][1]]], axis=0)
    np.testing.assert_allclose(first.cog[:2], mid, rtol=0, atol=1e-5)
    np.testing.assert_allclose(first.zmp_plan, mid, rtol=0, atol=1e-12)
    # zmp_point: sole_frame puts it back on the sole origin
    doc["zmp_point"] = "sole_frame"
    cfg0, _ = load_robot_config(write(tmp_path, doc, "sole_frame.yaml"))
    _, outs0 = walk(cfg0)
    o = next(o for o in outs0 if not o.double_support)
    sole = o.left_sole if o.support == legmotion.Side.Left else o.right_sole
    np.testing.assert_allclose(o.zmp_plan, sole[:2, 3], rtol=0, atol=1e-4)


def sat_gap(P, Q):
    best = -math.inf
    for poly in (P, Q):
        for i in range(len(poly)):
            e = poly[(i + 1) % len(poly)] - poly[i]
            n = np.array([e[1], -e[0]]) / np.linalg.norm(e)
            best = max(best, min(n @ q for q in Q) - max(n @ p for p in P),
                       min(n @ p for p in P) - max(n @ q for q in Q))
    return best


def world(poly, x, y, yaw):
    R = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
    return [np.array([x, y]) + R @ np.asarray(v) for v in poly]


def test_overlap_removal_uses_each_foots_own_polygon():
    """Section V-A with per-foot outlines: after the minimum translation the landing swing foot's
    own outline touches the support foot's own outline grown by the margin (gap = margin)."""
    left = legmotion.ConvexPolygon.from_points(np.array(LEFT_SOLE))
    right_pts = mirror_polygon(LEFT_SOLE)
    right = legmotion.ConvexPolygon.from_points(np.array(right_pts))
    margin = 0.01
    support = legmotion.Pose2(0.0, 0.095, 0.0)  # left foot stands
    for dy in (-0.02, -0.05, -0.08):
        landing = legmotion.Pose2(0.03, 0.095 + dy, 0.1)
        r = legmotion.resolve_overlap(support, landing, left, right, margin, legmotion.Side.Right)
        assert r.modified
        gap = sat_gap(world(LEFT_SOLE, 0.0, 0.095, 0.0), world(right_pts, r.landing.x, r.landing.y, 0.1))
        # (moved along an edge normal of the grown region: the gap is the margin, or a little
        # more at a corner of the grown outline)
        assert margin - 1e-6 <= gap <= margin + 2e-3
        # with the shared outline it would have stopped elsewhere
        r1 = legmotion.resolve_overlap(support, landing, left, left, margin, legmotion.Side.Right)
        assert abs(r1.landing.y - r.landing.y) > 1e-3


def test_limit_overrides_reach_the_dampers(tmp_path):
    """A knee velocity limit below what the walk asks for is held (the joint damper of Eq. 4-6
    acts on the override)."""
    cfg, info = load_robot_config("hrp2like")
    _, outs = walk(cfg)
    names = info["joint_names"]
    k = names.index("RLEG_KNEE")
    free = max(abs(o.qdot[k]) for o in outs)
    doc = hrp2like_doc()
    doc["joint_limits"] = {"RLEG_KNEE": {"velocity": float(round(0.6 * free, 4))}}
    cfg_o, _ = load_robot_config(write(tmp_path, doc))
    gen, outs_o = walk(cfg_o)
    assert not gen.failure()
    held = max(abs(o.qdot[k]) for o in outs_o)
    assert held <= 0.6 * free * (1 + 1e-6) + 1e-9
    assert held >= 0.5 * free  # the damper acted, the knee still moved


@pytest.mark.skipif(not CHECK_RUN.is_file(), reason="shared/tools/check_run.py not beside the repo")
def test_check_run_checks_the_overridden_limits(tmp_path):
    """A run of a robot with overrides and sole offsets, checked by ../shared/tools/check_run.py:
    the checker reads the written URDF, so its velocity ratio is against the overridden limit."""
    from legmotion.run import run_scenario
    from legmotion.scenario import load_scenario

    cfg, info = load_robot_config("hrp2like")
    _, outs = walk(cfg)
    k = info["joint_names"].index("RLEG_KNEE")
    free = max(abs(o.qdot[k]) for o in outs)
    doc = offset_doc(tmp_path)
    v = float(round(1.1 * free, 4))  # just above what the walk asks: the same walk
    doc["joint_limits"] = {"RLEG_KNEE": {"velocity": v}}
    doc["sole_polygon"] = {"left": LEFT_SOLE, "right": "mirror"}
    robot = write(tmp_path, doc)
    sc = tmp_path / "two_steps.yaml"
    sc.write_text(f"name: two steps\nrobot: {robot}\ntiming: {{single_support: 0.7, double_support: 0.1}}\n"
                  "initial_double_support: 1.0\nfinal_double_support: 0.8\n"
                  "start: {left: {x: 0.0, y: 0.095}, right: {x: 0.0, y: -0.095}}\n"
                  "footsteps:\n  - {side: right, x: 0.2, y: -0.095}\n  - {side: left, x: 0.2, y: 0.095}\n")
    out = tmp_path / "run"
    res = run_scenario(load_scenario(str(sc)), str(out), progress=False, figures=False)
    assert res.success, res.failure
    rep = json.loads((out / "report.json").read_text())
    assert rep["robot"]["sole_polygons"]["left"] == LEFT_SOLE
    full = pin.buildModelFromUrdf(rep["robot"]["urdf"])
    assert full.velocityLimit[full.joints[full.getJointId("RLEG_KNEE")].idx_v] == v
    p = subprocess.run([sys.executable, str(CHECK_RUN), str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr
    figs = json.loads(p.stdout.splitlines()[0])
    # The knee runs close to its overridden limit v: against v its ratio is about 1 / 1.1,
    # against the URDF's limit it would be below 0.5 on this walk.
    urdf_limit = pin.buildModelFromUrdf(info["urdf"]).velocityLimit[
        full.joints[full.getJointId("RLEG_KNEE")].idx_v]
    assert 1.1 * free / urdf_limit < 0.5
    assert 0.8 < figs["max_joint_velocity_ratio"] <= 1.02
    # The per-foot outlines reach the checker's support-polygon, ground and overlap checks: with
    # report.json's sole_polygons shrunk to 2 cm squares behind the heels (sole_polygon kept), the
    # ZMP leaves the support polygon.
    rep["robot"]["sole_polygons"] = {s: [[-0.10, 0.01], [-0.12, 0.01], [-0.12, -0.01], [-0.10, -0.01]]
                                     for s in ("left", "right")}
    (out / "report.json").write_text(json.dumps(rep))
    p = subprocess.run([sys.executable, str(CHECK_RUN), str(out)], capture_output=True, text=True)
    assert p.returncode == 1 and "ZMP leaves the support polygon" in p.stdout, p.stdout


@pytest.mark.skipif(not CHECK_RUN.is_file(), reason="shared/tools/check_run.py not beside the repo")
def test_the_g1_example_walks_and_passes_the_checker(tmp_path):
    """docs/robots.md's worked example: a URDF without sole links, a pitch-roll-yaw hip, velocity
    overrides. Soles level and at one height in half-sitting; a short walk passes check_run.py."""
    from legmotion.run import run_scenario
    from legmotion.scenario import load_scenario

    g1 = Path(__file__).resolve().parents[2] / "examples" / "robots" / "g1.yaml"
    cfg, info = load_robot_config(g1)
    m = legmotion.RobotModel(cfg)
    L, R = (m.sole_in_waist(cfg.half_sitting, s) for s in (legmotion.Side.Left, legmotion.Side.Right))
    assert abs(L[2, 3] - R[2, 3]) < 1e-9 and L[2, 2] > 1 - 1e-9 and R[2, 2] > 1 - 1e-9
    assert info["joint_roles"]["left_hip_pitch_joint"]["role"] == "hip_pitch"
    assert info["joint_names"][0] == "right_hip_yaw_joint"  # role order, not chain order
    assert all(v["velocity"] == 10.0 for v in info["joint_limits"].values())
    sc = tmp_path / "g1_walk.yaml"
    sc.write_text(f"name: g1 walk\nrobot: {g1}\ntiming: {{single_support: 0.7, double_support: 0.1, step_height: 0.05}}\n"
                  "footsteps:\n  - {side: right, x: 0.12, y: -0.1185}\n  - {side: left, x: 0.12, y: 0.1185}\n")
    out = tmp_path / "run"
    res = run_scenario(load_scenario(str(sc)), str(out), progress=False, figures=False)
    assert res.success, res.failure
    p = subprocess.run([sys.executable, str(CHECK_RUN), str(out), "--scenario", str(sc)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr


# ---- robot check on the bundled hrp2like (issues 12/15): facts from the robot facts spec

def test_beyond_sole_needs_a_reason(tmp_path):
    doc = hrp2like_doc()
    doc["collision_spheres"][3]["beyond_sole"] = "  "
    expect_error(write(tmp_path, doc), "collision_spheres[3].beyond_sole")


def test_check_reports_spec_fixed_foot_spheres_as_documented_warnings(tmp_path):
    """hrp2like's foot spheres are the ones shared/spec/hrp2like-model.md fixes; seen from above
    they reach 28 mm behind the heel and 15 mm ahead of the toe. The config says why
    (`beyond_sole`), so `robot check` warns with that reason; the same spheres without it fail."""
    from legmotion.robot_check import check_robot

    res = check_robot("hrp2like", str(tmp_path / "ok"), walks=False, draw=False)
    assert res.passed, res.failures
    documented = [w for w in res.warnings if "documented in the config" in w]
    assert len(documented) == 4 and any("r_foot_heel reaches 28.0 mm" in w for w in documented)
    assert all("hrp2like-model.md" in w for w in documented)
    # the whole-body COM of the half-sitting, with the waist link's 41.6 kg: 0.81 m (spec, README)
    assert res.facts["half_sitting"]["com_height"] == pytest.approx(0.81, abs=1e-3)
    doc = hrp2like_doc()
    for s in doc["collision_spheres"]:
        s.pop("beyond_sole", None)
    bad = check_robot(str(write(tmp_path, doc)), str(tmp_path / "bad"), walks=False, draw=False)
    assert not bad.passed
    assert sum("sticks out of the" in f for f in bad.failures) == 4


def test_figures_group_knees_and_spheres_by_role_not_by_name_or_position():
    """Issue 12 item 1: the figures find G1's knees (its hip is pitch-roll-yaw from the pelvis
    down) by role, and spheres renamed to names that say nothing keep their shank / foot groups
    (the joints that move their links, by role)."""
    from legmotion.figures import _knee_indices, _sphere_groups

    _, info = load_robot_config("g1")
    robot = {k: info[k] for k in ("urdf", "joint_names", "joint_roles", "collision_spheres", "collision_pairs")}
    knees = _knee_indices(robot["joint_names"], robot["joint_roles"])
    assert [robot["joint_names"][i] for i in knees] == ["right_knee_joint", "left_knee_joint"]
    groups = _sphere_groups({"robot": robot})
    rename = {s["name"]: f"s{k}" for k, s in enumerate(robot["collision_spheres"])}
    renamed = dict(robot, collision_spheres=[dict(s, name=rename[s["name"]]) for s in robot["collision_spheres"]],
                   collision_pairs=[[rename[a], rename[b]] for a, b in robot["collision_pairs"]])
    assert _sphere_groups({"robot": renamed}) == groups
    knee_pairs, foot_pairs = groups
    assert len(knee_pairs) == 4 and len(foot_pairs) == 16  # 2 x 2 knee spheres, 4 x 4 foot spheres
    assert _knee_indices(robot["joint_names"], None) == []  # no roles: nothing guessed from names
