"""Open-loop playback of a run's joint trajectory in a MuJoCo physics simulation.

The generator plans with a cart-table model and checks the multi-body ZMP of the planned motion
(:mod:`legmotion.multibody_zmp`); this module asks the remaining question: does the robot, with
contact, friction and servo compliance, actually execute the motion? It is a check of the
output, not part of the method: there is no balance controller, the joints play ``q(t)`` open loop.

Model (built from the run's URDF through :class:`mujoco.MjSpec`):

- the URDF links and joints (limits, inertias, effort limits as joint force limits), a free joint
  on the root link, a ground plane z = 0;
- one box collision geom per foot: the sole rectangle (``sole_polygon``) as its bottom face in
  the sole frame, ``foot_height`` tall, friction ``friction``; the feet also collide with each
  other;
- per leg joint a position servo with a velocity reference, the stiff PD of a position
  controlled robot, in one position actuator (gain ``kp``, bias ``-kp q - kd qdot``) whose control
  is ``q_ref + (kd / kp) qdot_ref``:

  .. math:: \\tau = k_p (q_{ref} - q) + k_d (\\dot q_{ref} - \\dot q),
            \\qquad |\\tau| \\le \\tau_{max}\\ (\\text{URDF effort})

  with rotor inertia ``armature`` and viscous ``damping`` on each joint; implicit-in-velocity
  integration (``implicitfast``) keeps the stiff servo stable at ``timestep``;
- ``q_ref``, ``qdot_ref`` are the run's ``q_*`` and ``qdot_*`` columns, linearly interpolated at
  every physics step.

Measured per physics step: the root (waist) pose, the sole frame poses, the ground contact force
of each foot and its centre of pressure (contacts lie on z = 0, so the CoP is the normal-force
weighted mean of the contact points, exact for the moment balance about the ground), and the ZMP
of all ground contacts (the same over both feet). The ZMP is compared with the run's ``zmp_*``
(multi-body ZMP of the planned motion) and ``zmp_ref_*`` columns at the control times, from
contact moments and forces averaged over one control period centred on each time.

The robot counts as fallen at the first time its waist is below ``fall_height_ratio`` times the
initial waist height or the waist's z axis tilts more than ``fall_tilt_deg`` from vertical.
"""
from __future__ import annotations

import csv
import json
import math
import os
from dataclasses import asdict, dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from legmotion.hull import convex_hull_2d

__all__ = ["SimulationSettings", "SimulationModel", "SimulationResult", "build_model", "PhysicsLog",
           "initial_state", "robot_scaling", "settings_for_robot", "REFERENCE_SOLE_TO_STANCE",
           "load_run_trajectory", "simulate_trajectory", "simulate_run", "RunTrajectory",
           "hold_first_sample"]

SIDES = ("left", "right")
_CSV_PREFIX = {"left": "lsole", "right": "rsole"}


@dataclass
class SimulationSettings:
    kp: float = 1.0e5  # [N m/rad] servo stiffness
    kd: float = 1.0e3  # [N m s/rad] servo damping (on the velocity error)
    armature: float = 0.2  # [kg m^2] reflected rotor inertia per joint
    damping: float = 1.0  # [N m s/rad] joint viscous friction
    timestep: float = 0.001  # [s] physics step
    friction: float = 1.0  # sliding friction coefficient sole / ground
    contact_timeconst: float = 0.005  # [s] solref time constant of the contacts
    contact_dampratio: float = 1.0
    foot_height: float = 0.07  # [m] foot box height above the sole
    feet_collide: bool = True  # the foot boxes collide with each other
    fall_height_ratio: float = 0.8
    fall_tilt_deg: float = 20.0
    after_fall: float = 0.3  # [s] simulated after a fall is detected (to see it happen)
    zmp_filter_window: float = 0.05  # [s] moving average of the filtered measured ZMP
    transition_window: float = 0.05  # [s] left out around support changes in the steady errors
    edge_tolerance: float = 0.005  # [m] ZMP this close to the support polygon edge: foot rolls
    # Rigid boxes on the ground, each {"x", "y", "yaw_deg", "length", "width", "height"} [m]: a
    # bump under a landing makes that foot touch down early (docs/simulation.md).
    bumps: List[Dict[str, float]] = field(default_factory=list)
    # The mass and inertia of every body that no leg joint moves (the waist and the upper body)
    # scaled by this in the simulation only: a robot heavier than the model the generator and
    # the controller believe (the robustness table of docs/simulation.md).
    upper_body_mass_scale: float = 1.0
    # The robot's factor r (settings_for_robot): kp / r, kd / r, contact_timeconst x r were
    # applied to the defaults; 1 for a robot whose soles are as wide for its stance as hrp2like's.
    robot_scaling: float = 1.0

    def validate(self) -> None:
        positive = ("kp", "armature", "timestep", "friction", "contact_timeconst",
                    "contact_dampratio", "foot_height", "fall_tilt_deg", "upper_body_mass_scale")
        for name in positive:
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name}: must be positive and finite, got {v}")
        for name in ("kd", "damping", "after_fall", "zmp_filter_window", "transition_window",
                     "edge_tolerance"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name}: must be non-negative and finite, got {v}")
        if not (math.isfinite(self.robot_scaling) and 0 < self.robot_scaling <= 1):
            raise ValueError(f"robot_scaling: must be in (0, 1], got {self.robot_scaling}")
        if not 0 < self.fall_height_ratio < 1:
            raise ValueError(f"fall_height_ratio: must be in (0, 1), got {self.fall_height_ratio}")
        for i, b in enumerate(self.bumps):
            for k in ("x", "y", "length", "width", "height"):
                v = b.get(k) if isinstance(b, dict) else None
                if not isinstance(v, (int, float)) or not math.isfinite(v):
                    raise ValueError(f"bumps[{i}].{k}: must be a finite number")
            if min(b["length"], b["width"], b["height"]) <= 0:
                raise ValueError(f"bumps[{i}]: length, width and height must be positive")
        if self.contact_timeconst < 2 * self.timestep:
            raise ValueError("contact_timeconst: must be at least 2 x timestep "
                             f"({self.contact_timeconst} < 2 x {self.timestep})")


