"""Robot configuration files: which URDF joints form the legs, the soles, the collision spheres.

A robot config is a YAML file (``models/<name>/config.yaml`` for the bundled robots)::

    name: hrp2like
    urdf: hrp2like.urdf                 # relative to this file, absolute, or cmeel://<share path>
    root_link: WAIST_LINK
    legs:
      right: {joints: [6 names in chain order], sole_frame: r_sole}
      left:  {joints: [...], sole_frame: l_sole}
    locked_joints: {JOINT: value_rad}   # non-leg joints held fixed (others at zero)
    sole_polygon: [[x, y], ...]         # counter-clockwise, sole frame [m]
    half_sitting_deg: {JOINT: deg}      # the 12 leg joints
    collision_spheres:
      - {name: r_shank_0, link: RLEG_LINK3, center: [0, 0, -0.05], radius: 0.055}
    collision_pairs: left_vs_right      # or a list of [sphere_a, sphere_b]

Errors name the offending field: ``RobotConfigError("collision_spheres[2].radius: must be positive")``.
"""
from __future__ import annotations

import math
import os
import sysconfig
from pathlib import Path

import numpy as np
import yaml

from legmotion import _core
from legmotion.yaml_io import load_yaml_file

__all__ = ["RobotConfigError", "load_robot_config", "bundled_robots", "models_dir"]

_KEYS = {"name", "urdf", "root_link", "legs", "locked_joints", "sole_polygon", "half_sitting_deg",
         "collision_spheres", "collision_pairs", "description"}


class RobotConfigError(ValueError):
    """A robot config is invalid; ``field`` names the offending entry."""

    def __init__(self, field: str, what: str, path: str | None = None):
        self.field = field
        prefix = f"{path}: " if path else ""
        super().__init__(f"{prefix}{field}: {what}")


def models_dir() -> Path:
    """Folder of the bundled robot models (installed with the package, or the source tree)."""
    here = Path(__file__).resolve().parent
    for cand in (here / "models", here.parent.parent / "models"):
        if cand.is_dir():
            return cand
    raise FileNotFoundError("bundled models not found next to the legmotion package")


def bundled_robots() -> list[str]:
    return sorted(p.parent.name for p in models_dir().glob("*/config.yaml"))


def _cmeel_share() -> Path:
    return Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share"


def _resolve_urdf(value: str, base: Path) -> str:
    if value.startswith("cmeel://"):
        return str(_cmeel_share() / value[len("cmeel://"):])
    p = Path(os.path.expanduser(value))
    if not p.is_absolute():
        p = base / p
    return str(p.resolve())


def _num(v, field):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(float(v)):
        raise RobotConfigError(field, f"must be a finite number, got {v!r}")
    return float(v)


def _vec(v, n, field):
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise RobotConfigError(field, f"must be a list of {n} numbers, got {v!r}")
    return [_num(x, f"{field}[{i}]") for i, x in enumerate(v)]


def _str(v, field):
    if not isinstance(v, str) or not v:
        raise RobotConfigError(field, f"must be a non-empty string, got {v!r}")
    return v


def load_robot_config(name_or_path: str | os.PathLike, base_dir: str | os.PathLike | None = None):
    """Loads a bundled robot by name, or a robot config file by path.

    Returns ``(config, info)``: the ``legmotion.RobotConfig`` and a dict with the fields of
    report.json's ``robot`` section (name, urdf, root_link, joint_names, locked_joints,
    sole_frames, sole_polygon, collision_spheres, collision_pairs).
    """
    s = str(name_or_path)
    path = None
    if os.sep not in s and not s.endswith((".yaml", ".yml")):
        cand = models_dir() / s / "config.yaml"
        if not cand.is_file():
            raise RobotConfigError("robot", f"unknown robot '{s}' (bundled: {', '.join(bundled_robots())})")
        path = cand
    else:
        path = Path(s)
        if not path.is_absolute() and base_dir is not None:
            path = Path(base_dir) / path
    if not path.is_file():
        raise RobotConfigError("robot", f"robot config file '{path}' not found")
    try:
        doc = load_yaml_file(path)  # the project's one YAML loader (legmotion.yaml_io)
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = f"line {mark.line + 1}" if mark is not None else "YAML"
        raise RobotConfigError(line, f"malformed YAML: {getattr(e, 'problem', e)}", str(path)) from None
    try:
        return _build(doc, path)
    except RobotConfigError as e:
        raise RobotConfigError(e.field, str(e).split(": ", 1)[1], str(path)) from None


