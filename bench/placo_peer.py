"""PlaCo (PyPI ``placo``) as a peer of legmotion's constraint solver, on the recorded problems.

PlaCo needs Pinocchio 3.8 (``pin==3.8.0``) and legmotion is built against Pinocchio 4, so PlaCo
lives in its own virtual environment and this script runs there, as a subprocess of
``bench/bench.py`` (``peers.run_placo_peer``), which hands it a JSON spec of the robot and the
solver parameters and the replay file (``bench_pattern_generator``'s recorded cycles):

    .venv-placo/bin/python bench/placo_peer.py SPEC.json REPLAY.txt PASSES OUT.json

Per cycle, like the pink peer (peers.PinkPeer): the robot at the recorded joint angles with its
floating base at the identity (world = the waist frame of that posture), PlaCo's
``KinematicsSolver`` with the support sole held (position and orientation hard), the waist at the
pose legmotion's required velocity reaches in one period (hard), the swing sole likewise with its
x, y soft at W_e(phase) in single support (its z and orientation hard: legmotion's Eq. 9), a
regularization of weight 1 on dq (legmotion's 1/2 |qdot|^2 term, both in units of dt^2), joint
and velocity limits; optionally PlaCo's ``AvoidSelfCollisionsKinematicsConstraint`` on coal
spheres at the config's sphere placements and the config's 25 pairs (margin d_s, trigger d_i:
its constraint is d + J dq >= d_s for the pairs closer than d_i, a position-level linearization,
not legmotion's velocity damper of Eq. 3 with xi). It reports the time per cycle (kinematics
update, targets, solve) and the joint velocities' difference from legmotion's solution.
"""
from __future__ import annotations

import json
import os
import re
import sys
import time

import numpy as np
import pinocchio as pin

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import peers  # noqa: E402  (numpy + pinocchio only: Replay, QpParameters, summarize)


def urdf_with_spheres(urdf_path: str, spheres) -> str:
    """The URDF text with its collision elements replaced by the config's spheres."""
    txt = open(urdf_path).read()
    txt = re.sub(r"<collision\b.*?</collision>", "", txt, flags=re.S)
    by_link = {}
    for s in spheres:
        by_link.setdefault(s["link"], []).append(s)
    for link, ss in by_link.items():
        block = "".join(
            '<collision name="{n}"><origin xyz="{c[0]} {c[1]} {c[2]}" rpy="0 0 0"/>'
            '<geometry><sphere radius="{r}"/></geometry></collision>'.format(n=s["name"], c=s["center"], r=s["radius"])
            for s in ss)
        txt, n = re.subn(r'(<link\s+name="%s"\s*>)' % re.escape(link), lambda m: m.group(1) + block, txt, count=1)
        if n != 1:
            raise SystemExit(f"placo_peer: link {link} of a collision sphere not found in {urdf_path}")
    return txt