@dataclass
class SimulationModel:
    model: Any  # mujoco.MjModel
    joint_names: List[str]
    qpos_index: np.ndarray  # (12,) qpos address of each leg joint
    qvel_index: np.ndarray  # (12,)
    actuator_index: np.ndarray  # (12,)
    root_body: int
    foot_geoms: Dict[str, int]  # side -> geom id
    sole_sites: Dict[str, int]  # side -> site id (the sole frame)
    floor_geom: int
    sole_polygon: np.ndarray  # (M, 2) sole frame
    mass: float
    settings: SimulationSettings
    # Sensors (docs/simulation.md): sensordata addresses of the waist IMU and the ankle F/T.
    ground_geoms: frozenset = frozenset()  # floor and bumps
    imu_site: int = -1
    gyro_adr: int = -1
    accelerometer_adr: int = -1
    ft_force_adr: Dict[str, int] = field(default_factory=dict)
    ft_torque_adr: Dict[str, int] = field(default_factory=dict)
    ft_sites: Dict[str, int] = field(default_factory=dict)
    ft_in_sole: Dict[str, np.ndarray] = field(default_factory=dict)  # sensor origin, sole frame [m]
    sole_polygons: Dict[str, np.ndarray] = field(default_factory=dict)  # side -> (M, 2), own sole frame


@dataclass
class RunTrajectory:
    """The columns of trajectory.csv the simulation uses."""

    t: np.ndarray  # (N,)
    q: np.ndarray  # (N, 12)
    qdot: np.ndarray  # (N, 12)
    waist: np.ndarray  # (N, 7) x y z qx qy qz qw
    soles: Dict[str, np.ndarray]  # side -> (N, 7)
    support: List[str]  # left / right / double
    zmp: np.ndarray  # (N, 2) multi-body ZMP of the planned motion
    zmp_ref: np.ndarray  # (N, 2)
    joint_names: List[str]
    urdf: str
    sole_frames: Dict[str, str]
    sole_polygon: np.ndarray
    root_link: str
    sole_polygons: Dict[str, np.ndarray] = field(default_factory=dict)  # side -> own outline
    locked_joints: Dict[str, float] = field(default_factory=dict)  # non-leg joints held [rad]


@dataclass
class SimulationResult:
    stayed_up: bool
    fall_time: Optional[float]  # [s] first time the fall criterion held
    fall_reason: str  # "" when it stayed up
    simulated_time: float  # [s]
    metrics: Dict[str, Any]
    settings: Dict[str, Any]
    # Per physics step:
    time: np.ndarray  # (K,)
    waist: np.ndarray  # (K, 7) x y z qx qy qz qw
    soles: Dict[str, np.ndarray]  # side -> (K, 7)
    foot_force: Dict[str, np.ndarray]  # side -> (K, 3) ground reaction force, world [N]
    foot_cop: Dict[str, np.ndarray]  # side -> (K, 2) centre of pressure, NaN without contact
    zmp: np.ndarray  # (K, 2) ZMP of all ground contacts, NaN without contact
    tilt_deg: np.ndarray  # (K,)
    # At the control times of the run (up to the end of the simulation):
    control_time: np.ndarray  # (N,)
    control_zmp: np.ndarray  # (N, 2) period-averaged measured ZMP
    control_zmp_filtered: np.ndarray  # (N, 2) averaged over zmp_filter_window

    def summary(self) -> str:
        m = self.metrics
        state = "stayed up" if self.stayed_up else f"FELL at t = {self.fall_time:.3f} s ({self.fall_reason})"
        return (f"{state}; max tilt {m['max_tilt_deg']:.2f} deg, min waist height ratio "
                f"{m['min_waist_height_ratio']:.3f}, final waist drift {m['final_waist_drift']:.4f} m, "
                f"ZMP - multibody ZMP rms {m['zmp_error']['rms']:.4f} / p99 {m['zmp_error']['p99']:.4f} m "
                f"(filtered, away from support changes: rms {m['zmp_error_filtered_steady']['rms']:.4f} / "
                f"p99 {m['zmp_error_filtered_steady']['p99']:.4f} m), ZMP on a sole edge "
                f"{m['zmp_on_sole_edge_time']:.3f} s, "
                f"max stance slip {m['max_slip']:.4f} m" + self._scaling_note())

    def _scaling_note(self) -> str:
        s = self.settings
        if s.get("robot_scaling", 1.0) >= 1.0:
            return ""
        return (f" (settings scaled to the robot, r = {s['robot_scaling']:.2f}: kp {s['kp']:.3g}, "
                f"kd {s['kd']:.3g}, contact time constant {s['contact_timeconst'] * 1000:.2f} ms)")


# ---------------------------------------------------------------------------------------------
# Model


def _quat_wxyz(xyzw: Sequence[float]) -> np.ndarray:
    x, y, z, w = xyzw
    return np.array([w, x, y, z], dtype=float)


