"""``legmotion robot fit``: a complete robot config proposed from a URDF and its meshes.

What is fitted, in order (``docs/robots.md`` walks through it on Unitree G1):

1. **Legs.** The two lowest leaf joints of the kinematic tree at the zero posture, one on each
   side (y > 0 left), each with the chain of revolute joints from the root: six per leg. Roles
   come from each joint's axis in the world frame at the zero posture: the z-axis joint is the
   hip yaw, the first and last x-axis joints hip and ankle roll, the three y-axis joints hip
   pitch, knee and ankle pitch in chain order, whatever the chain order of the robot.
2. **Soles** (:mod:`legmotion.robots.sole_fit`): the foot link (the child of the last joint) and
   its lowest flat face give a sole frame (parent link + offset, or an existing frame of the URDF
   within 3 mm and 2 degrees of it) and the foot's own polygon.
3. **Spheres** (:mod:`legmotion.robots.sphere_fit`): at most ``spheres_per_link`` spheres on each
   shank (the knee's child link) and each foot, the foot's kept inside its sole seen from above.
4. **Half-sitting**: hip yaw 0, hip roll 0 unless the stance must widen (below); hip pitch, knee,
   ankle pitch and ankle roll solved
   (Levenberg-Marquardt) so that each sole is flat, the root link stands ``waist_height`` above
   the ground, and each sole polygon's centre is under the whole-body COM in x. Default height:
   the legs shortened by ``leg_shortening`` (12 %) of their hip-ankle length, which bends the
   knees by about 56 degrees (Talos' SRDF half-sitting: 49 degrees), or less (down to 6 %) when
   hip, knee or ankle pitch would come closer than 25 degrees to a limit (G1's ankle pitch stops
   at -50 degrees: 9 %, knees 49 degrees); a nearly straight knee leaves no reach for long steps,
   an ankle near its limit none for the rear leg of a long step. The stance is widened (both hip
   rolls turned out in 0.25 degree steps, the ankles rolled back to flat soles) until the two
   legs' shank and foot meshes are d_s + 1 cm + 2 x 1 cm apart, room for spheres that hold the
   meshes and keep d_s + 1 cm (Talos' knee meshes are 2.8 cm apart in its SRDF stance).
5. **Locked joints**: every joint that is not a leg joint, at 0.

The result is a YAML config in the format of ``docs/robot-config.md`` plus a fit report
(sphere quality per link, soles, half-sitting facts, warnings).
"""
from __future__ import annotations

import math
import os
import re
import sysconfig
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np

from legmotion.robots.urdf_geometry import (RobotFitError, UrdfTree, link_mesh, load_urdf_tree)

__all__ = ["FitSettings", "FitResult", "RobotFitError", "fit_robot", "config_yaml", "LEG_ROLES",
           "write_fitted_config"]

LEG_ROLES = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
_SIDES = ("right", "left")
_PREFIX = {"right": "r", "left": "l"}


@dataclass
class FitSettings:
    waist_height: Optional[float] = None  # [m] root link above the ground; None: from leg length
    spheres_per_link: int = 4
    leg_shortening: float = 0.12  # default half-sitting: hip-ankle height = (1 - this) x length
    min_pitch_room_deg: float = 25.0  # ...reduced (to 6 % at least) until hip, knee and ankle pitch
    # keep this much from their limits (G1's ankle pitch stops at -50 deg)
    sample_spacing: float = 0.005  # [m]
    slack: float = 0.009  # [m] sphere inflation the fit allows (stated bound: 10 mm; Talos shanks: at
    # 8 mm their union is 1.99x the hull, at 9 mm 1.95x)
    safety_distance: float = 0.03  # d_s [m]: the stance must keep d_s + 1 cm between spheres
    max_stance_roll_deg: float = 6.0  # the hip rolls turn out at most this far to widen the stance
    name: Optional[str] = None

    def validate(self) -> None:
        if self.waist_height is not None and not (0.05 < float(self.waist_height) < 5.0):
            raise ValueError(f"waist_height: must be in (0.05, 5) m, got {self.waist_height}")
        if not isinstance(self.spheres_per_link, int) or not (1 <= self.spheres_per_link <= 4):
            raise ValueError(f"spheres_per_link: must be 1 to 4, got {self.spheres_per_link!r}")
        if not (0.0 < self.leg_shortening < 0.5):
            raise ValueError(f"leg_shortening: must be in (0, 0.5), got {self.leg_shortening}")


