"""The figures of a run (PNG, matplotlib's Agg canvas), after the paper's Fig. 5-7, 10-12, 15-17.

Written into ``DIR/figures/`` for every run, also a failed one:

==========================  ===========================================================  =========
file                        content                                                      paper
==========================  ===========================================================  =========
foot_trajectories.png       top view: sole paths, given (dotted) and realized footprints  5, 10, 11
knee_velocity_ratio.png     knee velocity / limit, SS/DS boundaries                       6
distances.png               sphere-pair distances: minimum over pairs, knee pairs, d_s    7, 12
waist_height.png            waist height and its reference                                12
cycle_time.png              computation time per control cycle                            15
zmp_lateral.png             COG generator ZMP (thick) against the multi-body ZMP (thin)   16
zmp_plan.png                planned ZMP against the COG generator's                       17
landing_corrections.png     each landing change: when (before its touch-down), how far   10, 17
==========================  ===========================================================  =========

:func:`write_figures` takes the columns of trajectory.csv as arrays; :func:`figures_from_run`
redraws them from a run directory alone.
"""
from __future__ import annotations

import io
import json
import math
import os
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

__all__ = ["FIGURE_NAMES", "write_figures", "figures_from_run", "load_trajectory"]

FIGURE_NAMES = ("foot_trajectories.png", "knee_velocity_ratio.png", "distances.png",
                "waist_height.png", "cycle_time.png", "zmp_lateral.png", "zmp_plan.png",
                "landing_corrections.png")
_DPI = 120
_LEFT, _RIGHT = "tab:blue", "tab:red"
_BUDGET_US = 3000.0  # the paper's real-time budget for the generator on HRP-2 [us]


def _save(fig: Figure, path: str) -> None:
    from legmotion.run_folder import write_file_atomic

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=_DPI)
    write_file_atomic(path, buf.getvalue())


def _phase_boundaries(t: np.ndarray, support: Sequence[str]) -> List[float]:
    """Times where the support changes between single and double support."""
    s = np.asarray(support, dtype=object)
    if len(s) < 2:
        return []
    single = np.array([x != "double" for x in s])
    k = np.nonzero(single[1:] != single[:-1])[0] + 1
    return [float(t[i]) for i in k]


def _boundaries(ax, bounds: List[float]) -> None:
    for b in bounds:
        ax.axvline(b, color="0.6", linestyle=":", linewidth=0.8, zorder=0)


def _title(report: dict, what: str) -> str:
    name = report.get("scenario") or ""
    status = "" if report.get("success", True) else "  [walk failed]"
    return f"{what}\n{name}{status}" if name else what


def _sole_outline(polygon, x, y, yaw_deg) -> np.ndarray:
    p = np.asarray(polygon, dtype=float).reshape(-1, 2)
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    R = np.array([[c, -s], [s, c]])
    return p @ R.T + np.array([x, y])


def _yaw_from_quaternion(qx, qy, qz, qw):
    return np.degrees(np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz)))


