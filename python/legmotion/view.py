"""A 3-D replay of a run in the browser: ``RUN_DIR/view.html``, one self-contained file.

``legmotion view RUN_DIR`` (and ``--view`` on ``legmotion run`` and ``legmotion simulate``)
writes a page that opens from disk with no server and no network and plays on open:

- the robot in 3-D with its URDF visual geometry (meshes decimated to at most
  ``ViewSettings.max_faces`` triangles each; boxes, cylinders and spheres as primitives), posed at
  every frame by Pinocchio from the run's waist pose and joint angles (non-leg joints held at
  ``locked_joints``);
- the collision spheres (toggleable), coloured by each sphere's smallest surface distance to the
  spheres it is paired with, against d_s (red at or below d_s, through yellow to green at d_s +
  5 cm), recomputed here from the URDF and the joint angles;
- the footprints, given (outline) and realized (filled, by side), modified ones marked (orange
  outline and a line from the given to the realized centre); the start stance in grey;
- the swing-sole reference path of every step, the COG and ZMP traces on the ground
  (``cog_*``, ``zmp_ref_*``, multi-body ``zmp_*``) with moving markers;
- for a simulated run, the simulated robot as a translucent ghost and its measured ZMP;
- play/pause, speed and a time slider, and beside the scene the time series (leg distance
  against d_s, ZMP x and y against the support polygon's extent, QP status) with a cursor that
  follows the slider.

The scene is meshcat's (its ``main.min.js`` and its msgpack scene commands, the format of
meshcat's static export, packed here without a server); the robot moves by a meshcat
Animation, one key per frame (``ViewSettings.frame_rate``, 50 Hz by default, on the run's own
row times). The page's script (``view_assets/view.js``) owns the clock: it seeks meshcat's
animation, colours the spheres and moves the plot cursor from one time.

Simulation results, the ghost (:class:`GhostTrajectory`):

- a closed-loop run folder (``legmotion simulate --closed-loop``) has ground-truth columns in
  trajectory.csv; read are ``gt_waist_{x,y,z,qx,qy,qz,qw}`` (world pose of the root link,
  required for a ghost), ``gt_q_<joint>`` for every joint name (optional: the commanded ``q_*``
  otherwise) and ``gt_zmp_x``, ``gt_zmp_y`` (optional: the measured ZMP);
- an open-loop replay (``legmotion simulate RUN_DIR --view``) passes its
  :class:`legmotion.simulate.SimulationResult` (waist pose per physics step, ``q`` when it
  records it, else the commanded joint angles, which the stiff servos track closely, and the
  control-period averaged contact ZMP).

Page API for tests and scripts: ``window.legmotionView`` (see view.js).
"""
from __future__ import annotations

import base64
import json
import math
import os
import warnings
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from legmotion.hull import convex_hull_2d

__all__ = ["VIEW_FILE", "ViewSettings", "GhostTrajectory", "ViewResult", "write_view",
           "build_view_html", "ghost_from_columns", "ghost_from_simulation"]

VIEW_FILE = "view.html"
_ASSETS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "view_assets")
_POSE = ("x", "y", "z", "qx", "qy", "qz", "qw")
_SIDES = ("left", "right")
_SOLE_PREFIX = {"left": "lsole", "right": "rsole"}
_SIDE_COLOR = {"left": 0x3a78ff, "right": 0xff5a46}
_MODIFIED_COLOR = 0xffa000
_LOOP_ONCE = 2200  # THREE.LoopOnce


@dataclass
class ViewSettings:
    frame_rate: float = 50.0  # [Hz] animation keys (rows of trajectory.csv, subsampled)
    max_faces: int = 2500  # triangles per mesh after decimation
    robot_opacity: float = 1.0
    ghost_opacity: float = 0.35
    sphere_opacity: float = 0.45
    distance_span: float = 0.05  # [m] above d_s where the sphere colour reaches green

    def validate(self) -> None:
        if not (math.isfinite(self.frame_rate) and self.frame_rate > 0):
            raise ValueError(f"frame_rate: must be positive, got {self.frame_rate}")
        if self.max_faces < 4:
            raise ValueError(f"max_faces: must be at least 4, got {self.max_faces}")
        for name in ("robot_opacity", "ghost_opacity", "sphere_opacity"):
            v = getattr(self, name)
            if not 0.0 < v <= 1.0:
                raise ValueError(f"{name}: must be in (0, 1], got {v}")
        if not self.distance_span > 0:
            raise ValueError(f"distance_span: must be positive, got {self.distance_span}")


