"""Whole-walk column arrays for the closed-loop simulation (``legmotion.closed_loop``), which
records every cycle in memory and writes its folder at the end.

Transitional: ``legmotion run`` and user loops record through :class:`legmotion.recorder.RunRecorder`
(streamed rows, the in-process verdict); the closed loop moves onto it next, and this module goes.
"""
from __future__ import annotations

import math
from collections import Counter
from typing import Any, Dict, List, Sequence

import numpy as np

from legmotion.multibody_zmp import quaternions_from_rotations
from legmotion.recorder import (POSE_SUFFIXES, STAGES, _percentiles, _pose_dict,  # noqa: F401
                                footprint_entries)
from legmotion.run_folder import FOOTPRINTS_FILE, REPORT_FILE, TRAJECTORY_FILE  # noqa: F401
from legmotion.run_folder import dump_json as _dump_json  # noqa: F401

_PHASE_NAMES = {"InitialDouble": "initial_double", "Single": "single", "Double": "double",
                "FinalDouble": "final_double"}
_ZMP_EDGE = 3


def _enum_name(value: Any) -> str:
    name = getattr(value, "name", None)
    return str(name) if name is not None else str(value)


def _side_name(side: Any) -> str:
    return _enum_name(side).lower()


def _status_word(status: Any) -> str:
    if isinstance(status, str):
        return status
    return _enum_name(status).lower()


class _Recorder:
    """Copies each cycle's output (the generator reuses its output object)."""

    def __init__(self, swing_sides: Sequence[str]):
        self.swing_sides = list(swing_sides)
        self.rows: Dict[str, list] = {k: [] for k in (
            "t", "support", "generator_support", "phase", "step", "q", "qdot", "waist", "lsole", "rsole", "cog",
            "zmp_ref", "zmp_plan", "waist_reference", "swing_reference", "relaxation",
            "min_distance", "qp_status", "footprints_changed", "time_us")}

    def add(self, out) -> None:
        r = self.rows
        r["t"].append(float(out.t))
        phase = _PHASE_NAMES.get(_enum_name(out.phase.kind), _enum_name(out.phase.kind))
        step = int(out.phase.step)
        own = "double" if bool(out.double_support) else _side_name(out.support)
        # The support column follows the phase of the row's time: in single support the foot
        # that does not swing. The generator's own field (the frame of the cycle's QP) is kept
        # in generator_support.
        if phase == "single" and 0 <= step < len(self.swing_sides):
            support = "right" if self.swing_sides[step] == "left" else "left"
        elif phase == "single":
            support = own
        else:
            support = "double"
        r["support"].append(support)
        r["generator_support"].append(_side_name(out.support))
        r["phase"].append(phase)
        r["step"].append(step)
        for key, attr in (("q", "q"), ("qdot", "qdot"), ("waist", "waist"), ("lsole", "left_sole"),
                          ("rsole", "right_sole"), ("cog", "cog"), ("zmp_ref", "zmp_ref"),
                          ("zmp_plan", "zmp_plan"), ("waist_reference", "waist_reference"),
                          ("swing_reference", "swing_reference"), ("relaxation", "relaxation")):
            r[key].append(np.array(getattr(out, attr), dtype=float))
        r["min_distance"].append(float(out.min_distance))
        r["qp_status"].append(_status_word(out.qp_status))
        r["footprints_changed"].append(bool(out.footprints_changed))
        tu = out.time_us
        r["time_us"].append([float(getattr(tu, s, math.nan)) for s in STAGES])

    def __len__(self):
        return len(self.rows["t"])

    def arrays(self) -> Dict[str, np.ndarray]:
        out = {}
        for k, v in self.rows.items():
            if k in ("support", "generator_support", "phase", "qp_status"):
                out[k] = np.array(v, dtype=object)
            else:
                out[k] = np.array(v)
        return out




def _pose_columns(h: np.ndarray) -> np.ndarray:
    """(N, 4, 4) -> (N, 7): x, y, z, qx, qy, qz, qw."""
    h = h.reshape(-1, 4, 4)
    return np.concatenate([h[:, :3, 3], quaternions_from_rotations(h[:, :3, :3])], axis=1)