def _foot_trajectories(cols, report, footprints, path):
    fig = Figure(figsize=(8.0, 6.0))
    ax = fig.add_subplot(1, 1, 1)
    poly = (report.get("robot") or {}).get("sole_polygon") or \
        [[0.14, 0.069], [-0.077, 0.069], [-0.077, -0.069], [0.14, -0.069]]
    foot_poly = {s: ((report.get("robot") or {}).get("sole_polygons") or {}).get(s, poly) for s in ("left", "right")}
    for prefix, color, label in (("lsole", _LEFT, "left sole"), ("rsole", _RIGHT, "right sole")):
        poly = foot_poly["left" if prefix == "lsole" else "right"]
        x, y = cols[f"{prefix}_x"], cols[f"{prefix}_y"]
        ax.plot(x, y, color=color, linewidth=1.2, label=f"{label} path")
        if len(x):
            yaw = _yaw_from_quaternion(cols[f"{prefix}_qx"][0], cols[f"{prefix}_qy"][0],
                                       cols[f"{prefix}_qz"][0], cols[f"{prefix}_qw"][0])
            ax.add_patch(Polygon(_sole_outline(poly, x[0], y[0], yaw), closed=True, fill=True,
                                 facecolor=color, alpha=0.12, edgecolor=color, linewidth=0.8))
    labelled = set()
    for fp in footprints:
        color = _LEFT if fp["side"] == "left" else _RIGHT
        poly = foot_poly.get(fp["side"], poly)
        g, r = fp["given"], fp["realized"]
        lab_g = "given" if "given" not in labelled else None
        lab_r = "realized" if "realized" not in labelled else None
        labelled.update({"given", "realized"})
        ax.add_patch(Polygon(_sole_outline(poly, g["x"], g["y"], g["yaw_deg"]), closed=True,
                             fill=False, edgecolor=color, linestyle=":", linewidth=1.2, label=lab_g))
        ax.add_patch(Polygon(_sole_outline(poly, r["x"], r["y"], r["yaw_deg"]), closed=True,
                             fill=False, edgecolor=color, linestyle="-", linewidth=1.2, label=lab_r))
        ax.annotate(str(fp["step"]), (r["x"], r["y"]), color=color, fontsize=8,
                    ha="center", va="center")
        if fp.get("modified_by"):
            ax.annotate("", xy=(r["x"], r["y"]), xytext=(g["x"], g["y"]),
                        arrowprops={"arrowstyle": "->", "color": "0.3", "linewidth": 0.8})
    ax.set_aspect("equal", adjustable="datalim")
    ax.autoscale_view()
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, linewidth=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(_title(report, "Foot trajectories and footprints (dotted: given, solid: realized)"),
                 fontsize=10)
    fig.tight_layout()
    _save(fig, path)


def _knee_indices(joint_names: Sequence[str], roles: Optional[dict] = None) -> List[int]:
    """The knees by role (report.json's robot.joint_roles: {joint: {leg, role}}), never by name or
    position in the joint list; a report without roles draws no knee."""
    return [i for i, j in enumerate(joint_names) if ((roles or {}).get(j) or {}).get("role") == "knee"]


def _knee_velocity_ratio(cols, report, joint_names, vmax, path):
    fig = Figure(figsize=(8.0, 4.5))
    ax = fig.add_subplot(1, 1, 1)
    t = cols["t"]
    bounds = _phase_boundaries(t, cols["support"])
    if len(t) >= 2 and vmax is not None:
        roles = (report.get("robot") or {}).get("joint_roles")
        for i, color in zip(_knee_indices(joint_names, roles), (_RIGHT, _LEFT, "k", "g")):
            q = cols[f"q_{joint_names[i]}"]
            ratio = np.diff(q) / np.diff(t) / vmax[i]
            ax.plot(t[1:], ratio, color=color, linewidth=1.0, label=joint_names[i])
    ax.axhline(1.0, color="k", linestyle="--", linewidth=0.8, label="limit")
    ax.axhline(-1.0, color="k", linestyle="--", linewidth=0.8)
    _boundaries(ax, bounds)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("joint velocity / limit")
    ax.set_ylim(-1.15, 1.15)
    ax.grid(True, linewidth=0.3)
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title(_title(report, "Knee joint velocities against their limits (dotted: SS/DS)"),
                 fontsize=10)
    fig.tight_layout()
    _save(fig, path)


