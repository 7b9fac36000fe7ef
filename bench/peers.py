"""Peers of legmotion's constraint solver on the same per-cycle problems.

The problems are the cycles of one legmotion walk, recorded by ``bench_pattern_generator`` into
``replay.txt`` (joint angles, support side, phase, waist and swing-sole references in the
support-sole frame, and legmotion's solution). Every peer solves each cycle open loop from the
recorded joint angles, so all of them see the identical problems:

- :class:`NumpyLegQp`: the QP of ``include/legmotion/solver/leg_qp.hpp`` (same 14 variables,
  12 equalities, 24 joint rows, one row per sphere pair, same weights and dampers) assembled in
  numpy from Pinocchio's Python bindings, solved by quadprog or daqp;
- :class:`PinkPeer`: pink's differential IK (frame tasks on the waist and both soles, the
  support sole held at a high cost, configuration and velocity limits, optionally its
  self-collision barrier on the same sphere pairs as coal spheres), solved through qpsolvers.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Dict, List, Optional, Sequence

import numpy as np
import pinocchio as pin

LEFT, RIGHT = 0, 1
INACTIVE = 1e30


def summarize(samples_us: Sequence[float]) -> Dict[str, float]:
    """median, p99, p99.9 (nearest rank), max and mean of per-cycle times [us]."""
    v = np.sort(np.asarray(samples_us, dtype=float))
    if v.size == 0:
        return {"median": math.nan, "p99": math.nan, "p999": math.nan, "max": math.nan,
                "mean": math.nan, "n": 0}

    def rank(p: float) -> float:
        r = int(math.ceil(p * v.size))
        return float(v[min(v.size - 1, max(r, 1) - 1)])

    return {"median": rank(0.5), "p99": rank(0.99), "p999": rank(0.999), "max": float(v[-1]),
            "mean": float(v.mean()), "n": int(v.size)}


# ---------------------------------------------------------------------------------------------
# The recorded problems


@dataclass
class Replay:
    support: np.ndarray   # (n,) 0 left, 1 right
    relaxed: np.ndarray   # (n,) bool: single support, swing x, y relaxed
    phase: np.ndarray     # (n,) single-support phase in [0, 1]
    q: np.ndarray         # (n, 12) joint angles, right leg then left leg
    waist_p: np.ndarray   # (n, 3) waist reference in the support frame
    waist_R: np.ndarray   # (n, 3, 3)
    waist_v: np.ndarray   # (n, 6) feed-forward [v; w]
    swing_p: np.ndarray
    swing_R: np.ndarray
    swing_v: np.ndarray
    status: np.ndarray    # (n,) legmotion's QpStatus (0 ok)
    x: np.ndarray         # (n, n_variables) legmotion's solution [qdot; e]

    @property
    def n(self) -> int:
        return int(self.q.shape[0])

    @staticmethod
    def load(path: str) -> "Replay":
        a = np.loadtxt(path, comments="#", ndmin=2)
        c = 0

        def take(k):
            nonlocal c
            out = a[:, c:c + k]
            c += k
            return out

        support = take(1)[:, 0].astype(int)
        relaxed = take(1)[:, 0] > 0.5
        phase = take(1)[:, 0]
        q = take(12)
        wp, wR, wv = take(3), take(9).reshape(-1, 3, 3), take(6)
        sp, sR, sv = take(3), take(9).reshape(-1, 3, 3), take(6)
        status = take(1)[:, 0].astype(int)
        x = a[:, c:]
        return Replay(support, relaxed, phase, q, wp, wR, wv, sp, sR, sv, status, x)


@dataclass
class QpParameters:
    """LegQpSettings as the generator derives them (pattern_generator.cpp: qp_settings)."""
    dt: float
    task_gain: float
    collision_avoidance: bool
    joint_limits: bool
    soft_waist_height: bool
    safety_distance: float
    interaction_distance: float
    damping: float
    joint_damping: float
    joint_influence: float
    joint_safety: float
    stiffness_high: float
    stiffness_low: float
    stiffness_hold: float
    stiffness_ramp: float
    waist_height_weight: float

    @staticmethod
    def from_generator(settings, core) -> "QpParameters":
        d = core.LegQpSettings()
        return QpParameters(
            dt=settings.control_period, task_gain=0.5 / settings.control_period,
            collision_avoidance=bool(settings.collision_avoidance), joint_limits=bool(settings.joint_limits),
            soft_waist_height=bool(settings.soft_waist_height), safety_distance=settings.safety_distance,
            interaction_distance=settings.interaction_distance, damping=settings.damping,
            joint_damping=d.joint_damping, joint_influence=d.joint_influence, joint_safety=d.joint_safety,
            stiffness_high=d.stiffness_high, stiffness_low=d.stiffness_low,
            stiffness_hold=d.stiffness_hold_fraction, stiffness_ramp=d.stiffness_ramp_fraction,
            waist_height_weight=d.waist_height_weight)

    def stiffness(self, phase: float) -> float:
        """W_e over the single support (StiffnessSchedule)."""
        s = min(max(phase, 0.0), 1.0)
        u = min(s, 1.0 - s)
        h, r = self.stiffness_hold, self.stiffness_ramp
        if u <= h:
            return self.stiffness_high
        if u >= h + r:
            return self.stiffness_low
        beta = 0.5 * (1.0 - math.cos(math.pi * (u - h) / r))
        return self.stiffness_high * math.exp(beta * math.log(self.stiffness_low / self.stiffness_high))


# ---------------------------------------------------------------------------------------------
# Robot model in Pinocchio's Python bindings


class PinocchioLegs:
    """The robot of a legmotion RobotConfig in Pinocchio (fixed base at the waist, or a free
    flyer), with the collision spheres as frames, and the maps between legmotion's joint order
    (right leg, then left leg) and Pinocchio's."""

    def __init__(self, config, free_flyer: bool = False):
        self.config = config
        full = (pin.buildModelFromUrdf(config.urdf_path, pin.JointModelFreeFlyer()) if free_flyer
                else pin.buildModelFromUrdf(config.urdf_path))
        names = list(config.joint_names())
        locked = dict(config.locked_joints)
        lock, q_ref = [], pin.neutral(full)
        first = 2 if free_flyer else 1
        for j in range(first, full.njoints):
            n = full.names[j]
            if n in names:
                continue
            lock.append(j)
            if n in locked:
                q_ref[full.joints[j].idx_q] = locked[n]
        self.model = pin.buildReducedModel(full, lock, q_ref) if lock else full
        m = self.model
        self.idx_q = np.array([m.joints[m.getJointId(n)].idx_q for n in names])
        self.idx_v = np.array([m.joints[m.getJointId(n)].idx_v for n in names])
        self.sole_frames = [config.left_sole_frame, config.right_sole_frame]
        self.sole_ids = [m.getFrameId(f) for f in self.sole_frames]
        self.root_frame = config.root_link
        self.spheres = list(config.collision_spheres)
        self.radii = np.array([s.radius for s in self.spheres])
        self.sphere_placements = []  # (parent joint, parent frame, placement in the joint frame)
        self.sphere_ids = []
        for s in self.spheres:
            parent = m.getFrameId(s.link)
            pf = m.frames[parent]
            placement = pf.placement * pin.SE3(np.eye(3), np.asarray(s.center, dtype=float))
            self.sphere_placements.append((pf.parentJoint, parent, placement))
            self.sphere_ids.append(m.addFrame(pin.Frame("bench_sphere_" + s.name, pf.parentJoint, parent,
                                                        placement, pin.FrameType.OP_FRAME)))
        index = {s.name: i for i, s in enumerate(self.spheres)}
        self.pairs = np.array([(index[a], index[b]) for a, b in config.collision_pairs], dtype=int)
        self.data = m.createData()
        self.q_pin = pin.neutral(m)
        self.lower = m.lowerPositionLimit[self.idx_q].copy()
        self.upper = m.upperPositionLimit[self.idx_q].copy()
        self.vmax = m.velocityLimit[self.idx_v].copy()

    def geometry_model(self):
        """coal spheres at the config's sphere placements and the config's pairs (pink's barrier)."""
        import coal
        gm = pin.GeometryModel()
        for s, (joint, frame, placement) in zip(self.spheres, self.sphere_placements):
            gm.addGeometryObject(pin.GeometryObject(s.name, joint, frame, placement, coal.Sphere(s.radius)))
        for a, b in self.pairs:
            gm.addCollisionPair(pin.CollisionPair(int(a), int(b)))
        return gm


