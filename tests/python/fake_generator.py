"""A small pure-Python stand-in for the compiled pattern generator, for the tests of the Python
layer (scenario -> run -> files -> figures) independently of the C++ core.

It has the interface of ``legmotion._core.PatternGenerator`` and writes a kinematically
consistent walk: both soles follow their own plan (support soles fixed, swing soles on a
smooth arc to the *current* landing request), the waist shifts over the support sole, and the
joint angles come from a Newton inverse kinematics of the URDF with Pinocchio, so the world
poses of the soles are the forward kinematics of (waist, q). It avoids no collision and has no
balance model: its ZMP reference is the cart-table ZMP of its own COG, whatever that is.

``make_test_robot(folder)`` writes a 12-joint biped URDF with HRP-2-like dimensions (and one
locked torso joint) and returns ``(config, info)`` shaped like ``load_robot_config``'s result.
"""
from __future__ import annotations

import enum
import math
import os
import time as _time
from types import SimpleNamespace

import numpy as np
import pinocchio as pin

G = 9.81


class Side(enum.Enum):
    Left = 0
    Right = 1


class PhaseKind(enum.Enum):
    InitialDouble = 0
    Single = 1
    Double = 2
    FinalDouble = 3


class ChangeStatus(enum.Enum):
    Applied = 0
    Frozen = 1
    AlreadyLanded = 2


class Pose2:
    def __init__(self, x=0.0, y=0.0, yaw=0.0):
        self.x, self.y, self.yaw = float(x), float(y), float(yaw)

    def __repr__(self):
        return f"Pose2(x={self.x}, y={self.y}, yaw={self.yaw})"


class Footstep:
    def __init__(self):
        self.side = Side.Right
        self.pose = Pose2()
        self.single_support = 0.7
        self.double_support = 0.1
        self.step_height = 0.07


class GeneratorSettings:
    def __init__(self):
        self.control_period = 0.005
        self.collision_avoidance = True
        self.joint_limits = True
        self.minkowski_planner = True
        self.landing_modification = True
        self.soft_waist_height = False
        self.safety_distance = 0.03
        self.interaction_distance = 0.2
        self.damping = 1.5
        self.foot_margin = 0.03
        self.landing_tolerance = 0.005

    def validate(self):
        if not self.control_period > 0:
            raise ValueError("control_period: must be positive")
        if not self.interaction_distance > self.safety_distance:
            raise ValueError("interaction_distance: must be greater than safety_distance")


class PhaseInfo:
    def __init__(self, kind=PhaseKind.InitialDouble, step=-1, t_start=0.0, t_end=0.0):
        self.kind, self.step, self.t_start, self.t_end = kind, step, t_start, t_end

    def single(self):
        return self.kind == PhaseKind.Single


class StageTimes:
    def __init__(self):
        self.cog = self.swing = self.kinematics = self.qp = self.landing = self.total = 0.0


class CycleOutput:
    def __init__(self):
        self.t = 0.0
        self.phase = PhaseInfo()
        self.support = Side.Left
        self.double_support = True
        self.q = np.zeros(12)
        self.qdot = np.zeros(12)
        self.waist = np.eye(4)
        self.left_sole = np.eye(4)
        self.right_sole = np.eye(4)
        self.cog = np.zeros(3)
        self.zmp_ref = np.zeros(2)
        self.zmp_plan = np.zeros(2)
        self.waist_reference = np.zeros(3)
        self.swing_reference = np.zeros(3)
        self.relaxation = np.zeros(3)
        self.min_distance = 0.0
        self.qp_status = "ok"
        self.footprints_changed = False
        self.time_us = StageTimes()


class RealizedFootstep:
    def __init__(self, step, side, given):
        self.step = step
        self.side = side
        self.given = Pose2(given.x, given.y, given.yaw)
        self.realized = Pose2(given.x, given.y, given.yaw)
        self.by_overlap = False
        self.by_reach = False
        self.landed = False


# ---------------------------------------------------------------------------------------------
# Test robot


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


def test_robot_urdf(torso_angle=0.1):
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
        f.write(test_robot_urdf())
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


def _joint_names(config):
    return list(config.right_leg_joints) + list(config.left_leg_joints)