def _sphere_groups(report: dict) -> Tuple[List[int], List[int]]:
    """(knee pairs, foot pairs): indices of the collision pairs between the two shanks' spheres
    nearest the knee (two per shank), and between spheres on the two feet.

    A sphere is on a shank when its link moves with the knee joint and on a foot when its link
    moves with an ankle joint (joints by role, report.json's robot.joint_roles; a report without
    roles gives no group)."""
    robot = report.get("robot") or {}
    spheres = robot.get("collision_spheres") or []
    pairs = robot.get("collision_pairs") or []
    by_name = {s["name"]: s for s in spheres}
    group = {}
    try:
        import pinocchio as pin

        model = pin.buildModelFromUrdf(robot["urdf"])
        joint_group = {}
        roles = robot.get("joint_roles")
        if roles:  # by role, whatever the chain order: links on the knee, links on an ankle joint
            for j, r in roles.items():
                leg = 0 if r["leg"] == "right" else 6
                if r["role"] == "knee":
                    joint_group[model.getJointId(j)] = ("shank", leg)
                elif r["role"] in ("ankle_pitch", "ankle_roll"):
                    joint_group[model.getJointId(j)] = ("foot", leg)
        for s in spheres:
            if model.existFrame(s["link"]):
                g = joint_group.get(model.frames[model.getFrameId(s["link"])].parentJoint)
                if g:
                    group[s["name"]] = g
    except Exception:  # noqa: BLE001 - no URDF or no Pinocchio: no groups (the figure keeps its minimum)
        group = {}
    knee_spheres = set()
    for leg in (0, 6):
        shank = [n for n, g in group.items() if g == ("shank", leg)]
        shank.sort(key=lambda n: float(np.linalg.norm(by_name[n]["center"])))
        knee_spheres.update(shank[:2])
    knee, foot = [], []
    for k, (a, b) in enumerate(pairs):
        ga, gb = group.get(a), group.get(b)
        if not ga or not gb or ga[1] == gb[1]:
            continue
        if a in knee_spheres and b in knee_spheres:
            knee.append(k)
        elif ga[0] == gb[0] == "foot":
            foot.append(k)
    return knee, foot


def _distances(cols, report, pair_distances, path):
    fig = Figure(figsize=(8.0, 4.5))
    ax = fig.add_subplot(1, 1, 1)
    t = cols["t"]
    robot = report.get("robot") or {}
    pairs = robot.get("collision_pairs") or []
    if pair_distances is not None and pair_distances.size and len(pairs) == pair_distances.shape[1]:
        knee, foot = _sphere_groups(report)
        if foot:
            ax.plot(t, np.min(pair_distances[:, foot], axis=1), color="tab:blue", linewidth=1.2,
                    label="feet (minimum over foot pairs)")
        for k, style in zip(knee, ("-", "--", "-.", ":")):
            a, b = pairs[k]
            ax.plot(t, pair_distances[:, k], color="tab:green", linestyle=style, linewidth=0.9,
                    label=f"knees: {a} - {b}")
    ax.plot(t, cols["min_distance"], color="k", linewidth=1.8, label="minimum over all pairs")
    ds = robot.get("safety_distance")
    if ds is not None:
        ax.axhline(ds, color="tab:red", linestyle="--", linewidth=1.0, label=f"d_s = {ds:g} m")
    _boundaries(ax, _phase_boundaries(t, cols["support"]))
    ax.set_xlabel("t [s]")
    ax.set_ylabel("distance between sphere surfaces [m]")
    ax.grid(True, linewidth=0.3)
    ax.legend(loc="upper right", fontsize=7, ncol=2)
    ax.set_title(_title(report, "Distances of the collision pairs (dotted verticals: SS/DS)"),
                 fontsize=10)
    fig.tight_layout()
    _save(fig, path)


