"""The ZMP of the multi-body model moving along a generated trajectory (the thin line of Fig. 16).

The generator plans with a single mass (cart-table) model; this module replays the generated
world poses of the waist and the joint angles on a free-flyer Pinocchio model of the whole URDF
(joints other than the leg joints locked) and computes the ZMP on the flat ground z = 0 from the
rate of change of the centroidal momentum. With the COM ``c``, the total mass ``m`` and the
angular momentum ``L`` about the COM (world axes):

.. math::

    p_x = c_x - \\frac{m c_z \\ddot c_x + \\dot L_y}{m (g + \\ddot c_z)}, \\qquad
    p_y = c_y - \\frac{m c_z \\ddot c_y - \\dot L_x}{m (g + \\ddot c_z)}

(moment balance about the ZMP: ``(c - p) x m (c'' + g e_z) + L' = tau_z e_z``).

Velocities are finite differences of the configurations on the configuration manifold
(``pin.difference``): central inside, second-order one-sided at both ends, so a trajectory that
is quadratic in time is differentiated exactly everywhere. ``c''`` and ``L'`` are the time
derivatives of ``h_lin / m`` and ``L`` (``numpy.gradient``, second order at the ends).

References: Kanehiro et al. 2010, Sec. VI (Fig. 16); Kajita et al., "Introduction to Humanoid
Robotics", Sec. 3.3 (ZMP from momentum).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

import numpy as np
import pinocchio as pin

GRAVITY = 9.81  # [m/s^2]

__all__ = [
    "GRAVITY",
    "MultibodyModel",
    "MultibodyZmp",
    "zmp_from_momentum",
    "quaternions_from_rotations",
    "poses_to_configurations",
]


@dataclass
class MultibodyZmp:
    """Per-sample results, arrays of N rows."""

    zmp: np.ndarray  # (N, 2) [m], on the ground z = 0
    com: np.ndarray  # (N, 3) [m]
    com_velocity: np.ndarray  # (N, 3) [m/s], h_lin / m
    com_acceleration: np.ndarray  # (N, 3) [m/s^2]
    angular_momentum: np.ndarray  # (N, 3) [kg m^2/s], about the COM, world axes
    angular_momentum_rate: np.ndarray  # (N, 3) [N m]
    mass: float  # [kg]


def zmp_from_momentum(com: np.ndarray, com_acceleration: np.ndarray,
                      angular_momentum_rate: np.ndarray, mass: float,
                      gravity: float = GRAVITY) -> np.ndarray:
    """ZMP on z = 0 from the COM, its acceleration and the rate of the angular momentum about it.

    All arrays are (N, 3); returns (N, 2).
    """
    c = np.asarray(com, dtype=float)
    a = np.asarray(com_acceleration, dtype=float)
    ld = np.asarray(angular_momentum_rate, dtype=float)
    den = mass * (gravity + a[:, 2])
    zx = c[:, 0] - (mass * c[:, 2] * a[:, 0] + ld[:, 1]) / den
    zy = c[:, 1] - (mass * c[:, 2] * a[:, 1] - ld[:, 0]) / den
    return np.stack([zx, zy], axis=1)


def quaternions_from_rotations(rotations: np.ndarray, continuous: bool = True) -> np.ndarray:
    """Unit quaternions (x, y, z, w) of rotation matrices (N, 3, 3), vectorised.

    With ``continuous`` the sign of each quaternion is chosen to be closest to the previous one
    (q and -q are the same rotation), so the components can be differentiated in time; the first
    has w >= 0.
    """
    R = np.asarray(rotations, dtype=float).reshape(-1, 3, 3)
    n = R.shape[0]
    tr = R[:, 0, 0] + R[:, 1, 1] + R[:, 2, 2]
    # Largest of (w, x, y, z) first (Shepperd): the square root of 1 + the matching combination.
    cand = np.stack([1.0 + tr,
                     1.0 + R[:, 0, 0] - R[:, 1, 1] - R[:, 2, 2],
                     1.0 - R[:, 0, 0] + R[:, 1, 1] - R[:, 2, 2],
                     1.0 - R[:, 0, 0] - R[:, 1, 1] + R[:, 2, 2]], axis=1)
    k = np.argmax(cand, axis=1)
    s = 2.0 * np.sqrt(np.maximum(cand[np.arange(n), k], 1e-300))
    q = np.empty((n, 4))  # x, y, z, w
    r = R
    m = k == 0
    q[m, 3] = s[m] / 4.0
    q[m, 0] = (r[m, 2, 1] - r[m, 1, 2]) / s[m]
    q[m, 1] = (r[m, 0, 2] - r[m, 2, 0]) / s[m]
    q[m, 2] = (r[m, 1, 0] - r[m, 0, 1]) / s[m]
    m = k == 1
    q[m, 3] = (r[m, 2, 1] - r[m, 1, 2]) / s[m]
    q[m, 0] = s[m] / 4.0
    q[m, 1] = (r[m, 0, 1] + r[m, 1, 0]) / s[m]
    q[m, 2] = (r[m, 0, 2] + r[m, 2, 0]) / s[m]
    m = k == 2
    q[m, 3] = (r[m, 0, 2] - r[m, 2, 0]) / s[m]
    q[m, 0] = (r[m, 0, 1] + r[m, 1, 0]) / s[m]
    q[m, 1] = s[m] / 4.0
    q[m, 2] = (r[m, 1, 2] + r[m, 2, 1]) / s[m]
    m = k == 3
    q[m, 3] = (r[m, 1, 0] - r[m, 0, 1]) / s[m]
    q[m, 0] = (r[m, 0, 2] + r[m, 2, 0]) / s[m]
    q[m, 1] = (r[m, 1, 2] + r[m, 2, 1]) / s[m]
    q[m, 2] = s[m] / 4.0
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    if n == 0:
        return q
    if q[0, 3] < 0.0:
        q[0] = -q[0]
    if continuous and n > 1:
        # Flip where a sample points away from its predecessor; flips accumulate.
        dots = np.einsum("ij,ij->i", q[1:], q[:-1])
        flips = np.concatenate([[0], np.cumsum(dots < 0.0)]) % 2
        q[flips == 1] *= -1.0
    else:
        q[q[:, 3] < 0.0] *= -1.0
    return q


def poses_to_configurations(waist: np.ndarray) -> np.ndarray:
    """Free-flyer root coordinates (x, y, z, qx, qy, qz, qw) of homogeneous poses (N, 4, 4);
    (N, 7) input is returned as is (normalised quaternions)."""
    w = np.asarray(waist, dtype=float)
    if w.ndim == 2 and w.shape[1] == 7:
        out = w.copy()
        out[:, 3:7] /= np.linalg.norm(out[:, 3:7], axis=1, keepdims=True)
        return out
    w = w.reshape(-1, 4, 4)
    return np.concatenate([w[:, :3, 3], quaternions_from_rotations(w[:, :3, :3])], axis=1)


def _tangent_velocities(model, qs: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Finite-difference velocities on the configuration manifold, (N, nv)."""
    n = qs.shape[0]
    v = np.zeros((n, model.nv))
    if n < 2:
        return v
    if n == 2:
        v[0] = v[1] = pin.difference(model, qs[0], qs[1]) / (t[1] - t[0])
        return v
    for k in range(1, n - 1):
        v[k] = pin.difference(model, qs[k - 1], qs[k + 1]) / (t[k + 1] - t[k - 1])
    # Second-order one-sided differences, in the tangent space of the end sample.
    for k, j1, j2 in ((0, 1, 2), (n - 1, n - 2, n - 3)):
        h1, h2 = t[j1] - t[k], t[j2] - t[k]
        d1 = pin.difference(model, qs[k], qs[j1])
        d2 = pin.difference(model, qs[k], qs[j2])
        # Derivative at 0 of the quadratic through (0, 0), (h1, d1), (h2, d2).
        v[k] = (d1 * h2 * h2 - d2 * h1 * h1) / (h1 * h2 * (h2 - h1))
    return v


