"""A video of a closed-loop simulation (``legmotion simulate S --closed-loop --video FILE``):
the simulated (ground-truth) robot replayed from the run's columns into MuJoCo's offscreen
renderer (``MUJOCO_GL=egl`` when no display is set), a push drawn as a red arrow on the waist
while it acts, the planned footsteps as grey outlines and the realized ones in blue.

``.gif`` is written with Pillow (a dependency of matplotlib); ``.mp4`` needs imageio with its
ffmpeg plugin (``pip install imageio imageio-ffmpeg``), and says so when it is missing."""
from __future__ import annotations

import math
import os
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

FORMATS = (".gif", ".mp4")


def check_path(path: str) -> None:
    """Refuses (ValueError naming --video) a file type that cannot be written here, before a run."""
    ext = os.path.splitext(path)[1].lower()
    if ext not in FORMATS:
        raise ValueError(f"--video: {path!r}: the file must end with {' or '.join(FORMATS)}")
    if ext == ".mp4":
        try:
            import imageio.v2  # noqa: F401
            import imageio_ffmpeg  # noqa: F401
        except ImportError:
            raise ValueError("--video: an .mp4 needs imageio and imageio-ffmpeg "
                             "(pip install imageio imageio-ffmpeg); a .gif needs nothing more") from None
    d = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(d):
        raise ValueError(f"--video: {d!r} is not a directory")


def _frames(scenario, result, fps: float, width: int, height: int, pushes: Sequence[Any],
            footsteps: Optional[List[Dict[str, Any]]], t_range=None):
    os.environ.setdefault("MUJOCO_GL", "egl")
    import mujoco

    from legmotion import run as runmod
    from legmotion.closed_loop import POSE
    from legmotion.simulate import SimulationSettings, build_model, initial_state

    prep = runmod.prepare_run(scenario)
    info = prep.robot_info
    names = list(info["joint_names"])
    sim = build_model(info["urdf"], names, dict(info["sole_frames"]), info["sole_polygon"],
                      info.get("root_link", "WAIST_LINK"), SimulationSettings(),
                      sole_polygons=info.get("sole_polygons"), locked_joints=info.get("locked_joints"))
    m = sim.model
    m.vis.global_.offwidth = max(m.vis.global_.offwidth, width)
    m.vis.global_.offheight = max(m.vis.global_.offheight, height)
    m.vis.headlight.ambient[:] = [0.45, 0.45, 0.45]
    m.vis.headlight.diffuse[:] = [0.7, 0.7, 0.7]
    d = mujoco.MjData(m)
    c = result.columns
    t = np.asarray(c["t"], dtype=float)
    waist = np.column_stack([c[f"gt_waist_{a}"] for a in POSE])
    q = np.column_stack([c[f"gt_q_{j}"] for j in names])
    renderer = mujoco.Renderer(m, height, width)
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.distance, cam.elevation, cam.azimuth = 2.4, -18.0, 150.0
    poly = np.asarray(info["sole_polygon"], dtype=float)
    root = sim.root_body
    spheres = []
    for sp in info.get("collision_spheres", []) or []:
        b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, sp["link"])
        if b >= 0:
            spheres.append(({"name": sp["name"], "center": np.asarray(sp["center"], float),
                             "radius": float(sp["radius"])}, b))
    t0, t1 = (t[0], t[-1]) if t_range is None else t_range
    times = np.arange(max(t0, t[0]), min(t1, t[-1]) + 1e-9, 1.0 / fps)
    for tf in times:
        k = int(min(len(t) - 1, np.searchsorted(t, tf)))
        initial_state(sim, d, waist[k], q[k])
        cam.lookat[:] = [waist[k, 0], waist[k, 1], 0.45]
        renderer.update_scene(d, camera=cam)
        scn = renderer.scene

        def add(kind, size, pos, mat, rgba, frm=None, to=None, width=0.004):
            if scn.ngeom >= scn.maxgeom:
                return
            g = scn.geoms[scn.ngeom]
            mujoco.mjv_initGeom(g, kind, np.asarray(size, float), np.asarray(pos, float),
                                np.asarray(mat, float).reshape(9), np.asarray(rgba, np.float32))
            if frm is not None:
                mujoco.mjv_connector(g, kind, width, np.asarray(frm, float), np.asarray(to, float))
            scn.ngeom += 1

        eye = np.eye(3).reshape(9)
        # The robot: the URDF has no visual meshes here, so its links are drawn as a skeleton
        # (capsules between the body origins), its collision spheres and its waist.
        for b in range(2, m.nbody):
            pb = m.body_parentid[b]
            if pb >= 1 and np.linalg.norm(d.xpos[b] - d.xpos[pb]) > 1e-3:
                add(mujoco.mjtGeom.mjGEOM_CAPSULE, [0.02, 0, 0], [0, 0, 0], eye, (0.75, 0.75, 0.8, 1.0),
                    d.xpos[pb], d.xpos[b], width=0.02)
        for sp, body in spheres:
            pos = d.xpos[body] + d.xmat[body].reshape(3, 3) @ sp["center"]
            add(mujoco.mjtGeom.mjGEOM_SPHERE, [sp["radius"]] * 3, pos, eye,
                (0.9, 0.6, 0.2, 0.35) if sp["name"].startswith("l") else (0.2, 0.7, 0.9, 0.35))
        add(mujoco.mjtGeom.mjGEOM_BOX, [0.08, 0.12, 0.15], d.xpos[root] + d.xmat[root].reshape(3, 3) @ [0, 0, 0.2],
            d.xmat[root], (0.8, 0.8, 0.85, 1.0))
        for fp in footsteps or []:
            for key, rgba, z in (("planned", (0.5, 0.5, 0.5, 0.6), 0.001), ("realized", (0.1, 0.3, 0.9, 0.6), 0.002)):
                p = fp.get(key)
                if not p:
                    continue
                yaw = math.radians(p.get("yaw_deg", 0.0))
                R = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
                pts = [R @ v + np.array([p["x"], p["y"]]) for v in poly]
                for a, b in zip(pts, pts[1:] + pts[:1]):
                    add(mujoco.mjtGeom.mjGEOM_CAPSULE, [0.004, 0, 0], [0, 0, 0], eye, rgba,
                        [a[0], a[1], z], [b[0], b[1], z])
        for p in pushes:
            if p.time <= tf <= p.time + p.duration:
                f = np.array([p.fx, p.fy, 0.0])
                n = np.linalg.norm(f)
                if n > 0:
                    tip = waist[k, :3]
                    tail = tip - 0.45 * f / n
                    add(mujoco.mjtGeom.mjGEOM_ARROW, [0.02, 0.02, 0.4], [0, 0, 0], eye, (0.9, 0.1, 0.1, 1.0),
                        tail, tip, width=0.025)
        yield renderer.render().copy()
    renderer.close()