class _Leg:
    """Fixed-base reduced model of the URDF: world = waist frame."""

    def __init__(self, config):
        full = pin.buildModelFromUrdf(config.urdf_path)
        names = _joint_names(config)
        q_ref = pin.neutral(full)
        for jn, val in dict(config.locked_joints).items():
            q_ref[full.joints[full.getJointId(jn)].idx_q] = val
        lock = [full.getJointId(j) for j in full.names[1:] if j not in names]
        self.model = pin.buildReducedModel(full, lock, q_ref) if lock else full
        self.data = self.model.createData()
        self.idx = [self.model.joints[self.model.getJointId(j)].idx_q for j in names]
        self.sole = [self.model.getFrameId(f) for f in (config.left_sole_frame, config.right_sole_frame)]
        self.lower = np.array([self.model.lowerPositionLimit[i] for i in self.idx])
        self.upper = np.array([self.model.upperPositionLimit[i] for i in self.idx])
        self.vmax = np.array([self.model.velocityLimit[i] for i in self.idx])
        self.spheres = [(self.model.getFrameId(s.link), np.asarray(s.center, float), s.radius)
                        for s in config.collision_spheres]
        byname = {s.name: k for k, s in enumerate(config.collision_spheres)}
        self.pairs = [(byname[a], byname[b]) for a, b in config.collision_pairs]
        self.mass = sum(i.mass for i in self.model.inertias)

    def full_q(self, q12):
        q = pin.neutral(self.model)
        q[self.idx] = q12
        return q

    def fk(self, q12):
        q = self.full_q(q12)
        pin.framesForwardKinematics(self.model, self.data, q)
        return [self.data.oMf[f].copy() for f in self.sole]

    def com(self, q12):
        return pin.centerOfMass(self.model, self.data, self.full_q(q12)).copy()

    def ik(self, q12, targets):
        """Newton on both soles; targets are SE3 in the waist frame, [left, right]."""
        q12 = q12.copy()
        cols = {0: slice(6, 12), 1: slice(0, 6)}  # left columns, right columns (q order)
        for _ in range(20):
            q = self.full_q(q12)
            pin.computeJointJacobians(self.model, self.data, q)
            pin.framesForwardKinematics(self.model, self.data, q)
            worst = 0.0
            for s in (0, 1):
                M = self.data.oMf[self.sole[s]]
                err = pin.log6(M.actInv(targets[s])).vector
                worst = max(worst, float(np.linalg.norm(err)))
                J = pin.getFrameJacobian(self.model, self.data, self.sole[s], pin.LOCAL)
                Jl = J[:, self.idx][:, cols[s]]
                q12[cols[s]] += np.linalg.solve(Jl, err)
            if worst < 1e-11:
                break
        return q12

    def min_distance(self, waist, q12):
        pin.framesForwardKinematics(self.model, self.data, self.full_q(q12))
        centres = [self.data.oMf[f].act(c) for f, c, _ in self.spheres]
        return min(float(np.linalg.norm(centres[a] - centres[b])) - self.spheres[a][2]
                   - self.spheres[b][2] for a, b in self.pairs)


def _se3_ground(x, y, yaw, z=0.0):
    c, s = math.cos(yaw), math.sin(yaw)
    return pin.SE3(np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]), np.array([x, y, z]))


def _smooth(s):
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


class RobotModel:
    def __init__(self, config):
        self._leg = _Leg(config)
        self._names = _joint_names(config)

    def joint_names(self):
        return list(self._names)

    def lower_limits(self):
        return self._leg.lower.copy()

    def upper_limits(self):
        return self._leg.upper.copy()

    def velocity_limits(self):
        return self._leg.vmax.copy()

    def total_mass(self):
        return self._leg.mass