@dataclass
class FitResult:
    config: dict
    report: dict
    urdf_path: str
    warnings: List[str] = field(default_factory=list)


# ---------------------------------------------------------------------------------------------
# Kinematics (Pinocchio, the root link at the origin)


class _Kin:
    """The URDF on a free flyer left at the identity: the root link at the world origin, and
    its own mass in the COM (a fixed-base model lumps the root link into the universe, which
    ``centerOfMass`` leaves out)."""

    def __init__(self, urdf: str):
        import pinocchio as pin

        self.pin = pin
        self.model = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer())
        self.data = self.model.createData()

    def q_of(self, values: Dict[str, float]) -> np.ndarray:
        q = self.pin.neutral(self.model)
        for name, v in values.items():
            j = self.model.getJointId(name)
            q[self.model.joints[j].idx_q] = v
        return q

    def fk(self, values: Dict[str, float]):
        q = self.q_of(values)
        self.pin.forwardKinematics(self.model, self.data, q)
        self.pin.updateFramePlacements(self.model, self.data)
        return q

    def joint_pose(self, name: str) -> np.ndarray:
        return self.data.oMi[self.model.getJointId(name)].homogeneous

    def link_pose(self, link: str) -> np.ndarray:
        return self.data.oMf[self.model.getFrameId(link)].homogeneous

    def com(self, values: Dict[str, float]) -> np.ndarray:
        q = self.q_of(values)
        return np.asarray(self.pin.centerOfMass(self.model, self.data, q))


def _dominant_axis(v: np.ndarray) -> str:
    return "xyz"[int(np.argmax(np.abs(v)))]


def _find_legs(tree: UrdfTree, kin: _Kin) -> Dict[str, dict]:
    model = kin.model
    kin.fk({})
    children = {i: [] for i in range(model.njoints)}
    for i in range(2, model.njoints):  # joint 1 is the free flyer
        children[model.parents[i]].append(i)
    leaves = [i for i in range(2, model.njoints) if not children[i]]
    cand = {}
    for i in leaves:
        p = kin.data.oMi[i].translation
        side = "left" if p[1] > 0 else "right"
        if side not in cand or p[2] < cand[side][1]:
            cand[side] = (i, float(p[2]))
    if set(cand) != {"left", "right"}:
        raise RobotFitError("legs: found no pair of lowest leaf joints on both sides (y > 0, y < 0)")
    legs = {}
    for side, (leaf, _) in cand.items():
        chain, j = [], leaf
        while j > 1:
            chain.append(model.names[j])
            j = model.parents[j]
        chain.reverse()
        revolute = [n for n in chain if tree.joints[n].type in ("revolute", "continuous")]
        if len(revolute) != 6:
            raise RobotFitError(f"legs.{side}: the chain to {model.names[leaf]} has {len(revolute)} "
                                f"revolute joints ({', '.join(revolute)}): expected 6")
        axes = {}
        for n in revolute:
            R = kin.joint_pose(n)[:3, :3]
            axes[n] = _dominant_axis(R @ tree.joints[n].axis)
        by = {a: [n for n in revolute if axes[n] == a] for a in "xyz"}
        if len(by["z"]) != 1 or len(by["x"]) != 2 or len(by["y"]) != 3:
            raise RobotFitError(f"legs.{side}: joint axes {', '.join(f'{n}:{axes[n]}' for n in revolute)}; "
                                "expected 1 yaw (z), 2 roll (x) and 3 pitch (y) joints")
        roles = {"hip_yaw": by["z"][0], "hip_roll": by["x"][0], "ankle_roll": by["x"][1],
                 "hip_pitch": by["y"][0], "knee": by["y"][1], "ankle_pitch": by["y"][2]}
        last = revolute[-1]
        legs[side] = {"roles": roles, "chain": revolute, "foot_link": tree.joints[last].child,
                      "shank_link": tree.joints[roles["knee"]].child, "last_joint": last}
    return legs