@dataclass
class GhostTrajectory:
    """The simulated robot: world pose of the root link and joint angles over time, and the
    measured ZMP."""

    t: np.ndarray  # (K,) [s]
    waist: np.ndarray  # (K, 7) x y z qx qy qz qw
    q: Optional[np.ndarray] = None  # (K, joints) [rad]; None: the run's commanded q
    zmp: Optional[np.ndarray] = None  # (K, 2) [m], NaN without contact
    label: str = "simulated"


@dataclass
class ViewResult:
    path: str
    bytes: int
    frames: int
    frame_rate: float
    meshes: int
    primitives: int
    ghost: bool


# ---------------------------------------------------------------------------------------------
# Run folder


@dataclass
class _Run:
    path: str
    report: Dict[str, Any]
    footprints: List[Dict[str, Any]]
    columns: Dict[str, np.ndarray] = field(default_factory=dict)


def _read_run(run_dir: str):
    """report, footprints and trajectory columns (legmotion.run_folder.read_run once landed)."""
    try:
        from legmotion.run_folder import read_run  # type: ignore
    except ImportError:
        read_run = None
    if read_run is not None:
        return read_run(run_dir)
    import csv

    with open(os.path.join(run_dir, "report.json")) as f:
        report = json.load(f)
    with open(os.path.join(run_dir, "footprints.json")) as f:
        footprints = json.load(f)
    with open(os.path.join(run_dir, "trajectory.csv"), newline="") as f:
        reader = csv.reader(f)
        head = next(reader)
        raw = list(zip(*reader))
    cols: Dict[str, np.ndarray] = {}
    for name, vals in zip(head, raw):
        try:
            cols[name] = np.array(vals, dtype=float)
        except ValueError:
            cols[name] = np.array(vals, dtype=object)
    return _Run(os.path.abspath(run_dir), report, footprints, cols)


def _pose_columns(cols: Dict[str, np.ndarray], prefix: str) -> Optional[np.ndarray]:
    names = [f"{prefix}_{s}" for s in _POSE]
    if not all(n in cols for n in names):
        return None
    return np.stack([np.asarray(cols[n], dtype=float) for n in names], axis=1)


def ghost_from_columns(cols: Dict[str, np.ndarray], joint_names: Sequence[str]
                       ) -> Optional[GhostTrajectory]:
    """The ghost of a closed-loop run folder (``gt_*`` columns, see the module doc), or None."""
    waist = _pose_columns(cols, "gt_waist")
    if waist is None:
        return None
    qn = [f"gt_q_{j}" for j in joint_names]
    q = np.stack([np.asarray(cols[n], dtype=float) for n in qn], axis=1) \
        if all(n in cols for n in qn) else None
    zmp = np.stack([np.asarray(cols["gt_zmp_x"], float), np.asarray(cols["gt_zmp_y"], float)],
                   axis=1) if "gt_zmp_x" in cols and "gt_zmp_y" in cols else None
    return GhostTrajectory(t=np.asarray(cols["t"], dtype=float), waist=waist, q=q, zmp=zmp,
                           label="simulated (closed loop)")


def ghost_from_simulation(result) -> GhostTrajectory:
    """The ghost of an open-loop replay (:class:`legmotion.simulate.SimulationResult`)."""
    q = getattr(result, "q", None)
    zmp = None
    if getattr(result, "control_time", None) is not None and len(result.control_time):
        zt, zv = np.asarray(result.control_time, float), np.asarray(result.control_zmp, float)
        zmp = np.stack([np.interp(result.time, zt, zv[:, i]) for i in range(2)], axis=1)
        zmp[result.time > zt[-1] + 1e-9] = np.nan
    return GhostTrajectory(t=np.asarray(result.time, float), waist=np.asarray(result.waist, float),
                           q=None if q is None else np.asarray(q, float), zmp=zmp,
                           label="simulated (open loop, MuJoCo)")


# ---------------------------------------------------------------------------------------------
# Robot model and poses


def _package_dirs(urdf: str) -> List[str]:
    out, d = [], os.path.dirname(os.path.abspath(urdf))
    for _ in range(6):
        out.append(d)
        parent = os.path.dirname(d)
        if parent == d:
            break
        d = parent
    return out