class PlacoPeer:
    def __init__(self, spec, params: peers.QpParameters, collisions: bool):
        import placo
        self.placo = placo
        self.params = params
        self.spec = spec
        spheres = spec["spheres"]
        self.robot = placo.RobotWrapper(spec["urdf_path"], 0, urdf_with_spheres(spec["urdf_path"], spheres))
        r = self.robot
        gm = r.collision_model
        # Geometry objects are named <link>_<k>, k the sphere's rank in its link (URDF order).
        rank, names = {}, {}
        for s in spheres:
            k = rank.get(s["link"], 0)
            rank[s["link"]] = k + 1
            names[s["name"]] = f"{s['link']}_{k}"
        gid = {g.name: i for i, g in enumerate(gm.geometryObjects)}
        gm.removeAllCollisionPairs()
        for a, b in spec["pairs"]:
            gm.addCollisionPair(pin.CollisionPair(gid[names[a]], gid[names[b]]))
        self.joints = spec["joint_names"]
        self.v_idx = np.array([r.get_joint_v_offset(n) for n in self.joints])
        for n, v in spec["locked"].items():
            r.set_joint(n, v)
        s = placo.KinematicsSolver(r)
        self.solver = s
        s.dt = params.dt
        s.enable_joint_limits(True)
        s.enable_velocity_limits(True)
        for n in spec["locked"]:
            s.mask_dof(n)
        s.add_regularization_task(1.0)
        eye = np.eye(4)
        self.soles = spec["sole_frames"]
        self.pos_xy, self.pos_z, self.ori = [], [], []
        for f in self.soles:
            pxy = s.add_position_task(f, eye[:3, 3])
            pxy.mask.set_axises("xy")
            pz = s.add_position_task(f, eye[:3, 3])
            pz.mask.set_axises("z")
            pz.configure(f + "_z", "hard", 1.0)
            o = s.add_orientation_task(f, eye[:3, :3])
            o.configure(f + "_orientation", "hard", 1.0)
            self.pos_xy.append(pxy)
            self.pos_z.append(pz)
            self.ori.append(o)
        self.waist = s.add_frame_task(spec["root_link"], eye)
        self.waist.configure("waist", "hard", 1.0, 1.0)
        self.collisions = None
        if collisions:
            c = s.add_avoid_self_collisions_constraint()
            c.configure("self_collisions", "hard", 1.0)
            c.self_collisions_margin = params.safety_distance
            c.self_collisions_trigger = params.interaction_distance
            self.collisions = c
        self.K = params.task_gain
        self.dt = params.dt

    def _target(self, ref_p, ref_R, ref_v, current: pin.SE3) -> pin.SE3:
        return peers.one_period_target(self.K, self.dt, ref_p, ref_R, ref_v, current)

    def cycle(self, rp: peers.Replay, k: int) -> np.ndarray:
        r = self.robot
        s = int(rp.support[k])
        t0 = time.perf_counter_ns()
        for j, n in enumerate(self.joints):
            r.set_joint(n, float(rp.q[k, j]))
        r.set_T_world_fbase(np.eye(4))
        r.update_kinematics()
        t1 = time.perf_counter_ns()
        oMs = pin.SE3(r.get_T_world_frame(self.soles[s]))
        sMw = oMs.actInv(pin.SE3(r.get_T_world_frame(self.spec["root_link"])))
        sMf = oMs.actInv(pin.SE3(r.get_T_world_frame(self.soles[1 - s])))
        waist = oMs * self._target(rp.waist_p[k], rp.waist_R[k], rp.waist_v[k], sMw)
        swing = oMs * self._target(rp.swing_p[k], rp.swing_R[k], rp.swing_v[k], sMf)
        self.waist.T_world_frame = waist.homogeneous
        for side, T in ((s, oMs), (1 - s, swing)):
            self.pos_xy[side].target_world = T.translation
            self.pos_z[side].target_world = T.translation
            self.ori[side].R_world_frame = T.rotation
        self.pos_xy[s].configure(self.soles[s] + "_xy", "hard", 1.0)
        if rp.relaxed[k]:
            self.pos_xy[1 - s].configure(self.soles[1 - s] + "_xy", "soft", float(self.params.stiffness(rp.phase[k])))
        else:
            self.pos_xy[1 - s].configure(self.soles[1 - s] + "_xy", "hard", 1.0)
        t2 = time.perf_counter_ns()
        dq = self.solver.solve(False)
        t3 = time.perf_counter_ns()
        self.times_us = ((t1 - t0) / 1e3, (t2 - t1) / 1e3, (t3 - t2) / 1e3)
        return dq[self.v_idx] / self.dt


def run(spec, rp: peers.Replay, collisions: bool, passes: int):
    import placo
    peer = PlacoPeer(spec, peers.QpParameters(**spec["params"]), collisions)
    errors = []
    t_all, (t_update, t_targets, t_solve), diffs, failures = peers.replay_loop(peer, rp, passes, errors)
    return {"cycle_us": peers.summarize(t_all), "update_kinematics_us": peers.summarize(t_update),
            "targets_us": peers.summarize(t_targets), "kinematics_solver_us": peers.summarize(t_solve),
            "failures": failures, "errors": errors, "placo_version": getattr(placo, "__version__", "0.10.2"),
            "agreement": peers.qdot_agreement(diffs)}


def main(argv):
    spec_file, replay_file, passes, out_file = argv[1], argv[2], int(argv[3]), argv[4]
    spec = json.load(open(spec_file))
    rp = peers.Replay.load(replay_file)
    out = {"placo": run(spec, rp, True, passes), "placo_no_collisions": run(spec, rp, False, passes)}
    with open(out_file, "w") as f:
        json.dump(out, f, indent=1)


if __name__ == "__main__":
    main(sys.argv)