def build_model(urdf: str, joint_names: Sequence[str], sole_frames: Dict[str, str],
                sole_polygon: Sequence[Sequence[float]], root_link: str = "WAIST_LINK",
                settings: Optional[SimulationSettings] = None, *,
                sole_polygons: Optional[Dict[str, Sequence[Sequence[float]]]] = None,
                locked_joints: Optional[Dict[str, float]] = None) -> SimulationModel:
    """The MuJoCo model of the robot on flat ground (see the module doc).

    ``sole_polygons`` (side -> outline in its sole frame) gives each foot its own collision
    outline; without it both feet take ``sole_polygon``. Every joint of the URDF that is not in
    ``joint_names`` is locked, as the generator holds it: at its ``locked_joints`` value (0 when
    not listed) [rad or m]."""
    from legmotion.extras import require
    mujoco = require("sim", "mujoco")

    settings = settings or SimulationSettings()
    settings.validate()
    # Mesh resolution (package:// URIs, cmeel paths, paths relative to the URDF): MuJoCo opens
    # mesh filenames as written, so a copy with absolute paths is loaded when needed.
    from legmotion.robot_config import urdf_with_resolved_meshes

    spec = mujoco.MjSpec.from_file(urdf_with_resolved_meshes(os.fspath(urdf)))
    # The URDF's own collision geometry (meshes of Talos, G1) is shown but does not collide: the
    # contacts are the foot boxes below, as for a URDF without collision geometry (hrp2like).
    for g in spec.geoms:
        g.contype = 0
        g.conaffinity = 0
    spec.option.timestep = settings.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.compiler.fusestatic = False  # keep the sole frame bodies for their sites

    root = spec.body(root_link)
    if root is None:
        raise ValueError(f"root_link: no body {root_link!r} in {urdf}")
    _lock_joints(mujoco, spec, set(joint_names), dict(locked_joints or {}))
    root.add_freejoint(name="root")

    floor = spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE,
                                    size=[0, 0, 0.05])
    floor.friction = [settings.friction, 0.005, 0.0001]
    spec.worldbody.add_light(pos=[0, 0, 3], dir=[0, 0, -1])

    poly = np.asarray(sole_polygon, dtype=float)
    polys = {side: np.asarray((sole_polygons or {}).get(side, poly), dtype=float) for side in SIDES}
    solref = [settings.contact_timeconst, settings.contact_dampratio]
    floor.solref = solref
    for i, side in enumerate(SIDES):
        body = spec.body(sole_frames[side])
        if body is None:
            raise ValueError(f"sole_frames.{side}: no link {sole_frames[side]!r} in {urdf}")
        g = _foot_geom(mujoco, spec, body, side, polys[side], settings.foot_height)
        g.friction = [settings.friction, 0.005, 0.0001]
        g.solref = solref
        g.mass = 0.0  # the URDF inertials hold the foot mass
        g.condim = 3
        # Bits: floor = 1; each foot its own bit and collides with the floor and (optionally)
        # the other foot.
        g.contype = 2 << i
        g.conaffinity = 1 | ((2 << (1 - i)) if settings.feet_collide else 0)
        body.add_site(name=f"{side}_sole", pos=[0, 0, 0], size=[0.01, 0.01, 0.01])
    floor.contype = 1
    floor.conaffinity = 2 | 4
    for i, b in enumerate(settings.bumps):
        bump = spec.worldbody.add_geom(
            name=f"bump_{i}", type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[b["length"] / 2, b["width"] / 2, b["height"] / 2],
            pos=[b["x"], b["y"], b["height"] / 2], rgba=[0.8, 0.4, 0.2, 1])
        yaw = math.radians(float(b.get("yaw_deg", 0.0)))
        bump.quat = [math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
        bump.friction = [settings.friction, 0.005, 0.0001]
        bump.solref = solref
        bump.contype = 1
        bump.conaffinity = 2 | 4

    # Sensors: an IMU at the root link's origin (gyro, accelerometer) and a 6-axis F/T sensor at
    # each ankle: a site in the sole body at the origin of its parent link (the ankle), sole axes.
    # The sole body carries no mass, so the F/T wrench is the ground contact wrench.
    root.add_site(name="imu", pos=[0, 0, 0], size=[0.01, 0.01, 0.01])
    spec.add_sensor(name="gyro", type=mujoco.mjtSensor.mjSENS_GYRO,
                    objtype=mujoco.mjtObj.mjOBJ_SITE, objname="imu")
    spec.add_sensor(name="accelerometer", type=mujoco.mjtSensor.mjSENS_ACCELEROMETER,
                    objtype=mujoco.mjtObj.mjOBJ_SITE, objname="imu")
    ft_in_sole = {}
    for side in SIDES:
        body = spec.body(sole_frames[side])
        pos = np.array(body.pos, dtype=float)
        quat = np.array(body.quat, dtype=float)  # sole in its parent (w x y z)
        R = np.empty(9)
        mujoco.mju_quat2Mat(R, quat / np.linalg.norm(quat))
        ankle = -R.reshape(3, 3).T @ pos  # the parent's origin in the sole frame
        ft_in_sole[side] = ankle
        body.add_site(name=f"{side}_ft", pos=ankle.tolist(), size=[0.01, 0.01, 0.01])
        for kind, typ in (("force", mujoco.mjtSensor.mjSENS_FORCE),
                          ("torque", mujoco.mjtSensor.mjSENS_TORQUE)):
            spec.add_sensor(name=f"{side}_ft_{kind}", type=typ,
                            objtype=mujoco.mjtObj.mjOBJ_SITE, objname=f"{side}_ft")

    for name in joint_names:
        j = spec.joint(name)
        if j is None:
            raise ValueError(f"joint_names: no joint {name!r} in {urdf}")
        j.armature = settings.armature
        j.damping = [settings.damping, 0.0, 0.0]  # linear viscous term only
        a = spec.add_actuator(name=f"servo_{name}", target=name,
                              trntype=mujoco.mjtTrn.mjTRN_JOINT)
        a.set_to_position(kp=settings.kp, kv=settings.kd)
        a.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE

    model = spec.compile()
    jid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in joint_names]
    if settings.upper_body_mass_scale != 1.0:
        leg_bodies = {int(model.jnt_bodyid[j]) for j in jid}
        for b in range(1, model.nbody):
            a, in_leg = b, False
            while a > 0 and not in_leg:
                in_leg = a in leg_bodies
                a = int(model.body_parentid[a])
            if not in_leg:
                model.body_mass[b] *= settings.upper_body_mass_scale
                model.body_inertia[b] *= settings.upper_body_mass_scale
    aid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, f"servo_{n}")
           for n in joint_names]
    return SimulationModel(
        model=model, joint_names=list(joint_names),
        qpos_index=np.array([model.jnt_qposadr[j] for j in jid]),
        qvel_index=np.array([model.jnt_dofadr[j] for j in jid]),
        actuator_index=np.array(aid),
        root_body=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, root_link),
        foot_geoms={s: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"{s}_foot")
                    for s in SIDES},
        sole_sites={s: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{s}_sole")
                    for s in SIDES},
        floor_geom=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor"),
        sole_polygon=poly, sole_polygons=polys, mass=float(np.sum(model.body_mass)), settings=settings,
        ground_geoms=frozenset([mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")] + [
            mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"bump_{i}")
            for i in range(len(settings.bumps))]),
        imu_site=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "imu"),
        gyro_adr=_sensor_adr(model, "gyro"), accelerometer_adr=_sensor_adr(model, "accelerometer"),
        ft_force_adr={s: _sensor_adr(model, f"{s}_ft_force") for s in SIDES},
        ft_torque_adr={s: _sensor_adr(model, f"{s}_ft_torque") for s in SIDES},
        ft_sites={s: mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, f"{s}_ft") for s in SIDES},
        ft_in_sole=ft_in_sole)