class _VisualRobot:
    """A free-flyer Pinocchio model of the run's URDF with its visual geometry, non-leg joints
    locked (merged into their parents), and the frames and spheres the view needs."""

    def __init__(self, robot: Dict[str, Any]):
        import pinocchio as pin

        self.pin = pin
        urdf = robot["urdf"]
        try:  # package:// and relative mesh paths made absolute (robot configs, issue 12)
            from legmotion.robot_config import urdf_with_resolved_meshes
        except ImportError:
            urdf_with_resolved_meshes = None
        full = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer())
        geom_urdf = urdf_with_resolved_meshes(urdf) if urdf_with_resolved_meshes else urdf
        geom = pin.buildGeomFromUrdf(full, geom_urdf, pin.GeometryType.VISUAL,
                                     package_dirs=_package_dirs(urdf))
        names = list(robot["joint_names"])
        missing = [j for j in names if not full.existJointName(j)]
        if missing:
            raise ValueError(f"joint_names: not in {urdf}: {', '.join(missing)}")
        q_ref = pin.neutral(full)
        for jn, val in (robot.get("locked_joints") or {}).items():
            if full.existJointName(jn):
                q_ref[full.joints[full.getJointId(jn)].idx_q] = float(val)
        lock = [full.getJointId(j) for j in full.names[2:] if j not in names]
        if lock:
            self.model, self.geom = pin.buildReducedModel(full, geom, lock, q_ref)
        else:
            self.model, self.geom = full, geom
        self.data = self.model.createData()
        self.q_index = np.array([self.model.joints[self.model.getJointId(j)].idx_q for j in names])
        self.joint_names = names

    def frame(self, name: str) -> Tuple[int, np.ndarray]:
        """(parent joint, placement in it as 4x4) of a frame (link) of the model."""
        if not self.model.existFrame(name):
            raise ValueError(f"no frame {name!r} in {self.model.name}")
        f = self.model.frames[self.model.getFrameId(name)]
        return int(f.parentJoint), np.asarray(f.placement.homogeneous)

    def configurations(self, waist: np.ndarray, q: np.ndarray) -> np.ndarray:
        qs = np.tile(self.pin.neutral(self.model), (waist.shape[0], 1))
        qs[:, 0:3] = waist[:, 0:3]
        quat = waist[:, 3:7] / np.linalg.norm(waist[:, 3:7], axis=1, keepdims=True)
        qs[:, 3:7] = quat
        qs[:, self.q_index] = q
        return qs

    def joint_poses(self, qs: np.ndarray) -> np.ndarray:
        """World poses (N, njoints, 4, 4) of every joint (index 0, the universe, is identity)."""
        pin = self.pin
        out = np.empty((qs.shape[0], self.model.njoints, 4, 4))
        for k in range(qs.shape[0]):
            pin.forwardKinematics(self.model, self.data, qs[k])
            for j in range(self.model.njoints):
                out[k, j] = self.data.oMi[j].homogeneous
        return out


