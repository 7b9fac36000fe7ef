"""``legmotion robot check CONFIG``: is a robot config ready to walk?

Loads and validates the config (the same loader as every run), then reports:

- **half-sitting**: waist (root link) and COM height above the soles, knee angles, the
  leg-length margin ``1 - |hip - ankle| / |hip - ankle|_straight`` (how much the leg can still
  stretch), and the forward reach of a straight leg at that waist height;
- **limits**: each leg joint's range and velocity limit, and how close half-sitting is to the range;
- **spheres**: for each link with spheres, the inflation that holds its mesh (when trimesh and the
  meshes are there); on the feet, how far a sphere reaches beyond the sole polygon seen from above
  (``protrusion``: fails above :data:`MAX_PROTRUSION`: two soles placed the generator's foot margin
  apart would bring such spheres closer than d_s; a sphere whose config entry gives the reason in
  ``beyond_sole`` is reported as a warning with that reason instead); the smallest left-right sphere distance in the
  half-sitting stance (fails below d_s, warns below d_s + 1 cm);
- a drawing (``robot.png``): front, side, top and an oblique view with the skeleton, spheres,
  soles and (faintly) the meshes of the sphere links;
- **walks**: a short straight walk and a short narrow (cross-legged) walk sized from the soles,
  run with the default generator settings; the verdict of each (the run's own checks, and
  ``check_run.py`` when it is found: ``$LEGMOTION_CHECKER`` or ``../shared/tools/check_run.py``).

Exit status: 0 every check passed, 1 a check failed, 2 the config was refused.
"""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

__all__ = ["CheckResult", "check_robot", "walk_scenarios", "MAX_PROTRUSION", "sphere_protrusions"]

#: A foot sphere may reach at most this far beyond its sole polygon seen from above [m].
MAX_PROTRUSION = 0.005
_SIDES = ("right", "left")


@dataclass
class CheckResult:
    passed: bool
    lines: List[str]
    facts: dict
    failures: List[str] = field(default_factory=list)
    warnings: List[str] = field(default_factory=list)
    files: List[str] = field(default_factory=list)


class _Model:
    """The robot of a loaded config: Pinocchio model of info["urdf"] on a free flyer at the
    identity (the root link at the origin, its mass in the COM), locked joints applied."""

    def __init__(self, config, info):
        import pinocchio as pin

        self.pin = pin
        self.info = info
        self.model = pin.buildModelFromUrdf(info["urdf"], pin.JointModelFreeFlyer())
        self.data = self.model.createData()
        self.names = list(info["joint_names"])
        self.half_sitting = np.asarray(config.half_sitting, dtype=float)
        roles = info.get("joint_roles")
        if roles:
            self.role = {(v["leg"], v["role"]): j for j, v in roles.items()}
        else:  # role order, right leg then left
            order = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
            self.role = {(side, order[k]): self.names[6 * i + k] for i, side in enumerate(_SIDES) for k in range(6)}

    def q(self, legs: Optional[np.ndarray] = None) -> np.ndarray:
        q = self.pin.neutral(self.model)
        for n, v in (self.info.get("locked_joints") or {}).items():
            if self.model.existJointName(n):
                q[self.model.joints[self.model.getJointId(n)].idx_q] = v
        if legs is not None:
            for n, v in zip(self.names, legs):
                q[self.model.joints[self.model.getJointId(n)].idx_q] = v
        return q

    def fk(self, legs=None):
        q = self.q(legs)
        self.pin.forwardKinematics(self.model, self.data, q)
        self.pin.updateFramePlacements(self.model, self.data)
        return q

    def frame(self, name: str) -> np.ndarray:
        return self.data.oMf[self.model.getFrameId(name)].homogeneous

    def joint(self, name: str) -> np.ndarray:
        return self.data.oMi[self.model.getJointId(name)].homogeneous

    def sphere_world(self, s) -> np.ndarray:
        T = self.frame(s["link"])
        return T[:3, :3] @ np.asarray(s["center"], dtype=float) + T[:3, 3]


def _polygons(info) -> Dict[str, list]:
    p = info.get("sole_polygons")
    if p:
        return {s: p[s] for s in _SIDES}
    return {s: info["sole_polygon"] for s in _SIDES}