def _skew_times(r: np.ndarray, J: np.ndarray) -> np.ndarray:
    """[r]x J for r (3,) or (k, 3) and J (3, 12): (3, 12) or (k, 3, 12) (np.cross is slow on
    small arrays; explicit skew matrices are not)."""
    r2 = np.atleast_2d(r)
    S = np.zeros((r2.shape[0], 3, 3))
    S[:, 0, 1], S[:, 0, 2], S[:, 1, 2] = -r2[:, 2], r2[:, 1], -r2[:, 0]
    S[:, 1, 0], S[:, 2, 0], S[:, 2, 1] = r2[:, 2], -r2[:, 1], r2[:, 0]
    out = S @ J
    return out[0] if r.ndim == 1 else out


class NumpyLegQp:
    """Eq. (7)-(9) exactly as LegQp assembles them, in numpy, from Pinocchio's Python bindings."""

    def __init__(self, legs: PinocchioLegs, p: QpParameters):
        self.legs, self.p = legs, p
        self.ne = 3 if p.soft_waist_height else 2
        self.n = 12 + self.ne
        self.npairs = len(legs.pairs)
        self.nin = 24 + self.npairs
        self.H = np.eye(self.n)
        self.g = np.zeros(self.n)
        self.A = np.zeros((12, self.n))
        self.b = np.zeros(12)
        self.C = np.zeros((self.nin, self.n))
        self.C[:12, :12] = np.eye(12)
        self.C[12:24, :12] = -np.eye(12)
        self.d = np.full(self.nin, -INACTIVE)
        self.rate = p.joint_damping / (p.joint_influence - p.joint_safety)
        self.sense = np.array([5] * 12 + [0] * self.nin, dtype=np.int32)  # daqp: equality, inequality
        self.upper_all = np.concatenate([np.zeros(12), np.full(self.nin, INACTIVE)])

    # Eq. (1): poses and Jacobians relative to the support sole (RobotModel::compute).
    def kinematics(self, q: np.ndarray, support: int):
        L = self.legs
        m, data = L.model, L.data
        L.q_pin[L.idx_q] = q
        pin.computeJointJacobians(m, data, L.q_pin)
        pin.updateFramePlacements(m, data)
        fs, ff = L.sole_ids[support], L.sole_ids[1 - support]
        oMs = data.oMf[fs]
        Rt = oMs.rotation.T
        ps = oMs.translation
        Js = pin.getFrameJacobian(m, data, fs, pin.LOCAL_WORLD_ALIGNED)[:, L.idx_v]
        Jsv, Jsw = Js[:3], Js[3:]
        waist_R, waist_p = Rt, -Rt @ ps
        Jw = np.vstack([Rt @ (-Jsv + _skew_times(-ps, Jsw)), -Rt @ Jsw])
        oMf = data.oMf[ff]
        Jf = pin.getFrameJacobian(m, data, ff, pin.LOCAL_WORLD_ALIGNED)[:, L.idx_v]
        swing_R = Rt @ oMf.rotation
        swing_p = Rt @ (oMf.translation - ps)
        Jfs = np.vstack([Rt @ (Jf[:3] - Jsv + _skew_times(oMf.translation - ps, Jsw)), Rt @ (Jf[3:] - Jsw)])
        t = np.array([data.oMf[i].translation for i in L.sphere_ids]) - ps          # (k, 3)
        Jc = np.array([pin.getFrameJacobian(m, data, i, pin.LOCAL_WORLD_ALIGNED)[:3] for i in L.sphere_ids])
        Jc = Jc[:, :, L.idx_v]                                                      # (k, 3, 12)
        centers = t @ Rt.T
        Jc = np.einsum("ij,kjl->kil", Rt, Jc - Jsv[None] + _skew_times(t, Jsw))
        return waist_p, waist_R, Jw, swing_p, swing_R, Jfs, centers, Jc

    def required_velocity(self, ref_p, ref_R, ref_v, p, R):
        v = ref_v.copy()
        v[:3] += self.p.task_gain * (ref_p - p)
        v[3:] += self.p.task_gain * pin.log3(ref_R @ R.T)
        return v

    def assemble(self, kin, q, rp: Replay, k: int):
        waist_p, waist_R, Jw, swing_p, swing_R, Jf, centers, Jc = kin
        p, n, ne = self.p, self.n, self.ne
        A, H, C, d = self.A, self.H, self.C, self.d
        A[:6, :12] = Jw
        A[6:, :12] = Jf
        A[:, 12:] = 0.0
        relaxed = bool(rp.relaxed[k])
        if relaxed:
            A[6, 12] = 1.0
            A[7, 13] = 1.0
        if ne == 3:
            A[2, 14] = 1.0
            H[14, 14] = p.waist_height_weight
        self.b[:6] = self.required_velocity(rp.waist_p[k], rp.waist_R[k], rp.waist_v[k], waist_p, waist_R)
        self.b[6:] = self.required_velocity(rp.swing_p[k], rp.swing_R[k], rp.swing_v[k], swing_p, swing_R)
        w = p.stiffness(rp.phase[k]) if relaxed else p.stiffness_high
        H[12, 12] = H[13, 13] = w
        if p.joint_limits:
            L = self.legs
            qk = rp.q[k] if q is None else q
            d[12:24] = -np.minimum(L.vmax, self.rate * ((L.upper - qk) - p.joint_safety))
            d[:12] = np.maximum(-L.vmax, -self.rate * ((qk - L.lower) - p.joint_safety))
        else:
            d[:24] = -INACTIVE
        i1, i2 = self.legs.pairs[:, 0], self.legs.pairs[:, 1]
        delta = centers[i1] - centers[i2]
        gap = np.linalg.norm(delta, axis=1)
        normal = delta / np.maximum(gap, 1e-9)[:, None]
        dist = gap - self.legs.radii[i1] - self.legs.radii[i2]
        C[24:, :12] = np.einsum("ki,kij->kj", normal, Jc[i1] - Jc[i2])
        active = dist < p.interaction_distance
        bound = -p.damping * (dist - p.safety_distance) / (p.interaction_distance - p.safety_distance)
        d[24:] = np.where(active & p.collision_avoidance, bound, -INACTIVE)
        return dist

    def solve_quadprog(self):
        import quadprog
        Cq = np.vstack([self.A, self.C]).T
        bq = np.concatenate([self.b, self.d])
        return quadprog.solve_qp(self.H, -self.g, Cq, bq, 12)[0]

    def solve_daqp(self):
        import daqp
        self.upper_all[:12] = self.b
        lower = np.concatenate([self.b, self.d])
        x, _, flag, _ = daqp.solve(self.H, self.g, np.vstack([self.A, self.C]), self.upper_all, lower, self.sense)
        if flag < 1:
            raise RuntimeError(f"daqp exit flag {flag}")
        return np.asarray(x)