def write_video(scenario, result, path: str, fps: float = 20.0, width: int = 480, height: int = 360,
                pushes: Sequence[Any] = (), footsteps: Optional[List[Dict[str, Any]]] = None,
                t_range=None, speed: float = 1.0) -> int:
    """Renders the run and writes ``path`` (.gif or .mp4); returns the number of frames.
    ``speed`` < 1 plays slower than real time (frames are taken every speed / fps s of
    simulated time and shown 1 / fps apart)."""
    check_path(path)
    frames = list(_frames(scenario, result, fps / speed, width, height, pushes, footsteps, t_range))
    if path.lower().endswith(".gif"):
        from PIL import Image
        imgs = [Image.fromarray(f).quantize(colors=96, method=Image.Quantize.MEDIANCUT) for f in frames]
        imgs[0].save(path, save_all=True, append_images=imgs[1:], duration=int(round(1000.0 / fps)), loop=0,
                     optimize=True)
    else:
        import imageio.v2 as imageio
        imageio.mimwrite(path, frames, fps=fps, macro_block_size=8)
    return len(frames)


def footstep_overlay(scenario, report: Dict[str, Any]) -> List[Dict[str, Any]]:
    """Planned (the scenario's) and realized footsteps for the overlay."""
    out = []
    realized = {}
    st = (report.get("closed_loop") or {}).get("stepper") or {}
    for L in st.get("landings", []):
        realized[L["step"]] = L["realized"]
    for k, f in enumerate(scenario.footsteps):
        out.append({"planned": {"x": f.x, "y": f.y, "yaw_deg": f.yaw_deg}, "realized": realized.get(k)})
    return out