class PatternGenerator:
    """Fake with the interface of the compiled generator (see the module docstring).

    ``fail_at_step``: the walk fails when that footstep's single support starts (tests of the
    failure path). ``freeze_window``: the last fraction of a swing in which changes are refused.
    """

    fail_at_step = None
    freeze_window = 0.2

    def __init__(self, robot_config, settings, start_left, start_right,
                 initial_double_support=1.0, final_double_support=1.0, max_footsteps=4096):
        settings.validate()
        self._settings = settings
        self._dt = settings.control_period
        self._leg = _Leg(robot_config)
        self._ids, self._fds = float(initial_double_support), float(final_double_support)
        self._start = [Pose2(start_left.x, start_left.y, start_left.yaw),
                       Pose2(start_right.x, start_right.y, start_right.yaw)]
        self._steps = []
        self._footprints = []
        self._k = 0
        self._failure = ""
        self._q = np.asarray(robot_config.half_sitting, float).copy()
        soles = self._leg.fk(self._q)
        self._height = float(-(soles[0].translation[2] + soles[1].translation[2]) / 2.0)
        self._com_in_waist = self._leg.com(self._q)
        self._cogs = []
        self._out = CycleOutput()
        self._fill(0.0)

    # -- plan
    def add_footstep(self, step):
        s = Footstep()
        s.side, s.single_support, s.double_support, s.step_height = (
            step.side, step.single_support, step.double_support, step.step_height)
        s.pose = Pose2(step.pose.x, step.pose.y, step.pose.yaw)
        self._steps.append(s)
        self._footprints.append(RealizedFootstep(len(self._steps) - 1, step.side, step.pose))

    def _start_of(self, i):
        t = self._ids
        for s in self._steps[:i]:
            t += s.single_support + s.double_support
        return t

    def _end(self):
        return self._start_of(len(self._steps)) + self._fds

    def _phase(self, t):
        if t < self._ids or not self._steps:
            return PhaseInfo(PhaseKind.InitialDouble, -1, 0.0, self._ids)
        t0 = self._ids
        for i, s in enumerate(self._steps):
            if t < t0 + s.single_support:
                return PhaseInfo(PhaseKind.Single, i, t0, t0 + s.single_support)
            t0 += s.single_support
            if t < t0 + s.double_support:
                return PhaseInfo(PhaseKind.Double, i, t0, t0 + s.double_support)
            t0 += s.double_support
        return PhaseInfo(PhaseKind.FinalDouble, len(self._steps), t0, t0 + self._fds)

    def change_footstep(self, i, landing):
        ph = self._phase(self._k * self._dt)
        if ph.kind == PhaseKind.FinalDouble or (ph.step > i) or (
                ph.step == i and ph.kind == PhaseKind.Double):
            return ChangeStatus.AlreadyLanded
        if ph.step == i and ph.kind == PhaseKind.Single:
            frac = (self._k * self._dt - ph.t_start) / (ph.t_end - ph.t_start)
            if frac >= 1.0 - self.freeze_window:
                return ChangeStatus.Frozen
        self._steps[i].pose = Pose2(landing.x, landing.y, landing.yaw)
        fp = self._footprints[i]
        fp.given = Pose2(landing.x, landing.y, landing.yaw)
        fp.realized = Pose2(landing.x, landing.y, landing.yaw)
        self._out.footprints_changed = True
        return ChangeStatus.Applied

    # -- foot and waist references
    def _foot(self, t, side_index):
        """Pose (x, y, yaw, z) of a sole at time t and whether it is swinging."""
        pose = self._start[side_index]
        for i, s in enumerate(self._steps):
            if s.side.value != side_index:
                continue
            t0 = self._start_of(i)
            if t >= t0 + s.single_support:
                pose = s.pose
                continue
            if t <= t0:
                break
            u = (t - t0) / s.single_support
            a = _smooth(u)
            yaw = pose.yaw + a * math.atan2(math.sin(s.pose.yaw - pose.yaw), math.cos(s.pose.yaw - pose.yaw))
            return (pose.x + a * (s.pose.x - pose.x), pose.y + a * (s.pose.y - pose.y), yaw,
                    s.step_height * math.sin(math.pi * u) ** 2), True
        return (pose.x, pose.y, pose.yaw, 0.0), False

    def _left_weight(self, t):
        ph = self._phase(t)
        n = len(self._steps)

        def support_weight(i):  # weight of the left sole while step i swings
            return 0.3 if self._steps[i].side == Side.Left else 0.7

        if ph.kind == PhaseKind.InitialDouble:
            w1 = support_weight(0) if n else 0.5
            return 0.5 + (w1 - 0.5) * _smooth(t / self._ids)
        if ph.kind == PhaseKind.Single:
            return support_weight(ph.step)
        if ph.kind == PhaseKind.Double:
            w0 = support_weight(ph.step)
            w1 = support_weight(ph.step + 1) if ph.step + 1 < n else 0.5
            return w0 + (w1 - w0) * _smooth((t - ph.t_start) / (ph.t_end - ph.t_start))
        return 0.5

    def _fill(self, t):
        start = _time.perf_counter()
        out = self._out
        feet = [self._foot(t, 0), self._foot(t, 1)]
        w = self._left_weight(t)
        (lx, ly, lyaw, lz), _ = feet[0]
        (rx, ry, ryaw, rz), _ = feet[1]
        yaw = math.atan2(math.sin(lyaw) + math.sin(ryaw), math.cos(lyaw) + math.cos(ryaw))
        waist = _se3_ground(w * lx + (1 - w) * rx, w * ly + (1 - w) * ry, yaw, self._height)
        targets = [waist.actInv(_se3_ground(lx, ly, lyaw, lz)),
                   waist.actInv(_se3_ground(rx, ry, ryaw, rz))]
        q_prev = self._q
        self._q = self._leg.ik(self._q, targets)
        soles = self._leg.fk(self._q)
        ph = self._phase(t)
        out.t = t
        out.phase = ph
        out.double_support = not ph.single()
        out.support = (Side.Right if self._steps[ph.step].side == Side.Left else Side.Left) \
            if ph.single() else (Side.Left if w >= 0.5 else Side.Right)
        out.q = self._q.copy()
        out.qdot = (self._q - q_prev) / self._dt
        out.waist = waist.homogeneous.copy()
        out.left_sole = (waist * soles[0]).homogeneous.copy()
        out.right_sole = (waist * soles[1]).homogeneous.copy()
        out.cog = waist.act(self._com_in_waist)
        self._cogs.append(out.cog.copy())
        if len(self._cogs) >= 3:
            acc = (self._cogs[-1] - 2 * self._cogs[-2] + self._cogs[-3]) / self._dt ** 2
        else:
            acc = np.zeros(3)
        out.zmp_ref = out.cog[:2] - out.cog[2] / G * acc[:2]
        if ph.single():
            sup = feet[out.support.value][0]
            out.zmp_plan = np.array([sup[0], sup[1]])
        else:
            out.zmp_plan = np.array([w * lx + (1 - w) * rx, w * ly + (1 - w) * ry])
        out.waist_reference = waist.translation.copy()
        swing = feet[1 - out.support.value][0] if ph.single() else feet[0][0]
        out.swing_reference = np.array([swing[0], swing[1], swing[3]])
        out.min_distance = self._leg.min_distance(waist, self._q)
        out.qp_status = "ok"
        total = (_time.perf_counter() - start) * 1e6
        out.time_us = StageTimes()
        out.time_us.kinematics = 0.8 * total
        out.time_us.total = total
        for i, s in enumerate(self._steps):
            if not self._footprints[i].landed and t >= self._start_of(i) + s.single_support - 1e-9:
                self._footprints[i].landed = True

    # -- cycle
    def step(self):
        if self.finished() or self._failure:
            return self._out
        self._k += 1
        t = self._k * self._dt
        ph = self._phase(t)
        if ph.single() and self.fail_at_step is not None and ph.step == self.fail_at_step:
            self._failure = f"step {ph.step}: swing sole stopped short of its landing (fake)"
            return self._out
        self._out.footprints_changed = False
        self._fill(t)
        return self._out

    def output(self):
        return self._out

    def finished(self):
        return self._k * self._dt >= self._end() - 1e-9

    def time(self):
        return self._k * self._dt

    def failure(self):
        return self._failure

    def steps_completed(self):
        return sum(1 for f in self._footprints if f.landed)

    def footprints(self):
        return list(self._footprints)

    @property
    def settings(self):
        return self._settings

    def qp_variables(self):
        return 15

    def qp_equalities(self):
        return 12

    def qp_inequalities(self):
        return 24 + len(self._leg.pairs)