def sphere_protrusions(config, info) -> List[dict]:
    """For every sphere rigidly attached to a sole frame: how far it reaches beyond that foot's
    sole polygon seen from above [m] (negative: inside)."""
    from legmotion.robots.sole_fit import inside_distance

    m = _Model(config, info)
    m.fk(m.half_sitting)
    out = []
    polys = _polygons(info)
    for s in info["collision_spheres"]:
        fid = m.model.getFrameId(s["link"])
        for side in _SIDES:
            sid = m.model.getFrameId(info["sole_frames"][side])
            if m.model.frames[fid].parentJoint != m.model.frames[sid].parentJoint:
                continue
            c = np.linalg.inv(m.frame(info["sole_frames"][side])) @ np.r_[m.sphere_world(s), 1.0]
            d = float(inside_distance(polys[side], c[:2][None])[0])
            out.append({"name": s["name"], "side": side, "protrusion": s["radius"] - d,
                        "reason": s.get("beyond_sole")})
    return out


def walk_scenarios(info, config_path: str, protrusions=()) -> Dict[str, str]:
    """YAML texts of the short straight walk and the short narrow walk for this robot.

    Straight: 0.12 m steps at the half-sitting stance width. Narrow (cross-legged, as in the
    paper's Fig. 4-5): the soles land 0.3 sole widths from the centre line, so that they would
    overlap side by side, and one sole length + d_s + 1 cm apart along the walk (plus twice the
    farthest a foot sphere reaches beyond its sole), so that the standing feet keep their
    spheres d_s + 1 cm apart.
    """
    polys = _polygons(info)
    P = np.array(polys["left"] + polys["right"], dtype=float)
    length = float(np.ptp(np.array(polys["left"])[:, 0]))
    width = float(min(np.ptp(np.array(polys[s])[:, 1]) for s in _SIDES))
    ny = round(0.3 * width, 3)
    prot = max([max(p["protrusion"], 0.0) for p in protrusions] or [0.0])
    step = round(length + 0.04 + 2.0 * prot, 3)
    head = (f"robot: \"{config_path}\"\n"
            "timing: {single_support: 0.8, double_support: 0.1, step_height: 0.05}\n"
            "initial_double_support: 0.8\nfinal_double_support: 0.8\n")
    straight = ("name: robot check, short straight walk\n" + head + "footsteps:\n"
                "  - {side: right, x: 0.12, y: @R}\n  - {side: left, x: 0.24, y: @L}\n"
                "  - {side: right, x: 0.36, y: @R}\n  - {side: left, x: 0.36, y: @L}\n")
    narrow = ("name: robot check, short narrow walk\n" + head + "footsteps:\n"
              f"  - {{side: right, x: {step}, y: {-ny}}}\n  - {{side: left, x: {2 * step:.3f}, y: {ny}}}\n"
              f"  - {{side: right, x: {2 * step:.3f}, y: @R}}\n")
    return {"straight": straight, "narrow": narrow}


def _stance_y(config, info) -> Dict[str, float]:
    m = _Model(config, info)
    m.fk(m.half_sitting)
    y = {s: float(m.frame(info["sole_frames"][s])[1, 3]) for s in _SIDES}
    mid = 0.5 * (y["left"] + y["right"])
    return {s: round(y[s] - mid, 4) for s in _SIDES}


def _find_checker() -> Optional[str]:
    env = os.environ.get("LEGMOTION_CHECKER")
    if env and os.path.isfile(env):
        return env
    here = Path(__file__).resolve()
    for base in [Path.cwd()] + list(here.parents):
        for cand in (base / "shared" / "tools" / "check_run.py", base.parent / "shared" / "tools" / "check_run.py"):
            if cand.is_file():
                return str(cand)
    return None


