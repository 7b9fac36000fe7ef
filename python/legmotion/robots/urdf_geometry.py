"""The link tree of a URDF and the meshes of its links, read with trimesh.

A link's geometry is gathered with the links rigidly attached to it (fixed joints), expressed in
the link's frame. :func:`link_mesh` takes the link's ``<collision>`` geometry, unless it is much
smaller than the ``<visual>`` geometry (convex hull volume below ``COLLISION_MIN_FRACTION`` of
the visual's): Unitree G1's feet, for example, collide through four 5 mm contact spheres, which
are no outline of the foot. Boxes, cylinders and spheres become meshes too.
"""
from __future__ import annotations

import math
import os
import sysconfig
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np

try:
    from legmotion.extras import require
except ImportError:  # before the extras module: a plain import
    import importlib

    def require(extra, module, what=""):
        return importlib.import_module(module)

__all__ = ["UrdfTree", "UrdfJoint", "LinkMesh", "load_urdf_tree", "link_mesh", "resolve_mesh_file",
           "COLLISION_MIN_FRACTION", "rpy_matrix", "transform", "RobotFitError"]

#: Collision geometry whose convex hull is smaller than this fraction of the visual geometry's
#: is taken for contact points, not an outline, and the visual meshes are used instead.
COLLISION_MIN_FRACTION = 0.3


class RobotFitError(ValueError):
    """A URDF the fit cannot use; the message names what is missing or ambiguous."""


def _trimesh():
    return require("robots", "trimesh", "fitting a robot config to its meshes")