# ---------------------------------------------------------------------------------------------
# Soles and spheres


def _existing_sole_frame(tree: UrdfTree, foot: str, T_sole: np.ndarray) -> Optional[Tuple[str, np.ndarray]]:
    for name, T in tree.rigid_group(foot)[1:]:
        dp = np.linalg.norm(T[:3, 3] - T_sole[:3, 3])
        cosang = (np.trace(T[:3, :3].T @ T_sole[:3, :3]) - 1.0) / 2.0
        if dp <= 0.003 and math.degrees(math.acos(max(-1.0, min(1.0, cosang)))) <= 2.0:
            return name, T
    return None


def _rpy(R: np.ndarray) -> List[float]:
    """URDF roll-pitch-yaw of a rotation matrix (R = Rz Ry Rx)."""
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    if abs(math.cos(pitch)) < 1e-9:
        return [0.0, pitch, math.atan2(-R[0, 1], R[1, 1])]
    return [math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])]


def _polygon_centre(poly) -> np.ndarray:
    P = np.asarray(poly, dtype=float)
    x, y = P[:, 0], P[:, 1]
    xn, yn = np.roll(x, -1), np.roll(y, -1)
    cr = x * yn - xn * y
    a = cr.sum() / 2.0
    return np.array([((x + xn) * cr).sum() / (6 * a), ((y + yn) * cr).sum() / (6 * a)])


# ---------------------------------------------------------------------------------------------
# Half-sitting


def _solve_half_sitting(kin: _Kin, legs: dict, soles: dict, H: float,
                        hip_roll: float = 0.0) -> Dict[str, float]:
    """Leg joint angles: soles flat, root H above them, each sole centre under the COM in x;
    each hip roll turned ``hip_roll`` [rad] outward (the stance widened; the ankle rolls back)."""
    fixed = {}
    if hip_roll:
        for side in _SIDES:
            r = legs[side]["roles"]
            kin.fk({})
            a0 = kin.joint_pose(r["ankle_pitch"])[1, 3]
            kin.fk({r["hip_roll"]: 0.01})
            out = (kin.joint_pose(r["ankle_pitch"])[1, 3] - a0) * (1.0 if side == "left" else -1.0)
            fixed[r["hip_roll"]] = hip_roll if out > 0 else -hip_roll
    names = []
    for side in _SIDES:
        r = legs[side]["roles"]
        names += [r["hip_pitch"], r["knee"], r["ankle_pitch"], r["ankle_roll"]]
    # signs: a bent knee moves the ankle back; the hip then moves the knee forward
    kin.fk({})
    x = np.zeros(8)
    theta = 2.0 * math.acos(0.88)
    for k, side in enumerate(_SIDES):
        r = legs[side]["roles"]
        a0 = kin.joint_pose(r["ankle_pitch"])[0, 3]
        kin.fk({r["knee"]: 0.1})
        sk = -1.0 if kin.joint_pose(r["ankle_pitch"])[0, 3] > a0 else 1.0
        kin.fk({})
        k0 = kin.joint_pose(r["knee"])[0, 3]
        kin.fk({r["hip_pitch"]: 0.1})
        sh = 1.0 if kin.joint_pose(r["knee"])[0, 3] > k0 else -1.0
        kin.fk({})
        x[4 * k:4 * k + 4] = [sh * theta / 2, sk * theta, 0.0, 0.0]
        legs[side]["knee_sign"] = sk

    def residual(x):
        vals = dict(fixed)
        vals.update(zip(names, x))
        kin.fk(vals)
        com = kin.com(vals)
        kin.fk(vals)
        res = []
        for side in _SIDES:
            T = kin.link_pose(legs[side]["foot_link"]) @ soles[side]["sole_in_link"]
            c = T[:3, :3] @ np.r_[soles[side]["centre"], 0.0] + T[:3, 3]
            res += [T[0, 2], T[1, 2], T[2, 3] + H, c[0] - com[0]]
        return np.array(res)

    lam = 1e-3
    f = residual(x)
    for _ in range(100):
        if np.linalg.norm(f) < 1e-10:
            break
        J = np.zeros((8, 8))
        for i in range(8):
            dx = np.zeros(8)
            dx[i] = 1e-6
            J[:, i] = (residual(x + dx) - f) / 1e-6
        step = np.linalg.solve(J.T @ J + lam * np.eye(8), -J.T @ f)
        fn = residual(x + step)
        if np.linalg.norm(fn) < np.linalg.norm(f):
            x, f, lam = x + step, fn, max(lam / 3, 1e-9)
        else:
            lam *= 10
    if np.linalg.norm(f) > 1e-6:
        raise RobotFitError(f"half_sitting: no posture puts the root link {H:.3f} m above flat soles "
                            f"(residual {np.linalg.norm(f):.2e}); try another --waist-height")
    vals = {n: 0.0 for side in _SIDES for n in legs[side]["chain"]}
    vals.update(fixed)
    vals.update(dict(zip(names, x)))
    return vals