def _draw(m: _Model, config, info, path: str) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Polygon

    m.fk(m.half_sitting)
    T_sole = {s: m.frame(info["sole_frames"][s]) for s in _SIDES}
    ground = 0.5 * (T_sole["left"][2, 3] + T_sole["right"][2, 3])
    shift = np.array([0.0, 0.0, -ground])
    roles = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")
    chains = {}
    for s in _SIDES:  # in the URDF's chain order (joint ids grow along a chain)
        names = sorted((m.role[(s, r)] for r in roles), key=m.model.getJointId)
        chains[s] = [np.zeros(3)] + [m.joint(n)[:3, 3] for n in names] + [T_sole[s][:3, 3]]
    joints = np.array([m.data.oMi[i].translation for i in range(2, m.model.njoints)]) + shift
    spheres = [(m.sphere_world(s) + shift, s["radius"], s.get("leg"))  # the loader's leg of the sphere's link
               for s in info["collision_spheres"]]
    polys = _polygons(info)
    soles = {}
    for s in _SIDES:
        P = np.array(polys[s], dtype=float)
        W = (T_sole[s] @ np.c_[P, np.zeros(len(P)), np.ones(len(P))].T).T[:, :3] + shift
        soles[s] = W
    clouds = []
    try:
        from legmotion.robots.urdf_geometry import link_mesh, load_urdf_tree

        tree = load_urdf_tree(info["urdf"])
        for link in sorted({s["link"] for s in info["collision_spheres"]}):
            V = np.asarray(link_mesh(tree, link).mesh.vertices)
            V = V[np.random.default_rng(0).choice(len(V), min(1500, len(V)), replace=False)]
            T = m.frame(link)
            clouds.append((V @ T[:3, :3].T + T[:3, 3] + shift))
    except Exception:  # noqa: BLE001 - meshes are optional in the drawing
        pass
    colour = {"left": "tab:blue", "right": "tab:red"}
    fig = plt.figure(figsize=(16, 5.2))
    views = [("front (looking along -x)", 1, 2), ("side (from the left)", 0, 2), ("top", 0, 1)]
    for k, (title, a, b) in enumerate(views):
        ax = fig.add_subplot(1, 4, k + 1)
        for C in clouds:
            ax.plot(C[:, a], C[:, b], ",", color="0.75")
        ax.plot(joints[:, a], joints[:, b], ".", color="0.4", ms=3)
        for s in _SIDES:
            ch = np.array(chains[s]) + shift
            ax.plot(ch[:, a], ch[:, b], "-o", color="k", ms=3, lw=1)
            ax.add_patch(Polygon(soles[s][:, [a, b]], closed=True, fill=(b != 2), alpha=0.3 if b != 2 else 1,
                                 ec=colour[s], fc=colour[s], lw=2))
        for c, r, leg in spheres:
            ax.add_patch(Circle((c[a], c[b]), r, fill=False, ec=colour.get(leg, "g"), lw=1))
        ax.set_aspect("equal")
        ax.set_title(title)
        ax.set_xlabel("xyz"[a] + " [m]")
        ax.set_ylabel("xyz"[b] + " [m]")
        if b == 2:
            ax.axhline(0.0, color="0.5", lw=0.8)
        if k == 0:
            ax.invert_xaxis()  # front view: the robot's left on the right of the picture
        ax.autoscale_view()
    ax = fig.add_subplot(1, 4, 4, projection="3d")
    u, v = np.mgrid[0:2 * np.pi:16j, 0:np.pi:9j]
    for c, r, leg in spheres:
        ax.plot_wireframe(c[0] + r * np.cos(u) * np.sin(v), c[1] + r * np.sin(u) * np.sin(v),
                          c[2] + r * np.cos(v), color=colour.get(leg, "g"), lw=0.3)
    for s in _SIDES:
        ch = np.array(chains[s]) + shift
        ax.plot(ch[:, 0], ch[:, 1], ch[:, 2], "-o", color="k", ms=2)
        S = np.vstack([soles[s], soles[s][:1]])
        ax.plot(S[:, 0], S[:, 1], S[:, 2], color=colour[s], lw=2)
    lo, hi = joints.min(axis=0), joints.max(axis=0)
    mid, half = 0.5 * (lo + hi), 0.5 * float(np.max(hi - lo))
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(0, 2 * half)
    ax.view_init(elev=15, azim=-60)
    ax.set_title("oblique")
    fig.suptitle(f"{info['name']}: half-sitting, collision spheres (red right, blue left), soles")
    fig.tight_layout()
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def check_robot(config_path: str, out_dir: str, walks: bool = True, draw: bool = True,
                progress: bool = False) -> CheckResult:
    """Checks a robot config (see the module doc). Raises RobotConfigError for a refused config."""
    from legmotion.robot_config import load_robot_config

    config, info = load_robot_config(config_path)
    m = _Model(config, info)
    lines, failures, warnings, files = [], [], [], []
    facts: dict = {"name": info["name"], "urdf": info["urdf"]}
    lines.append(f"robot {info['name']}: config valid ({os.path.abspath(config_path)})")

    # half-sitting
    m.fk(m.half_sitting)
    soles = {s: m.frame(info["sole_frames"][s]) for s in _SIDES}
    waist_h = -0.5 * (soles["left"][2, 3] + soles["right"][2, 3])
    com = np.asarray(m.pin.centerOfMass(m.model, m.data, m.q(m.half_sitting)))
    m.fk(m.half_sitting)
    hs = {}
    for s in _SIDES:
        hip, ank = m.joint(m.role[(s, "hip_pitch")])[:3, 3], m.joint(m.role[(s, "ankle_pitch")])[:3, 3]
        hs[s] = (hip, ank)
    m.fk(np.zeros(len(m.names)))
    straight = {s: float(np.linalg.norm(m.joint(m.role[(s, "hip_pitch")])[:3, 3] -
                                        m.joint(m.role[(s, "ankle_pitch")])[:3, 3])) for s in _SIDES}
    knee = {s: math.degrees(m.half_sitting[m.names.index(m.role[(s, "knee")])]) for s in _SIDES}
    margin = {s: 1.0 - float(np.linalg.norm(hs[s][0] - hs[s][1])) / straight[s] for s in _SIDES}
    vert = {s: float(hs[s][0][2] - hs[s][1][2]) for s in _SIDES}
    reach = {s: math.sqrt(max(straight[s] ** 2 - vert[s] ** 2, 0.0)) for s in _SIDES}
    facts["half_sitting"] = {"waist_height": waist_h, "com_height": float(com[2] + waist_h),
                             "knee_deg": knee, "leg_length_margin": margin,
                             "straight_leg_reach": reach, "leg_length": straight}
    lines.append(f"half-sitting: waist {waist_h:.3f} m and COM {com[2] + waist_h:.3f} m above the soles, "
                 f"knees {knee['right']:.1f}/{knee['left']:.1f} deg (right/left), leg-length margin "
                 f"{margin['right']:.1%}/{margin['left']:.1%}")
    lines.append(f"reach: a straight leg at this waist height puts the ankle {min(reach.values()):.3f} m "
                 f"ahead of the hip (hip-ankle length {min(straight.values()):.3f} m)")
    if min(margin.values()) < 0.05:
        warnings.append(f"leg-length margin {min(margin.values()):.1%} < 5%: the knees are nearly straight "
                        "in half-sitting, long steps will stretch them (lower the waist)")

    # limits
    lo, hi, vel = (np.asarray(x) for x in (config_limits(info, m)))
    lim_lines = []
    worst = (math.inf, "")
    for k, n in enumerate(m.names):
        qh = m.half_sitting[k]
        room = min(qh - lo[k], hi[k] - qh)
        worst = min(worst, (math.degrees(room), n))
        lim_lines.append(f"    {n:28s} [{math.degrees(lo[k]):7.1f}, {math.degrees(hi[k]):7.1f}] deg  "
                         f"{vel[k]:5.1f} rad/s  half-sitting {math.degrees(qh):6.1f} deg")
    facts["limits"] = {n: {"lower": float(lo[k]), "upper": float(hi[k]), "velocity": float(vel[k])}
                       for k, n in enumerate(m.names)}
    lines.append(f"limits (half-sitting is {worst[0]:.1f} deg from the nearest, on {worst[1]}):")
    lines += lim_lines
    if worst[0] < 0:
        failures.append(f"half-sitting is outside the range of {worst[1]}")
    elif worst[0] < 5:
        warnings.append(f"half-sitting is {worst[0]:.1f} deg from a limit of {worst[1]}")

    # spheres
    ds = 0.03
    m.fk(m.half_sitting)
    by_name = {s["name"]: s for s in info["collision_spheres"]}
    dmin, pair = math.inf, None
    for a, b in info["collision_pairs"]:
        sa, sb = by_name[a], by_name[b]
        d = float(np.linalg.norm(m.sphere_world(sa) - m.sphere_world(sb))) - sa["radius"] - sb["radius"]
        if d < dmin:
            dmin, pair = d, (a, b)
    facts["stance_min_sphere_distance"] = dmin
    lines.append(f"spheres: {len(info['collision_spheres'])}, {len(info['collision_pairs'])} pairs; in the "
                 f"half-sitting stance the closest pair {pair[0]}-{pair[1]} is {dmin:.3f} m apart "
                 f"(d_s {ds} m, wanted >= {ds + 0.01:.2f} m)")
    if dmin < ds:
        failures.append(f"half-sitting stance: spheres {pair[0]} and {pair[1]} are {dmin:.3f} m apart, below d_s")
    elif dmin < ds + 0.01:
        warnings.append(f"half-sitting stance: spheres {pair[0]} and {pair[1]} are {dmin:.3f} m apart, "
                        "below d_s + 1 cm")
    prot = sphere_protrusions(config, info)
    facts["protrusions"] = prot
    if prot:
        w = max(prot, key=lambda p: p["protrusion"])
        lines.append(f"feet: {len(prot)} spheres on the feet; the farthest beyond its sole (seen from above) is "
                     f"{w['name']} by {w['protrusion'] * 1000:.1f} mm (limit {MAX_PROTRUSION * 1000:.0f} mm)")
        for p in prot:
            if p["protrusion"] > MAX_PROTRUSION + 1e-4 and p.get("reason"):
                # documented in the config (collision_spheres[i].beyond_sole): a warning, with its reason
                warnings.append(f"sphere {p['name']} reaches {p['protrusion'] * 1000:.1f} mm beyond the "
                                f"{p['side']} sole (> {MAX_PROTRUSION * 1000:.0f} mm), documented in the config: "
                                f"{p['reason']}")
            elif p["protrusion"] > MAX_PROTRUSION + 1e-4:
                failures.append(f"sphere {p['name']} sticks out of the {p['side']} sole by "
                                f"{p['protrusion'] * 1000:.1f} mm (> {MAX_PROTRUSION * 1000:.0f} mm): two soles "
                                "placed the foot margin apart would bring the spheres closer than d_s")
            elif p["protrusion"] > 0.001:
                warnings.append(f"sphere {p['name']} reaches {p['protrusion'] * 1000:.1f} mm beyond the "
                                f"{p['side']} sole")
    from legmotion.robots.sphere_fit import QUALITY_INFLATION  # robot fit's bound: check warns above it

    cov = _coverage(info, m)
    facts["coverage"] = cov
    for link, q in cov.items():
        edges = (f"; {q['sole_edge_uncovered']:.0%} of the samples within 1 cm of the sole outline outside "
                 "the spheres") if "sole_edge_uncovered" in q else ""
        lines.append(f"    {link}: {q['spheres']} spheres hold the {q['mesh_source']} mesh once inflated by "
                     f"{q['coverage_error'] * 1000:.1f} mm; union volume {q['volume_ratio']:.2f}x its convex hull{edges}")
        if q["coverage_error"] > QUALITY_INFLATION + 1e-9:
            warnings.append(f"the spheres on {link} leave its {q['mesh_source']} mesh up to "
                            f"{q['coverage_error'] * 1000:.1f} mm outside them (robot fit's bound: "
                            f"{QUALITY_INFLATION * 1000:.0f} mm)")

    if draw:
        try:
            files.append(_draw(m, config, info, os.path.join(out_dir, "robot.png")))
            lines.append(f"drawing: {files[-1]}")
        except Exception as e:  # noqa: BLE001
            warnings.append(f"drawing failed: {e}")

    if walks:
        facts["walks"] = {}
        stance = _stance_y(config, info)
        checker = _find_checker()
        for kind, text in walk_scenarios(info, info.get("config_path") or os.path.abspath(config_path), prot).items():
            text = text.replace("@R", str(stance["right"])).replace("@L", str(stance["left"]))
            verdict = _walk(kind, text, out_dir, checker, progress)
            facts["walks"][kind] = verdict
            lines.append(f"walk {kind}: {verdict['line']}")
            if not verdict["passed"]:
                failures.append(f"the short {kind} walk: {verdict['line']}")
    for w in warnings:
        lines.append(f"WARNING: {w}")
    for f in failures:
        lines.append(f"FAIL: {f}")
    lines.append("robot check: " + ("PASS" if not failures else f"FAIL ({len(failures)} failed)"))
    return CheckResult(not failures, lines, facts, failures, warnings, files)