def _quat_xyzw(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (x, y, z, w) of rotations (N, 3, 3), continuous in sign."""
    from legmotion.multibody_zmp import quaternions_from_rotations

    return quaternions_from_rotations(R, continuous=True)


def _rotation(quat_xyzw: np.ndarray) -> np.ndarray:
    x, y, z, w = quat_xyzw
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


# ---------------------------------------------------------------------------------------------
# Scene (meshcat commands)


class _Scene:
    """meshcat scene commands, lowered and msgpack-packed as meshcat's static export does."""

    def __init__(self):
        import meshcat.geometry as g
        from meshcat.animation import Animation
        from meshcat.commands import SetObject, SetTransform
        from meshcat.path import Path

        self.g, self._SetObject, self._SetTransform, self._Path = g, SetObject, SetTransform, Path
        self.commands: List[dict] = []
        self.animation = Animation()
        self.meshes = 0
        self.primitives = 0

    def path(self, p: str):
        return self._Path(tuple(s for s in p.split("/") if s))

    def set_object(self, p: str, obj) -> None:
        self.commands.append(self._SetObject(obj, path=self.path(p)).lower())

    def set_transform(self, p: str, T: np.ndarray) -> None:
        self.commands.append(self._SetTransform(np.asarray(T, dtype=float), self.path(p)).lower())

    def line(self, p: str, points: np.ndarray, color: int, segments: bool = False) -> None:
        g = self.g
        pts = np.asarray(points, dtype=np.float32)
        pts = pts[np.all(np.isfinite(pts), axis=1)]
        if len(pts) < 2:
            return
        geom = g.PointsGeometry(pts.T)
        mat = g.LineBasicMaterial(color=color)
        self.set_object(p, (g.LineSegments if segments else g.Line)(geom, mat))

    def polygon(self, p: str, corners: np.ndarray, z: float, color: int, opacity: float) -> None:
        g = self.g
        c = np.asarray(corners, dtype=float)
        v = np.column_stack([c, np.full(len(c), z)])
        faces = np.array([[0, i, i + 1] for i in range(1, len(c) - 1)], dtype=np.uint32)
        self.set_object(p, g.Mesh(g.TriangularMeshGeometry(v, faces),
                                  g.MeshBasicMaterial(color=color, opacity=opacity,
                                                      transparent=opacity < 1)))

    def animate(self, p: str, frames: np.ndarray, positions: np.ndarray,
                quaternions: Optional[np.ndarray] = None) -> None:
        """Keys at animation frames ``frames`` (times x fps) of a node's position/quaternion."""
        from meshcat.animation import AnimationClip, AnimationTrack

        fr = [float(f) for f in frames]
        tracks = {"position": AnimationTrack("position", "vector3", fr,
                                             [list(map(float, x)) for x in positions])}
        if quaternions is not None:
            tracks["quaternion"] = AnimationTrack("quaternion", "quaternion", fr,
                                                  [list(map(float, x)) for x in quaternions])
        self.animation.clips[self.path(p)] = AnimationClip(
            tracks=tracks, fps=self.animation.default_framerate)

    def packed(self) -> List[str]:
        import umsgpack
        from meshcat.commands import SetAnimation

        cmds = list(self.commands)
        if self.animation.clips:
            anim = SetAnimation(self.animation, play=False).lower()
            anim["options"]["loopMode"] = _LOOP_ONCE
            anim["options"]["clampWhenFinished"] = True
            cmds.append(anim)
        return [base64.b64encode(umsgpack.packb(c)).decode("ascii") for c in cmds]


def _color_int(rgba: Sequence[float]) -> int:
    r, gg, b = (max(0, min(255, int(round(255 * float(c))))) for c in rgba[:3])
    return (r << 16) | (gg << 8) | b


def _mesh_arrays(obj, max_faces: int) -> Optional[Tuple[np.ndarray, np.ndarray]]:
    """Vertices (scaled) and faces of a mesh geometry object, decimated to ``max_faces``."""
    scale = np.asarray(obj.meshScale, dtype=float)
    v = f = None
    try:
        import trimesh

        m = trimesh.load(obj.meshPath, force="mesh")
        if len(m.faces) > max_faces:
            try:
                m = m.simplify_quadric_decimation(face_count=max_faces)
            except Exception:  # noqa: BLE001 - no decimation backend: keep the full mesh
                pass
        v, f = np.asarray(m.vertices, float) * scale, np.asarray(m.faces, np.int64)
    except Exception:  # noqa: BLE001 - a format trimesh cannot read: Pinocchio's own copy
        bvh = obj.geometry
        if hasattr(bvh, "num_tris") and hasattr(bvh, "vertices"):
            v = np.asarray(bvh.vertices(), dtype=float)  # already scaled by Pinocchio
            f = np.array([[bvh.tri_indices(i)[k] for k in range(3)] for i in range(bvh.num_tris)])
    if v is None or len(f) == 0:
        return None
    return v, f


def _add_robot(scene: _Scene, robot: _VisualRobot, root: str, settings: ViewSettings,
               color: Optional[int], opacity: float) -> None:
    """The visual geometry under ``root/j<joint>/<geometry>`` (fixed placements)."""
    g = scene.g
    half_pi_x = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1.0]])
    mesh_cache: Dict[Tuple[str, Tuple[float, ...]], Any] = {}
    for k, obj in enumerate(robot.geom.geometryObjects):
        shape = obj.geometry
        kind = type(shape).__name__
        T = np.asarray(obj.placement.homogeneous)
        col = color if color is not None else _color_int(obj.meshColor)
        mat = g.MeshLambertMaterial(color=col, opacity=opacity, transparent=opacity < 1)
        geom = None
        if kind == "Box":
            geom = g.Box([2 * float(x) for x in shape.halfSide])
        elif kind == "Sphere":
            geom = g.Sphere(float(shape.radius))
        elif kind == "Cylinder":
            geom = g.Cylinder(2 * float(shape.halfLength), float(shape.radius))
            T = T @ half_pi_x  # three.js cylinders run along y, URDF ones along z
        elif kind == "Capsule":
            geom = g.Cylinder(2 * float(shape.halfLength) + 2 * float(shape.radius),
                              float(shape.radius))
            T = T @ half_pi_x
        elif obj.meshPath and os.path.isfile(obj.meshPath):
            key = (obj.meshPath, tuple(np.round(np.asarray(obj.meshScale, float), 9)))
            if key not in mesh_cache:
                mesh_cache[key] = _mesh_arrays(obj, settings.max_faces)
            arrays = mesh_cache[key]
            if arrays is not None:
                geom = g.TriangularMeshGeometry(*arrays)
        if geom is None:
            continue
        if kind in ("Box", "Sphere", "Cylinder", "Capsule"):
            scene.primitives += 1
        else:
            scene.meshes += 1
        p = f"{root}/j{obj.parentJoint}/g{k}"
        scene.set_object(p, g.Mesh(geom, mat))
        scene.set_transform(p, T)