def _leg_mesh_gap(kin: _Kin, legs: dict, clouds: Dict[Tuple[str, str], np.ndarray], hs: Dict[str, float]) -> float:
    """Smallest distance [m] between the left and the right leg's shank and foot meshes (their
    surface samples) in the posture ``hs``."""
    from scipy.spatial import cKDTree

    kin.fk(hs)
    W = {}
    for side in _SIDES:
        pts = []
        for (s, link), P in clouds.items():
            if s == side:
                T = kin.link_pose(link)
                pts.append(P @ T[:3, :3].T + T[:3, 3])
        W[side] = np.vstack(pts)
    return float(cKDTree(W["left"]).query(W["right"])[0].min())


# ---------------------------------------------------------------------------------------------
# The fit


def _urdf_reference(urdf: str, out_dir: Optional[str]) -> str:
    share = (Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share").resolve()
    p = Path(urdf).resolve()
    try:
        return "cmeel://" + str(p.relative_to(share))
    except ValueError:
        pass
    if out_dir is not None:
        try:
            return os.path.relpath(p, Path(out_dir).resolve())
        except ValueError:
            pass
    return str(p)


def fit_robot(urdf: str, settings: FitSettings = FitSettings(), out_dir: Optional[str] = None) -> FitResult:
    """Fits a config to ``urdf`` (see the module doc); ``out_dir`` is where the config will be
    written (the URDF path is written relative to it, or as ``cmeel://``)."""
    from legmotion.robots.sole_fit import fit_sole
    from legmotion.robots.sphere_fit import (Footprint, SphereFitSettings, fit_spheres, sphere_quality,
                                             surface_samples)

    settings.validate()
    tree = load_urdf_tree(urdf)
    kin = _Kin(tree.path)
    legs = _find_legs(tree, kin)
    warnings: List[str] = []
    kin.fk({})

    soles, spheres_cfg, quality, foot_meshes = {}, [], {}, {}
    sfs = SphereFitSettings(spheres=settings.spheres_per_link, sample_spacing=settings.sample_spacing,
                            slack=settings.slack)
    for side in _SIDES:
        foot = legs[side]["foot_link"]
        lm = link_mesh(tree, foot)
        R = kin.link_pose(foot)[:3, :3]
        sf = fit_sole(np.asarray(lm.mesh.convex_hull.vertices), R.T @ np.array([0, 0, -1.0]),
                      R.T @ np.array([1.0, 0, 0]))
        existing = _existing_sole_frame(tree, foot, sf.sole_in_link)
        entry = {"sole_in_link": sf.sole_in_link, "polygon": sf.polygon, "mesh_source": lm.source,
                 "face_area": sf.face_area, "tilt_deg": sf.tilt_deg}
        if existing is not None:  # express the polygon in the URDF's own sole frame
            name, T = existing
            M = np.linalg.inv(T) @ sf.sole_in_link
            P = np.array([(M @ np.r_[p, 0.0, 1.0])[:2] for p in sf.polygon])
            entry.update(frame=name, offset=None, sole_in_link=T, polygon=np.round(P, 4).tolist())
        else:
            name = f"{side}_sole"
            while name in tree.links:
                name += "_fit"
            entry.update(frame=name, offset={"parent": foot,
                                             "xyz": [round(float(v), 5) for v in sf.sole_in_link[:3, 3]],
                                             "rpy": [round(float(v), 6) for v in _rpy(sf.sole_in_link[:3, :3])]})
        entry["centre"] = _polygon_centre(entry["polygon"])
        soles[side] = entry

        foot_meshes[side] = lm

    # half-sitting
    kin.fk({})
    hip = {s: kin.joint_pose(legs[s]["roles"]["hip_pitch"])[:3, 3] for s in _SIDES}
    ank = {s: kin.joint_pose(legs[s]["roles"]["ankle_pitch"])[:3, 3] for s in _SIDES}
    length = {s: float(np.linalg.norm(hip[s] - ank[s])) for s in _SIDES}
    ground0 = -min((kin.link_pose(legs[s]["foot_link"]) @ soles[s]["sole_in_link"])[2, 3] for s in _SIDES)
    def pitch_room(hs):  # degrees from the nearest limit of the pitch joints
        room = math.inf
        for s in _SIDES:
            for r in ("hip_pitch", "knee", "ankle_pitch"):
                j = tree.joints[legs[s]["roles"][r]]
                if j.lower is not None and j.upper is not None:
                    room = min(room, math.degrees(min(hs[j.name] - j.lower, j.upper - hs[j.name])))
        return room

    if settings.waist_height is None:
        shortening = settings.leg_shortening
        while True:
            H = ground0 - shortening * min(length.values())
            hs = _solve_half_sitting(kin, legs, soles, H)
            if pitch_room(hs) >= settings.min_pitch_room_deg or shortening <= 0.06 + 1e-9:
                break
            shortening -= 0.01
        H_source = f"default: legs shortened by {shortening:.0%} of their length"
        if shortening < settings.leg_shortening - 1e-9:
            H_source += f", less than {settings.leg_shortening:.0%} to keep the pitch joints " \
                        f"{settings.min_pitch_room_deg:.0f} deg from their limits"
    else:
        H = float(settings.waist_height)
        H_source = "asked (--waist-height)"
        if H >= ground0 - 0.01:
            raise RobotFitError(f"half_sitting: the waist height {H:.3f} m leaves the knees straight "
                                f"(straight legs: {ground0:.3f} m)")
        hs = _solve_half_sitting(kin, legs, soles, H)
    # Stance: the standing legs' meshes must leave room for spheres that hold them (up to 1 cm
    # outside each mesh) and keep d_s + 1 cm (Talos' knees are 2.8 cm apart in its own stance):
    # the hip rolls turn outward (ankle rolls back to flat soles) in 0.25 degree steps until the
    # meshes are d_s + 1 cm + 2 x 1 cm apart, at most max_stance_roll_deg.
    clouds = {}
    for side in _SIDES:
        for link in (legs[side]["shank_link"], legs[side]["foot_link"]):
            mesh = (foot_meshes[side] if link == legs[side]["foot_link"] else link_mesh(tree, link)).mesh
            clouds[(side, link)] = surface_samples(mesh, 0.01)
    target_gap = settings.safety_distance + 0.01 + 2 * 0.01
    gap0 = gap = _leg_mesh_gap(kin, legs, clouds, hs)
    roll = 0.0
    while gap < target_gap and roll < settings.max_stance_roll_deg - 1e-9:
        roll += 0.25
        hs = _solve_half_sitting(kin, legs, soles, H, math.radians(roll))
        gap = _leg_mesh_gap(kin, legs, clouds, hs)
    if gap < target_gap:
        warnings.append(f"half-sitting: the legs' meshes are {gap:.3f} m apart, less than d_s + 3 cm = "
                        f"{target_gap:.3f} m, even with the hip rolls {roll:.2f} deg out")
    if pitch_room(hs) < 10.0:
        warnings.append(f"half-sitting is {pitch_room(hs):.1f} deg from a pitch joint limit")
    kin.fk(hs)
    com = kin.com(hs)
    kin.fk(hs)
    facts = {"waist_height": H, "waist_height_source": H_source, "straight_leg_waist_height": ground0,
             "com_height": float(com[2] + H), "hip_roll_out_deg": roll, "leg_mesh_gap": gap,
             "leg_mesh_gap_hip_roll_0": gap0}
    for s in _SIDES:
        r = legs[s]["roles"]
        d = float(np.linalg.norm(kin.joint_pose(r["hip_pitch"])[:3, 3] - kin.joint_pose(r["ankle_pitch"])[:3, 3]))
        facts[f"{s}_knee_deg"] = math.degrees(abs(hs[r["knee"]]))
        facts[f"{s}_leg_length_margin"] = 1.0 - d / length[s]
    # spheres, with the half-sitting stance known: each leg's spheres stay (d_s + 1 cm) / 2 on its
    # own side of the plane midway between the soles
    kin.fk(hs)
    y_mid = 0.5 * sum(kin.link_pose(legs[s]["foot_link"])[1, 3] for s in _SIDES)
    h = 0.5 * (settings.safety_distance + 0.01)
    for side in _SIDES:
        foot = legs[side]["foot_link"]
        entry = soles[side]
        lm = foot_meshes[side]
        sigma = 1.0 if side == "left" else -1.0
        for kind, link in (("shank", legs[side]["shank_link"]), ("foot", foot)):
            lmk = lm if link == foot else link_mesh(tree, link)
            P = surface_samples(lmk.mesh, settings.sample_spacing)
            fp = Footprint(entry["sole_in_link"], entry["polygon"]) if kind == "foot" else None
            axis = entry["sole_in_link"][:3, 0] if kind == "foot" else None
            T = kin.link_pose(link)
            half = [(sigma * T[1, :3], sigma * (T[1, 3] - y_mid) - h)]
            sp = fit_spheres(P, sfs, axis=axis, footprint=fp, half_spaces=half)
            q = sphere_quality(P, sp, float(lmk.mesh.convex_hull.volume), footprint=fp)
            q.update(link=link, mesh_source=lmk.source, mesh_files=[os.path.basename(f) for f in lmk.files])
            quality[f"{side}_{kind}"] = q
            for k, s in enumerate(sp):
                spheres_cfg.append({"name": f"{_PREFIX[side]}_{kind}_{k}", "link": link,
                                    "center": [round(float(v), 4) for v in s.center],
                                    "radius": round(float(s.radius), 4)})

    # stance distances between left and right spheres (each sphere's leg: the leg of its link)
    W = {}
    leg_of = {legs[s][k]: s for s in _SIDES for k in ("shank_link", "foot_link")}
    for sp in spheres_cfg:
        T = kin.link_pose(sp["link"])
        W[sp["name"]] = (T[:3, :3] @ np.array(sp["center"]) + T[:3, 3], sp["radius"], leg_of[sp["link"]])
    lefts = [n for n in W if W[n][2] == "left"]
    rights = [n for n in W if W[n][2] == "right"]
    dmin = min(np.linalg.norm(W[a][0] - W[b][0]) - W[a][1] - W[b][1] for a in lefts for b in rights)
    facts["stance_min_sphere_distance"] = float(dmin)
    if dmin < settings.safety_distance + 0.01:
        warnings.append(f"in the half-sitting stance two spheres are {dmin:.3f} m apart, less than "
                        f"d_s + 1 cm = {settings.safety_distance + 0.01:.3f} m")
    for key, q in quality.items():
        if key.endswith("shank") and q["coverage_error"] > 0.010 + 1e-9:
            warnings.append(f"{key}: spheres need {q['coverage_error'] * 1000:.1f} mm of inflation to "
                            "hold the mesh (bound 10 mm)")
        elif key.endswith("foot") and q["coverage_error"] > 0.010 + 1e-9:
            warnings.append(f"{key}: spheres need {q['coverage_error'] * 1000:.1f} mm of inflation to "
                            f"hold the mesh (bound 10 mm; {q['coverage_error_inside_edges'] * 1000:.1f} mm "
                            "farther than 1 cm from the sole outline): the spheres stay inside the sole "
                            f"seen from above, {q['sole_edge_uncovered']:.0%} of the samples at the sole "
                            "edges are outside them")
        if q["volume_ratio"] > 2.0:
            warnings.append(f"{key}: sphere union volume {q['volume_ratio']:.2f}x the convex hull (bound 2x)")

    leg_joints = {n for s in _SIDES for n in legs[s]["chain"]}
    locked = {kin.model.names[i]: 0.0 for i in range(2, kin.model.njoints)
              if kin.model.names[i] not in leg_joints}
    name = settings.name or re.sub(r"[^A-Za-z0-9_]+", "_", tree.name).strip("_") or "robot"
    legs_cfg = {}
    for s in _SIDES:
        leg = {"joints": {r: legs[s]["roles"][r] for r in LEG_ROLES}, "sole_frame": soles[s]["frame"]}
        if soles[s]["offset"] is not None:
            leg["sole_offset"] = soles[s]["offset"]
        legs_cfg[s] = leg
    config = {
        "name": name,
        "urdf": _urdf_reference(tree.path, out_dir),
        "root_link": tree.root_link,
        "legs": legs_cfg,
        "locked_joints": locked,
        "sole_polygon": {s: soles[s]["polygon"] for s in ("left", "right")},
        "half_sitting_deg": {n: round(math.degrees(hs[n]), 4) for s in _SIDES for n in
                             [legs[s]["roles"][r] for r in LEG_ROLES]},
        "collision_spheres": spheres_cfg,
        "collision_pairs": "left_vs_right",
    }
    report = {"urdf": tree.path, "legs": {s: {k: v for k, v in legs[s].items() if k != "chain"} for s in _SIDES},
              "soles": {s: {"frame": soles[s]["frame"], "offset": soles[s]["offset"],
                            "polygon": soles[s]["polygon"], "mesh_source": soles[s]["mesh_source"],
                            "face_area": soles[s]["face_area"], "tilt_deg": soles[s]["tilt_deg"]}
                        for s in _SIDES},
              "spheres": quality, "half_sitting": facts, "warnings": warnings}
    return FitResult(config, report, tree.path, warnings)


# ---------------------------------------------------------------------------------------------
# Writing


def _num(v: float) -> str:
    s = f"{float(v) + 0.0:.6g}"  # + 0.0: no "-0"
    if s == "-0":
        s = "0"
    return s if any(c in s for c in ".e") else s + ".0"


def _list(v) -> str:
    return "[" + ", ".join(_list(x) if isinstance(x, (list, tuple)) else _num(x) for x in v) + "]"


def config_yaml(result: FitResult) -> str:
    """The config as commented YAML (the fit report's main numbers in the header)."""
    c, r = result.config, result.report
    hsf = r["half_sitting"]
    lines = [f"# Robot config of {c['name']}, proposed by `legmotion robot fit` from",
             f"# {os.path.basename(r['urdf'])} (format: docs/robot-config.md, walk-through: docs/robots.md).",
             f"# Half-sitting: waist {hsf['waist_height']:.3f} m above the soles ({hsf['waist_height_source']}),",
             f"# knees {hsf['right_knee_deg']:.1f} deg, COM {hsf['com_height']:.3f} m, leg-length margin "
             f"{hsf['right_leg_length_margin']:.1%}, stance sphere distance {hsf['stance_min_sphere_distance']:.3f} m,",
             f"# legs' meshes {hsf['leg_mesh_gap']:.3f} m apart" + (
                 f" (hip rolls {hsf['hip_roll_out_deg']:.2f} deg out: {hsf['leg_mesh_gap_hip_roll_0']:.3f} m with "
                 "the legs straight down)." if hsf["hip_roll_out_deg"] else "."),
             "# Spheres (coverage: inflation that holds every surface sample; volume: union / convex hull):"]
    for key, q in r["spheres"].items():
        extra = ""
        if "protrusion" in q:
            extra = (f", beyond the sole {max(q['protrusion'], 0.0) * 1000:.1f} mm, sole edges uncovered "
                     f"{q['sole_edge_uncovered']:.0%}")
        lines.append(f"#   {key} ({q['link']}, {q['mesh_source']} mesh): {q['spheres']} spheres, coverage "
                     f"{q['coverage_error'] * 1000:.1f} mm, volume {q['volume_ratio']:.2f}x{extra}")
    for w in result.warnings:
        lines.append(f"# WARNING: {w}")
    lines += [f"name: {c['name']}", f"urdf: \"{c['urdf']}\"", f"root_link: {c['root_link']}", "legs:"]
    for s in _SIDES:
        leg = c["legs"][s]
        lines.append(f"  {s}:")
        lines.append("    joints: {" + ", ".join(f"{k}: {v}" for k, v in leg["joints"].items()) + "}")
        lines.append(f"    sole_frame: {leg['sole_frame']}")
        if "sole_offset" in leg:
            o = leg["sole_offset"]
            lines.append(f"    sole_offset: {{parent: {o['parent']}, xyz: {_list(o['xyz'])}, rpy: {_list(o['rpy'])}}}")
    lines.append("# every joint that is not a leg joint, held at 0 [rad]")
    lines.append("locked_joints:" + ("" if c["locked_joints"] else " {}"))
    for k, v in c["locked_joints"].items():
        lines.append(f"  {k}: {_num(v)}")
    lines.append("# each foot's own outline, counter-clockwise in its sole frame [m] (lowest flat face of its mesh)")
    lines.append("sole_polygon:")
    for s in ("left", "right"):
        lines.append(f"  {s}: {_list(c['sole_polygon'][s])}")
    lines.append("half_sitting_deg:")
    for k, v in c["half_sitting_deg"].items():
        lines.append(f"  {k}: {_num(v)}")
    lines.append("collision_spheres:             # center in the link frame [m]")
    for sp in c["collision_spheres"]:
        lines.append(f"  - {{name: {sp['name']}, link: {sp['link']}, center: {_list(sp['center'])}, "
                     f"radius: {_num(sp['radius'])}}}")
    lines.append(f"collision_pairs: {c['collision_pairs']}")
    return "\n".join(lines) + "\n"


def write_fitted_config(result: FitResult, path: str) -> str:
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    tmp = p.with_name(f".{p.name}.tmp")
    tmp.write_text(config_yaml(result))
    os.replace(tmp, p)
    return str(p.resolve())


# ---------------------------------------------------------------------------------------------
# Command line (``legmotion robot fit``)


def add_fit_parser(robot_sub) -> None:
    p = robot_sub.add_parser(
        "fit", help="propose a robot config from a URDF and its meshes",
        description="Proposes a complete robot config from URDF and its collision (or visual) meshes: leg "
                    "joints by role, sole frames and per-foot polygons from the lowest flat faces of the "
                    "feet, collision spheres on shanks and feet, a half-sitting posture for the waist "
                    "height, every other joint locked. Prints the fit report (sphere quality, soles, "
                    "half-sitting). Exit 0: written; 1: written with warnings; 2: the URDF cannot be fitted.")
    p.add_argument("urdf", metavar="URDF", help="the robot's URDF (meshes by package://, file:// or relative path)")
    p.add_argument("--out", "-o", metavar="CONFIG", required=True, help="the config file to write (YAML)")
    p.add_argument("--waist-height", type=float, default=None, metavar="H",
                   help="root link height above the soles in half-sitting [m] (default: the legs shortened "
                        "by 12%% of their length, knees bent about 56 deg)")
    p.add_argument("--spheres-per-link", type=int, default=4, metavar="N", help="1 to 4 (default 4)")
    p.add_argument("--name", default=None, help="robot name in the config (default: the URDF's robot name)")


def run_fit(args) -> int:
    try:
        settings = FitSettings(waist_height=args.waist_height, spheres_per_link=args.spheres_per_link,
                               name=args.name)
        settings.validate()
    except ValueError as e:
        sys.stderr.write(f"--{str(e).split(':')[0].replace('_', '-')}:{str(e).partition(':')[2]}\n")
        return 2
    if not os.path.isfile(args.urdf):
        sys.stderr.write(f"URDF: {args.urdf} is not a file\n")
        return 2
    try:
        result = fit_robot(args.urdf, settings, out_dir=os.path.dirname(os.path.abspath(args.out)))
    except RobotFitError as e:
        sys.stderr.write(f"{e}\n")
        return 2
    path = write_fitted_config(result, args.out)
    text = config_yaml(result)
    sys.stdout.write("".join(l[2:] + "\n" for l in text.splitlines() if l.startswith("# ")
                             and not l.startswith("# every") and not l.startswith("# each")))
    sys.stdout.write(f"written to {path}\n")
    return 1 if result.warnings else 0