def run_numpy_peer(config, params: QpParameters, rp: Replay, solver: str, passes: int) -> Dict:
    """Per-cycle time of kinematics + assembly + solve, and the agreement with legmotion."""
    qp = NumpyLegQp(PinocchioLegs(config), params)
    solve = qp.solve_quadprog if solver == "quadprog" else qp.solve_daqp
    t_kin, t_asm, t_sol, t_all = [], [], [], []
    diffs, failures = [], 0
    for pass_ in range(passes):
        for k in range(rp.n):
            t0 = time.perf_counter_ns()
            kin = qp.kinematics(rp.q[k], int(rp.support[k]))
            t1 = time.perf_counter_ns()
            qp.assemble(kin, None, rp, k)
            t2 = time.perf_counter_ns()
            try:
                x = solve()
            except (ValueError, RuntimeError):
                x = None
            t3 = time.perf_counter_ns()
            t_kin.append((t1 - t0) / 1e3)
            t_asm.append((t2 - t1) / 1e3)
            t_sol.append((t3 - t2) / 1e3)
            t_all.append((t3 - t0) / 1e3)
            if pass_ == 0:
                if x is None:
                    failures += 1
                elif rp.status[k] == 0:
                    diffs.append(float(np.max(np.abs(x - rp.x[k, :qp.n]))))
    return {"cycle_us": summarize(t_all), "kinematics_us": summarize(t_kin), "assembly_us": summarize(t_asm),
            "solve_us": summarize(t_sol), "failures": failures,
            "agreement": {"compared": len(diffs), "max_x_diff": max(diffs) if diffs else math.nan,
                          "median_x_diff": float(np.median(diffs)) if diffs else math.nan}}