def _foot_geom(mujoco, spec, body, side: str, poly: np.ndarray, height: float):
    """The foot's collision geom in its sole frame: the sole outline as its bottom face, ``height``
    tall. A box when the outline is its own bounding rectangle (hrp2like, Talos), else the
    outline extruded as a convex mesh (G1's rounded sole: a box would stand on corners the foot
    does not have)."""
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    box_area = float(np.prod(hi - lo))
    P = poly
    area = 0.5 * abs(float(np.sum(P[:, 0] * np.roll(P[:, 1], -1) - P[:, 1] * np.roll(P[:, 0], -1))))
    rgba = [0.3, 0.3, 0.8, 1]
    if area >= box_area * (1.0 - 1e-6):
        half = [(hi[0] - lo[0]) / 2, (hi[1] - lo[1]) / 2, height / 2]
        centre = [(hi[0] + lo[0]) / 2, (hi[1] + lo[1]) / 2, height / 2]
        return body.add_geom(name=f"{side}_foot", type=mujoco.mjtGeom.mjGEOM_BOX, size=half,
                             pos=centre, rgba=rgba)
    verts = np.vstack([np.c_[P, np.zeros(len(P))], np.c_[P, np.full(len(P), height)]])
    mesh = spec.add_mesh(name=f"{side}_sole_mesh")
    mesh.uservert = verts.ravel().tolist()
    return body.add_geom(name=f"{side}_foot", type=mujoco.mjtGeom.mjGEOM_MESH,
                         meshname=f"{side}_sole_mesh", rgba=rgba)


def _lock_joints(mujoco, spec, moving: set, values: Dict[str, float]) -> None:
    """Removes every joint not in ``moving``, its child body turned (hinge) or moved (slide) to
    the joint's ``values`` entry (0 when absent), so that the locked joints hold as in the
    generator's model instead of swinging free."""
    for j in list(spec.joints):
        if j.name in moving or j.type not in (mujoco.mjtJoint.mjJNT_HINGE, mujoco.mjtJoint.mjJNT_SLIDE):
            continue
        b = j.parent
        v = float(values.get(j.name, 0.0)) - float(j.ref)
        axis = np.asarray(j.axis, dtype=float)
        axis = axis / np.linalg.norm(axis)
        quat = np.asarray(b.quat, dtype=float)
        quat = quat / np.linalg.norm(quat)
        R = np.empty(9)
        mujoco.mju_quat2Mat(R, quat)
        R = R.reshape(3, 3)
        jpos = np.asarray(j.pos, dtype=float)
        if j.type == mujoco.mjtJoint.mjJNT_SLIDE:
            b.pos = (np.asarray(b.pos, dtype=float) + R @ (axis * v)).tolist()
        else:
            qa = np.empty(4)
            mujoco.mju_axisAngle2Quat(qa, axis, v)
            Ra = np.empty(9)
            mujoco.mju_quat2Mat(Ra, qa)
            # the body frame turned about the joint axis through the joint's position
            b.pos = (np.asarray(b.pos, dtype=float) + R @ (jpos - Ra.reshape(3, 3) @ jpos)).tolist()
            q = np.empty(4)
            mujoco.mju_mulQuat(q, quat, qa)
            b.quat = q.tolist()
        spec.delete(j)


def _sensor_adr(model, name: str) -> int:
    import mujoco

    return int(model.sensor_adr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, name)])


# ---------------------------------------------------------------------------------------------
# Run directory