def rpy_matrix(rpy) -> np.ndarray:
    """URDF roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def transform(xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3] = rpy_matrix(rpy)
    T[:3, 3] = [float(v) for v in xyz]
    return T


def _origin(el) -> np.ndarray:
    o = el.find("origin") if el is not None else None
    if o is None:
        return np.eye(4)
    return transform([float(v) for v in o.get("xyz", "0 0 0").split()],
                     [float(v) for v in o.get("rpy", "0 0 0").split()])


@dataclass
class UrdfJoint:
    name: str
    type: str
    parent: str
    child: str
    origin: np.ndarray  # child joint frame in the parent link [4x4]
    axis: np.ndarray  # in the joint frame
    lower: Optional[float] = None
    upper: Optional[float] = None
    velocity: Optional[float] = None


@dataclass
class UrdfTree:
    path: str
    name: str
    root_link: str
    links: Dict[str, ET.Element]
    joints: Dict[str, UrdfJoint]
    parent_joint: Dict[str, str] = field(default_factory=dict)  # child link -> joint
    child_joints: Dict[str, List[str]] = field(default_factory=dict)  # link -> joints

    def rigid_group(self, link: str) -> List[Tuple[str, np.ndarray]]:
        """``link`` and the links attached to it by fixed joints, each with its pose in ``link``."""
        out, stack = [], [(link, np.eye(4))]
        while stack:
            name, T = stack.pop()
            out.append((name, T))
            for jn in self.child_joints.get(name, []):
                j = self.joints[jn]
                if j.type == "fixed":
                    stack.append((j.child, T @ j.origin))
        return out


def load_urdf_tree(path: str) -> UrdfTree:
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as e:
        raise RobotFitError(f"cannot read the URDF '{path}': {e}") from None
    links = {l.get("name"): l for l in root.findall("link")}
    joints: Dict[str, UrdfJoint] = {}
    for j in root.findall("joint"):
        p, c = j.find("parent"), j.find("child")
        if p is None or c is None:
            continue
        ax = j.find("axis")
        axis = np.array([float(v) for v in ax.get("xyz").split()]) if ax is not None else np.array([1.0, 0, 0])
        lim = j.find("limit")

        def lim_of(k):
            return float(lim.get(k)) if lim is not None and lim.get(k) is not None else None

        joints[j.get("name")] = UrdfJoint(j.get("name"), j.get("type"), p.get("link"), c.get("link"),
                                          _origin(j), axis / max(np.linalg.norm(axis), 1e-12),
                                          lim_of("lower"), lim_of("upper"), lim_of("velocity"))
    parent_joint = {j.child: n for n, j in joints.items()}
    child_joints: Dict[str, List[str]] = {}
    for n, j in joints.items():
        child_joints.setdefault(j.parent, []).append(n)
    roots = [l for l in links if l not in parent_joint]
    if len(roots) != 1:
        raise RobotFitError(f"the URDF has {len(roots)} root links ({', '.join(roots[:4])}): expected one")
    return UrdfTree(str(Path(path).resolve()), root.get("name", "robot"), roots[0], links, joints,
                    parent_joint, child_joints)


def _cmeel_share() -> Path:
    return Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share"


def resolve_mesh_file(uri: str, urdf_dir: str) -> Optional[str]:
    """An existing file for a URDF mesh filename (``package://``, ``file://``, relative), or None."""
    try:  # one resolver for the whole project when robot_config has it
        from legmotion.robot_config import resolve_mesh_uri  # type: ignore[attr-defined]

        p = resolve_mesh_uri(uri, urdf_dir)
        return p if os.path.isfile(p) else None
    except ImportError:
        pass
    base = Path(urdf_dir)
    if uri.startswith("package://"):
        rest = uri[len("package://"):]
        roots = [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
        roots += [_cmeel_share(), _cmeel_share() / "example-robot-data" / "robots"] + list(base.parents)[:4]
        for r in roots:
            if (r / rest).is_file():
                return str((r / rest).resolve())
        return None
    if uri.startswith("file://"):
        uri = uri[len("file://"):]
    p = Path(uri) if os.path.isabs(uri) else base / uri
    return str(p.resolve()) if p.is_file() else None


@dataclass
class LinkMesh:
    """The geometry of a link (and its rigidly attached links) in the link's frame."""

    link: str
    mesh: object  # trimesh.Trimesh
    source: str  # "collision" or "visual"
    files: List[str]


def _element_meshes(tree: UrdfTree, link: str, kind: str) -> Tuple[list, List[str]]:
    tm = _trimesh()
    meshes, files = [], []
    urdf_dir = str(Path(tree.path).parent)
    for name, T_group in tree.rigid_group(link):
        for el in tree.links[name].findall(kind):
            g = el.find("geometry")
            if g is None or len(g) == 0:
                continue
            shape = g[0]
            T = T_group @ _origin(el)
            if shape.tag == "mesh":
                f = resolve_mesh_file(shape.get("filename", ""), urdf_dir)
                if f is None:
                    raise RobotFitError(f"link {name}: mesh '{shape.get('filename')}' not found")
                m = tm.load(f, force="mesh")
                s = [float(v) for v in shape.get("scale", "1 1 1").split()]
                S = np.diag(s + [1.0]) if len(s) == 3 else np.diag([s[0]] * 3 + [1.0])
                m.apply_transform(T @ S)
                files.append(f)
            elif shape.tag == "box":
                m = tm.creation.box(extents=[float(v) for v in shape.get("size").split()], transform=T)
            elif shape.tag == "cylinder":
                m = tm.creation.cylinder(radius=float(shape.get("radius")),
                                         height=float(shape.get("length")), transform=T)
            elif shape.tag == "sphere":
                m = tm.creation.icosphere(subdivisions=2, radius=float(shape.get("radius")))
                m.apply_transform(T)
            else:
                continue
            meshes.append(m)
    return meshes, files


def _hull_volume(meshes) -> float:
    if not meshes:
        return 0.0
    tm = _trimesh()
    pts = np.vstack([m.vertices for m in meshes])
    try:
        return float(tm.points.PointCloud(pts).convex_hull.volume)
    except Exception:  # noqa: BLE001 - degenerate (flat) geometry
        return 0.0


def link_mesh(tree: UrdfTree, link: str) -> LinkMesh:
    """The link's collision meshes, or its visual meshes when the collision geometry is only
    contact points (see :data:`COLLISION_MIN_FRACTION`); raises RobotFitError when it has none."""
    tm = _trimesh()
    col, col_files = _element_meshes(tree, link, "collision")
    vis, vis_files = _element_meshes(tree, link, "visual")
    vc, vv = _hull_volume(col), _hull_volume(vis)
    if col and vc >= COLLISION_MIN_FRACTION * vv:
        meshes, files, source = col, col_files, "collision"
    elif vis:
        meshes, files, source = vis, vis_files, "visual"
    else:
        raise RobotFitError(f"link {link}: no collision or visual geometry to fit spheres and soles to")
    mesh = tm.util.concatenate(meshes) if len(meshes) > 1 else meshes[0]
    return LinkMesh(link, mesh, source, files)