# ---------------------------------------------------------------------------------------------
# pink


def one_period_target(K: float, dt: float, ref_p, ref_R, ref_v, current: pin.SE3) -> pin.SE3:
    """The pose that legmotion's required velocity x' = v_ref + K [p_ref - p; log(R_ref R^T)]
    reaches from `current` in one period (an IK peer's target with task gain 1)."""
    v = ref_v.copy()
    v[:3] += K * (ref_p - current.translation)
    v[3:] += K * pin.log3(ref_R @ current.rotation.T)
    return pin.SE3(pin.exp3(v[3:] * dt) @ current.rotation, current.translation + v[:3] * dt)


def replay_loop(peer, rp: Replay, passes: int, errors: Optional[List[str]] = None):
    """peer.cycle(rp, k) over every recorded cycle, `passes` times: the time of each call, the
    peer's own split (peer.times_us, 3 parts), the first pass's max |qdot - legmotion's| per
    cycle that legmotion solved, and the failed cycles (exceptions)."""
    t_all, parts, diffs, failures = [], ([], [], []), [], 0
    for pass_ in range(passes):
        for k in range(rp.n):
            peer.times_us = None
            t0 = time.perf_counter_ns()
            try:
                v = peer.cycle(rp, k)
            except Exception as e:  # NoSolutionFound, NotWithinConfigurationLimits, QPError
                v = None
                if errors is not None and len(errors) < 3:
                    errors.append(f"cycle {k}: {e}")
            t1 = time.perf_counter_ns()
            t_all.append((t1 - t0) / 1e3)
            if peer.times_us:
                for lst, t in zip(parts, peer.times_us):
                    lst.append(t)
            if pass_ == 0:
                if v is None:
                    failures += 1
                elif rp.status[k] == 0:
                    diffs.append(float(np.max(np.abs(v - rp.x[k, :12]))))
    return t_all, parts, diffs, failures