def _waist_height(cols, report, path):
    fig = Figure(figsize=(8.0, 4.0))
    ax = fig.add_subplot(1, 1, 1)
    t = cols["t"]
    ax.plot(t, cols["waist_z"], color="k", linewidth=1.4, label="waist height")
    if "waist_ref_z" in cols:
        ax.plot(t, cols["waist_ref_z"], color="tab:green", linestyle="--", linewidth=1.0,
                label="reference")
    _boundaries(ax, _phase_boundaries(t, cols["support"]))
    ax.set_xlabel("t [s]")
    ax.set_ylabel("waist height [m]")
    ax.grid(True, linewidth=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(_title(report, "Waist height"), fontsize=10)
    fig.tight_layout()
    _save(fig, path)


def _cycle_time(cols, report, path):
    fig = Figure(figsize=(8.0, 4.0))
    ax = fig.add_subplot(1, 1, 1)
    t = cols["t"][1:]
    if "time_us_total" in cols and len(t):
        total = cols["time_us_total"][1:]
        for stage, color in (("qp", "tab:blue"), ("kinematics", "tab:green"), ("cog", "tab:orange")):
            key = f"time_us_{stage}"
            if key in cols and np.any(cols[key][1:] > 0):
                ax.plot(t, cols[key][1:], color=color, linewidth=0.6, alpha=0.8, label=stage)
        ax.plot(t, total, color="k", linewidth=0.9, label="total")
        finite = total[np.isfinite(total)]
        if finite.size:
            ax.text(0.01, 0.03, f"median {np.median(finite):.1f} us, p99 "
                    f"{np.percentile(finite, 99):.1f} us, max {np.max(finite):.1f} us",
                    transform=ax.transAxes, va="bottom", fontsize=8)
        ax.axhline(_BUDGET_US, color="tab:red", linestyle="--", linewidth=1.0,
                   label=f"real-time budget {_BUDGET_US / 1000:g} ms")
        ax.set_yscale("log")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("computation time per cycle [us]")
    ax.grid(True, linewidth=0.3)
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(_title(report, "Computation time of the pattern generator"), fontsize=10)
    fig.tight_layout()
    _save(fig, path)


def _zmp_pair(cols, report, path, a: str, b: str, label_a: str, label_b: str, what: str):
    fig = Figure(figsize=(8.0, 6.0))
    t = cols["t"]
    bounds = _phase_boundaries(t, cols["support"])
    for k, (axis, name) in enumerate((("y", "lateral"), ("x", "forward"))):
        ax = fig.add_subplot(2, 1, k + 1)
        ax.plot(t, cols[f"{a}_{axis}"], color="k", linewidth=2.2, label=label_a)
        ax.plot(t, cols[f"{b}_{axis}"], color="tab:red", linewidth=0.9, label=label_b)
        _boundaries(ax, bounds)
        ax.set_ylabel(f"{name} ZMP {axis} [m]")
        ax.grid(True, linewidth=0.3)
        ax.legend(loc="best", fontsize=8)
        if k == 0:
            ax.set_title(_title(report, what), fontsize=10)
    ax.set_xlabel("t [s]")
    fig.tight_layout()
    _save(fig, path)


_CAUSE_STYLE = {"request": ("k", "s"), "overlap": ("tab:orange", "D"), "reach": ("tab:red", "o"),
                "prediction": ("tab:green", "^"), "landed": ("tab:gray", "."), }


def _landing_corrections(report, footprints, path):
    """Every change of a commanded landing (footprints.json "corrections"): its time against the
    step's touch-down, and how far it moved the landing (the paper's Fig. 17 is about the late
    ones). A change merged over consecutive cycles is a segment from its first to its last cycle."""
    fig = Figure(figsize=(8.0, 4.5))
    ax = fig.add_subplot(1, 1, 1)
    seen = set()
    n = 0
    for fp in footprints or []:
        for c in fp.get("corrections") or []:
            color, marker = _CAUSE_STYLE.get(c["cause"], ("tab:purple", "x"))
            t0, t1 = c["t_first"] - c["touch_down"], c["t_last"] - c["touch_down"]
            d = 100.0 * math.hypot(c["to"]["x"] - c["from"]["x"], c["to"]["y"] - c["from"]["y"])
            label = c["cause"] if c["cause"] not in seen else None
            seen.add(c["cause"])
            if t1 > t0:
                ax.plot([t0, t1], [d, d], color=color, linewidth=2.0)
            ax.plot([t1], [d], marker=marker, color=color, linestyle="none", label=label)
            ax.annotate(str(fp["step"]), (t1, d), textcoords="offset points", xytext=(3, 3), fontsize=7)
            n += 1
    ax.axvline(0.0, color="k", linewidth=0.8)
    ax.axvspan(-0.15, 0.0, color="tab:red", alpha=0.08, label="last 0.15 s before touch-down")
    ax.set_xlabel("time of the change - time of the step's touch-down [s]")
    ax.set_ylabel("landing moved by [cm]")
    ax.grid(True, linewidth=0.3)
    if n == 0:
        ax.text(0.5, 0.5, "no landing changed", transform=ax.transAxes, ha="center")
    ax.legend(loc="best", fontsize=8)
    ax.set_title(_title(report, "Landing corrections (numbers: steps)"), fontsize=10)
    fig.tight_layout()
    _save(fig, path)


def _placeholder(path, report, name, error):
    fig = Figure(figsize=(6.0, 2.0))
    fig.text(0.02, 0.5, f"{name}: could not be drawn\n{error}"[:400], fontsize=8, va="center")
    _save(fig, path)


def write_figures(out_dir: str, cols: Dict[str, np.ndarray], report: dict, footprints: list,
                  pair_distances: Optional[np.ndarray] = None,
                  velocity_limits: Optional[np.ndarray] = None) -> Tuple[List[str], List[str]]:
    """Writes every figure into ``out_dir/figures``; returns (paths, errors).

    ``cols``: the columns of trajectory.csv (numeric ones as float arrays); ``pair_distances``
    (N, P): distances of ``report["robot"]["collision_pairs"]``; ``velocity_limits`` in
    ``joint_names`` order. A figure that cannot be drawn is written as a note naming the error.
    """
    folder = os.path.join(out_dir, "figures")
    os.makedirs(folder, exist_ok=True)
    joint_names = list((report.get("robot") or {}).get("joint_names") or [])
    vmax = None if velocity_limits is None else np.asarray(velocity_limits, dtype=float)
    jobs = {
        "foot_trajectories.png": lambda p: _foot_trajectories(cols, report, footprints, p),
        "knee_velocity_ratio.png": lambda p: _knee_velocity_ratio(cols, report, joint_names, vmax, p),
        "distances.png": lambda p: _distances(cols, report, pair_distances, p),
        "waist_height.png": lambda p: _waist_height(cols, report, p),
        "cycle_time.png": lambda p: _cycle_time(cols, report, p),
        "zmp_lateral.png": lambda p: _zmp_pair(
            cols, report, p, "zmp_ref", "zmp", "COG pattern generator (zmp_ref)",
            "multi-body model (zmp)", "ZMP of the COG generator and of the multi-body model"),
        "zmp_plan.png": lambda p: _zmp_pair(
            cols, report, p, "zmp_plan", "zmp_ref", "planned (zmp_plan)",
            "COG pattern generator (zmp_ref)", "Planned ZMP and the COG generator's ZMP"),
        "landing_corrections.png": lambda p: _landing_corrections(report, footprints, p),
    }
    paths, errors = [], []
    for name in FIGURE_NAMES:
        path = os.path.join(folder, name)
        try:
            jobs[name](path)
        except Exception as e:  # noqa: BLE001 - every figure is written
            errors.append(f"figures/{name}: {type(e).__name__}: {e}")
            _placeholder(path, report, name, e)
        paths.append(path)
    return paths, errors


def needed_columns(joint_names: Sequence[str]) -> List[str]:
    """The trajectory.csv columns the figures read (the others are not loaded)."""
    from legmotion.recorder import trajectory_columns

    return [c for c in trajectory_columns(joint_names)
            if not c.startswith(("qdot_", "relaxation_", "swing_ref_"))]


def figures_from_run(run_dir: str) -> Tuple[List[str], List[str]]:
    """Redraws the figures of a run folder from its files alone."""
    from legmotion.multibody_zmp import MultibodyModel
    from legmotion.run_folder import read_run

    run = read_run(run_dir)
    cols, report, footprints = run.columns, run.report, run.footprints
    robot = report["robot"]
    pair_distances, vmax = None, None
    try:
        mb = MultibodyModel.from_robot_info(robot)
        names = robot["joint_names"]
        q = run.stack(f"q_{j}" for j in names)
        pair_distances = mb.sphere_pair_distances(mb.configurations(run.pose("waist"), q),
                                                  robot["collision_spheres"],
                                                  robot["collision_pairs"])
        vmax = mb.velocity_limits
    except Exception:  # noqa: BLE001 - draw what the files allow
        pass
    return write_figures(run_dir, cols, report, footprints, pair_distances, vmax)