def _frame_rows(t: np.ndarray, frame_rate: float) -> np.ndarray:
    """Indices of the rows that become animation frames: every ``1/frame_rate`` s, and the last."""
    if len(t) < 2:
        return np.arange(len(t))
    dt = float(np.median(np.diff(t)))
    stride = max(1, int(round(1.0 / (frame_rate * dt))))
    rows = np.arange(0, len(t), stride)
    if rows[-1] != len(t) - 1:
        rows = np.append(rows, len(t) - 1)
    return rows


def _sole_corners(pose7: np.ndarray, polygon: np.ndarray) -> np.ndarray:
    R = _rotation(pose7[3:7])
    pts = np.column_stack([polygon, np.zeros(len(polygon))])
    return (pose7[0:3] + pts @ R.T)[:, 0:2]


def _footprint_corners(pose: Dict[str, float], polygon: np.ndarray) -> np.ndarray:
    a = math.radians(float(pose["yaw_deg"]))
    R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    return np.array([pose["x"], pose["y"]]) + polygon @ R.T


def _round(a: np.ndarray, digits: int = 6) -> List:
    a = np.round(np.asarray(a, dtype=float), digits)
    return [None if not math.isfinite(x) else float(x) for x in a.reshape(-1)] if a.ndim == 1 \
        else [[None if not math.isfinite(x) else float(x) for x in row] for row in a]


def _interp_poses(t_src: np.ndarray, poses: np.ndarray, t: np.ndarray) -> np.ndarray:
    q = poses[:, 3:7].copy()
    dots = np.einsum("ij,ij->i", q[1:], q[:-1])
    flips = np.concatenate([[0], np.cumsum(dots < 0.0)]) % 2
    q[flips == 1] *= -1.0
    out = np.empty((len(t), 7))
    for i in range(3):
        out[:, i] = np.interp(t, t_src, poses[:, i])
    for i in range(4):
        out[:, 3 + i] = np.interp(t, t_src, q[:, i])
    out[:, 3:7] /= np.linalg.norm(out[:, 3:7], axis=1, keepdims=True)
    return out


# ---------------------------------------------------------------------------------------------
# The page


def _asset(name: str) -> str:
    with open(os.path.join(_ASSETS, name), encoding="utf-8") as f:
        return f.read()


def _meshcat_js() -> str:
    import meshcat

    path = os.path.join(os.path.dirname(meshcat.__file__), "viewer", "dist", "main.min.js")
    with open(path, encoding="utf-8") as f:
        return f.read()


def _script_safe(text: str) -> str:
    return text.replace("</", "<\\/")


def _import_quietly(module: str):
    with warnings.catch_warnings():  # meshcat's server module imports a deprecated pyzmq API
        warnings.simplefilter("ignore", DeprecationWarning)
        return __import__(module)


def _require_view() -> None:
    try:
        from legmotion.extras import require  # type: ignore
    except ImportError:
        require = None
    if require is not None:
        with warnings.catch_warnings():  # meshcat's server module imports a deprecated pyzmq API
            warnings.simplefilter("ignore", DeprecationWarning)
            require("view", "meshcat")
        return
    for module in ("meshcat",):
        try:
            _import_quietly(module)
        except ImportError:
            raise ImportError(f"the 3-D replay needs the 'view' extra (Python module '{module}' "
                              f"is not installed): pip install 'legmotion[view]'") from None


