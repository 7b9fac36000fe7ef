"""Push sweeps: the survivable impulse per direction, and its polar figure.

``survivable_impulse(spec, table)``: for every combination of the swept parameters other than the
push's size (``push_impulse`` or ``push_force``), the largest swept impulse the robot survives
with every smaller one survived too (the rule of :func:`legmotion.survival.survivable_impulse`:
the answer stays below the first failure; a success above a failure is listed, not hidden).

``write_figures``: one polar figure per combination of the parameters other than the push's
direction and size (controller, push time...): each point at the direction of its force (world
axes, x up) and at its impulse, coloured survived / did not survive but stayed up / fell; the
survivable impulse per direction drawn as a line.
"""
from __future__ import annotations

import os
import re
from typing import Any, Dict, List

import numpy as np

__all__ = ["survivable_impulse", "write_figures"]

FIGURES_DIR = "figures"
_SIZE = ("push_impulse", "push_force")
_DIRECTION = ("push_direction", "push_direction_deg")


def _columns(tbl) -> Dict[str, np.ndarray]:
    return {n: np.asarray(tbl.column(n).to_pylist(), dtype=object) for n in tbl.column_names}


def _impulse(cols) -> np.ndarray:
    """The impulse of each point's push as asked [N s] (|F| * duration)."""
    fx = cols["applied_fx"].astype(float)
    fy = cols["applied_fy"].astype(float)
    return np.hypot(fx, fy) * cols["applied_duration"].astype(float)


def _groups(cols, names: List[str]):
    if not names:
        yield (), np.ones(len(cols["point"]), dtype=bool)
        return
    for combo in sorted(set(zip(*[cols[p] for p in names])), key=lambda c: tuple(map(str, c))):
        sel = np.ones(len(cols["point"]), dtype=bool)
        for p, v in zip(names, combo):
            sel &= cols[p] == v
        yield combo, sel


def survivable_impulse(spec, tbl) -> List[Dict[str, Any]]:
    """One entry per combination of the other parameters: survivable impulse [N s], first
    failure, the impulses survived above it; empty when the push's size is not swept."""
    params = spec.parameters
    size = next((p for p in _SIZE if p in params), None)
    if size is None:
        return []
    cols = _columns(tbl)
    imp = _impulse(cols)
    others = [p for p in params if p != size]
    out = []
    for combo, sel in _groups(cols, others):
        k = np.nonzero(sel)[0]
        k = k[np.argsort(imp[k], kind="stable")]
        ok = [bool(cols["survived"][j]) and cols["outcome"][j] in ("success", "failed") for j in k]
        first_fail = next((imp[j] for j, s in zip(k, ok) if not s), None)
        below = [imp[j] for j, s in zip(k, ok) if s and (first_fail is None or imp[j] < first_fail)]
        above = [float(imp[j]) for j, s in zip(k, ok) if s and first_fail is not None and imp[j] > first_fail]
        entry = {p: (v if isinstance(v, str) else float(v)) for p, v in zip(others, combo)}
        if "push_direction" in others or "push_direction_deg" in others:
            entry["direction_deg"] = float(cols["applied_direction_deg"][k[0]]) if len(k) else None
        entry.update(survivable_impulse=float(max(below)) if below else 0.0,
                     first_failure=None if first_fail is None else float(first_fail),
                     largest_swept=float(imp[k[-1]]) if len(k) else None,
                     successes_above_a_failure=above)
        out.append(entry)
    return out


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9.=_-]+", "_", text).strip("_") or "pushes"


def write_figures(spec, tbl, out_dir: str) -> List[str]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cols = _columns(tbl)
    params = spec.parameters
    imp = _impulse(cols)
    ang = np.radians(cols["applied_direction_deg"].astype(float))
    survived = cols["survived"].astype(bool)
    up = cols["stayed_up"].astype(bool)
    ran = np.isin(cols["outcome"], ["success", "failed"])
    others = [p for p in params if p not in _SIZE + _DIRECTION]
    size = next((p for p in _SIZE if p in params), None)
    os.makedirs(os.path.join(out_dir, FIGURES_DIR), exist_ok=True)
    written = []
    for combo, sel in _groups(cols, others):
        fig = plt.figure(figsize=(6.0, 6.0))
        ax = fig.add_subplot(projection="polar")
        ax.set_theta_zero_location("N")  # world +x up, +y to the left (seen from above)
        ax.set_theta_direction(1)
        for label, g, colour in (("survived", ran & survived, "#2ca02c"),
                                 ("not survived, stayed up", ran & ~survived & up, "#ff7f0e"),
                                 ("fell", ran & ~survived & ~up, "#d62728"),
                                 ("refused / error / crashed / timeout", ~ran, "#777777")):
            m = sel & g
            if m.any():
                ax.scatter(ang[m], imp[m], s=28, c=colour, label=f"{label} ({int(m.sum())})", zorder=3)
        if size is not None:
            dirs = sorted(set(np.round(ang[sel], 9)))
            bound = []
            for a in dirs:
                m = sel & (np.round(ang, 9) == a)
                k = np.nonzero(m)[0]
                k = k[np.argsort(imp[k], kind="stable")]
                r = 0.0
                for j in k:
                    if not (ran[j] and survived[j]):
                        break
                    r = imp[j]
                bound.append((a, r))
            if len(bound) > 1:
                bound.append(bound[0])
                ax.plot([b[0] for b in bound], [b[1] for b in bound], "-", color="#2ca02c", lw=1.2,
                        label="survivable impulse")
        ax.set_rlabel_position(22.5)
        ax.set_title("push impulse [N s] over its direction (world, x up)", fontsize=9)
        label = ", ".join(f"{p} = {v}" for p, v in zip(others, combo))
        fig.suptitle(f"{spec.name}: {label}" if label else spec.name, fontsize=10)
        ax.legend(loc="lower left", bbox_to_anchor=(-0.12, -0.14), fontsize=7)
        name = "pushes" + ("_" + _slug("_".join(f"{p}={v}" for p, v in zip(others, combo))) if combo else "") + ".png"
        path = os.path.join(out_dir, FIGURES_DIR, name)
        fig.savefig(path, dpi=110, bbox_inches="tight")
        plt.close(fig)
        written.append(os.path.join(FIGURES_DIR, name))
    return written
