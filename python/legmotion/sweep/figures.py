"""Feasible-stepping maps: given landings coloured by outcome, arrows from given to realized.

One figure per combination of the parameters other than the landing (timing, robot...), one
panel per landing yaw; landings in the standing sole's frame, the standing sole drawn at the
origin.
"""
from __future__ import annotations

import itertools
import os
import re
from typing import List

import numpy as np

__all__ = ["write_figures"]

FIGURES_DIR = "figures"
_COLOURS = {"success": "#2ca02c", "modified": "#1f77b4", "failed": "#d62728",
            "other": "#000000", "refused": "#aaaaaa"}


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9.=_-]+", "_", text).strip("_") or "map"


def write_figures(spec, tbl, out_dir: str) -> List[str]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = {n: np.asarray(tbl.column(n).to_pylist(), dtype=object) for n in tbl.column_names}
    params = spec.parameters
    yaw_name = "landing_yaw_deg" if "landing_yaw_deg" in params else None
    others = [p for p in params if p not in ("landing_x", "landing_y", "landing_yaw_deg")]
    combos = sorted(set(zip(*[cols[p] for p in others]))) if others else [()]
    os.makedirs(os.path.join(out_dir, FIGURES_DIR), exist_ok=True)
    poly = _standing_polygon(spec)
    written = []
    for combo in combos:
        sel = np.ones(len(cols["point"]), dtype=bool)
        for p, v in zip(others, combo):
            sel &= cols[p] == v
        yaws = sorted(set(cols[yaw_name][sel])) if yaw_name else [None]
        ncol = min(len(yaws), 3)
        nrow = int(np.ceil(len(yaws) / ncol))
        fig, axes = plt.subplots(nrow, ncol, figsize=(5.0 * ncol, 5.0 * nrow), squeeze=False)
        for ax, yaw in itertools.zip_longest(axes.flat, yaws):
            if yaw is None and yaw_name is not None:
                ax.axis("off")
                continue
            m = sel & (cols[yaw_name] == yaw) if yaw_name else sel
            _panel(ax, cols, m, poly)
            ax.set_title(f"yaw {yaw:g} deg" if yaw is not None else "landings")
        label = ", ".join(f"{p} = {v}" for p, v in zip(others, combo))
        fig.suptitle(f"{spec.name}: {label}" if label else spec.name)
        fig.tight_layout()
        name = "map" + ("_" + _slug("_".join(f"{p}={v}" for p, v in zip(others, combo))) if combo else "") + ".png"
        path = os.path.join(out_dir, FIGURES_DIR, name)
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(os.path.join(FIGURES_DIR, name))
    return written


def _panel(ax, cols, m, poly) -> None:
    gx = cols["given_x"][m].astype(float)
    gy = cols["given_y"][m].astype(float)
    rx = cols["realized_x"][m].astype(float)
    ry = cols["realized_y"][m].astype(float)
    outcome = cols["outcome"][m]
    modified = cols["modified_by"][m] != ""
    n = max(int(m.sum()), 1)
    size = max(2.0, min(30.0, 6000.0 / n))
    groups = (("success", (outcome == "success") & ~modified, "success"),
              ("success, landing modified", (outcome == "success") & modified, "modified"),
              ("failed", outcome == "failed", "failed"),
              ("refused", outcome == "refused", "refused"),
              ("crashed / budget / timeout / error",
               np.isin(outcome, ["crashed", "cycle_budget", "timeout", "error"]), "other"))
    for label, g, colour in groups:
        if g.any():
            ax.scatter(gy[g], gx[g], s=size, c=_COLOURS[colour], marker="s", linewidths=0,
                       label=f"{label} ({int(g.sum())})")
    a = modified & np.isfinite(rx)
    if a.any():
        step = max(1, int(a.sum() // 400))  # at most about 400 arrows per panel
        k = np.nonzero(a)[0][::step]
        ax.quiver(gy[k], gx[k], ry[k] - gy[k], rx[k] - gx[k], angles="xy", scale_units="xy",
                  scale=1.0, width=0.003, color="#333333", alpha=0.8)
    if poly is not None:
        closed = np.vstack([poly, poly[:1]])
        ax.plot(closed[:, 1], closed[:, 0], "k-", lw=1.5)
    ax.set_xlabel("landing y [m] (standing sole frame)")
    ax.set_ylabel("landing x [m]")
    ax.set_aspect("equal")
    ax.invert_xaxis()  # y to the left, as seen from above with x up
    ax.legend(loc="lower left", fontsize=7, markerscale=1.5)


def _standing_polygon(spec):
    try:
        from legmotion.robot_config import load_robot_config
        from legmotion.sweep.spec import resolve_robot
        from legmotion.sweep.spec import standing_sole
        _, info = load_robot_config(resolve_robot(str(spec.base.get("robot")), spec.base_dir))
        side, _ = standing_sole(spec.base, spec.step)
        return np.asarray((info.get("sole_polygons") or {}).get(side, info["sole_polygon"]), dtype=float)
    except Exception:  # noqa: BLE001 - the outline is decoration
        return None