def load_run_trajectory(run_dir: str) -> RunTrajectory:
    with open(os.path.join(run_dir, "report.json")) as f:
        report = json.load(f)
    robot = report["robot"]
    names = list(robot["joint_names"])
    with open(os.path.join(run_dir, "trajectory.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError(f"{run_dir}/trajectory.csv: no rows")

    def cols(keys):
        return np.array([[float(r[k]) for k in keys] for r in rows])

    pose = ("x", "y", "z", "qx", "qy", "qz", "qw")
    has_qdot = f"qdot_{names[0]}" in rows[0]
    t = cols(["t"])[:, 0]
    q = cols([f"q_{n}" for n in names])
    qdot = cols([f"qdot_{n}" for n in names]) if has_qdot else np.gradient(q, t, axis=0)
    return RunTrajectory(
        t=t, q=q, qdot=qdot, waist=cols([f"waist_{s}" for s in pose]),
        soles={side: cols([f"{_CSV_PREFIX[side]}_{s}" for s in pose]) for side in SIDES},
        support=[r["support"] for r in rows], zmp=cols(["zmp_x", "zmp_y"]),
        zmp_ref=cols(["zmp_ref_x", "zmp_ref_y"]), joint_names=names, urdf=robot["urdf"],
        sole_frames=dict(robot.get("sole_frames", {"left": "l_sole", "right": "r_sole"})),
        sole_polygon=np.asarray(robot["sole_polygon"], dtype=float),
        root_link=robot.get("root_link", "WAIST_LINK"),
        sole_polygons={side: np.asarray(v, dtype=float)
                       for side, v in (robot.get("sole_polygons") or {}).items()},
        locked_joints={k: float(v) for k, v in (robot.get("locked_joints") or {}).items()})


# ---------------------------------------------------------------------------------------------
# Simulation


def _tilt_deg(quat_wxyz: np.ndarray) -> float:
    w, x, y, z = quat_wxyz
    zz = 1.0 - 2.0 * (x * x + y * y)  # R[2, 2]: cosine between body z and world z
    return math.degrees(math.acos(max(-1.0, min(1.0, zz))))


def _yaw(quat_wxyz: np.ndarray) -> float:
    w, x, y, z = quat_wxyz
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


def _signed_margin(p: np.ndarray, hull: np.ndarray) -> float:
    """Distance from p to the boundary of the convex polygon (CCW), positive inside."""
    if len(hull) < 3:
        return -math.inf
    best = math.inf
    for i in range(len(hull)):
        a, b = hull[i], hull[(i + 1) % len(hull)]
        e = b - a
        n = np.array([-e[1], e[0]]) / np.linalg.norm(e)  # inward normal for CCW
        best = min(best, float(np.dot(p - a, n)))
    return best


def _error_stats(err: np.ndarray) -> Dict[str, float]:
    err = err[np.isfinite(err)]
    if err.size == 0:
        return {"rms": math.nan, "p99": math.nan, "max": math.nan, "samples": 0}
    return {"rms": float(np.sqrt(np.mean(err ** 2))), "p99": float(np.percentile(err, 99)),
            "max": float(np.max(err)), "samples": int(err.size)}


class PhysicsLog:
    """Ground truth recorded at every physics step (the open-loop replay and the closed loop
    share it): the waist pose and tilt, the sole poses, each foot's ground reaction force and the
    moment of its contact normal forces about the world z axis through the origin (for the CoP and
    the ZMP: every ground contact point is on z = 0, or on a bump's top)."""

    def __init__(self, sim: SimulationModel, steps: int, t0: float):
        K = steps + 1
        self.sim = sim
        self.t0 = float(t0)
        self.time = np.empty(K)
        self.waist = np.empty((K, 7))
        self.soles = {side: np.empty((K, 7)) for side in SIDES}
        self.force = {side: np.zeros((K, 3)) for side in SIDES}
        self.moment = {side: np.zeros((K, 2)) for side in SIDES}  # sum of p_xy * f_z
        self.tilt = np.empty(K)
        self.foot_contact_steps = 0
        self._wrench = np.zeros(6)
        self._qs = np.empty(4)
        self._geom_side = {sim.foot_geoms[side]: side for side in SIDES}
        self.fall_time: Optional[float] = None
        self.fall_reason = ""
        self.z0 = math.nan

    def record(self, d, k: int) -> None:
        import mujoco

        sim = self.sim
        self.time[k] = d.time + self.t0
        self.waist[k, 0:3] = d.xpos[sim.root_body]
        qw = d.xquat[sim.root_body]
        self.waist[k, 3:7] = [qw[1], qw[2], qw[3], qw[0]]
        self.tilt[k] = _tilt_deg(qw)
        for side in SIDES:
            sid = sim.sole_sites[side]
            self.soles[side][k, 0:3] = d.site_xpos[sid]
            qs = self._qs
            mujoco.mju_mat2Quat(qs, d.site_xmat[sid])
            self.soles[side][k, 3:7] = [qs[1], qs[2], qs[3], qs[0]]
        feet_touch = False
        geom_side, ground = self._geom_side, sim.ground_geoms or {sim.floor_geom}
        for c in range(d.ncon):
            con = d.contact[c]
            g1, g2 = con.geom1, con.geom2
            if g1 in geom_side and g2 in geom_side:
                feet_touch = True
                continue
            if g1 in ground:
                side = geom_side.get(g2)
            elif g2 in ground:
                side = geom_side.get(g1)
            else:
                continue
            if side is None:
                continue
            mujoco.mj_contactForce(sim.model, d, c, self._wrench)
            frame = con.frame.reshape(3, 3)  # rows: normal, tangents (world)
            f = frame.T @ self._wrench[0:3]  # force on geom2 from geom1 (world)
            if g1 not in ground:  # force on the foot is from the ground
                f = -f
            self.force[side][k] += f
            self.moment[side][k] += con.pos[0:2] * f[2]
        if feet_touch:
            self.foot_contact_steps += 1

    def check_fall(self, k: int) -> bool:
        """True at the first step where the fall criterion holds (the reason is kept)."""
        s = self.sim.settings
        if self.fall_time is not None:
            return False
        if self.waist[k, 2] < s.fall_height_ratio * self.z0:
            self.fall_reason = (f"waist height {self.waist[k, 2]:.3f} m < {s.fall_height_ratio} x "
                                f"{self.z0:.3f} m")
        elif self.tilt[k] > s.fall_tilt_deg:
            self.fall_reason = f"waist tilt {self.tilt[k]:.1f} deg > {s.fall_tilt_deg} deg"
        else:
            return False
        self.fall_time = float(self.time[k])
        return True

    def result(self, traj: RunTrajectory, n: int) -> SimulationResult:
        """The first n steps, measured against the planned trajectory ``traj``."""
        sim, s = self.sim, self.sim.settings
        time, waist, tilt = self.time[:n], self.waist[:n], self.tilt[:n]
        soles = {side: v[:n] for side, v in self.soles.items()}
        force = {side: v[:n] for side, v in self.force.items()}
        moment = {side: v[:n] for side, v in self.moment.items()}
        t_ctrl = traj.t
        cop = {}
        for side in SIDES:
            fz = force[side][:, 2]
            with np.errstate(invalid="ignore", divide="ignore"):
                cop[side] = np.where((fz > 1e-6)[:, None], moment[side] / fz[:, None], np.nan)
        fz_all = force["left"][:, 2] + force["right"][:, 2]
        mom_all = moment["left"] + moment["right"]
        with np.errstate(invalid="ignore", divide="ignore"):
            zmp = np.where((fz_all > 1e-6)[:, None], mom_all / fz_all[:, None], np.nan)

        # ZMP at the control times that were simulated, from contact moments and forces averaged
        # over one control period (raw) and over ``zmp_filter_window`` (the low-pass of a force
        # sensor).
        dt_ctrl = float(np.median(np.diff(t_ctrl))) if len(t_ctrl) > 1 else s.timestep
        n_ctrl = int(np.searchsorted(t_ctrl, time[-1] + 1e-9, side="right"))
        control_time = t_ctrl[:n_ctrl]
        cfz = np.concatenate([[0.0], np.cumsum(fz_all)])
        cmom = np.vstack([np.zeros((1, 2)), np.cumsum(mom_all, axis=0)])

        def averaged(window: float) -> np.ndarray:
            half = max(0, int(round(window / s.timestep / 2)))
            out = np.full((n_ctrl, 2), np.nan)
            for i, tc in enumerate(control_time):
                k = int(round((tc - t_ctrl[0]) / s.timestep))
                a, b = max(0, k - half), min(n, k + half + 1)
                fzs = cfz[b] - cfz[a]
                if fzs > 1e-6:
                    out[i] = (cmom[b] - cmom[a]) / fzs
            return out

        control_zmp = averaged(dt_ctrl)
        control_zmp_filtered = averaged(s.zmp_filter_window)
        metrics = _metrics(sim, traj, time, waist, soles, force, cop, zmp, tilt, control_time,
                           control_zmp, control_zmp_filtered, self.fall_time, self.z0)
        metrics["feet_contact_time"] = self.foot_contact_steps * s.timestep
        return SimulationResult(
            stayed_up=self.fall_time is None, fall_time=self.fall_time,
            fall_reason=self.fall_reason, simulated_time=float(time[-1] - time[0]),
            metrics=metrics, settings=asdict(s), time=time, waist=waist, soles=soles,
            foot_force=force, foot_cop=cop, zmp=zmp, tilt_deg=tilt, control_time=control_time,
            control_zmp=control_zmp, control_zmp_filtered=control_zmp_filtered)


def initial_state(sim: SimulationModel, d, waist_xyzw: np.ndarray, q: np.ndarray) -> None:
    """Puts the robot at a waist pose (x y z qx qy qz qw) and leg joint angles, at rest."""
    import mujoco

    d.qpos[0:3] = waist_xyzw[0:3]
    d.qpos[3:7] = _quat_wxyz(waist_xyzw[3:7])
    d.qpos[sim.qpos_index] = q
    d.qvel[:] = 0.0
    mujoco.mj_forward(sim.model, d)


def simulate_trajectory(sim: SimulationModel, traj: RunTrajectory,
                        duration: Optional[float] = None) -> SimulationResult:
    """Plays ``traj`` (q, qdot references; the first waist pose and q as the initial state) on
    ``sim`` and measures what happened (see the module doc)."""
    import mujoco

    s = sim.settings
    m = sim.model
    d = mujoco.MjData(m)
    t_ctrl = traj.t
    t_end = float(t_ctrl[-1]) if duration is None else min(float(duration), float(t_ctrl[-1]))
    steps = int(round((t_end - t_ctrl[0]) / s.timestep))

    initial_state(sim, d, traj.waist[0], traj.q[0])
    ratio = s.kd / s.kp
    K = steps + 1
    log = PhysicsLog(sim, steps, t_ctrl[0])
    log.z0 = float(traj.waist[0, 2])
    stop_at = K
    log.record(d, 0)
    for k in range(1, K):
        t = t_ctrl[0] + k * s.timestep
        # Reference at the end of this step (the servo tracks the target it is heading for).
        qref = np.array([np.interp(t, t_ctrl, traj.q[:, j]) for j in range(traj.q.shape[1])])
        vref = np.array([np.interp(t, t_ctrl, traj.qdot[:, j]) for j in range(traj.q.shape[1])])
        d.ctrl[sim.actuator_index] = qref + ratio * vref
        mujoco.mj_step(m, d)
        log.record(d, k)
        if log.check_fall(k):
            stop_at = min(K, k + 1 + int(round(s.after_fall / s.timestep)))
        if k + 1 >= stop_at:
            break
    return log.result(traj, stop_at)


def _stance_intervals(support: List[str], side: str) -> List[Tuple[int, int]]:
    """[start, end) control indices over which the run plans ``side`` to stand."""
    standing = [sp in (side, "double") for sp in support]
    out, start = [], None
    for i, st in enumerate(standing + [False]):
        if st and start is None:
            start = i
        elif not st and start is not None:
            out.append((start, i))
            start = None
    return out


def _metrics(sim, traj, time, waist, soles, force, cop, zmp, tilt, control_time, control_zmp,
             control_zmp_filtered, fall_time, z0) -> Dict[str, Any]:
    s = sim.settings
    n_ctrl = len(control_time)
    # Only up to the fall: after it the comparison says nothing about the plan.
    valid_ctrl = n_ctrl if fall_time is None else int(np.searchsorted(control_time, fall_time))
    valid_k = len(time) if fall_time is None else int(np.searchsorted(time, fall_time))
    valid_k = max(valid_k, 1)
    zmp_err = np.linalg.norm(control_zmp[:valid_ctrl] - traj.zmp[:valid_ctrl], axis=1)
    zmp_ref_err = np.linalg.norm(control_zmp[:valid_ctrl] - traj.zmp_ref[:valid_ctrl], axis=1)
    zmp_filt_err = np.linalg.norm(control_zmp_filtered[:valid_ctrl] - traj.zmp[:valid_ctrl], axis=1)
    # Away from support changes: where the planned and the real contact switch are not at the
    # same instant the ZMP jumps between the feet and the difference says little about tracking.
    sup = traj.support[:valid_ctrl]
    change_t = [traj.t[i] for i in range(1, len(sup)) if sup[i] != sup[i - 1]]
    steady = np.ones(valid_ctrl, dtype=bool)
    for tc in change_t:
        steady &= np.abs(control_time[:valid_ctrl] - tc) > s.transition_window

    planned_waist = np.column_stack([np.interp(time, traj.t, traj.waist[:, i]) for i in range(3)])
    drift = np.linalg.norm(waist[:, 0:3] - planned_waist, axis=1)
    drift_xy = np.linalg.norm(waist[:, 0:2] - planned_waist[:, 0:2], axis=1)

    # Slip: horizontal motion of a sole over each interval the run plans it to stand on, measured
    # from a control period after the interval starts (touch-down settling) to its end.
    slip = {side: 0.0 for side in SIDES}
    slip_yaw = {side: 0.0 for side in SIDES}
    settle = 0.02
    for side in SIDES:
        for a, b in _stance_intervals(traj.support[:valid_ctrl], side):
            ta, tb = traj.t[a] + (settle if a > 0 else 0.0), traj.t[b - 1]
            ka = int(np.searchsorted(time, ta))
            kb = min(int(np.searchsorted(time, tb)), valid_k - 1)
            if kb <= ka:
                continue
            p = soles[side][ka:kb + 1, 0:2]
            slip[side] = max(slip[side], float(np.max(np.linalg.norm(p - p[0], axis=1))))
            yaws = np.array([_yaw(_quat_wxyz(qq)) for qq in soles[side][ka:kb + 1:10, 3:7]])
            dy = np.abs(np.angle(np.exp(1j * (yaws - yaws[0]))))
            slip_yaw[side] = max(slip_yaw[side], math.degrees(float(np.max(dy))))

    # Margin of the measured ZMP inside the support polygon of the feet in contact (simulated
    # sole poses), per control time: where it reaches 0 the feet start to rotate about an edge.
    margins = np.full(valid_ctrl, np.nan)
    for i in range(valid_ctrl):
        k = min(int(round((control_time[i] - traj.t[0]) / s.timestep)), len(time) - 1)
        corners = []
        for side in SIDES:
            if force[side][k, 2] > 0.02 * sim.mass * 9.81:
                R = _rotation_xyzw(soles[side][k, 3:7])
                for c in sim.sole_polygons.get(side, sim.sole_polygon):
                    corners.append((soles[side][k, 0:3] + R @ np.array([c[0], c[1], 0.0]))[0:2])
        if corners and np.all(np.isfinite(control_zmp[i])):
            margins[i] = _signed_margin(control_zmp[i], convex_hull_2d(np.array(corners)))
    finite = np.isfinite(margins)
    min_margin_i = int(np.nanargmin(margins)) if finite.any() else None

    end_planned = traj.waist[min(valid_ctrl, n_ctrl) - 1] if valid_ctrl > 0 else traj.waist[0]
    return {
        "mass": sim.mass,
        "initial_waist_height": z0,
        "min_waist_height_ratio": float(np.min(waist[:valid_k, 2]) / z0),
        "max_tilt_deg": float(np.max(tilt[:valid_k])),
        "max_tilt_time": float(time[int(np.argmax(tilt[:valid_k]))]),
        "final_waist_drift": float(drift[valid_k - 1]),
        "final_waist_drift_xy": float(drift_xy[valid_k - 1]),
        "max_waist_drift": float(np.max(drift[:valid_k])),
        "final_waist_planned": [float(v) for v in end_planned[0:3]],
        "final_waist_simulated": [float(v) for v in waist[valid_k - 1, 0:3]],
        "zmp_error": _error_stats(zmp_err),
        "zmp_ref_error": _error_stats(zmp_ref_err),
        "zmp_error_filtered": _error_stats(zmp_filt_err),
        "zmp_error_steady": _error_stats(zmp_err[steady]),
        "zmp_error_filtered_steady": _error_stats(zmp_filt_err[steady]),
        "zmp_on_sole_edge_time": float(np.sum(margins[finite] < s.edge_tolerance)
                                       * (np.median(np.diff(control_time))
                                          if len(control_time) > 1 else 0.0)),
        "zmp_error_max_time": (float(control_time[int(np.nanargmax(zmp_err))])
                               if np.isfinite(zmp_err).any() else None),
        "min_zmp_margin": float(margins[min_margin_i]) if min_margin_i is not None else None,
        "min_zmp_margin_time": (float(control_time[min_margin_i])
                                if min_margin_i is not None else None),
        "slip": slip,
        "slip_yaw_deg": slip_yaw,
        "max_slip": max(slip.values()),
        "max_normal_force": {side: float(np.max(force[side][:valid_k, 2])) for side in SIDES},
    }


def _rotation_xyzw(q: np.ndarray) -> np.ndarray:
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def hold_first_sample(traj: RunTrajectory, duration: float) -> RunTrajectory:
    """``traj``'s first sample held for ``duration`` [s] (standing still in the initial posture)."""
    dt = float(traj.t[1] - traj.t[0]) if len(traj.t) > 1 else 0.005
    n = int(round(duration / dt)) + 1

    def rep(a: np.ndarray) -> np.ndarray:
        return np.repeat(a[:1], n, axis=0)

    return RunTrajectory(
        t=traj.t[0] + dt * np.arange(n), q=rep(traj.q), qdot=np.zeros((n, traj.q.shape[1])),
        waist=rep(traj.waist), soles={k: rep(v) for k, v in traj.soles.items()},
        support=["double"] * n, zmp=rep(traj.zmp), zmp_ref=rep(traj.zmp_ref),
        joint_names=traj.joint_names, urdf=traj.urdf, sole_frames=traj.sole_frames,
        sole_polygon=traj.sole_polygon, root_link=traj.root_link,
        sole_polygons=traj.sole_polygons, locked_joints=traj.locked_joints)


#: Sole width over stance width of the robot the defaults were fixed on (hrp2like: soles 0.138 m
#: wide, 0.19 m apart in its stance).
REFERENCE_SOLE_TO_STANCE = 0.138 / 0.19


def robot_scaling(traj: RunTrajectory) -> float:
    """The robot's factor r = min(1, (w / S) / (w / S)_hrp2like): w the narrowest sole's width,
    S the distance between the sole frames in the run's start stance.

    Open loop, the stance sole rolls on its contact as the centre of pressure moves and lowers the
    swing sole S away by the roll times S; the room for the centre of pressure is the sole width.
    Where w / S is smaller than hrp2like's the defaults let a swing sole touch down early (G1,
    docs/simulation.md); :func:`settings_for_robot` stiffens contact and servos by r."""
    polys = [traj.sole_polygons.get(side, traj.sole_polygon) for side in SIDES]
    w = min(float(np.ptp(np.asarray(P, dtype=float)[:, 1])) for P in polys)
    S = float(np.hypot(*(traj.soles["left"][0, 0:2] - traj.soles["right"][0, 0:2])))
    if not (w > 0 and S > 0):
        return 1.0
    return min(1.0, (w / S) / REFERENCE_SOLE_TO_STANCE)


def settings_for_robot(traj: RunTrajectory,
                       base: Optional[SimulationSettings] = None) -> SimulationSettings:
    """``base`` (default :class:`SimulationSettings`) scaled to the run's robot by
    r = :func:`robot_scaling`: servo gains kp / r, kd / r (servo compliance x r) and contact time
    constant x r (at least 2 physics steps). r = 1 (no change) on hrp2like and Talos; G1: 0.44."""
    s = SimulationSettings(**asdict(base)) if base else SimulationSettings()
    r = robot_scaling(traj) / s.robot_scaling  # never scaled twice
    s.robot_scaling = s.robot_scaling * r
    s.kp /= r
    s.kd /= r
    s.contact_timeconst = max(s.contact_timeconst * r, 2.0 * s.timestep)
    return s


def simulate_run(run_dir: str, duration: Optional[float] = None, kp: Optional[float] = None,
                 kd: Optional[float] = None,
                 settings: Optional[SimulationSettings] = None) -> SimulationResult:
    """Builds the model of the run's robot and plays its trajectory.csv open loop.

    ``duration`` [s] cuts the playback short. Without ``settings``, the defaults scaled to the
    robot (:func:`settings_for_robot`: kp = 1e5, kd = 1e3, contact time constant 5 ms on hrp2like
    and Talos); ``settings`` given are used as they are. ``kp`` [N m/rad] and ``kd``
    [N m s/rad], when given, replace the servo gains.
    """
    traj = load_run_trajectory(run_dir)
    settings = SimulationSettings(**asdict(settings)) if settings else settings_for_robot(traj)
    if kp is not None:
        settings.kp = float(kp)
    if kd is not None:
        settings.kd = float(kd)
    sim = build_model(traj.urdf, traj.joint_names, traj.sole_frames, traj.sole_polygon,
                      traj.root_link, settings, sole_polygons=traj.sole_polygons,
                      locked_joints=traj.locked_joints)
    return simulate_trajectory(sim, traj, duration)
