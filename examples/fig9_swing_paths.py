"""Swing-leg paths and trajectories around the support foot, like Fig. 9 of Kanehiro et al. 2010.

Support: left foot at the origin. Swing: right foot from behind-right (nominal stance, 0.19 m)
to a landing ahead; (a)-(c) fixed landings from normal to crossed, (d) a landing moved mid-swing
from a normal to a crossed position. Gray: the forbidden region of the swing sole origin
(support sole grown by the margin (+) inverted swing sole); arrow: the outside half-line; thin:
the two candidate shortest paths at lift-off; thick: the chosen one; dotted: the swing
reference; crosses: landings (moved out of the region by Section V-A when needed).

Usage: python examples/fig9_swing_paths.py [output.png]   (default out/fig9_swing_paths.png)
"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import legmotion as lm  # noqa: E402

DT = 0.005
SINGLE_SUPPORT = 0.7
STEP_HEIGHT = 0.07
MARGIN = 0.03
SOLE = np.array([[0.14, 0.069], [-0.077, 0.069], [-0.077, -0.069], [0.14, -0.069]])

SUPPORT = lm.Pose2(0.0, 0.0, 0.0)
START = lm.Pose2(-0.25, -0.19, 0.0)
CASES = [
    ("(a) normal", [(0, lm.Pose2(0.25, -0.19, 0.0))]),
    ("(b) narrow", [(0, lm.Pose2(0.25, -0.05, 0.0))]),
    ("(c) crossed", [(0, lm.Pose2(0.28, 0.08, 0.2))]),
    ("(d) changed mid-swing", [(0, lm.Pose2(0.25, -0.19, 0.0)), (50, lm.Pose2(0.28, 0.08, 0.2))]),
]


def closed(points):
    return np.vstack([points, points[:1]])


def sole_outline(sole, pose):
    return closed(sole.transformed(pose).vertices)


def simulate(sole, landings):
    """Runs one swing; landings is [(cycle, pose)], the first at lift-off."""
    traj = lm.SwingTrajectory(sole, lm.SwingSettings())
    first = lm.resolve_overlap(SUPPORT, landings[0][1], sole, MARGIN).landing
    traj.start(lm.Side.Right, SUPPORT, START, first, SINGLE_SUPPORT, STEP_HEIGHT)
    snapshots = [(traj.forbidden_region(), traj.candidate_path(0), traj.candidate_path(1),
                  traj.chosen_path(), first)]
    positions = [np.array([START.x, START.y])]
    k = 0
    while not traj.finished():
        for cycle, pose in landings[1:]:
            if cycle == k:
                landing = lm.resolve_overlap(SUPPORT, pose, sole, MARGIN).landing
                if traj.set_landing(landing):
                    snapshots.append((traj.forbidden_region(), traj.candidate_path(0),
                                      traj.candidate_path(1), traj.chosen_path(), landing))
        positions.append(traj.update().position[:2])
        k += 1
    return traj, snapshots, np.array(positions)


def draw(ax, title, sole, landings):
    traj, snapshots, xy = simulate(sole, landings)
    region = snapshots[0][0]
    ax.fill(*closed(region.vertices).T, color="0.85", zorder=0, label="forbidden region")
    ax.plot(*sole_outline(sole, SUPPORT).T, color="k", lw=1.0, label="support sole (left)")
    ax.plot(*sole_outline(sole, START).T, color="0.5", lw=0.8, ls="--")
    origin, direction = traj.half_line_origin(), traj.half_line_direction()
    ax.annotate("", xy=origin + 0.4 * direction, xytext=origin,
                arrowprops=dict(arrowstyle="->", color="tab:red", lw=1.2))
    ax.plot([], [], color="tab:red", label="outside half-line")
    styles = ["tab:blue", "tab:green"]
    for i, (reg, p0, p1, chosen, landing) in enumerate(snapshots):
        if i > 0:
            ax.plot(*closed(reg.vertices).T, color="0.6", lw=0.6, ls=":")
        for p in (p0, p1):
            ax.plot(*p.vertices.T, color=styles[i % 2], lw=0.7, alpha=0.6)
        ax.plot(*chosen.vertices.T, color=styles[i % 2], lw=2.5,
                label="chosen path" if i == 0 else "chosen path after the change")
        ax.plot(landing.x, landing.y, "x", color="k", ms=9, mew=2)
        ax.plot(*sole_outline(sole, landing).T, color="0.5", lw=0.8, ls="--")
    ax.plot(xy[:, 0], xy[:, 1], ":", color="tab:orange", lw=2.0, label="swing trajectory",
            zorder=5)
    ax.set_title(title)
    ax.set_aspect("equal")
    ax.set_xlim(-0.45, 0.5)
    ax.set_ylim(-0.35, 0.45)
    ax.grid(True, lw=0.3)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def main(argv):
    out = argv[1] if len(argv) > 1 else os.path.join("out", "fig9_swing_paths.png")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    sole = lm.ConvexPolygon.from_points(SOLE)
    fig, axes = plt.subplots(2, 2, figsize=(11, 9.5))
    for ax, (title, landings) in zip(axes.flat, CASES):
        draw(ax, title, sole, landings)
    axes.flat[-1].legend(loc="upper left", fontsize=7)
    fig.suptitle("Swing paths around the support foot (support: left foot; swing: right foot)")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    main(sys.argv)