def qdot_agreement(diffs: List[float]) -> Dict:
    return {"compared": len(diffs), "max_qdot_diff": max(diffs) if diffs else math.nan,
            "median_qdot_diff": float(np.median(diffs)) if diffs else math.nan}


class PinkPeer:
    """pink's differential IK on the same problem.

    Free-flyer model rooted at the waist: world = the waist frame of the cycle's posture (the
    free flyer starts at the identity). Tasks: the support sole held where it is, the waist and
    the swing sole at the pose that legmotion's required velocity x' = v_ref + K [p_ref - p;
    log(R_ref R^T)] reaches in one period (pink's task gain 1: dead-beat), all re-expressed from
    the support frame into the world. Weights reproduce legmotion's objective (1/2 |qdot|^2 +
    1/2 W_e |e|^2 with hard task rows): Tikhonov damping mu and task costs c with
    c^2 / mu = W_e on the swing sole x, y and 1e8 (nearly hard) on every other task row.
    Limits: pink's ConfigurationLimit and VelocityLimit. Barrier (optional): pink's
    SelfCollisionBarrier on coal spheres at the same placements and pairs, with d_min = d_s and
    gain xi / (d_i - d_s), which is legmotion's sphere damper of Eq. (3) (without the cut-off at
    d_i), no safe-displacement term.
    """

    DAMPING = 1e-4
    HARD = 100.0  # cost: c^2 / mu = 1e8

    def __init__(self, config, params: QpParameters, barrier: bool, solver: str):
        import pink
        from pink.limits import ConfigurationLimit, VelocityLimit
        from pink.tasks import FrameTask
        self.pink = pink
        self.params = params
        self.solver = solver
        self.legs = PinocchioLegs(config, free_flyer=True)
        L = self.legs
        m = L.model
        self.q_pin = pin.neutral(m)
        if barrier:
            from pink.barriers import SelfCollisionBarrier
            gm = L.geometry_model()
            self.configuration = pink.Configuration(m, m.createData(), self.q_pin, collision_model=gm,
                                                    collision_data=pin.GeometryData(gm))
            gain = params.damping / (params.interaction_distance - params.safety_distance)
            self.barriers = [SelfCollisionBarrier(n_collision_pairs=len(L.pairs), gain=gain,
                                                  safe_displacement_gain=0.0, d_min=params.safety_distance)]
        else:
            self.configuration = pink.Configuration(m, m.createData(), self.q_pin)
            self.barriers = []
        self.limits = [ConfigurationLimit(m), VelocityLimit(m)]
        self.support_task = [FrameTask(L.sole_frames[s], self.HARD, self.HARD) for s in (LEFT, RIGHT)]
        self.swing_task = [FrameTask(L.sole_frames[s], [self.HARD] * 3, self.HARD) for s in (LEFT, RIGHT)]
        self.waist_task = FrameTask(L.root_frame, self.HARD, self.HARD)
        self.dt = params.dt
        self.K = params.task_gain

    def _target(self, ref_p, ref_R, ref_v, current: pin.SE3) -> pin.SE3:
        return one_period_target(self.K, self.dt, ref_p, ref_R, ref_v, current)

    def cycle(self, rp: Replay, k: int) -> np.ndarray:
        """One IK step of cycle k; returns the leg joint velocities in legmotion's order."""
        L, cfg = self.legs, self.configuration
        s = int(rp.support[k])
        t0 = time.perf_counter_ns()
        self.q_pin[L.idx_q] = rp.q[k]
        cfg.update(self.q_pin)
        t1 = time.perf_counter_ns()
        oMs = cfg.get_transform_frame_to_world(L.sole_frames[s])
        sMw = oMs.actInv(cfg.get_transform_frame_to_world(L.root_frame))
        sMf = oMs.actInv(cfg.get_transform_frame_to_world(L.sole_frames[1 - s]))
        support, swing = self.support_task[s], self.swing_task[1 - s]
        support.set_target(oMs)
        self.waist_task.set_target(oMs * self._target(rp.waist_p[k], rp.waist_R[k], rp.waist_v[k], sMw))
        swing.set_target(oMs * self._target(rp.swing_p[k], rp.swing_R[k], rp.swing_v[k], sMf))
        if rp.relaxed[k]:
            c = math.sqrt(self.params.stiffness(rp.phase[k]) * self.DAMPING)
            swing.set_position_cost(np.array([c, c, self.HARD]))
        else:
            swing.set_position_cost(np.array([self.HARD] * 3))
        t2 = time.perf_counter_ns()
        v = self.pink.solve_ik(cfg, [support, self.waist_task, swing], self.dt, solver=self.solver,
                               damping=self.DAMPING, limits=self.limits, barriers=self.barriers)
        t3 = time.perf_counter_ns()
        self.times_us = ((t1 - t0) / 1e3, (t2 - t1) / 1e3, (t3 - t2) / 1e3)
        return v[L.idx_v]


