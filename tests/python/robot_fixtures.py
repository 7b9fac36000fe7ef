"""A test biped with HRP-2-like dimensions and one locked torso joint, written as a URDF:
``make_test_robot(folder)`` returns ``(config, info)`` shaped like ``load_robot_config``'s result
(the model tests use it to check locked joints and the waist's mass)."""
from __future__ import annotations

import math
import os
from types import SimpleNamespace

import numpy as np

_LIMITS_DEG = {  # right leg; the left mirrors hip yaw, hip roll and ankle roll
    "HIP_Y": (-45, 30), "HIP_R": (-35, 20), "HIP_P": (-125, 42),
    "KNEE": (-2, 150), "ANKLE_P": (-75, 42), "ANKLE_R": (-20, 35),
}
_VELOCITY = {"HIP_Y": 3.87, "HIP_R": 5.8, "HIP_P": 5.8, "KNEE": 7.0, "ANKLE_P": 5.8, "ANKLE_R": 4.8}
_CHAIN = ("HIP_Y", "HIP_R", "HIP_P", "KNEE", "ANKLE_P", "ANKLE_R")
_AXES = {"HIP_Y": "0 0 1", "HIP_R": "1 0 0", "HIP_P": "0 1 0", "KNEE": "0 1 0",
         "ANKLE_P": "0 1 0", "ANKLE_R": "1 0 0"}
HALF_SITTING_DEG = (0.0, 0.0, -26.0, 50.0, -24.0, 0.0)


def _inertial(mass, com, r=0.05):
    i = 0.4 * mass * r * r
    return (f'<inertial><origin xyz="{com[0]} {com[1]} {com[2]}"/><mass value="{mass}"/>'
            f'<inertia ixx="{i}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/></inertial>')


def testbiped_urdf(torso_angle=0.1):
    links = ['<link name="WAIST_LINK">' + _inertial(38.0, (0.0, 0.0, 0.12), 0.15) + "</link>",
             '<link name="CHEST_LINK">' + _inertial(10.0, (0.0, 0.0, 0.25), 0.12) + "</link>"]
    joints = ['<joint name="CHEST_Y" type="revolute"><parent link="WAIST_LINK"/>'
              '<child link="CHEST_LINK"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>'
              '<limit lower="-1" upper="1" effort="100" velocity="3"/></joint>']
    masses = (0.5, 0.5, 2.0, 1.5, 0.3, 1.2)
    coms = ((0, 0, 0), (0, 0, 0), (0, 0, -0.15), (0, 0, -0.15), (0, 0, 0), (0.03, 0, -0.08))
    for prefix, sign in (("R", -1.0), ("L", 1.0)):
        offsets = ((0, sign * 0.06, 0), (0, sign * 0.035, 0), (0, 0, 0), (0, 0, -0.3),
                   (0, 0, -0.3), (0, 0, 0))
        parent = "WAIST_LINK"
        for k, j in enumerate(_CHAIN):
            lo, hi = _LIMITS_DEG[j]
            if prefix == "L" and j in ("HIP_Y", "HIP_R", "ANKLE_R"):
                lo, hi = -hi, -lo
            child = f"{prefix}LEG_LINK{k}"
            links.append(f'<link name="{child}">' + _inertial(masses[k], coms[k]) + "</link>")
            o = offsets[k]
            joints.append(
                f'<joint name="{prefix}LEG_{j}" type="revolute"><parent link="{parent}"/>'
                f'<child link="{child}"/><origin xyz="{o[0]} {o[1]} {o[2]}"/>'
                f'<axis xyz="{_AXES[j]}"/><limit lower="{math.radians(lo)}" '
                f'upper="{math.radians(hi)}" effort="100" velocity="{_VELOCITY[j]}"/></joint>')
            parent = child
        sole = f"{prefix.lower()}_sole"
        links.append(f'<link name="{sole}"/>')
        joints.append(f'<joint name="{prefix}LEG_SOLE" type="fixed"><parent link="{parent}"/>'
                      f'<child link="{sole}"/><origin xyz="0 0 -0.105"/></joint>')
    return ('<?xml version="1.0"?>\n<robot name="testbiped">\n' + "\n".join(links) + "\n"
            + "\n".join(joints) + "\n</robot>\n")


def make_test_robot(folder, torso_angle=0.1):
    """Writes the test biped into ``folder``; returns (config, info) like load_robot_config."""
    os.makedirs(folder, exist_ok=True)
    urdf = os.path.abspath(os.path.join(folder, "testbiped.urdf"))
    with open(urdf, "w") as f:
        f.write(testbiped_urdf())
    leg = {s: [f"{s[0].upper()}LEG_{j}" for j in _CHAIN] for s in ("left", "right")}
    spheres = []
    for s in ("right", "left"):
        p = s[0].upper()
        for k, z in enumerate((0.05, 0.15, 0.25)):
            spheres.append({"name": f"{s[0]}_shank_{k}", "link": f"{p}LEG_LINK3",
                            "center": [0.0, 0.0, -z], "radius": 0.055})
        spheres.append({"name": f"{s[0]}_heel", "link": f"{p}LEG_LINK5",
                        "center": [-0.04, 0.0, -0.045], "radius": 0.065})
        spheres.append({"name": f"{s[0]}_toe", "link": f"{p}LEG_LINK5",
                        "center": [0.09, 0.0, -0.045], "radius": 0.065})
    right = [s["name"] for s in spheres if s["name"].startswith("r_")]
    left = [s["name"] for s in spheres if s["name"].startswith("l_")]
    pairs = [[a, b] for a in right for b in left]
    polygon = [[0.14, -0.069], [0.14, 0.069], [-0.077, 0.069], [-0.077, -0.069]]
    hs = [math.radians(v) for v in HALF_SITTING_DEG] * 2
    info = {
        "name": "testbiped", "urdf": urdf, "root_link": "WAIST_LINK",
        "joint_names": leg["right"] + leg["left"], "locked_joints": {"CHEST_Y": torso_angle},
        "sole_frames": {"left": "l_sole", "right": "r_sole"}, "sole_polygon": polygon,
        "collision_spheres": spheres, "collision_pairs": pairs,
    }
    config = SimpleNamespace(
        name="testbiped", urdf_path=urdf, root_link="WAIST_LINK",
        left_leg_joints=leg["left"], right_leg_joints=leg["right"],
        locked_joints={"CHEST_Y": torso_angle}, left_sole_frame="l_sole", right_sole_frame="r_sole",
        sole_polygon=[np.array(v) for v in polygon],
        collision_spheres=[SimpleNamespace(name=s["name"], link=s["link"],
                                           center=np.array(s["center"]), radius=s["radius"])
                           for s in spheres],
        collision_pairs=[tuple(p) for p in pairs], half_sitting=np.array(hs))
    return config, info