def build_view_html(run, ghost: Optional[GhostTrajectory] = None,
                    settings: Optional[ViewSettings] = None) -> Tuple[str, Dict[str, Any]]:
    """The page for a run read by ``read_run`` (and its stats: frames, meshes, primitives)."""
    _require_view()
    settings = settings or ViewSettings()
    settings.validate()
    report, footprints, cols = run.report, run.footprints, run.columns
    robot_info = report["robot"]
    names = list(robot_info["joint_names"])
    t_all = np.asarray(cols["t"], dtype=float)
    rows = _frame_rows(t_all, settings.frame_rate)
    t = t_all[rows]
    t0 = float(t_all[0])
    fps = float(settings.frame_rate)
    anim_frames = (t - t0) * fps
    support_all = [str(s) for s in cols["support"]]
    d_s = float(robot_info.get("safety_distance", report.get("settings", {}).get(
        "safety_distance", 0.03)))
    polygons = {s: np.asarray((robot_info.get("sole_polygons") or {}).get(
        s, robot_info["sole_polygon"]), dtype=float) for s in _SIDES}

    scene = _Scene()
    scene.animation.default_framerate = fps
    vr = _VisualRobot(robot_info)
    waist_all = _pose_columns(cols, "waist")
    q_all = np.stack([np.asarray(cols[f"q_{j}"], dtype=float) for j in names], axis=1)

    # Robot: joint nodes animated, visual geometry fixed under them.
    _add_robot(scene, vr, "robot", settings, None, settings.robot_opacity)
    qs = vr.configurations(waist_all[rows], q_all[rows])
    poses = vr.joint_poses(qs)
    for j in range(1, vr.model.njoints):
        scene.animate(f"robot/j{j}", anim_frames, poses[:, j, 0:3, 3],
                      _quat_xyzw(poses[:, j, 0:3, 0:3]))
    # Frames the page reports (waist, soles): fixed children of their joints.
    frame_paths = {}
    for key, frame_name in (("waist", robot_info["root_link"]),
                            ("lsole", robot_info["sole_frames"]["left"]),
                            ("rsole", robot_info["sole_frames"]["right"])):
        parent, placement = vr.frame(frame_name)
        p = f"robot/j{parent}/frame_{key}"
        scene.set_transform(p, placement)
        frame_paths[key] = p

    # Collision spheres and their distances (recomputed with Pinocchio from the URDF and q).
    spheres = list(robot_info.get("collision_spheres") or [])
    pairs = [tuple(p) for p in (robot_info.get("collision_pairs") or [])]
    sphere_paths = []
    centres = np.zeros((len(rows), len(spheres), 3))
    for i, s in enumerate(spheres):
        parent, placement = vr.frame(s["link"])
        local = placement @ np.array([*map(float, s["center"]), 1.0])
        T = np.eye(4)
        T[0:3, 3] = local[0:3]
        p = f"robot/j{parent}/sphere_{s['name']}"
        scene.set_object(p, scene.g.Mesh(scene.g.Sphere(float(s["radius"])),
                                         scene.g.MeshLambertMaterial(
                                             color=0x40c040, opacity=settings.sphere_opacity,
                                             transparent=True)))
        scene.set_transform(p, T)
        sphere_paths.append(p)
        centres[:, i] = np.einsum("kab,b->ka", poses[:, parent], local)[:, 0:3]
    by_name = {s["name"]: i for i, s in enumerate(spheres)}
    radii = np.array([float(s["radius"]) for s in spheres])
    sphere_dist = np.full((len(rows), len(spheres)), np.inf)
    pair_min = np.full(len(rows), np.nan)
    if pairs:
        a = np.array([by_name[p[0]] for p in pairs])
        b = np.array([by_name[p[1]] for p in pairs])
        dist = np.linalg.norm(centres[:, a] - centres[:, b], axis=2) - radii[a] - radii[b]
        pair_min = dist.min(axis=1)
        for k in range(len(pairs)):
            sphere_dist[:, a[k]] = np.minimum(sphere_dist[:, a[k]], dist[:, k])
            sphere_dist[:, b[k]] = np.minimum(sphere_dist[:, b[k]], dist[:, k])
    sphere_dist[~np.isfinite(sphere_dist)] = np.nan

    # Ghost (simulated robot).
    ghost_data = None
    if ghost is not None:
        gt = np.asarray(ghost.t, dtype=float)
        gw = _interp_poses(gt, np.asarray(ghost.waist, float), t)
        if ghost.q is not None:
            gq = np.stack([np.interp(t, gt, ghost.q[:, i]) for i in range(ghost.q.shape[1])],
                          axis=1)
        else:
            gq = q_all[rows]
        after = t > gt[-1] + 1e-9  # the simulation stopped (a fall): hold its last pose
        gposes = vr.joint_poses(vr.configurations(gw, gq))
        _add_robot(scene, vr, "ghost", settings, 0x9ad0ff, settings.ghost_opacity)
        parent, placement = vr.frame(robot_info["root_link"])
        scene.set_transform(f"ghost/j{parent}/frame_waist", placement)
        frame_paths["ghost_waist"] = f"ghost/j{parent}/frame_waist"
        for j in range(1, vr.model.njoints):
            scene.animate(f"ghost/j{j}", anim_frames, gposes[:, j, 0:3, 3],
                          _quat_xyzw(gposes[:, j, 0:3, 0:3]))
        gz = None
        if ghost.zmp is not None:
            zmp_src = np.asarray(ghost.zmp, float)
            ok = np.all(np.isfinite(zmp_src), axis=1)
            gz = np.full((len(t), 2), np.nan)
            if ok.any():
                for i in range(2):
                    gz[:, i] = np.interp(t, gt[ok], zmp_src[ok, i])
                gz[after] = np.nan
            scene.line("ground/traces/zmp_measured",
                       np.column_stack([zmp_src[ok], np.full(ok.sum(), 0.004)]), 0x00e0e0)
            mk = np.column_stack([np.nan_to_num(gz[:, 0], nan=0.0), np.nan_to_num(gz[:, 1], nan=0.0),
                                  np.full(len(t), 0.006)])
            scene.set_object("markers/zmp_measured", scene.g.Mesh(
                scene.g.Sphere(0.012), scene.g.MeshLambertMaterial(color=0x00e0e0)))
            scene.animate("markers/zmp_measured", anim_frames, mk)
        ghost_data = {"label": ghost.label,
                      "zmp_x": _round(gz[:, 0], 5) if gz is not None else None,
                      "zmp_y": _round(gz[:, 1], 5) if gz is not None else None}

    # Ground: start stance, footprints given and realized, modified marked.
    g = scene.g
    for side in _SIDES:
        start = _pose_columns(cols, _SOLE_PREFIX[side])[0]
        scene.polygon(f"ground/footprints/start_{side}", _sole_corners(start, polygons[side]),
                      0.0008, 0x909090, 0.6)
    for k, fp in enumerate(footprints):
        side = fp.get("side", "left")
        poly = polygons.get(side, polygons["left"])
        realized = _footprint_corners(fp["realized"], poly)
        given = _footprint_corners(fp["given"], poly)
        modified = bool(fp.get("modified_by"))
        scene.polygon(f"ground/footprints/realized_{k}", realized, 0.001,
                      _SIDE_COLOR.get(side, 0x888888), 0.55)
        closed = lambda c, z: np.column_stack([np.vstack([c, c[:1]]), np.full(len(c) + 1, z)])
        scene.line(f"ground/footprints/given_{k}", closed(given, 0.003), 0xffffff)
        if modified:
            scene.line(f"ground/footprints/modified_{k}", closed(realized, 0.004), _MODIFIED_COLOR)
            gc = [fp["given"]["x"], fp["given"]["y"], 0.004]
            rc = [fp["realized"]["x"], fp["realized"]["y"], 0.004]
            scene.line(f"ground/footprints/shift_{k}", np.array([gc, rc]), _MODIFIED_COLOR, True)

    # Swing reference path of every step, COG and ZMP traces with markers.
    if all(f"swing_ref_{a}" in cols for a in "xyz"):
        sw = np.stack([np.asarray(cols[f"swing_ref_{a}"], float) for a in "xyz"], axis=1)
        phase = cols.get("phase")
        step = cols.get("step")
        single = np.array([s != "double" for s in support_all]) if phase is None \
            else np.array([str(p) == "single" for p in phase])
        if step is not None:
            for k in sorted(set(int(s) for s in np.asarray(step, float)[single])):
                sel = single & (np.asarray(step, float) == k)
                scene.line(f"ground/swing/step_{k}", sw[sel], 0x30ff90)
        scene.set_object("markers/swing_ref", g.Mesh(g.Sphere(0.012),
                                                     g.MeshLambertMaterial(color=0x30ff90)))
        scene.animate("markers/swing_ref", anim_frames, sw[rows])
    traces = (("cog", 0xffd000, 0.005), ("zmp_ref", 0x20a040, 0.006), ("zmp", 0xff40ff, 0.007))
    for name, color, z in traces:
        if f"{name}_x" in cols:
            xy = np.stack([np.asarray(cols[f"{name}_x"], float),
                           np.asarray(cols[f"{name}_y"], float)], axis=1)
            scene.line(f"ground/traces/{name}", np.column_stack([xy, np.full(len(xy), z)]), color)
            scene.set_object(f"markers/{name}", g.Mesh(g.Sphere(0.012 if name != "cog" else 0.02),
                                                       g.MeshLambertMaterial(color=color)))
            h = np.asarray(cols["cog_z"], float)[rows] if name == "cog" else np.full(len(rows), z)
            scene.animate(f"markers/{name}", anim_frames, np.column_stack([xy[rows], h]))
            if name == "cog":
                scene.set_object("markers/cog_ground", g.Mesh(g.Sphere(0.01),
                                                              g.MeshLambertMaterial(color=color)))
                scene.animate("markers/cog_ground", anim_frames,
                              np.column_stack([xy[rows], np.full(len(rows), z)]))

    # Time series: per frame, with QP status the worst word of the frame's rows.
    sup_ext = np.full((len(rows), 4), np.nan)  # x min, x max, y min, y max
    soles = {s: _pose_columns(cols, _SOLE_PREFIX[s]) for s in _SIDES}
    for i, r in enumerate(rows):
        sp = support_all[r]
        standing = _SIDES if sp == "double" else ((sp,) if sp in _SIDES else ())
        if not standing:
            continue
        pts = np.vstack([_sole_corners(soles[s][r], polygons[s]) for s in standing])
        h = convex_hull_2d(pts)
        sup_ext[i] = [h[:, 0].min(), h[:, 0].max(), h[:, 1].min(), h[:, 1].max()]
    status_all = [str(s) for s in cols.get("qp_status", np.array(["ok"] * len(t_all)))]
    words = ["ok"] + sorted(set(status_all) - {"ok"})
    code_all = np.array([words.index(s) for s in status_all])
    qp_code = []
    for i, r in enumerate(rows):
        a = rows[i - 1] + 1 if i > 0 else 0
        qp_code.append(int(code_all[a:r + 1].max()))
    col = lambda n: np.asarray(cols[n], float)[rows] if n in cols else np.full(len(rows), np.nan)

    data = {
        "title": f"{report.get('scenario', 'run')} - {robot_info.get('name', '')}",
        "scenario": report.get("scenario"), "robot": robot_info.get("name"),
        "success": report.get("success"), "failure": report.get("failure"),
        "t0": t0, "fps": fps, "t": _round(t, 9),
        "safety_distance": d_s,
        "min_distance": _round(col("min_distance"), 6),
        "sphere_min_distance": _round(pair_min, 6),
        "zmp_x": _round(col("zmp_x"), 5), "zmp_y": _round(col("zmp_y"), 5),
        "zmp_ref_x": _round(col("zmp_ref_x"), 5), "zmp_ref_y": _round(col("zmp_ref_y"), 5),
        "support_x": [_round(sup_ext[:, 0], 5), _round(sup_ext[:, 1], 5)],
        "support_y": [_round(sup_ext[:, 2], 5), _round(sup_ext[:, 3], 5)],
        "support": [support_all[r] for r in rows],
        "qp_words": words, "qp_status": qp_code,
        "spheres": {"paths": sphere_paths, "names": [s["name"] for s in spheres],
                    "distance": _round(sphere_dist, 5), "span": settings.distance_span},
        "frames": frame_paths,
        "waist": _round(waist_all[rows, 0:3], 5),
        "ghost": ghost_data,
        "footprints": [{"step": fp.get("step", k), "side": fp.get("side"),
                        "modified_by": list(fp.get("modified_by") or [])}
                       for k, fp in enumerate(footprints)],
    }
    html = _asset("view.html")
    for marker, text in (("{{TITLE}}", _html_escape(data["title"])),
                         ("{{VIEW_CSS}}", _asset("view.css")),
                         ("{{MESHCAT_JS}}", _script_safe(_meshcat_js())),
                         ("{{SCENE}}", "\n".join(scene.packed())),
                         ("{{DATA}}", _script_safe(json.dumps(data, allow_nan=False,
                                                              separators=(",", ":")))),
                         ("{{VIEW_JS}}", _script_safe(_asset("view.js")))):
        html = html.replace(marker, text, 1)
    stats = {"frames": int(len(rows)), "meshes": scene.meshes, "primitives": scene.primitives}
    return html, stats


def _html_escape(s: str) -> str:
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def write_view(run_dir: str, ghost: Optional[GhostTrajectory] = None,
               settings: Optional[ViewSettings] = None, out: Optional[str] = None) -> ViewResult:
    """Writes ``run_dir/view.html`` (or ``out``) and returns its path and size.

    Without ``ghost``, a closed-loop run folder's ``gt_*`` columns give one (module doc).
    """
    _require_view()
    settings = settings or ViewSettings()
    run = _read_run(run_dir)
    if ghost is None:
        ghost = ghost_from_columns(run.columns, run.report["robot"]["joint_names"])
    html, stats = build_view_html(run, ghost, settings)
    target = out or os.path.join(run_dir, VIEW_FILE)
    data = html.encode("utf-8")
    try:
        from legmotion.run_folder import write_file_atomic  # type: ignore
    except ImportError:
        from legmotion.run import write_file_atomic
    write_file_atomic(target, data)
    return ViewResult(path=os.path.abspath(target), bytes=len(data), frames=stats["frames"],
                      frame_rate=settings.frame_rate, meshes=stats["meshes"],
                      primitives=stats["primitives"], ghost=ghost is not None)