def _time_derivative(x: np.ndarray, t: np.ndarray) -> np.ndarray:
    n = x.shape[0]
    if n < 2:
        return np.zeros_like(x)
    return np.gradient(x, t, axis=0, edge_order=2 if n >= 3 else 1)


class MultibodyModel:
    """A free-flyer Pinocchio model of a URDF: the root link is the free flyer, the joints in
    ``joint_names`` move, every other joint is held at ``locked_joints`` (or zero)."""

    def __init__(self, urdf: str, joint_names: Sequence[str],
                 locked_joints: Optional[Dict[str, float]] = None):
        full = pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer())
        names = list(joint_names)
        missing = [j for j in names if not full.existJointName(j)]
        if missing:
            raise ValueError(f"joint_names: not in {urdf}: {', '.join(missing)}")
        q_ref = pin.neutral(full)
        for jn, val in (locked_joints or {}).items():
            if not full.existJointName(jn):
                raise ValueError(f"locked_joints: {jn} is not a joint of {urdf}")
            q_ref[full.joints[full.getJointId(jn)].idx_q] = val
        # names[0] is "universe", names[1] the free flyer.
        lock = [full.getJointId(j) for j in full.names[2:] if j not in names]
        self.model = pin.buildReducedModel(full, lock, q_ref) if lock else full
        self.data = self.model.createData()
        self.joint_names = names
        self.q_index = np.array([self.model.joints[self.model.getJointId(j)].idx_q for j in names])
        self.v_index = np.array([self.model.joints[self.model.getJointId(j)].idx_v for j in names])
        self.mass = float(sum(i.mass for i in self.model.inertias))

    @classmethod
    def from_robot_info(cls, info: dict) -> "MultibodyModel":
        """From the robot dictionary of ``load_robot_config`` / report.json."""
        return cls(info["urdf"], info["joint_names"], info.get("locked_joints") or {})

    @property
    def velocity_limits(self) -> np.ndarray:
        return np.array([self.model.velocityLimit[i] for i in self.v_index])

    @property
    def lower_limits(self) -> np.ndarray:
        return np.array([self.model.lowerPositionLimit[i] for i in self.q_index])

    @property
    def upper_limits(self) -> np.ndarray:
        return np.array([self.model.upperPositionLimit[i] for i in self.q_index])

    def configurations(self, waist: np.ndarray, q: np.ndarray) -> np.ndarray:
        """Configurations (N, nq) from world poses of the root link ((N, 4, 4) or (N, 7)) and
        the joint angles (N, len(joint_names))."""
        root = poses_to_configurations(waist)
        q = np.asarray(q, dtype=float).reshape(root.shape[0], -1)
        qs = np.tile(pin.neutral(self.model), (root.shape[0], 1))
        qs[:, :7] = root
        qs[:, self.q_index] = q
        return qs

    def zmp(self, t: np.ndarray, waist: np.ndarray, q: np.ndarray,
            gravity: float = GRAVITY) -> MultibodyZmp:
        """Multi-body ZMP along a trajectory sampled at times ``t`` (N,)."""
        t = np.asarray(t, dtype=float).reshape(-1)
        qs = self.configurations(waist, q)
        if qs.shape[0] != t.shape[0]:
            raise ValueError(f"t: {t.shape[0]} samples but {qs.shape[0]} configurations")
        v = _tangent_velocities(self.model, qs, t)
        n = qs.shape[0]
        com = np.empty((n, 3))
        lin = np.empty((n, 3))
        ang = np.empty((n, 3))
        for k in range(n):
            hg = pin.computeCentroidalMomentum(self.model, self.data, qs[k], v[k])
            com[k] = self.data.com[0]
            lin[k] = hg.linear
            ang[k] = hg.angular
        com_vel = lin / self.mass
        com_acc = _time_derivative(com_vel, t)
        ang_rate = _time_derivative(ang, t)
        return MultibodyZmp(zmp=zmp_from_momentum(com, com_acc, ang_rate, self.mass, gravity),
                            com=com, com_velocity=com_vel, com_acceleration=com_acc,
                            angular_momentum=ang, angular_momentum_rate=ang_rate,
                            mass=self.mass)

    def frame_positions(self, configurations: np.ndarray, frames: Iterable[Tuple[str, np.ndarray]]
                        ) -> np.ndarray:
        """World positions (N, F, 3) of points given in the frames of links: [(link, point)]."""
        frames = list(frames)
        ids = []
        for link, _ in frames:
            if not self.model.existFrame(link):
                raise ValueError(f"collision_spheres: no frame {link} in the model")
            ids.append(self.model.getFrameId(link))
        pts = [np.asarray(p, dtype=float) for _, p in frames]
        qs = np.asarray(configurations, dtype=float)
        out = np.empty((qs.shape[0], len(frames), 3))
        for k in range(qs.shape[0]):
            pin.framesForwardKinematics(self.model, self.data, qs[k])
            for j, (fid, p) in enumerate(zip(ids, pts)):
                M = self.data.oMf[fid]
                out[k, j] = M.rotation @ p + M.translation
        return out

    def sphere_pair_distances(self, configurations: np.ndarray, spheres: List[dict],
                              pairs: List[Sequence[str]]) -> np.ndarray:
        """Surface distances (N, P) of sphere pairs; spheres as dicts name/link/center/radius."""
        by_name = {s["name"]: k for k, s in enumerate(spheres)}
        centres = self.frame_positions(configurations, [(s["link"], s["center"]) for s in spheres])
        radii = np.array([float(s["radius"]) for s in spheres])
        a = np.array([by_name[p[0]] for p in pairs], dtype=int)
        b = np.array([by_name[p[1]] for p in pairs], dtype=int)
        if a.size == 0:
            return np.zeros((centres.shape[0], 0))
        return np.linalg.norm(centres[:, a] - centres[:, b], axis=2) - radii[a] - radii[b]