def config_limits(info, m: _Model):
    lim = info.get("joint_limits")
    if lim:
        return ([lim[n]["lower"] for n in m.names], [lim[n]["upper"] for n in m.names],
                [lim[n]["velocity"] for n in m.names])
    ids = [m.model.joints[m.model.getJointId(n)].idx_q for n in m.names]
    vids = [m.model.joints[m.model.getJointId(n)].idx_v for n in m.names]
    return (m.model.lowerPositionLimit[ids], m.model.upperPositionLimit[ids], m.model.velocityLimit[vids])


def _coverage(info, m: Optional[_Model] = None) -> dict:
    """Sphere quality per link with spheres (sphere_fit.sphere_quality); on a link rigidly attached
    to a sole frame, with that foot's sole: protrusion and the uncovered fraction at the sole edges."""
    out = {}
    try:
        from legmotion.robots.sphere_fit import Footprint, Sphere, sphere_quality, surface_samples
        from legmotion.robots.urdf_geometry import link_mesh, load_urdf_tree

        tree = load_urdf_tree(info["urdf"])
        polys = _polygons(info)
        if m is not None:
            m.fk(m.half_sitting)
        for link in sorted({s["link"] for s in info["collision_spheres"]}):
            lm = link_mesh(tree, link)
            sp = [Sphere(np.asarray(s["center"], dtype=float), float(s["radius"]))
                  for s in info["collision_spheres"] if s["link"] == link]
            P = surface_samples(lm.mesh, 0.005)
            fp = None
            for side in (_SIDES if m is not None else ()):
                sid = m.model.getFrameId(info["sole_frames"][side])
                if m.model.frames[m.model.getFrameId(link)].parentJoint == m.model.frames[sid].parentJoint:
                    fp = Footprint(np.linalg.inv(m.frame(link)) @ m.frame(info["sole_frames"][side]), polys[side])
            q = sphere_quality(P, sp, float(lm.mesh.convex_hull.volume), footprint=fp)
            q["mesh_source"] = lm.source
            out[link] = q
    except Exception:  # noqa: BLE001 - no trimesh or no meshes: coverage is not reported
        pass
    return out