def _build(doc, path: Path):
    if not isinstance(doc, dict):
        raise RobotConfigError("(root)", "must be a mapping")
    for k in doc:
        if k not in _KEYS:
            raise RobotConfigError(str(k), "unknown key")
    for k in ("name", "urdf", "root_link", "legs", "sole_polygon", "half_sitting_deg", "collision_spheres"):
        if k not in doc:
            raise RobotConfigError(k, "is missing")
    cfg = _core.RobotConfig()
    cfg.name = _str(doc["name"], "name")
    cfg.urdf_path = _resolve_urdf(_str(doc["urdf"], "urdf"), path.parent)
    if not os.path.isfile(cfg.urdf_path):
        raise RobotConfigError("urdf", f"file '{cfg.urdf_path}' not found")
    cfg.root_link = _str(doc["root_link"], "root_link")

    legs = doc["legs"]
    if not isinstance(legs, dict) or set(legs) != {"left", "right"}:
        raise RobotConfigError("legs", "must have exactly the keys 'left' and 'right'")
    joints, soles = {}, {}
    for side in ("left", "right"):
        leg = legs[side]
        f = f"legs.{side}"
        if not isinstance(leg, dict):
            raise RobotConfigError(f, "must be a mapping with 'joints' and 'sole_frame'")
        for k in leg:
            if k not in ("joints", "sole_frame"):
                raise RobotConfigError(f"{f}.{k}", "unknown key")
        js = leg.get("joints")
        if not isinstance(js, list) or len(js) != 6:
            raise RobotConfigError(f"{f}.joints", "must list the 6 leg joints in chain order")
        joints[side] = [_str(j, f"{f}.joints[{i}]") for i, j in enumerate(js)]
        soles[side] = _str(leg.get("sole_frame"), f"{f}.sole_frame")
    cfg.left_leg_joints, cfg.right_leg_joints = joints["left"], joints["right"]
    cfg.left_sole_frame, cfg.right_sole_frame = soles["left"], soles["right"]
    joint_names = joints["right"] + joints["left"]

    locked = doc.get("locked_joints") or {}
    if not isinstance(locked, dict):
        raise RobotConfigError("locked_joints", "must be a mapping joint: value [rad]")
    cfg.locked_joints = {str(k): _num(v, f"locked_joints.{k}") for k, v in locked.items()}

    poly = doc["sole_polygon"]
    if not isinstance(poly, list) or len(poly) < 3:
        raise RobotConfigError("sole_polygon", "must list at least 3 [x, y] vertices")
    cfg.sole_polygon = [np.array(_vec(p, 2, f"sole_polygon[{i}]")) for i, p in enumerate(poly)]

    hs = doc["half_sitting_deg"]
    if not isinstance(hs, dict):
        raise RobotConfigError("half_sitting_deg", "must be a mapping joint: degrees")
    for k in hs:
        if k not in joint_names:
            raise RobotConfigError(f"half_sitting_deg.{k}", "is not a leg joint")
    missing = [j for j in joint_names if j not in hs]
    if missing:
        raise RobotConfigError(f"half_sitting_deg.{missing[0]}", "is missing")
    cfg.half_sitting = np.array([math.radians(_num(hs[j], f"half_sitting_deg.{j}")) for j in joint_names])

    spheres = doc["collision_spheres"]
    if not isinstance(spheres, list) or not spheres:
        raise RobotConfigError("collision_spheres", "must be a non-empty list")
    out_spheres, info_spheres = [], []
    for i, s in enumerate(spheres):
        f = f"collision_spheres[{i}]"
        if not isinstance(s, dict):
            raise RobotConfigError(f, "must be a mapping name/link/center/radius")
        for k in s:
            if k not in ("name", "link", "center", "radius"):
                raise RobotConfigError(f"{f}.{k}", "unknown key")
        for k in ("name", "link", "center", "radius"):
            if k not in s:
                raise RobotConfigError(f"{f}.{k}", "is missing")
        sp = _core.CollisionSphere()
        sp.name = _str(s["name"], f"{f}.name")
        sp.link = _str(s["link"], f"{f}.link")
        sp.center = np.array(_vec(s["center"], 3, f"{f}.center"))
        sp.radius = _num(s["radius"], f"{f}.radius")
        if sp.radius <= 0:
            raise RobotConfigError(f"{f}.radius", f"must be positive, got {sp.radius}")
        out_spheres.append(sp)
        info_spheres.append({"name": sp.name, "link": sp.link, "center": list(map(float, sp.center)),
                             "radius": sp.radius})
    cfg.collision_spheres = out_spheres

    pairs = doc.get("collision_pairs", "left_vs_right")
    names = [s["name"] for s in info_spheres]
    if pairs == "left_vs_right":
        left_links, right_links = _leg_links(cfg.urdf_path, joints)
        lefts = [s["name"] for s in info_spheres if s["link"] in left_links]
        rights = [s["name"] for s in info_spheres if s["link"] in right_links]
        pair_list = [[a, b] for a in lefts for b in rights]
    elif isinstance(pairs, list):
        pair_list = []
        for i, p in enumerate(pairs):
            if not isinstance(p, (list, tuple)) or len(p) != 2:
                raise RobotConfigError(f"collision_pairs[{i}]", "must be a pair [sphere_a, sphere_b]")
            for j, n in enumerate(p):
                if n not in names:
                    raise RobotConfigError(f"collision_pairs[{i}][{j}]", f"unknown sphere '{n}'")
            pair_list.append([str(p[0]), str(p[1])])
    else:
        raise RobotConfigError("collision_pairs", "must be 'left_vs_right' or a list of pairs")
    if not pair_list:
        raise RobotConfigError("collision_pairs", "gives no pair")
    cfg.collision_pairs = [tuple(p) for p in pair_list]
    try:
        cfg.validate()
        model = _core.RobotModel(cfg)  # checks joints, frames and links against the URDF
    except ValueError as e:
        field, _, what = str(e).partition(": ")
        raise RobotConfigError(field, what) from None
    info = {
        "name": cfg.name,
        "urdf": cfg.urdf_path,
        "root_link": cfg.root_link,
        "joint_names": list(model.joint_names()),
        "locked_joints": dict(cfg.locked_joints),
        "sole_frames": {"left": cfg.left_sole_frame, "right": cfg.right_sole_frame},
        "sole_polygon": [list(map(float, p)) for p in cfg.sole_polygon],
        "collision_spheres": info_spheres,
        "collision_pairs": pair_list,
        "config_path": str(path.resolve()),
    }
    return cfg, info


def _leg_links(urdf_path: str, joints: dict) -> tuple[set, set]:
    """Links moved by each leg's joints (children of the chain), read from the URDF XML."""
    import xml.etree.ElementTree as ET

    try:
        root = ET.parse(urdf_path).getroot()
    except ET.ParseError as e:
        raise RobotConfigError("urdf", f"cannot parse '{urdf_path}': {e}") from None
    children: dict[str, list[str]] = {}
    joint_child: dict[str, str] = {}
    for j in root.findall("joint"):
        parent = j.find("parent").get("link")
        child = j.find("child").get("link")
        children.setdefault(parent, []).append(child)
        joint_child[j.get("name")] = child

    def subtree(link):
        out, stack = set(), [link]
        while stack:
            l = stack.pop()
            out.add(l)
            stack.extend(children.get(l, []))
        return out

    res = []
    for side in ("left", "right"):
        first = joints[side][0]
        if first not in joint_child:
            raise RobotConfigError(f"legs.{side}.joints[0]", f"joint '{first}' is not in the URDF")
        res.append(subtree(joint_child[first]))
    return res[0], res[1]