def _build_columns(data: Dict[str, np.ndarray], zmp: np.ndarray, joint_names) -> Dict[str, np.ndarray]:
    n = len(data["t"])
    cols: Dict[str, np.ndarray] = {"t": data["t"], "support": data["support"]}
    q = data["q"].reshape(n, -1)
    qd = data["qdot"].reshape(n, -1)
    for j, name in enumerate(joint_names):
        cols[f"q_{name}"] = q[:, j]
    for prefix in ("waist", "lsole", "rsole"):
        pose = _pose_columns(data[prefix]) if n else np.zeros((0, 7))
        for i, s in enumerate(POSE_SUFFIXES):
            cols[f"{prefix}_{s}"] = pose[:, i]
    for i, a in enumerate("xyz"):
        cols[f"cog_{a}"] = data["cog"].reshape(n, 3)[:, i]
    for i, a in enumerate("xy"):
        cols[f"zmp_ref_{a}"] = data["zmp_ref"].reshape(n, 2)[:, i]
        cols[f"zmp_plan_{a}"] = data["zmp_plan"].reshape(n, 2)[:, i]
        cols[f"zmp_{a}"] = zmp[:, i]
    cols["min_distance"] = data["min_distance"]
    cols["qp_status"] = data["qp_status"]
    cols["phase"] = data["phase"]
    cols["step"] = data["step"]
    cols["generator_support"] = data["generator_support"]
    for j, name in enumerate(joint_names):
        cols[f"qdot_{name}"] = qd[:, j]
    for i, a in enumerate("xyz"):
        cols[f"waist_ref_{a}"] = data["waist_reference"].reshape(n, 3)[:, i]
        cols[f"swing_ref_{a}"] = data["swing_reference"].reshape(n, 3)[:, i]
    for i in range(3):
        cols[f"relaxation_{i}"] = data["relaxation"].reshape(n, 3)[:, i]
    cols["footprints_changed"] = data["footprints_changed"].astype(int)
    tu = data["time_us"].reshape(n, len(STAGES))
    for i, s in enumerate(STAGES):
        cols[f"time_us_{s}"] = tu[:, i]
    return cols


def _format_csv(cols: Dict[str, np.ndarray], header: List[str]) -> str:
    n = len(cols["t"])
    as_text = []
    for name in header:
        v = cols[name]
        if v.dtype == object or v.dtype.kind in "USb":
            as_text.append([str(x) for x in v.tolist()])
        elif v.dtype.kind in "iu":
            as_text.append([str(int(x)) for x in v.tolist()])
        else:
            as_text.append([repr(float(x)) for x in v.tolist()])  # shortest exact round trip
    lines = [",".join(header)]
    lines += [",".join(row) for row in zip(*as_text)] if n else []
    return "\n".join(lines) + "\n"




def _footprints(prep: PreparedRun, event_log) -> tuple:
    """footprints.json entries and warnings (legmotion.recorder.footprint_entries) of a run
    whose footsteps and applied events are ``prep.scenario`` and ``event_log``."""
    from legmotion.run import _requests  # (run imports this module)
    return footprint_entries(prep.generator, _requests(prep.scenario, event_log))




def _metrics(data, cols, vmax, pair_dist, zmp, footprints, joint_names) -> Dict[str, Any]:
    t = data["t"]
    n = len(t)
    m: Dict[str, Any] = {}
    md = np.asarray(data["min_distance"], dtype=float)
    finite = np.isfinite(md)
    if finite.any():
        k = int(np.argmin(np.where(finite, md, np.inf)))
        m["min_distance"] = float(md[k])
        m["min_distance_time"] = float(t[k])
    else:
        m["min_distance"] = None
    if pair_dist is not None and pair_dist.size:
        pmin = np.min(pair_dist, axis=1)
        m["min_distance_multibody"] = float(np.nanmin(pmin))

    if n >= 2:
        q = data["q"].reshape(n, -1)
        qd = np.diff(q, axis=0) / np.diff(t)[:, None]
        ratio = np.abs(qd) / vmax[None, :]
        r, j = np.unravel_index(int(np.nanargmax(ratio)), ratio.shape)
        m["max_joint_velocity_ratio"] = float(ratio[r, j])
        m["max_joint_velocity_ratio_joint"] = joint_names[j]
        m["max_joint_velocity_ratio_time"] = float(t[r + 1])
    else:
        m["max_joint_velocity_ratio"] = 0.0

    ref = np.stack([cols["zmp_ref_x"], cols["zmp_ref_y"]], axis=1)
    err = np.linalg.norm(zmp - ref, axis=1)
    inner = err[_ZMP_EDGE:n - _ZMP_EDGE] if n > 4 * _ZMP_EDGE else err
    inner = inner[np.isfinite(inner)]
    if inner.size:
        m["max_zmp_error"] = float(np.max(inner))
        m["zmp_error"] = {"p995": float(np.percentile(inner, 99.5)), "max": float(np.max(inner)),
                          "rms": float(np.sqrt(np.mean(inner ** 2))),
                          "edge_samples_excluded": _ZMP_EDGE if n > 4 * _ZMP_EDGE else 0}
    else:
        m["max_zmp_error"] = None
    plan = np.stack([cols["zmp_plan_x"], cols["zmp_plan_y"]], axis=1)
    dev = np.linalg.norm(ref - plan, axis=1)
    m["max_zmp_ref_vs_plan"] = float(np.nanmax(dev)) if n else None

    m["landing_modifications"] = sum(1 for f in footprints if f["modified_by"])
    m["landing_modified_by"] = dict(Counter(r for f in footprints for r in f["modified_by"]))
    tu = data["time_us"].reshape(n, len(STAGES))
    # Row 0 is the initial state, produced by no cycle.
    m["cycle_time_us"] = _percentiles(tu[1:, STAGES.index("total")])
    m["stage_time_us"] = {s: _percentiles(tu[1:, i])["median"] for i, s in enumerate(STAGES)}
    m["qp_status"] = dict(Counter(data["qp_status"][1:].tolist()))
    m["cycles"] = max(n - 1, 0)
    return m