def _walk(kind: str, text: str, out_dir: str, checker: Optional[str], progress: bool) -> dict:
    from legmotion.run import run_scenario
    from legmotion.scenario import load_scenario

    folder = Path(out_dir) / f"walk_{kind}"
    folder.mkdir(parents=True, exist_ok=True)
    scen = folder / "scenario.yaml"
    scen.write_text(text)
    from legmotion.scenario import ScenarioError

    try:
        res = run_scenario(load_scenario(str(scen)), str(folder / "run"), progress=progress, figures=False)
    except ScenarioError as e:
        return {"success": False, "failure": str(e), "passed": False, "line": f"refused: {e}"}
    mt = res.report.get("metrics", {})
    line = ("completed" if res.success else f"failed: {res.failure}") + \
        f"; min distance {mt.get('min_distance', float('nan')):.3f} m"
    passed = bool(res.success)
    verdict = {"success": bool(res.success), "failure": res.failure, "min_distance": mt.get("min_distance")}
    if checker:
        p = subprocess.run([sys.executable, checker, str(folder / "run"), "--scenario", str(scen)],
                           capture_output=True, text=True)
        verdict["checker_exit"] = p.returncode
        fails = [l for l in p.stdout.splitlines() if l.startswith("FAIL")]
        line += "; check_run.py " + ("PASS" if p.returncode == 0 else "FAIL: " + "; ".join(fails[:3]))
        passed = passed and p.returncode == 0
    verdict.update(passed=passed, line=line)
    return verdict