def run_pink_peer(config, params: QpParameters, rp: Replay, barrier: bool, solver: str, passes: int) -> Dict:
    peer = PinkPeer(config, params, barrier, solver)
    t_all, (t_update, t_targets, t_solve), diffs, failures = replay_loop(peer, rp, passes)
    return {"cycle_us": summarize(t_all), "update_us": summarize(t_update), "targets_us": summarize(t_targets),
            "solve_ik_us": summarize(t_solve), "failures": failures, "solver": solver,
            "agreement": qdot_agreement(diffs)}


# ---------------------------------------------------------------------------------------------
# PlaCo (bench/placo_peer.py, in its own environment: it needs Pinocchio 3.8)


def placo_python(root: str) -> Optional[str]:
    """The interpreter that has PlaCo: $LEGMOTION_PLACO_PYTHON, else ROOT/.venv-placo/bin/python."""
    import os
    p = os.environ.get("LEGMOTION_PLACO_PYTHON") or os.path.join(root, ".venv-placo", "bin", "python")
    return p if os.path.exists(p) else None


def run_placo_peer(python: str, config, params: QpParameters, replay_file: str, passes: int, work: str) -> Dict:
    """PlaCo's KinematicsSolver with and without its self-collision constraint on the recorded
    problems (bench/placo_peer.py run by `python`); {"placo": ..., "placo_no_collisions": ...}."""
    import dataclasses
    import json
    import os
    import subprocess
    spec = {
        "urdf_path": config.urdf_path, "joint_names": list(config.joint_names()),
        "locked": {k: float(v) for k, v in dict(config.locked_joints).items()},
        "sole_frames": [config.left_sole_frame, config.right_sole_frame], "root_link": config.root_link,
        "spheres": [{"name": s.name, "link": s.link, "center": [float(c) for c in s.center], "radius": float(s.radius)}
                    for s in config.collision_spheres],
        "pairs": [list(p) for p in config.collision_pairs], "params": dataclasses.asdict(params),
    }
    spec_file, out_file = os.path.join(work, "placo_spec.json"), os.path.join(work, "placo_out.json")
    with open(spec_file, "w") as f:
        json.dump(spec, f)
    here = os.path.dirname(os.path.abspath(__file__))
    subprocess.run([python, os.path.join(here, "placo_peer.py"), spec_file, replay_file, str(passes), out_file],
                   check=True)
    with open(out_file) as f:
        return json.load(f)