# ---------------------------------------------------------------------------------------------
# Command line (``legmotion robot check``)


def add_check_parser(robot_sub) -> None:
    p = robot_sub.add_parser(
        "check", help="validate a robot config, report its facts, draw it and walk it",
        description="Validates CONFIG, reports reach, joint limits and half-sitting facts (waist and COM "
                    "height, knee angle, leg-length margin), sphere coverage and how far foot spheres "
                    "reach beyond the soles, draws the robot (DIR/robot.png), runs a short straight and a "
                    "short narrow walk and prints each verdict. Exit 0: every check passed; 1: one failed; "
                    "2: the config was refused.")
    p.add_argument("config", metavar="CONFIG", help="robot config file (YAML) or bundled robot name")
    p.add_argument("--out", "-o", metavar="DIR", default=None,
                   help="where the drawing and the walks go (default: robot_check_<name>)")
    p.add_argument("--no-walks", action="store_true", help="skip the two walks")
    p.add_argument("--json", metavar="PATH", default=None, help="also write the facts as JSON")


def run_check(args) -> int:
    from legmotion.robot_config import RobotConfigError

    out = args.out
    if out is None:
        out = "robot_check_" + Path(str(args.config)).stem.replace("config", "").strip("_.") or "robot"
        if Path(str(args.config)).name == "config.yaml":
            out = "robot_check_" + Path(str(args.config)).resolve().parent.name
    try:
        res = check_robot(args.config, out, walks=not args.no_walks)
    except RobotConfigError as e:
        sys.stderr.write(f"{' '.join(str(e).split())}\n")
        return 2
    sys.stdout.write("\n".join(res.lines) + "\n")
    if args.json:
        Path(args.json).write_text(json.dumps(res.facts, indent=2, default=float))
    return 0 if res.passed else 1
